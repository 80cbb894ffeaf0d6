//! `sins`: the workspace's tools in one command (install with `cargo install --path sins-cli`).
//!
//! ```sh
//! sins calibrate SESSION.json --out NODES.json        # turntable session -> node table
//! sins ferraris --csv S.csv --sections S.json          # a MEMS session calibrated by hand
//! sins compensate --imu RAW.csv --nodes NODES.json --out IMU.csv
//! sins align LOG.imu                                   # coarse and fine alignment of a parked log
//! sins navigate --imu IMU.csv --init INIT.json --frame enu --out TRAJ.csv
//! sins integrate --imu IMU.csv --gnss GNSS.csv --init INIT.json --config CONFIG.json \
//!     --frame enu --smooth --out TRAJ.csv
//! sins convert --psins LOG.imu --out LOG.csv          # PSINS text -> increments CSV + INIT.json
//! ```
//!
//! Every subcommand takes `--help`. One convention for all of them: unknown flags and bad values
//! are refused with exit status 2; errors name the file, the line and the field, with exit
//! status 1 (`integrate` also uses 3: written, but its end disagrees with the last GNSS fixes);
//! outputs are written to a temporary file and renamed only when complete, and checked before a
//! long run; a closed standard output (`| head`) ends the program quietly; every float written
//! reads back to the same `f64`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod align;
mod calibrate;
mod compensate;
mod convert;
mod ferraris;
mod integrate;
mod navigate;
mod report_html;

/// Strapdown inertial navigation and IMU calibration tools.
#[derive(Parser)]
#[command(name = "sins", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Calibrates a turntable session file (SESSION.json) into a node table (JSON).
    Calibrate(calibrate::Args),
    /// Calibrates a MEMS Ferraris session (six static faces, three turns by hand) and prints the
    /// model and its self-consistency figures before and after.
    Ferraris(ferraris::Args),
    /// Compensates raw increments (with their temperature) by a node table's temperature model.
    Compensate(compensate::Args),
    /// Aligns (analytic, inertial-frame, fine) on a window of a PSINS log of a parked vehicle.
    Align(align::Args),
    /// Navigates a log of compensated increments (strapdown, WGS-84) and writes the trajectory.
    Navigate(navigate::Args),
    /// GNSS/INS integration (error-state Kalman filter, RTS smoother) of compensated increments
    /// and GNSS fixes.
    Integrate(Box<integrate::Args>),
    /// Converts between the supported IMU formats (PSINS text, increments CSV).
    Convert(convert::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let (name, result) = match &cli.command {
        Command::Calibrate(a) => ("calibrate", calibrate::run(a).map(|()| ExitCode::SUCCESS)),
        Command::Ferraris(a) => ("ferraris", ferraris::run(a).map(|()| ExitCode::SUCCESS)),
        Command::Compensate(a) => ("compensate", compensate::run(a).map(|()| ExitCode::SUCCESS)),
        Command::Align(a) => ("align", align::run(a).map(|()| ExitCode::SUCCESS)),
        Command::Navigate(a) => ("navigate", navigate::run(a).map(|()| ExitCode::SUCCESS)),
        Command::Integrate(a) => ("integrate", integrate::run(a)),
        Command::Convert(a) => ("convert", convert::run(a).map(|()| ExitCode::SUCCESS)),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("sins {name}: {e}");
            ExitCode::FAILURE
        }
    }
}
