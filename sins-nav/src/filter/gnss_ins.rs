//! The streaming GNSS/INS filter: a strapdown mechanization with an error-state Kalman filter
//! in closed loop (docs/filter.md §8).
//!
//! Per IMU sample ([`Mechanization::push`]): the current sensor-error estimate corrects the
//! sample, the mechanization integrates it, and four running sums (`Σ C Δt`, `Σ C diag(Δθ)`,
//! `Σ C diag(Δv)`, `Σ C Δv`) collect what the transition matrix needs; every
//! [`FilterConfig::covariance_interval_ns`] the covariance is propagated with `F` at the means
//! of those sums. Nothing is allocated and nothing can fail per sample.
//!
//! Per measurement ([`GnssIns::push_gnss`], [`GnssIns::push_zero_velocity`],
//! [`GnssIns::push_non_holonomic`]): the covariance is propagated to the filter's time, the
//! measurement is predicted at its own time from the recent states ([`super::history`]), gated,
//! applied in Joseph form, and fed back: position, velocity and attitude corrected, sensor
//! errors composed into the correction, lever arm corrected, the error state reset to zero.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use sins_model::frames::{BodyFrame, Rfu};
use sins_model::rotation::skew;
use sins_model::{
    BodySample, ImuModel, IncrementSample, LocalLevel, Mechanization, NavFlags, NavStep,
    TriadModel, math,
};

use super::chi_square::gate_threshold;
use super::config::{FilterConfig, rfu_sigmas_to_body};
use super::errors::{correct, euler_sigmas, phi_covariance_from_euler};
use super::history::History;
use super::measurement::{GnssEpoch, MeasurementKind, MeasurementReport, kalman_update};
use super::model::{ModelInputs, continuous_f_enu, discretize, process_noise_diagonal};
use super::smoother::{EpochRecord, SmootherLog};
use super::states::{ActiveStates, STATES, StateBlock, StateMatrix, StateVector};
use crate::config::{Config, VerticalChannel};
use crate::error::{Error, Result};
use crate::mechanization::Strapdown;
use crate::state::{MAX_LATITUDE_RAD, NavState};

/// Four body-axis vectors of sensor errors (RFU): biases and scale-factor errors of both
/// triads. Used for the filter's estimates (the correction it applies) and for their sigmas.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorErrors {
    /// Gyro bias \[rad/s\].
    pub gyro_bias: Vector3<f64>,
    /// Accelerometer bias \[m/s²\].
    pub accel_bias: Vector3<f64>,
    /// Gyro scale-factor error \[1\].
    pub gyro_scale: Vector3<f64>,
    /// Accelerometer scale-factor error \[1\].
    pub accel_scale: Vector3<f64>,
}

impl SensorErrors {
    /// Corrects a compensated sample: `Δθ' = (Δθ − b_g Δt) ⊘ (1 + s_g)`, the same for `Δv`.
    #[inline]
    pub fn apply(&self, s: &IncrementSample) -> IncrementSample {
        let dt = s.interval_s().max(0.0);
        let one = Vector3::repeat(1.0);
        s.with_values(
            (s.gyro - self.gyro_bias * dt).component_div(&(one + self.gyro_scale)),
            (s.accel - self.accel_bias * dt).component_div(&(one + self.accel_scale)),
        )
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
            triad(&self.gyro_bias, &self.gyro_scale)?,
            triad(&self.accel_bias, &self.accel_scale)?,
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
            signed(&self.gyro_bias),
            signed(&self.accel_bias),
            unsigned(&self.gyro_scale),
            unsigned(&self.accel_scale),
        ]
    }
}

/// One-sigma uncertainties of the navigation solution.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NavSigmas {
    /// Position \[m\], ENU.
    pub position_enu_m: Vector3<f64>,
    /// Velocity \[m/s\], ENU.
    pub velocity_enu_mps: Vector3<f64>,
    /// Roll, pitch, heading \[rad\].
    pub attitude_rad: [f64; 3],
}

impl NavSigmas {
    /// From a covariance's navigation block at attitude `q_b_n`.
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

/// Counts of what the filter did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FilterStatistics {
    /// IMU samples pushed.
    pub imu_samples: u64,
    /// Covariance propagations.
    pub covariance_epochs: u64,
    /// Measurements applied.
    pub applied: u64,
    /// Measurements rejected by the gate (or with a non-positive-definite innovation
    /// covariance).
    pub rejected: u64,
    /// Restarts after gaps too long to bridge (the navigation error was reinitialised).
    pub restarts: u64,
}

/// Running sums over the samples of one propagation interval (ENU/RFU).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sums {
    t_s: f64,
    c: Matrix3<f64>,
    c_omega: Matrix3<f64>,
    c_force: Matrix3<f64>,
    force_n: Vector3<f64>,
}

impl Sums {
    fn zero() -> Self {
        Self {
            t_s: 0.0,
            c: Matrix3::zeros(),
            c_omega: Matrix3::zeros(),
            c_force: Matrix3::zeros(),
            force_n: Vector3::zeros(),
        }
    }
}

/// The GNSS/INS filter (see the module docs). It is a [`Mechanization`]: wrap it in a
/// [`crate::Navigator`] for either convention, or put it at the end of a
/// [`crate::CompensatedNavigator`] chain.
#[derive(Clone, Debug)]
pub struct GnssIns {
    nav: Strapdown,
    config: FilterConfig,
    p: StateMatrix,
    q_diag: StateVector,
    correction: SensorErrors,
    lever_arm: Vector3<f64>,
    sums: Sums,
    /// The means used by the last propagation (for intervals without a good sample).
    last_inputs: ModelInputs,
    covariance_time_ns: i64,
    /// The last good corrected angular rate \[rad/s\], RFU.
    rate: Vector3<f64>,
    history: History,
    /// Gate thresholds by measurement dimension.
    gates: [f64; 7],
    statistics: FilterStatistics,
    recording: Option<SmootherLog>,
}

impl GnssIns {
    /// A filter starting at `initial` with mechanization settings `nav_config` (which must use
    /// the free vertical channel: the filter estimates height from the measurements).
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
        let p = initial_covariance(&config, &initial);
        let mut gates = [f64::INFINITY; 7];
        if let Some(k) = config.gating_sigma {
            for (m, g) in gates.iter_mut().enumerate().skip(1) {
                *g = gate_threshold(m, k);
            }
        }
        let c = initial.q_b_n.to_rotation_matrix().into_inner();
        let g = nav_config
            .earth
            .gravity_magnitude(initial.lat_rad, initial.height_m);
        let f_b = c.transpose() * Vector3::new(0.0, 0.0, g);
        Ok(Self {
            nav,
            p,
            q_diag: process_noise_diagonal(&config.imu, &config.states),
            correction: SensorErrors::default(),
            lever_arm: config.lever_arm_rfu_m,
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
            history: History::new(initial),
            gates,
            statistics: FilterStatistics::default(),
            recording: None,
            config,
        })
    }

    /// Starts recording smoother epochs (the initial one now). `expected_epochs` reserves room
    /// (about one per second of data plus one per measurement), so that recording allocates
    /// only when the estimate is exceeded.
    pub fn enable_smoothing(&mut self, expected_epochs: usize) {
        let mut log = SmootherLog::with_capacity(expected_epochs, self.config.states);
        let p = self.p;
        log.push(self.record(None, &p, false));
        self.recording = Some(log);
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

    /// The error-state covariance at the last propagation (ENU/RFU, [`super::states`] order).
    pub fn covariance(&self) -> &StateMatrix {
        &self.p
    }

    /// The time of the last covariance propagation \[ns\].
    pub fn covariance_time_ns(&self) -> i64 {
        self.covariance_time_ns
    }

    /// The navigation sigmas (of the last covariance propagation, at most one covariance
    /// interval old).
    pub fn sigmas(&self) -> NavSigmas {
        NavSigmas::from_covariance(
            &self.p.fixed_view::<9, 9>(0, 0).into_owned(),
            &self.nav.state().q_b_n,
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

    /// What the filter has done so far.
    pub fn statistics(&self) -> &FilterStatistics {
        &self.statistics
    }

    /// The correction composed into a compensator's output by [`sins_model::Corrected`]: the
    /// estimated biases and scale factors as a residual-error model in body frame `B`.
    pub fn sensor_correction<B: BodyFrame>(&self) -> Result<ImuModel> {
        self.correction.to_imu_model::<B>()
    }

    /// Applies a GNSS epoch at its own time (see the module docs). The filter's time must have
    /// reached the epoch (push the IMU samples up to it first), and the epoch must be within the
    /// recent states ([`super::history::HISTORY_LEN`] updates). Invalid values are errors; a
    /// gated-out epoch is `Ok` with `accepted == false`.
    pub fn push_gnss(&mut self, epoch: &GnssEpoch) -> Result<MeasurementReport> {
        validate_epoch(epoch)?;
        let now = self.nav.state().time_ns;
        if epoch.time_ns > now {
            return Err(Error::MeasurementAhead {
                time_ns: epoch.time_ns,
                filter_time_ns: now,
            });
        }
        self.propagate();
        let reference = *self.nav.state();
        let eq = self.nav.config().earth.quantities(
            reference.lat_rad,
            reference.height_m,
            &reference.vel_enu_mps,
        );
        let rm = eq.r_m + reference.height_m;
        let rn_cos = (eq.r_n + reference.height_m) * math::cos(reference.lat_rad);
        let Some(at) = self.history.at(epoch.time_ns, &reference, rm, rn_cos) else {
            return Err(Error::MeasurementTooOld {
                time_ns: epoch.time_ns,
                oldest_ns: self.history.oldest_ns(),
            });
        };
        let dt = (now - epoch.time_ns) as f64 * 1e-9;
        let c = at.q_b_n.to_rotation_matrix().into_inner();
        let l = self.lever_arm;
        let cl = c * l;
        let measured = Vector3::new(
            (epoch.lon_rad - reference.lon_rad) * rn_cos,
            (epoch.lat_rad - reference.lat_rad) * rm,
            epoch.height_m - reference.height_m,
        );
        let z_pos = at.position_m + cl - measured;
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
        let r_pos = SVector::<f64, 3>::new(se * se, sn * sn, sd * sd);
        let p_prior = self.p;
        let (kind, dimension, z, update) = match epoch.velocity {
            None => {
                let u = kalman_update(&mut self.p, &z_pos, &h_pos, &r_pos, self.gates[3]);
                let mut z = [0.0; 6];
                z[..3].copy_from_slice(z_pos.as_slice());
                (MeasurementKind::GnssPosition, 3, z, u)
            }
            Some(vel) => {
                let w = self.rate;
                let w_in = eq.w_in();
                let v_ant = at.velocity + c * w.cross(&l) - w_in.cross(&cl);
                let measured_v = Vector3::new(vel.ned_mps[1], vel.ned_mps[0], -vel.ned_mps[2]);
                let z_vel = v_ant - measured_v;
                let mut h = SMatrix::<f64, 6, STATES>::zeros();
                h.fixed_view_mut::<3, STATES>(0, 0).copy_from(&h_pos);
                let mut hv = SMatrix::<f64, 3, STATES>::zeros();
                hv.fixed_view_mut::<3, 3>(0, StateBlock::Velocity.offset())
                    .copy_from(&Matrix3::identity());
                hv.fixed_view_mut::<3, 3>(0, StateBlock::Attitude.offset())
                    .copy_from(&(skew(&(c * w.cross(&l))) - skew(&w_in) * skew(&cl)));
                let c_lx = c * skew(&l);
                if active.contains(StateBlock::GyroBias) {
                    hv.fixed_view_mut::<3, 3>(0, StateBlock::GyroBias.offset())
                        .copy_from(&(-c_lx));
                }
                if active.contains(StateBlock::GyroScale) {
                    hv.fixed_view_mut::<3, 3>(0, StateBlock::GyroScale.offset())
                        .copy_from(&(-c_lx * Matrix3::from_diagonal(&w)));
                }
                if active.contains(StateBlock::LeverArm) {
                    hv.fixed_view_mut::<3, 3>(0, StateBlock::LeverArm.offset())
                        .copy_from(&(c * skew(&w) - skew(&w_in) * c));
                }
                h.fixed_view_mut::<3, STATES>(3, 0).copy_from(&hv);
                let [svn, sve, svd] = vel.sigma_ned_mps;
                let r = SVector::<f64, 6>::from_column_slice(&[
                    r_pos[0],
                    r_pos[1],
                    r_pos[2],
                    sve * sve,
                    svn * svn,
                    svd * svd,
                ]);
                let mut zz = SVector::<f64, 6>::zeros();
                zz.fixed_rows_mut::<3>(0).copy_from(&z_pos);
                zz.fixed_rows_mut::<3>(3).copy_from(&z_vel);
                let u = kalman_update(&mut self.p, &zz, &h, &r, self.gates[6]);
                let mut z = [0.0; 6];
                z.copy_from_slice(zz.as_slice());
                (MeasurementKind::GnssPositionVelocity, 6, z, u)
            }
        };
        Ok(self.conclude(kind, epoch.time_ns, dimension, z, update, &p_prior, true))
    }

    /// Applies a zero-velocity update at the filter's time: the vehicle is known to be at rest,
    /// with velocity noise `sigma_mps` (per axis).
    pub fn push_zero_velocity(&mut self, sigma_mps: f64) -> Result<MeasurementReport> {
        check_sigma("zero-velocity sigma", sigma_mps)?;
        self.propagate();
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
            &p_prior,
            false,
        ))
    }

    /// Applies the non-holonomic constraint of a land vehicle at the filter's time: no velocity
    /// along the body's right and up axes, with noises `sigma_lateral_mps` and
    /// `sigma_vertical_mps` (the IMU's axes are taken as the vehicle's).
    pub fn push_non_holonomic(
        &mut self,
        sigma_lateral_mps: f64,
        sigma_vertical_mps: f64,
    ) -> Result<MeasurementReport> {
        check_sigma("lateral velocity sigma", sigma_lateral_mps)?;
        check_sigma("vertical velocity sigma", sigma_vertical_mps)?;
        self.propagate();
        let s = *self.nav.state();
        let ct = s.q_b_n.to_rotation_matrix().into_inner().transpose();
        let vb = ct * s.vel_enu_mps;
        let hv = ct;
        let hphi = -(ct * skew(&s.vel_enu_mps));
        let mut h = SMatrix::<f64, 2, STATES>::zeros();
        for (row, axis) in [(0, 0), (1, 2)] {
            for j in 0..3 {
                h[(row, StateBlock::Velocity.offset() + j)] = hv[(axis, j)];
                h[(row, StateBlock::Attitude.offset() + j)] = hphi[(axis, j)];
            }
        }
        let z = SVector::<f64, 2>::new(vb.x, vb.z);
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
            &p_prior,
            false,
        ))
    }

    /// Feedback, statistics, smoother record and report after an update.
    #[allow(clippy::too_many_arguments)]
    fn conclude(
        &mut self,
        kind: MeasurementKind,
        time_ns: i64,
        dimension: usize,
        innovation: [f64; 6],
        update: super::measurement::Update,
        p_prior: &StateMatrix,
        gnss: bool,
    ) -> MeasurementReport {
        let mut accepted = update.accepted;
        if accepted && !self.feedback(&update.dx) {
            // The correction would leave the valid domain: undo the update.
            self.p = *p_prior;
            accepted = false;
        }
        if accepted {
            self.statistics.applied += 1;
        } else {
            self.statistics.rejected += 1;
        }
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
        MeasurementReport {
            kind,
            time_ns,
            applied_at_ns: self.nav.state().time_ns,
            dimension,
            innovation,
            innovation_sigma: update.innovation_sigma,
            nis: update.nis,
            gate: self.gates[dimension],
            accepted,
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
            dx: dx.unwrap_or_else(StateVector::zeros),
            p_prior: *p_prior,
            p_post: self.p,
            phi_from_previous: phi,
            gnss,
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
        if !(candidate.is_valid() && dx.iter().all(|v| v.is_finite())) {
            return false;
        }
        self.nav
            .correct_state(|s| correct(s, &dr, &dv, &phi, &earth));
        self.history
            .correct_all(|s| correct(s, &dr, &dv, &phi, &earth));
        let active = self.config.states;
        let block = |b: StateBlock| -> Vector3<f64> { dx.fixed_rows::<3>(b.offset()).into_owned() };
        let one = Vector3::repeat(1.0);
        let c = &mut self.correction;
        if active.contains(StateBlock::GyroBias) {
            c.gyro_bias += (one + c.gyro_scale).component_mul(&block(StateBlock::GyroBias));
        }
        if active.contains(StateBlock::AccelBias) {
            c.accel_bias += (one + c.accel_scale).component_mul(&block(StateBlock::AccelBias));
        }
        if active.contains(StateBlock::GyroScale) {
            c.gyro_scale += (one + c.gyro_scale).component_mul(&block(StateBlock::GyroScale));
        }
        if active.contains(StateBlock::AccelScale) {
            c.accel_scale += (one + c.accel_scale).component_mul(&block(StateBlock::AccelScale));
        }
        if active.contains(StateBlock::LeverArm) {
            self.lever_arm -= block(StateBlock::LeverArm);
        }
        true
    }

    /// Propagates the covariance from its time to the navigation state's.
    fn propagate(&mut self) {
        let now = self.nav.state().time_ns;
        let t_s = (now - self.covariance_time_ns) as f64 * 1e-9;
        if !(t_s > 0.0) {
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
        let (phi, qd) = discretize(&f, &self.q_diag, t_s);
        let p = phi * self.p * phi.transpose() + qd;
        self.p = (p + p.transpose()) * 0.5;
        if let Some(log) = &mut self.recording {
            log.accumulate_transition(&phi);
        }
        self.last_inputs = inputs;
        self.sums = Sums::zero();
        self.covariance_time_ns = now;
        self.statistics.covariance_epochs += 1;
    }

    /// After a gap too long to bridge: the navigation error is unknown. Position, velocity and
    /// attitude variances restart at the initial sigmas, plus the distance the vehicle could have
    /// covered at its last speed; the sensor-error estimates are kept.
    fn restart_after_gap(&mut self) {
        let s = *self.nav.state();
        let gap_s = (s.time_ns - self.covariance_time_ns) as f64 * 1e-9;
        let speed = s.vel_enu_mps.norm();
        let fresh = initial_covariance(&self.config, &s);
        for i in 0..9 {
            for j in 0..STATES {
                self.p[(i, j)] = 0.0;
                self.p[(j, i)] = 0.0;
            }
        }
        self.p
            .fixed_view_mut::<9, 9>(0, 0)
            .copy_from(&fresh.fixed_view::<9, 9>(0, 0));
        for i in 0..2 {
            self.p[(i, i)] += (speed * gap_s) * (speed * gap_s);
        }
        self.covariance_time_ns = s.time_ns;
        self.sums = Sums::zero();
        self.history.restart(s);
        self.statistics.restarts += 1;
        if let Some(log) = &mut self.recording {
            // The smoother must not carry information across the restart: an identity
            // transition into the fresh covariance.
            let _ = log.take_transition();
            let p = self.p;
            let record = EpochRecord {
                time_ns: s.time_ns,
                nav: self.nav,
                correction: self.correction,
                lever_arm: self.lever_arm,
                dx: StateVector::zeros(),
                p_prior: p,
                p_post: p,
                phi_from_previous: StateMatrix::zeros(),
                gnss: false,
            };
            log.push(record);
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
        let step = self.nav.push(&BodySample::new(corrected));
        self.statistics.imu_samples += 1;
        if step.flags.contains(NavFlags::TIME_NOT_INCREASING) {
            return step;
        }
        if step.flags.contains(NavFlags::GAP_TOO_LONG) {
            self.restart_after_gap();
            return step;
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
        }
        let now = self.nav.state().time_ns;
        if now - self.covariance_time_ns >= self.config.covariance_interval_ns {
            self.propagate();
            let due = match &self.recording {
                Some(log) => now - log.last_time_ns() >= self.config.smoother_interval_ns,
                None => false,
            };
            if due {
                let p = self.p;
                let record = self.record(None, &p, false);
                if let Some(log) = &mut self.recording {
                    log.push(record);
                }
            }
        }
        step
    }

    #[inline]
    fn state(&self) -> &NavState {
        self.nav.state()
    }
}

/// `P₀` from the configured sigmas at the initial attitude; frozen states get unit variance.
fn initial_covariance(config: &FilterConfig, initial: &NavState) -> StateMatrix {
    let mut p = StateMatrix::zeros();
    let i = &config.initial;
    let ned_to_enu = |s: &[f64; 3]| [s[1], s[0], s[2]];
    let mut set_diag = |block: StateBlock, sigmas: [f64; 3]| {
        for k in 0..3 {
            p[(block.offset() + k, block.offset() + k)] = sigmas[k] * sigmas[k];
        }
    };
    set_diag(StateBlock::Position, ned_to_enu(&i.position_ned_m));
    set_diag(StateBlock::Velocity, ned_to_enu(&i.velocity_ned_mps));
    set_diag(StateBlock::GyroBias, i.gyro_bias_rfu);
    set_diag(StateBlock::AccelBias, i.accel_bias_rfu);
    set_diag(StateBlock::GyroScale, i.gyro_scale_rfu);
    set_diag(StateBlock::AccelScale, i.accel_scale_rfu);
    set_diag(StateBlock::LeverArm, i.lever_arm_rfu_m);
    let att = phi_covariance_from_euler(&initial.q_b_n, &i.attitude_rad);
    p.fixed_view_mut::<3, 3>(6, 6).copy_from(&att);
    for k in 0..STATES {
        if !config.states.contains_state(k) {
            for j in 0..STATES {
                p[(k, j)] = 0.0;
                p[(j, k)] = 0.0;
            }
            p[(k, k)] = 1.0;
        }
    }
    p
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
        gyro_bias: sd(StateBlock::GyroBias, &correction.gyro_scale),
        accel_bias: sd(StateBlock::AccelBias, &correction.accel_scale),
        gyro_scale: sd(StateBlock::GyroScale, &correction.gyro_scale),
        accel_scale: sd(StateBlock::AccelScale, &correction.accel_scale),
    }
}

fn check_sigma(what: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidMeasurement {
            what,
            value,
            reason: "must be finite and > 0",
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
    for (what, s) in [
        ("GNSS sigma north", e.sigma_ned_m[0]),
        ("GNSS sigma east", e.sigma_ned_m[1]),
        ("GNSS sigma down", e.sigma_ned_m[2]),
    ] {
        check_sigma(what, s)?;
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
            check_sigma(what, s)?;
        }
    }
    Ok(())
}
