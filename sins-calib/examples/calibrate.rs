//! Calibrates a turntable session file and prints the node table as one JSON object.
//!
//! ```sh
//! cargo run --release -p sins-calib --example calibrate -- SESSION.json > nodes.json
//! ```
//!
//! The session format is documented in `sins_calib::session_file`; the output is
//! `{"nodes": [{"temperature_c", "gyro": {"scale", "misalignment", "bias"}, "accel": {…},
//! "report": {…}}, …]}` in SI units. Errors go to stderr with exit status 1.

use std::path::Path;
use std::process::ExitCode;

use sins_calib::session_file::SessionFile;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: calibrate SESSION.json");
        return ExitCode::from(2);
    };
    let path = Path::new(&path);
    let result =
        SessionFile::read(path).and_then(|s| s.calibrate(path.parent().unwrap_or(Path::new("."))));
    match result {
        Ok(table) => {
            println!("{}", table.to_json());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("calibrate: {e}");
            ExitCode::FAILURE
        }
    }
}
