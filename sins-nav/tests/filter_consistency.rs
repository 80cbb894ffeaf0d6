//! Consistency of the GNSS/INS filter and smoother by Monte Carlo (docs/filter.md §8.9): 50 runs
//! of an 1800 s drive on the vehicle route (two 90° turns), a tactical IMU drawn from the
//! filter's own model (biases 0.5 °/h and 200 µg as Gauss-Markov processes with τ = 3600 s,
//! scale factors 200 ppm, ARW 0.003 °/√h, VRW 0.03 m/s/√h), GNSS at 1 Hz with 0.05 m / 0.1 m
//! noise and outages of 60 s (straight) and 120 s (into the second turn), initial errors drawn
//! from the initial covariance.
//!
//! Checked: the NEES of position, velocity and attitude averaged over time and runs, and the
//! NIS, inside the chi-square 99% band of 50 runs; inside each outage the smoother's RMS
//! horizontal error at most a third of the forward filter's; the forward error at the end of
//! each outage and the sensor-error estimates at the end within 3 sigma (as often as a
//! consistent filter allows); the heading sigma falling after the first turn.

mod sim;

use sim::*;
use sins_nav::filter::chi_square::chi_square_quantile;

const RUNS: usize = 50;
const OUTAGES: [(f64, f64); 2] = [(400.0, 460.0), (1150.0, 1270.0)];

fn monte_carlo() -> Vec<RunOutput> {
    let scenario = Scenario::route(60.0, 1740.0, 100.0);
    let mut gnss = GnssPlan::standard();
    gnss.outages = OUTAGES.to_vec();
    let seeds: Vec<u64> = (0..RUNS as u64).collect();
    let (a, b) = seeds.split_at(RUNS / 2);
    let work = |seeds: &[u64]| -> Vec<RunOutput> {
        seeds
            .iter()
            .map(|&seed| {
                let mut rng = Rng::new(1000 + seed);
                let imu = ImuTruth::draw(&mut rng);
                run(
                    &scenario,
                    imu,
                    matched_config(),
                    &gnss,
                    seed,
                    &RunOptions {
                        initial_error: true,
                        smooth: true,
                        nhc: None,
                    },
                )
            })
            .collect()
    };
    std::thread::scope(|s| {
        let second = s.spawn(|| work(b));
        let mut all = work(a);
        all.extend(second.join().unwrap());
        all
    })
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        n += 1;
    }
    (sum / n as f64).sqrt()
}

#[test]
fn monte_carlo_consistency_outages_and_observability() {
    let runs = monte_carlo();
    let band = |dof: f64| {
        let n = RUNS as f64;
        (
            chi_square_quantile(n * dof, 0.005) / n,
            chi_square_quantile(n * dof, 0.995) / n,
        )
    };
    // Time-averaged NEES per run, then over runs.
    let mut nees = [0.0; 3];
    let mut nis = 0.0;
    for r in &runs {
        let n = r.epochs.len() as f64;
        for e in &r.epochs {
            let x = e.nees();
            for i in 0..3 {
                nees[i] += x[i] / n / RUNS as f64;
            }
        }
        nis += r.nis.iter().sum::<f64>() / r.nis.len() as f64 / RUNS as f64;
    }
    let (lo, hi) = band(3.0);
    eprintln!(
        "ANEES position {:.3}, velocity {:.3}, attitude {:.3}; ANIS {:.3}; 99% band [{lo:.3}, {hi:.3}]",
        nees[0], nees[1], nees[2], nis
    );
    for (what, value) in [
        ("position NEES", nees[0]),
        ("velocity NEES", nees[1]),
        ("attitude NEES", nees[2]),
        ("NIS", nis),
    ] {
        assert!(
            (lo..=hi).contains(&value),
            "{what} {value} outside [{lo}, {hi}]"
        );
    }
    assert!(
        runs.iter().all(|r| r.rejected == 0),
        "no fix may be gated out"
    );

    // Outages: smoother against forward (RMS over the outage and the runs), and the forward
    // error at each outage's end against its own sigma.
    let (mut outside_3_sigma, mut checks, mut runs_above_third) = (0, 0, 0);
    let (mut forward_ms, mut smoothed_ms) = ([0.0; 2], [0.0; 2]);
    for r in &runs {
        for (k, &(a, b)) in OUTAGES.iter().enumerate() {
            let inside = |t: f64| t >= a && t < b;
            let f = rms(r
                .forward
                .iter()
                .filter(|x| inside(x.0))
                .map(|x| horizontal(&x.1)));
            let s = rms(r
                .smoothed
                .iter()
                .filter(|x| inside(x.0))
                .map(|x| horizontal(&x.1)));
            forward_ms[k] += f * f / RUNS as f64;
            smoothed_ms[k] += s * s / RUNS as f64;
            if s > f / 3.0 {
                runs_above_third += 1;
                eprintln!("a run above a third: outage {k}, forward {f:.3} m, smoothed {s:.3} m");
            }
            // The forward error at the last epoch inside the outage.
            let end = r
                .epochs
                .iter()
                .rev()
                .find(|e| e.in_outage && e.time_s < b)
                .unwrap();
            for axis in 0..2 {
                checks += 1;
                if end.dr[axis].abs() > 3.0 * end.sigmas.position_enu_m[axis] {
                    outside_3_sigma += 1;
                }
            }
        }
    }
    for k in 0..2 {
        let (f, s) = (forward_ms[k].sqrt(), smoothed_ms[k].sqrt());
        eprintln!(
            "outage {:.0} s: RMS horizontal error forward {f:.3} m, smoothed {s:.3} m (ratio {:.3})",
            OUTAGES[k].1 - OUTAGES[k].0,
            s / f
        );
        assert!(s <= f / 3.0, "outage {k}: smoothed {s} forward {f}");
    }
    eprintln!(
        "runs whose own smoothed RMS exceeds a third of the forward: {runs_above_third} of {}",
        2 * RUNS
    );
    eprintln!("outage-end errors beyond 3 sigma: {outside_3_sigma} of {checks} axis checks");
    // A consistent filter exceeds 3 sigma on 0.27% of the axis checks.
    assert!(
        outside_3_sigma as f64 <= 0.02 * checks as f64,
        "{outside_3_sigma} of {checks}"
    );

    // Sensor errors at the end within 3 sigma (biases drift: compare with their values then).
    let (mut outside, mut total) = (0, 0);
    for r in &runs {
        for (truth, est, sigma) in [
            (
                r.truth_end.gyro_bias_rfu_rad_s,
                r.estimate_end.gyro_bias_rfu_rad_s,
                r.sigma_end.gyro_bias_rfu_rad_s,
            ),
            (
                r.truth_end.accel_bias_rfu_mps2,
                r.estimate_end.accel_bias_rfu_mps2,
                r.sigma_end.accel_bias_rfu_mps2,
            ),
            (
                r.truth_end.gyro_scale_rfu,
                r.estimate_end.gyro_scale_rfu,
                r.sigma_end.gyro_scale_rfu,
            ),
            (
                r.truth_end.accel_scale_rfu,
                r.estimate_end.accel_scale_rfu,
                r.sigma_end.accel_scale_rfu,
            ),
        ] {
            for i in 0..3 {
                total += 1;
                if (est[i] - truth[i]).abs() > 3.0 * sigma[i] {
                    outside += 1;
                }
            }
        }
    }
    eprintln!("sensor-error estimates beyond 3 sigma at the end: {outside} of {total}");
    assert!(
        outside as f64 <= 0.02 * total as f64,
        "{outside} of {total}"
    );

    // Heading observability: the sigma before the first turn (at 660 s, after 570 s straight)
    // and 60 s after it.
    let r = &runs[0];
    let at = |t: f64| {
        r.epochs
            .iter()
            .find(|e| e.time_s >= t)
            .unwrap()
            .sigmas
            .attitude_rad[2]
    };
    let (before, after) = (at(660.0), at(754.0));
    eprintln!(
        "heading sigma before the first turn {:.4}°, after {:.4}°",
        before.to_degrees(),
        after.to_degrees()
    );
    assert!(after < 0.5 * before);
}
