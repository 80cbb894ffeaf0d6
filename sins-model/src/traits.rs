//! The small traits the crates compose through.
//!
//! * [`SensorModel`]: forward (truth -> measured) and inverse (measured -> truth) of an IMU error
//!   model, used by simulators and by offline processing. Implemented by [`crate::ImuModel`];
//!   temperature-dependent truth models implement it by reading the sample's temperature.
//! * [`Compensator`]: the real-time step, raw sample with its temperature -> compensated sample
//!   plus [`CompensationFlags`]. Implementations never allocate and never panic; a condition such
//!   as a NaN temperature is a flag, and the output is then not finite, never a finite wrong
//!   number. A block of samples goes through [`Compensator::compensate_block`], with the same
//!   result as sample by sample (faster where the implementation has a batch path).
//!
//! * [`Mechanization`]: the navigation step, compensated increments in its body frame ->
//!   navigation state, with a [`NavStep`] saying what happened. A mechanization never stops on a
//!   bad sample: it bridges, replaces or rejects it and says so.
//!
//! All are used by static dispatch (generic over the sample kind, [`crate::Rates`] or
//! [`crate::Increments`], where that applies); they are not meant to be `dyn`.

use crate::body_sample::BodySample;
use crate::flags::{CompensationFlags, NavFlags};
use crate::frames::BodyFrame;
use crate::sample::{ImuSample, SampleKind};

/// Forward and inverse of an IMU error model.
///
/// `inverse(forward(x)) == x` to rounding for any sample `x` (the conformance suite checks this
/// on every implementation).
pub trait SensorModel {
    /// Truth -> measured: what the sensor outputs for the true inputs of `truth`.
    fn forward<K: SampleKind>(&self, truth: &ImuSample<K>) -> ImuSample<K>;
    /// Measured -> truth: the compensation of a raw sample.
    fn inverse<K: SampleKind>(&self, measured: &ImuSample<K>) -> ImuSample<K>;
}

/// A compensated sample and what the compensator noticed (the default: a default sample,
/// no flag).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Compensated<K: SampleKind> {
    /// The compensated sample (time and temperature carried over from the raw one).
    pub sample: ImuSample<K>,
    /// Flags; empty when the output is trustworthy.
    pub flags: CompensationFlags,
}

/// The real-time compensation step: no allocation, no panic, no `dyn` per sample.
///
/// `&mut self` lets an implementation keep state between samples (a cached table segment).
pub trait Compensator {
    /// Compensates one raw sample.
    fn compensate<K: SampleKind>(&mut self, raw: &ImuSample<K>) -> Compensated<K>;

    /// Compensates a block of raw samples: `out[i]` is exactly what [`Self::compensate`] gives
    /// for `raw[i]` (the same bits, the same flags; a NaN output is NaN on both, its sign and
    /// payload being unspecified in Rust), for the first `min(raw.len(), out.len())` samples;
    /// returns that count. Sample by sample unless the implementation has a faster
    /// way with the same result (a batch path: `sins_tempcomp::ThermalCompensator`). `raw` is
    /// any slice of samples or of [`BodySample`]s.
    #[inline]
    fn compensate_block<K: SampleKind, R: AsRef<ImuSample<K>>>(
        &mut self,
        raw: &[R],
        out: &mut [Compensated<K>],
    ) -> usize {
        let n = raw.len().min(out.len());
        for (raw, out) in raw.iter().zip(out.iter_mut()) {
            *out = self.compensate(raw.as_ref());
        }
        n
    }
}

/// What a [`Mechanization`] did with one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NavStep {
    /// A navigation update completed with this sample (a two-sample algorithm completes one on
    /// every second sample).
    pub advanced: bool,
    /// What was done besides integrating the sample as it came; empty for a clean sample.
    pub flags: NavFlags,
    /// Time integrated with held rates instead of measured increments \[ns\]: the bridged gap
    /// before the sample plus, when the sample itself was replaced, its interval.
    pub bridged_ns: i64,
}

impl NavStep {
    /// True when the sample was integrated as it came (no gap, no replacement, no rejection).
    #[inline]
    pub const fn is_clean(&self) -> bool {
        self.flags.is_empty()
    }
}

/// A strapdown mechanization: compensated increments in body frame [`Self::Body`] in, a
/// navigation state out. A POS can swap implementations.
///
/// `push` never fails and never panics: a sample with a time stamp that does not increase is
/// rejected (nothing changes), a gap or an unusable sample is bridged with the last good rates,
/// an update that would leave the valid domain is refused, and each case is reported in the
/// returned [`NavStep`]. Implementations document their policy and limits.
pub trait Mechanization {
    /// The body frame of the increments.
    type Body: BodyFrame;
    /// The navigation state.
    type State;
    /// Feeds one compensated increment sample.
    fn push(&mut self, sample: &BodySample<Self::Body>) -> NavStep;
    /// The latest state.
    fn state(&self) -> &Self::State;
}
