//! A GNSS fix with a full receiver covariance (RTKLIB's `sdne/sdeu/sdun`, docs/filter.md §8.22):
//! the filter's whitened update against the textbook Kalman update with the full `R`, computed
//! here independently from the filter's own prior covariance.

mod sim;

use nalgebra::{Matrix3, Vector3};
use sins_model::frames::Rfu;
use sins_model::{BodySample, Corrected, EnuRfu, ImuModel};
use sins_nav::filter::{FilterConfig, GnssEpoch, GnssIns, RobustWeighting, StateBlock};
use sins_nav::{CompensatedNavigator, Config, Navigator};

use sim::{GnssPlan, ImuSimulator, ImuTruth, Rng, Scenario, matched_config};

type Chain = CompensatedNavigator<Corrected<ImuModel>, EnuRfu, GnssIns>;

/// A converged chain (30 s of fixes at 1 Hz) whose covariance is current at every sample, with
/// no gate, no robust weighting and no adaptive scale, so that one update is the plain one.
fn converged(scenario: &Scenario) -> Chain {
    let config = FilterConfig {
        robust: RobustWeighting::None,
        adaptive_noise: false,
        gating_sigma: None,
        covariance_interval_ns: (1e9 / scenario.rate_hz) as i64,
        ..matched_config()
    };
    let filter = GnssIns::new(Config::at_rate(scenario.rate_hz), scenario.start, config).unwrap();
    let mut chain = CompensatedNavigator::new(
        Corrected::new(ImuModel::ideal(), ImuModel::ideal()),
        Navigator::new(filter),
    );
    let mut rng = Rng::new(11);
    let mut sim = ImuSimulator::new(ImuTruth::draw(&mut rng), 11);
    let plan = GnssPlan::standard();
    let mut next_s = 1;
    for g in &scenario.samples {
        chain.push(&BodySample::<Rfu>::new(sim.corrupt(&g.imu)));
        let now = chain.state().time_ns();
        if now >= next_s * 1_000_000_000 {
            let fix = plan.fix(scenario.truth_at(now), &Vector3::zeros(), &mut rng);
            chain.push_gnss(&fix).unwrap();
            next_s += 1;
        }
    }
    chain
}

/// The fix of the chain's own position moved by `offset_enu_m`, at the filter's time, with
/// these sigmas and cross-covariances.
fn fix_at(
    chain: &Chain,
    offset_enu_m: Vector3<f64>,
    sigma: [f64; 3],
    cross: [f64; 3],
) -> GnssEpoch {
    let s = chain.state();
    let (rm, rn_cos) = (
        6_378_137.0 + s.height_m(),
        (6_378_137.0 + s.height_m()) * s.lat_rad().cos(),
    );
    GnssEpoch {
        time_ns: s.time_ns(),
        lat_rad: s.lat_rad() + offset_enu_m.y / rm,
        lon_rad: s.lon_rad() + offset_enu_m.x / rn_cos,
        height_m: s.height_m() + offset_enu_m.z,
        sigma_enu_m: sigma,
        cross_covariance_m2: cross,
        velocity: None,
    }
}

fn full_r(sigma: [f64; 3], cross: [f64; 3]) -> Matrix3<f64> {
    let [en, nu, ue] = cross;
    Matrix3::new(
        sigma[0] * sigma[0],
        en,
        ue,
        en,
        sigma[1] * sigma[1],
        nu,
        ue,
        nu,
        sigma[2] * sigma[2],
    )
}

#[test]
fn a_correlated_fix_updates_as_the_full_covariance_kalman_update() {
    let scenario = Scenario::route(10.0, 30.0, 100.0);
    let chain = converged(&scenario);
    let sigma = [0.4, 0.6, 0.9];
    // Correlations 0.6 east-north, -0.3 north-up, 0.2 up-east (0.8, -0.5, 0.3 would not form a
    // covariance: the filter refuses it, filter_errors.rs).
    let cross = [0.6 * 0.4 * 0.6, -0.3 * 0.6 * 0.9, 0.2 * 0.9 * 0.4];
    let offset = Vector3::new(0.3, -0.2, 0.5);
    let pos = StateBlock::Position.offset();
    let p_block = |c: &Chain| -> Matrix3<f64> {
        c.filter()
            .covariance()
            .fixed_view::<3, 3>(pos, pos)
            .into_owned()
    };

    let mut correlated = chain.clone();
    assert_eq!(
        correlated.filter().covariance_time_ns(),
        correlated.state().time_ns()
    );
    let p = p_block(&correlated);
    let report = correlated
        .push_gnss(&fix_at(&correlated, offset, sigma, cross))
        .unwrap();
    assert!(report.accepted);

    // The oracle: S = P + R (H picks the position: no lever arm, the fix at the filter's time),
    // NIS = zᵀ S⁻¹ z, posterior P − P S⁻¹ P.
    let r = full_r(sigma, cross);
    let s = p + r;
    let s_inv = s.try_inverse().unwrap();
    let z = Vector3::from_column_slice(&report.innovation[..3]);
    // The innovation is reported in metres, not whitened: predicted − measured = −offset (to
    // the spherical radius used here for the geodetic offset).
    assert!(
        (z + offset).norm() < 0.01 * offset.norm(),
        "innovation {z:?}"
    );
    let nis = z.dot(&(s_inv * z));
    assert!(
        ((report.nis - nis) / nis).abs() < 1e-9,
        "NIS {} vs the oracle's {nis}",
        report.nis
    );
    for i in 0..3 {
        let expected = s[(i, i)].sqrt();
        assert!(((report.innovation_sigma[i] - expected) / expected).abs() < 1e-9);
    }
    let expected_post = p - p * s_inv * p;
    let post = p_block(&correlated);
    let scale = expected_post.norm();
    assert!(
        (post - expected_post).norm() < 1e-9 * scale,
        "posterior\n{post}\nvs the oracle's\n{expected_post}"
    );

    // And the cross terms mattered: the same fix read as uncorrelated leaves another posterior.
    let mut diagonal = chain.clone();
    diagonal
        .push_gnss(&fix_at(&diagonal, offset, sigma, [0.0; 3]))
        .unwrap();
    let post_diagonal = p_block(&diagonal);
    assert!((post_diagonal - expected_post).norm() > 1e-3 * scale);
    let s_diag_inv = (p + full_r(sigma, [0.0; 3])).try_inverse().unwrap();
    let expected_diagonal = p - p * s_diag_inv * p;
    assert!((post_diagonal - expected_diagonal).norm() < 1e-9 * scale);
}

#[test]
fn zero_cross_covariances_are_the_diagonal_update_bit_for_bit() {
    // An epoch with zero cross terms goes through the diagonal path: the same report and the
    // same state as before the full covariance existed (the other filter tests hold that state).
    let scenario = Scenario::route(10.0, 20.0, 100.0);
    let chain = converged(&scenario);
    let sigma = [0.4, 0.6, 0.9];
    let mut a = chain.clone();
    let mut b = chain.clone();
    let ra = a
        .push_gnss(&fix_at(&a, Vector3::new(0.1, 0.2, 0.3), sigma, [0.0; 3]))
        .unwrap();
    let rb = b
        .push_gnss(&fix_at(
            &b,
            Vector3::new(0.1, 0.2, 0.3),
            sigma,
            [-0.0, 0.0, 0.0],
        ))
        .unwrap();
    // (Debug text: the reports hold NaN for the absent velocity part.)
    assert_eq!(format!("{ra:?}"), format!("{rb:?}"));
    assert_eq!(a.filter().covariance(), b.filter().covariance());
}
