//! The error budget against Monte Carlo (docs/budget.md §9.6).
//!
//! The Monte Carlo here is the Table 1 machinery (truth sensor at the run temperature, the
//! seed's white noise, the temperature model, the analytic alignment and the strapdown
//! navigator with the height held) with one change that makes 200 seeds affordable in a test:
//! each seed's node errors are drawn from the calibration covariance the budget uses, instead
//! of simulating the calibration runs (`budget --check-seeds N` runs the full experiment, with
//! simulated calibrations). The runs use a 25 Hz IMU (the budget does not depend on the rate;
//! at 25 Hz the navigator's own error on this route is 6 cm).
//!
//! Checked for the four-direction plan with the piecewise-linear and the linear models, on the
//! vehicle and the static runs: the predicted standard deviations of the final north and east
//! errors within 10% of the Monte Carlo's and the predicted means within 10% (or 0.2 sigma where
//! the mean is near zero); with every error scaled by 10 the prediction scales by 10 and the
//! Monte Carlo, on the same draws, follows: its standard deviations within the same 10% band,
//! its mean error vector ten times larger to within 5% of its length (at the linear fit's 18 nmi
//! the navigation equations are no longer linear to better than a few per cent: 2.6% measured).

use nalgebra::{SMatrix, SVector};
use sins_benches::budget::{NodeStatistics, node_statistics, predict_all};
use sins_benches::experiment::{
    CaseKey, ExperimentConfig, PlanKind, ScenarioKind, navigate, plans, raw_samples, scenarios,
};
use sins_model::reference::ThermalTruth;
use sins_model::{Celsius, ImuModel, TemperatureNode, TriadModel};
use sins_tempcomp::{CloseNodes, ModelSpec, NodeTable, OutOfRange, ParameterSet};

const MODELS: [ModelSpec; 2] = [ModelSpec::PiecewiseLinear, ModelSpec::Linear];

fn config(scale: f64) -> ExperimentConfig {
    let base = ExperimentConfig::default();
    ExperimentConfig {
        imu_rate_hz: 25.0,
        nl: base.nl * scale,
        arw_deg_per_sqrt_h: base.arw_deg_per_sqrt_h * scale,
        vrw_ug_per_sqrt_hz: base.vrw_ug_per_sqrt_hz * scale,
        ..base
    }
}

fn config_at_unit_noise() -> ExperimentConfig {
    config(1.0)
}

/// A square root of a (possibly singular) covariance.
fn sqrt_psd(c: &SMatrix<f64, 24, 24>) -> SMatrix<f64, 24, 24> {
    let eig = c.symmetric_eigen();
    let d = eig.eigenvalues.map(|l| l.max(0.0).sqrt());
    eig.eigenvectors * SMatrix::<f64, 24, 24>::from_diagonal(&d)
}

/// Standard normal draws, seeded (Box-Muller on a SplitMix64 stream).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// One seed: node errors drawn from the statistics (scaled draws `scale`), the run, the final
/// signed `(north, east)` error of each scenario and model.
fn run_seed(
    config: &ExperimentConfig,
    truth: &ThermalTruth,
    nodes: &NodeStatistics,
    roots: &[SMatrix<f64, 24, 24>],
    scenarios: &[sins_benches::experiment::Scenario; 2],
    seed: u64,
) -> Vec<(ScenarioKind, ModelSpec, f64, f64)> {
    let mut normal = Normal(seed.wrapping_mul(7919));
    let drawn: Vec<TemperatureNode> = nodes
        .temperatures_c
        .iter()
        .zip(roots)
        .map(|(&t, root)| {
            let z = SVector::<f64, 24>::from_fn(|_, _| normal.next());
            let e = root * z;
            let mut p = truth.model_at(t).unwrap().params();
            for j in 0..24 {
                p[j] += e[j];
            }
            TemperatureNode::new(
                Celsius(t),
                ImuModel::new(
                    TriadModel::from_params(&core::array::from_fn(|j| p[j])).unwrap(),
                    TriadModel::from_params(&core::array::from_fn(|j| p[12 + j])).unwrap(),
                ),
            )
        })
        .collect();
    let table = NodeTable::new(&drawn, ParameterSet::PAPER, CloseNodes::Merge).unwrap();
    let mut out = Vec::new();
    for (k, scenario) in scenarios.iter().enumerate() {
        let raw = raw_samples(config, truth, scenario, seed, 1_000_000 + k as u64).unwrap();
        for spec in MODELS {
            let comp = spec.compensator(&table, OutOfRange::default()).unwrap();
            let track = navigate(config, scenario, &raw, comp).unwrap();
            out.push((scenario.kind, spec, track.last.north_m, track.last.east_m));
        }
    }
    out
}

/// `(mean, standard deviation)` of the values.
fn stats(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

/// The Monte Carlo of `seeds` seeds at error scale `scale`: per (scenario, model) the final
/// north and east errors of every seed.
fn monte_carlo(scale: f64, seeds: u64) -> Vec<(ScenarioKind, ModelSpec, Vec<f64>, Vec<f64>)> {
    let config = config(scale);
    let truth = ThermalTruth::new(config.nl);
    let plan = plans(&config).unwrap()[0].1.clone();
    // The node covariance at scale 1, its square root scaled: the same normal draws give node
    // errors exactly `scale` times larger (the covariance at `scale` is `scale²` times this).
    let unit = config_at_unit_noise();
    let nodes = node_statistics(&plan, &ThermalTruth::new(unit.nl), &unit).unwrap();
    let roots: Vec<_> = nodes
        .covariances
        .iter()
        .map(|c| sqrt_psd(c) * scale)
        .collect();
    let scenarios = scenarios(&config).unwrap();
    let all: Vec<u64> = (1..=seeds).collect();
    let (a, b) = all.split_at(all.len() / 2);
    let work = |seeds: &[u64]| -> Vec<Vec<(ScenarioKind, ModelSpec, f64, f64)>> {
        seeds
            .iter()
            .map(|&s| run_seed(&config, &truth, &nodes, &roots, &scenarios, s))
            .collect()
    };
    let results = std::thread::scope(|s| {
        let second = s.spawn(|| work(b));
        let mut r = work(a);
        r.extend(second.join().unwrap());
        r
    });
    let mut out = Vec::new();
    for (i, (kind, spec, _, _)) in results[0].iter().enumerate() {
        let north: Vec<f64> = results.iter().map(|r| r[i].2).collect();
        let east: Vec<f64> = results.iter().map(|r| r[i].3).collect();
        out.push((*kind, *spec, north, east));
    }
    out
}

#[test]
fn prediction_matches_monte_carlo_and_scales_linearly() {
    let base = monte_carlo(1.0, 200);
    let prediction = predict_all(&config(1.0), &[PlanKind::FourDirection], &MODELS, 1.0).unwrap();
    let prediction10 =
        predict_all(&config(10.0), &[PlanKind::FourDirection], &MODELS, 1.0).unwrap();
    let mut failures = Vec::new();
    for (kind, spec, north, east) in &base {
        let key = CaseKey::model(PlanKind::FourDirection, *spec);
        let p = &prediction[kind][&key].predicted;
        for (axis, values, mean, sigma) in [
            ("north", north, p.north_mean_m, p.north_sigma_m),
            ("east", east, p.east_mean_m, p.east_sigma_m),
        ] {
            let (m, s) = stats(values);
            let mean_ok = (mean - m).abs() <= 0.1 * m.abs() || (mean - m).abs() <= 0.2 * s;
            let sigma_ok = (sigma - s).abs() <= 0.1 * s;
            eprintln!(
                "{kind} {key} {axis}: predicted mean {mean:8.1} m sigma {sigma:6.1} m; Monte Carlo (200) mean {m:8.1} m sigma {s:6.1} m; sigma ratio {:.3}{}",
                sigma / s,
                if mean_ok && sigma_ok {
                    ""
                } else {
                    "  <-- outside"
                }
            );
            if !(mean_ok && sigma_ok) {
                failures.push(format!("{kind} {key} {axis}"));
            }
        }
        // Linearity of the prediction.
        let p10 = &prediction10[kind][&key].predicted;
        for (a, b) in [
            (p.north_mean_m, p10.north_mean_m),
            (p.east_mean_m, p10.east_mean_m),
            (p.north_sigma_m, p10.north_sigma_m),
            (p.east_sigma_m, p10.east_sigma_m),
        ] {
            assert!(
                (b - 10.0 * a).abs() <= 2e-3 * b.abs().max(1.0),
                "{kind} {key}: {a} -> {b}"
            );
        }
    }
    // The Monte Carlo follows: the same draws with every error ten times larger.
    let seeds = 40;
    let scaled = monte_carlo(10.0, seeds);
    for ((kind, spec, north, east), (_, _, n10, e10)) in base.iter().zip(&scaled) {
        let n = seeds as usize;
        let (m1, m10) = (
            nalgebra::Vector2::new(stats(&north[..n]).0, stats(&east[..n]).0),
            nalgebra::Vector2::new(stats(n10).0, stats(e10).0),
        );
        // The mean error vector: ten times larger to within 5% of its length (measured: 2.6%
        // at worst, the linear fit's 18 nmi, where the navigation equations are no longer
        // linear to better than that).
        let off = (m10 - m1 * 10.0).norm() / (m1 * 10.0).norm();
        eprintln!(
            "{kind} {spec:?}, errors x10 (same {seeds} draws): mean error (N, E) ({:.1}, {:.1}) -> ({:.1}, {:.1}) m, off x10 by {:.1}% of its length",
            m1.x,
            m1.y,
            m10.x,
            m10.y,
            100.0 * off
        );
        assert!(off < 0.05, "{kind} {spec:?}: {m1} -> {m10}");
        for (axis, v1, v10) in [("north", north, n10), ("east", east, e10)] {
            let (s1, s10) = (stats(&v1[..n]).1, stats(v10).1);
            eprintln!(
                "{kind} {spec:?} {axis}: sigma {s1:.1} -> {s10:.1} m (x{:.3})",
                s10 / s1
            );
            // The band of the prediction against the Monte Carlo.
            assert!(
                (s10 / (10.0 * s1) - 1.0).abs() <= 0.1,
                "{kind} {axis}: sigma x{}",
                s10 / s1
            );
        }
    }
    assert!(failures.is_empty(), "outside the 10% band: {failures:?}");
}
