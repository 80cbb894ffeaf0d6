//! What happens outside the calibrated temperature range (docs/temperature.md §3.3 \[D\]).

use sins_model::CompensationFlags;

use crate::error::{Error, Result};
use crate::real::Real;

/// The out-of-range policy, applied to the temperature before any model evaluates it.
///
/// * `Clamp`: hold the value at the end node (loses the slope at the edge);
/// * `Extrapolate`: extend the model without limit (the end segment's line for
///   piecewise-linear; can run away);
/// * `ExtrapolateLimited { margin_c }`: extend up to `margin_c` beyond the end node, then hold
///   the value reached there. The default, with 5 °C.
///
/// Whatever the policy, a temperature outside `[τ_1, τ_n]` raises
/// [`CompensationFlags::TEMPERATURE_OUT_OF_RANGE`], and one held at a limit also
/// [`CompensationFlags::EXTRAPOLATION_LIMIT_REACHED`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutOfRange {
    /// Hold the end value.
    Clamp,
    /// Extend without limit.
    Extrapolate,
    /// Extend up to a margin, then hold.
    ExtrapolateLimited {
        /// How far beyond the end nodes the model is extended \[°C\].
        margin_c: f64,
    },
}

impl Default for OutOfRange {
    fn default() -> Self {
        OutOfRange::ExtrapolateLimited { margin_c: 5.0 }
    }
}

/// A policy bound to a node range, in the scalar type of the evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeGuard<F: Real> {
    lo: F,
    hi: F,
    lo_limit: F,
    hi_limit: F,
    limited: bool,
}

impl<F: Real> RangeGuard<F> {
    /// Binds `policy` to the node range `[lo_c, hi_c]`.
    pub fn new(policy: OutOfRange, lo_c: f64, hi_c: f64) -> Result<Self> {
        let margin = match policy {
            OutOfRange::Clamp => 0.0,
            OutOfRange::Extrapolate => f64::INFINITY,
            OutOfRange::ExtrapolateLimited { margin_c } => {
                if !(margin_c.is_finite() && margin_c >= 0.0) {
                    return Err(Error::InvalidMargin { margin_c });
                }
                margin_c
            }
        };
        Ok(Self {
            lo: F::from_f64(lo_c),
            hi: F::from_f64(hi_c),
            lo_limit: F::from_f64(lo_c - margin),
            hi_limit: F::from_f64(hi_c + margin),
            limited: margin.is_finite(),
        })
    }

    /// The node range `[τ_1, τ_n]`.
    #[inline(always)]
    pub fn node_range(&self) -> (F, F) {
        (self.lo, self.hi)
    }

    /// The temperature the model evaluates, and the range flags. A NaN or infinite reading gives
    /// NaN, flagged [`CompensationFlags::NON_FINITE_TEMPERATURE`].
    #[inline(always)]
    pub fn apply(&self, t: F) -> (F, CompensationFlags) {
        // The common case in two comparisons; NaN and out-of-range values take the slow path.
        if t >= self.lo && t <= self.hi {
            return (t, CompensationFlags::empty());
        }
        self.apply_outside(t)
    }

    /// [`Self::apply`] for a temperature outside the nodes, or not finite. A NaN or infinite
    /// reading gives NaN (so that the parameters and the output are NaN, never a finite number
    /// from a clamped infinity) and only [`CompensationFlags::NON_FINITE_TEMPERATURE`].
    #[inline]
    pub fn apply_outside(&self, t: F) -> (F, CompensationFlags) {
        if !t.is_finite() {
            return (F::NAN, CompensationFlags::NON_FINITE_TEMPERATURE);
        }
        let mut flags = CompensationFlags::empty();
        flags.set_if(
            CompensationFlags::TEMPERATURE_OUT_OF_RANGE,
            t < self.lo || t > self.hi,
        );
        let below = self.limited && t < self.lo_limit;
        let above = self.limited && t > self.hi_limit;
        flags.set_if(
            CompensationFlags::EXTRAPOLATION_LIMIT_REACHED,
            below || above,
        );
        let t = if below {
            self.lo_limit
        } else if above {
            self.hi_limit
        } else {
            t
        };
        (t, flags)
    }
}
