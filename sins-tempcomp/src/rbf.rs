//! A Gaussian radial-basis-function network per parameter (docs/temperature.md §3.4):
//! `p(T) = w_0 + Σ_j w_j exp(−(T − τ_j)²/(2σ²))`, with `σ` the mean node spacing, `w_0 = p̄`, and
//! the weights from the ridge system `(Φ + λI) w = p − w_0`,
//! `Φ_kj = exp(−(τ_k − τ_j)²/(2σ²))` (λ = 0 interpolates exactly; the default 1e-6 keeps the
//! solve stable).
//!
//! The `n` exponentials depend only on `T`, so one evaluation costs `n` exponentials shared by all
//! parameters plus `n` multiply-adds per parameter (docs/temperature.md §3.5 counts `n` per parameter).

use faer::Mat;
use faer::linalg::solvers::Solve;

use crate::error::{Error, Result};
use crate::model::{ChunkKernel, ModelBasis, ModelInfo, TemperatureModel};
use crate::real::Real;
use crate::table::{MAX_NODES, NodeTable};

/// The default ridge λ.
pub const DEFAULT_RIDGE: f64 = 1e-6;

/// A Gaussian RBF network of `P` parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RbfNetwork<const P: usize, F: Real = f64> {
    n: usize,
    centers: [F; MAX_NODES],
    /// `−1/(2σ²)`.
    neg_inv_two_sigma2: F,
    w0: [F; P],
    weights: [[F; MAX_NODES]; P],
    basis: ModelBasis<P>,
}

impl<const P: usize> RbfNetwork<P, f64> {
    /// The network for the parameters `layout` of `table`, with `σ` = mean node spacing and
    /// ridge [`DEFAULT_RIDGE`].
    pub fn new(table: &NodeTable, layout: &[usize; P]) -> Result<Self> {
        let (lo, hi) = table.range_c();
        Self::with(
            table,
            layout,
            (hi - lo) / (table.len() - 1) as f64,
            DEFAULT_RIDGE,
        )
    }

    /// The network with an explicit width `sigma_c` \[°C\] and ridge `lambda`.
    pub fn with(table: &NodeTable, layout: &[usize; P], sigma_c: f64, lambda: f64) -> Result<Self> {
        if !(sigma_c.is_finite() && sigma_c > 0.0) {
            return Err(Error::InvalidRbf {
                what: "width",
                value: sigma_c,
            });
        }
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(Error::InvalidRbf {
                what: "ridge",
                value: lambda,
            });
        }
        let t = table.temperatures_c();
        let n = t.len();
        let a = -1.0 / (2.0 * sigma_c * sigma_c);
        let phi = Mat::<f64>::from_fn(n, n, |k, j| {
            let d = t[k] - t[j];
            sins_model::math::exp(a * d * d) + if k == j { lambda } else { 0.0 }
        });
        let mut w0 = [0.0; P];
        for (j, &index) in layout.iter().enumerate() {
            w0[j] = (0..n).map(|k| table.row(k)[index]).sum::<f64>() / n as f64;
        }
        let rhs = Mat::<f64>::from_fn(n, P, |k, j| table.row(k)[layout[j]] - w0[j]);
        let solution = phi.partial_piv_lu().solve(&rhs);
        let mut weights = [[0.0; MAX_NODES]; P];
        let mut centers = [0.0; MAX_NODES];
        centers[..n].copy_from_slice(t);
        for j in 0..P {
            for k in 0..n {
                let w = solution[(k, j)];
                if !w.is_finite() {
                    return Err(Error::SingularFit { what: "RBF" });
                }
                weights[j][k] = w;
            }
        }
        Ok(Self {
            n,
            centers,
            neg_inv_two_sigma2: a,
            w0,
            weights,
            basis: ModelBasis::new(table, layout),
        })
    }
}

impl<const P: usize, F: Real> RbfNetwork<P, F> {
    /// The same network in another scalar type.
    pub fn cast<G: Real>(&self) -> RbfNetwork<P, G> {
        let c = |x: F| G::from_f64(x.to_f64());
        RbfNetwork {
            n: self.n,
            centers: self.centers.map(c),
            neg_inv_two_sigma2: c(self.neg_inv_two_sigma2),
            w0: self.w0.map(c),
            weights: self.weights.map(|r| r.map(c)),
            basis: self.basis,
        }
    }
}

impl<const P: usize, F: Real> TemperatureModel<P> for RbfNetwork<P, F> {
    type Scalar = F;
    type Cursor = ();

    #[inline]
    fn basis(&self) -> &ModelBasis<P> {
        &self.basis
    }

    #[inline]
    fn evaluate(&self, _: &mut (), t: F, out: &mut [F; P]) {
        let mut phi = [F::ZERO; MAX_NODES];
        for k in 0..self.n {
            let d = t - self.centers[k];
            phi[k] = (self.neg_inv_two_sigma2 * d * d).exp();
        }
        for j in 0..P {
            let mut p = self.w0[j];
            for k in 0..self.n {
                p = p + self.weights[j][k] * phi[k];
            }
            out[j] = p;
        }
    }
}

impl<const P: usize, F: Real> ChunkKernel<P> for RbfNetwork<P, F> {}

impl<const P: usize, F: Real> ModelInfo for RbfNetwork<P, F> {
    fn name(&self) -> &'static str {
        "rbf"
    }

    fn flops_per_evaluation(&self) -> usize {
        4 * self.n + 2 * self.n * P
    }
}
