//! IMU samples in rate form and in increment form.
//!
//! One [`ImuSample`] holds a gyro triad value and an accelerometer triad value in the body axes of
//! the IMU (FRD or RFU, whichever convention the caller works in; see the crate's Conventions),
//! the integer-nanosecond time stamp of the **end** of its interval, the interval length, and the
//! sensor temperature(s). The kind parameter says what the two vectors are:
//!
//! | kind | `gyro` | `accel` | bias enters as |
//! |---|---|---|---|
//! | [`Increments`] | angle increment over the interval \[rad\] | velocity increment [m/s] | `b * dt` |
//! | [`Rates`] | mean angular rate over the interval [rad/s] | mean specific force [m/s^2] | `b` |
//!
//! For raw (uncompensated) data the same fields hold the sensor outputs in the output units of the
//! error model (docs/error-model.md §1.3: SI after the nominal pulse weight). Mixing the two kinds does not
//! compile:
//!
//! ```compile_fail
//! use sins_model::{IncrementSample, RateSample};
//! fn takes_rates(_: RateSample) {}
//! let s = IncrementSample::default();
//! takes_rates(s); // an increment is not a rate
//! ```

use core::marker::PhantomData;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::Celsius;
use crate::units::ns_to_s;

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::Rates {}
    impl Sealed for super::Increments {}
}

/// What the vectors of an [`ImuSample`] are: mean rates or increments over the interval.
pub trait SampleKind:
    sealed::Sealed + Copy + Default + PartialEq + core::fmt::Debug + 'static
{
    /// A short name, `"rates"` or `"increments"`.
    const NAME: &'static str;
    /// The factor that multiplies a bias given in output units per second: 1 for rates, the
    /// interval in seconds for increments (docs/error-model.md §1.4).
    fn bias_weight(interval_s: f64) -> f64;
}

/// Marker: mean angular rate [rad/s] and mean specific force [m/s^2] over the interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rates;

/// Marker: angle increment \[rad\] and velocity increment [m/s] over the interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Increments;

impl SampleKind for Rates {
    const NAME: &'static str = "rates";
    #[inline]
    fn bias_weight(_interval_s: f64) -> f64 {
        1.0
    }
}

impl SampleKind for Increments {
    const NAME: &'static str = "increments";
    #[inline]
    fn bias_weight(interval_s: f64) -> f64 {
        interval_s
    }
}

/// The temperature reading(s) attached to a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorTemperature {
    /// No temperature was recorded (for example a PSINS log).
    #[default]
    Unknown,
    /// One reading for the whole IMU.
    Imu(Celsius),
    /// One reading per sensor: gyros x, y, z and accelerometers x, y, z.
    PerSensor {
        /// Gyro temperatures, axes x, y, z.
        gyro: [Celsius; 3],
        /// Accelerometer temperatures, axes x, y, z.
        accel: [Celsius; 3],
    },
}

impl SensorTemperature {
    /// The temperature of gyro `axis` (0, 1, 2), if known.
    #[inline]
    pub fn gyro(&self, axis: usize) -> Option<Celsius> {
        match self {
            SensorTemperature::Unknown => None,
            SensorTemperature::Imu(t) => Some(*t),
            SensorTemperature::PerSensor { gyro, .. } => gyro.get(axis).copied(),
        }
    }

    /// The temperature of accelerometer `axis` (0, 1, 2), if known.
    #[inline]
    pub fn accel(&self, axis: usize) -> Option<Celsius> {
        match self {
            SensorTemperature::Unknown => None,
            SensorTemperature::Imu(t) => Some(*t),
            SensorTemperature::PerSensor { accel, .. } => accel.get(axis).copied(),
        }
    }

    /// One representative IMU temperature: the single reading, or the mean of the six.
    pub fn mean(&self) -> Option<Celsius> {
        match self {
            SensorTemperature::Unknown => None,
            SensorTemperature::Imu(t) => Some(*t),
            SensorTemperature::PerSensor { gyro, accel } => {
                let sum: f64 = gyro.iter().chain(accel.iter()).map(|t| t.0).sum();
                Some(Celsius(sum / 6.0))
            }
        }
    }

    /// True when a reading is present and every reading is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            SensorTemperature::Unknown => false,
            SensorTemperature::Imu(t) => t.is_finite(),
            SensorTemperature::PerSensor { gyro, accel } => {
                gyro.iter().chain(accel.iter()).all(|t| t.is_finite())
            }
        }
    }
}

/// One IMU sample: gyro and accelerometer triad values over an interval (see the module docs).
///
/// `time_ns` is the end of the interval; the interval is `(time_ns - interval_ns, time_ns]`.
/// Vectors are in the IMU body axes.
///
/// # Streaming contract
///
/// What a navigator ([`crate::Mechanization::push`]) expects of a stream of samples:
///
/// * **`interval_ns`** is the time the increments integrate over, `> 0`, normally the time since
///   the previous sample. A source that does not give it sets it to that difference (the
///   nominal interval for the very first sample). A value `≤ 0`, or longer than the time since
///   the previous sample accepted, is not trusted: the sample is taken to cover that time and
///   the step is flagged [`crate::NavFlags::BAD_INTERVAL`]; a shorter one leaves a gap before
///   the sample, bridged and flagged [`crate::NavFlags::GAP_BRIDGED`].
/// * **The first sample** to push is the first that ends *after* the navigator's start time. A
///   navigator started at a log row's time (an alignment's end, or `NavState` at the first row)
///   has already consumed that row: its increments describe motion before the start. Pushing it
///   anyway is harmless (it is rejected, nothing changes, the step says
///   [`crate::NavFlags::TIME_NOT_INCREASING`]); that is why the examples push `samples[1..]`.
/// * **Time stamps** strictly increase; a repeated or earlier one is rejected the same way, and
///   the stream goes on with the next sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuSample<K: SampleKind> {
    /// End of the interval, integer nanoseconds on the log's time scale.
    pub time_ns: i64,
    /// Length of the interval in nanoseconds.
    pub interval_ns: i64,
    /// Gyro triad: angle increment \[rad\] or mean rate [rad/s], body axes.
    pub gyro: Vector3<f64>,
    /// Accelerometer triad: velocity increment [m/s] or mean specific force [m/s^2], body axes.
    pub accel: Vector3<f64>,
    /// Sensor temperature(s) over the interval.
    pub temperature: SensorTemperature,
    kind: PhantomData<K>,
}

/// A sample of angle and velocity increments.
pub type IncrementSample = ImuSample<Increments>;
/// A sample of mean angular rate and mean specific force.
pub type RateSample = ImuSample<Rates>;

/// So that a slice of samples is a block for [`crate::Compensator::compensate_block`].
impl<K: SampleKind> AsRef<ImuSample<K>> for ImuSample<K> {
    #[inline]
    fn as_ref(&self) -> &ImuSample<K> {
        self
    }
}

impl<K: SampleKind> Default for ImuSample<K> {
    fn default() -> Self {
        Self::new(
            0,
            0,
            Vector3::zeros(),
            Vector3::zeros(),
            SensorTemperature::Unknown,
        )
    }
}

impl<K: SampleKind> ImuSample<K> {
    /// A sample ending at `time_ns` after an interval of `interval_ns`.
    #[inline]
    pub fn new(
        time_ns: i64,
        interval_ns: i64,
        gyro: Vector3<f64>,
        accel: Vector3<f64>,
        temperature: SensorTemperature,
    ) -> Self {
        Self {
            time_ns,
            interval_ns,
            gyro,
            accel,
            temperature,
            kind: PhantomData,
        }
    }

    /// The interval in seconds, from the integer nanoseconds.
    #[inline]
    pub fn interval_s(&self) -> f64 {
        ns_to_s(self.interval_ns)
    }

    /// The same sample with other triad values (time and temperature kept).
    #[inline]
    pub fn with_values(&self, gyro: Vector3<f64>, accel: Vector3<f64>) -> Self {
        Self {
            gyro,
            accel,
            ..*self
        }
    }

    /// The same sample with another temperature reading.
    #[inline]
    pub fn with_temperature(&self, temperature: SensorTemperature) -> Self {
        Self {
            temperature,
            ..*self
        }
    }

    /// True when both triads are finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.gyro
            .iter()
            .chain(self.accel.iter())
            .all(|v| v.is_finite())
    }
}

impl IncrementSample {
    /// Mean rates over the interval (increment / interval). An empty interval gives non-finite
    /// values, which [`ImuSample::is_finite`] reports.
    pub fn to_rates(&self) -> RateSample {
        let dt = self.interval_s();
        RateSample::new(
            self.time_ns,
            self.interval_ns,
            self.gyro / dt,
            self.accel / dt,
            self.temperature,
        )
    }
}

impl RateSample {
    /// Increments over the interval (mean rate * interval).
    pub fn to_increments(&self) -> IncrementSample {
        let dt = self.interval_s();
        IncrementSample::new(
            self.time_ns,
            self.interval_ns,
            self.gyro * dt,
            self.accel * dt,
            self.temperature,
        )
    }
}
