//! Navigates an increments log and writes the trajectory.
//!
//! ```sh
//! sins navigate --imu IMU.csv --init INIT.json \
//!     --frame ned|enu [--gravity somigliana|grs80] [--vertical free|hold] \
//!     [--algorithm two|one] [--accept-gaps] [--strict] --out TRAJ.csv
//! sins navigate --psins LOG.imu [--init INIT.json] \
//!     --frame enu --out TRAJ.csv
//! ```
//!
//! `IMU.csv`: the sins-model increments CSV in the body axes of `--frame` (compensated
//! increments). `INIT.json`: `{"time_s", "lat_deg", "lon_deg", "h_m", "vel_mps": [3],
//! "roll_deg", "pitch_deg", "heading_deg"}` at the first row's time (whose increment is not
//! integrated). `--psins LOG.imu` reads a PSINS text log instead (RFU body axes, so `--frame
//! enu`), with the initial conditions of its header unless `--init` is given. `TRAJ.csv`:
//! `time,lat_deg,lon_deg,h_m,v1_mps,v2_mps,v3_mps,roll_deg,pitch_deg,heading_deg`, one row per
//! update, every float in its shortest round-trip form, written atomically. The CSV is read in
//! two passes (time stamps, then samples) and the rows are written as they come: memory stays
//! at a few megabytes whatever the length of the log.
//!
//! Gaps in the CSV's time stamps are refused with the line unless `--accept-gaps`; the navigator
//! bridges accepted gaps and replaces unusable samples, and the counts are reported on stderr
//! (`--strict` makes either an error). A sample the navigator rejects or a state it loses (a gap
//! too long to bridge, the pole) stops the run with exit status 1 and no output file. Exit
//! status 2 for bad arguments.

use std::path::PathBuf;

use std::io::Write;

use clap::ValueEnum;
use sins_io::CsvGaps;
use sins_io::IncrementCsvStream;
use sins_io::read_psins_imu;
use sins_io::{AtomicFile, check_distinct, check_output_path, remove_partial_files_on_signal};
use sins_io::{
    Convention, InitialConditions, ReplayOptions, TRAJECTORY_COLUMNS, TrajectoryRow,
    push_trajectory_row, replay_each,
};
use sins_model::IncrementSample;
use sins_model::earth::GravityModel;
use sins_nav::Algorithm;

#[derive(Clone, Copy, ValueEnum)]
enum FrameArg {
    /// NED navigation axes, FRD body axes.
    Ned,
    /// ENU navigation axes, RFU body axes.
    Enu,
}

#[derive(Clone, Copy, ValueEnum)]
enum GravityArg {
    /// WGS-84 Somigliana with height terms.
    Somigliana,
    /// The GRS80 series.
    Grs80,
}

#[derive(Clone, Copy, ValueEnum)]
enum VerticalArg {
    /// Free inertial height.
    Free,
    /// Height held at the initial height.
    Hold,
}

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    /// Two samples per update.
    Two,
    /// One sample per update, corrections from the previous one.
    One,
}

/// Navigates a log of compensated increments (strapdown, WGS-84) and writes the trajectory CSV.
#[derive(clap::Args)]
pub struct Args {
    /// The increments CSV (body axes of --frame).
    #[arg(
        long,
        value_name = "IMU.csv",
        required_unless_present = "psins",
        conflicts_with = "psins"
    )]
    imu: Option<PathBuf>,
    /// A PSINS text log instead of the CSV (RFU body axes).
    #[arg(long, value_name = "LOG.imu")]
    psins: Option<PathBuf>,
    /// The initial conditions at the first row (required with --imu).
    #[arg(long, value_name = "INIT.json", required_unless_present = "psins")]
    init: Option<PathBuf>,
    /// The local-level convention of the input and output.
    #[arg(long, value_enum)]
    frame: FrameArg,
    /// The normal-gravity formula.
    #[arg(long, value_enum, default_value = "somigliana")]
    gravity: GravityArg,
    /// The vertical channel.
    #[arg(long, value_enum, default_value = "free")]
    vertical: VerticalArg,
    /// The update algorithm.
    #[arg(long, value_enum, default_value = "two")]
    algorithm: AlgorithmArg,
    /// Accept gaps and irregular time steps in the CSV (reported, then bridged).
    #[arg(long)]
    accept_gaps: bool,
    /// Fail on any bridged gap or replaced sample.
    #[arg(long)]
    strict: bool,
    /// The trajectory CSV to write.
    #[arg(long, value_name = "TRAJ.csv")]
    out: PathBuf,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    remove_partial_files_on_signal();
    let mut inputs = Vec::new();
    inputs.extend(args.imu.as_deref().map(|p| ("--imu", p)));
    inputs.extend(args.psins.as_deref().map(|p| ("--psins", p)));
    inputs.extend(args.init.as_deref().map(|p| ("--init", p)));
    check_distinct(&inputs, &[("--out", &args.out)])?;
    check_output_path(&args.out)?;
    let frame = match args.frame {
        FrameArg::Ned => Convention::Ned,
        FrameArg::Enu => Convention::Enu,
    };
    // The CSV is streamed (a pass for the time stamps, a pass for the samples, one block of
    // lines in memory); a PSINS log is read whole.
    let (source, psins_init) = match (&args.imu, &args.psins) {
        (Some(imu), _) => {
            let gaps = if args.accept_gaps {
                CsvGaps::Accept
            } else {
                CsvGaps::Refuse
            };
            let stream = IncrementCsvStream::open(imu, gaps)?;
            let irregular = stream.irregularities();
            for g in irregular.iter().take(5) {
                eprintln!(
                    "sins navigate: {}:{}: accepted {:?} (time step {} ns, nominal {} ns)",
                    imu.display(),
                    g.line,
                    g.kind,
                    g.step_ns,
                    stream.nominal_interval_ns()
                );
            }
            if irregular.len() > 5 {
                eprintln!(
                    "sins navigate: {}: {} more irregular time steps accepted",
                    imu.display(),
                    irregular.len() - 5
                );
            }
            (Source::Csv(stream), None)
        }
        (None, Some(log)) => {
            if matches!(frame, Convention::Ned) {
                return Err("a PSINS log has RFU body axes: use --frame enu".into());
            }
            let log = read_psins_imu(log)?;
            // The header's t0 starts the first sample: prepend a start row (not integrated).
            (
                Source::Psins(crate::convert::with_start_row(&log.samples)),
                Some(InitialConditions::from_psins(&log.header)),
            )
        }
        (None, None) => return Err("give --imu or --psins".into()),
    };
    let init = match (&args.init, psins_init) {
        (Some(path), _) => InitialConditions::read(path)?,
        (None, Some(init)) => init,
        (None, None) => return Err("--init is required with --imu".into()),
    };
    let options = ReplayOptions {
        frame,
        gravity: match args.gravity {
            GravityArg::Somigliana => GravityModel::Somigliana,
            GravityArg::Grs80 => GravityModel::Grs80Series,
        },
        hold_height: matches!(args.vertical, VerticalArg::Hold),
        algorithm: match args.algorithm {
            AlgorithmArg::Two => Algorithm::TwoSample,
            AlgorithmArg::One => Algorithm::OneSample,
        },
    };
    // Rows are formatted into a buffer and written as they come, into a file that appears at
    // its destination only when the run succeeds.
    let mut file = AtomicFile::create(&args.out)?;
    let mut text = Vec::with_capacity(2 * OUTPUT_BLOCK);
    text.extend_from_slice(TRAJECTORY_COLUMNS.as_bytes());
    text.push(b'\n');
    let mut buffer = zmij::Buffer::new();
    let output_error = |source| sins_io::Error::Output {
        path: "the trajectory".into(),
        source,
    };
    let mut write_row = |row: &TrajectoryRow| -> sins_io::Result<()> {
        push_trajectory_row(&mut text, row.time_ns, &row.state, frame, &mut buffer);
        text.push(b'\n');
        if text.len() >= OUTPUT_BLOCK {
            file.write_all(&text).map_err(output_error)?;
            text.clear();
        }
        Ok(())
    };
    let summary = match &source {
        Source::Csv(stream) => replay_each(
            stream.samples_in_background()?,
            &init,
            &options,
            &mut write_row,
        )?,
        Source::Psins(samples) => replay_each(
            samples.iter().copied().map(Ok),
            &init,
            &options,
            &mut write_row,
        )?,
    };
    if summary.bridged_gaps + summary.replaced_samples > 0 {
        let message = format!(
            "{} gap(s) bridged and {} sample(s) replaced with held rates ({} s in all)",
            summary.bridged_gaps,
            summary.replaced_samples,
            summary.bridged_ns as f64 * 1e-9
        );
        if args.strict {
            return Err(format!("{message} (--strict)").into());
        }
        eprintln!("sins navigate: warning: {message}");
    }
    file.write_all(&text).map_err(output_error)?;
    file.commit()?;
    eprintln!(
        "sins navigate: {} updates written to {}",
        summary.rows,
        args.out.display()
    );
    Ok(())
}

/// Where the samples come from.
enum Source {
    /// The increments CSV, streamed.
    Csv(IncrementCsvStream),
    /// A PSINS log, in memory.
    Psins(Vec<IncrementSample>),
}

/// Bytes of formatted rows written at a time.
const OUTPUT_BLOCK: usize = 1 << 16;
