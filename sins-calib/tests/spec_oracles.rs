//! docs/calibration.md §2.10 test vectors T1 to T6.

mod common;

use common::*;
use nalgebra::Vector3;
use sins_calib::{
    Error, InputModel, Knowledge, LeverArms, Observation, Plan, Run, SolveOptions, TableGeometry,
    UpAxis, WindowSelection, calibrate, closed_form_four_direction, means_from_increments,
};
use sins_calib::{RunTruth, SimulationConfig, simulate_run};
use sins_model::reference::example_imu;
use sins_model::reference::{EXAMPLE_ACCEL_MEANS as ACCEL_MEANS, EXAMPLE_GYRO_MEANS as GYRO_MEANS};
use sins_model::units::{MICRO_G, PPM};

fn four_direction_runs(revolutions: f64) -> Vec<Run> {
    UpAxis::FOUR_DIRECTIONS
        .iter()
        .map(|&u| Run::rotating(u, RATE, revolutions).unwrap())
        .collect()
}

/// T1: the forward model reproduces the mean-output tables to a relative 1e-12.
#[test]
fn t1_forward_model_reproduces_tables() {
    let (site, model) = (site(), example_imu());
    let w = 0.17457979801208;
    for (m, run) in four_direction_runs(25.0).iter().enumerate() {
        let exact = run.mean_inputs(
            &site,
            &TableGeometry::level(),
            &LeverArms::zero(),
            InputModel::Exact,
        );
        let ideal = run.mean_inputs(
            &site,
            &TableGeometry::level(),
            &LeverArms::zero(),
            InputModel::WholeRevolutions,
        );
        // Whole revolutions: the exact mean is the ideal one w u, g u (docs/calibration.md §2.4) to rounding.
        assert!(
            (exact.angular - ideal.angular).norm() < 1e-17,
            "{:e}",
            (exact.angular - ideal.angular).norm()
        );
        assert!((exact.specific_force - ideal.specific_force).norm() < 1e-15);
        assert!((ideal.angular.norm() - w).abs() < 1e-14);
        let g = model.gyro.measure_rate(&exact.angular);
        let a = model.accel.measure_rate(&exact.specific_force);
        for i in 0..3 {
            assert!(
                (g[i] - GYRO_MEANS[m][i]).abs() <= 1e-12 * w,
                "dir {m} gyro {i}: {} vs {}",
                g[i],
                GYRO_MEANS[m][i]
            );
            assert!(
                (a[i] - ACCEL_MEANS[m][i]).abs() <= 1e-12 * 9.8,
                "dir {m} accel {i}"
            );
        }
    }
}

fn observations(gyro: &[Vector3<f64>; 4], accel: &[Vector3<f64>; 4]) -> Vec<Observation> {
    let site = site();
    four_direction_runs(25.0)
        .iter()
        .enumerate()
        .map(|(m, run)| {
            let means = sins_calib::RunMeans::new(gyro[m], accel[m], run.duration_s);
            Observation::from_run(
                run,
                &means,
                &site,
                &TableGeometry::level(),
                &LeverArms::zero(),
                InputModel::Exact,
            )
        })
        .collect()
}

/// T2: solving (8), and the least squares, recover the true coefficients.
#[test]
fn t2_solution_recovers_truth() {
    let (site, truth) = (site(), example_imu());
    let w = 10f64.to_radians() + sins_model::earth::EARTH_RATE * site.lat_rad.sin();
    let g = site.gravity_mps2;
    // From full-precision forward-model outputs.
    let runs = four_direction_runs(25.0);
    let gm: [Vector3<f64>; 4] = core::array::from_fn(|m| {
        truth
            .gyro
            .measure_rate(&(runs[m].orientation.up_in_body() * w))
    });
    let am: [Vector3<f64>; 4] = core::array::from_fn(|m| {
        truth
            .accel
            .measure_rate(&(runs[m].orientation.up_in_body() * g))
    });
    let closed = closed_form_four_direction(&gm, &am, w, g).unwrap();
    let ls = calibrate(&observations(&gm, &am), &SolveOptions::default()).unwrap();
    for (name, model) in [("closed form", closed), ("least squares", ls.model)] {
        let [sg, eg, bg, sa, ea, ba] = max_errors(&model, &truth);
        // The reference reaches S 2e-16, E 1e-16 rad, G_b 6e-18 rad/s, A_b 6e-16 m/s².
        assert!(sg <= 1e-15 && sa <= 1e-15, "{name}: S errors {sg:e} {sa:e}");
        assert!(eg <= 1e-15 && ea <= 1e-15, "{name}: E errors {eg:e} {ea:e}");
        assert!(
            bg <= 1e-15 * 1e-2 && ba <= 1e-15,
            "{name}: bias errors {bg:e} {ba:e}"
        );
    }
    // From the 13-digit table values.
    let gm = GYRO_MEANS.map(Vector3::from);
    let am = ACCEL_MEANS.map(Vector3::from);
    let closed = closed_form_four_direction(&gm, &am, w, g).unwrap();
    let ls = calibrate(&observations(&gm, &am), &SolveOptions::default()).unwrap();
    for (name, model) in [("closed form", closed), ("least squares", ls.model)] {
        let [sg, eg, bg, sa, ea, ba] = max_errors(&model, &truth);
        assert!(sg <= 1e-11 && sa <= 1e-11, "{name}: {sg:e} {sa:e}");
        assert!(eg <= 1e-12 && ea <= 1e-12, "{name}: {eg:e} {ea:e}");
        assert!(bg <= 1e-13, "{name}: {bg:e}");
        assert!(ba <= 1e-11, "{name}: {ba:e}");
    }
    // The closed form and the least squares agree with each other to rounding.
    let closed = closed_form_four_direction(&gm, &am, w, g).unwrap();
    let ls = calibrate(&observations(&gm, &am), &SolveOptions::default())
        .unwrap()
        .model;
    let diff = max_errors(&closed, &ls);
    assert!(diff.iter().all(|&d| d < 1e-14), "{diff:?}");
}

/// T3: exact 100 Hz increments over exactly two revolutions from θ0 = 0.3 rad.
#[test]
fn t3_pulse_domain() {
    let (site, model) = (site(), example_imu());
    for (m, run) in four_direction_runs(2.0).iter().enumerate() {
        let run = run.with_start_angle(0.3);
        let samples = simulate_run(
            &run,
            &site,
            &model,
            &SimulationConfig::default(),
            &RunTruth::default(),
            0,
        )
        .unwrap();
        assert_eq!(samples.len(), 7200);
        assert_eq!(samples.last().unwrap().time_ns, 72_000_000_000);
        if m == 0 {
            // The the notes print nine significant digits.
            let expected = [1.74583338e-03, 2.32896328e-07, 4.83321294e-07];
            for i in 0..3 {
                assert!(
                    (samples[0].gyro[i] - expected[i]).abs() <= 5e-9 * expected[i].abs(),
                    "{i}: {:e}",
                    samples[0].gyro[i]
                );
            }
        }
        let w = means_from_increments(
            "t3",
            &samples,
            WindowSelection::WholeRevolutions {
                table_rate_rad_s: RATE,
            },
        )
        .unwrap();
        assert_eq!(w.samples_used, 7200);
        assert_eq!(w.revolutions, 2);
        for i in 0..3 {
            assert!(
                (w.means.gyro()[i] - GYRO_MEANS[m][i]).abs() <= 1e-12 * 0.1746,
                "dir {m} gyro {i}"
            );
            assert!(
                (w.means.accel()[i] - ACCEL_MEANS[m][i]).abs() <= 1e-12 * 9.8,
                "dir {m} accel {i}"
            );
        }
    }
}

/// T4: instantaneous inputs and outputs, direction 1, θ0 = 0, t = 1 s.
#[test]
fn t4_instantaneous_values() {
    let (site, model) = (site(), example_imu());
    let run = Run::rotating(UpAxis::PlusX, RATE, 25.0).unwrap();
    let (w, f) = run.inputs_at(1.0, &site, &TableGeometry::level());
    let close = |a: f64, b: f64| (a - b).abs() <= 5e-9 * b.abs().max(1e-300);
    let w_expected = [1.74579798e-01, 9.70013357e-06, 5.50121911e-05];
    for i in 0..3 {
        assert!(close(w[i], w_expected[i]), "ω[{i}] = {:e}", w[i]);
    }
    assert!(close(f.x, 9.80169686) && f.y == 0.0 && f.z == 0.0, "{f:?}");
    let g = model.gyro.measure_rate(&w);
    let g_expected = [1.74583337e-01, 1.64353958e-05, 4.99927358e-05];
    for i in 0..3 {
        assert!(close(g[i], g_expected[i]), "G[{i}] = {:e}", g[i]);
    }
}

/// T5: x-up, y-up, z-up alone cannot separate biases from scale factors.
#[test]
fn t5_three_directions_are_rank_deficient() {
    let site = site();
    let plan = Plan::rotating(&[UpAxis::PlusX, UpAxis::PlusY, UpAxis::PlusZ], RATE, 25.0).unwrap();
    let model = example_imu();
    let means: Vec<_> = plan
        .runs
        .iter()
        .map(|p| {
            analytic_means(
                &model,
                &p.run,
                &site,
                &TableGeometry::level(),
                &LeverArms::zero(),
            )
        })
        .collect();
    match plan.solve(
        &means,
        &site,
        &Knowledge::default(),
        &SolveOptions::default(),
    ) {
        Err(Error::RankDeficient {
            triad: "gyro",
            rank: 3,
            inseparable,
        }) => {
            assert_eq!(inseparable.len(), 4, "{inseparable:?}");
            assert!(inseparable.contains(&"the bias"));
        }
        other => panic!("expected a rank error, got {other:?}"),
    }
    let err = plan
        .solve(
            &means,
            &site,
            &Knowledge::default(),
            &SolveOptions::default(),
        )
        .unwrap_err();
    assert!(err.to_string().contains("cannot separate"), "{err}");
}

/// T6: accelerometer size effect, 3 cm along each sensor's own axis at 10 °/s.
#[test]
fn t6_size_effect() {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let config = SimulationConfig {
        lever_arms: LeverArms::along_own_axes(0.03),
        ..SimulationConfig::default()
    };
    let means = simulated_means(&plan, &site, &truth, &config, &[], 1);
    let cal = plan
        .solve(
            &means,
            &site,
            &Knowledge::default(),
            &SolveOptions::default(),
        )
        .unwrap();
    let db = (cal.model.accel.bias() - truth.accel.bias()) / MICRO_G;
    let ds = (cal.model.accel.scale() - truth.accel.scale()) / PPM;
    assert!(
        (db.x + 93.2).abs() < 0.05 && (db.y + 93.2).abs() < 0.05,
        "ΔA_b = {db:?} µg"
    );
    assert!(db.z.abs() < 0.05, "ΔA_bz = {} µg", db.z);
    assert!(
        (ds.x - 93.3).abs() < 0.05 && (ds.y - 93.3).abs() < 0.05,
        "ΔS_a = {ds:?} ppm"
    );
    // The z accelerometer's misalignments get −Ω² r_zz / g.
    let expected_m = -(RATE * RATE) * 0.03 / site.gravity_mps2;
    let dm = cal.model.accel.misalignment() - truth.accel.misalignment();
    assert!(
        (dm[(2, 0)] - expected_m).abs() < 1e-3 * expected_m.abs()
            && (dm[(2, 1)] - expected_m).abs() < 1e-3 * expected_m.abs()
    );
    // Known lever arms remove the effect.
    let knowledge = Knowledge {
        lever_arms: LeverArms::along_own_axes(0.03),
        ..Knowledge::default()
    };
    let cal = plan
        .solve(&means, &site, &knowledge, &SolveOptions::default())
        .unwrap();
    let [_, _, _, sa, ea, ba] = max_errors(&cal.model, &truth);
    assert!(
        sa < 1e-12 && ea < 1e-12 && ba < 1e-12 * 9.8,
        "with lever arms: {sa:e} {ea:e} {ba:e}"
    );
}
