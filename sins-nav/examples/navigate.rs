//! Navigates an increments log and writes the trajectory.
//!
//! ```sh
//! cargo run --release -p sins-nav --example navigate -- --imu IMU.csv --init INIT.json \
//!     --frame ned|enu [--gravity somigliana|grs80] [--vertical free|hold] \
//!     [--algorithm two|one] --out TRAJ.csv
//! ```
//!
//! `IMU.csv`: the sins-model increments CSV in the body axes of `--frame`. `INIT.json`:
//! `{"time_s", "lat_deg", "lon_deg", "h_m", "vel_mps": [3], "roll_deg", "pitch_deg",
//! "heading_deg"}` at the first row's time (whose increment is not integrated). `TRAJ.csv`:
//! `time,lat_deg,lon_deg,h_m,v1_mps,v2_mps,v3_mps,roll_deg,pitch_deg,heading_deg`, one row per
//! update. Errors go to stderr with exit status 1 (2 for bad arguments).

use std::process::ExitCode;

use sins_model::io::csv::read_increments_csv;
use sins_nav::replay::{Frame, InitialConditions, ReplayOptions, replay, write_trajectory};
use sins_nav::{Algorithm, GravityModel};

const USAGE: &str = "usage: navigate --imu IMU.csv --init INIT.json --frame ned|enu [--gravity somigliana|grs80] [--vertical free|hold] [--algorithm two|one] --out TRAJ.csv";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |flag: &str| -> Option<String> {
        let i = args.iter().position(|a| a == flag)?;
        args.get(i + 1).cloned()
    };
    let (Some(imu), Some(init), Some(frame), Some(out)) =
        (get("--imu"), get("--init"), get("--frame"), get("--out"))
    else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    let frame = match frame.as_str() {
        "ned" => Frame::Ned,
        "enu" => Frame::Enu,
        other => {
            eprintln!("navigate: --frame must be ned or enu, got {other:?}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let gravity = match get("--gravity").as_deref() {
        None | Some("somigliana") => GravityModel::Somigliana,
        Some("grs80") => GravityModel::Grs80Series,
        Some(other) => {
            eprintln!("navigate: --gravity must be somigliana or grs80, got {other:?}");
            return ExitCode::from(2);
        }
    };
    let hold_height = match get("--vertical").as_deref() {
        None | Some("free") => false,
        Some("hold") => true,
        Some(other) => {
            eprintln!("navigate: --vertical must be free or hold, got {other:?}");
            return ExitCode::from(2);
        }
    };
    let algorithm = match get("--algorithm").as_deref() {
        None | Some("two") => Algorithm::TwoSample,
        Some("one") => Algorithm::OneSample,
        Some(other) => {
            eprintln!("navigate: --algorithm must be two or one, got {other:?}");
            return ExitCode::from(2);
        }
    };
    let run = || -> Result<usize, Box<dyn std::error::Error>> {
        let data = read_increments_csv(&imu)?;
        let init: InitialConditions = serde_json::from_str(
            &std::fs::read_to_string(&init).map_err(|e| format!("{init}: {e}"))?,
        )?;
        let rows = replay(
            &data.samples,
            &init,
            &ReplayOptions {
                frame,
                gravity,
                hold_height,
                algorithm,
            },
        )?;
        let file = std::fs::File::create(&out).map_err(|e| format!("{out}: {e}"))?;
        write_trajectory(std::io::BufWriter::new(file), &rows.rows, frame)?;
        Ok(rows.rows.len())
    };
    match run() {
        Ok(n) => {
            eprintln!("navigate: {n} updates written to {out}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("navigate: {e}");
            ExitCode::FAILURE
        }
    }
}
