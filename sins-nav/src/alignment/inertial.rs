//! Inertial-frame coarse alignment, robust to base sway (docs/navigation.md §4.6.1).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use sins_model::BodySample;
use sins_model::frames::Rfu;
use sins_model::rotation::{dcm_from_quat, quat_from_dcm, quat_from_rotation_vector};
use sins_model::units::ns_to_s;
use sins_model::{IncrementSample, math};

use super::motion::{MotionLimits, MotionMonitor};
use super::{Alignment, AlignmentMethod, Position, check_sample};
use crate::earth::Earth;
use crate::error::{Error, Result};

/// Epochs of the Wahba fit, from `T/2` to `T`.
const EPOCHS: usize = 40;
/// Room for the epochs (the schedule gives at most `EPOCHS + 2`).
const CAPACITY: usize = EPOCHS + 4;

/// Streaming inertial-frame coarse alignment over a window of a known number of samples (RFU
/// body axes, compensated) at a known position.
///
/// `C_b^{b0}(t)` comes from the gyros alone (one-sample coning with the previous sample);
/// `v^{b0}(t) = Σ C_b^{b0}(t_{k−1})(Δv_k + ½Δθ_k × Δv_k + 1/12(Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k))`;
/// `v^{i0}(t)` is the closed form of docs/navigation.md §4.6.1; `C_{b0}^{i0}` is the least-squares (Wahba, by
/// SVD) fit of the directions at 40 epochs from `T/2` to `T` (the later epochs carry the heading:
/// the horizontal part of `v^{i0}` grows as `t²`), weighted by `|v|`; then
/// `C_b^n(T) = R(u, ωT)ᵀ C_{b0}^{i0} C_b^{b0}(T)`. The standard deviation follows from the fit
/// residuals, `P_φ ≈ σ² (Σ w (I − b bᵀ))⁻¹`. The epoch pairs are the only memory: no sample is
/// stored.
#[derive(Clone, Debug, PartialEq)]
pub struct InertialAligner {
    planned: usize,
    count: usize,
    first_epoch: usize,
    step: usize,
    omega: f64,
    u: Vector3<f64>,
    f_n: Vector3<f64>,
    t0_ns: i64,
    last_ns: Option<i64>,
    /// `q_b^{b0}`.
    q: UnitQuaternion<f64>,
    v_b0: Vector3<f64>,
    previous: (Vector3<f64>, Vector3<f64>),
    pairs: [(Vector3<f64>, Vector3<f64>); CAPACITY],
    n_pairs: usize,
    motion: MotionMonitor,
    limits: MotionLimits,
}

impl InertialAligner {
    /// An aligner over `samples` samples (at least 80) at `position` with normal gravity and the
    /// rotation of `earth`.
    pub fn new(
        samples: usize,
        position: &Position,
        earth: &Earth,
        limits: MotionLimits,
    ) -> Result<Self> {
        position.validate()?;
        if samples < 2 * EPOCHS {
            return Err(Error::TooFewSamples {
                what: "inertial-frame coarse alignment",
                needed: 2 * EPOCHS,
                found: samples,
            });
        }
        let omega = earth.rotation_rad_s;
        if !(omega > 0.0) {
            return Err(Error::Unobservable {
                reason: "a non-rotating Earth gives no heading",
            });
        }
        let lat = position.lat_rad;
        let first_epoch = samples / 2;
        Ok(Self {
            planned: samples,
            count: 0,
            first_epoch,
            step: ((samples - first_epoch) / EPOCHS).max(1),
            omega,
            u: Vector3::new(0.0, math::cos(lat), math::sin(lat)),
            f_n: Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, position.height_m)),
            t0_ns: 0,
            last_ns: None,
            q: UnitQuaternion::identity(),
            v_b0: Vector3::zeros(),
            previous: (Vector3::zeros(), Vector3::zeros()),
            pairs: [(Vector3::zeros(), Vector3::zeros()); CAPACITY],
            n_pairs: 0,
            motion: MotionMonitor::default(),
            limits,
        })
    }

    /// True once the planned number of samples has been pushed.
    pub fn is_complete(&self) -> bool {
        self.count >= self.planned
    }

    /// `v^{i0}(t)`, the specific force at rest integrated in the frozen navigation frame.
    fn v_i0(&self, t: f64) -> Vector3<f64> {
        let (u, f, w) = (&self.u, &self.f_n, self.omega);
        let uf = u.dot(f);
        let (s, c) = math::sin_cos(w * t);
        u * (uf * t) + (f - u * uf) * (s / w) + u.cross(f) * ((1.0 - c) / w)
    }

    /// Adds one sample; a non-finite sample or a time that does not increase is refused (the
    /// aligner is unchanged). Samples beyond the window are ignored.
    pub fn push(&mut self, sample: &BodySample<Rfu>) -> Result<()> {
        let s = sample.sample();
        if self.is_complete() {
            return Ok(());
        }
        check_sample(s, self.last_ns)?;
        if self.count == 0 {
            self.t0_ns = s.time_ns - s.interval_ns;
        }
        let (dth, dv) = (s.gyro, s.accel);
        let (dth_prev, dv_prev) = self.previous;
        let dv_b =
            dv + dth.cross(&dv) * 0.5 + (dth_prev.cross(&dv) + dv_prev.cross(&dth)) * (1.0 / 12.0);
        self.v_b0 += self.q * dv_b;
        self.q *= quat_from_rotation_vector(&(dth + dth_prev.cross(&dth) * (1.0 / 12.0)));
        self.q = UnitQuaternion::new_normalize(self.q.into_inner());
        self.previous = (dth, dv);
        self.motion.push(&dth, &dv, s.interval_ns);
        self.count += 1;
        self.last_ns = Some(s.time_ns);
        let k1 = self.count;
        let epoch = k1 >= self.first_epoch && (k1 - self.first_epoch).is_multiple_of(self.step);
        if (epoch || k1 == self.planned) && self.n_pairs < CAPACITY {
            self.pairs[self.n_pairs] = (
                self.v_i0(ns_to_s(s.time_ns.saturating_sub(self.t0_ns))),
                self.v_b0,
            );
            self.n_pairs += 1;
        }
        Ok(())
    }

    /// The alignment at the end of the window.
    pub fn finish(&self) -> Result<Alignment> {
        if !self.is_complete() {
            return Err(Error::TooFewSamples {
                what: "inertial-frame coarse alignment",
                needed: self.planned,
                found: self.count,
            });
        }
        let motion = self.motion.statistics();
        self.limits.check(&motion)?;
        let pairs = &self.pairs[..self.n_pairs];
        // Wahba: maximise Σ w r̂ᵀ C b̂ with r = v^{i0}, b = v^{b0}.
        let mut b_mat = Matrix3::zeros();
        for (r, b) in pairs {
            let w = r.norm();
            b_mat += r.normalize() * b.normalize().transpose() * w;
        }
        let svd = b_mat.svd(true, true);
        let (uu, vt) = match (svd.u, svd.v_t) {
            (Some(u), Some(v)) => (u, v),
            _ => {
                return Err(Error::Unobservable {
                    reason: "SVD failed",
                });
            }
        };
        let d = (uu * vt).determinant().signum();
        let c_b0_i0 = uu * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
        let t_total = ns_to_s(
            self.last_ns
                .unwrap_or(self.t0_ns)
                .saturating_sub(self.t0_ns),
        );
        let earth_turn = dcm_from_quat(&quat_from_rotation_vector(
            &(self.u * (self.omega * t_total)),
        ));
        let c_b_n = earth_turn.transpose() * c_b0_i0 * dcm_from_quat(&self.q);
        let q_b_n = quat_from_dcm(&c_b_n);
        // Residual-based covariance of the fit, mapped into the navigation frame at T.
        let (mut info, mut res2, mut wsum) = (Matrix3::zeros(), 0.0, 0.0);
        for (r, b) in pairs {
            let w = r.norm();
            let predicted = (c_b0_i0 * b).normalize();
            let rhat = r.normalize();
            res2 += w * (rhat - predicted).norm_squared();
            wsum += w;
            info += (Matrix3::identity() - rhat * rhat.transpose()) * w;
        }
        let n = pairs.len() as f64;
        let sigma2 =
            res2 / wsum.max(f64::MIN_POSITIVE) * n / (pairs.len().saturating_sub(3).max(1)) as f64;
        let cov_i0 = info
            .try_inverse()
            .unwrap_or_else(|| Matrix3::identity() * f64::INFINITY)
            * sigma2
            * wsum
            / n;
        let cov = earth_turn.transpose() * cov_i0 * earth_turn;
        if !(c_b_n.iter().all(|v| v.is_finite()) && cov.iter().all(|v| !v.is_nan())) {
            return Err(Error::Unobservable {
                reason: "the window gives no finite attitude",
            });
        }
        Ok(Alignment::new(
            AlignmentMethod::InertialFrame,
            self.last_ns.unwrap_or(self.t0_ns),
            q_b_n,
            &cov,
            motion,
        ))
    }
}

/// Inertial-frame coarse alignment (docs/navigation.md §4.6.1) at latitude `lat_rad` with normal gravity of
/// `earth` at `height_m`, over the window of `samples` (RFU body axes), with the default motion
/// limits.
pub fn coarse_inertial(
    samples: &[IncrementSample],
    lat_rad: f64,
    height_m: f64,
    earth: &Earth,
) -> Result<Alignment> {
    let position = Position::new(lat_rad, 0.0, height_m)?;
    let mut aligner =
        InertialAligner::new(samples.len(), &position, earth, MotionLimits::default())?;
    for s in samples {
        aligner.push(&BodySample::new(*s))?;
    }
    aligner.finish()
}
