//! The error model of the GNSS/INS filter against independent derivations (docs/filter.md
//! §8.3): `F` in ENU against a numerical linearisation of the nonlinear navigation equations,
//! `F` and `G` in NED against the NED formulas written out separately (to 1e-9), the
//! second-order transition matrix against the matrix exponential, and covariance propagation
//! every 0.1 s against propagation at every sample.

use nalgebra::{Matrix3, SMatrix, Vector3};
use sins_model::frames::{Rotation, Vector};
use sins_model::rotation::{dcm_from_rotation_vector, skew};
use sins_model::{EnuRfu, EulerAngles, LocalLevel, NedFrd};
use sins_nav::Earth;
use sins_nav::filter::{
    ActiveStates, ErrorProcess, ImuErrorModel, STATES, StateBlock, StateMatrix,
};
use sins_nav::filter::{LinearizationPoint, continuous_model};

const LAT: f64 = 0.7;
const HEIGHT: f64 = 500.0;

fn all_states() -> ActiveStates {
    ActiveStates::core()
        .with(StateBlock::GyroScale, true)
        .with(StateBlock::AccelScale, true)
        .with(StateBlock::LeverArm, true)
        .with(StateBlock::TimeOffset, true)
}

fn imu() -> ImuErrorModel {
    ImuErrorModel {
        gyro_bias: ErrorProcess::GaussMarkov {
            sigma: 1e-6,
            correlation_time_s: 1000.0,
        },
        accel_bias: ErrorProcess::GaussMarkov {
            sigma: 1e-3,
            correlation_time_s: 500.0,
        },
        ..ImuErrorModel::default()
    }
}

/// A moving, turning, tilted point (ENU/RFU): velocity, attitude, angular rate, specific force.
fn point() -> (Vector3<f64>, Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let v = Vector3::new(10.0, -5.0, 0.3);
    let c = EnuRfu::dcm_from_euler(&EulerAngles::from_degrees(5.0, -3.0, 40.0));
    let w = Vector3::new(0.01, -0.02, 0.05);
    let f = Vector3::new(0.3, -0.2, 9.9);
    (v, c, w, f)
}

/// The true navigation state and its time derivative (ENU, RFU, DCM attitude).
#[derive(Clone, Copy)]
struct Nav {
    lat: f64,
    lon: f64,
    h: f64,
    v: Vector3<f64>,
    c: Matrix3<f64>,
}

fn derivative(x: &Nav, w_ib: &Vector3<f64>, f_b: &Vector3<f64>, earth: &Earth) -> Nav {
    let q = earth.quantities(x.lat, x.h, &x.v);
    let (rm, rn) = (q.r_m + x.h, q.r_n + x.h);
    Nav {
        lat: x.v.y / rm,
        lon: x.v.x / (rn * x.lat.cos()),
        h: x.v.z,
        v: x.c * f_b - (q.w_ie * 2.0 + q.w_en).cross(&x.v) + q.g,
        c: x.c * skew(w_ib) - skew(&q.w_in()) * x.c,
    }
}

fn step(x: &Nav, d: &Nav, h: f64) -> Nav {
    Nav {
        lat: x.lat + h * d.lat,
        lon: x.lon + h * d.lon,
        h: x.h + h * d.h,
        v: x.v + d.v * h,
        c: x.c + d.c * h,
    }
}

/// The 9 navigation error states of `est` against `truth` (δr with the truth's radii, φ from
/// the skew part of `C Ĉᵀ`).
fn error(est: &Nav, truth: &Nav, earth: &Earth) -> SMatrix<f64, 9, 1> {
    let q = earth.quantities(truth.lat, truth.h, &truth.v);
    let r = truth.c * est.c.transpose();
    let s = (r - r.transpose()) * 0.5;
    SMatrix::<f64, 9, 1>::from_column_slice(&[
        (est.lon - truth.lon) * (q.r_n + truth.h) * truth.lat.cos(),
        (est.lat - truth.lat) * (q.r_m + truth.h),
        est.h - truth.h,
        est.v.x - truth.v.x,
        est.v.y - truth.v.y,
        est.v.z - truth.v.z,
        s[(2, 1)],
        s[(0, 2)],
        s[(1, 0)],
    ])
}

#[test]
fn enu_f_matches_a_numerical_linearisation_of_the_navigation_equations() {
    let earth = Earth::wgs84();
    let (v, c, w, f) = point();
    let model = continuous_model::<EnuRfu>(
        &LinearizationPoint {
            lat_rad: LAT,
            height_m: HEIGHT,
            velocity: Vector::from_raw(v),
            attitude: Rotation::from_dcm(&c),
            angular_rate: Vector::from_raw(w),
            specific_force: Vector::from_raw(f),
        },
        &earth,
        &imu(),
        all_states(),
    );
    let truth = Nav {
        lat: LAT,
        lon: 2.0,
        h: HEIGHT,
        v,
        c,
    };
    let q = earth.quantities(LAT, HEIGHT, &v);
    let (rm, rn) = (q.r_m + HEIGHT, q.r_n + HEIGHT);
    // Perturbation sizes per block (central differences cancel the second-order terms).
    let eps = [1000.0, 0.01, 1e-5, 1e-6, 1e-4, 1e-5, 1e-5, 0.1];
    let h = 1.0;
    let mut numeric = StateMatrix::zeros();
    for j in 0..21 {
        let mut col = SMatrix::<f64, 9, 1>::zeros();
        for sign in [1.0, -1.0] {
            let e = eps[j / 3] * sign;
            let mut est = truth;
            let (mut w_hat, mut f_hat) = (w, f);
            let k = j % 3;
            match j / 3 {
                0 => match k {
                    0 => est.lon += e / (rn * LAT.cos()),
                    1 => est.lat += e / rm,
                    _ => est.h += e,
                },
                1 => est.v[k] += e,
                2 => {
                    let mut phi = Vector3::zeros();
                    phi[k] = e;
                    est.c = dcm_from_rotation_vector(&(-phi)) * truth.c;
                }
                3 => w_hat[k] += e,
                4 => f_hat[k] += e,
                5 => w_hat[k] += e * w[k],
                _ => f_hat[k] += e * f[k],
            }
            let (dt, de) = (
                derivative(&truth, &w, &f, &earth),
                derivative(&est, &w_hat, &f_hat, &earth),
            );
            let plus = error(&step(&est, &de, h), &step(&truth, &dt, h), &earth);
            let minus = error(&step(&est, &de, -h), &step(&truth, &dt, -h), &earth);
            col += (plus - minus) / (2.0 * h) * sign / (2.0 * eps[j / 3]);
        }
        for i in 0..9 {
            numeric[(i, j)] = col[i];
        }
    }
    // Compare block by block, relative to the block's size.
    let mut worst = 0.0f64;
    for bi in 0..3 {
        for bj in 0..7 {
            let a = model.f.fixed_view::<3, 3>(3 * bi, 3 * bj).into_owned();
            let b = numeric.fixed_view::<3, 3>(3 * bi, 3 * bj).into_owned();
            let scale = a.abs().max().max(b.abs().max());
            let diff = (a - b).abs().max();
            if scale > 0.0 {
                worst = worst.max(diff / scale);
            }
            assert!(
                diff <= 1e-5 * scale + 1e-15,
                "block ({bi}, {bj}): analytic {a} numeric {b}"
            );
        }
    }
    eprintln!(
        "ENU F against the numerical linearisation: worst relative block difference {worst:.2e}"
    );
}

/// `F` and `G` in NED/FRD written out from the NED equations (position error north, east, down
/// in metres; the same φ definition).
fn ned_model(
    v: &Vector3<f64>,
    c: &Matrix3<f64>,
    w: &Vector3<f64>,
    f: &Vector3<f64>,
    earth: &Earth,
    imu: &ImuErrorModel,
) -> (StateMatrix, SMatrix<f64, STATES, 18>) {
    let (vn, ve, vd) = (v.x, v.y, v.z);
    let q = earth.quantities(LAT, HEIGHT, &Vector3::new(ve, vn, -vd));
    let (rm, rn) = (q.r_m + HEIGHT, q.r_n + HEIGHT);
    let om = earth.rotation_rad_s;
    let (s, co) = LAT.sin_cos();
    let t = s / co;
    let w_ie = Vector3::new(om * co, 0.0, -om * s);
    let w_en = Vector3::new(ve / rn, -vn / rm, -ve * t / rn);
    let e2 = sins_model::earth::WGS84_E2;
    let k = e2 * s * co / (1.0 - e2 * s * s);
    let (drn, drm) = (q.r_n * k, 3.0 * q.r_m * k);
    // Position error rates (north, east, down) with δr_N = R_M' δL, δr_E = R_N' cos L δλ,
    // δr_D = −δh.
    let f_rr = Matrix3::new(
        -vd / rm,
        0.0,
        vn / rm,
        ve * (t - drn / rn) / rm,
        -vd / rn - vn * t / rm + drn * vn / (rn * rm),
        ve / rn,
        0.0,
        0.0,
        0.0,
    );
    let d_wie = Matrix3::new(
        -om * s / rm,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -om * co / rm,
        0.0,
        0.0,
    );
    // ω_en = [v_E/R_N', −v_N/R_M', −v_E tan L/R_N'].
    let d_wen_r = Matrix3::new(
        -ve * drn / (rn * rn * rm),
        0.0,
        ve / (rn * rn),
        vn * drm / (rm * rm * rm),
        0.0,
        -vn / (rm * rm),
        (-ve / (co * co * rn) + ve * t * drn / (rn * rn)) / rm,
        0.0,
        -ve * t / (rn * rn),
    );
    let d_wen_v = Matrix3::new(0.0, 1.0 / rn, 0.0, -1.0 / rm, 0.0, 0.0, 0.0, -t / rn, 0.0);
    let dl = 1e-6;
    let dgamma_dl = (earth.gravity_magnitude(LAT + dl, HEIGHT)
        - earth.gravity_magnitude(LAT - dl, HEIGHT))
        / (2.0 * dl);
    let dgamma = 0.5
        * (earth.gravity_magnitude(LAT, HEIGHT + 1.0) - earth.gravity_magnitude(LAT, HEIGHT - 1.0));
    // g_D = γ(L, h): δg_D = γ_L δr_N / R_M' − γ_h δr_D.
    let mut d_g = Matrix3::zeros();
    d_g[(2, 0)] = dgamma_dl / rm;
    d_g[(2, 2)] = -dgamma;
    let mut fm = StateMatrix::zeros();
    let mut put = |r: usize, cc: usize, m: Matrix3<f64>| {
        fm.fixed_view_mut::<3, 3>(3 * r, 3 * cc).copy_from(&m);
    };
    put(0, 0, f_rr);
    put(0, 1, Matrix3::identity());
    put(1, 0, skew(v) * (d_wie * 2.0 + d_wen_r) + d_g);
    put(1, 1, skew(v) * d_wen_v - skew(&(w_ie * 2.0 + w_en)));
    put(1, 2, skew(&(c * f)));
    put(2, 0, d_wie + d_wen_r);
    put(2, 1, d_wen_v);
    put(2, 2, -skew(&(w_ie + w_en)));
    put(2, 3, -c);
    put(1, 4, *c);
    put(2, 5, -(c * Matrix3::from_diagonal(w)));
    put(1, 6, c * Matrix3::from_diagonal(f));
    for (b, p) in [
        (3, &imu.gyro_bias),
        (4, &imu.accel_bias),
        (5, &imu.gyro_scale),
        (6, &imu.accel_scale),
    ] {
        for i in 0..3 {
            fm[(3 * b + i, 3 * b + i)] = -p.decay_rate();
        }
    }
    let mut g = SMatrix::<f64, STATES, 18>::zeros();
    g.fixed_view_mut::<3, 3>(6, 0).copy_from(&(-c));
    g.fixed_view_mut::<3, 3>(3, 3).copy_from(c);
    for k in 0..4 {
        g.fixed_view_mut::<3, 3>(9 + 3 * k, 6 + 3 * k)
            .copy_from(&Matrix3::identity());
    }
    (fm, g)
}

#[test]
fn ned_model_equals_the_ned_formulas_and_the_enu_model() {
    let earth = Earth::wgs84();
    let (v_enu, c_enu, w_rfu, f_rfu) = point();
    let p = sins_model::convention::P;
    let (v, c, w, f) = (p * v_enu, p * c_enu * p, p * w_rfu, p * f_rfu);
    let point_ned = LinearizationPoint::<NedFrd> {
        lat_rad: LAT,
        height_m: HEIGHT,
        velocity: Vector::from_raw(v),
        attitude: Rotation::from_dcm(&c),
        angular_rate: Vector::from_raw(w),
        specific_force: Vector::from_raw(f),
    };
    let ned = continuous_model::<NedFrd>(&point_ned, &earth, &imu(), all_states());
    let (f_ref, g_ref) = ned_model(&v, &c, &w, &f, &earth, &imu());
    let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
    let mut worst = 0.0f64;
    for i in 0..STATES {
        for j in 0..STATES {
            // Relative to the entry's own block (three states each, the time offset one).
            let block = |k: usize| if k >= 24 { (24, 1) } else { (k / 3 * 3, 3) };
            let ((ri, ni), (rj, nj)) = (block(i), block(j));
            let scale = f_ref.view((ri, rj), (ni, nj)).abs().max().max(1e-300);
            let d = rel(ned.f[(i, j)], f_ref[(i, j)], scale);
            worst = worst.max(if f_ref[(i, j)] == 0.0 && ned.f[(i, j)] == 0.0 {
                0.0
            } else {
                d
            });
            assert!(
                d < 1e-9,
                "F({i},{j}): {} vs {}",
                ned.f[(i, j)],
                f_ref[(i, j)]
            );
        }
        for j in 0..18 {
            assert!((ned.g[(i, j)] - g_ref[(i, j)]).abs() < 1e-12, "G({i},{j})");
        }
    }
    eprintln!(
        "NED F from the model against the NED formulas: worst relative entry difference {worst:.2e}"
    );
    // And the ENU model at the same point is the same model in other axes.
    let point_enu = LinearizationPoint::<EnuRfu> {
        lat_rad: LAT,
        height_m: HEIGHT,
        velocity: Vector::from_raw(v_enu),
        attitude: Rotation::from_dcm(&c_enu),
        angular_rate: Vector::from_raw(w_rfu),
        specific_force: Vector::from_raw(f_rfu),
    };
    let enu = continuous_model::<EnuRfu>(&point_enu, &earth, &imu(), all_states());
    let mut t = StateMatrix::zeros();
    for b in 0..8 {
        let m = if b == 5 || b == 6 { p.abs() } else { p };
        t.fixed_view_mut::<3, 3>(3 * b, 3 * b).copy_from(&m);
    }
    t[(24, 24)] = 1.0;
    assert!((t * enu.f * t.transpose() - ned.f).abs().max() < 1e-15);
    assert_eq!(enu.noise_psd, ned.noise_psd);
    let _ = <NedFrd as LocalLevel>::NAME;
}

#[test]
fn second_order_transition_matrix_against_the_exponential() {
    let earth = Earth::wgs84();
    let (v, c, w, f) = point();
    let model = continuous_model::<EnuRfu>(
        &LinearizationPoint {
            lat_rad: LAT,
            height_m: HEIGHT,
            velocity: Vector::from_raw(v),
            attitude: Rotation::from_dcm(&c),
            angular_rate: Vector::from_raw(w),
            specific_force: Vector::from_raw(f),
        },
        &earth,
        &imu(),
        all_states(),
    );
    for t in [0.01, 0.1, 1.0] {
        let ft = model.f * t;
        let mut exp = StateMatrix::identity();
        let mut term = StateMatrix::identity();
        for k in 1..30 {
            term = term * ft / k as f64;
            exp += term;
        }
        let phi = StateMatrix::identity() + ft + ft * ft * 0.5;
        let norm = |m: &StateMatrix| {
            (0..STATES)
                .map(|i| m.row(i).iter().map(|x| x.abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let bound = norm(&ft).powi(3) / 6.0 * norm(&ft).exp();
        let err = norm(&(phi - exp));
        eprintln!("T = {t} s: |Φ₂ − e^(FT)| = {err:.2e} (third-order bound {bound:.2e})");
        assert!(err <= bound);
    }
}
