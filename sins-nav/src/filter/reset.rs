//! The state reset from a GNSS fix after a sustained rejection, an outage or a long IMU gap
//! (docs/filter.md §8.12).

use nalgebra::{SMatrix, Vector3};
use sins_model::units::DEG;
use sins_model::{Mechanization, math};

use super::gnss_ins::UNKNOWN_HEADING_SIGMA_RAD;
use super::gnss_ins::{GnssIns, Sums, initial_covariance};
use super::gnss_update::Fix;
use super::health::CovarianceStage;
use super::outputs::NavSigmas;
use super::recovery::{
    HeadingStatus, ResetReason, ResetReport, local_m, offset_by_m, rotate_about_vertical,
    track_rotation,
};
use super::states::{STATES, StateBlock, StateMatrix};
use super::statistics::OUTAGE_S;
use crate::state::NavState;

/// The smallest heading sigma a reset claims \[rad\] (0.5°).
pub(super) const MIN_RESET_HEADING_SIGMA_RAD: f64 = 0.5 * DEG;
/// Without evidence of the heading, a reset after sustained rejections keeps it with at least
/// this sigma \[rad\] (10°): the filter has shown its covariance wrong, and a heading error
/// hides at constant velocity.
const KEPT_HEADING_SIGMA_RAD: f64 = 10.0 * DEG;
/// A rotation of the track is applied when it exceeds three of its sigmas and this \[rad\] (2°).
const MIN_TRACK_ROTATION_RAD: f64 = 2.0 * DEG;

impl GnssIns {
    /// The IMU's state at the filter's time from a fix: the fix's antenna position through the
    /// lever arm (attitude turned by `rotation`), the INS's own motion since the fix's time
    /// added, velocity `velocity` (ENU, at the fix's time) or the INS's turned by `rotation`.
    pub(super) fn state_from_fix(
        &self,
        fix: &Fix,
        rotation: f64,
        velocity: Option<Vector3<f64>>,
    ) -> NavState {
        let mut s = *self.nav.state();
        rotate_about_vertical(&mut s, rotation);
        let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), rotation);
        let since_fix = turn * (-fix.at.position_m);
        let cl = turn * fix.cl;
        let (rm, rn_cos) = self.radii();
        let imu = -cl + since_fix;
        [s.lat_rad, s.lon_rad, s.height_m] = offset_by_m(&fix.pair.gnss, &imu, rm, rn_cos);
        if let Some(v) = velocity {
            s.vel_enu_mps = v + turn * (self.nav.state().vel_enu_mps - fix.at.velocity);
        }
        s
    }

    /// The reset after a sustained rejection or a long gap (docs/filter.md §8.12).
    pub(super) fn reset_from_fix(
        &mut self,
        fix: &Fix,
        reason: ResetReason,
    ) -> Option<super::recovery::ResetReport> {
        let (rm, rn_cos) = self.radii();
        let p = self.p;
        // The heading, from the rejected fixes' track against the INS's.
        let mut rotation = 0.0;
        let mut heading_var =
            (4.0 * p[(8, 8)]).max(KEPT_HEADING_SIGMA_RAD * KEPT_HEADING_SIGMA_RAD);
        if let Some((last, first)) = self.recovery.rejections.ends() {
            let dp_g = local_m(&last.gnss, &first.gnss, rm, rn_cos);
            let dp_i = local_m(&last.ins, &first.ins, rm, rn_cos);
            let sigma_m = math::sqrt(
                2.0 * last.sigma_h_m * last.sigma_h_m
                    + 0.05 * 0.05 * (dp_i.x * dp_i.x + dp_i.y * dp_i.y),
            );
            match track_rotation(&dp_i, &dp_g, sigma_m) {
                Some((angle, sigma)) if angle.abs() > (3.0 * sigma).max(MIN_TRACK_ROTATION_RAD) => {
                    rotation = angle;
                    let s = sigma.max(MIN_RESET_HEADING_SIGMA_RAD);
                    heading_var = s * s;
                }
                Some((angle, sigma)) => {
                    // The tracks agree: the heading is right to their resolution.
                    let s = (2.0 * math::sqrt(p[(8, 8)]))
                        .max(sigma)
                        .max(angle.abs())
                        .max(MIN_RESET_HEADING_SIGMA_RAD);
                    heading_var = s * s;
                }
                None => {}
            }
        }
        let heading_sigma = math::sqrt(heading_var);
        // The velocity: GNSS's, or the rejected fixes' own differences, or the INS's.
        let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), rotation);
        let (velocity, velocity_sigma) = match (fix.velocity, self.recovery.rejections.previous()) {
            (Some((v, s)), _) => (Some(v), s * 2.0),
            (None, Some(prev))
                if fix.pair.time_ns > prev.time_ns
                    && (fix.pair.time_ns - prev.time_ns) as f64 * 1e-9 <= OUTAGE_S =>
            {
                let dt = (fix.pair.time_ns - prev.time_ns) as f64 * 1e-9;
                let mean = local_m(&fix.pair.gnss, &prev.gnss, rm, rn_cos) / dt;
                let dv = turn * (fix.pair.ins_velocity - prev.ins_velocity);
                let sigma =
                    2.0 * 1.5 * (fix.pair.sigma_h_m + prev.sigma_h_m) / dt + 0.1 * dv.norm();
                (
                    Some(mean + dv * 0.5),
                    Vector3::new(
                        sigma,
                        sigma,
                        2.0 * 1.5 * (fix.pair.sigma_v_m + prev.sigma_v_m) / dt,
                    ),
                )
            }
            _ => (None, self.kept_velocity_sigma(&p, 4.0, heading_sigma)),
        };
        let state = self.state_from_fix(fix, rotation, velocity);
        let nav_p = self.reset_covariance(fix, &p, velocity_sigma, heading_var, 4.0);
        self.reset_to(state, &nav_p, Some(reason), rotation)
    }

    /// The sigmas of the INS's own velocity kept through a reset: its variances times `scale`,
    /// the horizontal ones with the speed times the heading's sigma added.
    pub(super) fn kept_velocity_sigma(
        &self,
        p: &StateMatrix,
        scale: f64,
        heading_sigma: f64,
    ) -> Vector3<f64> {
        let extra = self.nav.state().vel_enu_mps.norm() * heading_sigma;
        let v = StateBlock::Velocity.offset();
        Vector3::new(
            math::sqrt(scale * p[(v, v)] + extra * extra),
            math::sqrt(scale * p[(v + 1, v + 1)] + extra * extra),
            math::sqrt(scale * p[(v + 2, v + 2)]),
        )
    }

    /// The navigation block after a reset: position from the fix (sigmas doubled, the lever
    /// arm's heading uncertainty added), the given velocity sigmas, roll and pitch kept with
    /// their variances times `tilt_scale`, the heading's variance `heading_var`; no
    /// cross-covariances.
    pub(super) fn reset_covariance(
        &self,
        fix: &Fix,
        p: &StateMatrix,
        velocity_sigma: Vector3<f64>,
        heading_var: f64,
        tilt_scale: f64,
    ) -> SMatrix<f64, 9, 9> {
        let mut nav = SMatrix::<f64, 9, 9>::zeros();
        let lever2 = (fix.cl.x * fix.cl.x + fix.cl.y * fix.cl.y) * heading_var;
        for i in 0..3 {
            nav[(i, i)] = 4.0 * fix.r_pos[i] + if i < 2 { lever2 } else { 0.0 };
            nav[(3 + i, 3 + i)] = velocity_sigma[i] * velocity_sigma[i];
        }
        for i in 6..8 {
            for j in 6..8 {
                nav[(i, j)] = tilt_scale * p[(i, j)];
            }
        }
        nav[(8, 8)] = heading_var;
        nav
    }
}

impl GnssIns {
    /// The motion a bridged gap of `bridged_s` did not see, added to the covariance: a random
    /// jerk `j` and angular acceleration `α` held over the gap give
    /// `σ_v = j T²/2`, `σ_r = j T³/6` (correlation `j² T⁵/12`), `σ_φ = α T²/2` per axis.
    pub(super) fn add_gap_uncertainty(&mut self, bridged_s: f64) {
        let j = self.config.recovery.gap_jerk_mps3;
        let a = self.config.recovery.gap_angular_acceleration_rad_s2;
        let t = bridged_s;
        let (t2, t3) = (t * t, t * t * t);
        let vv = (j * t2 / 2.0) * (j * t2 / 2.0);
        let rr = (j * t3 / 6.0) * (j * t3 / 6.0);
        let rv = j * j * t2 * t3 / 12.0;
        let aa = (a * t2 / 2.0) * (a * t2 / 2.0);
        let (r, v, f) = (
            StateBlock::Position.offset(),
            StateBlock::Velocity.offset(),
            StateBlock::Attitude.offset(),
        );
        for i in 0..3 {
            self.p[(r + i, r + i)] += rr;
            self.p[(v + i, v + i)] += vv;
            self.p[(r + i, v + i)] += rv;
            self.p[(v + i, r + i)] += rv;
            self.p[(f + i, f + i)] += aa;
        }
        self.hold_heading();
        self.statistics.bridged_gaps += 1;
        self.check(CovarianceStage::Reset);
    }

    /// After a gap too long to bridge: the navigation error is unknown. Position, velocity and
    /// attitude variances restart at the initial sigmas, plus the distance the vehicle could have
    /// covered at its last speed; the sensor-error estimates are kept, and the first rejected
    /// fix after it resets the state to GNSS ([`super::RecoveryConfig`]).
    pub(super) fn restart_after_gap(&mut self) {
        let s = *self.nav.state();
        let gap_s = (s.time_ns - self.covariance_time_ns) as f64 * 1e-9;
        let speed = s.vel_enu_mps.norm();
        let fresh = initial_covariance(&self.config, &s, self.recovery.heading_known());
        clear_navigation_block(&mut self.p);
        self.p
            .fixed_view_mut::<9, 9>(0, 0)
            .copy_from(&fresh.fixed_view::<9, 9>(0, 0));
        for i in 0..2 {
            self.p[(i, i)] += (speed * gap_s) * (speed * gap_s);
        }
        self.covariance_time_ns = s.time_ns;
        self.sums = Sums::zero();
        self.history.restart(s, NavSigmas::default());
        self.statistics.restarts += 1;
        self.recovery.after_gap = true;
        self.recovery.rejections.clear();
        self.check(CovarianceStage::Reset);
        self.record_sigmas();
        self.record_restart(false);
    }

    /// Replaces the navigation state by `state` (at the filter's time) with the navigation block
    /// of the covariance `nav_p` (its cross-covariances with the sensor states cleared), and
    /// reports it; see [`super::RecoveryConfig`]. Without a reason it is the hold of the INS on a fix
    /// while the heading is unknown: neither counted nor reported.
    pub(super) fn reset_to(
        &mut self,
        state: NavState,
        nav_p: &SMatrix<f64, 9, 9>,
        reason: Option<ResetReason>,
        heading_change_rad: f64,
    ) -> Option<ResetReport> {
        let before = *self.nav.state();
        let time = before.time_ns;
        if !self.nav.correct_state(|s| {
            *s = NavState {
                time_ns: time,
                ..state
            }
        }) {
            return None;
        }
        let after = *self.nav.state();
        self.history.restart(after, NavSigmas::default());
        clear_navigation_block(&mut self.p);
        self.p.fixed_view_mut::<9, 9>(0, 0).copy_from(nav_p);
        if matches!(
            reason,
            Some(ResetReason::SustainedRejection { .. } | ResetReason::AfterOutage { .. })
        ) {
            // The filter has shown its covariance wrong: the sensor estimates are kept, with
            // doubled sigmas and at least the initial ones (they may have absorbed the error).
            let initial = initial_covariance(&self.config, &after, true);
            for i in 9..STATES {
                if !self.config.states.contains_state(i) {
                    continue;
                }
                for j in 9..STATES {
                    if self.config.states.contains_state(j) {
                        self.p[(i, j)] *= 4.0;
                    }
                }
            }
            for i in 9..STATES {
                if self.config.states.contains_state(i) && self.p[(i, i)] < initial[(i, i)] {
                    // Raise the variance, keeping the correlation coefficients.
                    let k = math::sqrt(initial[(i, i)] / self.p[(i, i)]);
                    for j in 9..STATES {
                        self.p[(i, j)] *= k;
                        self.p[(j, i)] *= k;
                    }
                }
            }
        }
        let beyond_linear = self.p[(8, 8)]
            > self.config.recovery.max_linear_heading_sigma_rad
                * self.config.recovery.max_linear_heading_sigma_rad;
        if reason == Some(ResetReason::HeadingAlignment) {
            self.recovery.heading = HeadingStatus::Known;
        } else if reason.is_some()
            && (beyond_linear || (heading_change_rad == 0.0 && after.ground_speed_mps() < 1.0))
        {
            // A heading sigma beyond the linear filter's reach (the restart's after an IMU gap
            // too long to bridge) is never linearised, and a reset at rest has no evidence of
            // the heading, which may be what was wrong (it shows only in motion): either way it
            // is aligned again in motion, as at the start (docs/filter.md §8.12).
            self.recovery.heading = HeadingStatus::Unknown { anchor: None };
            // The velocity changes so far stay evidence; the track restarts.
            self.recovery.velocity_evidence.last = None;
            self.recovery.velocity_evidence.held = false;
        }
        self.hold_heading();
        self.recovery.rejections.clear();
        self.recovery.after_gap = false;
        self.recovery.after_outage = false;
        self.check(CovarianceStage::Reset);
        self.record_sigmas();
        self.record_restart(true);
        let reason = reason?;
        for n in &mut self.noise_scale {
            n.hold_after_reset();
        }
        self.statistics.resets += 1;
        let (rm, rn_cos) = self.radii();
        let moved = local_m(
            &[after.lat_rad, after.lon_rad, after.height_m],
            &[before.lat_rad, before.lon_rad, before.height_m],
            rm,
            rn_cos,
        );
        Some(ResetReport {
            time_ns: time,
            reason,
            position_change_m: moved.norm(),
            velocity_change_mps: (after.vel_enu_mps - before.vel_enu_mps).norm(),
            heading_change_rad,
            heading_sigma_rad: if self.recovery.heading_known() {
                math::sqrt(self.p[(8, 8)])
            } else {
                UNKNOWN_HEADING_SIGMA_RAD
            },
        })
    }
}

/// Zeroes the navigation states' rows and columns (their cross-covariances with everything).
fn clear_navigation_block(p: &mut StateMatrix) {
    for i in 0..9 {
        for j in 0..STATES {
            p[(i, j)] = 0.0;
            p[(j, i)] = 0.0;
        }
    }
}
