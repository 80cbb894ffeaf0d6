//! A compensator followed by a correction of its residual errors.
//!
//! An alignment or a GNSS/INS filter estimates what a compensator leaves: residual biases (and
//! scale factors) of the *compensated* sensors. [`Corrected`] applies such an estimate after the
//! compensator, as an [`ImuModel`] of the residual error: when the compensated output obeys
//! `y = K x + b Δt` (increments), the corrected output is `x̂ = K⁻¹ (y − b Δt)`.
//!
//! Successive estimates compose ([`Corrected::refine`]): a new estimate `y' = K₂ x + b₂` made on
//! already corrected data combines with the current `y = K₁ y' + b₁` into `K = K₁ K₂`,
//! `b = K₁ b₂ + b₁` ([`TriadModel::compose`]).
//!
//! ```
//! use nalgebra::Vector3;
//! use sins_model::{Compensator, Corrected, ImuModel, IncrementSample, TriadModel};
//! let residual = ImuModel::new(
//!     TriadModel::ideal().with_bias(Vector3::new(1e-7, 0.0, 0.0))?,
//!     TriadModel::ideal(),
//! );
//! let mut comp = Corrected::new(ImuModel::ideal(), residual);
//! let raw = IncrementSample::new(10_000_000, 10_000_000, Vector3::new(1e-9, 0.0, 0.0),
//!                                Vector3::new(0.0, 0.0, 0.098), Default::default());
//! let out = comp.compensate(&raw);
//! assert!((out.sample.gyro.x - 0.0).abs() < 1e-20); // 1e-9 rad − 1e-7 rad/s × 0.01 s
//! # Ok::<(), sins_model::Error>(())
//! ```

use crate::error::Result;
use crate::imu_model::ImuModel;
use crate::sample::{ImuSample, SampleKind};
use crate::traits::{Compensated, Compensator, SensorModel};

/// A compensator `C` followed by the inverse of a residual-error model.
#[derive(Clone, Debug, PartialEq)]
pub struct Corrected<C> {
    inner: C,
    correction: ImuModel,
}

impl<C> Corrected<C> {
    /// `inner` followed by the inverse of `correction`.
    pub fn new(inner: C, correction: ImuModel) -> Self {
        Self { inner, correction }
    }

    /// The residual-error model applied after the compensator.
    pub fn correction(&self) -> &ImuModel {
        &self.correction
    }

    /// Replaces the residual-error model.
    pub fn set_correction(&mut self, correction: ImuModel) {
        self.correction = correction;
    }

    /// Composes a further residual-error estimate, made on data already corrected by the current
    /// model, into the correction.
    pub fn refine(&mut self, further: &ImuModel) -> Result<()> {
        self.correction = ImuModel::new(
            self.correction.gyro.compose(&further.gyro)?,
            self.correction.accel.compose(&further.accel)?,
        );
        Ok(())
    }

    /// The wrapped compensator.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// The wrapped compensator, mutably.
    pub fn inner_mut(&mut self) -> &mut C {
        &mut self.inner
    }

    /// The wrapped compensator, by value.
    pub fn into_inner(self) -> C {
        self.inner
    }
}

impl<C: Compensator> Compensator for Corrected<C> {
    #[inline]
    fn compensate<K: SampleKind>(&mut self, raw: &ImuSample<K>) -> Compensated<K> {
        let out = self.inner.compensate(raw);
        Compensated {
            sample: self.correction.inverse(&out.sample),
            flags: out.flags,
        }
    }

    /// The inner compensator's block (its batch path, when it has one), then the correction
    /// sample by sample: the same as [`Self::compensate`] on each.
    #[inline]
    fn compensate_block<K: SampleKind, R: AsRef<ImuSample<K>>>(
        &mut self,
        raw: &[R],
        out: &mut [Compensated<K>],
    ) -> usize {
        let n = self.inner.compensate_block(raw, out);
        for out in &mut out[..n] {
            out.sample = self.correction.inverse(&out.sample);
        }
        n
    }
}

/// Any [`SensorModel`] used as a real-time compensator through its inverse (a known truth model
/// in simulation, for example). It flags only non-finite input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inverse<M>(pub M);

impl<M: SensorModel> Compensator for Inverse<M> {
    #[inline]
    fn compensate<K: SampleKind>(&mut self, raw: &ImuSample<K>) -> Compensated<K> {
        let mut flags = crate::CompensationFlags::empty();
        flags.set_if(crate::CompensationFlags::NON_FINITE_INPUT, !raw.is_finite());
        Compensated {
            sample: self.0.inverse(raw),
            flags,
        }
    }
}
