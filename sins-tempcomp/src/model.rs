//! The traits every temperature model implements, one role each:
//!
//! * [`TemperatureModel`]: evaluation, temperature -> the tabulated parameters, and the
//!   [`ModelBasis`] the model was fitted on (layout, constant parameters, node range), so that a
//!   compensator can be built from the model alone;
//! * [`ChunkKernel`]: the batch path's hooks (a vectorisable chunk evaluation, one polynomial for a
//!   block), with defaults built on evaluation;
//! * [`ModelInfo`]: a name and a cost, for reports.

use crate::arithmetic::Arithmetic;
use crate::params::PARAM_NAMES;
use crate::real::Real;
use crate::table::NodeTable;

/// The highest polynomial degree a model (or a [`LocalPolynomial`]) may have.
pub const MAX_DEGREE: usize = 7;

/// Samples evaluated together by [`ChunkKernel::evaluate_chunk`] (and by the batch path).
pub const CHUNK: usize = 64;

/// A model's parameters over a chunk of temperatures as one polynomial per parameter,
/// `p_j(T) = Σ_m c_jm x^m` with `x = (T − center)·scale`, evaluated by Horner's rule in exactly
/// the operations of the model's own `evaluate` (so the fused batch kernel gives the same bits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalPolynomial<F: Real, const P: usize> {
    /// The expansion point \[°C\].
    pub center: F,
    /// The scale of `x` (1 for piecewise models).
    pub scale: F,
    /// The degree.
    pub degree: usize,
    /// `coefficients[j]\[m\]` multiplies `x^m`.
    pub coefficients: [[F; MAX_DEGREE + 1]; P],
    /// A second piece used from a node on (`T ≥ from`), for a block that straddles one node of a
    /// piecewise model (a temperature crossing, or hovering at, a node).
    pub upper: Option<UpperPiece<F, P>>,
    /// The temperatures the polynomial (with its upper piece) describes, `valid.0 ≤ T < valid.1`
    /// \[°C\], inside the node range ([`valid_interval`]). The fused batch loop checks every
    /// temperature of its block against it and hands a block with any other temperature (or a
    /// NaN) to [`ChunkKernel::local_polynomial`] or the general path.
    pub valid: (F, F),
}

/// The second piece of a [`LocalPolynomial`] (same degree and scale).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpperPiece<F: Real, const P: usize> {
    /// The node from which this piece applies \[°C\].
    pub from: F,
    /// Its expansion point \[°C\].
    pub center: F,
    /// Its coefficients.
    pub coefficients: [[F; MAX_DEGREE + 1]; P],
}

impl<F: Real, const P: usize> LocalPolynomial<F, P> {
    /// True when every parameter of `params` is provably positive at every temperature of
    /// [`Self::valid`], on each piece: its constant term `c₀ > 0` and `c₀ − Σ_{m≥1} |c_m| x̄^m ≥ c₀/2`, with `x̄` the
    /// largest `|(T − center)·scale|` over `valid` (docs/temperature.md §3.5.3). The margin of
    /// half the value is far above the few ulps by which Horner's rule can miss the exact
    /// polynomial, so the evaluated parameter is positive too. The fused batch loop divides by
    /// the accelerometer scale factors without a per-sample sign test when this holds for all
    /// three. False for NaN coefficients, an unbounded interval or a parameter past `P`.
    pub fn positive_on_valid(&self, params: core::ops::Range<usize>) -> bool {
        let (lo, hi) = (self.valid.0.to_f64(), self.valid.1.to_f64());
        if !(lo.is_finite() && hi.is_finite() && params.end <= P) {
            return false;
        }
        let scale = self.scale.to_f64().abs();
        let degree = self.degree.min(MAX_DEGREE);
        let bounded = |center: F, c: &[[F; MAX_DEGREE + 1]; P]| {
            let center = center.to_f64();
            let x_max = (lo - center).abs().max((hi - center).abs()) * scale;
            params.clone().all(|j| {
                let c0 = c[j][0].to_f64();
                let (mut spread, mut power) = (0.0, 1.0);
                for m in 1..=degree {
                    power *= x_max;
                    spread += c[j][m].to_f64().abs() * power;
                }
                c0 > 0.0 && c0 - spread >= 0.5 * c0
            })
        };
        bounded(self.center, &self.coefficients)
            && self
                .upper
                .is_none_or(|u| bounded(u.center, &u.coefficients))
    }
}

/// What a model knows of the table it was fitted on: which parameters it evaluates (the layout,
/// indices into the 24 of [`sins_model::ImuModel::params`]), every parameter's mean over the
/// nodes (the value of the constant ones), and the node range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelBasis<const P: usize> {
    /// The evaluated parameters, in output order.
    pub layout: [usize; P],
    /// All 24 parameters at their node means.
    pub constants: [f64; 24],
    /// The node range `[τ_1, τ_n]` \[°C\].
    pub range_c: (f64, f64),
}

impl<const P: usize> ModelBasis<P> {
    /// The basis of a model of `layout` fitted on `table`.
    pub fn new(table: &NodeTable, layout: &[usize; P]) -> Self {
        let n = table.len() as f64;
        Self {
            layout: *layout,
            constants: core::array::from_fn(|i| {
                (0..table.len()).map(|k| table.row(k)[i]).sum::<f64>() / n
            }),
            range_c: table.range_c(),
        }
    }

    /// The name of output `j` (for example `"accel b_x"`).
    pub fn parameter_name(&self, j: usize) -> &'static str {
        PARAM_NAMES[self.layout[j] % 24]
    }
}

/// A temperature model: temperature -> the `P` tabulated parameters, in the order of the layout
/// it was built with (for example [`crate::PAPER_LAYOUT`]).
///
/// Evaluation takes `&self` and a caller-owned [`Self::Cursor`] (the cached table segment for
/// piecewise models), so one model can serve several temperature streams (one per sensor) and
/// never allocates or panics. The temperature given has already passed the out-of-range policy
/// ([`crate::RangeGuard`]); a NaN temperature must give NaN parameters, never a finite number.
pub trait TemperatureModel<const P: usize> {
    /// The scalar type (`f64`, or `f32` for the batch path).
    type Scalar: Real;
    /// Per-stream evaluation state.
    type Cursor: Copy + Default + core::fmt::Debug;

    /// The layout, constants and node range the model was fitted on.
    fn basis(&self) -> &ModelBasis<P>;

    /// The parameters at temperature `t_c`.
    fn evaluate(&self, cursor: &mut Self::Cursor, t_c: Self::Scalar, out: &mut [Self::Scalar; P]);

    /// [`Self::evaluate`] with the multiply-adds of `arithmetic` (docs/temperature.md §3.5.2):
    /// a polynomial model's Horner steps fuse under [`Arithmetic::Fused`]; the default (a model
    /// that is not a polynomial in `t`) ignores it.
    #[inline(always)]
    fn evaluate_with(
        &self,
        cursor: &mut Self::Cursor,
        t_c: Self::Scalar,
        out: &mut [Self::Scalar; P],
        arithmetic: Arithmetic,
    ) {
        let _ = arithmetic;
        self.evaluate(cursor, t_c, out);
    }

    /// Runs `visitor` on the concrete model behind this one, with its cursor: the model itself,
    /// or for an [`crate::AnyModel`] its variant. A computation visited once per sample is
    /// compiled for each concrete model, with no choice between models inside it (the
    /// per-sample path: docs/temperature.md §3.5.1).
    #[inline(always)]
    fn visit<V: ModelVisitor<P, Self::Scalar>>(
        &self,
        cursor: &mut Self::Cursor,
        visitor: V,
    ) -> V::Output
    where
        Self: Sized,
    {
        visitor.visit(self, cursor)
    }
}

/// A computation over a concrete [`TemperatureModel`] ([`TemperatureModel::visit`]).
pub trait ModelVisitor<const P: usize, F: Real> {
    /// What the computation gives.
    type Output;
    /// The computation with `model` and its `cursor`.
    fn visit<M: TemperatureModel<P, Scalar = F>>(
        self,
        model: &M,
        cursor: &mut M::Cursor,
    ) -> Self::Output;
}

/// The batch path's hooks. The defaults are correct for any model; models override them with
/// forms the compiler can vectorise, which must give the same bits as
/// [`TemperatureModel::evaluate`].
pub trait ChunkKernel<const P: usize>: TemperatureModel<P> {
    /// The parameters at up to [`CHUNK`] temperatures, written as `out[j][i]` (parameter `j`,
    /// sample `i`). The default calls [`TemperatureModel::evaluate`] per sample.
    #[inline(always)]
    fn evaluate_chunk(
        &self,
        cursor: &mut Self::Cursor,
        t_c: &[Self::Scalar],
        out: &mut [[Self::Scalar; CHUNK]; P],
        arithmetic: Arithmetic,
    ) {
        let mut one = [Self::Scalar::ZERO; P];
        for (i, &t) in t_c.iter().enumerate().take(CHUNK) {
            self.evaluate_with(cursor, t, &mut one, arithmetic);
            for j in 0..P {
                out[j][i] = one[j];
            }
        }
    }

    /// When every temperature of `t_c` is inside the node range `range_c` (`lo ≤ t ≤ hi`, so no
    /// NaN) and is described by one polynomial — one segment of a piecewise model, or a global
    /// fit — that polynomial, with the cursor left where `evaluate` would leave it after the last
    /// sample. `None` sends the batch through the general chunk path. The default is
    /// [`Self::candidate_polynomial`] for the first temperature, checked against every one in a
    /// single pass (the range and the piece at once); a piecewise model that can also span two
    /// pieces (a node crossing) overrides it.
    #[inline(always)]
    fn local_polynomial(
        &self,
        cursor: &mut Self::Cursor,
        t_c: &[Self::Scalar],
        range_c: (Self::Scalar, Self::Scalar),
    ) -> Option<LocalPolynomial<Self::Scalar, P>> {
        let &first = t_c.first()?;
        let poly = self.candidate_polynomial(cursor, first, range_c)?;
        all_within(t_c, range_c, poly.valid.0, poly.valid.1).then_some(poly)
    }

    /// The polynomial a block that starts at `first_c` most likely lies on (the segment of
    /// `first_c`, with the cursor moved there, or a global fit), without looking at the rest of
    /// the block: its [`LocalPolynomial::valid`] interval is what the fused loop checks, as it
    /// goes, instead of a separate pass over the temperatures. A block that leaves it is redone
    /// through [`Self::local_polynomial`]. `None` (the default): no fused path, unless
    /// [`Self::local_polynomial`] is overridden.
    #[inline(always)]
    fn candidate_polynomial(
        &self,
        cursor: &mut Self::Cursor,
        first_c: Self::Scalar,
        range_c: (Self::Scalar, Self::Scalar),
    ) -> Option<LocalPolynomial<Self::Scalar, P>> {
        let _ = (cursor, first_c, range_c);
        None
    }
}

/// The half-open interval `[lo, hi)` of the temperatures that are both in the node range
/// `[range.0, range.1]` (closed) and in `[from, below)`.
#[inline(always)]
pub fn valid_interval<F: Real>(range: (F, F), from: F, below: F) -> (F, F) {
    let lo = if from > range.0 { from } else { range.0 };
    let top = range.1.next_up();
    (lo, if below < top { below } else { top })
}

/// True when every `t` is in `[lo, hi]` and in `[from, below)` (false for NaN): one pass, with
/// a count the compiler vectorises in the lanes of `F` (and-ing booleans it does not).
#[inline(always)]
pub(crate) fn all_within<F: Real>(t: &[F], (lo, hi): (F, F), from: F, below: F) -> bool {
    let inside = t
        .iter()
        .map(|&x| F::count((x >= lo) & (x <= hi) & (x >= from) & (x < below)))
        .fold(F::Count::default(), |a, b| a + b);
    inside == F::count_of(t.len())
}

/// A model's name and cost, for comparison reports.
pub trait ModelInfo {
    /// A short name (`"pwl"`, `"linear"`, …).
    fn name(&self) -> &'static str;

    /// Floating-point operations per evaluation, counted as in docs/temperature.md §3.5 (an `exp` counts one).
    fn flops_per_evaluation(&self) -> usize;
}
