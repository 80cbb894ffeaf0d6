//! Converts between the supported IMU formats.
//!
//! ```sh
//! sins convert --psins LOG.imu --out LOG.csv [--init LOG.init.json]
//! sins convert --imu IN.csv [--accept-gaps] --out OUT.csv
//! sins convert --kf-gins IMU.txt --out OUT.csv
//! sins convert --rates-dps-g RATES.csv --out OUT.csv
//! ```
//!
//! * A PSINS text log (RFU body axes, its header's start, position, velocity and attitude)
//!   becomes an increments CSV with its `INIT.json` (default: `--out` with the extension
//!   `.init.json`): the CSV's first row is the header's start time (its increment is not
//!   integrated, the streaming contract of `sins_model::ImuSample`), so that
//!   `sins navigate --frame enu` replays the log from its header's initial conditions.
//! * An increments CSV is rewritten in the canonical form: exact times, shortest round-trip
//!   floats, the temperature column kept when every row has one. With `--accept-gaps` a log with
//!   gaps or irregular steps is accepted (and the irregular rows reported on stderr).
//!
//! * A KF-GINS IMU text file (time, angle and velocity increments in forward-right-down axes)
//!   becomes an increments CSV in the same axes: use it with `--frame ned`.
//! * A rates CSV (`time,gyro_x_dps,…,accel_z_g`: °/s and g) becomes increments by the trapezoid of
//!   each row's own step, in the same axes (docs/navigation.md §4.11).
//!
//! Outputs are written atomically; nothing is written on an error (exit status 1).

use std::path::PathBuf;

use sins_io::InitialConditions;
use sins_io::read_psins_imu;
use sins_io::{CsvGaps, read_increments_csv_with, write_increments_csv};
use sins_io::{
    check_distinct, check_output_path, remove_partial_files_on_signal, write_atomically,
};
use sins_model::IncrementSample;

/// Converts between the supported IMU formats (PSINS text, increments CSV).
#[derive(clap::Args)]
pub struct Args {
    /// A PSINS text log to convert.
    #[arg(
        long,
        value_name = "LOG.imu",
        required_unless_present_any = ["imu", "kf_gins", "rates_dps_g"],
        conflicts_with_all = ["imu", "kf_gins", "rates_dps_g"]
    )]
    psins: Option<PathBuf>,
    /// A KF-GINS IMU text file to convert (FRD increments).
    #[arg(long, value_name = "IMU.txt", conflicts_with_all = ["imu", "rates_dps_g"])]
    kf_gins: Option<PathBuf>,
    /// A CSV of rates in °/s and g to convert into increments.
    #[arg(long, value_name = "RATES.csv", conflicts_with = "imu")]
    rates_dps_g: Option<PathBuf>,
    /// An increments CSV to rewrite in canonical form.
    #[arg(long, value_name = "IN.csv")]
    imu: Option<PathBuf>,
    /// Accept gaps and irregular time steps in the input (CSV, KF-GINS or rates).
    #[arg(long)]
    accept_gaps: bool,
    /// The initial conditions of a PSINS log (default: --out with the extension .init.json).
    #[arg(long, value_name = "INIT.json", requires = "psins")]
    init: Option<PathBuf>,
    /// The increments CSV to write.
    #[arg(long, value_name = "OUT.csv")]
    out: PathBuf,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    remove_partial_files_on_signal();
    if let Some(path) = &args.kf_gins {
        return from_samples("--kf-gins", path, args, |p, g| {
            sins_io::read_kf_gins_imu(p, g)
        });
    }
    if let Some(path) = &args.rates_dps_g {
        return from_samples("--rates-dps-g", path, args, |p, g| {
            sins_io::read_rates_dps_g(p, g)
        });
    }
    match (&args.psins, &args.imu) {
        (Some(log), _) => from_psins(log, args),
        (None, Some(csv)) => {
            from_samples("--imu", csv, args, |p, g| read_increments_csv_with(p, g))
        }
        (None, None) => Err("give --psins, --imu, --kf-gins or --rates-dps-g".into()),
    }
}

/// A log read into increments by `read` (increments CSV, KF-GINS, rates), written as the
/// canonical increments CSV.
fn from_samples(
    flag: &str,
    path: &std::path::Path,
    args: &Args,
    read: fn(&std::path::Path, CsvGaps) -> sins_io::Result<sins_io::IncrementCsv>,
) -> Result<(), Box<dyn std::error::Error>> {
    check_distinct(&[(flag, path)], &[("--out", &args.out)])?;
    check_output_path(&args.out)?;
    let gaps = if args.accept_gaps {
        CsvGaps::Accept
    } else {
        CsvGaps::Refuse
    };
    let log = read(path, gaps)?;
    for g in &log.irregularities {
        eprintln!(
            "sins convert: {}:{}: accepted {:?} (time step {} ns, nominal {} ns)",
            path.display(),
            g.line,
            g.kind,
            g.step_ns,
            log.nominal_interval_ns
        );
    }
    // The temperature column is kept when every row has one (the increments CSV's).
    let with_temperature = log
        .samples
        .iter()
        .all(|s| s.temperature.mean().is_some_and(|t| t.0.is_finite()));
    write_atomically(&args.out, |w| {
        write_increments_csv(w, &log.samples, with_temperature)
    })?;
    eprintln!(
        "sins convert: {} rows written to {}{}",
        log.samples.len(),
        args.out.display(),
        if with_temperature {
            " (with temperatures)"
        } else {
            ""
        }
    );
    Ok(())
}

fn from_psins(path: &std::path::Path, args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let init_path = args
        .init
        .clone()
        .unwrap_or_else(|| args.out.with_extension("init.json"));
    check_distinct(
        &[("--psins", path)],
        &[("--out", &args.out), ("--init", &init_path)],
    )?;
    check_output_path(&args.out)?;
    check_output_path(&init_path)?;
    let log = read_psins_imu(path)?;
    let rows = with_start_row(&log.samples);
    let init = InitialConditions::from_psins(&log.header);
    let init_text = serde_json::to_string_pretty(&init)? + "\n";
    write_atomically(&args.out, |w| write_increments_csv(w, &rows, false))?;
    write_atomically(&init_path, |w| {
        std::io::Write::write_all(w, init_text.as_bytes())
    })?;
    eprintln!(
        "sins convert: {} rows written to {}, initial conditions to {}",
        rows.len(),
        args.out.display(),
        init_path.display()
    );
    Ok(())
}

/// A PSINS log's samples with the start row before them: a copy of the first sample ending at
/// the header's start time, which a navigator started there does not integrate (the streaming
/// contract of `sins_model::ImuSample`).
pub(crate) fn with_start_row(samples: &[IncrementSample]) -> Vec<IncrementSample> {
    let first = samples[0];
    let mut rows = Vec::with_capacity(samples.len() + 1);
    rows.push(first.with_values(first.gyro, first.accel));
    rows[0].time_ns = first.time_ns - first.interval_ns;
    rows.extend_from_slice(samples);
    rows
}
