//! Node breakpoints and the cached segment search shared by the piecewise models.

use crate::real::Real;
use crate::table::MAX_NODES;

/// The cached segment of one evaluation stream, with its bounds `[lo, hi)`.
///
/// Node breakpoints and the cached segment search shared by the piecewise models.
///
/// Segment `k` of `T` is the number of nodes `≤ T`, minus one, clamped to `0..n`: `τ_k ≤ T <
/// τ_{k+1}` inside, `0` below `τ_1`, `n − 1` from `τ_n` on. The cursor keeps the last segment
/// with its bounds (`−∞` and `+∞` at the ends), so the common case is two comparisons; when `T`
/// leaves the segment the cursor moves by one segment at a time (O(1) amortised for a slowly
/// changing temperature); the first lookup is a binary search. Both give the same segment for
/// every `T`, so a cached evaluation is bit-identical to a fresh one. A NaN temperature leaves
/// the cursor where it was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentCursor<F: Real = f64> {
    segment: usize,
    lo: F,
    hi: F,
}

impl<F: Real> Default for SegmentCursor<F> {
    /// No segment yet: the bounds are NaN, so the first lookup searches.
    fn default() -> Self {
        Self {
            segment: 0,
            lo: F::NAN,
            hi: F::NAN,
        }
    }
}

impl<F: Real> SegmentCursor<F> {
    /// The current segment, once a lookup has happened.
    pub fn segment(&self) -> Option<usize> {
        (!self.lo.is_nan()).then_some(self.segment)
    }

    /// True when `t` lies in the cached segment (false for NaN and before the first lookup).
    #[inline(always)]
    pub fn contains(&self, t: F) -> bool {
        t >= self.lo && t < self.hi
    }
}

/// Sorted node temperatures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Breakpoints<F: Real> {
    n: usize,
    tau: [F; MAX_NODES],
}

impl<F: Real> Breakpoints<F> {
    /// From sorted, distinct temperatures (at most [`MAX_NODES`], at least 2).
    pub fn new(temperatures_c: &[f64]) -> Self {
        let mut tau = [F::ZERO; MAX_NODES];
        for (slot, &t) in tau.iter_mut().zip(temperatures_c) {
            *slot = F::from_f64(t);
        }
        Self {
            n: temperatures_c.len(),
            tau,
        }
    }

    /// The same breakpoints in another scalar type.
    pub fn cast<G: Real>(&self) -> Breakpoints<G> {
        Breakpoints {
            n: self.n,
            tau: self.tau.map(|x| G::from_f64(x.to_f64())),
        }
    }

    /// Number of nodes.
    #[inline]
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (at least two nodes).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Node temperature `k` (`k` is taken modulo [`MAX_NODES`], which lets the compiler drop the
    /// bounds check; every segment index is below it).
    #[inline(always)]
    pub fn tau(&self, k: usize) -> F {
        self.tau[k & (MAX_NODES - 1)]
    }

    /// The segment of `t` by binary search.
    #[inline(always)]
    pub fn segment_by_search(&self, t: F) -> usize {
        self.tau[..self.n]
            .partition_point(|&x| x <= t)
            .saturating_sub(1)
    }

    /// The bounds `[lo, hi)` of segment `k` (infinite at the ends).
    #[inline(always)]
    pub fn bounds(&self, k: usize) -> (F, F) {
        let lo = if k == 0 { -F::INFINITY } else { self.tau(k) };
        let hi = if k + 1 >= self.n {
            F::INFINITY
        } else {
            self.tau(k + 1)
        };
        (lo, hi)
    }

    /// The segment of `t`, from the cursor (two comparisons when `t` is still inside it).
    #[inline(always)]
    pub fn segment_from(&self, cursor: &mut SegmentCursor<F>, t: F) -> usize {
        if cursor.contains(t) {
            return cursor.segment;
        }
        self.relocate(cursor, t)
    }

    /// Moves the cursor to the segment of `t`: one segment at a time from a cached segment, by
    /// binary search the first time. NaN leaves it alone.
    #[inline(never)]
    fn relocate(&self, cursor: &mut SegmentCursor<F>, t: F) -> usize {
        if t.is_nan() {
            return cursor.segment;
        }
        let k = if !cursor.lo.is_nan() {
            let mut k = cursor.segment;
            while k > 0 && t < self.tau(k) {
                k -= 1;
            }
            while k + 1 < self.n && t >= self.tau(k + 1) {
                k += 1;
            }
            k
        } else {
            self.segment_by_search(t)
        };
        let (lo, hi) = self.bounds(k);
        *cursor = SegmentCursor { segment: k, lo, hi };
        k
    }
}
