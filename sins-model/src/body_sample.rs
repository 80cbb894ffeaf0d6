//! IMU samples that carry the body frame their vectors are resolved in.
//!
//! An [`ImuSample`] says *what* its vectors are (rates or increments); a [`BodySample<B, K>`]
//! adds *where*: body frame `B` ([`Rfu`] or [`Frd`]). Navigators take only samples in their own
//! body frame, so feeding right-forward-up data to a forward-right-down navigator is a type
//! error, not 50 km of error after ten minutes:
//!
//! ```compile_fail
//! use sins_model::frames::{Frd, Rfu};
//! use sins_model::{BodySample, IncrementSample};
//! fn navigate_frd(_: &BodySample<Frd>) {}
//! let rfu = BodySample::<Rfu>::new(IncrementSample::default());
//! navigate_frd(&rfu); // RFU data into an FRD consumer
//! ```
//!
//! Conversion between body frames is an exact permutation with sign changes
//! ([`BodyFrame::RFU_AXES`]): `v^FRD = [v_y, v_x, −v_z]^RFU`. Per-sensor temperatures move with
//! their axes (the RFU x sensor is the FRD y sensor); the sign of an axis does not change which
//! sensor measures it.
//!
//! ```
//! use nalgebra::Vector3;
//! use sins_model::frames::{Frd, Rfu};
//! use sins_model::{BodySample, IncrementSample, SensorTemperature};
//! let raw = IncrementSample::new(10_000_000, 10_000_000, Vector3::new(1.0, 2.0, 3.0),
//!                                Vector3::new(0.1, 0.2, 9.8e-2), SensorTemperature::Unknown);
//! let rfu = BodySample::<Rfu>::new(raw);
//! let frd: BodySample<Frd> = rfu.to_frame();
//! assert_eq!(frd.sample().gyro, Vector3::new(2.0, 1.0, -3.0));
//! assert_eq!(frd.to_frame::<Rfu>(), rfu); // exact round trip
//! ```

use core::fmt;
use core::marker::PhantomData;

use crate::frames::{BodyFrame, Frd, Rfu};
use crate::sample::{ImuSample, Increments, SampleKind, SensorTemperature};

/// An IMU sample whose vectors are resolved in body frame `B`.
pub struct BodySample<B: BodyFrame, K: SampleKind = Increments> {
    sample: ImuSample<K>,
    frame: PhantomData<fn() -> B>,
}

impl<B: BodyFrame, K: SampleKind> Clone for BodySample<B, K> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<B: BodyFrame, K: SampleKind> Copy for BodySample<B, K> {}
impl<B: BodyFrame, K: SampleKind> PartialEq for BodySample<B, K> {
    fn eq(&self, other: &Self) -> bool {
        self.sample == other.sample
    }
}
impl<B: BodyFrame, K: SampleKind> Default for BodySample<B, K> {
    fn default() -> Self {
        Self::new(ImuSample::default())
    }
}
impl<B: BodyFrame, K: SampleKind> AsRef<ImuSample<K>> for BodySample<B, K> {
    #[inline]
    fn as_ref(&self) -> &ImuSample<K> {
        &self.sample
    }
}
impl<B: BodyFrame, K: SampleKind> fmt::Debug for BodySample<B, K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "BodySample<{}>({:?})", B::NAME, self.sample)
    }
}

impl<B: BodyFrame, K: SampleKind> BodySample<B, K> {
    /// Tags `sample` as resolved in body frame `B`.
    #[inline]
    pub fn new(sample: ImuSample<K>) -> Self {
        Self {
            sample,
            frame: PhantomData,
        }
    }

    /// The sample.
    #[inline]
    pub fn sample(&self) -> &ImuSample<K> {
        &self.sample
    }

    /// The sample, by value.
    #[inline]
    pub fn into_inner(self) -> ImuSample<K> {
        self.sample
    }

    /// The same sample with other triad values (in the same frame).
    #[inline]
    pub fn map(&self, f: impl FnOnce(&ImuSample<K>) -> ImuSample<K>) -> Self {
        Self::new(f(&self.sample))
    }

    /// The same sample resolved in body frame `B2`, by value: [`Self::to_frame`], except that a
    /// sample whose frame has the same axes as `B2` is moved as it is, not rebuilt field by
    /// field (a copy less on the real-time path).
    #[inline]
    pub fn into_frame<B2: BodyFrame>(self) -> BodySample<B2, K> {
        if same_axes::<B, B2>() {
            BodySample::new(self.sample)
        } else {
            self.to_frame()
        }
    }

    /// The same sample resolved in body frame `B2` (exact; per-sensor temperatures follow their
    /// axes).
    #[inline]
    pub fn to_frame<B2: BodyFrame>(&self) -> BodySample<B2, K> {
        let s = &self.sample;
        let temperature = match s.temperature {
            SensorTemperature::PerSensor { gyro, accel } => SensorTemperature::PerSensor {
                gyro: permute_axes::<B, B2, _>(gyro),
                accel: permute_axes::<B, B2, _>(accel),
            },
            other => other,
        };
        BodySample::new(ImuSample::new(
            s.time_ns,
            s.interval_ns,
            B::convert::<B2>(&s.gyro),
            B::convert::<B2>(&s.accel),
            temperature,
        ))
    }
}

impl<K: SampleKind> BodySample<Rfu, K> {
    /// The same sample in forward-right-down axes (exact).
    #[inline]
    pub fn to_frd(&self) -> BodySample<Frd, K> {
        self.to_frame()
    }
}

impl<K: SampleKind> BodySample<Frd, K> {
    /// The same sample in right-forward-up axes (exact).
    #[inline]
    pub fn to_rfu(&self) -> BodySample<Rfu, K> {
        self.to_frame()
    }
}

/// Per-axis values of frame `A` reordered to the axes of frame `B` (signs do not apply: these are
/// per-sensor quantities such as temperatures).
/// True when frames `A` and `B` have the same axes (a constant the compiler folds).
#[inline(always)]
fn same_axes<A: BodyFrame, B: BodyFrame>() -> bool {
    let (a, b) = (A::RFU_AXES, B::RFU_AXES);
    (0..3).all(|i| a[i].0 == b[i].0 && a[i].1.to_bits() == b[i].1.to_bits())
}

fn permute_axes<A: BodyFrame, B: BodyFrame, T: Copy>(values: [T; 3]) -> [T; 3] {
    // Axis i of A is RFU axis A::RFU_AXES[i].0; axis k of B is RFU axis B::RFU_AXES[k].0.
    core::array::from_fn(|k| {
        let rfu_axis = B::RFU_AXES[k].0;
        let i = A::RFU_AXES
            .iter()
            .position(|(j, _)| *j == rfu_axis)
            .unwrap_or(k);
        values[i]
    })
}
