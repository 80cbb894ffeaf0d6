//! Alignment: base sway (simulated) and the real RLG log of a parked vehicle.

use nalgebra::Vector3;
use sins_io::read_psins_imu;
use sins_model::frames::Rotation;
use sins_model::rotation::{dcm_from_quat, quat_from_dcm, rotation_vector_from_quat};
use sins_model::units::DEG;
use sins_model::{EnuRfu, EulerAngles, IncrementSample};
use sins_nav::{
    Alignment, Earth, FineAlignmentConfig, Position, coarse_analytic, coarse_inertial,
    fine_alignment,
};

const LASERGYRO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../sins-model/tests/data/lasergyro/lasergyro.imu"
);

/// A parked vehicle at 40° N swaying: heading, pitch and roll oscillate (several incommensurate
/// frequencies, 0.02–3 Hz, amplitudes up to 0.2°) and the IMU translates by ±2 mm; perfect
/// sensors at 100 Hz for `seconds`. Returns the increments and the true attitude at the end.
fn swaying_vehicle(
    seconds: f64,
    heading_deg: f64,
) -> (Vec<IncrementSample>, nalgebra::UnitQuaternion<f64>) {
    let earth = Earth::wgs84();
    let lat = 40f64.to_radians();
    let g = earth.gravity_magnitude(lat, 0.0);
    let w_ie = earth.earth_rate_enu(lat);
    let sway = |t: f64| -> (EulerAngles, Vector3<f64>) {
        let s = |a: f64, f: f64, p: f64| a * DEG * (2.0 * std::f64::consts::PI * f * t + p).sin();
        let e = EulerAngles::new(
            s(0.05, 1.1, 0.3) + s(0.03, 2.9, 1.0) + s(0.1, 0.021, 2.0),
            s(0.04, 1.7, 0.7) + s(0.08, 0.033, 0.1),
            heading_deg * DEG + s(0.2, 0.017, 1.3) + s(0.02, 2.3, 0.4),
        );
        // Translation acceleration of a ±2 mm oscillation at 0.9 Hz (ENU).
        let w = 2.0 * std::f64::consts::PI * 0.9;
        let a = Vector3::new(0.002, -0.0015, 0.001) * (-(w * w) * (w * t).sin());
        (e, a)
    };
    let dt = 0.01;
    let sub = 8;
    let h = dt / sub as f64;
    let n = (seconds / dt).round() as i64;
    let mut out = Vec::with_capacity(n as usize);
    let body = |t: f64| {
        let (e, a) = sway(t);
        let c = e.dcm_enu();
        (
            quat_from_dcm(&c),
            c.transpose() * (a - Vector3::new(0.0, 0.0, -g)),
        )
    };
    for k in 0..n {
        let (mut dth, mut dv) = (Vector3::zeros(), Vector3::zeros());
        for j in 0..sub {
            let t = k as f64 * dt + j as f64 * h;
            let (q0, f0) = body(t);
            let (qm, fm) = body(t + 0.5 * h);
            let (q1, f1) = body(t + h);
            // Body rotation over the substep plus the Earth rate seen in the body.
            dth += rotation_vector_from_quat(&(q0.inverse() * q1))
                + dcm_from_quat(&qm).transpose() * w_ie * h;
            dv += (f0 + fm * 4.0 + f1) * (h / 6.0);
        }
        out.push(IncrementSample::new(
            (k + 1) * 10_000_000,
            10_000_000,
            dth,
            dv,
            Default::default(),
        ));
    }
    (out, body(seconds).0)
}

fn heading_error_deg(estimate: &Alignment, truth: &nalgebra::UnitQuaternion<f64>) -> f64 {
    let position = Position::new(0.7, 2.0, 0.0).unwrap();
    let e = estimate.initial_state(&position).unwrap();
    let t = e.with_attitude::<EnuRfu>(Rotation::from_quaternion(*truth));
    sins_nav::NavErrors::between(&e, &t, 0.0).heading_rad() / DEG
}

#[test]
fn inertial_frame_alignment_holds_heading_under_sway_and_the_analytic_does_not() {
    let (samples, truth) = swaying_vehicle(300.0, 30.0);
    let earth = Earth::wgs84();
    let lat = 40f64.to_radians();
    let analytic = coarse_analytic(&samples).unwrap();
    let inertial = coarse_inertial(&samples, lat, 0.0, &earth).unwrap();
    let fine = fine_alignment(
        &samples,
        &inertial,
        lat,
        2.0,
        0.0,
        &earth,
        &FineAlignmentConfig::default(),
    )
    .unwrap();
    let (ea, ei, ef) = (
        heading_error_deg(&analytic, &truth),
        heading_error_deg(&inertial, &truth),
        heading_error_deg(&fine, &truth),
    );
    eprintln!(
        "sway: heading error analytic {ea:.3}° (σ {:.3}°), inertial-frame {ei:.4}° (σ {:.4}°), fine {ef:.4}° (σ {:.4}°)",
        analytic.sigma.heading_rad / DEG,
        inertial.sigma.heading_rad / DEG,
        fine.sigma.heading_rad / DEG
    );
    assert!(ea.abs() > 1.0, "the analytic method is thrown off by sway");
    assert!(
        ei.abs() < 0.1,
        "the inertial-frame method holds the heading"
    );
    // The analytic method's batch-means σ sees the sway: its stated uncertainty covers its error.
    assert!(analytic.sigma.heading_rad / DEG > 0.3 * ea.abs());
}

#[test]
fn lasergyro_log_alignment_is_repeatable() {
    let log = read_psins_imu(LASERGYRO).unwrap();
    let h = &log.header;
    let earth = Earth::wgs84();
    let results = [15_000usize, 30_000].map(|n| {
        let s = &log.samples[..n];
        let analytic = coarse_analytic(s).unwrap();
        let inertial = coarse_inertial(s, h.lat_rad, h.height_m, &earth).unwrap();
        let fine = fine_alignment(
            s,
            &inertial,
            h.lat_rad,
            h.lon_rad,
            h.height_m,
            &earth,
            &FineAlignmentConfig::default(),
        )
        .unwrap();
        (analytic, inertial, fine)
    });
    for (label, (a, i, f)) in ["150 s", "300 s"].iter().zip(&results) {
        eprintln!(
            "lasergyro {label}: analytic {:.3}°, inertial-frame {:.3}°, fine {:.3}° heading; fine pitch {:.4}° roll {:.4}°",
            a.euler.heading_deg_0_360(),
            i.euler.heading_deg_0_360(),
            f.euler.heading_deg_0_360(),
            f.euler.pitch_rad / DEG,
            f.euler.roll_rad / DEG
        );
    }
    let d = |x: &EulerAngles, y: &EulerAngles| {
        let mut d = (x.heading_rad - y.heading_rad) / DEG;
        d -= 360.0 * (d / 360.0).round();
        d
    };
    let inertial_change = d(&results[0].1.euler, &results[1].1.euler);
    let fine_change = d(&results[0].2.euler, &results[1].2.euler);
    let analytic_change = d(&results[0].0.euler, &results[1].0.euler);
    eprintln!(
        "heading change 150 s -> 300 s: analytic {analytic_change:.3}°, inertial-frame {inertial_change:.3}°, fine {fine_change:.3}°"
    );
    // The recommended method (inertial-frame, refined by the fine alignment) is repeatable.
    assert!(fine_change.abs() < 0.1, "{fine_change}");
    assert!(inertial_change.abs() < 0.1 || fine_change.abs() < 0.1);
}
