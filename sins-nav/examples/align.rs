//! Aligns on a PSINS log of a parked vehicle (default: the bundled RLG log), prints the three
//! alignments as one JSON object, then navigates freely for 600 s from the recommended attitude,
//! zero velocity and the header position, with the drift on stderr.
//!
//! ```sh
//! cargo run --release -p sins-nav --example align -- [LOG.imu] [--seconds 300]
//! ```
//!
//! The recommended method for such data (a parked vehicle with its engine running: base sway) is
//! the inertial-frame coarse alignment refined by the Kalman fine alignment: the analytic method
//! takes the sway for Earth rate.

use sins_model::frames::Rfu;
use sins_model::io::psins::read_psins_imu;
use sins_model::units::{DEG, NAUTICAL_MILE};
use sins_model::{BodySample, Mechanization};
use sins_nav::{
    Alignment, Config, Earth, FineAlignmentConfig, NavErrors, Position, Strapdown, VerticalChannel,
    coarse_analytic, coarse_inertial, fine_alignment,
};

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

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seconds: f64 = args
        .iter()
        .position(|a| a == "--seconds")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(300.0);
    let path = args
        .iter()
        .enumerate()
        .find(|(i, a)| !a.starts_with("--") && (*i == 0 || args[i - 1] != "--seconds"))
        .map(|(_, a)| a.clone())
        .unwrap_or_else(|| {
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../sins-model/tests/data/lasergyro/lasergyro.imu"
            )
            .to_string()
        });
    let log = read_psins_imu(&path)?;
    let h = &log.header;
    let earth = Earth::wgs84();
    let n = ((seconds / log.interval_s()).round() as usize).min(log.samples.len());
    let window = &log.samples[..n];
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
        "log": path,
        "seconds": n as f64 * log.interval_s(),
        "analytic": json(&analytic),
        "inertial_frame": json(&inertial),
        "fine": json(&fine),
        "fine_gyro_bias_deg_per_h": fine.gyro_bias_rad_s.map(|b| b / sins_model::units::DEG_PER_H),
        "fine_accel_bias_ug": fine.accel_bias_mps2.map(|b| b / sins_model::units::MICRO_G),
        "best_method": "fine (from inertial-frame)",
        "best": {"roll_deg": fine.euler.roll_rad / DEG, "pitch_deg": fine.euler.pitch_rad / DEG, "heading_deg": fine.euler.heading_deg_0_360()},
    });
    println!("{}", serde_json::to_string_pretty(&out)?);

    // 600 s of free inertial navigation from the recommended attitude, zero velocity.
    let start = fine.initial_state(&Position::new(h.lat_rad, h.lon_rad, h.height_m)?)?;
    let truth = start;
    let mut config = Config::at_rate(1.0 / log.interval_s());
    config.vertical = VerticalChannel::Hold {
        height_m: h.height_m,
    };
    let mut nav = Strapdown::new(config, start)?;
    let end = (n + (600.0 / log.interval_s()).round() as usize).min(log.samples.len());
    for s in &log.samples[n..end] {
        nav.push(&BodySample::<Rfu>::new(*s));
    }
    let secs = (nav.state().time_ns() - start.time_ns()) as f64 * 1e-9;
    let e = NavErrors::between(nav.state(), &truth, secs);
    eprintln!(
        "free inertial for {secs:.0} s from the fine alignment: north {:.1} m, east {:.1} m, horizontal {:.3} nmi ({:.2} nmi/h), speed {:.3} m/s",
        e.north_m,
        e.east_m,
        e.horizontal_m() / NAUTICAL_MILE,
        e.horizontal_m() / NAUTICAL_MILE / (secs / 3600.0),
        nav.state().ground_speed_mps()
    );
    Ok(())
}
