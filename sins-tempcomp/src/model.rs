//! The trait every temperature model implements.

use crate::poly::MAX_DEGREE;
use crate::real::Real;

/// Samples evaluated together by [`TemperatureModel::evaluate_chunk`] (and by the batch path).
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

    /// A short name (`"pwl"`, `"linear"`, …).
    fn name(&self) -> &'static str;

    /// The node range `[τ_1, τ_n]` \[°C\].
    fn node_range_c(&self) -> (f64, f64);

    /// The parameters at temperature `t_c`.
    fn evaluate(&self, cursor: &mut Self::Cursor, t_c: Self::Scalar, out: &mut [Self::Scalar; P]);

    /// The parameters at up to [`CHUNK`] temperatures, written as `out[j][i]` (parameter `j`,
    /// sample `i`). The default calls [`Self::evaluate`] per sample; models override it with a
    /// form the compiler can vectorise. Must give the same bits as `evaluate`.
    #[inline(always)]
    fn evaluate_chunk(
        &self,
        cursor: &mut Self::Cursor,
        t_c: &[Self::Scalar],
        out: &mut [[Self::Scalar; CHUNK]; P],
    ) {
        let mut one = [Self::Scalar::ZERO; P];
        for (i, &t) in t_c.iter().enumerate().take(CHUNK) {
            self.evaluate(cursor, t, &mut one);
            for j in 0..P {
                out[j][i] = one[j];
            }
        }
    }

    /// When every temperature of `t_c` (already inside the node range) is described by one
    /// polynomial — one segment of a piecewise model, or a global fit — that polynomial, with the
    /// cursor left where `evaluate` would leave it after the last sample. `None` (the default)
    /// sends the batch through the general chunk path.
    #[inline(always)]
    fn local_polynomial(
        &self,
        cursor: &mut Self::Cursor,
        t_c: &[Self::Scalar],
    ) -> Option<LocalPolynomial<Self::Scalar, P>> {
        let _ = (cursor, t_c);
        None
    }

    /// Floating-point operations per evaluation, counted as in SPEC §3.5 (an `exp` counts one),
    /// for the cost comparison.
    fn flops_per_evaluation(&self) -> usize;
}
