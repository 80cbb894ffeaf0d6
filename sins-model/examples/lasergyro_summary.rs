//! Reads a PSINS IMU log (by default the bundled RLG log) and prints what the sensors saw at rest:
//! sample count and rate, the mean specific force and angular rate over the first 300 s, the
//! level attitude they imply, and the same figures in the NED/FRD convention.
//!
//! ```sh
//! cargo run --release -p sins-model --example lasergyro_summary [-- LOG.imu]
//! cargo run --release -p sins-model --example lasergyro_summary -- --to-csv LOG.csv   # convert
//! ```
//!
//! With `--to-csv PATH` the log is also written as a sins-model increments CSV (RFU body axes,
//! exact times, shortest round-trip floats) with its `INIT.json` beside it (`PATH` with the
//! extension `.init.json`), so that `navigate --frame enu` can replay it.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use nalgebra::Vector3;
use sins_model::earth::{EARTH_RATE, GravityModel, normal_gravity};
use sins_model::frames::{Rfu, Vector};
use sins_model::io::csv::write_increments_csv;
use sins_model::io::output::{check_output_path, write_atomically, write_stdout};
use sins_model::io::psins::read_psins_imu;
use sins_model::units::{DEG, DEG_PER_H};

/// What a PSINS IMU log saw at rest, and its conversion to the increments CSV.
#[derive(Parser)]
#[command(version)]
struct Args {
    /// The PSINS text log (default: the bundled RLG log).
    log: Option<PathBuf>,
    /// Also write the log as an increments CSV here, with its INIT.json beside it.
    #[arg(long, value_name = "PATH")]
    to_csv: Option<PathBuf>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lasergyro_summary: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let path = args.log.clone().unwrap_or_else(|| {
        PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/lasergyro/lasergyro.imu"
        ))
    });
    if let Some(csv) = &args.to_csv {
        check_output_path(csv)?;
    }
    let log = read_psins_imu(&path)?;
    let path = path.display();
    let mut out = String::new();
    let h = &log.header;
    let dt = log.interval_s();
    writeln!(
        out,
        "{path}: {} samples at {:.1} Hz ({:.1} s)",
        log.samples.len(),
        1.0 / dt,
        log.samples.len() as f64 * dt
    )?;
    writeln!(
        out,
        "site: lat {:.6} deg, lon {:.6} deg, h {} m",
        h.lat_rad / DEG,
        h.lon_rad / DEG,
        h.height_m
    )?;

    let n = log.samples.len().min((300.0 / dt).round() as usize);
    let window_s = n as f64 * dt;
    let f: Vector3<f64> = log.samples[..n]
        .iter()
        .map(|s| s.accel)
        .sum::<Vector3<f64>>()
        / window_s;
    let w: Vector3<f64> = log.samples[..n]
        .iter()
        .map(|s| s.gyro)
        .sum::<Vector3<f64>>()
        / window_s;
    let gamma = normal_gravity(GravityModel::Somigliana, h.lat_rad, h.height_m);
    writeln!(out, "mean over the first {window_s:.0} s (RFU body axes):")?;
    writeln!(
        out,
        "  specific force [m/s^2]: [{:.6}, {:.6}, {:.6}], |f| = {:.6} (normal gravity {gamma:.6})",
        f.x,
        f.y,
        f.z,
        f.norm()
    )?;
    writeln!(
        out,
        "  angular rate [deg/h]:   [{:.4}, {:.4}, {:.4}], |w| = {:.4} (Earth rate {:.4})",
        w.x / DEG_PER_H,
        w.y / DEG_PER_H,
        w.z / DEG_PER_H,
        w.norm() / DEG_PER_H,
        EARTH_RATE / DEG_PER_H
    )?;
    // Level attitude from gravity alone (RFU): pitch from the forward axis, roll from the right.
    let pitch = (f.y / f.norm()).asin();
    let roll = (-f.x).atan2(f.z);
    writeln!(
        out,
        "  level attitude from gravity: pitch {:.4} deg, roll {:.4} deg",
        pitch / DEG,
        roll / DEG
    )?;
    let f_frd = Vector::<Rfu>::from_raw(f).to_frd();
    writeln!(
        out,
        "  the same force in FRD axes: [{:.6}, {:.6}, {:.6}]",
        f_frd.x(),
        f_frd.y(),
        f_frd.z()
    )?;
    write_stdout(out.as_bytes())?;
    if let Some(csv) = &args.to_csv {
        // The first row only marks the start (its increment precedes the initial time).
        let first = log.samples[0];
        let mut rows = Vec::with_capacity(log.samples.len() + 1);
        rows.push(sins_model::IncrementSample::new(
            first.time_ns - first.interval_ns,
            first.interval_ns,
            first.gyro,
            first.accel,
            first.temperature,
        ));
        rows.extend_from_slice(&log.samples);
        write_atomically(csv, |w| write_increments_csv(w, &rows, false))?;
        let e = &h.initial_attitude;
        let init = serde_json::json!({
            "time_s": (first.time_ns - first.interval_ns) as f64 * 1e-9,
            "lat_deg": h.lat_rad / DEG, "lon_deg": h.lon_rad / DEG, "h_m": h.height_m,
            "vel_mps": h.initial_velocity_enu_mps,
            "roll_deg": e.roll_rad / DEG, "pitch_deg": e.pitch_rad / DEG,
            "heading_deg": e.heading_rad / DEG,
        });
        let init_path = csv.with_extension("init.json");
        write_atomically(&init_path, |w| {
            std::io::Write::write_all(w, (serde_json::to_string_pretty(&init)? + "\n").as_bytes())
        })?;
        eprintln!(
            "lasergyro_summary: {} rows written to {}, initial conditions to {}",
            rows.len(),
            csv.display(),
            init_path.display()
        );
    }
    Ok(())
}
