//! What the filter reports: the sensor-error estimates it applies and the sigmas of its
//! solution (docs/filter.md §8.6).

use nalgebra::{SMatrix, Vector3};
use sins_model::frames::BodyFrame;
use sins_model::{ImuModel, IncrementSample, LocalLevel, TriadModel, math};

use super::config::rfu_sigmas_to_body;
use super::error_state::euler_sigmas;
use super::states::{ActiveStates, StateBlock, StateMatrix};
use crate::error::Result;

/// Four body-axis vectors of sensor errors (RFU): biases and scale-factor errors of both
/// triads. Used for the filter's estimates (the correction it applies) and for their sigmas.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorErrors {
    /// Gyro bias \[rad/s\], RFU body axes.
    pub gyro_bias_rfu_rad_s: Vector3<f64>,
    /// Accelerometer bias \[m/s²\], RFU.
    pub accel_bias_rfu_mps2: Vector3<f64>,
    /// Gyro scale-factor error \[1\], RFU.
    pub gyro_scale_rfu: Vector3<f64>,
    /// Accelerometer scale-factor error \[1\], RFU.
    pub accel_scale_rfu: Vector3<f64>,
}

impl SensorErrors {
    /// Corrects a compensated sample: `Δθ' = (Δθ − b_g Δt) ⊘ (1 + s_g)`, the same for `Δv`.
    #[inline]
    pub fn apply(&self, s: &IncrementSample) -> IncrementSample {
        let dt = s.interval_s().max(0.0);
        let one = Vector3::repeat(1.0);
        s.with_values(
            (s.gyro - self.gyro_bias_rfu_rad_s * dt).component_div(&(one + self.gyro_scale_rfu)),
            (s.accel - self.accel_bias_rfu_mps2 * dt).component_div(&(one + self.accel_scale_rfu)),
        )
    }

    /// A mean angular rate corrected like the increments: `ω' = (ω − b_g) ⊘ (1 + s_g)`.
    #[inline]
    pub fn apply_to_rate(&self, rate: &Vector3<f64>) -> Vector3<f64> {
        (rate - self.gyro_bias_rfu_rad_s)
            .component_div(&(Vector3::repeat(1.0) + self.gyro_scale_rfu))
    }

    /// The estimate as a residual-error model (`y = (I + diag(s)) x + b`) for
    /// [`sins_model::Corrected`], in the body axes of frame `B`.
    pub fn to_imu_model<B: BodyFrame>(&self) -> Result<ImuModel> {
        let triad = |bias: &Vector3<f64>, scale: &Vector3<f64>| -> Result<TriadModel> {
            let s = rfu_sigmas_to_body::<B>([scale.x, scale.y, scale.z]);
            let one_plus = Vector3::new(1.0 + s[0], 1.0 + s[1], 1.0 + s[2]);
            Ok(TriadModel::ideal()
                .with_scale(one_plus)?
                .with_bias(B::from_rfu(bias))?)
        };
        Ok(ImuModel::new(
            triad(&self.gyro_bias_rfu_rad_s, &self.gyro_scale_rfu)?,
            triad(&self.accel_bias_rfu_mps2, &self.accel_scale_rfu)?,
        ))
    }

    /// The four vectors in the body axes of frame `B` (biases with their signs, scale factors
    /// and sigmas permuted without).
    pub fn in_body<B: BodyFrame>(&self, sigmas: bool) -> [[f64; 3]; 4] {
        let signed = |v: &Vector3<f64>| {
            if sigmas {
                rfu_sigmas_to_body::<B>([v.x, v.y, v.z])
            } else {
                let w = B::from_rfu(v);
                [w.x, w.y, w.z]
            }
        };
        let unsigned = |v: &Vector3<f64>| rfu_sigmas_to_body::<B>([v.x, v.y, v.z]);
        [
            signed(&self.gyro_bias_rfu_rad_s),
            signed(&self.accel_bias_rfu_mps2),
            unsigned(&self.gyro_scale_rfu),
            unsigned(&self.accel_scale_rfu),
        ]
    }
}

/// One-sigma uncertainties of the navigation solution.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NavSigmas {
    /// Position \[m\], ENU.
    pub position_enu_m: Vector3<f64>,
    /// Velocity \[m/s\], ENU.
    pub velocity_enu_mps: Vector3<f64>,
    /// Roll, pitch, heading \[rad\].
    pub attitude_rad: [f64; 3],
}

impl NavSigmas {
    /// From a covariance's navigation block at attitude `q_b_n` (a valid covariance: positive
    /// diagonal).
    pub(crate) fn from_covariance(
        nav: &SMatrix<f64, 9, 9>,
        q_b_n: &nalgebra::UnitQuaternion<f64>,
    ) -> Self {
        let d = |i: usize| math::sqrt(nav[(i, i)].max(0.0));
        Self {
            position_enu_m: Vector3::new(d(0), d(1), d(2)),
            velocity_enu_mps: Vector3::new(d(3), d(4), d(5)),
            attitude_rad: euler_sigmas(q_b_n, &nav.fixed_view::<3, 3>(6, 6).into_owned()),
        }
    }

    /// `a (1 − s) + b s`, entry by entry.
    pub fn lerp(a: &Self, b: &Self, s: f64) -> Self {
        let mut attitude_rad = [0.0; 3];
        for (k, v) in attitude_rad.iter_mut().enumerate() {
            *v = a.attitude_rad[k] * (1.0 - s) + b.attitude_rad[k] * s;
        }
        Self {
            position_enu_m: a.position_enu_m * (1.0 - s) + b.position_enu_m * s,
            velocity_enu_mps: a.velocity_enu_mps * (1.0 - s) + b.velocity_enu_mps * s,
            attitude_rad,
        }
    }

    /// Position sigmas in the navigation axes of convention `C` (NED: north, east, down).
    pub fn position<C: LocalLevel>(&self) -> [f64; 3] {
        let v = C::vector_from_enu(&self.position_enu_m);
        [v.x.abs(), v.y.abs(), v.z.abs()]
    }

    /// Velocity sigmas in the navigation axes of convention `C`.
    pub fn velocity<C: LocalLevel>(&self) -> [f64; 3] {
        let v = C::vector_from_enu(&self.velocity_enu_mps);
        [v.x.abs(), v.y.abs(), v.z.abs()]
    }
}

/// The standard deviation of the GNSS time-offset estimate \[s\] (zero when frozen).
pub(crate) fn time_offset_sigma(p: &StateMatrix, states: &ActiveStates) -> f64 {
    if !states.contains(StateBlock::TimeOffset) {
        return 0.0;
    }
    let t = StateBlock::TimeOffset.offset();
    math::sqrt(p[(t, t)].max(0.0))
}

/// Standard deviations of the sensor-error estimates (`√P_ii (1 + ŝ)`, zero when frozen).
pub(crate) fn sensor_sigmas(
    p: &StateMatrix,
    correction: &SensorErrors,
    states: &ActiveStates,
) -> SensorErrors {
    let one = Vector3::repeat(1.0);
    let sd = |block: StateBlock, scale: &Vector3<f64>| -> Vector3<f64> {
        if !states.contains(block) {
            return Vector3::zeros();
        }
        let o = block.offset();
        Vector3::new(
            math::sqrt(p[(o, o)].max(0.0)),
            math::sqrt(p[(o + 1, o + 1)].max(0.0)),
            math::sqrt(p[(o + 2, o + 2)].max(0.0)),
        )
        .component_mul(&(one + scale))
    };
    SensorErrors {
        gyro_bias_rfu_rad_s: sd(StateBlock::GyroBias, &correction.gyro_scale_rfu),
        accel_bias_rfu_mps2: sd(StateBlock::AccelBias, &correction.accel_scale_rfu),
        gyro_scale_rfu: sd(StateBlock::GyroScale, &correction.gyro_scale_rfu),
        accel_scale_rfu: sd(StateBlock::AccelScale, &correction.accel_scale_rfu),
    }
}

/// The forward heading's status at a smoother epoch: unknown or not, and the INS antenna at the
/// last fix at rest (latitude, longitude \[rad\], height \[m\]) when unknown and known.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct HeadingStatusRecord {
    pub unknown: bool,
    pub anchor_ins: Option<[f64; 3]>,
}

impl HeadingStatusRecord {
    /// [`unknown_heading_sigmas`] when the heading was unknown.
    pub fn widen(
        &self,
        sigmas: &mut NavSigmas,
        state: &crate::state::NavState,
        earth: &crate::earth::Earth,
    ) {
        if self.unknown {
            unknown_heading_sigmas(sigmas, state, self.anchor_ins.as_ref(), earth);
        }
    }
}

/// The sigmas of a solution whose heading is unknown (docs/filter.md §8.13): the heading's is
/// that of a uniform heading ([`super::UNKNOWN_HEADING_SIGMA_RAD`]), and the horizontal position
/// and velocity sigmas add the length of the INS track since `anchor_ins` (the INS antenna at the
/// last fix at rest, latitude, longitude \[rad\], height \[m\]) and the speed: an unknown
/// rotation of them. The forward filter's and the smoother's rows use it alike.
pub(crate) fn unknown_heading_sigmas(
    sigmas: &mut NavSigmas,
    state: &crate::state::NavState,
    anchor_ins: Option<&[f64; 3]>,
    earth: &crate::earth::Earth,
) {
    sigmas.attitude_rad[2] = super::UNKNOWN_HEADING_SIGMA_RAD;
    let speed = math::hypot(state.vel_enu_mps.x, state.vel_enu_mps.y);
    let track = anchor_ins.map_or(0.0, |a| {
        let (rm, rn_cos) = super::history::radii(state, earth);
        let d = super::recovery::local_m(
            &[state.lat_rad, state.lon_rad, state.height_m],
            a,
            rm,
            rn_cos,
        );
        math::hypot(d.x, d.y)
    });
    for i in 0..2 {
        sigmas.position_enu_m[i] = math::hypot(sigmas.position_enu_m[i], track);
        sigmas.velocity_enu_mps[i] = math::hypot(sigmas.velocity_enu_mps[i], speed);
    }
}
