//! The streaming GNSS/INS filter: a strapdown mechanization with an error-state Kalman filter
//! in closed loop (docs/filter.md §8).
//!
//! Per IMU sample ([`Mechanization::push`]): the current sensor-error estimate corrects the
//! sample, the mechanization integrates it, and four running sums (`Σ C Δt`, `Σ C diag(Δθ)`,
//! `Σ C diag(Δv)`, `Σ C Δv`) collect what the transition matrix needs; every
//! [`FilterConfig::covariance_interval_ns`] the covariance is propagated with `F` at the means
//! of those sums and checked ([`super::CovarianceFailure`]). A bridged gap adds the motion the IMU did not
//! see to the covariance ([`super::RecoveryConfig`]). Nothing is allocated and nothing can fail per
//! sample: a covariance that fails its check stops the estimation and every later step carries
//! [`NavFlags::ESTIMATE_INVALID`].
//!
//! Per measurement (the `push_*` methods of `gnss_update.rs` and `constraints.rs`): the covariance
//! is propagated to the filter's time, the measurement is predicted at its own time from the recent
//! states ([`super::history`]), gated, robustly weighted ([`super::RobustWeighting`]), applied in Joseph
//! form, and fed back: position, velocity and attitude corrected, sensor errors composed into the
//! correction, lever arm corrected, the error state reset to zero. Sustained rejections of agreeing
//! fixes, the first rejected fix after a long gap and the in-motion heading alignment reset the
//! navigation state instead ([`super::RecoveryConfig`]).

use nalgebra::{Matrix3, Vector3};
use sins_model::frames::{BodyFrame, Rfu, Vector};
use sins_model::{BodySample, ImuModel, Mechanization, NavFlags, NavStep, math};

use super::adaptive::NoiseScale;
use super::chi_square::gate_threshold;
use super::config::{FilterConfig, MAX_TIME_OFFSET_S};
use super::error_state::{correct, phi_covariance_from_euler};
use super::health::{CovarianceFailure, CovarianceStage, first_invalid_state};
use super::held::HeldFixes;
use super::history::History;
use super::measurement::{MeasurementKind, MeasurementReport, Update};
use super::model::{
    ModelInputs, continuous_f_enu, decay_rates, discretize, process_noise_diagonal,
};
use super::outputs::{
    HeadingStatusRecord, NavSigmas, SensorErrors, sensor_sigmas, time_offset_sigma,
};
use super::pose::StateAt;
use super::recovery::{HeadingStatus, Recovery};
use super::smoother::{EpochRecord, SmootherLog};
use super::states::{ActiveStates, STATES, StateBlock, StateMatrix, StateVector};
use super::statistics::{FilterStatistics, KindStatistics, StatisticKind};
use crate::config::{Algorithm, Config, VerticalChannel};
use crate::error::{Error, Result};
use crate::mechanization::Strapdown;
use crate::state::NavState;

/// The variance at which an unknown heading's state is held, decoupled from every other state,
/// until the in-motion alignment \[rad²\] (nothing is linearised about it).
pub(crate) const HELD_HEADING_VARIANCE: f64 = 1e-12;

/// The standard deviation of a heading uniform on the circle, `π/√3` \[rad\]: the sigma reported
/// while the heading is unknown.
pub const UNKNOWN_HEADING_SIGMA_RAD: f64 = core::f64::consts::PI / 1.732_050_807_568_877_2;

/// Running sums over the samples of one propagation interval (ENU/RFU).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(super) struct Sums {
    t_s: f64,
    c: Matrix3<f64>,
    c_omega: Matrix3<f64>,
    c_force: Matrix3<f64>,
    force_n: Vector3<f64>,
}

impl Sums {
    pub(super) fn zero() -> Self {
        Self {
            t_s: 0.0,
            c: Matrix3::zeros(),
            c_omega: Matrix3::zeros(),
            c_force: Matrix3::zeros(),
            force_n: Vector3::zeros(),
        }
    }
}

/// What a measurement update produced, for [`GnssIns::conclude`].
pub(super) struct Outcome {
    pub kind: MeasurementKind,
    pub time_ns: i64,
    /// The innovation (first `kind.dimension()` entries).
    pub innovation: [f64; 6],
    pub update: Update,
    /// The robust weights of the components.
    pub weights: [f64; 6],
    /// The nominal NIS of the position and velocity parts.
    pub nis_parts: [f64; 2],
}

/// The GNSS/INS filter (see the module docs). It is a [`Mechanization`]: wrap it in a
/// [`crate::Navigator`] for either convention, or put it at the end of a
/// [`crate::CompensatedNavigator`] chain.
#[derive(Clone, Debug)]
pub struct GnssIns {
    pub(super) nav: Strapdown,
    pub(super) config: FilterConfig,
    pub(super) p: StateMatrix,
    pub(super) q_diag: StateVector,
    pub(super) decay: StateVector,
    pub(super) correction: SensorErrors,
    pub(super) lever_arm: Vector3<f64>,
    /// The GNSS time offset in use \[s\] (estimated when its state is on).
    pub(super) time_offset_s: f64,
    pub(super) sums: Sums,
    /// The means used by the last propagation (for intervals without a good sample).
    pub(super) last_inputs: ModelInputs,
    pub(super) covariance_time_ns: i64,
    /// The last good corrected angular rate \[rad/s\], RFU.
    pub(super) rate: Vector3<f64>,
    pub(super) history: History,
    /// Gate thresholds by measurement dimension.
    pub(super) gates: [f64; 7],
    pub(super) statistics: FilterStatistics,
    pub(super) recording: Option<SmootherLog>,
    pub(super) recovery: Recovery,
    pub(super) failure: Option<CovarianceFailure>,
    /// The adaptive scales of the GNSS position and velocity noise.
    pub(super) noise_scale: [NoiseScale; 2],
    /// Fixes later than the filter's time, and the reports of those applied.
    pub(super) held: HeldFixes,
}

impl GnssIns {
    /// A filter starting at `initial` with mechanization settings `nav_config` (which must use
    /// the free vertical channel: the filter estimates height from the measurements).
    ///
    /// A heading sigma above [`super::RecoveryConfig::max_linear_heading_sigma_rad`] makes the
    /// heading unknown: it is not linearised but aligned in motion ([`super::RecoveryConfig`]).
    pub fn new(nav_config: Config, initial: NavState, config: FilterConfig) -> Result<Self> {
        config.validate()?;
        if nav_config.vertical != VerticalChannel::Free {
            return Err(Error::InvalidParameter {
                what: "vertical channel",
                value: f64::NAN,
                reason: "the integration filter needs the free vertical channel (GNSS height aids it)",
            });
        }
        let nav = Strapdown::new(nav_config, initial)?;
        let heading_known =
            config.initial.attitude_rad[2] <= config.recovery.max_linear_heading_sigma_rad;
        let p = initial_covariance(&config, &initial, heading_known);
        let gates = gates(&config);
        let c = initial.q_b_n.to_rotation_matrix().into_inner();
        let g = nav_config
            .earth
            .gravity_magnitude(initial.lat_rad, initial.height_m);
        let f_b = c.transpose() * Vector3::new(0.0, 0.0, g);
        let update_ns = nav_config.nominal_interval_ns
            * match nav_config.algorithm {
                Algorithm::TwoSample => 2,
                Algorithm::OneSample => 1,
            };
        let span_ns = config.history_s * 1e9;
        let ceil = |x: f64| -math::floor(-x);
        let states = ceil(span_ns / update_ns.max(1) as f64) as usize + 2;
        let sigmas =
            states + ceil(span_ns / config.covariance_interval_ns.max(1) as f64) as usize + 2;
        let initial_sigmas =
            NavSigmas::from_covariance(&p.fixed_view::<9, 9>(0, 0).into_owned(), &initial.q_b_n);
        let history = History::new(initial, initial_sigmas, states, sigmas)?;
        let mut filter = Self {
            nav,
            p,
            q_diag: process_noise_diagonal(&config.imu, &config.states, config.gnss_time.psd()),
            decay: decay_rates(&config.imu, &config.states),
            correction: SensorErrors::default(),
            lever_arm: config.lever_arm_rfu_m,
            time_offset_s: config.gnss_time.offset_s,
            sums: Sums::zero(),
            last_inputs: ModelInputs {
                lat_rad: initial.lat_rad,
                height_m: initial.height_m,
                vel_enu: initial.vel_enu_mps,
                c_b_n: c,
                c_omega: Matrix3::zeros(),
                c_force: c * Matrix3::from_diagonal(&f_b),
                force_n: Vector3::new(0.0, 0.0, g),
            },
            covariance_time_ns: initial.time_ns,
            rate: Vector3::zeros(),
            history,
            gates,
            statistics: FilterStatistics::default(),
            recording: None,
            recovery: Recovery::new(heading_known),
            failure: None,
            noise_scale: [NoiseScale::new(3), NoiseScale::new(3)],
            held: HeldFixes::default(),
            config,
        };
        filter.check(CovarianceStage::Reset);
        if let Some(f) = filter.failure {
            return Err(f.into());
        }
        Ok(filter)
    }

    /// Starts recording smoother epochs (the initial one now). `expected_epochs` reserves room
    /// (about one per second of data plus one per measurement), so that recording allocates
    /// only when the estimate is exceeded. Fails, recording nothing, when that room cannot be
    /// reserved.
    pub fn enable_smoothing(&mut self, expected_epochs: usize) -> Result<()> {
        let mut log = SmootherLog::with_capacity(expected_epochs, self.config.states)?;
        let p = self.p;
        log.push(self.record(None, &p, false));
        self.recording = Some(log);
        Ok(())
    }

    /// Ends the recording: propagates to the current time, records the last epoch and returns
    /// the log for [`SmootherLog::smooth`]. `None` when smoothing was not enabled.
    pub fn take_smoother_log(&mut self) -> Option<SmootherLog> {
        self.propagate();
        let p = self.p;
        let last = self.record(None, &p, false);
        let mut log = self.recording.take()?;
        log.push(last);
        Some(log)
    }

    /// The filter settings.
    pub fn config(&self) -> &FilterConfig {
        &self.config
    }

    /// The mechanization.
    pub fn strapdown(&self) -> &Strapdown {
        &self.nav
    }

    /// The error-state covariance at the last propagation (ENU/RFU, [`super::StateBlock`] order).
    pub fn covariance(&self) -> &StateMatrix {
        &self.p
    }

    /// Replaces the error-state covariance (a warm restart from a saved one, ENU/RFU, the
    /// [`super::StateBlock`] order): refused, changing nothing, unless it passes the checks of
    /// [`super::CovarianceFailure`] (frozen states must keep unit variance and no coupling, and an unknown
    /// heading stays held).
    pub fn set_covariance(&mut self, p: &StateMatrix) -> Result<()> {
        let mut candidate = (p + p.transpose()) * 0.5;
        freeze_inactive(&mut candidate, &self.config.states);
        if !self.recovery.heading_known() {
            hold_heading(&mut candidate);
        }
        if let Some(state) = first_invalid_state(&candidate) {
            return Err(Error::CovarianceInvalid {
                time_ns: self.nav.state().time_ns,
                stage: CovarianceStage::Reset.name(),
                state,
            });
        }
        self.p = candidate;
        Ok(())
    }

    /// The time of the last covariance propagation \[ns\].
    pub fn covariance_time_ns(&self) -> i64 {
        self.covariance_time_ns
    }

    /// True once the heading is known (given with a small sigma, or aligned in motion).
    pub fn heading_known(&self) -> bool {
        self.recovery.heading_known()
    }

    /// While the heading is unknown: the velocity-change fit's residual over its expected value
    /// and its number of pairs (see [`super::RecoveryConfig`]); `None` before four pairs.
    pub fn heading_evidence(&self) -> Option<(f64, u32)> {
        if self.recovery.heading_known() {
            return None;
        }
        self.recovery
            .velocity_evidence
            .fit
            .result()
            .map(|r| (r.residual_ratio, r.pairs))
    }

    /// The adaptive scales of the GNSS position and velocity variances now, and the largest
    /// each reached (see docs/filter.md §8.11.1).
    pub fn noise_scales(&self) -> [(f64, f64); 2] {
        self.noise_scale.map(|n| (n.scale(), n.max_scale))
    }

    /// GNSS fixes rejected in a row (agreeing with each other) since the last applied one, and
    /// over how long \[s\] (see [`super::RecoveryConfig`]).
    pub fn rejected_run(&self) -> (u32, f64) {
        self.recovery.rejections.run()
    }

    /// The first failure of the covariance, if any: the filter stopped estimating then.
    pub fn failure(&self) -> Option<&CovarianceFailure> {
        self.failure.as_ref()
    }

    /// The heading's status for a smoother record (docs/filter.md §8.8).
    pub(super) fn heading_record(&self) -> HeadingStatusRecord {
        match self.recovery.heading {
            HeadingStatus::Unknown { anchor } => HeadingStatusRecord {
                unknown: true,
                anchor_ins: anchor.map(|(a, _)| a.ins),
            },
            HeadingStatus::Known => HeadingStatusRecord::default(),
        }
    }

    /// The navigation sigmas (of the last covariance propagation, at most one covariance
    /// interval old). While the heading is unknown its sigma is that of a uniform heading
    /// ([`UNKNOWN_HEADING_SIGMA_RAD`]), and the horizontal position and velocity sigmas add the
    /// length of the INS track and the speed since the last fix at rest (an unknown rotation of
    /// them).
    pub fn sigmas(&self) -> NavSigmas {
        let mut s = NavSigmas::from_covariance(
            &self.p.fixed_view::<9, 9>(0, 0).into_owned(),
            &self.nav.state().q_b_n,
        );
        self.heading_record()
            .widen(&mut s, self.nav.state(), &self.nav.config().earth);
        s
    }

    /// The solution at `time_ns`, anywhere in the history ([`FilterConfig::history_s`] back
    /// from the filter's time, which is the newest): interpolated between navigation updates
    /// with the sigmas of the covariance at that time (see [`super::StateAt`]).
    pub fn state_at(&self, time_ns: i64) -> Result<StateAt> {
        let outside = || Error::TimeOutsideHistory {
            time_ns,
            oldest_ns: self.history.oldest_ns(),
            newest_ns: self.history.newest_ns(),
        };
        let (a, b) = self.history.bracket(time_ns).ok_or_else(outside)?;
        let earth = self.nav.config().earth;
        Ok(StateAt::between(
            a,
            b,
            time_ns,
            self.history.sigmas_at(time_ns),
            &earth,
        ))
    }

    /// [`Self::state_at`] of a sensor `lever_arm_m` from the IMU, in body frame `B`'s axes.
    pub fn state_at_sensor<B: BodyFrame>(
        &self,
        time_ns: i64,
        lever_arm_m: &Vector<B>,
    ) -> Result<StateAt> {
        let earth = self.nav.config().earth;
        Ok(self.state_at(time_ns)?.at_lever_arm(lever_arm_m, &earth))
    }

    /// `R_M + h` and `(R_N + h) cos L` at the current state.
    pub(super) fn radii(&self) -> (f64, f64) {
        let s = self.nav.state();
        let eq = self
            .nav
            .config()
            .earth
            .quantities(s.lat_rad, s.height_m, &s.vel_enu_mps);
        (
            eq.r_m + s.height_m,
            (eq.r_n + s.height_m) * math::cos(s.lat_rad),
        )
    }

    /// The sensor errors the filter has estimated and corrects (RFU).
    pub fn sensor_errors(&self) -> &SensorErrors {
        &self.correction
    }

    /// The standard deviations of [`Self::sensor_errors`] (zero for frozen states).
    pub fn sensor_sigmas(&self) -> SensorErrors {
        sensor_sigmas(&self.p, &self.correction, &self.config.states)
    }

    /// The lever arm in use \[m\], RFU (estimated when the lever-arm states are on).
    pub fn lever_arm_rfu_m(&self) -> Vector3<f64> {
        self.lever_arm
    }

    /// The GNSS time offset in use \[s\]: a fix tagged `t` is applied at IMU time `t +` this
    /// (estimated when [`StateBlock::TimeOffset`] is on, docs/filter.md §8.21).
    pub fn gnss_time_offset_s(&self) -> f64 {
        self.time_offset_s
    }

    /// The standard deviation of [`Self::gnss_time_offset_s`] \[s\] (zero when not estimated).
    pub fn gnss_time_offset_sigma_s(&self) -> f64 {
        time_offset_sigma(&self.p, &self.config.states)
    }

    /// What the filter has done so far.
    pub fn statistics(&self) -> &FilterStatistics {
        &self.statistics
    }

    /// Moves the sensor correction out of the filter (docs/filter.md §8.18.3): returns the
    /// estimated biases and scale factors as a residual-error model in body frame `B`, for
    /// [`sins_model::Corrected::refine`] of the compensator that feeds this filter, and stops
    /// applying them here. The error states keep their covariance: they are the residual errors
    /// of the corrected samples, which the compensator now delivers. Moving is the only way to
    /// hand the estimate on: a compensator refined while the filter still corrects would apply
    /// it twice. With smoothing, an epoch is recorded at the move so that the output pass
    /// replays each sample with the correction it had.
    ///
    /// [`crate::CompensatedNavigator::feed_back_sensor_correction`] does both halves at once.
    pub fn take_sensor_correction<B: BodyFrame>(&mut self) -> Result<ImuModel> {
        let model = self.correction.to_imu_model::<B>()?;
        self.propagate();
        self.correction = SensorErrors::default();
        self.record_epoch();
        Ok(model)
    }

    /// `Err` once the covariance has failed (see [`Self::failure`]).
    pub(super) fn healthy(&self) -> Result<()> {
        match self.failure {
            Some(f) => Err(f.into()),
            None => Ok(()),
        }
    }

    /// Before a measurement: the covariance healthy and propagated to the filter's time.
    pub(super) fn ready(&mut self) -> Result<()> {
        self.healthy()?;
        self.propagate();
        self.healthy()
    }

    /// Checks the covariance after `stage`; the first failure is kept.
    pub(super) fn check(&mut self, stage: CovarianceStage) {
        if self.failure.is_some() {
            return;
        }
        if let Some(state) = first_invalid_state(&self.p) {
            self.failure = Some(CovarianceFailure {
                time_ns: self.nav.state().time_ns,
                stage,
                state,
            });
        }
    }

    /// Holds an unknown heading's state decoupled (see [`HELD_HEADING_VARIANCE`]).
    pub(super) fn hold_heading(&mut self) {
        if !self.recovery.heading_known() {
            hold_heading(&mut self.p);
        }
    }

    /// Feedback, statistics, smoother record and report after an update.
    pub(super) fn conclude(&mut self, o: Outcome, p_prior: &StateMatrix) -> MeasurementReport {
        let Outcome {
            kind,
            time_ns,
            innovation,
            update,
            weights,
            nis_parts,
        } = o;
        let dimension = kind.dimension();
        let gnss = matches!(
            kind,
            MeasurementKind::GnssPosition | MeasurementKind::GnssPositionVelocity
        );
        let mut accepted = update.accepted;
        if accepted && !self.feedback(&update.dx) {
            // The correction would leave the valid domain: undo the update.
            self.p = *p_prior;
            accepted = false;
        }
        self.hold_heading();
        self.check(CovarianceStage::Update);
        self.record_sigmas();
        let report = MeasurementReport {
            kind,
            time_ns,
            applied_at_ns: self.nav.state().time_ns,
            dimension,
            innovation,
            innovation_sigma: update.innovation_sigma,
            nis: update.nis,
            nis_parts,
            gate: self.gates[dimension],
            accepted,
            weights,
            noise_scale: [1.0; 2],
            deferred: false,
            held: false,
            reset: None,
        };
        self.count(&report);
        if self.recording.is_some() && (accepted || gnss) {
            let dx = if accepted {
                update.dx
            } else {
                StateVector::zeros()
            };
            let record = self.record(Some(dx), p_prior, gnss);
            if let Some(log) = &mut self.recording {
                log.push(record);
            }
        }
        report
    }

    /// Counts a report in the statistics (per group).
    pub(super) fn count(&mut self, report: &MeasurementReport) {
        let first = StatisticKind::of(report.kind);
        let groups: &[(StatisticKind, usize)] = match report.kind {
            MeasurementKind::GnssPositionVelocity => &[
                (StatisticKind::GnssPosition, 0),
                (StatisticKind::GnssVelocity, 1),
            ],
            _ => &[(first, 0)],
        };
        if report.deferred {
            self.statistics.kind_mut(first).deferred += 1;
            return;
        }
        if report.accepted {
            self.statistics.applied += 1;
        } else {
            self.statistics.rejected += 1;
        }
        let downweighted = report.downweighted();
        for &(group, part) in groups {
            let mut nis = if groups.len() == 1 && report.kind != MeasurementKind::GnssPosition {
                report.nis
            } else {
                report.nis_parts[part]
            };
            let k = self.statistics.kind_mut(group);
            if group == StatisticKind::User && k.dimension() != report.dimension {
                if k.applied + k.rejected == 0 {
                    *k = KindStatistics::new(report.dimension);
                } else {
                    nis = f64::NAN;
                }
            }
            if report.accepted {
                k.record_applied(nis);
                k.downweighted += downweighted as u64;
            } else {
                k.rejected += 1;
            }
        }
    }

    /// A smoother record of the current epoch (after any feedback), with the prior covariance
    /// `p_prior` and the applied correction `dx`.
    fn record(
        &mut self,
        dx: Option<StateVector>,
        p_prior: &StateMatrix,
        gnss: bool,
    ) -> EpochRecord {
        let phi = match &mut self.recording {
            Some(log) => log.take_transition(),
            None => StateMatrix::identity(),
        };
        EpochRecord {
            time_ns: self.nav.state().time_ns,
            nav: self.nav,
            correction: self.correction,
            lever_arm: self.lever_arm,
            time_offset_s: self.time_offset_s,
            dx: dx.unwrap_or_else(StateVector::zeros),
            p_prior: *p_prior,
            p_post: self.p,
            phi_from_previous: phi,
            gnss,
            heading: self.heading_record(),
        }
    }

    /// With smoothing, records the current epoch (no measurement in it).
    fn record_epoch(&mut self) {
        if self.recording.is_some() {
            let p = self.p;
            let record = self.record(None, &p, false);
            if let Some(log) = &mut self.recording {
                log.push(record);
            }
        }
    }

    /// A smoother record that carries no information across it (after a restart or a reset):
    /// a zero transition into the current covariance.
    pub(super) fn record_restart(&mut self, gnss: bool) {
        let heading = self.heading_record();
        if let Some(log) = &mut self.recording {
            let _ = log.take_transition();
            let p = self.p;
            log.push(EpochRecord {
                time_ns: self.nav.state().time_ns,
                nav: self.nav,
                correction: self.correction,
                lever_arm: self.lever_arm,
                time_offset_s: self.time_offset_s,
                dx: StateVector::zeros(),
                p_prior: p,
                p_post: p,
                phi_from_previous: StateMatrix::zeros(),
                gnss,
                heading,
            });
        }
    }

    /// Closed-loop feedback of an error estimate; false (nothing changed) when the corrected
    /// state would be invalid.
    fn feedback(&mut self, dx: &StateVector) -> bool {
        let dr: Vector3<f64> = dx
            .fixed_rows::<3>(StateBlock::Position.offset())
            .into_owned();
        let dv: Vector3<f64> = dx
            .fixed_rows::<3>(StateBlock::Velocity.offset())
            .into_owned();
        let phi: Vector3<f64> = dx
            .fixed_rows::<3>(StateBlock::Attitude.offset())
            .into_owned();
        let earth = self.nav.config().earth;
        let mut candidate = *self.nav.state();
        correct(&mut candidate, &dr, &dv, &phi, &earth);
        let time_offset = self.time_offset_s - dx[StateBlock::TimeOffset.offset()];
        if !(candidate.is_valid()
            && dx.iter().all(|v| v.is_finite())
            && time_offset.abs() <= MAX_TIME_OFFSET_S)
        {
            return false;
        }
        self.nav
            .correct_state(|s| correct(s, &dr, &dv, &phi, &earth));
        // A past state's position error is `δr − δv Δt` (the mapping of every delayed
        // measurement's `H`), so the history stays the trajectory the corrected state implies.
        let now = self.nav.state().time_ns;
        self.history.correct_all(|s| {
            let dt = (now - s.time_ns) as f64 * 1e-9;
            correct(s, &(dr - dv * dt), &dv, &phi, &earth)
        });
        let active = self.config.states;
        let block = |b: StateBlock| -> Vector3<f64> { dx.fixed_rows::<3>(b.offset()).into_owned() };
        let one = Vector3::repeat(1.0);
        let c = &mut self.correction;
        if active.contains(StateBlock::GyroBias) {
            c.gyro_bias_rfu_rad_s +=
                (one + c.gyro_scale_rfu).component_mul(&block(StateBlock::GyroBias));
        }
        if active.contains(StateBlock::AccelBias) {
            c.accel_bias_rfu_mps2 +=
                (one + c.accel_scale_rfu).component_mul(&block(StateBlock::AccelBias));
        }
        if active.contains(StateBlock::GyroScale) {
            c.gyro_scale_rfu +=
                (one + c.gyro_scale_rfu).component_mul(&block(StateBlock::GyroScale));
        }
        if active.contains(StateBlock::AccelScale) {
            c.accel_scale_rfu +=
                (one + c.accel_scale_rfu).component_mul(&block(StateBlock::AccelScale));
        }
        if active.contains(StateBlock::LeverArm) {
            self.lever_arm -= block(StateBlock::LeverArm);
        }
        if active.contains(StateBlock::TimeOffset) {
            self.time_offset_s = time_offset;
        }
        true
    }

    /// Propagates the covariance from its time to the navigation state's.
    pub(super) fn propagate(&mut self) {
        let now = self.nav.state().time_ns;
        let t_s = (now - self.covariance_time_ns) as f64 * 1e-9;
        if !(t_s > 0.0) || self.failure.is_some() {
            return;
        }
        let s = self.nav.state();
        let mut inputs = self.last_inputs;
        if self.sums.t_s > 0.0 {
            let k = 1.0 / self.sums.t_s;
            inputs.c_b_n = self.sums.c * k;
            inputs.c_omega = self.sums.c_omega * k;
            inputs.c_force = self.sums.c_force * k;
            inputs.force_n = self.sums.force_n * k;
        }
        inputs.lat_rad = s.lat_rad;
        inputs.height_m = s.height_m;
        inputs.vel_enu = s.vel_enu_mps;
        let f = continuous_f_enu(
            &inputs,
            &self.nav.config().earth,
            &self.config.imu,
            &self.config.states,
        );
        let (phi, qd) = discretize(&f, &self.q_diag, &self.decay, t_s);
        let p = phi * self.p * phi.transpose() + qd;
        self.p = (p + p.transpose()) * 0.5;
        self.hold_heading();
        if let Some(log) = &mut self.recording {
            log.accumulate_transition(&phi);
        }
        self.last_inputs = inputs;
        self.sums = Sums::zero();
        self.covariance_time_ns = now;
        self.statistics.covariance_epochs += 1;
        self.check(CovarianceStage::Propagation);
        self.record_sigmas();
    }

    /// Keeps the current sigmas in the history (for [`Self::state_at`]).
    pub(super) fn record_sigmas(&mut self) {
        if self.failure.is_none() {
            let sigmas = self.sigmas();
            self.history.push_sigmas(self.nav.state().time_ns, sigmas);
        }
    }
}

impl Mechanization for GnssIns {
    type Body = Rfu;
    type State = NavState;

    #[inline]
    fn push(&mut self, sample: &BodySample<Rfu>) -> NavStep {
        let s = sample.sample();
        let corrected = self.correction.apply(s);
        let before_ns = self.nav.last_sample_time_ns();
        let mut step = self.nav.push(&BodySample::new(corrected));
        self.statistics.imu_samples += 1;
        if self.failure.is_some() {
            step.flags |= NavFlags::ESTIMATE_INVALID;
        }
        if step.flags.contains(NavFlags::TIME_NOT_INCREASING) {
            return step;
        }
        if step.flags.contains(NavFlags::GAP_TOO_LONG) {
            self.restart_after_gap();
            return step;
        }
        if step.bridged_ns > 0 {
            self.add_gap_uncertainty(step.bridged_ns as f64 * 1e-9);
        }
        if !step.flags.contains(NavFlags::SAMPLE_REPLACED) {
            let covered_ns = (self.nav.last_sample_time_ns() - before_ns).min(s.interval_ns);
            let dt = covered_ns as f64 * 1e-9;
            if dt > 0.0 {
                let c = self.nav.state().q_b_n.to_rotation_matrix().into_inner();
                let (dth, dv) = (corrected.gyro, corrected.accel);
                let sums = &mut self.sums;
                sums.t_s += dt;
                sums.c += c * dt;
                for j in 0..3 {
                    for i in 0..3 {
                        sums.c_omega[(i, j)] += c[(i, j)] * dth[j];
                        sums.c_force[(i, j)] += c[(i, j)] * dv[j];
                    }
                }
                sums.force_n += c * dv;
                self.rate = dth / dt;
            }
        }
        if step.advanced {
            self.history.push(*self.nav.state());
            if self.held.len() > 0 {
                self.apply_held();
            }
        }
        let now = self.nav.state().time_ns;
        if now - self.covariance_time_ns >= self.config.covariance_interval_ns {
            self.propagate();
            let due = match &self.recording {
                Some(log) => now - log.last_time_ns() >= self.config.smoother_interval_ns,
                None => false,
            };
            if due {
                self.record_epoch();
            }
        }
        if self.failure.is_some() {
            step.flags |= NavFlags::ESTIMATE_INVALID;
        }
        step
    }

    #[inline]
    fn state(&self) -> &NavState {
        self.nav.state()
    }
}

impl From<CovarianceFailure> for Error {
    fn from(f: CovarianceFailure) -> Self {
        Error::CovarianceInvalid {
            time_ns: f.time_ns,
            stage: f.stage.name(),
            state: f.state,
        }
    }
}

/// Gate thresholds by measurement dimension (infinite without a gate).
pub(super) fn gates(config: &FilterConfig) -> [f64; 7] {
    let mut gates = [f64::INFINITY; 7];
    if let Some(k) = config.gating_sigma {
        for (m, g) in gates.iter_mut().enumerate().skip(1) {
            *g = gate_threshold(m, k);
        }
    }
    gates
}

/// Holds the heading state (φ_U, index 8) decoupled at [`HELD_HEADING_VARIANCE`].
pub(crate) fn hold_heading(p: &mut StateMatrix) {
    let u = StateBlock::Attitude.offset() + 2;
    for j in 0..STATES {
        p[(u, j)] = 0.0;
        p[(j, u)] = 0.0;
    }
    p[(u, u)] = HELD_HEADING_VARIANCE;
}

/// `P₀` from the configured sigmas at the initial attitude; frozen states get unit variance.
/// Without a known heading the heading state is held decoupled.
pub(super) fn initial_covariance(
    config: &FilterConfig,
    initial: &NavState,
    heading_known: bool,
) -> StateMatrix {
    let mut p = StateMatrix::zeros();
    let i = &config.initial;
    let mut set_diag = |block: StateBlock, sigmas: [f64; 3]| {
        for k in 0..3 {
            p[(block.offset() + k, block.offset() + k)] = sigmas[k] * sigmas[k];
        }
    };
    set_diag(StateBlock::Position, i.position_enu_m);
    set_diag(StateBlock::Velocity, i.velocity_enu_mps);
    set_diag(StateBlock::GyroBias, i.gyro_bias_rfu);
    set_diag(StateBlock::AccelBias, i.accel_bias_rfu);
    set_diag(StateBlock::GyroScale, i.gyro_scale_rfu);
    set_diag(StateBlock::AccelScale, i.accel_scale_rfu);
    set_diag(StateBlock::LeverArm, i.lever_arm_rfu_m);
    let t = StateBlock::TimeOffset.offset();
    p[(t, t)] = i.time_offset_s * i.time_offset_s;
    let mut attitude = i.attitude_rad;
    if !heading_known {
        attitude[2] = 0.0;
    }
    let att = phi_covariance_from_euler(&initial.q_b_n, &attitude);
    p.fixed_view_mut::<3, 3>(6, 6).copy_from(&att);
    if !heading_known {
        hold_heading(&mut p);
    }
    freeze_inactive(&mut p, &config.states);
    p
}

/// Gives the frozen states of `p` unit variance and no coupling.
fn freeze_inactive(p: &mut StateMatrix, active: &ActiveStates) {
    for k in 0..STATES {
        if !active.contains_state(k) {
            for j in 0..STATES {
                p[(k, j)] = 0.0;
                p[(j, k)] = 0.0;
            }
            p[(k, k)] = 1.0;
        }
    }
}
