//! The paper's baseline: a least-squares straight line per parameter through the node values
//! (docs/temperature.md §3.4): `p(T) = c_0 + c_1 T`, `c_1 = Σ(τ_k − τ̄)(p_k − p̄) / Σ(τ_k − τ̄)²`,
//! `c_0 = p̄ − c_1 τ̄`, evaluated in the equivalent centred form `p̄ + c_1 (T − τ̄)`.

use crate::arithmetic::Arithmetic;
use crate::error::Result;
use crate::model::{
    CHUNK, ChunkKernel, LocalPolynomial, MAX_DEGREE, ModelBasis, ModelInfo, TemperatureModel,
    valid_interval,
};
use crate::real::Real;
use crate::table::NodeTable;

/// A straight-line fit of `P` parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearFit<const P: usize, F: Real = f64> {
    mean_t: F,
    mean: [F; P],
    slope: [F; P],
    basis: ModelBasis<P>,
}

impl<const P: usize> LinearFit<P, f64> {
    /// The fit of the parameters `layout` of `table`.
    pub fn new(table: &NodeTable, layout: &[usize; P]) -> Result<Self> {
        let t = table.temperatures_c();
        let n = t.len() as f64;
        let mean_t = t.iter().sum::<f64>() / n;
        let sxx: f64 = t.iter().map(|x| (x - mean_t) * (x - mean_t)).sum();
        let mut mean = [0.0; P];
        let mut slope = [0.0; P];
        for (j, &index) in layout.iter().enumerate() {
            let p: f64 = (0..t.len()).map(|k| table.row(k)[index]).sum::<f64>() / n;
            let sxy: f64 = (0..t.len())
                .map(|k| (t[k] - mean_t) * (table.row(k)[index] - p))
                .sum();
            mean[j] = p;
            slope[j] = sxy / sxx;
        }
        Ok(Self {
            mean_t,
            mean,
            slope,
            basis: ModelBasis::new(table, layout),
        })
    }
}

impl<const P: usize, F: Real> LinearFit<P, F> {
    /// The same fit in another scalar type.
    pub fn cast<G: Real>(&self) -> LinearFit<P, G> {
        let c = |x: F| G::from_f64(x.to_f64());
        LinearFit {
            mean_t: c(self.mean_t),
            mean: self.mean.map(c),
            slope: self.slope.map(c),
            basis: self.basis,
        }
    }
}

impl<const P: usize, F: Real> TemperatureModel<P> for LinearFit<P, F> {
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
        let dt = t - self.mean_t;
        for j in 0..P {
            out[j] = arithmetic.mul_add(self.slope[j], dt, self.mean[j]);
        }
    }
}

impl<const P: usize, F: Real> ChunkKernel<P> for LinearFit<P, F> {
    #[inline(always)]
    fn evaluate_chunk(
        &self,
        _: &mut (),
        t: &[F],
        out: &mut [[F; CHUNK]; P],
        arithmetic: Arithmetic,
    ) {
        let t = &t[..t.len().min(CHUNK)];
        let mean_t = self.mean_t;
        for j in 0..P {
            let (mj, sj) = (self.mean[j], self.slope[j]);
            for (o, &x) in out[j][..t.len()].iter_mut().zip(t) {
                *o = arithmetic.mul_add(sj, x - mean_t, mj);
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
        let mut coefficients = [[F::ZERO; MAX_DEGREE + 1]; P];
        for j in 0..P {
            coefficients[j][0] = self.mean[j];
            coefficients[j][1] = self.slope[j];
        }
        Some(LocalPolynomial {
            center: self.mean_t,
            scale: F::ONE,
            degree: 1,
            coefficients,
            upper: None,
            valid: valid_interval(range, -F::INFINITY, F::INFINITY),
        })
    }
}

impl<const P: usize, F: Real> ModelInfo for LinearFit<P, F> {
    fn name(&self) -> &'static str {
        "linear"
    }

    fn flops_per_evaluation(&self) -> usize {
        1 + 2 * P
    }
}
