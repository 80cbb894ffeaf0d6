//! Beyond the paper: monotone piecewise-cubic Hermite interpolation (PCHIP, Fritsch–Carlson).
//!
//! Smoother than piecewise-linear (continuous first derivative) without overshoot: on each
//! segment the cubic is monotone where the data are, and a local extremum of the data is a flat
//! spot of the interpolant. Cost per sample stays O(1): the same cached segment as
//! piecewise-linear, then a cubic in `d = T − τ_k` by Horner (3 multiply-adds per parameter).
//!
//! Derivatives at the nodes (as SciPy's `PchipInterpolator`): with `h_k = τ_{k+1} − τ_k` and
//! `δ_k = (p_{k+1} − p_k)/h_k`, an interior `m_k` is 0 where `δ_{k−1} δ_k ≤ 0`, otherwise the
//! weighted harmonic mean `(w_1 + w_2)/(w_1/δ_{k−1} + w_2/δ_k)` with `w_1 = 2h_k + h_{k−1}`,
//! `w_2 = h_k + 2h_{k−1}`; the end derivatives use the one-sided three-point formula, limited to
//! keep the shape. On segment `k`: `p = p_k + d(m_k + d(c_2 + d c_3))`,
//! `c_2 = (3δ_k − 2m_k − m_{k+1})/h_k`, `c_3 = (m_k + m_{k+1} − 2δ_k)/h_k²`, so `p(τ_k) = p_k`
//! exactly. Outside the nodes the interpolant continues as a straight line with the end
//! derivative (no cubic run-away), as far as the out-of-range policy allows.

use crate::arithmetic::Arithmetic;
use crate::error::Result;
use crate::model::{
    ChunkKernel, LocalPolynomial, MAX_DEGREE, ModelBasis, ModelInfo, TemperatureModel,
    valid_interval,
};
use crate::real::Real;
use crate::segments::{Breakpoints, SegmentCursor};
use crate::table::{MAX_NODES, NodeTable};

/// Monotone cubic Hermite interpolation of `P` parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pchip<const P: usize, F: Real = f64> {
    nodes: Breakpoints<F>,
    /// `[p_k, m_k, c_2, c_3]` of segment `k` per parameter; the last segment is the linear
    /// extension above `τ_n`.
    coefficients: [[[F; 4]; P]; MAX_NODES],
    basis: ModelBasis<P>,
}

fn end_derivative(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if m.signum() != d0.signum() || d0 == 0.0 {
        0.0
    } else if d0.signum() != d1.signum() && m.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        m
    }
}

impl<const P: usize> Pchip<P, f64> {
    /// The interpolant of the parameters `layout` of `table`.
    pub fn new(table: &NodeTable, layout: &[usize; P]) -> Result<Self> {
        let t = table.temperatures_c();
        let n = t.len();
        let mut coefficients = [[[0.0; 4]; P]; MAX_NODES];
        for (j, &index) in layout.iter().enumerate() {
            let p: [f64; MAX_NODES] =
                core::array::from_fn(|k| if k < n { table.row(k)[index] } else { 0.0 });
            let h: [f64; MAX_NODES] =
                core::array::from_fn(|k| if k + 1 < n { t[k + 1] - t[k] } else { 1.0 });
            let delta: [f64; MAX_NODES] = core::array::from_fn(|k| {
                if k + 1 < n {
                    (p[k + 1] - p[k]) / h[k]
                } else {
                    0.0
                }
            });
            let mut m = [0.0; MAX_NODES];
            if n == 2 {
                m[0] = delta[0];
                m[1] = delta[0];
            } else {
                for k in 1..n - 1 {
                    let (d0, d1) = (delta[k - 1], delta[k]);
                    if d0 * d1 > 0.0 {
                        let w1 = 2.0 * h[k] + h[k - 1];
                        let w2 = h[k] + 2.0 * h[k - 1];
                        m[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
                    }
                }
                m[0] = end_derivative(h[0], h[1], delta[0], delta[1]);
                m[n - 1] = end_derivative(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
            }
            for k in 0..n - 1 {
                let c2 = (3.0 * delta[k] - 2.0 * m[k] - m[k + 1]) / h[k];
                let c3 = (m[k] + m[k + 1] - 2.0 * delta[k]) / (h[k] * h[k]);
                coefficients[k][j] = [p[k], m[k], c2, c3];
            }
            coefficients[n - 1][j] = [p[n - 1], m[n - 1], 0.0, 0.0];
            // Below τ_1 the line p_1 + m_1 (T − τ_1) is used: see `evaluate`.
        }
        Ok(Self {
            nodes: Breakpoints::new(t),
            coefficients,
            basis: ModelBasis::new(table, layout),
        })
    }
}

impl<const P: usize, F: Real> Pchip<P, F> {
    /// The same interpolant in another scalar type.
    pub fn cast<G: Real>(&self) -> Pchip<P, G> {
        Pchip {
            nodes: self.nodes.cast(),
            coefficients: self
                .coefficients
                .map(|s| s.map(|c| c.map(|x| G::from_f64(x.to_f64())))),
            basis: self.basis,
        }
    }
}

impl<const P: usize, F: Real> TemperatureModel<P> for Pchip<P, F> {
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

    /// `p + d(m + d(c_2 + d c_3))` as Horner steps `a·d + b` in `arithmetic` (a line `p + d m`
    /// below the first node).
    #[inline(always)]
    fn evaluate_with(
        &self,
        cursor: &mut SegmentCursor<F>,
        t: F,
        out: &mut [F; P],
        arithmetic: Arithmetic,
    ) {
        let k = self.nodes.segment_from(cursor, t) & (MAX_NODES - 1);
        let d = t - self.nodes.tau(k);
        let below = d < F::ZERO;
        let seg = &self.coefficients[k];
        for j in 0..P {
            let [p, m, c2, c3] = seg[j];
            let fma = |a: F, b: F| arithmetic.mul_add(a, d, b);
            out[j] = if below {
                fma(m, p)
            } else {
                fma(fma(fma(c3, c2), m), p)
            };
        }
    }
}

impl<const P: usize, F: Real> ChunkKernel<P> for Pchip<P, F> {
    /// The cubic of the first temperature's segment (the cached one, two comparisons). Horner
    /// `((c_3 d + c_2) d + m) d + p` is `p + d(m + d(c_2 + d c_3))` operation for operation
    /// (IEEE addition and multiplication commute exactly).
    #[inline(always)]
    fn candidate_polynomial(
        &self,
        cursor: &mut SegmentCursor<F>,
        first: F,
        range: (F, F),
    ) -> Option<LocalPolynomial<F, P>> {
        let k = self.nodes.segment_from(cursor, first) & (MAX_NODES - 1);
        let tau = self.nodes.tau(k);
        // Below the first node PCHIP is a line, not the first cubic: from `τ_k` on only.
        let (_, hi) = self.nodes.bounds(k);
        let mut coefficients = [[F::ZERO; MAX_DEGREE + 1]; P];
        for j in 0..P {
            coefficients[j][..4].copy_from_slice(&self.coefficients[k][j]);
        }
        Some(LocalPolynomial {
            center: tau,
            scale: F::ONE,
            degree: 3,
            coefficients,
            upper: None,
            valid: valid_interval(range, tau, hi),
        })
    }
}

impl<const P: usize, F: Real> ModelInfo for Pchip<P, F> {
    fn name(&self) -> &'static str {
        "pchip"
    }

    fn flops_per_evaluation(&self) -> usize {
        1 + 6 * P
    }
}
