//! The Rauch-Tung-Striebel smoother over a recorded forward pass (docs/filter.md §8.8).
//!
//! **Epochs.** While smoothing is enabled, the forward filter records an epoch at every
//! measurement and at least every [`super::FilterConfig::smoother_interval_ns`]: the
//! mechanization's full state after the feedback (so that the inertial solution can be re-run
//! from it), the correction in force, the applied error estimate `δx̂_k`, the prior and
//! posterior covariances `P⁻_k`, `P⁺_k`, and the transition `Φ_k` from the previous epoch (the
//! product of the covariance propagations in between). About 16 KB per epoch: one hour with
//! 1 Hz GNSS is about 58 MB, whatever the IMU rate.
//!
//! **Backward pass.** After each feedback the forward error estimate is zero, so the smoothed
//! error of epoch `k`'s corrected state satisfies
//! `ê_k = A_k (ê_{k+1} + δx̂_{k+1})`, `A_k = P⁺_k Φ_{k+1}ᵀ (P⁻_{k+1})⁻¹`,
//! `P^s_k = P⁺_k + A_k (P^s_{k+1} − P⁻_{k+1}) A_kᵀ`, from `ê_N = 0`, `P^s_N = P⁺_N`
//! (`ê_{k+1} + δx̂_{k+1}` is the smoothed error of the forward *prior* at `k + 1`). The inverse
//! is a Cholesky solve of `P⁻` scaled to unit diagonal (the states span twenty orders of
//! magnitude), with a pseudo-inverse if that fails.
//!
//! **Output pass** ([`SmoothedRun::replay`]). Between epochs `k` and `k + 1` the forward
//! inertial solution is re-run from epoch `k`'s record with the same samples and correction,
//! bit for bit, and corrected by the smoothed error interpolated between `ê_k` at `t_k` and
//! `ê_{k+1} + δx̂_{k+1}` at `t_{k+1}` (position by the cubic Hermite polynomial through the
//! position and velocity errors, the other states linearly), so the smoothed trajectory has no
//! step at a measurement; its sigmas interpolate `P^s` linearly.
//!
//! **Resets.** A reset or restart is recorded with a zero transition: nothing crosses it
//! backwards, the solution before it is the forward one (drift and sigmas), and the row at its
//! own time is the reset epoch's smoothed state (docs/filter.md §8.8).

use alloc::vec::Vec;

use nalgebra::{SMatrix, Vector3};
use sins_model::frames::{BodyFrame, Rfu};
use sins_model::{BodySample, Mechanization, math};

use super::error_state::correct;
use super::health::{CovarianceStage, first_invalid_state};
use super::outputs::{
    HeadingStatusRecord, NavSigmas, SensorErrors, sensor_sigmas, time_offset_sigma,
};
use super::states::{ActiveStates, STATES, StateBlock, StateMatrix, StateVector};
use crate::error::{Error, Result};
use crate::mechanization::Strapdown;
use crate::state::NavState;

/// One recorded epoch of the forward pass.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct EpochRecord {
    pub time_ns: i64,
    pub nav: Strapdown,
    pub correction: SensorErrors,
    pub lever_arm: Vector3<f64>,
    /// The GNSS time offset in use \[s\].
    pub time_offset_s: f64,
    pub dx: StateVector,
    pub p_prior: StateMatrix,
    pub p_post: StateMatrix,
    pub phi_from_previous: StateMatrix,
    pub gnss: bool,
    /// The forward heading's status: while unknown, the rows up to the next epoch report its
    /// sigmas as the forward filter does.
    #[cfg_attr(feature = "serde", serde(default))]
    pub heading: HeadingStatusRecord,
}

/// The record of a forward pass, for [`SmootherLog::smooth`] (see the module docs).
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SmootherLog {
    records: Vec<EpochRecord>,
    /// The estimated blocks (frozen ones report no sigma).
    states: ActiveStates,
    /// `Φ` accumulated since the last record.
    transition: StateMatrix,
}

impl SmootherLog {
    /// Room for `epochs` records, reserved fallibly: a reservation the allocator refuses is an
    /// error naming its size, never an abort.
    pub(crate) fn with_capacity(epochs: usize, states: ActiveStates) -> Result<Self> {
        let mut records = Vec::new();
        records
            .try_reserve_exact(epochs)
            .map_err(|_| Error::SmootherMemory {
                epochs,
                bytes: epochs.saturating_mul(Self::EPOCH_BYTES),
            })?;
        Ok(Self {
            records,
            states,
            transition: StateMatrix::identity(),
        })
    }

    /// The memory one epoch takes \[bytes\].
    pub const EPOCH_BYTES: usize = core::mem::size_of::<EpochRecord>();

    /// Number of epochs recorded.
    pub fn len(&self) -> usize {
        self.records.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    /// Bytes held by the records (their capacity).
    pub fn memory_bytes(&self) -> usize {
        self.records.capacity() * core::mem::size_of::<EpochRecord>()
    }

    pub(crate) fn last_time_ns(&self) -> i64 {
        self.records.last().map_or(i64::MIN, |r| r.time_ns)
    }

    pub(crate) fn accumulate_transition(&mut self, phi: &StateMatrix) {
        self.transition = phi * self.transition;
    }

    pub(crate) fn take_transition(&mut self) -> StateMatrix {
        core::mem::replace(&mut self.transition, StateMatrix::identity())
    }

    /// Adds a record; one at the time of the last merges into it (two measurements at one
    /// time).
    pub(crate) fn push(&mut self, record: EpochRecord) {
        if let Some(last) = self.records.last_mut()
            && last.time_ns == record.time_ns
        {
            last.dx += record.dx;
            last.p_post = record.p_post;
            last.nav = record.nav;
            last.correction = record.correction;
            last.lever_arm = record.lever_arm;
            last.time_offset_s = record.time_offset_s;
            last.phi_from_previous = record.phi_from_previous * last.phi_from_previous;
            last.gnss |= record.gnss;
            last.heading = record.heading;
            return;
        }
        self.records.push(record);
    }

    /// The backward pass (see the module docs).
    pub fn smooth(self) -> Result<SmoothedRun> {
        let n = self.records.len();
        let Some(last) = self.records.last() else {
            return Err(Error::TooFewSamples {
                what: "smoothing",
                needed: 1,
                found: 0,
            });
        };
        let mut epochs: Vec<SmoothedEpoch> = Vec::new();
        epochs
            .try_reserve_exact(n)
            .map_err(|_| Error::SmootherMemory {
                epochs: n,
                bytes: n.saturating_mul(core::mem::size_of::<SmoothedEpoch>()),
            })?;
        let mut e = StateVector::zeros();
        let mut ps = last.p_post;
        let states = self.states;
        epochs.push(SmoothedEpoch::new(last, e, e + last.dx, &ps, &states));
        for k in (0..n - 1).rev() {
            let (cur, next) = (&self.records[k], &self.records[k + 1]);
            let a = smoother_gain(&cur.p_post, &next.phi_from_previous, &next.p_prior);
            e = a * (e + next.dx);
            let p = cur.p_post + a * (ps - next.p_prior) * a.transpose();
            ps = (p + p.transpose()) * 0.5;
            if let Some(state) = first_invalid_state(&ps) {
                return Err(Error::CovarianceInvalid {
                    time_ns: cur.time_ns,
                    stage: CovarianceStage::Smoothing.name(),
                    state,
                });
            }
            if !e.iter().all(|v| v.is_finite()) {
                return Err(Error::CovarianceInvalid {
                    time_ns: cur.time_ns,
                    stage: CovarianceStage::Smoothing.name(),
                    state: e.iter().position(|v| !v.is_finite()).unwrap_or(0),
                });
            }
            epochs.push(SmoothedEpoch::new(cur, e, e + cur.dx, &ps, &states));
        }
        epochs.reverse();
        let snapshots = self
            .records
            .into_iter()
            .map(|r| Snapshot {
                nav: r.nav,
                correction: r.correction,
            })
            .collect();
        Ok(SmoothedRun { epochs, snapshots })
    }
}

/// `A = P⁺ Φᵀ (P⁻)⁻¹`, through the unit-diagonal scaling of `P⁻`.
fn smoother_gain(p_post: &StateMatrix, phi: &StateMatrix, p_prior: &StateMatrix) -> StateMatrix {
    let mut d_inv = StateVector::zeros();
    for i in 0..STATES {
        let v = p_prior[(i, i)];
        d_inv[i] = if v > 0.0 { 1.0 / math::sqrt(v) } else { 0.0 };
    }
    let n = StateMatrix::from_fn(|i, j| p_prior[(i, j)] * d_inv[i] * d_inv[j]);
    // B = D⁻¹ Φ P⁺.
    let mut b = phi * p_post;
    for i in 0..STATES {
        b.row_mut(i).scale_mut(d_inv[i]);
    }
    let x = match n.cholesky() {
        Some(ch) => ch.solve(&b),
        None => {
            let eig = n.symmetric_eigen();
            let max = eig.eigenvalues.amax();
            let inv = eig
                .eigenvalues
                .map(|l| if l > max * 1e-13 { 1.0 / l } else { 0.0 });
            eig.eigenvectors * StateMatrix::from_diagonal(&inv) * eig.eigenvectors.transpose() * b
        }
    };
    // Aᵀ = D⁻¹ X.
    let mut at = x;
    for i in 0..STATES {
        at.row_mut(i).scale_mut(d_inv[i]);
    }
    at.transpose()
}

/// The smoothed solution at one epoch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothedEpoch {
    /// Time \[ns\].
    pub time_ns: i64,
    /// The smoothed navigation state.
    pub state: NavState,
    /// Its sigmas.
    pub sigmas: NavSigmas,
    /// The smoothed sensor errors (RFU).
    pub sensor: SensorErrors,
    /// Their sigmas.
    pub sensor_sigma: SensorErrors,
    /// The smoothed GNSS time offset \[s\] (the offset in use when it is not estimated).
    pub gnss_time_offset_s: f64,
    /// Its sigma \[s\] (zero when not estimated).
    pub gnss_time_offset_sigma_s: f64,
    /// True at a GNSS epoch (applied or rejected).
    pub gnss: bool,
    /// The smoothed error of the forward state after the epoch's feedback.
    error_post: StateVector,
    /// The smoothed error of the forward state before it.
    error_prior: StateVector,
    /// The smoothed covariance's navigation block and diagonal.
    nav_covariance: SMatrix<f64, 9, 9>,
    /// True when no information crosses into this epoch from the one before (a restart or a
    /// reset of the state: a zero transition).
    restart: bool,
    /// The forward heading's status then (see [`EpochRecord::heading`]).
    heading: HeadingStatusRecord,
}

impl SmoothedEpoch {
    fn new(
        r: &EpochRecord,
        error_post: StateVector,
        error_prior: StateVector,
        ps: &StateMatrix,
        states: &ActiveStates,
    ) -> Self {
        let mut state = *r.nav.state();
        let (dr, dv, phi) = nav_errors(&error_post);
        correct(&mut state, &dr, &dv, &phi, &r.nav.config().earth);
        let nav_covariance = ps.fixed_view::<9, 9>(0, 0).into_owned();
        let one = Vector3::repeat(1.0);
        let block =
            |b: StateBlock| -> Vector3<f64> { error_post.fixed_rows::<3>(b.offset()).into_owned() };
        let c = &r.correction;
        let sensor = SensorErrors {
            gyro_bias_rfu_rad_s: c.gyro_bias_rfu_rad_s
                + (one + c.gyro_scale_rfu).component_mul(&block(StateBlock::GyroBias)),
            accel_bias_rfu_mps2: c.accel_bias_rfu_mps2
                + (one + c.accel_scale_rfu).component_mul(&block(StateBlock::AccelBias)),
            gyro_scale_rfu: c.gyro_scale_rfu
                + (one + c.gyro_scale_rfu).component_mul(&block(StateBlock::GyroScale)),
            accel_scale_rfu: c.accel_scale_rfu
                + (one + c.accel_scale_rfu).component_mul(&block(StateBlock::AccelScale)),
        };
        let mut sigmas = NavSigmas::from_covariance(&nav_covariance, &state.q_b_n);
        r.heading.widen(&mut sigmas, &state, &r.nav.config().earth);
        Self {
            time_ns: r.time_ns,
            state,
            sigmas,
            sensor,
            sensor_sigma: sensor_sigmas(ps, c, states),
            gnss_time_offset_s: r.time_offset_s - error_post[StateBlock::TimeOffset.offset()],
            gnss_time_offset_sigma_s: time_offset_sigma(ps, states),
            gnss: r.gnss,
            error_post,
            error_prior,
            nav_covariance,
            restart: r.phi_from_previous.iter().all(|v| *v == 0.0),
            heading: r.heading,
        }
    }
}

fn nav_errors(e: &StateVector) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    (
        e.fixed_rows::<3>(0).into_owned(),
        e.fixed_rows::<3>(3).into_owned(),
        e.fixed_rows::<3>(6).into_owned(),
    )
}

#[derive(Clone, Debug)]
struct Snapshot {
    nav: Strapdown,
    correction: SensorErrors,
}

/// One smoothed output row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothedRow {
    /// The smoothed state (at a navigation update).
    pub state: NavState,
    /// Its sigmas.
    pub sigmas: NavSigmas,
}

/// The smoothed solution: the epochs, and the output pass over the samples.
#[derive(Clone, Debug)]
pub struct SmoothedRun {
    epochs: Vec<SmoothedEpoch>,
    snapshots: Vec<Snapshot>,
}

impl SmoothedRun {
    /// The smoothed epochs, in time order.
    pub fn epochs(&self) -> &[SmoothedEpoch] {
        &self.epochs
    }

    /// The output pass (see the module docs): feeds the same samples as the forward pass, in
    /// the body frame `B` they were given in (converted to the mechanization's), and calls
    /// `sink` with the smoothed state at every navigation update. Returns the number of rows.
    /// Samples the forward pass had not reached when the log was taken are ignored.
    pub fn replay<B: BodyFrame>(
        &self,
        samples: impl IntoIterator<Item = BodySample<B>>,
        mut sink: impl FnMut(&SmoothedRow),
    ) -> Result<usize> {
        let n = self.snapshots.len();
        let mut k = 0;
        let mut nav = self.snapshots[0].nav;
        let mut correction = self.snapshots[0].correction;
        let mut rows = 0;
        for sample in samples {
            if k + 1 >= n {
                break;
            }
            let s = *sample.to_frame::<Rfu>().sample();
            if s.time_ns <= nav.last_sample_time_ns() {
                continue;
            }
            let step = nav.push(&BodySample::new(correction.apply(&s)));
            if step.advanced {
                let row = self.interpolate(k, nav.state());
                sink(&row);
                rows += 1;
            }
            let next = &self.snapshots[k + 1].nav;
            if nav.last_sample_time_ns() >= next.last_sample_time_ns() {
                if nav.last_sample_time_ns() != next.last_sample_time_ns()
                    || nav.state().time_ns != next.state().time_ns
                {
                    return Err(Error::Smoother {
                        reason: "the samples are not those of the forward pass",
                    });
                }
                k += 1;
                nav = self.snapshots[k].nav;
                correction = self.snapshots[k].correction;
            }
        }
        Ok(rows)
    }

    /// The forward state `forward` (between epochs `k` and `k + 1`) corrected by the
    /// interpolated smoothed error. At the time of a reset (epoch `k + 1` a restart), the row
    /// is the reset's smoothed state: the forward state there is still the one before the
    /// reset, and neither its error nor its covariance is epoch `k + 1`'s.
    fn interpolate(&self, k: usize, forward: &NavState) -> SmoothedRow {
        let (a, b) = (&self.epochs[k], &self.epochs[k + 1]);
        if b.restart && forward.time_ns == b.time_ns {
            return SmoothedRow {
                state: b.state,
                sigmas: b.sigmas,
            };
        }
        let tau = (b.time_ns - a.time_ns) as f64 * 1e-9;
        let s = if b.time_ns > a.time_ns {
            (forward.time_ns - a.time_ns) as f64 / (b.time_ns - a.time_ns) as f64
        } else {
            1.0
        };
        let (ea, eb) = (&a.error_post, &b.error_prior);
        let e = ea * (1.0 - s) + eb * s;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let pos = |x: &StateVector| -> Vector3<f64> { x.fixed_rows::<3>(0).into_owned() };
        let vel = |x: &StateVector| -> Vector3<f64> { x.fixed_rows::<3>(3).into_owned() };
        let dr = pos(ea) * h00 + vel(ea) * (h10 * tau) + pos(eb) * h01 + vel(eb) * (h11 * tau);
        let (_, dv, phi) = nav_errors(&e);
        let mut state = *forward;
        let earth = self.snapshots[k].nav.config().earth;
        correct(&mut state, &dr, &dv, &phi, &earth);
        let cov = a.nav_covariance * (1.0 - s) + b.nav_covariance * s;
        let mut sigmas = NavSigmas::from_covariance(&cov, &state.q_b_n);
        a.heading.widen(&mut sigmas, &state, &earth);
        SmoothedRow { state, sigmas }
    }
}
