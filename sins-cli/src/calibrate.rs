//! Calibrates a turntable session file and prints the node table as one JSON object.
//!
//! ```sh
//! sins calibrate sins-calib/examples/data/session.json > nodes.json
//! sins calibrate SESSION.json --out nodes.json
//! ```
//!
//! The session format is documented in `sins_io::SessionFile`; the output is
//! `{"schema_version": 1, "nodes": [{"temperature_c", "gyro": {"scale", "misalignment",
//! "bias"}, "accel": {…}, "report": {…}}, …]}` in SI units, every float in its shortest
//! round-trip form, read by `sins_io::read_node_table` (and `sins compensate`). Warnings of the calibration (ill
//! conditioning, accepted gaps) are also printed on stderr. Errors go to stderr with exit status
//! 1 (2 for bad arguments); with `--out` nothing is written unless the whole calibration succeeds.

use std::path::{Path, PathBuf};

use sins_io::SessionFile;
use sins_io::{
    check_distinct, check_output_path, remove_partial_files_on_signal, write_atomically,
    write_stdout,
};

/// Calibrates a turntable session file (SESSION.json) into a node table (JSON).
#[derive(clap::Args)]
pub struct Args {
    /// The session file (its relative CSV paths are relative to it).
    session: PathBuf,
    /// Write the node table here (atomically) instead of standard output.
    #[arg(long, value_name = "NODES.json")]
    out: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    remove_partial_files_on_signal();
    let session = SessionFile::read(&args.session)?;
    let base = args.session.parent().unwrap_or(Path::new("."));
    if let Some(out) = &args.out {
        let runs = session.input_files(base);
        let mut inputs = vec![("the session", args.session.as_path())];
        inputs.extend(runs.iter().map(|p| ("a run of the session", p.as_path())));
        check_distinct(&inputs, &[("--out", out)])?;
        check_output_path(out)?;
    }
    let table = session.calibrate(base)?;
    for node in &table.nodes {
        for w in &node.report.warnings {
            eprintln!(
                "sins calibrate: warning at {} °C: {w}",
                node.node.temperature.degrees()
            );
        }
    }
    let json = sins_io::node_table_json(&table) + "\n";
    match &args.out {
        Some(out) => {
            write_atomically(out, |w| std::io::Write::write_all(w, json.as_bytes()))?;
            eprintln!(
                "sins calibrate: {} nodes written to {}",
                table.nodes.len(),
                out.display()
            );
        }
        None => write_stdout(json.as_bytes())?,
    }
    Ok(())
}
