//! GNSS fixes in the integration filter: position and velocity through the lever arm at their
//! own time (docs/filter.md §8.4.1–§8.4.3), the robust weighting and the adaptive noise scale
//! (§8.11), and the lock-out watch that may reset the state (§8.12).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use sins_model::Mechanization;
use sins_model::rotation::skew;

use super::config::offset_ns;
use super::constraints::check_sigma;
use super::gnss_ins::{GnssIns, Outcome};
use super::history::Interpolated;
use super::measurement::{
    GnssEpoch, MAX_POSITION_SIGMA_M, MAX_VELOCITY_SIGMA_MPS, MeasurementKind, MeasurementReport,
    Update, weighted_update,
};
use super::recovery::{FixPair, local_m, offset_by_m, wrap_pi};
use super::states::{STATES, StateBlock};
use super::statistics::OUTAGE_S;
use crate::error::{Error, Result};
use crate::state::MAX_LATITUDE_RAD;

/// What a GNSS fix says, prepared at the filter's time.
pub(super) struct Fix {
    /// The interpolated INS state at the fix's time (position in metres from the current state).
    pub at: Interpolated,
    /// The lever arm in navigation axes at the fix's time.
    pub cl: Vector3<f64>,
    /// The innovation of the antenna position (predicted − measured), ENU metres.
    pub z_pos: Vector3<f64>,
    /// Its `H` and noise variances (ENU).
    pub h_pos: SMatrix<f64, 3, STATES>,
    pub r_pos: SVector<f64, 3>,
    /// The IMU's velocity the fix measures (the lever-arm term removed) and its sigmas, ENU.
    pub velocity: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The antenna's velocity innovation, its `H` rows and variances.
    pub z_vel: Vector3<f64>,
    pub h_vel: SMatrix<f64, 3, STATES>,
    pub r_vel: SVector<f64, 3>,
    /// The receiver's cross-covariances of the position and of the velocity (east–north,
    /// north–up, up–east; zeros when uncorrelated).
    pub cross: [[f64; 3]; 2],
    pub pair: FixPair,
}

impl GnssIns {
    /// Applies a GNSS epoch at its own time (see the module docs). An epoch later than the
    /// filter's time is validated and held ([`super::held`]): the report says
    /// [`MeasurementReport::held`], and the `push` that reaches the epoch applies it (its report
    /// then from [`Self::take_held_report`]); at most [`super::held::HELD_FIXES`] are held. An
    /// earlier epoch must be within the history ([`super::FilterConfig::history_s`]). Invalid
    /// values are errors; a gated-out epoch is `Ok` with `accepted == false` (and may reset the
    /// state, see [`MeasurementReport::reset`]); with the heading unknown, an epoch in motion is
    /// deferred for the heading alignment.
    ///
    /// The epoch's time is moved onto the IMU time base first, by the time offset in use
    /// ([`super::FilterConfig::gnss_time`], [`Self::gnss_time_offset_s`]): the reports carry the
    /// moved time.
    pub fn push_gnss(&mut self, epoch: &GnssEpoch) -> Result<MeasurementReport> {
        validate_epoch(epoch)?;
        self.healthy()?;
        let epoch = &GnssEpoch {
            time_ns: epoch.time_ns.saturating_add(offset_ns(self.time_offset_s)),
            ..*epoch
        };
        let now = self.nav.state().time_ns;
        if epoch.time_ns > now {
            if !self.held.hold(*epoch) {
                return Err(Error::TooManyHeldFixes {
                    time_ns: epoch.time_ns,
                    filter_time_ns: now,
                    held: super::held::HELD_FIXES,
                });
            }
            return Ok(MeasurementReport {
                held: true,
                ..MeasurementReport::not_applied(epoch, now)
            });
        }
        self.push_gnss_due(epoch)
    }

    /// The oldest report of a held fix applied since the last call, removed (`None` when none
    /// is waiting; the last [`super::held::HELD_REPORTS`] are kept).
    pub fn take_held_report(&mut self) -> Option<MeasurementReport> {
        self.held.take_report()
    }

    /// Number of fixes held for a later time.
    pub fn held_fixes(&self) -> usize {
        self.held.len()
    }

    /// Applies the held fixes the filter's time has reached (from `push`, never fails: a fix
    /// that cannot be applied any more is counted in [`super::FilterStatistics::held_dropped`],
    /// a report not taken in time in `held_reports_dropped`).
    pub(super) fn apply_held(&mut self) {
        let now = self.nav.state().time_ns;
        while let Some(epoch) = self.held.pop_due(now) {
            match self.push_gnss_due(&epoch) {
                Ok(report) => {
                    if self.held.keep_report(report) {
                        self.statistics.held_reports_dropped += 1;
                    }
                }
                Err(_) => self.statistics.held_dropped += 1,
            }
        }
    }

    /// [`Self::push_gnss`] for a validated epoch at or before the filter's time.
    fn push_gnss_due(&mut self, epoch: &GnssEpoch) -> Result<MeasurementReport> {
        self.ready()?;
        let fix = self.prepare_fix(epoch)?;
        let previous = self.recovery.last_fix.replace(fix.pair);
        let outage_end =
            previous.is_some_and(|p| (epoch.time_ns - p.time_ns) as f64 * 1e-9 >= OUTAGE_S);
        self.recovery.after_outage |= outage_end;
        if !self.recovery.heading_known() {
            return Ok(self.gnss_without_heading(epoch, &fix, previous.as_ref()));
        }
        let report = self.apply_fix(epoch, &fix);
        if outage_end && report.nis_parts[0].is_finite() {
            let o = &mut self.statistics.outages;
            o.fixes += 1;
            o.nis_sum += report.nis_parts[0];
            o.nis_max = o.nis_max.max(report.nis_parts[0]);
        }
        Ok(report)
    }

    /// The innovation, `H` and `R` of a fix at the filter's time (see docs/filter.md §8.4.2,
    /// §8.4.3).
    pub(super) fn prepare_fix(&self, epoch: &GnssEpoch) -> Result<Fix> {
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
        let eq = self.nav.config().earth.quantities(
            reference.lat_rad,
            reference.height_m,
            &reference.vel_enu_mps,
        );
        let w = self.rate;
        let w_in = eq.w_in();
        let lever_velocity = c * w.cross(&l) - w_in.cross(&cl);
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
        // §8.21: the fix is predicted δτ late, so the antenna has moved on by its velocity;
        // a velocity not known to differ from zero (within 3σ), or not known in direction (the
        // heading unknown), is no evidence of the offset.
        let time_offset = StateBlock::TimeOffset.offset();
        let antenna_velocity = at.velocity + lever_velocity;
        let v = StateBlock::Velocity.offset();
        let sigma_v2 = self.p[(v, v)] + self.p[(v + 1, v + 1)] + self.p[(v + 2, v + 2)];
        let offset_observed = active.contains(StateBlock::TimeOffset)
            && self.recovery.heading_known()
            && antenna_velocity.norm_squared() > 9.0 * sigma_v2;
        if offset_observed {
            h_pos.column_mut(time_offset).copy_from(&antenna_velocity);
        }
        let sigma_pos = Vector3::from(epoch.sigma_enu_m);
        let mut r_pos = sigma_pos.component_mul(&sigma_pos);
        if !self.recovery.heading_known() {
            // The lever arm's horizontal direction is unknown with the heading.
            let lh2 = cl.x * cl.x + cl.y * cl.y;
            r_pos[0] += lh2;
            r_pos[1] += lh2;
        }
        let mut z_vel = Vector3::zeros();
        let mut h_vel = SMatrix::<f64, 3, STATES>::zeros();
        let mut r_vel = SVector::<f64, 3>::zeros();
        let velocity = epoch.velocity.map(|vel| {
            let measured_v = Vector3::from(vel.enu_mps);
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
            if offset_observed {
                h_vel.column_mut(time_offset).copy_from(&at.acceleration);
            }
            let sigma_vel = Vector3::from(vel.sigma_enu_mps);
            r_vel = sigma_vel.component_mul(&sigma_vel);
            (measured_v - lever_velocity, sigma_vel)
        });
        let ins = offset_by_m(&here, &predicted, rm, rn_cos);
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
            cross: [
                epoch.cross_covariance_m2,
                epoch
                    .velocity
                    .map_or([0.0; 3], |v| v.cross_covariance_m2ps2),
            ],
            pair: FixPair {
                time_ns: epoch.time_ns,
                gnss,
                ins,
                ins_velocity: at.velocity,
                sigma_h_m: sigma_pos.x.max(sigma_pos.y),
                sigma_v_m: sigma_pos.z,
            },
        })
    }

    /// The update of a whole fix: position alone, or position and velocity stacked.
    pub(super) fn apply_fix(&mut self, epoch: &GnssEpoch, fix: &Fix) -> MeasurementReport {
        match fix.velocity {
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
        }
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
        // §8.22: a receiver covariance with cross terms is whitened by its Cholesky factor `L`
        // (`R = L Lᵀ`): `L⁻¹ z`, `L⁻¹ H` and unit variances give the same update and NIS; the
        // report keeps the innovation and its sigmas in metres.
        let whitened = whiten(z, h, r, &fix.cross);
        let (z, h, r) = match &whitened {
            Some(w) => (&w.z, &w.h, &w.r),
            None => (z, h, r),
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
        if let Some(w) = &whitened {
            let s_whitened = wu.s.fixed_view::<M, M>(0, 0).into_owned();
            let s_m = w.l * s_whitened * w.l.transpose();
            for i in 0..M {
                wu.update.innovation_sigma[i] = sins_model::math::sqrt(s_m[(i, i)].max(0.0));
            }
        }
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
        innovation[..M].copy_from_slice(whitened.as_ref().map_or(z, |w| &w.raw_z).as_slice());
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
                    Outcome {
                        kind,
                        time_ns: epoch.time_ns,
                        innovation,
                        update: Update {
                            accepted: false,
                            ..wu.update
                        },
                        weights: wu.weights,
                        nis_parts: wu.nis_parts,
                    },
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
            Outcome {
                kind,
                time_ns: epoch.time_ns,
                innovation,
                update: wu.update,
                weights: wu.weights,
                nis_parts: wu.nis_parts,
            },
            &p_prior,
        );
        report.noise_scale = scales;
        report
    }
}

/// A GNSS update whitened by the Cholesky factor of its receiver covariance (§8.22).
struct Whitened<const M: usize> {
    /// `L⁻¹ z`, `L⁻¹ H`, unit variances.
    z: SVector<f64, M>,
    h: SMatrix<f64, M, STATES>,
    r: SVector<f64, M>,
    /// The factor, block-diagonal (position, velocity).
    l: SMatrix<f64, M, M>,
    /// The innovation in metres (and metres per second).
    raw_z: SVector<f64, M>,
}

/// The full covariance of three ENU axes from their variances (diagonal of `r`) and the
/// cross-covariances east–north, north–up, up–east.
pub(crate) fn enu_covariance(variances: [f64; 3], cross: &[f64; 3]) -> Matrix3<f64> {
    let [en, nu, ue] = *cross;
    Matrix3::new(
        variances[0],
        en,
        ue,
        en,
        variances[1],
        nu,
        ue,
        nu,
        variances[2],
    )
}

/// The whitened update, or `None` when every cross term is zero (then the update is the
/// diagonal one, bit for bit) or the covariance is not positive definite (it was validated
/// with the receiver's own variances; the diagonal used may only be larger, so this does not
/// happen in practice and the diagonal update is the safe fallback).
fn whiten<const M: usize>(
    z: &SVector<f64, M>,
    h: &SMatrix<f64, M, STATES>,
    r: &SVector<f64, M>,
    cross: &[[f64; 3]; 2],
) -> Option<Whitened<M>> {
    let blocks = M / 3;
    if cross[..blocks].iter().flatten().all(|&c| c == 0.0) {
        return None;
    }
    let mut l = SMatrix::<f64, M, M>::zeros();
    for (b, cross) in cross.iter().enumerate().take(blocks) {
        let o = 3 * b;
        let full = enu_covariance([r[o], r[o + 1], r[o + 2]], cross);
        let factor = full.cholesky()?.l();
        l.fixed_view_mut::<3, 3>(o, o).copy_from(&factor);
    }
    let solve = |x: &SMatrix<f64, M, STATES>| l.solve_lower_triangular(x);
    let h_w = solve(h)?;
    let z_w = l.solve_lower_triangular(z)?;
    Some(Whitened {
        z: z_w,
        h: h_w,
        r: SVector::repeat(1.0),
        l,
        raw_z: *z,
    })
}

/// The cross-covariances of three axes with these sigmas: finite, and a positive-definite
/// covariance with them.
fn check_cross(what: &'static str, sigmas: [f64; 3], cross: &[f64; 3]) -> Result<()> {
    for &c in cross {
        if !c.is_finite() {
            return Err(Error::InvalidMeasurement {
                what,
                value: c,
                reason: "cross-covariances must be finite",
            });
        }
    }
    if cross.iter().all(|&c| c == 0.0) {
        return Ok(());
    }
    let full = enu_covariance(sigmas.map(|s| s * s), cross);
    if full.cholesky().is_none() {
        let value = cross
            .iter()
            .fold(0.0_f64, |m, &c| if c.abs() > m.abs() { c } else { m });
        return Err(Error::InvalidMeasurement {
            what,
            value,
            reason: "with the sigmas, the covariance must be positive definite",
        });
    }
    Ok(())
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
        ("GNSS sigma east", e.sigma_enu_m[0]),
        ("GNSS sigma north", e.sigma_enu_m[1]),
        ("GNSS sigma up", e.sigma_enu_m[2]),
    ] {
        check_sigma(what, s, MAX_POSITION_SIGMA_M)?;
    }
    check_cross(
        "GNSS position cross-covariance",
        e.sigma_enu_m,
        &e.cross_covariance_m2,
    )?;
    if let Some(v) = &e.velocity {
        for (what, x) in [
            ("GNSS velocity east", v.enu_mps[0]),
            ("GNSS velocity north", v.enu_mps[1]),
            ("GNSS velocity up", v.enu_mps[2]),
        ] {
            finite(what, x)?;
        }
        for (what, s) in [
            ("GNSS velocity sigma east", v.sigma_enu_mps[0]),
            ("GNSS velocity sigma north", v.sigma_enu_mps[1]),
            ("GNSS velocity sigma up", v.sigma_enu_mps[2]),
        ] {
            check_sigma(what, s, MAX_VELOCITY_SIGMA_MPS)?;
        }
        check_cross(
            "GNSS velocity cross-covariance",
            v.sigma_enu_mps,
            &v.cross_covariance_m2ps2,
        )?;
    }
    Ok(())
}
