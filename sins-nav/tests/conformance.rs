//! The conformance suite of the `Mechanization` trait, run on every configuration of
//! `Strapdown`: a perfect IMU at rest stays at rest, a rejected sample changes nothing, and no
//! sequence of samples (random time steps, NaN, infinities, absurd magnitudes) panics or leaves
//! an invalid state.

use nalgebra::Vector3;
use proptest::prelude::*;
use sins_model::frames::{Rfu, Vector};
use sins_model::{BodySample, EnuRfu, EulerAngles, IncrementSample, Mechanization, NavFlags};
use sins_nav::{
    Algorithm, Config, Earth, MAX_LATITUDE_RAD, NavErrors, NavState, Strapdown, VerticalChannel,
};

fn start() -> NavState {
    NavState::from_euler::<EnuRfu>(
        0,
        0.7,
        2.0,
        0.0,
        Vector::zeros(),
        EulerAngles::from_degrees(1.0, -2.0, 30.0),
    )
    .unwrap()
}

fn configurations() -> Vec<(&'static str, Config)> {
    let base = Config::at_rate(100.0);
    let mut out = Vec::new();
    for (name, algorithm) in [
        ("two-sample", Algorithm::TwoSample),
        ("one-sample", Algorithm::OneSample),
    ] {
        let mut c = base;
        c.algorithm = algorithm;
        c.vertical = VerticalChannel::Hold { height_m: 0.0 };
        out.push((name, c));
        let mut free = c;
        free.vertical = VerticalChannel::Free;
        free.midpoint_extrapolation = false;
        out.push((name, free));
        let mut damped = c;
        damped.vertical = VerticalChannel::Damped {
            time_constant_s: 30.0,
        };
        out.push((name, damped));
    }
    out
}

/// The suite for one mechanization factory.
fn check_mechanization<M: Mechanization<Body = Rfu, State = NavState>>(
    name: &str,
    make: impl Fn() -> M,
) {
    let earth = Earth::wgs84();
    let s0 = start();
    let c_n_b = s0.attitude_enu().dcm().transpose();
    let w = c_n_b * earth.earth_rate_enu(s0.lat_rad()) * 0.01;
    let f = c_n_b * Vector3::new(0.0, 0.0, earth.gravity_magnitude(s0.lat_rad(), 0.0)) * 0.01;
    let rest = |k: i64| {
        BodySample::<Rfu>::new(IncrementSample::new(
            k * 10_000_000,
            10_000_000,
            w,
            f,
            Default::default(),
        ))
    };
    // At rest for 60 s.
    let mut m = make();
    for k in 1..=6000 {
        assert!(m.push(&rest(k)).is_clean(), "{name}");
    }
    let e = NavErrors::between(m.state(), &s0.at_time(m.state().time_ns()), 60.0);
    assert!(
        e.horizontal_m() < 1e-3 && e.up_m.abs() < 1e-2,
        "{name}: {e:?}"
    );
    // A rejected sample changes nothing.
    let before = *m.state();
    let step = m.push(&rest(6000));
    assert!(step.flags.contains(NavFlags::TIME_NOT_INCREASING) && !step.advanced);
    assert_eq!(*m.state(), before, "{name}");
}

#[test]
fn every_configuration_conforms() {
    for (name, config) in configurations() {
        check_mechanization(name, || Strapdown::new(config, start()).unwrap());
    }
}

/// Anything a broken logger can send.
fn hostile_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e-2..1e-2f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-1e308),
        1 => -1e6..1e6f64,
    ]
}

fn hostile_sample() -> impl Strategy<Value = (i64, i64, [f64; 6])> {
    (
        prop_oneof![
            8 => Just(10_000_000i64),
            1 => -20_000_000..50_000_000i64,
            1 => Just(i64::MAX / 2),
            1 => Just(i64::MIN / 2),
        ],
        prop_oneof![4 => Just(10_000_000i64), 1 => any::<i64>()],
        prop::array::uniform6(hostile_value()),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn no_sequence_panics_or_leaves_an_invalid_state(
        samples in prop::collection::vec(hostile_sample(), 1..200)
    ) {
        for (name, config) in configurations() {
            let mut nav = Strapdown::new(config, start()).unwrap();
            let mut t: i64 = 0;
            for (dt, interval, v) in &samples {
                t = t.saturating_add(*dt);
                let s = IncrementSample::new(
                    t,
                    *interval,
                    Vector3::new(v[0], v[1], v[2]),
                    Vector3::new(v[3], v[4], v[5] + 0.098),
                    Default::default(),
                );
                let _ = nav.push(&BodySample::<Rfu>::new(s));
                let st = nav.state();
                prop_assert!(
                    st.lat_rad().is_finite() && st.lat_rad().abs() <= MAX_LATITUDE_RAD,
                    "{}: {:?}", name, st
                );
                prop_assert!(st.lon_rad().is_finite() && st.height_m().is_finite());
                prop_assert!(st.velocity::<EnuRfu>().raw().iter().all(|v| v.is_finite()));
                prop_assert!(st.euler().heading_rad.is_finite());
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// The `navigate` and `align` entry points on hostile data: an `Err` or an `Ok`, never a
    /// panic, and never a non-finite trajectory row.
    #[test]
    fn replay_and_alignment_never_panic(
        samples in prop::collection::vec(hostile_sample(), 3..150)
    ) {
        use sins_io::{Convention, InitialConditions, ReplayOptions, replay};
        let mut t: i64 = 0;
        let data: Vec<IncrementSample> = samples
            .iter()
            .map(|(dt, interval, v)| {
                t = t.saturating_add(*dt);
                IncrementSample::new(
                    t,
                    *interval,
                    Vector3::new(v[0], v[1], v[2]),
                    Vector3::new(v[3], v[4], v[5] + 0.098),
                    Default::default(),
                )
            })
            .collect();
        let init = InitialConditions {
            time_s: data[0].time_ns as f64 * 1e-9,
            lat_deg: 40.0,
            lon_deg: 116.0,
            h_m: 0.0,
            vel_mps: [0.0; 3],
            roll_deg: 0.0,
            pitch_deg: 0.0,
            heading_deg: 0.0,
        };
        for frame in [Convention::Enu, Convention::Ned] {
            let options = ReplayOptions {
                frame,
                gravity: sins_model::earth::GravityModel::Somigliana,
                hold_height: false,
                algorithm: Algorithm::OneSample,
            };
            if let Ok(r) = replay(&data, &init, &options) {
                for row in &r.rows {
                    prop_assert!(row.state.lat_rad().is_finite() && row.state.height_m().is_finite());
                }
            }
        }
        let earth = Earth::wgs84();
        let _ = sins_nav::coarse_analytic(&data);
        if let Ok(a) = sins_nav::coarse_inertial(&data, 0.7, 0.0, &earth) {
            let _ = sins_nav::fine_alignment(&data, &a, 0.7, 2.0, 0.0, &earth, &Default::default());
        }
    }
}
