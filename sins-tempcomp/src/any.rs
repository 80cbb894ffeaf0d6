//! Choosing a temperature model at configuration time: an enum that implements the trait by
//! `match`, so the per-sample path stays statically dispatched (no `dyn`).

use crate::arithmetic::Arithmetic;
use crate::compensator::ThermalCompensator;
use crate::error::Result;
use crate::linear::LinearFit;
use crate::model::{
    CHUNK, ChunkKernel, LocalPolynomial, ModelBasis, ModelInfo, ModelVisitor, TemperatureModel,
};
use crate::params::PAPER_LAYOUT;
use crate::pchip::Pchip;
use crate::poly::PolynomialFit;
use crate::pwl::PiecewiseLinear;
use crate::range::OutOfRange;
use crate::rbf::RbfNetwork;
use crate::real::Real;
use crate::segments::SegmentCursor;
use crate::table::NodeTable;

/// Which temperature model to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ModelSpec {
    /// The paper's baseline: a least-squares line (docs/temperature.md §3.4).
    Linear,
    /// The paper's method: piecewise-linear interpolation (docs/temperature.md §3.3).
    PiecewiseLinear,
    /// Least-squares polynomial of the given degree (docs/temperature.md §3.4).
    Polynomial {
        /// The degree (≤ n − 2).
        degree: usize,
    },
    /// Gaussian RBF network with ridge (docs/temperature.md §3.4).
    Rbf,
    /// Monotone cubic Hermite interpolation (beyond the paper).
    Pchip,
}

impl ModelSpec {
    /// The five models compared in the README: linear, PWL, cubic LS, RBF, PCHIP.
    pub const ALL: [ModelSpec; 5] = [
        ModelSpec::Linear,
        ModelSpec::PiecewiseLinear,
        ModelSpec::Polynomial { degree: 3 },
        ModelSpec::Rbf,
        ModelSpec::Pchip,
    ];

    /// The model's short name: `linear`, `pwl`, `poly`, `rbf`, `pchip`.
    pub fn name(&self) -> &'static str {
        match self {
            ModelSpec::Linear => "linear",
            ModelSpec::PiecewiseLinear => "pwl",
            ModelSpec::Polynomial { .. } => "poly",
            ModelSpec::Rbf => "rbf",
            ModelSpec::Pchip => "pchip",
        }
    }

    /// Builds the model of the parameters `layout` of `table`.
    pub fn build<const P: usize>(
        &self,
        table: &NodeTable,
        layout: &[usize; P],
    ) -> Result<AnyModel<P>> {
        Ok(match *self {
            ModelSpec::Linear => AnyModel::Linear(LinearFit::new(table, layout)?),
            ModelSpec::PiecewiseLinear => AnyModel::Pwl(PiecewiseLinear::new(table, layout)?),
            ModelSpec::Polynomial { degree } => {
                AnyModel::Poly(PolynomialFit::new(table, layout, degree)?)
            }
            ModelSpec::Rbf => AnyModel::Rbf(RbfNetwork::new(table, layout)?),
            ModelSpec::Pchip => AnyModel::Pchip(Pchip::new(table, layout)?),
        })
    }
}

impl ModelSpec {
    /// The real-time compensator of the paper's layout ([`crate::PAPER_LAYOUT`]) with this model
    /// fitted on `table`, and `policy` outside the node range.
    pub fn compensator(
        &self,
        table: &NodeTable,
        policy: OutOfRange,
    ) -> Result<ThermalCompensator<AnyModel<9>, 9>> {
        ThermalCompensator::new(self.build(table, &PAPER_LAYOUT)?, policy)
    }
}

/// Any of the temperature models.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyModel<const P: usize, F: Real = f64> {
    /// Linear fit.
    Linear(LinearFit<P, F>),
    /// Piecewise-linear.
    Pwl(PiecewiseLinear<P, F>),
    /// Polynomial least squares.
    Poly(PolynomialFit<P, F>),
    /// RBF network.
    Rbf(RbfNetwork<P, F>),
    /// PCHIP.
    Pchip(Pchip<P, F>),
}

impl<const P: usize, F: Real> AnyModel<P, F> {
    /// The same model in another scalar type.
    pub fn cast<G: Real>(&self) -> AnyModel<P, G> {
        match self {
            AnyModel::Linear(m) => AnyModel::Linear(m.cast()),
            AnyModel::Pwl(m) => AnyModel::Pwl(m.cast()),
            AnyModel::Poly(m) => AnyModel::Poly(m.cast()),
            AnyModel::Rbf(m) => AnyModel::Rbf(m.cast()),
            AnyModel::Pchip(m) => AnyModel::Pchip(m.cast()),
        }
    }
}

impl<const P: usize, F: Real> TemperatureModel<P> for AnyModel<P, F> {
    type Scalar = F;
    type Cursor = SegmentCursor<F>;

    #[inline]
    fn basis(&self) -> &ModelBasis<P> {
        match self {
            AnyModel::Linear(m) => m.basis(),
            AnyModel::Pwl(m) => m.basis(),
            AnyModel::Poly(m) => m.basis(),
            AnyModel::Rbf(m) => m.basis(),
            AnyModel::Pchip(m) => m.basis(),
        }
    }

    #[inline(always)]
    fn evaluate(&self, cursor: &mut SegmentCursor<F>, t: F, out: &mut [F; P]) {
        match self {
            AnyModel::Linear(m) => m.evaluate(&mut (), t, out),
            AnyModel::Pwl(m) => m.evaluate(cursor, t, out),
            AnyModel::Poly(m) => m.evaluate(&mut (), t, out),
            AnyModel::Rbf(m) => m.evaluate(&mut (), t, out),
            AnyModel::Pchip(m) => m.evaluate(cursor, t, out),
        }
    }

    #[inline(always)]
    fn evaluate_with(
        &self,
        cursor: &mut SegmentCursor<F>,
        t: F,
        out: &mut [F; P],
        arithmetic: Arithmetic,
    ) {
        match self {
            AnyModel::Linear(m) => m.evaluate_with(&mut (), t, out, arithmetic),
            AnyModel::Pwl(m) => m.evaluate_with(cursor, t, out, arithmetic),
            AnyModel::Poly(m) => m.evaluate_with(&mut (), t, out, arithmetic),
            AnyModel::Rbf(m) => m.evaluate_with(&mut (), t, out, arithmetic),
            AnyModel::Pchip(m) => m.evaluate_with(cursor, t, out, arithmetic),
        }
    }

    /// The variant's model: one choice per visit, not one per evaluation.
    #[inline(always)]
    fn visit<V: ModelVisitor<P, F>>(&self, cursor: &mut SegmentCursor<F>, visitor: V) -> V::Output {
        match self {
            AnyModel::Linear(m) => visitor.visit(m, &mut ()),
            AnyModel::Pwl(m) => visitor.visit(m, cursor),
            AnyModel::Poly(m) => visitor.visit(m, &mut ()),
            AnyModel::Rbf(m) => visitor.visit(m, &mut ()),
            AnyModel::Pchip(m) => visitor.visit(m, cursor),
        }
    }
}

impl<const P: usize, F: Real> ChunkKernel<P> for AnyModel<P, F> {
    #[inline(always)]
    fn evaluate_chunk(
        &self,
        cursor: &mut SegmentCursor<F>,
        t: &[F],
        out: &mut [[F; CHUNK]; P],
        arithmetic: Arithmetic,
    ) {
        match self {
            AnyModel::Linear(m) => m.evaluate_chunk(&mut (), t, out, arithmetic),
            AnyModel::Pwl(m) => m.evaluate_chunk(cursor, t, out, arithmetic),
            AnyModel::Poly(m) => m.evaluate_chunk(&mut (), t, out, arithmetic),
            AnyModel::Rbf(m) => m.evaluate_chunk(&mut (), t, out, arithmetic),
            AnyModel::Pchip(m) => m.evaluate_chunk(cursor, t, out, arithmetic),
        }
    }

    #[inline(always)]
    fn local_polynomial(
        &self,
        cursor: &mut SegmentCursor<F>,
        t: &[F],
        range: (F, F),
    ) -> Option<LocalPolynomial<F, P>> {
        match self {
            AnyModel::Linear(m) => m.local_polynomial(&mut (), t, range),
            AnyModel::Pwl(m) => m.local_polynomial(cursor, t, range),
            AnyModel::Poly(m) => m.local_polynomial(&mut (), t, range),
            AnyModel::Rbf(m) => m.local_polynomial(&mut (), t, range),
            AnyModel::Pchip(m) => m.local_polynomial(cursor, t, range),
        }
    }

    #[inline(always)]
    fn candidate_polynomial(
        &self,
        cursor: &mut SegmentCursor<F>,
        first: F,
        range: (F, F),
    ) -> Option<LocalPolynomial<F, P>> {
        match self {
            AnyModel::Linear(m) => m.candidate_polynomial(&mut (), first, range),
            AnyModel::Pwl(m) => m.candidate_polynomial(cursor, first, range),
            AnyModel::Poly(m) => m.candidate_polynomial(&mut (), first, range),
            AnyModel::Rbf(m) => m.candidate_polynomial(&mut (), first, range),
            AnyModel::Pchip(m) => m.candidate_polynomial(cursor, first, range),
        }
    }
}

impl<const P: usize, F: Real> ModelInfo for AnyModel<P, F> {
    fn name(&self) -> &'static str {
        match self {
            AnyModel::Linear(m) => m.name(),
            AnyModel::Pwl(m) => m.name(),
            AnyModel::Poly(m) => m.name(),
            AnyModel::Rbf(m) => m.name(),
            AnyModel::Pchip(m) => m.name(),
        }
    }

    fn flops_per_evaluation(&self) -> usize {
        match self {
            AnyModel::Linear(m) => m.flops_per_evaluation(),
            AnyModel::Pwl(m) => m.flops_per_evaluation(),
            AnyModel::Poly(m) => m.flops_per_evaluation(),
            AnyModel::Rbf(m) => m.flops_per_evaluation(),
            AnyModel::Pchip(m) => m.flops_per_evaluation(),
        }
    }
}
