//! Initial alignment on compensated data: analytic coarse (SPEC §4.6), inertial-frame coarse
//! robust to base sway (§4.6.1), and a Kalman fine alignment on zero velocity (error model §4.8).
//!
//! Every method returns the attitude at the end of its window and a standard deviation of roll,
//! pitch and heading. The standard deviations cover the noise and the base motion seen in the
//! data; a constant sensor bias is not observable from a static window and is not in them (its
//! effect is SPEC O6: `φ_E = −∇_N/g`, `φ_N = ∇_E/g`, `φ_U = −ε_E/(ω_ie cos L) + ∇_E tan L/g`).

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};
use serde::Serialize;
use sins_model::frames::Rotation;
use sins_model::rotation::{
    dcm_from_quat, quat_from_dcm, quat_from_rotation_vector, rotation_vector_from_quat, skew,
};
use sins_model::units::ns_to_s;
use sins_model::{EulerAngles, IncrementSample, LocalLevel};

use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::mechanization::{Algorithm, Config, Mechanization, Strapdown, VerticalChannel};
use crate::state::NavState;

/// An alignment result (ENU/RFU inside; typed accessors for either convention).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Alignment {
    /// The method: `"analytic"`, `"inertial-frame"` or `"fine"`.
    pub method: &'static str,
    /// End of the window \[ns\].
    pub time_ns: i64,
    /// `q_b^n`, RFU -> ENU.
    #[serde(skip)]
    pub q_b_n: UnitQuaternion<f64>,
    /// Heading, pitch and roll.
    pub euler: EulerAngles,
    /// Standard deviations of roll, pitch and heading \[rad\] (the fields of an `EulerAngles`).
    pub sigma: EulerAngles,
    /// Estimated gyro bias, body axes \[rad/s\] (fine alignment only, zero otherwise).
    pub gyro_bias_rad_s: [f64; 3],
    /// Estimated accelerometer bias, body axes \[m/s²\] (fine alignment only).
    pub accel_bias_mps2: [f64; 3],
}

impl Alignment {
    fn new(
        method: &'static str,
        time_ns: i64,
        q_b_n: UnitQuaternion<f64>,
        phi_cov: &Matrix3<f64>,
    ) -> Self {
        Self {
            method,
            time_ns,
            q_b_n,
            euler: EulerAngles::from_dcm_enu(&dcm_from_quat(&q_b_n)),
            sigma: euler_sigma(&q_b_n, phi_cov),
            gyro_bias_rad_s: [0.0; 3],
            accel_bias_mps2: [0.0; 3],
        }
    }

    /// The attitude `C_b^n` in convention `C`.
    pub fn attitude<C: LocalLevel>(&self) -> Rotation<C::Body, C::Nav> {
        Rotation::from_quaternion(C::quat_from_enu(&self.q_b_n))
    }
}

/// Roll, pitch and heading standard deviations from the covariance of φ (ENU): pitch is the tilt
/// about the body right axis, roll about the forward axis, heading about Up.
fn euler_sigma(q_b_n: &UnitQuaternion<f64>, p: &Matrix3<f64>) -> EulerAngles {
    let c = dcm_from_quat(q_b_n);
    let (right, forward) = (c.column(0).into_owned(), c.column(1).into_owned());
    let var = |axis: &Vector3<f64>| (axis.transpose() * p * axis)[(0, 0)].max(0.0).sqrt();
    EulerAngles::new(var(&forward), var(&right), p[(2, 2)].max(0.0).sqrt())
}

/// Sums of increments and the window length from integer time stamps.
fn window(
    samples: &[IncrementSample],
    what: &'static str,
    needed: usize,
) -> Result<(Vector3<f64>, Vector3<f64>, f64)> {
    if samples.len() < needed {
        return Err(Error::TooFewSamples {
            what,
            needed,
            found: samples.len(),
        });
    }
    for s in samples {
        if !(s.gyro.sum() + s.accel.sum()).is_finite() {
            return Err(Error::NonFiniteIncrement { time_ns: s.time_ns });
        }
    }
    let (mut dth, mut dv) = (Vector3::zeros(), Vector3::zeros());
    for s in samples {
        dth += s.gyro;
        dv += s.accel;
    }
    let t =
        ns_to_s(samples[samples.len() - 1].time_ns - (samples[0].time_ns - samples[0].interval_ns));
    Ok((dth, dv, t))
}

/// The analytic (double-vector) attitude from mean angular rate and specific force, RFU->ENU:
/// `u_U = f̄/|f̄|`, `u_E = ω̄ × f̄/|ω̄ × f̄|`, `u_N = u_U × u_E`, `C_b^n = [u_Eᵀ; u_Nᵀ; u_Uᵀ]`.
pub fn double_vector(
    mean_rate: &Vector3<f64>,
    mean_force: &Vector3<f64>,
) -> Result<UnitQuaternion<f64>> {
    let f_norm = mean_force.norm();
    let east = mean_rate.cross(mean_force);
    if !(f_norm > 1.0 && east.norm() > 0.0) {
        return Err(Error::Unobservable {
            reason: "the mean specific force or the Earth rate across it is zero",
        });
    }
    let up = mean_force / f_norm;
    let east = east.normalize();
    let north = up.cross(&east);
    let c = Matrix3::from_rows(&[east.transpose(), north.transpose(), up.transpose()]);
    Ok(quat_from_dcm(&c))
}

/// Number of sub-windows for the batch-means standard deviation of the analytic method.
const BATCHES: usize = 10;

/// Analytic coarse alignment (SPEC §4.6) over the window of `samples` (RFU body axes).
///
/// The standard deviation comes from batch means: the window is cut in 10 sub-windows, each
/// aligned alone; the scatter of their tilt and heading errors, divided by √10, is the standard
/// deviation of the full-window result (it includes base sway, which does not average out).
pub fn coarse_analytic(samples: &[IncrementSample]) -> Result<Alignment> {
    let (dth, dv, t) = window(samples, "analytic coarse alignment", 2 * BATCHES)?;
    let q = double_vector(&(dth / t), &(dv / t))?;
    let per = samples.len() / BATCHES;
    let mut scatter = Matrix3::zeros();
    for b in 0..BATCHES {
        let part = &samples[b * per..(b + 1) * per];
        let (dth_b, dv_b, t_b) = window(part, "analytic coarse alignment", 2)?;
        let qb = double_vector(&(dth_b / t_b), &(dv_b / t_b))?;
        let phi = -rotation_vector_from_quat(&(qb * q.inverse()));
        scatter += phi * phi.transpose();
    }
    let cov = scatter / ((BATCHES - 1) as f64 * BATCHES as f64);
    Ok(Alignment::new(
        "analytic",
        samples[samples.len() - 1].time_ns,
        q,
        &cov,
    ))
}

/// Inertial-frame coarse alignment (SPEC §4.6.1) at latitude `lat_rad` with normal gravity of
/// `earth` at `height_m`, over the window of `samples` (RFU body axes).
///
/// `C_b^{b0}(t)` comes from the gyros alone (one-sample coning with the previous sample);
/// `v^{b0}(t) = Σ C_b^{b0}(t_{k−1})(Δv_k + ½Δθ_k × Δv_k + 1/12(Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k))`;
/// `v^{i0}(t)` is the closed form of SPEC §4.6.1; `C_{b0}^{i0}` is the least-squares (Wahba, by
/// SVD) fit of the directions at 40 epochs from `T/2` to `T` (the later epochs carry the heading:
/// the horizontal part of `v^{i0}` grows as `t²`), weighted by `|v|`; then
/// `C_b^n(T) = R(u, ωT)ᵀ C_{b0}^{i0} C_b^{b0}(T)`. The standard deviation follows from the fit
/// residuals, `P_φ ≈ σ² (Σ w (I − b bᵀ))⁻¹`.
pub fn coarse_inertial(
    samples: &[IncrementSample],
    lat_rad: f64,
    height_m: f64,
    earth: &Earth,
) -> Result<Alignment> {
    const EPOCHS: usize = 40;
    let (_, _, t_total) = window(samples, "inertial-frame coarse alignment", 2 * EPOCHS)?;
    let omega = earth.rotation_rad_s;
    if omega <= 0.0 {
        return Err(Error::Unobservable {
            reason: "a non-rotating Earth gives no heading",
        });
    }
    let t0 = samples[0].time_ns - samples[0].interval_ns;
    let u = Vector3::new(0.0, lat_rad.cos(), lat_rad.sin());
    let f_n = Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat_rad, height_m));
    let v_i0 = |t: f64| {
        let uf = u.dot(&f_n);
        u * (uf * t)
            + (f_n - u * uf) * ((omega * t).sin() / omega)
            + u.cross(&f_n) * ((1.0 - (omega * t).cos()) / omega)
    };
    let mut q = UnitQuaternion::identity(); // q_b^{b0}
    let mut v_b0 = Vector3::zeros();
    let (mut dth_prev, mut dv_prev) = (Vector3::zeros(), Vector3::zeros());
    let mut pairs: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(EPOCHS);
    let first_epoch = samples.len() / 2;
    let step = ((samples.len() - first_epoch) / EPOCHS).max(1);
    for (k, s) in samples.iter().enumerate() {
        let (dth, dv) = (s.gyro, s.accel);
        let dv_b =
            dv + dth.cross(&dv) * 0.5 + (dth_prev.cross(&dv) + dv_prev.cross(&dth)) * (1.0 / 12.0);
        v_b0 += q * dv_b;
        q *= quat_from_rotation_vector(&(dth + dth_prev.cross(&dth) * (1.0 / 12.0)));
        q = UnitQuaternion::new_normalize(q.into_inner());
        (dth_prev, dv_prev) = (dth, dv);
        let k1 = k + 1;
        if k1 >= first_epoch && (k1 - first_epoch).is_multiple_of(step) || k1 == samples.len() {
            pairs.push((v_i0(ns_to_s(s.time_ns - t0)), v_b0));
        }
    }
    // Wahba: maximise Σ w r̂ᵀ C b̂ with r = v^{i0}, b = v^{b0}.
    let mut b_mat = Matrix3::zeros();
    for (r, b) in &pairs {
        let w = r.norm();
        b_mat += r.normalize() * b.normalize().transpose() * w;
    }
    let svd = b_mat.svd(true, true);
    let (uu, vt) = (
        svd.u.ok_or(Error::Unobservable {
            reason: "SVD failed",
        })?,
        svd.v_t.ok_or(Error::Unobservable {
            reason: "SVD failed",
        })?,
    );
    let d = (uu * vt).determinant().signum();
    let c_b0_i0 = uu * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    let earth_turn = dcm_from_quat(&quat_from_rotation_vector(&(u * (omega * t_total))));
    let c_b_n = earth_turn.transpose() * c_b0_i0 * dcm_from_quat(&q);
    let q_b_n = quat_from_dcm(&c_b_n);
    // Residual-based covariance of the fit, mapped into the navigation frame at T.
    let (mut info, mut res2, mut wsum) = (Matrix3::zeros(), 0.0, 0.0);
    for (r, b) in &pairs {
        let w = r.norm();
        let predicted = (c_b0_i0 * b).normalize();
        let rhat = r.normalize();
        res2 += w * (rhat - predicted).norm_squared();
        wsum += w;
        info += (Matrix3::identity() - rhat * rhat.transpose()) * w;
    }
    let sigma2 = res2 / wsum.max(f64::MIN_POSITIVE) * pairs.len() as f64
        / (pairs.len().saturating_sub(3).max(1)) as f64;
    let cov_i0 = info
        .try_inverse()
        .unwrap_or_else(|| Matrix3::identity() * f64::INFINITY)
        * sigma2
        * wsum
        / pairs.len() as f64;
    let cov = earth_turn.transpose() * cov_i0 * earth_turn;
    Ok(Alignment::new(
        "inertial-frame",
        samples[samples.len() - 1].time_ns,
        q_b_n,
        &cov,
    ))
}

/// Settings of the fine alignment filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FineAlignmentConfig {
    /// Gyro angle random walk \[rad/√s\].
    pub gyro_arw: f64,
    /// Accelerometer velocity random walk \[(m/s²)/√Hz\].
    pub accel_vrw: f64,
    /// Initial attitude standard deviation: tilt \[rad\].
    pub initial_tilt_sigma_rad: f64,
    /// Initial heading standard deviation \[rad\].
    pub initial_heading_sigma_rad: f64,
    /// Initial gyro bias standard deviation \[rad/s\].
    pub gyro_bias_sigma: f64,
    /// Initial accelerometer bias standard deviation \[m/s²\].
    pub accel_bias_sigma: f64,
    /// Zero-velocity measurement noise (base sway included) \[m/s\].
    pub velocity_noise_mps: f64,
    /// Time between filter updates \[s\].
    pub update_interval_s: f64,
}

impl Default for FineAlignmentConfig {
    /// Navigation grade: ARW 0.002 °/√h, VRW 5 µg/√Hz, 1° tilt and 10° heading uncertainty,
    /// 0.01 °/h and 100 µg bias uncertainty, 1 cm/s zero-velocity noise, 10 Hz updates.
    fn default() -> Self {
        use sins_model::units::{DEG, DEG_PER_H, DEG_PER_SQRT_H, MICRO_G};
        Self {
            gyro_arw: 0.002 * DEG_PER_SQRT_H,
            accel_vrw: 5.0 * MICRO_G,
            initial_tilt_sigma_rad: 1.0 * DEG,
            initial_heading_sigma_rad: 10.0 * DEG,
            gyro_bias_sigma: 0.01 * DEG_PER_H,
            accel_bias_sigma: 100.0 * MICRO_G,
            velocity_noise_mps: 0.01,
            update_interval_s: 0.1,
        }
    }
}

type M12 = SMatrix<f64, 12, 12>;
type V12 = SVector<f64, 12>;

/// Kalman fine alignment on zero velocity (SPEC §4.8 at rest), started from `start` (a coarse
/// alignment), over `samples` at a known position.
///
/// States: `φ` (ENU), `δv` (ENU), gyro bias `ε` and accelerometer bias `∇` (body). At rest:
/// `φ̇ = −ω_ie × φ − C ε`, `δv̇ = f^n × φ − 2ω_ie × δv + C ∇`. The navigator runs with the
/// position held; every `update_interval_s` the computed velocity is the measurement of `δv`,
/// and the estimate is fed back (attitude, velocity, biases), closed loop.
pub fn fine_alignment(
    samples: &[IncrementSample],
    start: &Alignment,
    lat_rad: f64,
    lon_rad: f64,
    height_m: f64,
    earth: &Earth,
    config: &FineAlignmentConfig,
) -> Result<Alignment> {
    window(samples, "fine alignment", 20)?;
    let dt_ns = samples[1].time_ns - samples[0].time_ns;
    if dt_ns <= 0 {
        return Err(Error::NonIncreasingTime {
            previous_ns: samples[0].time_ns,
            time_ns: samples[1].time_ns,
        });
    }
    let t0 = samples[0].time_ns - samples[0].interval_ns;
    let initial = NavState {
        time_ns: t0,
        lat_rad,
        lon_rad,
        height_m,
        vel_enu_mps: Vector3::zeros(),
        q_b_n: start.q_b_n,
    };
    let nav_config = Config {
        earth: *earth,
        algorithm: Algorithm::OneSample,
        vertical: VerticalChannel::Hold { height_m },
        nominal_interval_ns: dt_ns,
        interval_tolerance: 0.5,
        midpoint_extrapolation: false,
    };
    let mut nav = Strapdown::new(nav_config, initial)?;
    let g = earth.gravity_magnitude(lat_rad, height_m);
    let w_ie = earth.earth_rate_enu(lat_rad);
    let mut p = M12::zeros();
    let tilt2 = config.initial_tilt_sigma_rad.powi(2);
    for (i, v) in [tilt2, tilt2, config.initial_heading_sigma_rad.powi(2)]
        .into_iter()
        .enumerate()
    {
        p[(i, i)] = v;
    }
    for i in 0..3 {
        p[(3 + i, 3 + i)] = 0.01f64.powi(2);
        p[(6 + i, 6 + i)] = config.gyro_bias_sigma.powi(2);
        p[(9 + i, 9 + i)] = config.accel_bias_sigma.powi(2);
    }
    let (mut gyro_bias, mut accel_bias) = (Vector3::zeros(), Vector3::zeros());
    let per_update = ((config.update_interval_s * 1e9 / dt_ns as f64).round() as usize).max(1);
    let r = config.velocity_noise_mps.powi(2);
    for (k, s) in samples.iter().enumerate() {
        let dt = ns_to_s(s.time_ns - nav.state().time_ns);
        let corrected = s.with_values(s.gyro - gyro_bias * dt, s.accel - accel_bias * dt);
        nav.push(&corrected)?;
        // Position known: hold it.
        let mut st = *nav.state();
        st.lat_rad = lat_rad;
        st.lon_rad = lon_rad;
        if !(k + 1).is_multiple_of(per_update) {
            nav.reset_state(st);
            continue;
        }
        let t_u = per_update as f64 * ns_to_s(dt_ns);
        let c = dcm_from_quat(&st.q_b_n);
        let mut f = M12::zeros();
        f.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(&w_ie)));
        f.fixed_view_mut::<3, 3>(0, 6).copy_from(&(-c));
        f.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&skew(&Vector3::new(0.0, 0.0, g)));
        f.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-skew(&(w_ie * 2.0))));
        f.fixed_view_mut::<3, 3>(3, 9).copy_from(&c);
        let fd = f * t_u;
        let phi = M12::identity() + fd + fd * fd * 0.5;
        let mut q = M12::zeros();
        for i in 0..3 {
            q[(i, i)] = config.gyro_arw.powi(2) * t_u;
            q[(3 + i, 3 + i)] = config.accel_vrw.powi(2) * t_u;
        }
        p = phi * p * phi.transpose() + q;
        // Zero-velocity measurement: z = v̂ = δv (H = [0 I 0 0]).
        let z = st.vel_enu_mps;
        let s_mat = p.fixed_view::<3, 3>(3, 3).into_owned() + Matrix3::identity() * r;
        let s_inv = s_mat.try_inverse().ok_or(Error::Unobservable {
            reason: "singular innovation covariance",
        })?;
        let gain: SMatrix<f64, 12, 3> = p.fixed_view::<12, 3>(0, 3).into_owned() * s_inv;
        let x: V12 = gain * z;
        let mut ikh = M12::identity();
        ikh.fixed_view_mut::<12, 3>(0, 3).copy_from(
            &(-gain + SMatrix::<f64, 12, 3>::from_fn(|i, j| if i == 3 + j { 1.0 } else { 0.0 })),
        );
        let rr = Matrix3::identity() * r;
        p = ikh * p * ikh.transpose() + gain * rr * gain.transpose();
        // Feedback: C_b^n = (I + [φ×]) C_b^{n̂}, v = v̂ − δv, biases accumulated.
        let phi_hat = Vector3::new(x[0], x[1], x[2]);
        st.q_b_n = quat_from_rotation_vector(&phi_hat) * st.q_b_n;
        st.vel_enu_mps -= Vector3::new(x[3], x[4], x[5]);
        gyro_bias += Vector3::new(x[6], x[7], x[8]);
        accel_bias += Vector3::new(x[9], x[10], x[11]);
        nav.reset_state(st);
    }
    let cov = p.fixed_view::<3, 3>(0, 0).into_owned();
    let mut a = Alignment::new("fine", nav.state().time_ns, nav.state().q_b_n, &cov);
    a.gyro_bias_rad_s = gyro_bias.into();
    a.accel_bias_mps2 = accel_bias.into();
    Ok(a)
}
