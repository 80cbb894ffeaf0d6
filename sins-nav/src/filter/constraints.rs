//! The pseudo-measurements of a vehicle (docs/filter.md §8.4.4): zero velocity, zero angular
//! rate and the non-holonomic constraint in the vehicle's axes.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use sins_model::Mechanization;
use sins_model::rotation::skew;

use super::gnss_ins::GnssIns;
use super::measurement::{
    MAX_RATE_SIGMA_RAD_S, MAX_VELOCITY_SIGMA_MPS, MeasurementKind, MeasurementReport,
};
use super::observation::Observation;
use super::states::{STATES, StateBlock};
use crate::error::{Error, Result};

impl GnssIns {
    /// Applies a zero-velocity update at the filter's time: the vehicle is known to be at rest,
    /// with velocity noise `sigma_mps` (per axis).
    pub fn push_zero_velocity(&mut self, sigma_mps: f64) -> Result<MeasurementReport> {
        check_sigma("zero-velocity sigma", sigma_mps, MAX_VELOCITY_SIGMA_MPS)?;
        self.ready()?;
        let z = self.nav.state().vel_enu_mps;
        let mut h = SMatrix::<f64, 3, STATES>::zeros();
        h.fixed_view_mut::<3, 3>(0, StateBlock::Velocity.offset())
            .copy_from(&Matrix3::identity());
        let r = SVector::<f64, 3>::repeat(sigma_mps * sigma_mps);
        Ok(self.apply_constraint(MeasurementKind::ZeroVelocity, &z, &h, &r))
    }

    /// Applies a zero-angular-rate update at the filter's time: the vehicle is known not to
    /// rotate, so the mean angular rate `mean_rate_rfu` the gyros measured over the rest
    /// (compensated, before this filter's correction, RFU axes \[rad/s\]) is the Earth's rate
    /// plus the residual bias; `sigma_rad_s` is the noise of that mean (per axis). With
    /// `ω' = (ω − b̂) ⊘ (1 + ŝ)`: `z = Ĉ_n^b ω_ie^n − ω'`,
    /// `H = [0  0  −C_n^b [ω_ie×]  −I  0  −diag(ω')  0  0]`.
    pub fn push_zero_angular_rate(
        &mut self,
        mean_rate_rfu: &Vector3<f64>,
        sigma_rad_s: f64,
    ) -> Result<MeasurementReport> {
        check_sigma("zero-angular-rate sigma", sigma_rad_s, MAX_RATE_SIGMA_RAD_S)?;
        for (k, v) in mean_rate_rfu.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::InvalidMeasurement {
                    what: [
                        "mean angular rate x",
                        "mean angular rate y",
                        "mean angular rate z",
                    ][k],
                    value: *v,
                    reason: "must be finite",
                });
            }
        }
        self.ready()?;
        let s = *self.nav.state();
        let earth = self.nav.config().earth;
        let w_ie = earth.earth_rate_enu(s.lat_rad);
        let c_n_b = s.q_b_n.to_rotation_matrix().into_inner().transpose();
        let corrected = self.correction.apply_to_rate(mean_rate_rfu);
        let z = c_n_b * w_ie - corrected;
        let mut h = SMatrix::<f64, 3, STATES>::zeros();
        h.fixed_view_mut::<3, 3>(0, StateBlock::Attitude.offset())
            .copy_from(&(-(c_n_b * skew(&w_ie))));
        if self.config.states.contains(StateBlock::GyroBias) {
            h.fixed_view_mut::<3, 3>(0, StateBlock::GyroBias.offset())
                .copy_from(&(-Matrix3::identity()));
        }
        if self.config.states.contains(StateBlock::GyroScale) {
            h.fixed_view_mut::<3, 3>(0, StateBlock::GyroScale.offset())
                .copy_from(&(-Matrix3::from_diagonal(&corrected)));
        }
        let r = SVector::<f64, 3>::repeat(sigma_rad_s * sigma_rad_s);
        Ok(self.apply_constraint(MeasurementKind::ZeroAngularRate, &z, &h, &r))
    }

    /// Applies the non-holonomic constraint of a land vehicle at the filter's time, with the
    /// IMU's axes taken as the vehicle's (see [`Self::push_non_holonomic_in`]).
    pub fn push_non_holonomic(
        &mut self,
        sigma_lateral_mps: f64,
        sigma_vertical_mps: f64,
    ) -> Result<MeasurementReport> {
        self.push_non_holonomic_in(&Matrix3::identity(), sigma_lateral_mps, sigma_vertical_mps)
    }

    /// Applies the non-holonomic constraint of a land vehicle at the filter's time: no velocity
    /// along the vehicle's right and up axes, with noises `sigma_lateral_mps` and
    /// `sigma_vertical_mps`. `mounting` is `C_b^v`, the rotation from the IMU's RFU axes to the
    /// vehicle's right, forward, up axes (from [`super::VehicleMounting`]). With
    /// `v^v = C_b^v Ĉᵀ v̂`: `z = [v^v_R, v^v_U]`, `H` those rows of
    /// `C_b^v [0  Cᵀ  −Cᵀ[v×]  0 …]`.
    pub fn push_non_holonomic_in(
        &mut self,
        mounting: &Matrix3<f64>,
        sigma_lateral_mps: f64,
        sigma_vertical_mps: f64,
    ) -> Result<MeasurementReport> {
        check_sigma(
            "lateral velocity sigma",
            sigma_lateral_mps,
            MAX_VELOCITY_SIGMA_MPS,
        )?;
        check_sigma(
            "vertical velocity sigma",
            sigma_vertical_mps,
            MAX_VELOCITY_SIGMA_MPS,
        )?;
        if !mounting.iter().all(|v| v.is_finite())
            || ((mounting * mounting.transpose()) - Matrix3::identity())
                .abs()
                .max()
                > 1e-6
        {
            return Err(Error::InvalidParameter {
                what: "vehicle mounting",
                value: f64::NAN,
                reason: "must be a rotation matrix",
            });
        }
        self.ready()?;
        let s = *self.nav.state();
        let ct = mounting * s.q_b_n.to_rotation_matrix().into_inner().transpose();
        let vv = ct * s.vel_enu_mps;
        let hv = ct;
        let hphi = -(ct * skew(&s.vel_enu_mps));
        let mut h = SMatrix::<f64, 2, STATES>::zeros();
        for (row, axis) in [(0, 0), (1, 2)] {
            for j in 0..3 {
                h[(row, StateBlock::Velocity.offset() + j)] = hv[(axis, j)];
                h[(row, StateBlock::Attitude.offset() + j)] = hphi[(axis, j)];
            }
        }
        let z = SVector::<f64, 2>::new(vv.x, vv.z);
        let r = SVector::<f64, 2>::new(
            sigma_lateral_mps * sigma_lateral_mps,
            sigma_vertical_mps * sigma_vertical_mps,
        );
        Ok(self.apply_constraint(MeasurementKind::NonHolonomic, &z, &h, &r))
    }

    /// The gated, unweighted update of a pseudo-measurement at the filter's time: an
    /// [`Observation`] applied like every other ([`GnssIns::apply_observation`]).
    fn apply_constraint<const M: usize>(
        &mut self,
        kind: MeasurementKind,
        z: &SVector<f64, M>,
        h: &SMatrix<f64, M, STATES>,
        r: &SVector<f64, M>,
    ) -> MeasurementReport {
        let observation = Observation {
            kind,
            time_ns: self.nav.state().time_ns,
            innovation: *z,
            h: *h,
            noise_variance: *r,
            robust: false,
        };
        self.apply_observation(&observation)
    }
}

pub(super) fn check_sigma(what: &'static str, value: f64, max: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(())
    } else {
        Err(Error::InvalidMeasurement {
            what,
            value,
            reason: "must be finite, > 0 and within the largest sigma accepted",
        })
    }
}
