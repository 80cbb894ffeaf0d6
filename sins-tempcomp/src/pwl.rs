//! Piecewise-linear interpolation in the node table (docs/temperature.md §3.3, paper eqs. 9–10).
//!
//! For `τ_k ≤ T < τ_{k+1}`: `p(T) = p_k + s_k (T − τ_k)` with precomputed slopes
//! `s_k = (p_{k+1} − p_k)/(τ_{k+1} − τ_k)`. Below `τ_1` the first segment's line is used, above
//! `τ_n` the last segment's line anchored at the last node (so `p(τ_n) = p_n` exactly); how far is
//! decided by the out-of-range policy before evaluation.
//!
//! **Segment search** ([`crate::segments`]): the cursor keeps the last segment and moves it by one
//! while `T` lies outside (temperature changes slowly: O(1) amortised); the first lookup is a
//! binary search. Both give the same segment for every `T`, hence the same bits.

use crate::arithmetic::Arithmetic;
use crate::error::Result;
use crate::model::{
    CHUNK, ChunkKernel, LocalPolynomial, MAX_DEGREE, ModelBasis, ModelInfo, TemperatureModel,
    UpperPiece, all_within, valid_interval,
};
use crate::real::Real;
use crate::segments::{Breakpoints, SegmentCursor};
use crate::table::{MAX_NODES, NodeTable};

/// Piecewise-linear interpolation of `P` parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiecewiseLinear<const P: usize, F: Real = f64> {
    nodes: Breakpoints<F>,
    /// Anchor value of segment `k` (the node value `p_k`).
    values: [[F; P]; MAX_NODES],
    /// Slope of segment `k`; the last entry repeats the last interior slope (extension above τ_n).
    slopes: [[F; P]; MAX_NODES],
    basis: ModelBasis<P>,
}

impl<const P: usize> PiecewiseLinear<P, f64> {
    /// The interpolant of the parameters `layout` (indices into the 24) of `table`.
    pub fn new(table: &NodeTable, layout: &[usize; P]) -> Result<Self> {
        let n = table.len();
        let t = table.temperatures_c();
        let mut values = [[0.0; P]; MAX_NODES];
        let mut slopes = [[0.0; P]; MAX_NODES];
        for k in 0..n {
            for (j, &index) in layout.iter().enumerate() {
                values[k][j] = table.row(k)[index];
            }
        }
        for k in 0..n - 1 {
            for j in 0..P {
                slopes[k][j] = (values[k + 1][j] - values[k][j]) / (t[k + 1] - t[k]);
            }
        }
        slopes[n - 1] = slopes[n - 2];
        Ok(Self {
            nodes: Breakpoints::new(t),
            values,
            slopes,
            basis: ModelBasis::new(table, layout),
        })
    }
}

impl<const P: usize, F: Real> PiecewiseLinear<P, F> {
    /// The same interpolant in another scalar type (node values and slopes rounded).
    pub fn cast<G: Real>(&self) -> PiecewiseLinear<P, G> {
        PiecewiseLinear {
            nodes: self.nodes.cast(),
            values: self.values.map(|r| r.map(|x| G::from_f64(x.to_f64()))),
            slopes: self.slopes.map(|r| r.map(|x| G::from_f64(x.to_f64()))),
            basis: self.basis,
        }
    }

    /// The breakpoints (node temperatures) and their segment search.
    pub fn breakpoints(&self) -> &Breakpoints<F> {
        &self.nodes
    }

    /// Segment `k` as polynomial coefficients `[p_k, s_k]` in `t − τ_k`.
    #[inline(always)]
    fn piece(&self, k: usize) -> [[F; MAX_DEGREE + 1]; P] {
        let k = k & (MAX_NODES - 1);
        let mut c = [[F::ZERO; MAX_DEGREE + 1]; P];
        for j in 0..P {
            c[j][0] = self.values[k][j];
            c[j][1] = self.slopes[k][j];
        }
        c
    }

    /// `p_k + s_k (t − τ_k)` in segment `k` (the multiply-add in `arithmetic`).
    #[inline(always)]
    pub fn evaluate_in(&self, k: usize, t: F, out: &mut [F; P], arithmetic: Arithmetic) {
        let k = k & (MAX_NODES - 1); // always true; lets the compiler drop the bounds checks
        let dt = t - self.nodes.tau(k);
        let (v, s) = (&self.values[k], &self.slopes[k]);
        for j in 0..P {
            out[j] = arithmetic.mul_add(s[j], dt, v[j]);
        }
    }
}

impl<const P: usize, F: Real> TemperatureModel<P> for PiecewiseLinear<P, F> {
    type Scalar = F;
    type Cursor = SegmentCursor<F>;

    #[inline]
    fn basis(&self) -> &ModelBasis<P> {
        &self.basis
    }

    #[inline(always)]
    fn evaluate(&self, cursor: &mut SegmentCursor<F>, t: F, out: &mut [F; P]) {
        self.evaluate_with(cursor, t, out, Arithmetic::Separate);
    }

    #[inline(always)]
    fn evaluate_with(&self, cursor: &mut SegmentCursor<F>, t: F, out: &mut [F; P], a: Arithmetic) {
        let k = self.nodes.segment_from(cursor, t);
        self.evaluate_in(k, t, out, a);
    }
}

impl<const P: usize, F: Real> ChunkKernel<P> for PiecewiseLinear<P, F> {
    #[inline(always)]
    fn evaluate_chunk(
        &self,
        cursor: &mut SegmentCursor<F>,
        t: &[F],
        out: &mut [[F; CHUNK]; P],
        arithmetic: Arithmetic,
    ) {
        let t = &t[..t.len().min(CHUNK)];
        if t.is_empty() {
            return;
        }
        // The usual case: the whole chunk lies in the cached segment (an AND reduction the
        // compiler vectorises; a NaN fails it).
        let _ = self.nodes.segment_from(cursor, t[0]);
        let mut inside = true;
        for &x in t {
            inside &= cursor.contains(x);
        }
        if inside {
            let first = cursor.segment().unwrap_or(0) & (MAX_NODES - 1);
            let tau = self.nodes.tau(first);
            for j in 0..P {
                // Locals, so the compiler keeps them in registers and vectorises over samples.
                let (vj, sj) = (self.values[first][j], self.slopes[first][j]);
                let row = &mut out[j][..t.len()];
                for (o, &x) in row.iter_mut().zip(t) {
                    *o = arithmetic.mul_add(sj, x - tau, vj);
                }
            }
        } else {
            // Mixed segments (the temperature crosses a node, or hovers at one): per-sample
            // segments, then the same formula with per-sample coefficients.
            let mut segments = [0usize; CHUNK];
            for (slot, &x) in segments.iter_mut().zip(t) {
                *slot = self.nodes.segment_from(cursor, x) & (MAX_NODES - 1);
            }
            // Indexed loads per sample (gathers where the CPU has them), same arithmetic.
            let segments = &segments[..t.len()];
            let mut tau = [F::ZERO; CHUNK];
            for (slot, &k) in tau.iter_mut().zip(segments) {
                *slot = self.nodes.tau(k);
            }
            for j in 0..P {
                for ((o, &x), (&k, &tk)) in out[j][..t.len()]
                    .iter_mut()
                    .zip(t)
                    .zip(segments.iter().zip(&tau))
                {
                    *o = arithmetic.mul_add(
                        self.slopes[k & (MAX_NODES - 1)][j],
                        x - tk,
                        self.values[k & (MAX_NODES - 1)][j],
                    );
                }
            }
        }
    }

    /// One segment, or two adjacent ones split at their common node.
    #[inline(always)]
    fn local_polynomial(
        &self,
        cursor: &mut SegmentCursor<F>,
        t: &[F],
        range: (F, F),
    ) -> Option<LocalPolynomial<F, P>> {
        let (&first, &last) = (t.first()?, t.last()?);
        let one = self.candidate_polynomial(cursor, first, range)?;
        // The usual case, in one pass: the whole block in range and in the cached segment.
        if all_within(t, range, one.valid.0, one.valid.1) {
            return Some(one);
        }
        // Otherwise two adjacent segments split at their common node, when they cover the block
        // (rare: the temperature crosses a node). The counts vectorise.
        let k = self.nodes.segment_from(cursor, first) & (MAX_NODES - 1);
        let (lo, hi) = self.nodes.bounds(k);
        let below = t
            .iter()
            .map(|&x| F::count(x < lo))
            .fold(F::Count::default(), |a, b| a + b);
        let above = t
            .iter()
            .map(|&x| F::count(x >= hi))
            .fold(F::Count::default(), |a, b| a + b);
        let none = F::Count::default();
        let a = match (below == none, above == none) {
            (true, false) if k + 1 < self.nodes.len() => k,
            (false, true) if k > 0 => k - 1,
            _ => return None,
        };
        let (lo_a, _) = self.nodes.bounds(a);
        let (_, hi_b) = self.nodes.bounds(a + 1);
        if !all_within(t, range, lo_a, hi_b) {
            return None;
        }
        let _ = self.nodes.segment_from(cursor, last);
        let b = (a + 1) & (MAX_NODES - 1);
        Some(LocalPolynomial {
            center: self.nodes.tau(a),
            scale: F::ONE,
            degree: 1,
            coefficients: self.piece(a & (MAX_NODES - 1)),
            upper: Some(UpperPiece {
                from: self.nodes.tau(b),
                center: self.nodes.tau(b),
                coefficients: self.piece(b),
            }),
            valid: valid_interval(range, lo_a, hi_b),
        })
    }

    /// The segment of the first temperature (the cached one, two comparisons).
    #[inline(always)]
    fn candidate_polynomial(
        &self,
        cursor: &mut SegmentCursor<F>,
        first: F,
        range: (F, F),
    ) -> Option<LocalPolynomial<F, P>> {
        let k = self.nodes.segment_from(cursor, first) & (MAX_NODES - 1);
        let (lo, hi) = self.nodes.bounds(k);
        Some(LocalPolynomial {
            center: self.nodes.tau(k),
            scale: F::ONE,
            degree: 1,
            coefficients: self.piece(k),
            upper: None,
            valid: valid_interval(range, lo, hi),
        })
    }
}

impl<const P: usize, F: Real> ModelInfo for PiecewiseLinear<P, F> {
    fn name(&self) -> &'static str {
        "pwl"
    }

    fn flops_per_evaluation(&self) -> usize {
        1 + 2 * P
    }
}
