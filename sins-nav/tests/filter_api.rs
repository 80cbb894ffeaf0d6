//! The filter as an integrator embeds it (docs/filter.md §8.18–§8.20): the GNSS/INS chain, fixes
//! ahead of the filter and late ones, the state at any time, the feedback of the sensor
//! correction into the compensator, user-defined measurements and warm restarts.

mod sim;

use nalgebra::{SVector, Vector3};
use sins_model::frames::{Rfu, Vector};
use sins_model::rotation::skew;
use sins_model::{BodySample, Corrected, EnuRfu, ImuModel};
use sins_nav::filter::{
    FilterConfig, GnssEpoch, GnssIns, Measurement, MeasurementContext, MeasurementKind,
    Observation, StateBlock, StatisticKind, navigation_error,
};
use sins_nav::{CompensatedNavigator, Config, Error, MotionProfile, Navigator, Result, Segment};

use sim::{GnssPlan, ImuSimulator, ImuTruth, Rng, Scenario, matched_config};

type Chain = CompensatedNavigator<Corrected<ImuModel>, EnuRfu, GnssIns>;

fn chain(scenario: &Scenario, config: FilterConfig) -> Chain {
    let filter = GnssIns::new(Config::at_rate(scenario.rate_hz), scenario.start, config).unwrap();
    CompensatedNavigator::new(
        Corrected::new(ImuModel::ideal(), ImuModel::ideal()),
        Navigator::new(filter),
    )
}

/// The corrupted samples of a scenario and its 1 Hz fixes (none in `outage`).
fn data(
    scenario: &Scenario,
    seed: u64,
    outage: Option<(f64, f64)>,
) -> (Vec<sins_model::IncrementSample>, Vec<GnssEpoch>) {
    let mut rng = Rng::new(seed);
    let mut sim = ImuSimulator::new(ImuTruth::draw(&mut rng), seed);
    let samples: Vec<_> = scenario
        .samples
        .iter()
        .map(|g| sim.corrupt(&g.imu))
        .collect();
    let mut plan = GnssPlan::standard();
    if let Some(o) = outage {
        plan.outages.push(o);
    }
    let end_ns = scenario.samples.last().unwrap().truth.time_ns();
    let fixes = (1..)
        .map(|k| k * 1_000_000_000)
        .take_while(|&t| t <= end_ns)
        .filter(|&t| !plan.in_outage(t as f64 * 1e-9))
        .map(|t| plan.fix(scenario.truth_at(t), &Vector3::zeros(), &mut rng))
        .collect();
    (samples, fixes)
}

/// Runs a chain over the data, pushing each fix once the filter has reached it; `at_s` calls
/// `hook` once when the filter passes that time.
fn drive(
    chain: &mut Chain,
    samples: &[sins_model::IncrementSample],
    fixes: &[GnssEpoch],
    at_s: f64,
    mut hook: impl FnMut(&mut Chain),
) {
    let mut next = 0;
    let mut hooked = false;
    for s in samples {
        chain.push(&BodySample::<Rfu>::new(*s));
        let now = chain.state().time_ns();
        while next < fixes.len() && fixes[next].time_ns <= now {
            chain.push_gnss(&fixes[next]).unwrap();
            next += 1;
        }
        if !hooked && now as f64 * 1e-9 >= at_s {
            hook(chain);
            hooked = true;
        }
    }
}

fn total_gyro_bias(chain: &Chain) -> Vector3<f64> {
    // The compensator's correction is in the sensor's (RFU) axes; the filter's estimate is
    // relative to the already corrected samples.
    // b = b₁ + K₁ b₂ (`TriadModel::compose`), K₁ = diag(scale) without misalignment here.
    let compensator = &chain.compensator().correction().gyro;
    compensator.bias()
        + compensator
            .scale()
            .component_mul(&chain.filter().sensor_errors().gyro_bias_rfu_rad_s)
}

#[test]
fn moving_the_correction_into_the_compensator_changes_nothing_and_refining_a_copy_double_counts() {
    let scenario = Scenario::route(30.0, 270.0, 100.0);
    let (samples, fixes) = data(&scenario, 7, None);
    let config = matched_config();
    let mut never = chain(&scenario, config);
    drive(&mut never, &samples, &fixes, f64::INFINITY, |_| {});
    let mut moved = chain(&scenario, config);
    drive(&mut moved, &samples, &fixes, 150.0, |c| {
        c.feed_back_sensor_correction().unwrap();
        assert_eq!(
            c.filter().sensor_errors().gyro_bias_rfu_rad_s,
            Vector3::zeros()
        );
    });
    // The hazard the move removes: refine the compensator with what the filter still applies.
    let mut doubled = chain(&scenario, config);
    drive(&mut doubled, &samples, &fixes, 150.0, |c| {
        let copy = c.filter().sensor_errors().to_imu_model::<Rfu>().unwrap();
        c.compensator_mut().refine(&copy).unwrap();
    });
    let end = samples.last().unwrap().time_ns;
    let truth = scenario.truth_at(end - end % 20_000_000);
    let error = |c: &Chain| navigation_error(c.state(), truth).0.norm();
    let gap = |c: &Chain| navigation_error(c.state(), never.state()).0.norm();
    let bias_gap = |c: &Chain| (total_gyro_bias(c) - total_gyro_bias(&never)).norm();
    println!(
        "error never {:.4} m, moved {:.4} m (gap {:.2e} m, bias gap {:.2e} rad/s), doubled {:.4} m (gap {:.2e} m, bias gap {:.2e} rad/s)",
        error(&never),
        error(&moved),
        gap(&moved),
        bias_gap(&moved),
        error(&doubled),
        gap(&doubled),
        bias_gap(&doubled)
    );
    // Both bounds are rounding: the two runs differ only in the order of the operations.
    assert!(gap(&moved) < 1e-9, "the move is invisible to the solution");
    assert!(
        bias_gap(&moved) < 1e-15,
        "the estimate moved, neither lost nor doubled"
    );
    assert!(
        bias_gap(&doubled) > 1e3 * bias_gap(&moved).max(1e-15),
        "the naive refine double-counts (the test can fail)"
    );
}

#[test]
fn a_warm_restart_with_the_correction_moved_continues_the_run() {
    let scenario = Scenario::route(30.0, 270.0, 100.0);
    let (samples, fixes) = data(&scenario, 11, None);
    let config = matched_config();
    let mut whole = chain(&scenario, config);
    drive(&mut whole, &samples, &fixes, f64::INFINITY, |_| {});
    // Run 1 stops at 150 s: its filter is saved, its estimate moved into the next run's
    // compensator.
    let split = samples
        .iter()
        .position(|s| s.time_ns >= 150_000_000_000)
        .unwrap()
        + 1;
    let mut first = chain(&scenario, config);
    drive(&mut first, &samples[..split], &fixes, f64::INFINITY, |_| {});
    let saved = serde_json::to_string(&first.filter().snapshot()).unwrap();
    let (compensator, _) = first.into_parts();
    let mut filter = GnssIns::from_snapshot(serde_json::from_str(&saved).unwrap()).unwrap();
    let moved = filter.take_sensor_correction::<Rfu>().unwrap();
    let mut compensator = compensator;
    compensator.refine(&moved).unwrap();
    let mut second: Chain = CompensatedNavigator::new(compensator, Navigator::new(filter));
    let rest: Vec<_> = fixes
        .iter()
        .copied()
        .filter(|f| f.time_ns > first_time(&samples[..split]))
        .collect();
    drive(&mut second, &samples[split..], &rest, f64::INFINITY, |_| {});
    let gap = navigation_error(second.state(), whole.state()).0.norm();
    println!("warm restart with the correction moved: {gap:.2e} m from the uninterrupted run");
    assert!(gap < 1e-9);
}

/// The filter's time after the samples (the two-sample algorithm's last full update).
fn first_time(samples: &[sins_model::IncrementSample]) -> i64 {
    let last = samples.last().unwrap().time_ns;
    last - last % 20_000_000
}

#[test]
fn a_snapshot_continues_bit_identically_and_a_bad_one_is_refused() {
    let scenario = Scenario::route(30.0, 120.0, 100.0);
    let (samples, fixes) = data(&scenario, 3, Some((80.0, 100.0)));
    let config = matched_config();
    let mut a = chain(&scenario, config);
    let split = samples.len() / 2 + 1;
    drive(&mut a, &samples[..split], &fixes, f64::INFINITY, |_| {});
    let snapshot = a.filter().snapshot();
    let json = serde_json::to_string(&snapshot).unwrap();
    let restored = GnssIns::from_snapshot(serde_json::from_str(&json).unwrap()).unwrap();
    let mut b: Chain = CompensatedNavigator::new(
        Corrected::new(ImuModel::ideal(), ImuModel::ideal()),
        Navigator::new(restored),
    );
    let rest: Vec<_> = fixes
        .iter()
        .copied()
        .filter(|f| f.time_ns > first_time(&samples[..split]))
        .collect();
    drive(&mut a, &samples[split..], &rest, f64::INFINITY, |_| {});
    drive(&mut b, &samples[split..], &rest, f64::INFINITY, |_| {});
    assert_eq!(a.state(), b.state(), "bit for bit");
    assert_eq!(a.filter().covariance(), b.filter().covariance());
    assert_eq!(a.filter().sensor_errors(), b.filter().sensor_errors());
    // The version is checked, and so is the covariance.
    let mut wrong = serde_json::to_value(&snapshot).unwrap();
    wrong["version"] = serde_json::json!(99);
    let e = GnssIns::from_snapshot(serde_json::from_value(wrong).unwrap()).unwrap_err();
    assert!(matches!(e, Error::SnapshotVersion { found: 99, .. }), "{e}");
    let mut broken = serde_json::to_value(&snapshot).unwrap();
    broken["filter"]["p"][0] = serde_json::json!(-1.0);
    let e = GnssIns::from_snapshot(serde_json::from_value(broken).unwrap()).unwrap_err();
    assert!(matches!(e, Error::CovarianceInvalid { .. }), "{e}");
    // Damaged ring indices are refused, never a panic later.
    type Damage = fn(&mut serde_json::Value);
    let damage: [(&str, Damage); 3] = [
        ("recent states", |f| {
            f["history"]["states"]["head"] = serde_json::json!(1_000_000)
        }),
        ("held fixes", |f| f["held"]["len"] = serde_json::json!(3)),
        ("statistics", |f| {
            f["statistics"]["kinds"][0]["head"] = serde_json::json!(50)
        }),
    ];
    for (what, edit) in damage {
        let mut damaged = serde_json::to_value(&snapshot).unwrap();
        edit(&mut damaged["filter"]);
        let e = GnssIns::from_snapshot(serde_json::from_value(damaged).unwrap()).unwrap_err();
        assert!(
            matches!(e, Error::SnapshotInvalid { what: w } if w == what),
            "{what}: {e}"
        );
    }
}

#[test]
fn the_history_must_be_positive_and_at_most_60_s() {
    let scenario = Scenario::route(1.0, 1.0, 100.0);
    for history_s in [0.0, -1.0, 61.0, f64::NAN] {
        let config = FilterConfig {
            history_s,
            ..matched_config()
        };
        let e = GnssIns::new(Config::at_rate(100.0), scenario.start, config).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidParameter {
                    what: "history",
                    ..
                }
            ),
            "{history_s}: {e}"
        );
    }
}

#[test]
fn a_fix_ahead_of_the_filter_is_held_and_applied_as_if_pushed_on_time() {
    let scenario = Scenario::route(10.0, 60.0, 100.0);
    let (samples, fixes) = data(&scenario, 5, None);
    let config = matched_config();
    let mut on_time = chain(&scenario, config);
    drive(&mut on_time, &samples, &fixes, f64::INFINITY, |_| {});
    // Each fix pushed 0.5 s before the filter reaches it.
    let mut early = chain(&scenario, config);
    let mut next = 0;
    let mut held_reports = 0;
    for s in &samples {
        early.push(&BodySample::<Rfu>::new(*s));
        let now = early.state().time_ns();
        while next < fixes.len() && fixes[next].time_ns <= now + 500_000_000 {
            let r = early.push_gnss(&fixes[next]).unwrap();
            assert!(r.held || fixes[next].time_ns <= now);
            next += 1;
        }
        while let Some(r) = early.take_held_report() {
            assert!(r.accepted && !r.held);
            held_reports += 1;
        }
    }
    assert!(held_reports > 50, "{held_reports}");
    assert_eq!(early.state(), on_time.state(), "bit for bit");
    assert_eq!(early.filter().statistics().held_dropped, 0);
    assert_eq!(early.filter().statistics().held_reports_dropped, 0);
    // Reports nobody takes: the last 16 are kept, the others counted; the solution is the same.
    let mut lazy = chain(&scenario, config);
    let mut next = 0;
    for s in &samples {
        lazy.push(&BodySample::<Rfu>::new(*s));
        let now = lazy.state().time_ns();
        while next < fixes.len() && fixes[next].time_ns <= now + 500_000_000 {
            lazy.push_gnss(&fixes[next]).unwrap();
            next += 1;
        }
    }
    assert_eq!(lazy.state(), on_time.state());
    let kept = std::iter::from_fn(|| lazy.take_held_report()).count();
    assert_eq!(kept, sins_nav::filter::held::HELD_REPORTS);
    assert_eq!(
        lazy.filter().statistics().held_reports_dropped as usize,
        held_reports - kept
    );
    // The queue has a bound.
    let mut full = chain(&scenario, config);
    let now = full.state().time_ns();
    for k in 1..=sins_nav::filter::held::HELD_FIXES as i64 {
        let f = GnssEpoch {
            time_ns: now + k * 1_000_000,
            ..fixes[0]
        };
        assert!(full.push_gnss(&f).unwrap().held);
    }
    let e = full.push_gnss(&fixes[0]).unwrap_err();
    assert!(matches!(e, Error::TooManyHeldFixes { .. }), "{e}");
}

#[test]
fn the_latency_a_fix_may_have_is_the_configured_history() {
    let scenario = Scenario::route(10.0, 60.0, 200.0);
    let (samples, fixes) = data(&scenario, 9, None);
    for (history_s, latency_s, accepted) in [(2.0, 1.5, true), (1.0, 1.5, false), (5.0, 4.5, true)]
    {
        let config = FilterConfig {
            history_s,
            ..matched_config()
        };
        let mut c = chain(&scenario, config);
        let latency_ns = (latency_s * 1e9) as i64;
        let mut next = 0;
        let (mut applied, mut too_old, mut rejected) = (0, 0, 0);
        for s in &samples {
            c.push(&BodySample::<Rfu>::new(*s));
            let now = c.state().time_ns();
            while next < fixes.len() && fixes[next].time_ns + latency_ns <= now {
                match c.push_gnss(&fixes[next]) {
                    Ok(r) => {
                        applied += r.accepted as u32;
                        rejected += !r.accepted as u32;
                    }
                    Err(Error::MeasurementTooOld { .. }) => too_old += 1,
                    Err(e) => panic!("{e}"),
                }
                next += 1;
            }
        }
        let end = scenario.truth_at(first_time(&samples));
        let error = navigation_error(c.state(), end).0.norm();
        println!(
            "history {history_s} s, latency {latency_s} s: {next} pushed, {applied} applied, {rejected} rejected, {too_old} too old, end error {error:.3} m"
        );
        if accepted {
            assert_eq!((too_old, rejected), (0, 0));
            assert_eq!(applied as usize, next);
            assert!(error < 0.1, "{error}");
        } else {
            assert_eq!(applied, 0);
            assert_eq!(too_old, next);
        }
    }
}

/// A level 20 °/s turn at 10 m/s.
fn turn() -> Scenario {
    let mut profile = MotionProfile::parked(2.0);
    profile.segments.push(Segment::Accelerate {
        to_speed_mps: 10.0,
        accel_mps2: 2.0,
        ramp_s: 0.5,
    });
    profile.segments.push(Segment::Turn {
        angle_rad: 360f64.to_radians(),
        rate_rad_s: 20f64.to_radians(),
        ramp_s: 0.5,
    });
    Scenario::from_profile(&profile, 200.0)
}

#[test]
fn the_state_between_updates_is_as_accurate_as_at_them_in_a_20_deg_s_turn_at_200_hz() {
    let scenario = turn();
    let filter = GnssIns::new(
        Config::at_rate(200.0),
        scenario.start,
        FilterConfig::default(),
    )
    .unwrap();
    let mut c = Chain::new(
        Corrected::new(ImuModel::ideal(), ImuModel::ideal()),
        Navigator::new(filter),
    );
    let earth = sins_nav::Earth::wgs84();
    let (mut at_nodes, mut between) = ([0f64; 3], [0f64; 3]);
    let lever = Vector::<Rfu>::new(0.5, 1.5, -0.3);
    let mut sensor_gap = 0f64;
    let n = scenario.samples.len();
    for (k, g) in scenario.samples.iter().enumerate() {
        c.push(&BodySample::<Rfu>::new(g.imu));
        // After an update at an even sample, ask for the odd one before it.
        if k % 2 == 1 && k > 10 && k + 1 < n {
            for (time, acc) in [
                (g.truth.time_ns(), &mut at_nodes),
                (scenario.samples[k - 1].truth.time_ns(), &mut between),
            ] {
                let s = c.state_at(time).unwrap();
                let truth = scenario.truth_at(time);
                let (dr, dv, phi) = navigation_error(&s.state, truth);
                acc[0] = acc[0].max(dr.norm());
                acc[1] = acc[1].max(dv.norm());
                acc[2] = acc[2].max(phi.norm());
            }
            // The sensor's state against the truth moved by the lever arm.
            let time = scenario.samples[k - 1].truth.time_ns();
            let s = c.state_at_sensor(time, &lever).unwrap();
            let truth = scenario.truth_at(time);
            let c_b_n = truth.attitude_enu().dcm();
            // The mean rate over the two samples around the time (centred on it).
            let rate = (scenario.samples[k - 1].imu.gyro + g.imu.gyro) / 0.01;
            let w_nb = rate
                - c_b_n.transpose()
                    * earth
                        .quantities(
                            truth.lat_rad(),
                            truth.height_m(),
                            &truth.velocity::<EnuRfu>().into_raw(),
                        )
                        .w_in();
            let expected_v =
                truth.velocity::<EnuRfu>().into_raw() + c_b_n * w_nb.cross(lever.raw());
            sensor_gap =
                sensor_gap.max((s.state.velocity::<EnuRfu>().into_raw() - expected_v).norm());
        }
    }
    println!(
        "max error at updates: {:.2e} m, {:.2e} m/s, {:.2e} rad; between: {:.2e} m, {:.2e} m/s, {:.2e} rad; sensor velocity {:.2e} m/s",
        at_nodes[0], at_nodes[1], at_nodes[2], between[0], between[1], between[2], sensor_gap
    );
    // The documented bounds (docs/filter.md §8.18) with h = 10 ms: position h⁴/384 max|r⁗|
    // (below 1e-9 m here), velocity h²/8 max|ȧ| and attitude h²/8 max|ω̇| + (ωh)³/240, where the
    // turn is entered over 0.5 s: |ω̇| ≤ (π/2)(20°/s)/0.5 s = 1.10 rad/s², |ȧ| ≤ v|ω̇| + vω² =
    // 12.2 m/s³.
    let h = 0.01;
    let w = 20f64.to_radians();
    let w_dot = std::f64::consts::FRAC_PI_2 * w / 0.5;
    let jerk = 10.0 * w_dot + 10.0 * w * w;
    assert!(between[0] <= at_nodes[0] + 1e-9);
    assert!(between[1] <= at_nodes[1] + h * h / 8.0 * jerk);
    assert!(between[2] <= at_nodes[2] + h * h / 8.0 * w_dot + (w * h).powi(3) / 240.0);
    // At the sensor the lever arm adds nothing beyond the IMU's own interpolation error.
    assert!(sensor_gap < between[1] + 1e-5, "{sensor_gap}");
    let newest = c.state().time_ns();
    let e = c.state_at(newest + 1).unwrap_err();
    assert!(matches!(e, Error::TimeOutsideHistory { .. }), "{e}");
    let e = c.state_at(newest - 3_000_000_000).unwrap_err();
    assert!(matches!(e, Error::TimeOutsideHistory { .. }), "{e}");
}

/// An odometer: the forward speed in the IMU's axes (RFU y), `v_F = (Ĉᵀ v̂)_y`.
struct Odometer {
    time_ns: i64,
    speed_mps: f64,
    sigma_mps: f64,
}

impl Measurement<1> for Odometer {
    fn time_ns(&self) -> i64 {
        self.time_ns
    }
    fn observe(&self, at: &MeasurementContext<'_>) -> Result<Observation<1>> {
        let ct = at.c_b_n().transpose();
        let v = at.velocity_enu_mps();
        let d_velocity = ct.fixed_view::<1, 3>(1, 0).into_owned();
        let d_attitude = -(ct * skew(&v)).fixed_view::<1, 3>(1, 0).into_owned();
        Ok(Observation::new(
            MeasurementKind::User {
                id: 1,
                dimension: 1,
            },
            self.time_ns,
            SVector::<f64, 1>::new((ct * v).y - self.speed_mps),
            [self.sigma_mps],
        )
        .with_block(StateBlock::Velocity, &d_velocity)
        .with_block(StateBlock::Attitude, &d_attitude)
        .robust(true))
    }
}

/// A barometric altimeter: the height, `z = ĥ − h_baro`.
struct Barometer {
    time_ns: i64,
    height_m: f64,
    sigma_m: f64,
}

impl Measurement<1> for Barometer {
    fn time_ns(&self) -> i64 {
        self.time_ns
    }
    fn observe(&self, at: &MeasurementContext<'_>) -> Result<Observation<1>> {
        Ok(Observation::new(
            MeasurementKind::User {
                id: 2,
                dimension: 1,
            },
            self.time_ns,
            SVector::<f64, 1>::new(at.state.height_m() - self.height_m),
            [self.sigma_m],
        )
        .with_block(
            StateBlock::Position,
            &nalgebra::Matrix1x3::new(0.0, 0.0, 1.0),
        ))
    }
}

/// A barometer that says it has two components.
struct MislabelledBarometer(i64);

impl Measurement<1> for MislabelledBarometer {
    fn time_ns(&self) -> i64 {
        self.0
    }
    fn observe(&self, at: &MeasurementContext<'_>) -> Result<Observation<1>> {
        let mut o = Barometer {
            time_ns: self.0,
            height_m: at.state.height_m(),
            sigma_m: 1.0,
        }
        .observe(at)?;
        o.kind = MeasurementKind::User {
            id: 2,
            dimension: 2,
        };
        Ok(o)
    }
}

/// A dual-antenna heading (baseline along the IMU's forward axis). With `C_b^{n̂} = (I − [φ×])
/// C_b^n` the computed attitude is the true one turned by `−φ_U` about up, clockwise seen from
/// above: the heading error is `δψ = ψ̂ − ψ = +φ_U` for a level IMU.
struct DualAntennaHeading {
    time_ns: i64,
    heading_rad: f64,
    sigma_rad: f64,
}

impl Measurement<1> for DualAntennaHeading {
    fn time_ns(&self) -> i64 {
        self.time_ns
    }
    fn observe(&self, at: &MeasurementContext<'_>) -> Result<Observation<1>> {
        let predicted = at.state.euler().heading_rad;
        let z = sins_nav::wrap_longitude(predicted - self.heading_rad);
        Ok(Observation::new(
            MeasurementKind::User {
                id: 3,
                dimension: 1,
            },
            self.time_ns,
            SVector::<f64, 1>::new(z),
            [self.sigma_rad],
        )
        .with_block(
            StateBlock::Attitude,
            &nalgebra::Matrix1x3::new(0.0, 0.0, 1.0),
        ))
    }
}

/// A drive with a 60 s GNSS outage from 150 s; `aid` is called at every 0.1 s. Returns the
/// worst along-track position error in the outage, the chain and the truth at its end.
fn outage_run(mut aid: impl FnMut(&mut Chain, i64, &Scenario)) -> (f64, Chain, sins_nav::NavState) {
    let scenario = Scenario::route(30.0, 210.0, 100.0);
    let (samples, fixes) = data(&scenario, 21, Some((150.0, 210.0)));
    let mut c = chain(&scenario, matched_config());
    let mut next = 0;
    let mut worst = 0f64;
    for s in &samples {
        let step = c.push(&BodySample::<Rfu>::new(*s));
        let now = c.state().time_ns();
        while next < fixes.len() && fixes[next].time_ns <= now {
            c.push_gnss(&fixes[next]).unwrap();
            next += 1;
        }
        if step.advanced() && now % 100_000_000 == 0 {
            aid(&mut c, now, &scenario);
            if (150e9..210e9).contains(&(now as f64)) {
                let truth = scenario.truth_at(now);
                let v = truth.velocity::<EnuRfu>().into_raw();
                let along = Vector3::new(v.x, v.y, 0.0).normalize();
                let dr = navigation_error(c.state(), truth).0;
                worst = worst.max(dr.dot(&along).abs());
            }
        }
    }
    let end = *scenario.truth_at(c.state().time_ns());
    (worst, c, end)
}

#[test]
fn user_measurements_are_gated_counted_and_aid_the_solution() {
    let (free, _, _) = outage_run(|_, _, _| {});
    let mut rng = Rng::new(99);
    let (odometer, c, _) = outage_run(|c, now, sc| {
        let truth = sc.truth_at(now);
        let speed = truth.attitude_enu().dcm().transpose() * truth.velocity::<EnuRfu>().into_raw();
        let r = c
            .apply(&Odometer {
                time_ns: now,
                speed_mps: speed.y + rng.normal() * 0.02,
                sigma_mps: 0.02,
            })
            .unwrap();
        assert_eq!(
            r.kind,
            MeasurementKind::User {
                id: 1,
                dimension: 1
            }
        );
    });
    let k = c.filter().statistics().kind(StatisticKind::User);
    println!(
        "60 s outage: worst along-track error {free:.3} m free, {odometer:.3} m with the odometer ({} applied, {} rejected, mean NIS {:.2})",
        k.applied,
        k.rejected,
        k.mean_nis()
    );
    assert!(k.applied > 2000 && k.rejected < 20);
    assert!((0.5..2.0).contains(&k.mean_nis()), "{}", k.mean_nis());
    assert!(odometer < free / 3.0, "{odometer} vs {free}");
    // The barometer holds the height.
    let mut rng = Rng::new(98);
    let (_, c, end) = outage_run(|c, now, sc| {
        let h = sc.truth_at(now).height_m();
        c.apply(&Barometer {
            time_ns: now,
            height_m: h + rng.normal() * 0.3,
            sigma_m: 0.3,
        })
        .unwrap();
    });
    let dz = navigation_error(c.state(), &end).0.z.abs();
    let sigma_up = c.filter().sigmas().position_enu_m.z;
    println!("barometer: height error at the end of the outage {dz:.3} m (σ {sigma_up:.3} m)");
    // 600 barometer updates of 0.3 m hold the height to centimetres, and the sigma says so.
    assert!(sigma_up < 0.05 && dz < 3.0 * sigma_up, "{dz} vs {sigma_up}");
    // A wrong measurement is gated like a built-in one, and a bad one refused with its error.
    let mut rejected = 0;
    let mut checked = false;
    outage_run(|c, now, _| {
        if now == 200_000_000_000 {
            let r = c
                .apply(&Barometer {
                    time_ns: now,
                    height_m: 500.0,
                    sigma_m: 0.3,
                })
                .unwrap();
            rejected += !r.accepted as u32;
            let e = c
                .apply(&Barometer {
                    time_ns: now,
                    height_m: f64::NAN,
                    sigma_m: 0.3,
                })
                .unwrap_err();
            assert!(matches!(e, Error::InvalidMeasurement { .. }), "{e}");
            let e = c
                .apply(&Barometer {
                    time_ns: now + 1_000_000_000,
                    height_m: 0.0,
                    sigma_m: 0.3,
                })
                .unwrap_err();
            assert!(matches!(e, Error::MeasurementAhead { .. }), "{e}");
            // A negative sigma, and a kind whose dimension is not the observation's.
            let e = c
                .apply(&Barometer {
                    time_ns: now,
                    height_m: 0.0,
                    sigma_m: -0.3,
                })
                .unwrap_err();
            assert!(matches!(e, Error::InvalidMeasurement { .. }), "{e}");
            let e = c.apply(&MislabelledBarometer(now)).unwrap_err();
            assert!(
                matches!(
                    e,
                    Error::InvalidMeasurement {
                        what: "observation dimension",
                        ..
                    }
                ),
                "{e}"
            );
            checked = true;
        }
    });
    assert_eq!(rejected, 1);
    assert!(checked);
}

#[test]
fn a_dual_antenna_heading_observes_the_heading_at_rest() {
    // Parked: GNSS alone cannot see the heading; the heading measurement can.
    let scenario = Scenario::from_profile(&MotionProfile::parked(120.0), 100.0);
    let config = FilterConfig {
        initial: sins_nav::filter::InitialUncertainty {
            attitude_rad: [1e-3, 1e-3, 2f64.to_radians()],
            ..matched_config().initial
        },
        ..matched_config()
    };
    let (samples, fixes) = data(&scenario, 4, None);
    let run = |with_heading: bool| {
        let mut c = chain(&scenario, config);
        let mut rng = Rng::new(5);
        let mut next = 0;
        for s in &samples {
            let step = c.push(&BodySample::<Rfu>::new(*s));
            let now = c.state().time_ns();
            while next < fixes.len() && fixes[next].time_ns <= now {
                c.push_gnss(&fixes[next]).unwrap();
                next += 1;
            }
            if with_heading && step.advanced() && now % 1_000_000_000 == 0 {
                let truth = scenario.truth_at(now).euler().heading_rad;
                c.apply(&DualAntennaHeading {
                    time_ns: now,
                    heading_rad: truth + rng.normal() * 0.002,
                    sigma_rad: 0.002,
                })
                .unwrap();
            }
        }
        let truth = scenario.truth_at(c.state().time_ns());
        let error =
            sins_nav::wrap_longitude(c.state().euler().heading_rad - truth.euler().heading_rad);
        (error.abs(), c.filter().sigmas().attitude_rad[2])
    };
    let (e0, s0) = run(false);
    let (e1, s1) = run(true);
    println!(
        "parked heading: without {:.3}° (σ {:.3}°), with dual antenna {:.4}° (σ {:.4}°)",
        e0.to_degrees(),
        s0.to_degrees(),
        e1.to_degrees(),
        s1.to_degrees()
    );
    assert!(s1 < 0.1 * s0);
    assert!(e1 < 3.0 * s1 + 1e-4, "{e1} vs sigma {s1}");
}

#[test]
fn post_processing_through_the_chain_smooths_what_the_chain_fed() {
    let scenario = Scenario::route(30.0, 200.0, 100.0);
    let (samples, fixes) = data(&scenario, 13, Some((120.0, 160.0)));
    let config = matched_config();
    let smooth = |feedback: bool| {
        let mut c = chain(&scenario, config);
        c.enable_smoothing(400, samples.len()).unwrap();
        drive(
            &mut c,
            &samples,
            &fixes,
            if feedback { 100.0 } else { f64::INFINITY },
            |c| c.feed_back_sensor_correction().unwrap(),
        );
        c.smooth().unwrap()
    };
    // The memory the docs quote (docs/filter.md §8.18.1).
    println!(
        "bytes: a recorded sample {}, a kept state {}",
        std::mem::size_of::<sins_model::IncrementSample>(),
        std::mem::size_of::<sins_nav::NavState>()
    );
    let plain = smooth(false);
    let moved = smooth(true);
    assert_eq!(plain.rows().len(), moved.rows().len());
    let (mut worst, mut gap) = (0f64, 0f64);
    for (a, b) in plain.rows().iter().zip(moved.rows()) {
        let truth = scenario.truth_at(a.state.time_ns());
        worst = worst.max(navigation_error(&a.state, truth).0.norm());
        gap = gap.max(navigation_error(&a.state, &b.state).0.norm());
    }
    // The state at a time between rows, against the truth there.
    let mid = 140_005_000_000;
    let s = plain.state_at(mid).unwrap();
    let mid_error = navigation_error(&s.state, scenario.truth_at(mid)).0.norm();
    println!(
        "smoothed through the chain: worst {worst:.3} m, with a feedback at 100 s {gap:.2e} m apart; in the outage at 140.005 s {mid_error:.3} m (σ {:.3} m)",
        s.sigmas.position_enu_m.norm()
    );
    assert!(worst < 0.15, "{worst}");
    assert!(gap < 1e-9, "{gap}");
    assert!(mid_error < 3.0 * s.sigmas.position_enu_m.norm());
    let mut not_enabled = chain(&scenario, config);
    let e = not_enabled.smooth().unwrap_err();
    assert!(matches!(e, Error::Smoother { .. }), "{e}");
    // Room the allocator refuses is an error naming its size, and nothing is enabled.
    let e = not_enabled
        .enable_smoothing(10, usize::MAX / 4)
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::RecordingMemory {
                what: "samples",
                ..
            }
        ),
        "{e}"
    );
    assert!(matches!(not_enabled.smooth(), Err(Error::Smoother { .. })));
}

/// The GNSS/INS chain fed in blocks between fixes (`push_block` up to the sample that reaches
/// the next fix, then the fix) is the chain fed sample by sample: the same filter state and the
/// same smoothed trajectory, bit for bit, through an outage.
#[test]
fn the_gnss_ins_chain_fed_in_blocks_is_the_chain_fed_sample_by_sample() {
    let scenario = Scenario::route(30.0, 120.0, 100.0);
    let (samples, fixes) = data(&scenario, 29, Some((60.0, 90.0)));
    let config = matched_config();
    let mut one = chain(&scenario, config);
    one.enable_smoothing(200, samples.len()).unwrap();
    drive(&mut one, &samples, &fixes, f64::INFINITY, |_| {});
    let mut block = chain(&scenario, config);
    block.enable_smoothing(200, samples.len()).unwrap();
    let raw: Vec<BodySample<Rfu>> = samples.iter().map(|s| BodySample::new(*s)).collect();
    let mut steps = vec![sins_nav::ChainStep::default(); raw.len()];
    let (mut at, mut next, mut blocks) = (0, 0, 0);
    while at < raw.len() {
        // Up to and including the sample at or after the next fix (the rest at the end).
        let end = fixes.get(next).map_or(raw.len(), |f| {
            at + raw[at..]
                .iter()
                .position(|s| s.sample().time_ns >= f.time_ns)
                .map_or(raw.len() - at, |i| i + 1)
        });
        block
            .push_block(&raw[at..end], &mut steps[at..end])
            .unwrap();
        blocks += 1;
        at = end;
        let now = block.state().time_ns();
        while next < fixes.len() && fixes[next].time_ns <= now {
            block.push_gnss(&fixes[next]).unwrap();
            next += 1;
        }
    }
    assert!(blocks > 100, "{blocks} blocks");
    assert_eq!(block.state(), one.state());
    assert_eq!(
        block.filter().sensor_errors().gyro_bias_rfu_rad_s,
        one.filter().sensor_errors().gyro_bias_rfu_rad_s
    );
    let t = block.state().time_ns() - 500_000_000;
    assert_eq!(
        format!("{:?}", block.state_at(t).unwrap()),
        format!("{:?}", one.state_at(t).unwrap())
    );
    let (a, b) = (block.smooth().unwrap(), one.smooth().unwrap());
    assert_eq!(a.rows().len(), b.rows().len());
    assert_eq!(format!("{:?}", a.rows()), format!("{:?}", b.rows()));
}
