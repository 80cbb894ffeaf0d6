//! The navigator at the API boundary, typed by its local-level convention.
//!
//! `Navigator<NedFrd>` takes increments in FRD body axes and reports NED velocity and `C_FRD^NED`;
//! `Navigator<EnuRfu>` the same in ENU/RFU. Inside, one ENU/RFU mechanization runs; the
//! conversion is the exact permutation `P` (SPEC §4.1), so the same data in either convention
//! give the same trajectory bit for bit.
//!
//! ```
//! use sins_model::frames::{Frd, Vector};
//! use sins_model::{EulerAngles, NedFrd};
//! use sins_nav::{Config, NavState, Navigator, Strapdown};
//! let lat = 40f64.to_radians();
//! let start = NavState::from_euler::<NedFrd>(0, lat, 2.0, 0.0, Vector::zeros(), EulerAngles::default())?;
//! let mut nav: Navigator<NedFrd> = Navigator::new(Strapdown::new(Config::at_rate(100.0), start)?);
//! nav.push_typed(10_000_000, Vector::<Frd>::zeros(), Vector::new(0.0, 0.0, -0.098))?;
//! # Ok::<(), sins_nav::Error>(())
//! ```

use core::marker::PhantomData;

use sins_model::frames::{Rotation, Vector};
use sins_model::{IncrementSample, LocalLevel};

use crate::error::Result;
use crate::mechanization::{Mechanization, Strapdown};
use crate::state::NavState;

/// A mechanization seen through convention `C`.
#[derive(Clone, Copy, Debug)]
pub struct Navigator<C: LocalLevel, M: Mechanization = Strapdown> {
    inner: M,
    convention: PhantomData<C>,
}

impl<C: LocalLevel, M: Mechanization> Navigator<C, M> {
    /// Wraps a mechanization.
    pub fn new(inner: M) -> Self {
        Self {
            inner,
            convention: PhantomData,
        }
    }

    /// Feeds a sample whose increments are in `C`'s body axes.
    #[inline]
    pub fn push(&mut self, sample: &IncrementSample) -> Result<bool> {
        let enu = sample.with_values(
            C::vector_to_enu(&sample.gyro),
            C::vector_to_enu(&sample.accel),
        );
        self.inner.push(&enu)
    }

    /// Feeds typed increments ending at `time_ns`.
    #[inline]
    pub fn push_typed(
        &mut self,
        time_ns: i64,
        dtheta: Vector<C::Body>,
        dv: Vector<C::Body>,
    ) -> Result<bool> {
        let interval = time_ns - self.inner.state().time_ns;
        let sample = IncrementSample::new(
            time_ns,
            interval,
            *dtheta.raw(),
            *dv.raw(),
            Default::default(),
        );
        self.push(&sample)
    }

    /// The state (stored in ENU/RFU; use the accessors for `C`).
    pub fn state(&self) -> &NavState {
        self.inner.state()
    }

    /// The velocity in `C`'s navigation axes.
    pub fn velocity(&self) -> Vector<C::Nav> {
        self.inner.state().velocity::<C>()
    }

    /// The attitude `C_b^n` in `C`.
    pub fn attitude(&self) -> Rotation<C::Body, C::Nav> {
        self.inner.state().attitude::<C>()
    }

    /// The wrapped mechanization.
    pub fn inner(&self) -> &M {
        &self.inner
    }

    /// The wrapped mechanization, mutably.
    pub fn inner_mut(&mut self) -> &mut M {
        &mut self.inner
    }
}
