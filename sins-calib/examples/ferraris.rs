//! Calibrates the real MEMS session bundled in `tests/data/ferraris` (six static faces and three
//! full turns by hand) and prints the model and its self-consistency figures before and after.
//!
//! ```sh
//! cargo run --release -p sins-calib --example ferraris [-- CSV SECTIONS.json [RATE_HZ [G]]]
//! ```

use std::path::PathBuf;

use sins_calib::ferraris::{Consistency, FerrarisSession};
use sins_model::ImuModel;
use sins_model::units::{DEG, MICRO_G, STANDARD_GRAVITY};

fn print(label: &str, c: &Consistency, g: f64) {
    println!("{label}:");
    let faces = ["+x", "-x", "+y", "-y", "+z", "-z"];
    for (name, f) in faces.iter().zip(c.face_force_norm_mps2) {
        println!(
            "  face {name}: |f| = {f:.5} m/s² ({:+.0} µg from g)",
            (f - g) / MICRO_G
        );
    }
    for (axis, a) in ["x", "y", "z"].iter().zip(c.turn_angles_deg) {
        println!(
            "  turn about {axis}: angle [{:+.3}, {:+.3}, {:+.3}] deg",
            a[0], a[1], a[2]
        );
    }
    for (name, e) in &c.transition_errors_deg {
        println!("  transition {name}: gravity direction predicted by the gyros off by {e:.3} deg");
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ferraris"));
    let args: Vec<String> = std::env::args().skip(1).collect();
    let csv = args
        .first()
        .map(PathBuf::from)
        .unwrap_or_else(|| dir.join("example_ferraris_session.csv"));
    let sections = args
        .get(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| dir.join("example_ferraris_session_list.json"));
    let rate: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(102.4);
    let g: f64 = args
        .get(3)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(STANDARD_GRAVITY);
    let session = FerrarisSession::read(&csv, &sections, rate)?;
    println!(
        "{}: {} samples at {rate} Hz, g = {g} m/s²",
        csv.display(),
        session.gyro_rad_s.len()
    );
    print(
        "before calibration (raw)",
        &session.consistency(&ImuModel::ideal()),
        g,
    );
    let cal = session.calibrate(g)?;
    println!("model:\n{}", cal.model.display());
    println!(
        "gyro bias [deg/s]: {:.4?}",
        (cal.model.gyro.bias() / DEG).as_slice()
    );
    let rms = cal.accel.residual_rms();
    println!(
        "accelerometer residual rms [m/s²]: [{:.2e}, {:.2e}, {:.2e}]",
        rms.x, rms.y, rms.z
    );
    print("after calibration", &session.consistency(&cal.model), g);
    Ok(())
}
