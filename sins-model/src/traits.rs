//! The small traits the crates compose through.
//!
//! * [`SensorModel`]: forward (truth -> measured) and inverse (measured -> truth) of an IMU error
//!   model, used by simulators and by offline processing. Implemented by [`crate::ImuModel`];
//!   temperature-dependent truth models implement it by reading the sample's temperature.
//! * [`Compensator`]: the real-time step, raw sample with its temperature -> compensated sample
//!   plus [`CompensationFlags`]. Implementations never allocate and never panic; a condition such
//!   as a NaN temperature is a flag, and the output is then not finite, never a finite wrong
//!   number.
//!
//! Both are generic over the sample kind ([`crate::Rates`] or [`crate::Increments`]) and used by
//! static dispatch; they are not meant to be `dyn`.

use crate::flags::CompensationFlags;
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

/// A compensated sample and what the compensator noticed.
#[derive(Clone, Copy, Debug, PartialEq)]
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
}
