//! Aligns on a PSINS log of a parked vehicle (default: the bundled RLG log), prints the three
//! alignments and the window's motion statistics as one JSON object, then navigates freely for
//! 600 s from the recommended attitude, zero velocity and the header position, with the drift on
//! stderr.
//!
//! ```sh
//! sins align [LOG.imu] [--seconds 300] [--start 0]
//! ```
//!
//! The recommended method for such data (a parked vehicle with its engine running: base sway) is
//! the inertial-frame coarse alignment refined by the Kalman fine alignment: the analytic method
//! takes the sway for Earth rate. A window that shows motion (the vehicle was driving) is refused
//! with the statistic that exceeded its limit and exit status 1.

use std::path::PathBuf;

use sins_io::write_stdout;
use sins_model::frames::Rfu;

use sins_io::read_psins_imu;
use sins_io::{non_negative_f64, positive_f64};
use sins_model::units::{DEG, DEG_PER_H, MICRO_G, NAUTICAL_MILE};
use sins_model::{BodySample, Mechanization};
use sins_nav::{
    Alignment, Config, Earth, FineAlignmentConfig, NavErrors, Position, Strapdown, VerticalChannel,
    coarse_analytic, coarse_inertial, fine_alignment,
};

/// Aligns (analytic, inertial-frame, fine) on a window of a PSINS log of a parked vehicle.
#[derive(clap::Args)]
pub struct Args {
    /// The PSINS text log (the repository ships one: sins-model/tests/data/lasergyro/lasergyro.imu).
    pub log: PathBuf,
    /// Length of the alignment window (s).
    #[arg(long, default_value_t = 300.0, value_parser = positive_f64)]
    seconds: f64,
    /// Start of the window, from the start of the log (s).
    #[arg(long, default_value_t = 0.0, value_parser = non_negative_f64)]
    start: f64,
}

fn json(a: &Alignment) -> serde_json::Value {
    serde_json::json!({
        "roll_deg": a.euler.roll_rad / DEG,
        "pitch_deg": a.euler.pitch_rad / DEG,
        "heading_deg": a.euler.heading_deg_0_360(),
        "sigma_roll_deg": a.sigma.roll_rad / DEG,
        "sigma_pitch_deg": a.sigma.pitch_rad / DEG,
        "sigma_heading_deg": a.sigma.heading_rad / DEG,
    })
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let path = &args.log;
    let log = read_psins_imu(path)?;
    let h = &log.header;
    let earth = Earth::wgs84();
    let first = (args.start / log.interval_s()).round() as usize;
    let n = (args.seconds / log.interval_s()).round() as usize;
    if first + n > log.samples.len() {
        return Err(format!(
            "the window {}..{} s is beyond the log's {:.1} s",
            args.start,
            args.start + args.seconds,
            log.samples.len() as f64 * log.interval_s()
        )
        .into());
    }
    let window = &log.samples[first..first + n];
    let analytic = coarse_analytic(window)?;
    let inertial = coarse_inertial(window, h.lat_rad, h.height_m, &earth)?;
    let fine = fine_alignment(
        window,
        &inertial,
        h.lat_rad,
        h.lon_rad,
        h.height_m,
        &earth,
        &FineAlignmentConfig::default(),
    )?;
    let out = serde_json::json!({
        "log": path.display().to_string(),
        "start_s": first as f64 * log.interval_s(),
        "seconds": n as f64 * log.interval_s(),
        "motion": {
            "specific_force_std_mps2": fine.motion.specific_force_std_mps2,
            "rate_std_deg_s": fine.motion.rate_std_rad_s / DEG,
        },
        "analytic": json(&analytic),
        "inertial_frame": json(&inertial),
        "fine": json(&fine),
        "fine_gyro_bias_deg_per_h": fine.gyro_bias_rad_s.map(|b| b / DEG_PER_H),
        "fine_accel_bias_ug": fine.accel_bias_mps2.map(|b| b / MICRO_G),
        "best_method": "fine (from inertial-frame)",
        "best": {"roll_deg": fine.euler.roll_rad / DEG, "pitch_deg": fine.euler.pitch_rad / DEG, "heading_deg": fine.euler.heading_deg_0_360()},
    });
    write_stdout((serde_json::to_string_pretty(&out)? + "\n").as_bytes())?;

    // 600 s of free inertial navigation from the recommended attitude, zero velocity.
    let start = fine.initial_state(&Position::new(h.lat_rad, h.lon_rad, h.height_m)?)?;
    let truth = start;
    let mut config = Config::at_rate(1.0 / log.interval_s());
    config.vertical = VerticalChannel::Hold {
        height_m: h.height_m,
    };
    let mut nav = Strapdown::new(config, start)?;
    let end = (first + n + (600.0 / log.interval_s()).round() as usize).min(log.samples.len());
    for s in &log.samples[first + n..end] {
        let step = nav.push(&BodySample::<Rfu>::new(*s));
        if step.flags.state_lost() {
            return Err(format!("navigation stopped at {} ns: {}", s.time_ns, step.flags).into());
        }
    }
    let secs = (nav.state().time_ns() - start.time_ns()) as f64 * 1e-9;
    if secs > 0.0 {
        let e = NavErrors::between(nav.state(), &truth, secs);
        eprintln!(
            "free inertial for {secs:.0} s from the fine alignment: north {:.1} m, east {:.1} m, horizontal {:.3} nmi ({:.2} nmi/h), speed {:.3} m/s",
            e.north_m,
            e.east_m,
            e.horizontal_m() / NAUTICAL_MILE,
            e.horizontal_m() / NAUTICAL_MILE / (secs / 3600.0),
            nav.state().ground_speed_mps()
        );
    }
    Ok(())
}
