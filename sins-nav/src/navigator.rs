//! The navigator at the API boundary, typed by its local-level convention.
//!
//! `Navigator<NedFrd>` takes increments in FRD body axes ([`BodySample<Frd>`]) and reports NED
//! velocity and `C_FRD^NED`; `Navigator<EnuRfu>` the same in ENU/RFU. Inside, the mechanization
//! runs in its own body frame (RFU for [`Strapdown`]); the conversion is the exact permutation
//! `P` (docs/navigation.md §4.1), so the same data in either convention give the same trajectory bit for bit.
//!
//! ```
//! use sins_model::frames::{Frd, Vector};
//! use sins_model::{BodySample, EulerAngles, IncrementSample, NedFrd};
//! use sins_nav::{Config, NavState, Navigator, Strapdown};
//! let lat = 40f64.to_radians();
//! let start = NavState::from_euler::<NedFrd>(0, lat, 2.0, 0.0, Vector::zeros(), EulerAngles::default())?;
//! let mut nav: Navigator<NedFrd> = Navigator::new(Strapdown::new(Config::at_rate(100.0), start)?);
//! let sample = IncrementSample::new(10_000_000, 10_000_000, [0.0; 3].into(), [0.0, 0.0, -0.098].into(), Default::default());
//! let step = nav.push(&BodySample::<Frd>::new(sample));
//! assert!(step.is_clean() && !step.advanced); // the first sample of a two-sample pair
//! # Ok::<(), sins_nav::Error>(())
//! ```
//!
//! Right-forward-up data do not go into a NED/FRD navigator:
//!
//! ```compile_fail
//! use sins_model::frames::{Rfu, Vector};
//! use sins_model::{BodySample, EulerAngles, IncrementSample, NedFrd};
//! use sins_nav::{Config, NavState, Navigator, Strapdown};
//! let start = NavState::from_euler::<NedFrd>(0, 0.7, 2.0, 0.0, Vector::zeros(), EulerAngles::default()).unwrap();
//! let mut nav: Navigator<NedFrd> = Navigator::new(Strapdown::new(Config::at_rate(100.0), start).unwrap());
//! nav.push(&BodySample::<Rfu>::new(IncrementSample::default())); // RFU into FRD: does not compile
//! ```

use core::marker::PhantomData;

use sins_model::frames::{Rotation, Vector};
use sins_model::{BodySample, LocalLevel, Mechanization, NavStep};

use crate::mechanization::Strapdown;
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

    /// Feeds a sample whose increments are in `C`'s body axes (see [`Mechanization::push`]: it
    /// never fails; the step says what was done).
    #[inline]
    pub fn push(&mut self, sample: &BodySample<C::Body>) -> NavStep {
        self.inner.push(&sample.into_frame::<M::Body>())
    }

    /// The state of the mechanization.
    #[inline]
    pub fn state(&self) -> &M::State {
        self.inner.state()
    }

    /// The wrapped mechanization.
    pub fn inner(&self) -> &M {
        &self.inner
    }

    /// The wrapped mechanization, mutably.
    pub fn inner_mut(&mut self) -> &mut M {
        &mut self.inner
    }

    /// The wrapped mechanization, by value.
    pub fn into_inner(self) -> M {
        self.inner
    }
}

impl<C: LocalLevel, M: Mechanization<State = NavState>> Navigator<C, M> {
    /// The velocity in `C`'s navigation axes.
    pub fn velocity(&self) -> Vector<C::Nav> {
        self.inner.state().velocity::<C>()
    }

    /// The attitude `C_b^n` in `C`.
    pub fn attitude(&self) -> Rotation<C::Body, C::Nav> {
        self.inner.state().attitude::<C>()
    }
}
