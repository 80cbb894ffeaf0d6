//! One observation type for every update, and the trait through which a user adds a measurement
//! (docs/filter.md §8.19).
//!
//! An [`Observation`] is a linearised measurement at its own time: the innovation
//! `z = predicted − measured` (`M` components), its Jacobian `H = ∂z/∂δx` over the 25 error
//! states ([`super::StateBlock`] order, errors computed − true) and the noise variances (a diagonal
//! `R`). The zero-velocity, zero-angular-rate and non-holonomic updates are built as observations
//! and applied by the same code as a user's; GNSS fixes add the lever arm, the lock-out watch and
//! the adaptive noise scale on top of it (`gnss_update.rs`).
//!
//! A user measurement implements [`Measurement`]: given the INS state interpolated at the
//! measurement's time ([`MeasurementContext`]), it returns the observation. [`super::GnssIns::apply`]
//! gates it (chi-square with `M` degrees of freedom at the configured sigma), weights it
//! robustly when asked ([`Observation::robust`]), applies it in Joseph form, feeds back, counts
//! it in [`super::StatisticKind::User`] and records it for the smoother, exactly as a built-in
//! one. A measurement at a time `t` before the filter's time `t_f` is mapped to it through
//! `δr(t) = δr(t_f) − δv Δt` (`Δt = t_f − t`; the other errors change negligibly over the
//! history's span).
//!
//! ```
//! use nalgebra::SVector;
//! use sins_nav::filter::{Measurement, MeasurementContext, MeasurementKind, Observation, StateBlock};
//! use sins_nav::Result;
//!
//! /// An odometer: the forward speed in the IMU's axes (RFU: y), `v_F = (Ĉᵀ v̂)_y`.
//! struct Odometer { time_ns: i64, speed_mps: f64, sigma_mps: f64 }
//!
//! impl Measurement<1> for Odometer {
//!     fn time_ns(&self) -> i64 { self.time_ns }
//!     fn observe(&self, at: &MeasurementContext<'_>) -> Result<Observation<1>> {
//!         let ct = at.c_b_n().transpose();
//!         let v = at.velocity_enu_mps();
//!         let predicted = (ct * v).y;
//!         // δ(Ĉᵀ v̂) = Ĉᵀ δv − Ĉᵀ [v×] φ.
//!         let d_velocity = ct.fixed_view::<1, 3>(1, 0).into_owned();
//!         let d_attitude = -(ct * sins_model::rotation::skew(&v)).fixed_view::<1, 3>(1, 0).into_owned();
//!         Ok(Observation::new(
//!             MeasurementKind::User { id: 1, dimension: 1 },
//!             self.time_ns,
//!             SVector::<f64, 1>::new(predicted - self.speed_mps),
//!             [self.sigma_mps],
//!         )
//!         .with_block(StateBlock::Velocity, &d_velocity)
//!         .with_block(StateBlock::Attitude, &d_attitude))
//!     }
//! }
//! ```

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use sins_model::Mechanization;

use super::gnss_ins::{GnssIns, Outcome};
use super::measurement::{MeasurementKind, MeasurementReport, weighted_update};
use super::outputs::SensorErrors;
use super::robust::RobustWeighting;
use super::states::{ActiveStates, STATES, StateBlock};
use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::state::NavState;

/// The largest measurement sigma accepted by [`Observation`] in its own unit (the square must
/// stay far from overflow in the covariance products).
pub const MAX_OBSERVATION_SIGMA: f64 = 1.0e7;

/// A linearised measurement (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation<const M: usize> {
    /// What was measured (a user measurement: [`MeasurementKind::User`] with `dimension == M`).
    pub kind: MeasurementKind,
    /// Time of validity \[ns\] (the IMU's time base).
    pub time_ns: i64,
    /// `z = predicted − measured`, in the measurement's own units.
    pub innovation: SVector<f64, M>,
    /// `H = ∂z/∂δx` at the measurement's time (the [`super::StateBlock`] order).
    pub h: SMatrix<f64, M, STATES>,
    /// The noise variances of the components (the diagonal of `R`).
    pub noise_variance: SVector<f64, M>,
    /// Weight the components by the configured robust weighting
    /// ([`super::FilterConfig::robust`]) after the gate; false: full weight.
    pub robust: bool,
}

impl<const M: usize> Observation<M> {
    /// An observation with innovation `innovation`, noise sigmas `sigma` (same units), no
    /// Jacobian yet (set it with [`Self::with_block`]) and no robust weighting.
    pub fn new(
        kind: MeasurementKind,
        time_ns: i64,
        innovation: SVector<f64, M>,
        sigma: [f64; M],
    ) -> Self {
        Self {
            kind,
            time_ns,
            innovation,
            h: SMatrix::zeros(),
            // `σ |σ|`: a negative sigma stays negative and is refused when applied.
            noise_variance: SVector::from_fn(|i, _| sigma[i] * sigma[i].abs()),
            robust: false,
        }
    }

    /// The same observation with `∂z/∂(block)` set to `d` (the block's three states, in its own
    /// axes: navigation ENU for position, velocity and attitude, body RFU for the sensor errors
    /// and the lever arm).
    pub fn with_block(mut self, block: StateBlock, d: &SMatrix<f64, M, 3>) -> Self {
        self.h
            .fixed_view_mut::<M, 3>(0, block.offset())
            .copy_from(d);
        self
    }

    /// The same observation with robust weighting on or off.
    pub fn robust(mut self, on: bool) -> Self {
        self.robust = on;
        self
    }

    /// Finite values, positive variances within [`MAX_OBSERVATION_SIGMA`]², a kind of this
    /// dimension.
    pub(crate) fn validate(&self) -> Result<()> {
        const { assert!(M >= 1 && M <= 6, "an observation has 1 to 6 components") };
        if self.kind.dimension() != M {
            return Err(Error::InvalidMeasurement {
                what: "observation dimension",
                value: self.kind.dimension() as f64,
                reason: "the kind's dimension must equal the observation's",
            });
        }
        if let Some(v) = self.innovation.iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidMeasurement {
                what: "observation innovation",
                value: *v,
                reason: "must be finite",
            });
        }
        if let Some(v) = self.h.iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidMeasurement {
                what: "observation Jacobian",
                value: *v,
                reason: "must be finite",
            });
        }
        let max = MAX_OBSERVATION_SIGMA * MAX_OBSERVATION_SIGMA;
        if let Some(v) = self
            .noise_variance
            .iter()
            .find(|v| !(v.is_finite() && **v > 0.0 && **v <= max))
        {
            return Err(Error::InvalidMeasurement {
                what: "observation noise variance",
                value: *v,
                reason: "must be finite, > 0 and within the largest sigma accepted (1e7)",
            });
        }
        Ok(())
    }
}

/// What a [`Measurement`] sees at its time.
#[derive(Clone, Copy, Debug)]
pub struct MeasurementContext<'a> {
    /// The INS state interpolated at the measurement's time (ENU/RFU).
    pub state: NavState,
    /// The filter's last corrected angular rate \[rad/s\], RFU body axes.
    pub angular_rate_rfu_rad_s: Vector3<f64>,
    /// The lever arm in use (IMU to GNSS antenna) \[m\], RFU body axes.
    pub lever_arm_rfu_m: Vector3<f64>,
    /// The sensor errors the filter corrects (RFU).
    pub sensor_errors: &'a SensorErrors,
    /// The Earth model of the mechanization.
    pub earth: &'a Earth,
    /// The estimated state blocks (columns of frozen blocks are ignored).
    pub states: ActiveStates,
}

impl MeasurementContext<'_> {
    /// `C_b^n` (RFU to ENU) of [`Self::state`].
    pub fn c_b_n(&self) -> Matrix3<f64> {
        self.state.q_b_n.to_rotation_matrix().into_inner()
    }

    /// The velocity of [`Self::state`] \[m/s\], ENU.
    pub fn velocity_enu_mps(&self) -> Vector3<f64> {
        self.state.vel_enu_mps
    }
}

/// A measurement the filter can apply (see the module docs).
pub trait Measurement<const M: usize> {
    /// Time of validity \[ns\] (the IMU's time base): at or before the filter's time and within
    /// its history ([`super::FilterConfig::history_s`]).
    fn time_ns(&self) -> i64;

    /// The observation, linearised at `at`. An `Err` is passed to the caller, nothing applied.
    fn observe(&self, at: &MeasurementContext<'_>) -> Result<Observation<M>>;
}

impl GnssIns {
    /// Applies a measurement at its own time (see the module docs): `Err` for a measurement
    /// ahead of the filter, older than its history, or whose observation is invalid; a gated-out
    /// one is `Ok` with `accepted == false`.
    pub fn apply<const M: usize, T: Measurement<M> + ?Sized>(
        &mut self,
        measurement: &T,
    ) -> Result<MeasurementReport> {
        self.healthy()?;
        let now = self.nav.state().time_ns;
        let t = measurement.time_ns();
        if t > now {
            return Err(Error::MeasurementAhead {
                time_ns: t,
                filter_time_ns: now,
            });
        }
        self.ready()?;
        let earth = self.nav.config().earth;
        let Some(state) = self.history.state_at(t, &earth) else {
            return Err(Error::MeasurementTooOld {
                time_ns: t,
                oldest_ns: self.history.oldest_ns(),
            });
        };
        let context = MeasurementContext {
            state,
            angular_rate_rfu_rad_s: self.rate,
            lever_arm_rfu_m: self.lever_arm,
            sensor_errors: &self.correction,
            earth: &earth,
            states: self.config.states,
        };
        let mut observation = measurement.observe(&context)?;
        observation.time_ns = t;
        observation.validate()?;
        let dt = (now - t) as f64 * 1e-9;
        if dt != 0.0 {
            let (p, v) = (StateBlock::Position.offset(), StateBlock::Velocity.offset());
            for i in 0..M {
                for k in 0..3 {
                    observation.h[(i, v + k)] -= observation.h[(i, p + k)] * dt;
                }
            }
        }
        Ok(self.apply_observation(&observation))
    }

    /// The gated (and, when asked, robustly weighted) update of a validated observation already
    /// at the filter's time, concluded like every other update (feedback, statistics, health
    /// check, smoother record).
    pub(super) fn apply_observation<const M: usize>(
        &mut self,
        o: &Observation<M>,
    ) -> MeasurementReport {
        let p_prior = self.p;
        let mut h = o.h;
        for k in 0..STATES {
            if !self.config.states.contains_state(k) {
                h.column_mut(k).fill(0.0);
            }
        }
        let robust = if o.robust {
            self.config.robust
        } else {
            RobustWeighting::None
        };
        let wu = weighted_update(
            &mut self.p,
            &o.innovation,
            &h,
            &o.noise_variance,
            self.gates[M],
            &robust,
        );
        let mut innovation = [0.0; 6];
        innovation[..M].copy_from_slice(o.innovation.as_slice());
        self.conclude(
            Outcome {
                kind: o.kind,
                time_ns: o.time_ns,
                innovation,
                update: wu.update,
                weights: wu.weights,
                nis_parts: [f64::NAN; 2],
            },
            &p_prior,
        )
    }
}
