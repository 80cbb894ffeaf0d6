//! Reads a PSINS IMU log (by default the bundled RLG log) and prints what the sensors saw at rest:
//! sample count and rate, the mean specific force and angular rate over the first 300 s, the
//! level attitude they imply, and the same figures in the NED/FRD convention. (`sins convert
//! --psins LOG.imu --out LOG.csv` converts such a log to the increments CSV.)
//!
//! ```sh
//! cargo run --release -p sins-model --example lasergyro_summary [-- LOG.imu]
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use nalgebra::Vector3;
use sins_io::read_psins_imu;
use sins_io::write_stdout;
use sins_model::earth::{EARTH_RATE, GravityModel, normal_gravity};
use sins_model::frames::{Rfu, Vector};
use sins_model::units::{DEG, DEG_PER_H};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/data/lasergyro/lasergyro.imu"
            ))
        });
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
    Ok(())
}
