//! The real-time chain end to end on the public APIs: a warming sensor (docs/experiment.md §6.1 truth) parked
//! then driving, compensated by the piecewise-linear table, aligned by pushing samples (coarse +
//! fine), handed over to the navigator with the alignment's bias estimates, navigated by pushing
//! raw samples; bad input on the way (missing temperatures, NaN samples, dropped samples) never
//! stops it.

use sins_model::frames::{Frd, Rfu};
use sins_model::reference::ThermalTruth;
use sins_model::{
    BodySample, Celsius, CompensationFlags, Compensator, EnuRfu, IncrementSample, NavFlags, NedFrd,
    SensorModel, SensorTemperature, TemperatureNode,
};
use sins_nav::{
    Algorithm, AlignmentTiming, CompensatedNavigator, Config, Earth, GeneratedSample,
    MotionProfile, NavErrors, Navigator, Position, StaticAligner, StaticAlignerConfig, Strapdown,
    TemperatureFallback, TemperatureUse, TrajectoryGenerator, VerticalChannel,
};
use sins_tempcomp::{CloseNodes, ModelSpec, NodeTable, OutOfRange, ParameterSet};

const RATE_HZ: f64 = 100.0;
const PARKED_S: f64 = 300.0;

fn table(truth: &ThermalTruth) -> NodeTable {
    let nodes: Vec<TemperatureNode> = [-13.0, 2.0, 17.0, 32.0, 42.0, 52.0]
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Refuse).unwrap()
}

/// Parked for 300 s, then the docs/experiment.md §6.4 route for `drive_s`; raw samples from the truth sensor at
/// `T(t) = 20 + 12 (1 − e^{−t/1200})` °C.
fn drive(truth: &ThermalTruth, drive_s: f64) -> (Vec<GeneratedSample>, Vec<IncrementSample>) {
    let profile = MotionProfile::vehicle_route(PARKED_S, drive_s);
    let generated: Vec<GeneratedSample> =
        TrajectoryGenerator::new(&profile, Earth::wgs84(), RATE_HZ)
            .unwrap()
            .collect();
    let raw = generated
        .iter()
        .map(|g| {
            let t = g.imu.time_ns as f64 * 1e-9;
            let temperature =
                SensorTemperature::Imu(Celsius(20.0 + 12.0 * (1.0 - (-t / 1200.0).exp())));
            truth.forward(&g.imu.with_temperature(temperature))
        })
        .collect();
    (generated, raw)
}

fn position(g: &GeneratedSample) -> Position {
    Position::new(g.truth.lat_rad(), g.truth.lon_rad(), g.truth.height_m()).unwrap()
}

fn nav_config() -> Config {
    let mut config = Config::at_rate(RATE_HZ);
    config.vertical = VerticalChannel::Hold { height_m: 0.0 };
    config
}

#[test]
fn align_by_pushing_then_navigate_raw_samples() {
    let truth = ThermalTruth::new(2.0);
    let table = table(&truth);
    let (generated, raw) = drive(&truth, 600.0);
    let mut compensator = ModelSpec::PiecewiseLinear
        .compensator(&table, OutOfRange::default())
        .unwrap();
    let n_align = (PARKED_S * RATE_HZ) as usize;
    let here = position(&generated[0]);
    let config = StaticAlignerConfig::new(
        here,
        AlignmentTiming {
            rate_hz: RATE_HZ,
            coarse_s: 120.0,
            fine_s: 180.0,
        },
    )
    .unwrap();
    let mut aligner = StaticAligner::new(&config).unwrap();
    let mut k = 0;
    while !aligner.is_complete() {
        let c = compensator.compensate(&raw[k]);
        assert!(c.flags.is_empty());
        aligner.push(&BodySample::<Rfu>::new(c.sample)).unwrap();
        k += 1;
    }
    assert_eq!(k, n_align);
    let alignment = aligner.finish().unwrap();
    let truth_end = generated[n_align - 1].truth;
    let heading_error = (alignment.euler.heading_rad - truth_end.euler().heading_rad).to_degrees();
    eprintln!(
        "alignment: heading error {heading_error:.4}° (σ {:.4}°), gyro bias estimate {:?} rad/s",
        alignment.sigma.heading_rad.to_degrees(),
        alignment.gyro_bias_rad_s
    );
    assert!(heading_error.abs() < 0.05, "{heading_error}");
    let mut chain = CompensatedNavigator::<_, EnuRfu>::from_alignment(
        compensator,
        &alignment,
        &here,
        nav_config(),
    )
    .unwrap();
    // The correction is the alignment's bias estimates.
    assert_eq!(
        chain.compensator().correction().gyro.bias().as_slice(),
        &alignment.gyro_bias_rad_s
    );
    let mut last = None;
    for (s, g) in raw[n_align..].iter().zip(&generated[n_align..]) {
        let step = chain.push(&BodySample::new(*s));
        assert!(step.is_clean(), "{step:?}");
        if step.advanced() {
            last = Some(NavErrors::between(chain.state(), &g.truth, 0.0));
        }
    }
    let e = last.unwrap();
    eprintln!(
        "600 s of driving after alignment: horizontal error {:.2} m",
        e.horizontal_m()
    );
    // Noise-free sensor, exact table at the nodes: the error is the PWL residual and the
    // alignment's, a few metres after 10 minutes.
    assert!(e.horizontal_m() < 20.0, "{}", e.horizontal_m());
}

/// Navigates the drive through a chain from the true start after the parked part, with `edit`
/// applied to each raw sample; returns the final state and every step that was not clean.
fn chain_run(
    algorithm: Algorithm,
    table: &NodeTable,
    generated: &[GeneratedSample],
    raw: &[IncrementSample],
    fallback: TemperatureFallback,
    edit: impl Fn(usize, &IncrementSample) -> Option<IncrementSample>,
) -> (sins_nav::NavState, Vec<(usize, sins_nav::ChainStep)>) {
    let n_align = (PARKED_S * RATE_HZ) as usize;
    let start = generated[n_align - 1].truth;
    let compensator = ModelSpec::PiecewiseLinear
        .compensator(table, OutOfRange::default())
        .unwrap();
    let mut config = nav_config();
    config.algorithm = algorithm;
    let navigator = Navigator::<EnuRfu>::new(Strapdown::new(config, start).unwrap());
    let mut chain =
        CompensatedNavigator::new(compensator, navigator).with_temperature_fallback(fallback);
    let mut flagged = Vec::new();
    for (k, s) in raw.iter().enumerate().skip(n_align) {
        if let Some(s) = edit(k, s) {
            let step = chain.push(&BodySample::new(s));
            if !step.is_clean() {
                flagged.push((k, step));
            }
        }
    }
    (*chain.state(), flagged)
}

#[test]
fn bad_input_never_stops_the_chain() {
    for algorithm in [Algorithm::TwoSample, Algorithm::OneSample] {
        bad_input_in(algorithm);
    }
}

fn bad_input_in(algorithm: Algorithm) {
    let truth = ThermalTruth::new(2.0);
    let table = table(&truth);
    let (generated, raw) = drive(&truth, 300.0);
    let fallback = TemperatureFallback::default();
    let (clean, flagged) = chain_run(algorithm, &table, &generated, &raw, fallback, |_, s| {
        Some(*s)
    });
    assert!(flagged.is_empty());
    let start = (400.0 * RATE_HZ) as usize;
    let gap = |a: &sins_nav::NavState| NavErrors::between(a, &clean, 0.0).horizontal_m();
    // A burst of 500 missing temperatures (5 s): compensated with the last reading.
    let (state, flagged) = chain_run(algorithm, &table, &generated, &raw, fallback, |k, s| {
        Some(if (start..start + 500).contains(&k) {
            s.with_temperature(SensorTemperature::Unknown)
        } else {
            *s
        })
    });
    assert_eq!(flagged.len(), 500);
    for (k, step) in &flagged {
        assert!(
            matches!(step.temperature, TemperatureUse::Held { age_ns } if age_ns == (*k - start + 1) as i64 * 10_000_000)
        );
        assert!(step.compensation.is_empty() && step.nav.is_clean());
    }
    eprintln!(
        "500 missing temperatures: {:.2e} m from the clean run",
        gap(&state)
    );
    assert!(gap(&state) < 1e-3);
    // Without a fallback the compensator's NaN reaches the navigator, which bridges.
    let (state, flagged) = chain_run(
        algorithm,
        &table,
        &generated,
        &raw,
        TemperatureFallback::Never,
        |k, s| {
            Some(if (start..start + 50).contains(&k) {
                s.with_temperature(SensorTemperature::Imu(Celsius(f64::NAN)))
            } else {
                *s
            })
        },
    );
    assert_eq!(flagged.len(), 50);
    for (_, step) in &flagged {
        assert_eq!(step.temperature, TemperatureUse::Missing);
        assert!(
            step.compensation
                .contains(CompensationFlags::NON_FINITE_TEMPERATURE)
        );
        assert!(step.nav.flags.contains(NavFlags::SAMPLE_REPLACED));
    }
    eprintln!(
        "50 NaN temperatures, no fallback: {:.3} m from the clean run",
        gap(&state)
    );
    assert!(gap(&state) < 0.05);
    // A NaN sample and three dropped ones.
    let (state, flagged) = chain_run(algorithm, &table, &generated, &raw, fallback, |k, s| {
        if k == start {
            Some(s.with_values(s.gyro * f64::NAN, s.accel))
        } else if (start + 100..start + 103).contains(&k) {
            None
        } else {
            Some(*s)
        }
    });
    assert_eq!(flagged.len(), 2, "{flagged:?}");
    assert!(
        flagged[0]
            .1
            .compensation
            .contains(CompensationFlags::NON_FINITE_INPUT)
    );
    assert!(flagged[0].1.nav.flags.contains(NavFlags::SAMPLE_REPLACED));
    assert_eq!(flagged[1].1.nav.flags, NavFlags::GAP_BRIDGED);
    assert!(gap(&state) < 0.01, "{}", gap(&state));
}

#[test]
fn a_sensor_in_rfu_navigated_in_ned() {
    let truth = ThermalTruth::new(2.0);
    let table = table(&truth);
    let (generated, raw) = drive(&truth, 120.0);
    let start = generated[0].truth;
    let comp = || {
        ModelSpec::PiecewiseLinear
            .compensator(&table, OutOfRange::default())
            .unwrap()
    };
    let mut enu = CompensatedNavigator::new(
        comp(),
        Navigator::<EnuRfu>::new(Strapdown::new(nav_config(), start).unwrap()),
    );
    // Calibrated in RFU, navigated in NED/FRD: compensated in RFU, then converted exactly.
    let mut ned: CompensatedNavigator<_, NedFrd, Strapdown, Rfu> =
        CompensatedNavigator::in_sensor_frame(
            comp(),
            Navigator::<NedFrd>::new(Strapdown::new(nav_config(), start).unwrap()),
        );
    for s in &raw[1..] {
        let rfu = BodySample::<Rfu>::new(*s);
        assert!(enu.push(&rfu).is_clean());
        assert!(ned.push(&rfu).is_clean());
    }
    assert_eq!(enu.state(), ned.state(), "the same trajectory, bit for bit");
    let v_ned = ned.velocity();
    assert_eq!(v_ned.to_enu().into_raw(), enu.velocity().into_raw());
    // FRD data are converted by the caller before an ENU/RFU chain: exact both ways.
    let frd: BodySample<Frd> = BodySample::<Rfu>::new(raw[5]).to_frd();
    assert_eq!(frd.to_rfu().into_inner(), raw[5]);
}

/// A raw stream with every kind of fault the chain handles: missing and NaN temperatures (held,
/// then too old to hold), per-sensor temperatures, one out of the nodes' range, a NaN
/// sample, a zero interval, dropped samples and a time stamp going backwards.
fn faulty_stream(raw: &[IncrementSample]) -> Vec<BodySample<Rfu>> {
    let mut out = Vec::with_capacity(raw.len());
    for (k, s) in raw.iter().enumerate().skip(1) {
        let s = match k {
            1200..=1210 | 8100..=8110 => {
                s.with_temperature(SensorTemperature::Imu(Celsius(f64::NAN)))
            }
            1000..=1099 | 2000..=8200 => s.with_temperature(SensorTemperature::Unknown),
            1300..=1400 => {
                let c = Celsius(24.0 + 1e-3 * k as f64);
                s.with_temperature(SensorTemperature::PerSensor {
                    gyro: [c; 3],
                    accel: [c; 3],
                })
            }
            1500 => s.with_temperature(SensorTemperature::Imu(Celsius(75.0))),
            1600 => s.with_values(s.gyro * f64::NAN, s.accel),
            1700 => IncrementSample::new(s.time_ns, 0, s.gyro, s.accel, s.temperature),
            1800..=1802 => continue,
            _ => *s,
        };
        out.push(BodySample::new(s));
        if k == 1900 {
            // A repeated time stamp: rejected.
            out.push(BodySample::new(s));
        }
    }
    out
}

/// `push_block` is `push` sample by sample, bit for bit, over blocks of every awkward length
/// (one sample, a stage less one, a stage, a stage and one, many stages), with every fault of
/// [`faulty_stream`], in a chain whose sensor frame differs from its navigation frame.
#[test]
fn a_block_push_is_the_per_sample_push_bit_for_bit() {
    let truth = ThermalTruth::new(2.0);
    let table = table(&truth);
    let (generated, raw) = drive(&truth, 120.0);
    let raw = faulty_stream(&raw);
    let start = generated[0].truth;
    let chain = || -> CompensatedNavigator<_, NedFrd, Strapdown, Rfu> {
        CompensatedNavigator::in_sensor_frame(
            ModelSpec::PiecewiseLinear
                .compensator(&table, OutOfRange::default())
                .unwrap(),
            Navigator::<NedFrd>::new(Strapdown::new(nav_config(), start).unwrap()),
        )
    };
    let (mut one, mut block) = (chain(), chain());
    let stage = sins_nav::CHAIN_STAGE;
    let lengths = [1, stage - 1, stage, stage + 1, 7 * stage + 3, 1, 2];
    let mut steps = vec![sins_nav::ChainStep::default(); raw.len()];
    let (mut at, mut i) = (0, 0);
    let mut seen = CompensationFlags::empty();
    let mut uses = [false; 3];
    while at < raw.len() {
        let n = lengths[i % lengths.len()].min(raw.len() - at);
        i += 1;
        let (raw, steps) = (&raw[at..at + n], &mut steps[at..at + n]);
        block.push_block(raw, steps).unwrap();
        for (s, step) in raw.iter().zip(steps.iter()) {
            let expected = one.push(s);
            assert_eq!(*step, expected, "sample at {} ns", s.sample().time_ns);
            seen |= step.compensation;
            uses[match step.temperature {
                TemperatureUse::Measured => 0,
                TemperatureUse::Held { .. } => 1,
                TemperatureUse::Missing => 2,
            }] = true;
        }
        assert_eq!(
            format!("{:?}", block.state()),
            format!("{:?}", one.state()),
            "after {} samples",
            at + n
        );
        at += n;
    }
    // The faults were there to be matched.
    for flag in [
        CompensationFlags::MISSING_TEMPERATURE,
        CompensationFlags::NON_FINITE_TEMPERATURE,
        CompensationFlags::TEMPERATURE_OUT_OF_RANGE,
        CompensationFlags::NON_FINITE_INPUT,
        CompensationFlags::BAD_INTERVAL,
    ] {
        assert!(seen.contains(flag), "{flag:?} not in {seen:?}");
    }
    assert_eq!(uses, [true; 3], "measured, held and missing temperatures");
    assert!(steps.iter().any(|s| s.nav.flags.is_rejected()));
    assert!(
        steps
            .iter()
            .any(|s| s.nav.flags.contains(NavFlags::GAP_BRIDGED))
    );
    assert_eq!(block.state(), one.state(), "finite at the end, and equal");
}

#[test]
fn a_block_push_refuses_a_steps_slice_of_another_length() {
    let truth = ThermalTruth::new(2.0);
    let table = table(&truth);
    let (generated, raw) = drive(&truth, 1.0);
    let mut chain = CompensatedNavigator::new(
        ModelSpec::PiecewiseLinear
            .compensator(&table, OutOfRange::default())
            .unwrap(),
        Navigator::<EnuRfu>::new(Strapdown::new(nav_config(), generated[0].truth).unwrap()),
    );
    let raw: Vec<BodySample<Rfu>> = raw[1..].iter().map(|s| BodySample::new(*s)).collect();
    let before = *chain.state();
    let mut steps = vec![sins_nav::ChainStep::default(); raw.len() - 1];
    let err = chain.push_block(&raw, &mut steps).unwrap_err();
    assert!(
        matches!(err, sins_nav::Error::LengthMismatch { found, expected, .. } if found + 1 == expected),
        "{err}"
    );
    assert_eq!(*chain.state(), before, "nothing pushed");
    let mut steps = vec![sins_nav::ChainStep::default(); raw.len()];
    chain.push_block(&raw, &mut steps).unwrap();
    assert!(steps.iter().all(|s| s.is_clean()));
    assert!(chain.state().time_ns() > before.time_ns());
}
