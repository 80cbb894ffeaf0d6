//! The adaptive scale of the GNSS noise: receivers' optimistic sigmas (docs/filter.md §8.11.1).
//!
//! A receiver that reports 1 cm for a float RTK solution good to 10 cm makes every fix look like
//! a 10-sigma outlier: a gated filter rejects them all and coasts away, an ungated one follows
//! them with a covariance that is too small. Each GNSS group (position, velocity) therefore
//! carries a scale `λ ≥ 1` of its measurement variances, `R ← λ R`, judged on the last
//! [`WINDOW`] fixes (applied or rejected) by the **median** of their NIS computed with the
//! current `λ`, against the chi-square median `χ²_m(½)`:
//!
//! * median above `3 χ²_m(½)`: `λ ← min(λ · median/χ²_m(½), λ_max)`, and the window restarts
//!   (already after [`EARLY`] fixes when the median is above [`EARLY_RATIO`] times its
//!   expectation);
//! * median below `χ²_m(½)/3` while `λ > 1`: `λ ← max(λ · median/χ²_m(½), 1)`, and it restarts
//!   (not within a window after a reset, whose fresh covariance makes the NIS small).
//!
//! The median ignores lone outliers and blocks shorter than half the window; the dead band keeps
//! `λ = 1` for a consistent filter (the median of 30 NIS of a consistent filter exceeds three
//! times its expected value with probability below 1e-9). The NIS cannot tell optimistic sigmas
//! from a wrong state (both make every innovation large): a state kilometres off raises `λ` to
//! its cap until the reset of [`super::RecoveryConfig`] puts the state right, and `λ` falls back a
//! window later. Judging the innovations' changes from fix to fix instead would leave a wrong
//! state out, but also the slowly varying errors of real float RTK solutions, which are what
//! the scale is for (tried on the walk of the tests: it left the filter locked out). This is the
//! variance-scaling form of innovation-based adaptive estimation (Mohamed and Schwarz 1999),
//! made robust by the median.

use super::chi_square::chi_square_quantile;

/// Fixes in the window.
pub const WINDOW: usize = 30;
/// With at least this many fixes in the window, a median above [`EARLY_RATIO`] times its
/// expectation scales at once (the median of 10 NIS of a consistent filter exceeds ten times
/// its expectation with a probability below 1e-15).
pub const EARLY: usize = 10;
/// See [`EARLY`].
pub const EARLY_RATIO: f64 = 10.0;
/// The largest scale of the variances (sigmas × 100).
pub const MAX_SCALE: f64 = 1.0e4;

/// One group's scale (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NoiseScale {
    scale: f64,
    median_chi2: f64,
    ring: [f64; WINDOW],
    len: usize,
    head: usize,
    /// The largest scale reached.
    pub max_scale: f64,
    /// Times the scale changed.
    pub changes: u32,
    /// Fixes left during which the scale may not decrease.
    hold: usize,
}

impl NoiseScale {
    /// A scale of 1 for a measurement of dimension `m`.
    pub fn new(m: usize) -> Self {
        Self {
            scale: 1.0,
            median_chi2: chi_square_quantile(m as f64, 0.5),
            ring: [0.0; WINDOW],
            len: 0,
            head: 0,
            max_scale: 1.0,
            changes: 0,
            hold: 0,
        }
    }

    /// True when the window's indices are within it and the scale is usable (a deserialized
    /// scale may not be).
    pub(crate) fn is_consistent(&self) -> bool {
        self.head < WINDOW
            && self.len <= WINDOW
            && self.hold <= WINDOW
            && self.scale.is_finite()
            && (1.0..=MAX_SCALE).contains(&self.scale)
    }

    /// The current scale `λ` of the variances.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// After a reset, whose fresh covariance makes the next NIS small: no decrease of the scale
    /// for the next [`WINDOW`] fixes (an increase stays possible).
    pub fn hold_after_reset(&mut self) {
        self.hold = WINDOW;
    }

    /// Adds a fix's NIS (computed with the current scale) and adapts.
    pub fn push(&mut self, nis: f64) {
        if !(nis.is_finite() && nis >= 0.0) {
            return;
        }
        self.hold = self.hold.saturating_sub(1);
        self.ring[self.head] = nis;
        self.head = (self.head + 1) % WINDOW;
        self.len = (self.len + 1).min(WINDOW);
        if self.len < EARLY {
            return;
        }
        let mut sorted = [0.0; WINDOW];
        let n = self.len;
        sorted[..n].copy_from_slice(&self.ring[..n]);
        sorted[..n].sort_unstable_by(f64::total_cmp);
        let median = 0.5 * (sorted[(n - 1) / 2] + sorted[n / 2]);
        let ratio = median / self.median_chi2;
        // A part window decides only on overwhelming evidence.
        let threshold = if n < WINDOW { EARLY_RATIO } else { 3.0 };
        if n < WINDOW && ratio <= threshold {
            return;
        }
        let new = if ratio > threshold {
            (self.scale * ratio).min(MAX_SCALE)
        } else if ratio < 1.0 / 3.0 && self.scale > 1.0 && self.hold == 0 {
            (self.scale * ratio).max(1.0)
        } else {
            return;
        };
        if new != self.scale {
            self.scale = new;
            self.changes += 1;
            self.max_scale = self.max_scale.max(new);
        }
        self.len = 0;
        self.head = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn optimistic_sigmas_are_scaled_and_consistent_ones_are_not() {
        let mut s = NoiseScale::new(3);
        // NIS 25 times the median: overwhelming, the scale jumps to 25 after EARLY fixes.
        let m = chi_square_quantile(3.0, 0.5);
        for _ in 0..EARLY {
            s.push(25.0 * m);
        }
        assert!((s.scale() - 25.0).abs() < 1e-9, "{}", s.scale());
        // Four times: only a whole window decides.
        let mut four = NoiseScale::new(3);
        for k in 0..WINDOW {
            assert_eq!(four.scale(), 1.0, "{k}");
            four.push(4.0 * m);
        }
        assert!((four.scale() - 4.0).abs() < 1e-9);
        // With the scale applied the NIS are consistent: it stays.
        for _ in 0..3 * WINDOW {
            s.push(m);
        }
        assert!((s.scale() - 25.0).abs() < 1e-9);
        // Lone outliers do not move the median.
        let mut c = NoiseScale::new(3);
        for k in 0..10 * WINDOW {
            c.push(if k % 10 == 0 { 1e6 } else { m });
        }
        assert_eq!(c.scale(), 1.0);
        // Back to small NIS: the scale decays to 1, never below.
        for _ in 0..4 * WINDOW {
            s.push(0.01 * m);
        }
        assert_eq!(s.scale(), 1.0);
        assert_eq!(s.max_scale, 25.0);
        // Capped.
        let mut big = NoiseScale::new(3);
        for _ in 0..EARLY {
            big.push(1e12);
        }
        assert_eq!(big.scale(), MAX_SCALE);
    }
}
