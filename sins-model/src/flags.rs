//! Per-sample flags of the real-time path: what a compensator noticed ([`CompensationFlags`]) and
//! what a mechanization did with a sample ([`NavFlags`]).

use core::fmt;
use core::ops::{BitOr, BitOrAssign};

/// What a compensator noticed about one sample. Empty means the output is trustworthy.
///
/// ```
/// use sins_model::CompensationFlags as F;
/// let mut f = F::empty();
/// f |= F::TEMPERATURE_OUT_OF_RANGE;
/// assert!(f.contains(F::TEMPERATURE_OUT_OF_RANGE) && !f.contains(F::NON_FINITE_INPUT));
/// assert_eq!(format!("{f:?}"), "CompensationFlags(TEMPERATURE_OUT_OF_RANGE)");
/// ```
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct CompensationFlags(u8);

impl CompensationFlags {
    /// The temperature lies outside the calibrated node range (the value is extrapolated or
    /// clamped according to the compensator's policy).
    pub const TEMPERATURE_OUT_OF_RANGE: Self = Self(1);
    /// The temperature lies beyond the extrapolation limit: the parameters are held at the limit.
    pub const EXTRAPOLATION_LIMIT_REACHED: Self = Self(1 << 1);
    /// A gyro or accelerometer value of the raw sample is NaN or infinite; the output is not
    /// finite either.
    pub const NON_FINITE_INPUT: Self = Self(1 << 2);
    /// The temperature reading is NaN or infinite; the output is set to NaN.
    pub const NON_FINITE_TEMPERATURE: Self = Self(1 << 3);
    /// The sample carries no temperature but the compensator needs one; the output is set to NaN.
    pub const MISSING_TEMPERATURE: Self = Self(1 << 4);
    /// The sample interval is zero, negative or far from the nominal one.
    pub const BAD_INTERVAL: Self = Self(1 << 5);
    /// The parameters evaluated at this temperature do not form a usable model (for example a
    /// non-positive scale factor from a wild extrapolation); the output is set to NaN.
    pub const INVALID_PARAMETERS: Self = Self(1 << 6);

    const NAMES: [(Self, &'static str); 7] = [
        (Self::TEMPERATURE_OUT_OF_RANGE, "TEMPERATURE_OUT_OF_RANGE"),
        (
            Self::EXTRAPOLATION_LIMIT_REACHED,
            "EXTRAPOLATION_LIMIT_REACHED",
        ),
        (Self::NON_FINITE_INPUT, "NON_FINITE_INPUT"),
        (Self::NON_FINITE_TEMPERATURE, "NON_FINITE_TEMPERATURE"),
        (Self::MISSING_TEMPERATURE, "MISSING_TEMPERATURE"),
        (Self::BAD_INTERVAL, "BAD_INTERVAL"),
        (Self::INVALID_PARAMETERS, "INVALID_PARAMETERS"),
    ];

    /// Sets the flags of `other` when `condition` holds (branch-free).
    #[inline]
    pub fn set_if(&mut self, other: Self, condition: bool) {
        self.0 |= other.0 * condition as u8;
    }
    /// From raw bits (unknown bits are dropped).
    #[inline]
    pub const fn from_bits(bits: u8) -> Self {
        Self(bits & 0x7f)
    }
    /// True when a flag says the output is not a usable number (non-finite input or
    /// temperature, no temperature, or invalid parameters).
    #[inline]
    pub const fn output_invalid(self) -> bool {
        self.intersects(Self(
            Self::NON_FINITE_INPUT.0 | Self::NON_FINITE_TEMPERATURE.0 | Self::MISSING_TEMPERATURE.0,
        ))
    }
}

/// What a mechanization did with one sample besides integrating it (see [`crate::NavStep`]).
/// Empty means the sample was used as it came.
///
/// ```
/// use sins_model::NavFlags as F;
/// let f = F::GAP_BRIDGED | F::NON_FINITE_SAMPLE;
/// assert!(f.contains(F::GAP_BRIDGED) && !f.is_rejected());
/// assert_eq!(format!("{f:?}"), "NavFlags(GAP_BRIDGED | NON_FINITE_SAMPLE)");
/// ```
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct NavFlags(u16);

impl NavFlags {
    /// The sample's time stamp is not after the previous one: it was rejected and nothing
    /// changed (the next sample is judged against the same previous time).
    pub const TIME_NOT_INCREASING: Self = Self(1);
    /// Time was missing before the sample (dropped samples): the gap was bridged by holding the
    /// last good angular rate and specific force.
    pub const GAP_BRIDGED: Self = Self(1 << 1);
    /// The sample's own increments were unusable (non-finite or absurd) and were replaced by the
    /// last good rates held over its interval.
    pub const SAMPLE_REPLACED: Self = Self(1 << 2);
    /// A gyro or accelerometer increment is NaN or infinite (the sample was replaced).
    pub const NON_FINITE_SAMPLE: Self = Self(1 << 3);
    /// An increment exceeds the configured angular-rate or specific-force limit (the sample was
    /// replaced).
    pub const ABSURD_SAMPLE: Self = Self(1 << 4);
    /// The sample's interval is zero, negative or longer than the time since the previous
    /// sample; the time since the previous sample was used instead.
    pub const BAD_INTERVAL: Self = Self(1 << 5);
    /// The time since the previous sample exceeds the longest gap the navigator bridges: the
    /// time base was restarted at this sample **without** propagating position, velocity or
    /// attitude across the gap. Treat the state as lost.
    pub const GAP_TOO_LONG: Self = Self(1 << 6);
    /// The update would have left the valid domain (a non-finite state, or a latitude beyond
    /// the mechanization's limit near a pole): it was refused and the state is unchanged.
    pub const STATE_INVALID: Self = Self(1 << 7);
    /// An estimator behind the mechanization (a Kalman filter) has a covariance that is no
    /// longer valid (non-finite, or not positive): it stopped estimating, and neither its state
    /// nor its sigmas can be trusted.
    pub const ESTIMATE_INVALID: Self = Self(1 << 8);

    const NAMES: [(Self, &'static str); 9] = [
        (Self::TIME_NOT_INCREASING, "TIME_NOT_INCREASING"),
        (Self::GAP_BRIDGED, "GAP_BRIDGED"),
        (Self::SAMPLE_REPLACED, "SAMPLE_REPLACED"),
        (Self::NON_FINITE_SAMPLE, "NON_FINITE_SAMPLE"),
        (Self::ABSURD_SAMPLE, "ABSURD_SAMPLE"),
        (Self::BAD_INTERVAL, "BAD_INTERVAL"),
        (Self::GAP_TOO_LONG, "GAP_TOO_LONG"),
        (Self::STATE_INVALID, "STATE_INVALID"),
        (Self::ESTIMATE_INVALID, "ESTIMATE_INVALID"),
    ];

    /// True when the sample was not integrated at all (time not increasing, or state invalid).
    #[inline]
    pub const fn is_rejected(self) -> bool {
        self.intersects(Self(Self::TIME_NOT_INCREASING.0 | Self::STATE_INVALID.0))
    }
    /// True when the state can no longer be trusted to the mechanization's accuracy: the time
    /// base restarted over a gap it did not bridge, an update was refused, or the estimator
    /// behind it failed.
    #[inline]
    pub const fn state_lost(self) -> bool {
        self.intersects(Self(
            Self::GAP_TOO_LONG.0 | Self::STATE_INVALID.0 | Self::ESTIMATE_INVALID.0,
        ))
    }
}

/// The set operations, bits and formatting shared by both flag types (`NAMES` lists each flag).
macro_rules! flag_set {
    ($name:ident, $bits:ty) => {
        impl $name {
            /// No flag set.
            #[inline]
            pub const fn empty() -> Self {
                Self(0)
            }
            /// True when no flag is set.
            #[inline]
            pub const fn is_empty(self) -> bool {
                self.0 == 0
            }
            /// True when every flag of `other` is set in `self`.
            #[inline]
            pub const fn contains(self, other: Self) -> bool {
                self.0 & other.0 == other.0
            }
            /// True when `self` and `other` share a flag.
            #[inline]
            pub const fn intersects(self, other: Self) -> bool {
                self.0 & other.0 != 0
            }
            /// Sets the flags of `other`.
            #[inline]
            pub fn insert(&mut self, other: Self) {
                self.0 |= other.0;
            }
            /// The raw bits.
            #[inline]
            pub const fn bits(self) -> $bits {
                self.0
            }
        }

        impl BitOr for $name {
            type Output = Self;
            #[inline]
            fn bitor(self, rhs: Self) -> Self {
                Self(self.0 | rhs.0)
            }
        }

        impl BitOrAssign for $name {
            #[inline]
            fn bitor_assign(&mut self, rhs: Self) {
                self.0 |= rhs.0;
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!(stringify!($name), "("))?;
                let mut first = true;
                for (flag, name) in Self::NAMES {
                    if self.contains(flag) {
                        if !first {
                            write!(f, " | ")?;
                        }
                        write!(f, "{name}")?;
                        first = false;
                    }
                }
                write!(f, ")")
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Debug::fmt(self, f)
            }
        }
    };
}

flag_set!(CompensationFlags, u8);
flag_set!(NavFlags, u16);
