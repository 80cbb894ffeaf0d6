//! Calibrates the real MEMS session bundled in `tests/data/ferraris` (six static faces and three
//! full turns by hand) and prints the model and its self-consistency figures before and after.
//!
//! ```sh
//! sins ferraris [-- [--csv CSV --sections SECTIONS.json] [--rate-hz 102.4] [--gravity 9.80665]]
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use sins_io::positive_f64;

use sins_io::write_stdout;

use sins_calib::Consistency;
use sins_model::ImuModel;
use sins_model::units::{DEG, MICRO_G, STANDARD_GRAVITY};

/// Calibrates a MEMS Ferraris session (six static faces, three turns by hand) and prints the
/// model and its self-consistency figures before and after.
#[derive(clap::Args)]
pub struct Args {
    /// The session's samples (imucal CSV; the repository ships one in
    /// sins-calib/tests/data/ferraris).
    #[arg(long, value_name = "SESSION.csv")]
    pub csv: PathBuf,
    /// The session's sections JSON.
    #[arg(long, value_name = "SECTIONS.json")]
    pub sections: PathBuf,
    /// Sample rate (Hz).
    #[arg(long, default_value_t = 102.4, value_parser = positive_f64)]
    rate_hz: f64,
    /// Local gravity (m/s²).
    #[arg(long, default_value_t = STANDARD_GRAVITY, value_parser = positive_f64)]
    gravity: f64,
}

fn print(out: &mut String, label: &str, c: &Consistency, g: f64) -> std::fmt::Result {
    writeln!(out, "{label}:")?;
    let faces = ["+x", "-x", "+y", "-y", "+z", "-z"];
    for (name, f) in faces.iter().zip(c.face_force_norm_mps2) {
        writeln!(
            out,
            "  face {name}: |f| = {f:.5} m/s² ({:+.0} µg from g)",
            (f - g) / MICRO_G
        )?;
    }
    for (axis, a) in ["x", "y", "z"].iter().zip(c.turn_angles_deg) {
        writeln!(
            out,
            "  turn about {axis}: angle [{:+.3}, {:+.3}, {:+.3}] deg",
            a[0], a[1], a[2]
        )?;
    }
    for (name, e) in &c.transition_errors_deg {
        writeln!(
            out,
            "  transition {name}: gravity direction predicted by the gyros off by {e:.3} deg"
        )?;
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let (csv, sections) = (&args.csv, &args.sections);
    let (rate, g) = (args.rate_hz, args.gravity);
    let session = sins_io::read_ferraris_session(csv, sections, rate)?;
    let mut out = String::new();
    writeln!(
        out,
        "{}: {} samples at {rate} Hz, g = {g} m/s²",
        csv.display(),
        session.gyro_rad_s.len()
    )?;
    print(
        &mut out,
        "before calibration (raw)",
        &session.consistency(&ImuModel::ideal()),
        g,
    )?;
    let cal = session.calibrate(g)?;
    writeln!(out, "model:\n{}", cal.model.display())?;
    writeln!(
        out,
        "gyro bias [deg/s]: {:.4?}",
        (cal.model.gyro.bias() / DEG).as_slice()
    )?;
    let rms = cal.accel.residual_rms();
    writeln!(
        out,
        "accelerometer residual rms [m/s²]: [{:.2e}, {:.2e}, {:.2e}]",
        rms.x, rms.y, rms.z
    )?;
    print(
        &mut out,
        "after calibration",
        &session.consistency(&cal.model),
        g,
    )?;
    write_stdout(out.as_bytes())?;
    Ok(())
}
