//! The measurements of the integration filter: GNSS position and velocity through the lever arm
//! at their own time, zero velocity, zero angular rate and the non-holonomic constraint
//! (docs/filter.md §8.4), with the robust weighting, the lock-out watch and the unknown heading's
//! alignment (§8.11–§8.13).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use sins_model::rotation::skew;
use sins_model::{Mechanization, math};

use super::gnss_ins::{GnssIns, HELD_HEADING_VARIANCE};
use super::history::Interpolated;
use super::measurement::{
    GnssEpoch, MAX_POSITION_SIGMA_M, MAX_RATE_SIGMA_RAD_S, MAX_VELOCITY_SIGMA_MPS, MeasurementKind,
    MeasurementReport, Update, kalman_update, weighted_update,
};
use super::recovery::{
    FixPair, HeadingStatus, ResetReason, local_m, rotate_about_vertical, track_rotation, wrap_pi,
};
use super::states::{STATES, StateBlock, StateMatrix};
use super::statistics::OUTAGE_S;
use crate::error::{Error, Result};
use crate::state::{MAX_LATITUDE_RAD, NavState};

/// While the heading is unknown, a fix whose GNSS horizontal speed plus its uncertainty is below
/// 1.5 times this is taken at rest \[m/s\].
pub const STATIONARY_SPEED_MPS: f64 = 0.2;

/// While the heading is unknown and the fixes carry velocities, the INS is held on a fix at
/// most this often \[s\] (the velocity changes between holds fix the heading).
const HOLD_S: f64 = 1.0;

/// The smallest heading sigma a reset claims \[rad\] (0.5°).
const MIN_RESET_HEADING_SIGMA_RAD: f64 = 0.5 * core::f64::consts::PI / 180.0;
/// Without evidence of the heading, a reset after sustained rejections keeps it with at least
/// this sigma \[rad\] (10°): the filter has shown its covariance wrong, and a heading error
/// hides at constant velocity.
const KEPT_HEADING_SIGMA_RAD: f64 = 10.0 * core::f64::consts::PI / 180.0;
/// A rotation of the track is applied when it exceeds three of its sigmas and this \[rad\] (2°).
const MIN_TRACK_ROTATION_RAD: f64 = 2.0 * core::f64::consts::PI / 180.0;

/// What a GNSS fix says, prepared at the filter's time.
struct Fix {
    /// The interpolated INS state at the fix's time (position in metres from the current state).
    at: Interpolated,
    /// The lever arm in navigation axes at the fix's time.
    cl: Vector3<f64>,
    /// The innovation of the antenna position (predicted − measured), ENU metres.
    z_pos: Vector3<f64>,
    /// Its `H` and noise variances (ENU).
    h_pos: SMatrix<f64, 3, STATES>,
    r_pos: SVector<f64, 3>,
    /// The IMU's velocity the fix measures (the lever-arm term removed) and its sigmas, ENU.
    velocity: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The antenna's velocity innovation, its `H` rows and variances.
    z_vel: Vector3<f64>,
    h_vel: SMatrix<f64, 3, STATES>,
    r_vel: SVector<f64, 3>,
    pair: FixPair,
}

impl GnssIns {
    /// Applies a GNSS epoch at its own time (see the module docs). The filter's time must have
    /// reached the epoch (push the IMU samples up to it first), and the epoch must be within the
    /// recent states ([`super::history::HISTORY_LEN`] updates). Invalid values are errors; a
    /// gated-out epoch is `Ok` with `accepted == false` (and may reset the state, see
    /// [`MeasurementReport::reset`]); with the heading unknown, an epoch in motion is deferred
    /// for the heading alignment.
    pub fn push_gnss(&mut self, epoch: &GnssEpoch) -> Result<MeasurementReport> {
        validate_epoch(epoch)?;
        self.healthy()?;
        let now = self.nav.state().time_ns;
        if epoch.time_ns > now {
            return Err(Error::MeasurementAhead {
                time_ns: epoch.time_ns,
                filter_time_ns: now,
            });
        }
        self.propagate();
        self.healthy()?;
        let fix = self.prepare_fix(epoch)?;
        let previous = self.recovery.last_fix.replace(fix.pair);
        let outage_end =
            previous.is_some_and(|p| (epoch.time_ns - p.time_ns) as f64 * 1e-9 >= OUTAGE_S);
        self.recovery.after_outage |= outage_end;
        if !self.recovery.heading_known() {
            return Ok(self.gnss_without_heading(epoch, &fix, previous.as_ref()));
        }
        let report = match fix.velocity {
            None => self.apply_gnss(
                MeasurementKind::GnssPosition,
                epoch,
                &fix,
                &fix.z_pos,
                &fix.h_pos,
                &fix.r_pos,
            ),
            Some(_) => {
                let mut z = SVector::<f64, 6>::zeros();
                z.fixed_rows_mut::<3>(0).copy_from(&fix.z_pos);
                z.fixed_rows_mut::<3>(3).copy_from(&fix.z_vel);
                let mut h = SMatrix::<f64, 6, STATES>::zeros();
                h.fixed_view_mut::<3, STATES>(0, 0).copy_from(&fix.h_pos);
                h.fixed_view_mut::<3, STATES>(3, 0).copy_from(&fix.h_vel);
                let mut r = SVector::<f64, 6>::zeros();
                r.fixed_rows_mut::<3>(0).copy_from(&fix.r_pos);
                r.fixed_rows_mut::<3>(3).copy_from(&fix.r_vel);
                self.apply_gnss(
                    MeasurementKind::GnssPositionVelocity,
                    epoch,
                    &fix,
                    &z,
                    &h,
                    &r,
                )
            }
        };
        if outage_end {
            let o = &mut self.statistics.outages;
            o.fixes += 1;
            o.nis_sum += report.nis_parts[0];
            o.nis_max = o.nis_max.max(report.nis_parts[0]);
        }
        Ok(report)
    }

    /// The innovation, `H` and `R` of a fix at the filter's time (see docs/filter.md §8.4.2,
    /// §8.4.3).
    fn prepare_fix(&self, epoch: &GnssEpoch) -> Result<Fix> {
        let reference = *self.nav.state();
        let (rm, rn_cos) = self.radii();
        let Some(at) = self.history.at(epoch.time_ns, &reference, rm, rn_cos) else {
            return Err(Error::MeasurementTooOld {
                time_ns: epoch.time_ns,
                oldest_ns: self.history.oldest_ns(),
            });
        };
        let now = reference.time_ns;
        let dt = (now - epoch.time_ns) as f64 * 1e-9;
        let c = at.q_b_n.to_rotation_matrix().into_inner();
        let l = self.lever_arm;
        let cl = c * l;
        let here = [reference.lat_rad, reference.lon_rad, reference.height_m];
        let gnss = [epoch.lat_rad, wrap_pi(epoch.lon_rad), epoch.height_m];
        let measured = local_m(&gnss, &here, rm, rn_cos);
        let predicted = at.position_m + cl;
        let z_pos = predicted - measured;
        let active = self.config.states;
        let mut h_pos = SMatrix::<f64, 3, STATES>::zeros();
        h_pos
            .fixed_view_mut::<3, 3>(0, StateBlock::Position.offset())
            .copy_from(&Matrix3::identity());
        h_pos
            .fixed_view_mut::<3, 3>(0, StateBlock::Velocity.offset())
            .copy_from(&(Matrix3::identity() * -dt));
        h_pos
            .fixed_view_mut::<3, 3>(0, StateBlock::Attitude.offset())
            .copy_from(&skew(&cl));
        if active.contains(StateBlock::LeverArm) {
            h_pos
                .fixed_view_mut::<3, 3>(0, StateBlock::LeverArm.offset())
                .copy_from(&c);
        }
        let [sn, se, sd] = epoch.sigma_ned_m;
        let mut r_pos = SVector::<f64, 3>::new(se * se, sn * sn, sd * sd);
        if !self.recovery.heading_known() {
            // The lever arm's horizontal direction is unknown with the heading.
            let lh2 = cl.x * cl.x + cl.y * cl.y;
            r_pos[0] += lh2;
            r_pos[1] += lh2;
        }
        let eq = self.nav.config().earth.quantities(
            reference.lat_rad,
            reference.height_m,
            &reference.vel_enu_mps,
        );
        let w = self.rate;
        let w_in = eq.w_in();
        let lever_velocity = c * w.cross(&l) - w_in.cross(&cl);
        let mut z_vel = Vector3::zeros();
        let mut h_vel = SMatrix::<f64, 3, STATES>::zeros();
        let mut r_vel = SVector::<f64, 3>::zeros();
        let velocity = epoch.velocity.map(|vel| {
            let measured_v = Vector3::new(vel.ned_mps[1], vel.ned_mps[0], -vel.ned_mps[2]);
            z_vel = at.velocity + lever_velocity - measured_v;
            h_vel
                .fixed_view_mut::<3, 3>(0, StateBlock::Velocity.offset())
                .copy_from(&Matrix3::identity());
            h_vel
                .fixed_view_mut::<3, 3>(0, StateBlock::Attitude.offset())
                .copy_from(&(skew(&(c * w.cross(&l))) - skew(&w_in) * skew(&cl)));
            let c_lx = c * skew(&l);
            if active.contains(StateBlock::GyroBias) {
                h_vel
                    .fixed_view_mut::<3, 3>(0, StateBlock::GyroBias.offset())
                    .copy_from(&(-c_lx));
            }
            if active.contains(StateBlock::GyroScale) {
                h_vel
                    .fixed_view_mut::<3, 3>(0, StateBlock::GyroScale.offset())
                    .copy_from(&(-c_lx * Matrix3::from_diagonal(&w)));
            }
            if active.contains(StateBlock::LeverArm) {
                h_vel
                    .fixed_view_mut::<3, 3>(0, StateBlock::LeverArm.offset())
                    .copy_from(&(c * skew(&w) - skew(&w_in) * c));
            }
            let [svn, sve, svd] = vel.sigma_ned_mps;
            r_vel = SVector::<f64, 3>::new(sve * sve, svn * svn, svd * svd);
            (measured_v - lever_velocity, Vector3::new(sve, svn, svd))
        });
        let ins = [
            here[0] + predicted.y / rm,
            here[1] + predicted.x / rn_cos,
            here[2] + predicted.z,
        ];
        Ok(Fix {
            at,
            cl,
            z_pos,
            h_pos,
            r_pos,
            velocity,
            z_vel,
            h_vel,
            r_vel,
            pair: FixPair {
                time_ns: epoch.time_ns,
                gnss,
                ins,
                ins_velocity: at.velocity,
                sigma_h_m: sn.max(se),
                sigma_v_m: sd,
            },
        })
    }

    /// The gated, robustly weighted update of a fix with the heading known, and the lock-out
    /// watch after it.
    fn apply_gnss<const M: usize>(
        &mut self,
        kind: MeasurementKind,
        epoch: &GnssEpoch,
        fix: &Fix,
        z: &SVector<f64, M>,
        h: &SMatrix<f64, M, STATES>,
        r: &SVector<f64, M>,
    ) -> MeasurementReport {
        let p_prior = self.p;
        let scales = if self.config.adaptive_noise {
            [self.noise_scale[0].scale(), self.noise_scale[1].scale()]
        } else {
            [1.0; 2]
        };
        let mut r_used = *r;
        for i in 0..M {
            r_used[i] *= scales[i / 3];
        }
        let mut wu = weighted_update(
            &mut self.p,
            z,
            h,
            &r_used,
            self.gates[M],
            &self.config.robust,
        );
        // The scales judge the NIS with the noise used; the statistics the nominal one.
        for part in 0..2 {
            if wu.nis_parts[part].is_finite() {
                self.noise_scale[part].push(wu.nis_parts[part]);
            }
        }
        for (part, start) in [(0, 0), (1, 3)] {
            if start + 3 <= M && scales[part] != 1.0 {
                let mut block = wu.s.fixed_view::<3, 3>(start, start).into_owned();
                for i in 0..3 {
                    block[(i, i)] -= r_used[start + i] - r[start + i];
                }
                let zb = z.fixed_rows::<3>(start).into_owned();
                wu.nis_parts[part] = block.cholesky().map_or(f64::NAN, |c| zb.dot(&c.solve(&zb)));
            }
        }
        let mut innovation = [0.0; 6];
        innovation[..M].copy_from_slice(z.as_slice());
        if wu.update.accepted {
            self.recovery.rejections.clear();
            self.recovery.after_gap = false;
            self.recovery.after_outage = false;
            self.recovery.last_applied_ns = Some(epoch.time_ns);
        } else if wu.update.nis.is_finite() {
            let (rm, rn_cos) = self.radii();
            self.recovery.rejections.push(fix.pair, rm, rn_cos);
            if let Some(reason) = self.recovery.reset_due(&self.config.recovery) {
                let mut report = self.conclude(
                    kind,
                    epoch.time_ns,
                    M,
                    innovation,
                    Update {
                        accepted: false,
                        ..wu.update
                    },
                    wu.weights,
                    wu.nis_parts,
                    &p_prior,
                );
                report.reset = self.reset_from_fix(fix, reason);
                report.noise_scale = scales;
                if report.reset.is_some() {
                    self.recovery.last_applied_ns = Some(epoch.time_ns);
                }
                return report;
            }
        }
        let mut report = self.conclude(
            kind,
            epoch.time_ns,
            M,
            innovation,
            wu.update,
            wu.weights,
            wu.nis_parts,
            &p_prior,
        );
        report.noise_scale = scales;
        report
    }

    /// A fix while the heading is unknown (docs/filter.md §8.13): applied at rest, deferred in
    /// motion, and the heading aligned once the track allows.
    fn gnss_without_heading(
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
            let report = match fix.velocity {
                None => self.apply_gnss(
                    MeasurementKind::GnssPosition,
                    epoch,
                    fix,
                    &fix.z_pos,
                    &fix.h_pos,
                    &fix.r_pos,
                ),
                Some(_) => {
                    let mut z = SVector::<f64, 6>::zeros();
                    z.fixed_rows_mut::<3>(0).copy_from(&fix.z_pos);
                    z.fixed_rows_mut::<3>(3).copy_from(&fix.z_vel);
                    let mut h = SMatrix::<f64, 6, STATES>::zeros();
                    h.fixed_view_mut::<3, STATES>(0, 0).copy_from(&fix.h_pos);
                    h.fixed_view_mut::<3, STATES>(3, 0).copy_from(&fix.h_vel);
                    let mut r = SVector::<f64, 6>::zeros();
                    r.fixed_rows_mut::<3>(0).copy_from(&fix.r_pos);
                    r.fixed_rows_mut::<3>(3).copy_from(&fix.r_vel);
                    self.apply_gnss(
                        MeasurementKind::GnssPositionVelocity,
                        epoch,
                        fix,
                        &z,
                        &h,
                        &r,
                    )
                }
            };
            self.recovery.velocity_evidence.last = fix.velocity.map(|(v, _)| (epoch.time_ns, v));
            self.recovery.velocity_evidence.held = false;
            if report.accepted {
                // The start of the track that will fix the heading: the INS antenna after the
                // update.
                let mut anchor = fix.pair;
                let s = self.nav.state();
                let cl = s.q_b_n * self.lever_arm;
                anchor.ins = [
                    s.lat_rad + cl.y / rm,
                    s.lon_rad + cl.x / rn_cos,
                    s.height_m + cl.z,
                ];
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
                    report.reset =
                        self.reset_heading(fix, angle, sigma.max(MIN_RESET_HEADING_SIGMA_RAD));
                    if report.reset.is_some() {
                        report.accepted = true;
                        report.deferred = false;
                        self.recovery.last_applied_ns = Some(epoch.time_ns);
                        self.count(&report);
                        return report;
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

    /// The unknown heading from the velocity changes (see [`super::recovery`]): the pair of this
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
        {
            let mut report = self.deferred_report(epoch);
            report.reset =
                self.reset_heading(fix, r.angle, r.sigma.max(MIN_RESET_HEADING_SIGMA_RAD));
            if report.reset.is_some() {
                report.accepted = true;
                report.deferred = false;
                self.recovery.last_applied_ns = Some(epoch.time_ns);
                return Some(report);
            }
        }
        // Hold the INS on the fix: position and velocity from the GNSS, heading unchanged.
        let p = self.p;
        let state = self.state_from_fix(fix, 0.0, Some(v_gnss));
        let nav_p = self.reset_covariance(fix, &p, v_sigma * 2.0, HELD_HEADING_VARIANCE, 1.0);
        self.reset_to(state, &nav_p, None, 0.0);
        None
    }

    fn deferred_report(&self, epoch: &GnssEpoch) -> MeasurementReport {
        MeasurementReport {
            kind: if epoch.velocity.is_some() {
                MeasurementKind::GnssPositionVelocity
            } else {
                MeasurementKind::GnssPosition
            },
            time_ns: epoch.time_ns,
            applied_at_ns: self.nav.state().time_ns,
            dimension: if epoch.velocity.is_some() { 6 } else { 3 },
            innovation: [0.0; 6],
            innovation_sigma: [0.0; 6],
            nis: f64::NAN,
            nis_parts: [f64::NAN; 2],
            gate: f64::INFINITY,
            accepted: false,
            weights: [1.0; 6],
            noise_scale: [1.0; 2],
            deferred: true,
            reset: None,
        }
    }

    /// The IMU's state at the filter's time from a fix: the fix's antenna position through the
    /// lever arm (attitude turned by `rotation`), the INS's own motion since the fix's time
    /// added, velocity `velocity` (ENU, at the fix's time) or the INS's turned by `rotation`.
    fn state_from_fix(&self, fix: &Fix, rotation: f64, velocity: Option<Vector3<f64>>) -> NavState {
        let mut s = *self.nav.state();
        rotate_about_vertical(&mut s, rotation);
        let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), rotation);
        let since_fix = turn * (-fix.at.position_m);
        let cl = turn * fix.cl;
        let (rm, rn_cos) = self.radii();
        let imu = -cl + since_fix;
        s.lat_rad = fix.pair.gnss[0] + imu.y / rm;
        s.lon_rad = wrap_pi(fix.pair.gnss[1] + imu.x / rn_cos);
        s.height_m = fix.pair.gnss[2] + imu.z;
        if let Some(v) = velocity {
            s.vel_enu_mps = v + turn * (self.nav.state().vel_enu_mps - fix.at.velocity);
        }
        s
    }

    /// The reset after a sustained rejection or a long gap (docs/filter.md §8.12).
    fn reset_from_fix(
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
            _ => {
                let speed = self.nav.state().vel_enu_mps.norm();
                let extra = speed * heading_sigma;
                (
                    None,
                    Vector3::new(
                        math::sqrt(4.0 * p[(3, 3)] + extra * extra),
                        math::sqrt(4.0 * p[(4, 4)] + extra * extra),
                        math::sqrt(4.0 * p[(5, 5)]),
                    ),
                )
            }
        };
        let state = self.state_from_fix(fix, rotation, velocity);
        let nav_p = self.reset_covariance(fix, &p, velocity_sigma, heading_var, 4.0);
        self.reset_to(state, &nav_p, Some(reason), rotation)
    }

    /// The in-motion heading alignment (docs/filter.md §8.13).
    fn reset_heading(
        &mut self,
        fix: &Fix,
        rotation: f64,
        sigma: f64,
    ) -> Option<super::recovery::ResetReport> {
        let p = self.p;
        let speed = self.nav.state().vel_enu_mps.norm();
        let extra = speed * sigma;
        let (velocity, velocity_sigma) = match fix.velocity {
            Some((v, s)) => (Some(v), s * 2.0),
            None => (
                None,
                Vector3::new(
                    math::sqrt(p[(3, 3)] + extra * extra),
                    math::sqrt(p[(4, 4)] + extra * extra),
                    math::sqrt(p[(5, 5)]),
                ),
            ),
        };
        let state = self.state_from_fix(fix, rotation, velocity);
        let nav_p = self.reset_covariance(fix, &p, velocity_sigma, sigma * sigma, 1.0);
        let report = self.reset_to(state, &nav_p, Some(ResetReason::HeadingAlignment), rotation);
        if report.is_some() {
            self.recovery.velocity_evidence = Default::default();
        }
        report
    }

    /// The navigation block after a reset: position from the fix (sigmas doubled, the lever
    /// arm's heading uncertainty added), the given velocity sigmas, roll and pitch kept with
    /// their variances times `tilt_scale`, the heading's variance `heading_var`; no
    /// cross-covariances.
    fn reset_covariance(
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

    /// Applies a zero-velocity update at the filter's time: the vehicle is known to be at rest,
    /// with velocity noise `sigma_mps` (per axis).
    pub fn push_zero_velocity(&mut self, sigma_mps: f64) -> Result<MeasurementReport> {
        check_sigma("zero-velocity sigma", sigma_mps, MAX_VELOCITY_SIGMA_MPS)?;
        self.healthy()?;
        self.propagate();
        self.healthy()?;
        let z = self.nav.state().vel_enu_mps;
        let mut h = SMatrix::<f64, 3, STATES>::zeros();
        h.fixed_view_mut::<3, 3>(0, StateBlock::Velocity.offset())
            .copy_from(&Matrix3::identity());
        let r = SVector::<f64, 3>::repeat(sigma_mps * sigma_mps);
        let p_prior = self.p;
        let u = kalman_update(&mut self.p, &z, &h, &r, self.gates[3]);
        let mut zz = [0.0; 6];
        zz[..3].copy_from_slice(z.as_slice());
        let now = self.nav.state().time_ns;
        Ok(self.conclude(
            MeasurementKind::ZeroVelocity,
            now,
            3,
            zz,
            u,
            [1.0; 6],
            [f64::NAN; 2],
            &p_prior,
        ))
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
        self.healthy()?;
        self.propagate();
        self.healthy()?;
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
        let p_prior = self.p;
        let u = kalman_update(&mut self.p, &z, &h, &r, self.gates[3]);
        let mut zz = [0.0; 6];
        zz[..3].copy_from_slice(z.as_slice());
        Ok(self.conclude(
            MeasurementKind::ZeroAngularRate,
            s.time_ns,
            3,
            zz,
            u,
            [1.0; 6],
            [f64::NAN; 2],
            &p_prior,
        ))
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
        self.healthy()?;
        self.propagate();
        self.healthy()?;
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
        let p_prior = self.p;
        let u = kalman_update(&mut self.p, &z, &h, &r, self.gates[2]);
        let mut zz = [0.0; 6];
        zz[..2].copy_from_slice(z.as_slice());
        Ok(self.conclude(
            MeasurementKind::NonHolonomic,
            s.time_ns,
            2,
            zz,
            u,
            [1.0; 6],
            [f64::NAN; 2],
            &p_prior,
        ))
    }
}

fn check_sigma(what: &'static str, value: f64, max: f64) -> Result<()> {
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

fn validate_epoch(e: &GnssEpoch) -> Result<()> {
    let finite = |what: &'static str, value: f64| {
        if value.is_finite() {
            Ok(())
        } else {
            Err(Error::InvalidMeasurement {
                what,
                value,
                reason: "must be finite",
            })
        }
    };
    finite("GNSS latitude", e.lat_rad)?;
    finite("GNSS longitude", e.lon_rad)?;
    finite("GNSS height", e.height_m)?;
    if e.lat_rad.abs() > MAX_LATITUDE_RAD {
        return Err(Error::InvalidMeasurement {
            what: "GNSS latitude",
            value: e.lat_rad,
            reason: "must be within ±89.5°",
        });
    }
    let pi = core::f64::consts::PI;
    if !(-pi..2.0 * pi).contains(&e.lon_rad) {
        return Err(Error::InvalidMeasurement {
            what: "GNSS longitude",
            value: e.lon_rad,
            reason: "must be within [-180°, 360°)",
        });
    }
    for (what, s) in [
        ("GNSS sigma north", e.sigma_ned_m[0]),
        ("GNSS sigma east", e.sigma_ned_m[1]),
        ("GNSS sigma down", e.sigma_ned_m[2]),
    ] {
        check_sigma(what, s, MAX_POSITION_SIGMA_M)?;
    }
    if let Some(v) = &e.velocity {
        for (what, x) in [
            ("GNSS velocity north", v.ned_mps[0]),
            ("GNSS velocity east", v.ned_mps[1]),
            ("GNSS velocity down", v.ned_mps[2]),
        ] {
            finite(what, x)?;
        }
        for (what, s) in [
            ("GNSS velocity sigma north", v.sigma_ned_mps[0]),
            ("GNSS velocity sigma east", v.sigma_ned_mps[1]),
            ("GNSS velocity sigma down", v.sigma_ned_mps[2]),
        ] {
            check_sigma(what, s, MAX_VELOCITY_SIGMA_MPS)?;
        }
    }
    Ok(())
}
