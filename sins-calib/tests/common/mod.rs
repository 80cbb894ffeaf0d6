//! Shared helpers of the sins-calib integration tests.
#![allow(dead_code)]

use nalgebra::Vector3;
use sins_calib::{
    Knowledge, LeverArms, Plan, Run, RunMeans, Site, TableGeometry, WindowSelection,
    means_from_increments,
};
use sins_calib::{RunTruth, SimulationConfig, derive_seed, simulate_run};
use sins_model::units::DEG;
use sins_model::{ImuModel, SensorModel};

/// The docs/calibration.md §2.10 site: L = 40°, h = 0, Somigliana gravity.
pub fn site() -> Site {
    Site::from_degrees(40.0, 0.0).unwrap()
}

/// 10 °/s.
pub const RATE: f64 = 10.0 * DEG;

/// Mean outputs of a run computed analytically: exact mean inputs through the model.
pub fn analytic_means(
    model: &ImuModel,
    run: &Run,
    site: &Site,
    table: &TableGeometry,
    lever: &LeverArms,
) -> RunMeans {
    let x = run.mean_inputs(site, table, lever, Default::default());
    let accel =
        Vector3::from_fn(|i, _| model.accel.measure_rate(&x.specific_force_per_sensor[i])[i]);
    RunMeans::new(model.gyro.measure_rate(&x.angular), accel, run.duration_s)
}

/// Simulates every run of a plan and reduces it to means over whole revolutions (rotating) or
/// the whole window (static).
pub fn simulated_means<M: SensorModel>(
    plan: &Plan,
    site: &Site,
    model: &M,
    config: &SimulationConfig,
    truths: &[RunTruth],
    seed: u64,
) -> Vec<RunMeans> {
    plan.runs
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let truth = truths.get(i).copied().unwrap_or_default();
            let samples = simulate_run(
                &p.run,
                site,
                model,
                config,
                &truth,
                derive_seed(seed, i as u64),
            )
            .unwrap();
            let selection = if p.run.table_rate_rad_s == 0.0 {
                WindowSelection::All
            } else {
                WindowSelection::WholeRevolutions {
                    table_rate_rad_s: p.run.table_rate_rad_s,
                }
            };
            means_from_increments(&p.run.label(), &samples, selection)
                .unwrap()
                .means
        })
        .collect()
}

/// Knowledge with exact inputs and nothing else known.
pub fn nothing_known() -> Knowledge {
    Knowledge::default()
}

/// Largest absolute parameter difference per group: (scale, misalignment, bias) of each triad.
pub fn max_errors(a: &ImuModel, b: &ImuModel) -> [f64; 6] {
    let (pa, pb) = (a.params(), b.params());
    let d = |r: core::ops::Range<usize>| r.map(|i| (pa[i] - pb[i]).abs()).fold(0.0, f64::max);
    [d(0..3), d(3..9), d(9..12), d(12..15), d(15..21), d(21..24)]
}
