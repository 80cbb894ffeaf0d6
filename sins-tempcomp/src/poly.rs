//! Least-squares polynomial of degree `d` per parameter (docs/temperature.md §3.4), on the normalised
//! temperature `x = (T − T_c)/T_s`, `T_c = (τ_1 + τ_n)/2`, `T_s = (τ_n − τ_1)/2`; fitted by a
//! QR factorisation of the `n × (d+1)` Vandermonde matrix (faer) and evaluated by Horner's rule
//! (`d` multiply-adds per parameter). `d ≤ n − 2` keeps some smoothing.

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;

use crate::arithmetic::Arithmetic;
use crate::error::{Error, Result};
use crate::model::{
    CHUNK, ChunkKernel, LocalPolynomial, MAX_DEGREE, ModelBasis, ModelInfo, TemperatureModel,
    valid_interval,
};
use crate::real::Real;
use crate::table::NodeTable;

/// A least-squares polynomial fit of `P` parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolynomialFit<const P: usize, F: Real = f64> {
    degree: usize,
    center: F,
    inv_scale: F,
    /// `coefficients[j]\[m\]` multiplies `x^m`.
    coefficients: [[F; MAX_DEGREE + 1]; P],
    basis: ModelBasis<P>,
}

impl<const P: usize> PolynomialFit<P, f64> {
    /// The degree-`degree` fit of the parameters `layout` of `table`.
    pub fn new(table: &NodeTable, layout: &[usize; P], degree: usize) -> Result<Self> {
        let t = table.temperatures_c();
        let n = t.len();
        if degree > MAX_DEGREE || degree.saturating_add(2) > n {
            return Err(Error::InvalidDegree {
                degree,
                needed: degree.saturating_add(2),
                nodes: n,
            });
        }
        let (lo, hi) = table.range_c();
        let center = 0.5 * (lo + hi);
        let scale = 0.5 * (hi - lo);
        let vandermonde = Mat::<f64>::from_fn(n, degree + 1, |k, m| {
            let x = (t[k] - center) / scale;
            (0..m).fold(1.0, |acc, _| acc * x)
        });
        let rhs = Mat::<f64>::from_fn(n, P, |k, j| table.row(k)[layout[j]]);
        let solution = vandermonde.qr().solve_lstsq(&rhs);
        let mut coefficients = [[0.0; MAX_DEGREE + 1]; P];
        for j in 0..P {
            for m in 0..=degree {
                let c = solution[(m, j)];
                if !c.is_finite() {
                    return Err(Error::SingularFit { what: "polynomial" });
                }
                coefficients[j][m] = c;
            }
        }
        Ok(Self {
            degree,
            center,
            inv_scale: 1.0 / scale,
            coefficients,
            basis: ModelBasis::new(table, layout),
        })
    }
}

impl<const P: usize, F: Real> PolynomialFit<P, F> {
    /// The same fit in another scalar type.
    pub fn cast<G: Real>(&self) -> PolynomialFit<P, G> {
        let c = |x: F| G::from_f64(x.to_f64());
        PolynomialFit {
            degree: self.degree,
            center: c(self.center),
            inv_scale: c(self.inv_scale),
            coefficients: self.coefficients.map(|r| r.map(c)),
            basis: self.basis,
        }
    }

    /// The degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    #[inline(always)]
    fn horner(&self, j: usize, x: F, arithmetic: Arithmetic) -> F {
        let c = &self.coefficients[j];
        let mut p = c[self.degree];
        for m in (0..self.degree).rev() {
            p = arithmetic.mul_add(p, x, c[m]);
        }
        p
    }
}

impl<const P: usize, F: Real> TemperatureModel<P> for PolynomialFit<P, F> {
    type Scalar = F;
    type Cursor = ();

    #[inline]
    fn basis(&self) -> &ModelBasis<P> {
        &self.basis
    }

    #[inline(always)]
    fn evaluate(&self, _: &mut (), t: F, out: &mut [F; P]) {
        self.evaluate_with(&mut (), t, out, Arithmetic::Separate);
    }

    #[inline(always)]
    fn evaluate_with(&self, _: &mut (), t: F, out: &mut [F; P], arithmetic: Arithmetic) {
        let x = (t - self.center) * self.inv_scale;
        for j in 0..P {
            out[j] = self.horner(j, x, arithmetic);
        }
    }
}

impl<const P: usize, F: Real> ChunkKernel<P> for PolynomialFit<P, F> {
    #[inline(always)]
    fn evaluate_chunk(
        &self,
        _: &mut (),
        t: &[F],
        out: &mut [[F; CHUNK]; P],
        arithmetic: Arithmetic,
    ) {
        let t = &t[..t.len().min(CHUNK)];
        let (center, inv_scale, degree) = (self.center, self.inv_scale, self.degree);
        for j in 0..P {
            let c = self.coefficients[j];
            for (o, &temp) in out[j][..t.len()].iter_mut().zip(t) {
                let x = (temp - center) * inv_scale;
                let mut p = c[degree];
                for m in (0..degree).rev() {
                    p = arithmetic.mul_add(p, x, c[m]);
                }
                *o = p;
            }
        }
    }

    /// The fit itself, valid over the node range.
    #[inline(always)]
    fn candidate_polynomial(
        &self,
        _: &mut (),
        _: F,
        range: (F, F),
    ) -> Option<LocalPolynomial<F, P>> {
        Some(LocalPolynomial {
            center: self.center,
            scale: self.inv_scale,
            degree: self.degree,
            coefficients: self.coefficients,
            upper: None,
            valid: valid_interval(range, -F::INFINITY, F::INFINITY),
        })
    }
}

impl<const P: usize, F: Real> ModelInfo for PolynomialFit<P, F> {
    fn name(&self) -> &'static str {
        "poly"
    }

    fn flops_per_evaluation(&self) -> usize {
        2 + 2 * self.degree * P
    }
}
