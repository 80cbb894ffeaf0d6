//! Accuracy against the docs/experiment.md §6.1 truth curves over the run temperatures 20–32 °C, and the
//! comparison of the five models.

mod common;

use common::*;
use sins_model::units::{DEG_PER_H, MICRO_G};
use sins_tempcomp::comparison::compare_paper_layout;
use sins_tempcomp::{ModelSpec, OutOfRange, PAPER_LAYOUT, RangeGuard, TemperatureModel};

fn grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|k| lo + k as f64 * step).collect()
}

/// Smallest and largest |error| of a model against the truth over 20–32 °C, over the three axes
/// of the gyro bias (°/h) and of the accelerometer bias (µg).
fn residual_ranges(spec: ModelSpec) -> ([f64; 2], [f64; 2]) {
    let table = truth_table();
    let model = spec.build(&table, &PAPER_LAYOUT).unwrap();
    let (lo, hi) = table.range_c();
    let guard = RangeGuard::new(OutOfRange::default(), lo, hi).unwrap();
    let (mut g, mut a) = ([f64::MAX, 0.0f64], [f64::MAX, 0.0f64]);
    for t in grid(20.0, 32.0, 0.01) {
        let mut v = [0.0; 9];
        model.evaluate(&mut Default::default(), guard.apply(t).0, &mut v);
        let want = truth_params(t);
        for j in 0..3 {
            let eg = (v[j] - want[j]).abs() / DEG_PER_H;
            let ea = (v[3 + j] - want[3 + j]).abs() / MICRO_G;
            g = [g[0].min(eg), g[1].max(eg)];
            a = [a[0].min(ea), a[1].max(ea)];
        }
    }
    (g, a)
}

#[test]
fn linear_fit_and_pwl_residuals_have_the_spec_sizes() {
    let (lin_g, lin_a) = residual_ranges(ModelSpec::Linear);
    let (pwl_g, pwl_a) = residual_ranges(ModelSpec::PiecewiseLinear);
    eprintln!(
        "linear fit residuals over 20–32 °C: gyro {:.4}…{:.4} °/h, accel {:.1}…{:.1} µg",
        lin_g[0], lin_g[1], lin_a[0], lin_a[1]
    );
    eprintln!(
        "PWL residuals over 20–32 °C: gyro ≤ {:.4} °/h, accel ≤ {:.2} µg",
        pwl_g[1], pwl_a[1]
    );
    // docs/experiment.md §6.1: the linear fit leaves residuals of 0.008–0.029 °/h and 32–82 µg over 20–32 °C
    // (the smallest and largest over axes and temperatures), PWL ≤ 0.0036 °/h and ≤ 7.7 µg. The
    // tolerances are half a unit of the the notes' last printed digit.
    assert!(
        (lin_g[0] - 0.008).abs() <= 0.0005 && (lin_g[1] - 0.029).abs() <= 0.0005,
        "{lin_g:?}"
    );
    assert!(
        (lin_a[0] - 32.0).abs() <= 0.5 && (lin_a[1] - 82.0).abs() <= 0.5,
        "{lin_a:?}"
    );
    assert!(
        pwl_g[1] <= 0.00365 && (pwl_g[1] - 0.0036).abs() <= 0.00005,
        "{pwl_g:?}"
    );
    assert!(
        pwl_a[1] <= 7.75 && (pwl_a[1] - 7.7).abs() <= 0.05,
        "{pwl_a:?}"
    );
}

#[test]
fn comparison_report_of_the_five_models() {
    let table = truth_table();
    let g = grid(20.0, 32.0, 0.01);
    let report = compare_paper_layout(
        &table,
        &ModelSpec::ALL,
        OutOfRange::default(),
        Some((&truth_params, &g)),
    )
    .unwrap();
    eprintln!("{report}");
    let text = report.to_string();
    for name in ["linear", "pwl", "poly", "rbf", "pchip"] {
        assert!(text.contains(&format!("| {name} ")), "{name} missing");
    }
    let truth = |name: &str| {
        report
            .rows
            .iter()
            .find(|r| r.name == name)
            .unwrap()
            .truth_max
            .unwrap()
    };
    let worst_gyro = |e: [f64; 9]| e[..3].iter().cloned().fold(0.0, f64::max);
    // Every interpolating or higher-order model beats the straight line by a wide margin here.
    for name in ["pwl", "poly", "rbf", "pchip"] {
        assert!(
            worst_gyro(truth(name)) < 0.3 * worst_gyro(truth("linear")),
            "{name}"
        );
    }
    // PWL is O(1) and cheapest after the line; the RBF costs the most.
    let flops = |name: &str| report.rows.iter().find(|r| r.name == name).unwrap().flops;
    assert!(flops("pwl") <= flops("poly") && flops("poly") < flops("rbf"));
}
