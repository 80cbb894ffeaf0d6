//! Simulated sessions: noise-free recovery through the four-direction and 24-point plans, the
//! non-integer window (docs/calibration.md §2.9.3), table tilt (§2.9.4), fixture placement (§2.9.6), time budgets
//! (§5.3) and the node table of a temperature session.

mod common;

use common::*;
use nalgebra::Vector3;
use sins_calib::{
    InputModel, Knowledge, LeverArms, Plan, PointMeans, RunMeans, SolveOptions, TableGeometry,
    TimeAssumptions, calibrate_session,
};
use sins_calib::{RunTruth, SimulationConfig};
use sins_model::reference::example_imu;
use sins_model::units::{ARCSEC, DEG, DEG_PER_H, MICRO_G};

/// The T2 tolerances for values computed from data (docs/calibration.md §2.10).
fn assert_within_t2(name: &str, errors: [f64; 6]) {
    let [sg, eg, bg, sa, ea, ba] = errors;
    assert!(sg <= 1e-11 && sa <= 1e-11, "{name}: ΔS {sg:e} {sa:e}");
    assert!(eg <= 1e-12 && ea <= 1e-12, "{name}: ΔE {eg:e} {ea:e}");
    assert!(bg <= 1e-13, "{name}: ΔG_b {bg:e}");
    assert!(ba <= 1e-11, "{name}: ΔA_b {ba:e}");
}

#[test]
fn noise_free_four_direction_session_recovers_all_24_coefficients() {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let means = simulated_means(&plan, &site, &truth, &SimulationConfig::default(), &[], 7);
    let cal = plan
        .solve(&means, &site, &nothing_known(), &SolveOptions::default())
        .unwrap();
    let errors = max_errors(&cal.model, &truth);
    assert_within_t2("four-direction", errors);
    assert_eq!(cal.gyro.rank, 4);
    // cond(X) of the gyro design: 16 at w = 0.1746 rad/s (docs/calibration.md §2.2).
    assert!(
        (cal.gyro.condition_number - 16.0).abs() < 0.5,
        "cond = {}",
        cal.gyro.condition_number
    );
    eprintln!("four-direction noise-free errors [S_g, E_g, b_g, S_a, E_a, b_a]: {errors:?}");
}

#[test]
fn noise_free_hybrid_24_session_recovers_all_24_coefficients() {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::hybrid_24(150.0, 0.0, RATE, 17.0).unwrap();
    assert_eq!(plan.runs.len(), 30);
    let means = simulated_means(&plan, &site, &truth, &SimulationConfig::default(), &[], 8);
    let cal = plan
        .solve(&means, &site, &nothing_known(), &SolveOptions::default())
        .unwrap();
    let errors = max_errors(&cal.model, &truth);
    assert_within_t2("24-point hybrid", errors);
    eprintln!("24-point noise-free errors: {errors:?}");
    // The six-direction plan too.
    let plan = Plan::six_direction(RATE, 25.0).unwrap();
    let means = simulated_means(&plan, &site, &truth, &SimulationConfig::default(), &[], 9);
    let cal = plan
        .solve(&means, &site, &nothing_known(), &SolveOptions::default())
        .unwrap();
    assert_within_t2("six-direction", max_errors(&cal.model, &truth));
}

/// docs/calibration.md §2.9.3: over a non-integer window the whole-revolution mean leaks the horizontal Earth
/// rate into the bias, `Ω_N (cos θ_s − cos θ_e)/Δθ` for the x gyro; the exact mean removes it.
#[test]
fn non_integer_window_leaks_into_the_naive_mean_only() {
    let (site, truth) = (site(), example_imu());
    let excess = 1.0 * DEG;
    let theta_s = 90.0 * DEG;
    let mut plan = Plan::four_direction(RATE, 2.0 + excess / (2.0 * std::f64::consts::PI)).unwrap();
    for p in &mut plan.runs {
        p.run = p.run.with_start_angle(theta_s);
    }
    // Means over the whole recorded window, not cut to whole revolutions.
    let means: Vec<RunMeans> = plan
        .runs
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let samples = sins_calib::simulate_run(
                &p.run,
                &site,
                &truth,
                &SimulationConfig::default(),
                &RunTruth::default(),
                i as u64,
            )
            .unwrap();
            sins_calib::means_from_increments("w", &samples, sins_calib::WindowSelection::All)
                .unwrap()
                .means
        })
        .collect();
    let dtheta = 4.0 * std::f64::consts::PI + excess;
    let predicted = site.earth_rate_north() * (theta_s.cos() - (theta_s + dtheta).cos()) / dtheta;
    let naive = Knowledge {
        input_model: InputModel::WholeRevolutions,
        ..Knowledge::default()
    };
    let cal = plan
        .solve(&means, &site, &naive, &SolveOptions::default())
        .unwrap();
    let leak = cal.model.gyro.bias().x - truth.gyro.bias().x;
    // 1° over 2 revolutions at 40°: up to 0.016 °/h (docs/calibration.md §2.9.3); with θ_s = 90° the leak is the maximum.
    assert!(
        (leak / DEG_PER_H - 0.016).abs() < 0.001,
        "leak {} °/h",
        leak / DEG_PER_H
    );
    assert!(
        (leak / predicted - 1.0).abs() < 1e-3,
        "leak {leak:e} vs predicted {predicted:e}"
    );
    let exact = plan
        .solve(&means, &site, &nothing_known(), &SolveOptions::default())
        .unwrap();
    let err = (exact.model.gyro.bias() - truth.gyro.bias()).norm();
    assert!(
        err < 1e-6 * DEG_PER_H,
        "exact mean leaves {} °/h",
        err / DEG_PER_H
    );
    assert_within_t2(
        "exact mean, non-integer window",
        max_errors(&exact.model, &truth),
    );
}

/// docs/calibration.md §2.9.4: a (30″, −20″) base tilt. Rotation runs are first-order immune; a single-heading
/// static six-position test is not; four headings (the 24-point plan) cancel it.
#[test]
fn tilt_immunity_of_rotation_and_its_absence_in_static_positions() {
    let (site, truth) = (site(), example_imu());
    let tilted = TableGeometry {
        tilt_east_rad: 30.0 * ARCSEC,
        tilt_north_rad: -20.0 * ARCSEC,
    };
    let solve = |plan: &Plan| {
        let means: Vec<RunMeans> = plan
            .runs
            .iter()
            .map(|p| analytic_means(&truth, &p.run, &site, &tilted, &LeverArms::zero()))
            .collect();
        plan.solve(&means, &site, &nothing_known(), &SolveOptions::default())
            .unwrap()
    };
    let four = solve(&Plan::four_direction(RATE, 25.0).unwrap());
    let dgb = (four.model.gyro.bias() - truth.gyro.bias()).abs().max() / DEG_PER_H;
    let dab = (four.model.accel.bias() - truth.accel.bias()).abs().max() / MICRO_G;
    let dkg = (four.gyro.k - truth.gyro.k()).abs().max();
    let dka = (four.accel.k - truth.accel.k()).abs().max();
    eprintln!(
        "tilt, four-direction: ΔG_b {dgb:e} °/h, ΔA_b {dab:e} µg, ΔK_g {dkg:e}, ΔK_a {dka:e}"
    );
    assert!(dgb < 1e-11, "ΔG_b = {dgb:e} °/h");
    assert!(dab < 1e-10, "ΔA_b = {dab:e} µg");
    assert!(
        (dkg - 4.7e-8).abs() < 0.2e-8,
        "ΔK_g = {dkg:e} (notes: 4.7e-8)"
    );
    // A real tilt is a rotation: the axial gravity is g cos|δ|, so K_a changes by the second-order
    // |δ|²/2 = 1.5e-8 (docs/calibration.md §2.9.4 states "−g|δ|²/2" for the axial gravity but "< 1e-14" for K_a;
    // the latter holds only for the first-order, non-orthogonal tilt matrix I + [δ×]).
    let half_delta2 = 0.5 * ((30.0 * ARCSEC).powi(2) + (20.0 * ARCSEC).powi(2));
    assert!(
        (dka / half_delta2 - 1.0).abs() < 0.02,
        "ΔK_a = {dka:e}, |δ|²/2 = {half_delta2:e}"
    );

    let six = solve(&Plan::static_six_position(150.0, 0.0).unwrap());
    let dab = (six.model.accel.bias() - truth.accel.bias()).abs().max() / MICRO_G;
    let dka = (six.accel.k - truth.accel.k()).abs().max();
    eprintln!("tilt, static six-position: ΔA_b {dab} µg, ΔK_a {dka:e}");
    // At table angle 0, X_t = East: every accelerometer is along X_t in two opposite faces (x in
    // ±z, y in ±x, z in ±y), where it reads the horizontal gravity f_E = −g δ_N; the bias is the
    // mean of the six, so each bias is off by f_E/3 = g·20″/3 = 32.3 µg. The misalignments take
    // the other horizontal component, δ_E = 30″ = 1.45e-4. (docs/calibration.md §2.9.4 quotes 45 µg and 1.1e-4,
    // which this face table and heading do not give; both figures depend on the table heading.)
    let f_east = -site.gravity_mps2 * (-20.0 * ARCSEC);
    let db = (six.model.accel.bias() - truth.accel.bias()) / (f_east / 3.0);
    assert!(
        db.iter().all(|d| (d - 1.0).abs() < 0.01),
        "ΔA_b / (f_E/3) = {db:?}"
    );
    assert!((dab - 32.3).abs() < 0.1, "ΔA_b = {dab} µg");
    assert!((dka / (30.0 * ARCSEC) - 1.0).abs() < 0.01, "ΔK_a = {dka:e}");

    let hybrid = solve(&Plan::hybrid_24(150.0, 0.0, RATE, 17.0).unwrap());
    let dab = (hybrid.model.accel.bias() - truth.accel.bias()).abs().max() / MICRO_G;
    assert!(dab < 0.01, "four headings cancel the tilt: ΔA_b = {dab} µg");
}

/// docs/calibration.md §2.9.6: a placement error ε_m per direction perturbs the true input to
/// `x (u_m + δu_m)` with `δu_m = (R(ε_m)ᵀ − I) u_m`. Linearising (8): the misalignments move by
/// about ε, and — because the bias comes from the ±z pair — the bias by `K x (δu_3 + δu_4)/2` and
/// the x, y columns of K by `K δu_m − δb/x`: first order unless the ±z seating errors cancel.
#[test]
fn fixture_placement_error_follows_the_linearised_solution() {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let eps = 5.0 * ARCSEC;
    let placements: Vec<Vector3<f64>> = (0..4)
        .map(|m| Vector3::new(eps, -eps, 0.5 * eps) * (1.0 + m as f64 * 0.1))
        .collect();
    let truths: Vec<RunTruth> = placements
        .iter()
        .map(|&p| RunTruth {
            placement_error_rad: p,
            ..RunTruth::default()
        })
        .collect();
    let means = simulated_means(
        &plan,
        &site,
        &truth,
        &SimulationConfig::default(),
        &truths,
        3,
    );
    let cal = plan
        .solve(&means, &site, &nothing_known(), &SolveOptions::default())
        .unwrap();
    let du: Vec<Vector3<f64>> = plan
        .runs
        .iter()
        .zip(&placements)
        .map(|(p, e)| {
            let u = p.run.orientation.up_in_body();
            (sins_model::rotation::dcm_from_rotation_vector(e).transpose()
                - nalgebra::Matrix3::identity())
                * u
        })
        .collect();
    let w = RATE + site.earth_rate_up();
    for (name, fit, model, x) in [
        ("gyro", &cal.gyro, &truth.gyro, w),
        ("accel", &cal.accel, &truth.accel, site.gravity_mps2),
    ] {
        let k = model.k();
        let db = k * (du[2] + du[3]) * (x / 2.0);
        let dk = nalgebra::Matrix3::from_columns(&[
            k * du[0] - db / x,
            k * du[1] - db / x,
            k * (du[2] - du[3]) / 2.0,
        ]);
        let bias_err = fit.bias - model.bias() - db;
        let k_err = fit.k - k - dk;
        // Second-order remainder: ε² relative to the first-order terms of size ε.
        assert!(
            bias_err.norm() < 1e-3 * db.norm(),
            "{name}: bias {:e} vs predicted shift {:e}",
            bias_err.norm(),
            db.norm()
        );
        assert!(
            k_err.abs().max() < 1e-3 * dk.abs().max(),
            "{name}: K {:e} vs {:e}",
            k_err.abs().max(),
            dk.abs().max()
        );
    }
    // The ±z seating errors differ by 0.1 ε here: the gyro bias moves by ~w·0.07ε, 0.04 °/h.
    let shift = (cal.model.gyro.bias() - truth.gyro.bias()).norm() / DEG_PER_H;
    eprintln!("placement 5″ (±z differing by 0.5″): gyro bias shift {shift:.4} °/h");
    assert!(shift > 0.01);
}

#[test]
fn time_budgets_reproduce_the_three_hour_versus_ninety_minute_claim() {
    let a = TimeAssumptions::default();
    let four = Plan::four_direction(RATE, 25.0).unwrap().time_budget(&a);
    let hybrid = Plan::hybrid_24(150.0, 0.0, RATE, 17.0)
        .unwrap()
        .time_budget(&a);
    let six = Plan::static_six_position(150.0, 0.0)
        .unwrap()
        .time_budget(&a);
    // Four directions: 4 × 900 s of data, 4 × 60 s spin-up, 4 face changes of 300 s.
    assert_eq!((four.face_changes, four.heading_changes), (4, 0));
    assert!(
        (four.data_s - 3600.0).abs() < 1e-9 && four.spin_up_s == 240.0 && four.handling_s == 1200.0
    );
    assert!((four.total_s() - 5040.0).abs() < 1e-9);
    // 24-point: 24 × 150 s static + 6 × 17 rev at 10 °/s, 6 faces, 18 heading changes, 6 spin-ups.
    assert_eq!((hybrid.face_changes, hybrid.heading_changes), (6, 18));
    assert!(
        (hybrid.total_s() - (3600.0 + 6.0 * 612.0 + 6.0 * 60.0 + 6.0 * 300.0 + 18.0 * 30.0)).abs()
            < 1e-6
    );
    let hours = |s: f64| s / 3600.0;
    eprintln!(
        "time per temperature point (without soak): four-direction {:.2} h, 24-point hybrid {:.2} h, static six-position {:.2} h",
        hours(four.total_s()),
        hours(hybrid.total_s()),
        hours(six.total_s())
    );
    assert!(
        (1.2..=1.6).contains(&hours(four.total_s())),
        "paper: about 1.5 h"
    );
    assert!(
        (2.5..=3.0).contains(&hours(hybrid.total_s())),
        "paper: about 3 h"
    );
    assert!(hybrid.total_s() / four.total_s() > 1.8);
}

#[test]
fn a_temperature_session_gives_a_sorted_node_table_at_sensor_temperatures() {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let mut points = Vec::new();
    for (k, chamber) in [20.0, -10.0, 40.0].into_iter().enumerate() {
        // Self-heating: the sensors read 12 °C above the chamber, a little different per run.
        let truths: Vec<RunTruth> = (0..4)
            .map(|m| RunTruth {
                temperature: sins_model::SensorTemperature::Imu(sins_model::Celsius(
                    chamber + 12.0 + 0.1 * m as f64,
                )),
                ..RunTruth::default()
            })
            .collect();
        let means = simulated_means(
            &plan,
            &site,
            &truth,
            &SimulationConfig::default(),
            &truths,
            k as u64,
        );
        points.push(PointMeans {
            means,
            temperature_c: Some(chamber),
        });
    }
    let table = calibrate_session(
        &plan,
        &points,
        &site,
        &nothing_known(),
        &SolveOptions::default(),
    )
    .unwrap();
    let temps: Vec<f64> = table.nodes.iter().map(|n| n.node.temperature.0).collect();
    // Mean sensor temperature of the runs, not the chamber set point, sorted.
    for (t, expected) in temps.iter().zip([2.15, 32.15, 52.15]) {
        assert!((t - expected).abs() < 1e-9, "{temps:?}");
    }
    assert_within_t2("node", max_errors(&table.nodes[0].node.model, &truth));
    let json = sins_io::node_table_json(&table);
    let back = sins_io::parse_calibration_table(&json, "node table").unwrap();
    assert_eq!(back, table);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["nodes"][0]["gyro"]["misalignment"][1][1], 0.0);
    assert!(v["nodes"][0]["report"]["gyro"]["condition_number"].is_number());
}

/// docs/calibration.md §2.9.2: with pulse outputs (remainder carried) the cumulative-count mean is off by at
/// most one pulse per window; the encoder window gives the same means as the rate window.
#[test]
fn quantized_pulses_and_encoder_windows() {
    use sins_calib::simulate_run;
    use sins_calib::{Run, UpAxis, WindowSelection, means_from_increments};
    let (site, truth) = (site(), example_imu());
    let run = Run::rotating(UpAxis::PlusY, -RATE, 3.0)
        .unwrap()
        .with_start_angle(0.7);
    let q_gyro = Vector3::repeat(1.0 * ARCSEC);
    let q_accel = Vector3::repeat(1e-4);
    let plain = simulate_run(
        &run,
        &site,
        &truth,
        &SimulationConfig::default(),
        &RunTruth::default(),
        0,
    )
    .unwrap();
    let config = SimulationConfig {
        gyro_quantum_rad: Some(q_gyro),
        accel_quantum_mps: Some(q_accel),
        ..SimulationConfig::default()
    };
    let pulses = simulate_run(&run, &site, &truth, &config, &RunTruth::default(), 0).unwrap();
    // Every quantized increment is a whole number of pulses.
    assert!(pulses.iter().all(|s| {
        s.gyro
            .iter()
            .all(|v| (v / q_gyro.x - (v / q_gyro.x).round()).abs() < 1e-6)
    }));
    let sel = WindowSelection::WholeRevolutions {
        table_rate_rad_s: -RATE,
    };
    let a = means_from_increments("plain", &plain, sel).unwrap();
    let b = means_from_increments("pulses", &pulses, sel).unwrap();
    let t = a.means.duration_s;
    assert!((a.means.gyro() - b.means.gyro()).abs().max() <= 0.5 * q_gyro.x / t * 1.0001);
    assert!((a.means.accel() - b.means.accel()).abs().max() <= 0.5 * q_accel.x / t * 1.0001);
    // The encoder gives the table angle at the end of each sample.
    let angles: Vec<f64> = (1..=plain.len())
        .map(|k| run.start_angle_rad - RATE * k as f64 * 0.01)
        .collect();
    let c = means_from_increments(
        "encoder",
        &plain,
        WindowSelection::WholeRevolutionsByAngle {
            start_angle_rad: run.start_angle_rad,
            angles_rad: &angles,
        },
    )
    .unwrap();
    assert_eq!((c.samples_used, c.revolutions), (a.samples_used, 3));
    assert_eq!(c.means.gyro_mean_rad_s, a.means.gyro_mean_rad_s);
    assert!((c.table_angle_rad.unwrap() - a.table_angle_rad.unwrap()).abs() < 1e-12);
}
