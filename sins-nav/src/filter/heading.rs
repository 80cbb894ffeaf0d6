//! GNSS fixes while the heading is unknown (docs/filter.md §8.13): applied at rest, deferred in
//! motion, and the heading aligned in motion from the GNSS track or from the velocity changes.

use nalgebra::Vector3;
use sins_model::{Mechanization, math};

use super::gnss_ins::{GnssIns, HELD_HEADING_VARIANCE};
use super::gnss_update::Fix;
use super::measurement::{GnssEpoch, MeasurementReport};
use super::recovery::{FixPair, HeadingStatus, ResetReason, local_m, offset_by_m, track_rotation};
use super::reset::MIN_RESET_HEADING_SIGMA_RAD;
use super::states::StateMatrix;

/// While the heading is unknown, a fix whose GNSS horizontal speed plus its uncertainty is below
/// 1.5 times this is taken at rest \[m/s\].
pub const STATIONARY_SPEED_MPS: f64 = 0.2;

/// While the heading is unknown and the fixes carry velocities, the INS is held on a fix at
/// most this often \[s\] (the velocity changes between holds fix the heading).
const HOLD_S: f64 = 1.0;

impl GnssIns {
    /// A fix while the heading is unknown (docs/filter.md §8.13): applied at rest, deferred in
    /// motion, and the heading aligned once the track allows.
    pub(super) fn gnss_without_heading(
        &mut self,
        epoch: &GnssEpoch,
        fix: &Fix,
        previous: Option<&FixPair>,
    ) -> MeasurementReport {
        let (rm, rn_cos) = self.radii();
        let (speed, speed_sigma) = match (fix.velocity, previous) {
            (Some((v, s)), _) => (math::hypot(v.x, v.y), math::hypot(s.x, s.y)),
            (None, Some(p)) if fix.pair.time_ns > p.time_ns => {
                let dt = (fix.pair.time_ns - p.time_ns) as f64 * 1e-9;
                let d = local_m(&fix.pair.gnss, &p.gnss, rm, rn_cos);
                (
                    math::hypot(d.x, d.y) / dt,
                    2.0 * (fix.pair.sigma_h_m + p.sigma_h_m) / dt,
                )
            }
            _ => (f64::INFINITY, f64::INFINITY),
        };
        let horizontal_variance = |p: &StateMatrix| p[(0, 0)] + p[(1, 1)];
        if speed + speed_sigma < 1.5 * STATIONARY_SPEED_MPS {
            let report = self.apply_fix(epoch, fix);
            self.recovery.velocity_evidence.last = fix.velocity.map(|(v, _)| (epoch.time_ns, v));
            self.recovery.velocity_evidence.held = false;
            if report.accepted {
                // The start of the track that will fix the heading: the INS antenna after the
                // update.
                let mut anchor = fix.pair;
                let s = self.nav.state();
                let cl = s.q_b_n * self.lever_arm;
                anchor.ins = offset_by_m(&[s.lat_rad, s.lon_rad, s.height_m], &cl, rm, rn_cos);
                anchor.gnss = fix.pair.gnss;
                anchor.time_ns = s.time_ns;
                self.recovery.heading = HeadingStatus::Unknown {
                    anchor: Some((anchor, horizontal_variance(&self.p))),
                };
            }
            return report;
        }
        let recovery = self.config.recovery;
        let fast = speed >= recovery.alignment_speed_mps;
        let mut report = self.deferred_report(epoch);
        // The track since the anchor, until the INS is first held on a fix.
        if !self.recovery.velocity_evidence.held {
            let anchor = match self.recovery.heading {
                HeadingStatus::Unknown { anchor: Some(a) } => a,
                _ => (fix.pair, horizontal_variance(&self.p)),
            };
            self.recovery.heading = HeadingStatus::Unknown {
                anchor: Some(anchor),
            };
            let (a, variance_then) = anchor;
            let dp_g = local_m(&fix.pair.gnss, &a.gnss, rm, rn_cos);
            let dp_i = local_m(&fix.pair.ins, &a.ins, rm, rn_cos);
            let ins_variance = (horizontal_variance(&self.p) - variance_then).max(0.0) / 2.0;
            let sigma_m = math::sqrt(
                a.sigma_h_m * a.sigma_h_m + fix.pair.sigma_h_m * fix.pair.sigma_h_m + ins_variance,
            );
            match track_rotation(&dp_i, &dp_g, sigma_m) {
                Some((angle, sigma))
                    if sigma <= recovery.alignment_sigma_rad
                        || (fast && sigma <= recovery.max_linear_heading_sigma_rad) =>
                {
                    if let Some(aligned) = self.align(epoch, fix, angle, sigma) {
                        self.count(&aligned);
                        return aligned;
                    }
                }
                None if fix.velocity.is_none() && math::hypot(dp_g.x, dp_g.y) > 10.0 * sigma_m => {
                    // The tracks differ in length: the INS drifted too far to tell a rotation;
                    // start a new track here.
                    self.recovery.heading = HeadingStatus::Unknown {
                        anchor: Some((fix.pair, horizontal_variance(&self.p))),
                    };
                }
                _ => {}
            }
        }
        // With velocities: the velocity changes over holds at least a second apart.
        if let Some((v_gnss, v_sigma)) = fix.velocity {
            let due = self
                .recovery
                .velocity_evidence
                .last
                .is_none_or(|(t, _)| (epoch.time_ns - t) as f64 * 1e-9 >= HOLD_S);
            if due && let Some(r) = self.align_from_velocities(epoch, fix, v_gnss, v_sigma, fast) {
                report = r;
            }
        }
        self.count(&report);
        report
    }

    /// The unknown heading from the velocity changes (see [`super::RecoveryConfig`]): the pair of this
    /// fix's and the last hold's changes added to the fit, the INS held on the fix, the heading
    /// aligned once the fit allows (the report of the alignment, `None` otherwise).
    fn align_from_velocities(
        &mut self,
        epoch: &GnssEpoch,
        fix: &Fix,
        v_gnss: Vector3<f64>,
        v_sigma: Vector3<f64>,
        fast: bool,
    ) -> Option<MeasurementReport> {
        let recovery = self.config.recovery;
        let evidence = &mut self.recovery.velocity_evidence;
        if let Some((_, previous)) = evidence.last {
            let noise = v_sigma.x * v_sigma.x + v_sigma.y * v_sigma.y;
            evidence
                .fit
                .push(&(fix.at.velocity - previous), &(v_gnss - previous), noise);
        }
        evidence.last = Some((epoch.time_ns, v_gnss));
        evidence.held = true;
        if let Some(r) = evidence.fit.result()
            && r.residual_ratio <= 3.0
            && (r.sigma <= recovery.alignment_sigma_rad
                || (fast && r.sigma <= recovery.max_linear_heading_sigma_rad))
            && let Some(aligned) = self.align(epoch, fix, r.angle, r.sigma)
        {
            return Some(aligned);
        }
        // Hold the INS on the fix: position and velocity from the GNSS, heading unchanged.
        let p = self.p;
        let state = self.state_from_fix(fix, 0.0, Some(v_gnss));
        let nav_p = self.reset_covariance(fix, &p, v_sigma * 2.0, HELD_HEADING_VARIANCE, 1.0);
        self.reset_to(state, &nav_p, None, 0.0);
        None
    }

    /// The report of a fix aligning the heading by `rotation` (sigma `sigma`, at least
    /// [`MIN_RESET_HEADING_SIGMA_RAD`]); `None` when the reset was refused.
    fn align(
        &mut self,
        epoch: &GnssEpoch,
        fix: &Fix,
        rotation: f64,
        sigma: f64,
    ) -> Option<MeasurementReport> {
        let mut report = self.deferred_report(epoch);
        report.reset =
            Some(self.reset_heading(fix, rotation, sigma.max(MIN_RESET_HEADING_SIGMA_RAD))?);
        report.accepted = true;
        report.deferred = false;
        self.recovery.last_applied_ns = Some(epoch.time_ns);
        Some(report)
    }

    fn deferred_report(&self, epoch: &GnssEpoch) -> MeasurementReport {
        MeasurementReport {
            deferred: true,
            ..MeasurementReport::not_applied(epoch, self.nav.state().time_ns)
        }
    }

    /// The in-motion heading alignment (docs/filter.md §8.13).
    fn reset_heading(
        &mut self,
        fix: &Fix,
        rotation: f64,
        sigma: f64,
    ) -> Option<super::recovery::ResetReport> {
        let p = self.p;
        let (velocity, velocity_sigma) = match fix.velocity {
            Some((v, s)) => (Some(v), s * 2.0),
            None => (None, self.kept_velocity_sigma(&p, 1.0, sigma)),
        };
        let state = self.state_from_fix(fix, rotation, velocity);
        let nav_p = self.reset_covariance(fix, &p, velocity_sigma, sigma * sigma, 1.0);
        let report = self.reset_to(state, &nav_p, Some(ResetReason::HeadingAlignment), rotation);
        if report.is_some() {
            self.recovery.velocity_evidence = Default::default();
        }
        report
    }
}
