//! The triad error model `y = S (I + E) x + b` (docs/error-model.md §1).
//!
//! For each axis `i`: `y_i = S_i (x_i + Σ_{j≠i} E_ij x_j) + b_i`, i.e.
//! `y = K x + b` with `K = S (I + E)`, `S = diag(S_x, S_y, S_z)` and `E` zero-diagonal.
//!
//! * `x` is the true input in the fixture (body) frame: angular rate [rad/s] for gyros, specific
//!   force [m/s²] for accelerometers.
//! * `y` is the output in output units (SI after the nominal pulse weight, docs/error-model.md §1.3), so `S ≈ 1`.
//! * `E_ij` is a small angle \[rad\]: the input axis of sensor `i` leans toward `+j` when
//!   `E_ij > 0`. Row `i` of `E` belongs to sensor `i`.
//! * The bias `b` sits outside the scale factor, in output units; the input-referred bias (drift)
//!   is `b_i / S_i` ([`TriadModel::input_referred_bias`]).
//!
//! For increments over `Δt` the bias integrates: `ΔN = K Δθ + b Δt`; compensation inverts it,
//! `Δθ̂ = K⁻¹ (ΔN - b Δt)` (docs/error-model.md §1.4), with `K⁻¹` precomputed at construction.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result, check_finite};
use crate::sample::SampleKind;

/// The 12 parameters of one sensor triad: scale factors, misalignments and biases.
///
/// Construction validates: every value finite, every scale factor in
/// [`TriadModel::SCALE_RANGE`], misalignments within [`TriadModel::MAX_MISALIGNMENT_RAD`],
/// biases within [`TriadModel::MAX_BIAS_PER_SCALE`] times the scale, a zero diagonal in `E`, and
/// `K = S(I+E)` invertible with a 1-norm condition number at most
/// [`TriadModel::CONDITION_LIMIT`]. A `TriadModel` that exists is therefore always usable.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use sins_model::TriadModel;
/// use sins_model::units::{ARCSEC, DEG_PER_H, PPM};
/// let e = Matrix3::new(0.0, 10.0, -5.0, 8.0, 0.0, 12.0, -6.0, 4.0, 0.0) * ARCSEC;
/// let s = Vector3::new(1.0 + 20.0 * PPM, 1.0 - 15.0 * PPM, 1.0 + 10.0 * PPM);
/// let b = Vector3::new(0.010, -0.008, 0.012) * DEG_PER_H;
/// let gyro = TriadModel::new(s, e, b)?;
/// let omega = Vector3::new(0.1, -0.2, 0.3);
/// let back = gyro.compensate_rate(&gyro.measure_rate(&omega));
/// assert!((back - omega).norm() < 1e-16);
/// # Ok::<(), sins_model::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriadModel {
    scale: Vector3<f64>,
    misalignment: Matrix3<f64>,
    bias: Vector3<f64>,
    k: Matrix3<f64>,
    k_inv: Matrix3<f64>,
}

/// Names of the 12 parameters in the order of [`TriadModel::params`].
pub const TRIAD_PARAM_NAMES: [&str; 12] = [
    "S_x", "S_y", "S_z", "E_xy", "E_xz", "E_yx", "E_yz", "E_zx", "E_zy", "b_x", "b_y", "b_z",
];

/// The off-diagonal positions `(i, j)` of `E` in parameter order: xy, xz, yx, yz, zx, zy.
pub const OFF_DIAGONAL: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)];

impl TriadModel {
    /// The largest accepted 1-norm condition number `‖K‖₁ ‖K⁻¹‖₁`. A real triad has `K` within a
    /// percent of a positive diagonal; a condition number above 1e6 means a broken fit or a
    /// wrong unit (for example mixing pulse and SI scale factors between axes by 1e6).
    pub const CONDITION_LIMIT: f64 = 1e6;

    /// The accepted range of a scale factor (output units per input unit). After the nominal
    /// pulse weight (docs/error-model.md §1.3) `S` is within a percent of 1; a pulse-domain scale is at most
    /// about 2e6 counts per rad (0.1″ pulses). Beyond `[1e-8, 1e8]` a value is a unit error or a
    /// corrupted file, and compensating with it would turn every sample into (nearly) zero.
    pub const SCALE_RANGE: (f64, f64) = (1e-8, 1e8);

    /// The largest accepted misalignment angle \[rad\] (0.5 rad ≈ 29°): a misalignment is a small
    /// angle; a larger one is a mounting rotation, which belongs in the body frame, not here.
    pub const MAX_MISALIGNMENT_RAD: f64 = 0.5;

    /// The largest accepted bias, as a multiple of the axis' scale factor (input units per
    /// second): 1e3 rad/s or 1e3 m/s² of input-referred bias is not a sensor.
    pub const MAX_BIAS_PER_SCALE: f64 = 1e3;

    /// A triad from its scale factors `S` (dimensionless or output units per input unit),
    /// misalignment `E` [rad, zero diagonal, row i = sensor i] and bias `b` [output units].
    pub fn new(
        scale: Vector3<f64>,
        misalignment: Matrix3<f64>,
        bias: Vector3<f64>,
    ) -> Result<Self> {
        check_finite("scale factor", scale.iter())?;
        check_finite("misalignment", misalignment.transpose().iter())?;
        check_finite("bias", bias.iter())?;
        for axis in 0..3 {
            if scale[axis] <= 0.0 {
                return Err(Error::NonPositiveScale {
                    axis,
                    value: scale[axis],
                });
            }
            let d = misalignment[(axis, axis)];
            if d != 0.0 {
                return Err(Error::NonZeroMisalignmentDiagonal { axis, value: d });
            }
        }
        for (i, &s) in scale.iter().enumerate() {
            if !(Self::SCALE_RANGE.0..=Self::SCALE_RANGE.1).contains(&s) {
                return Err(Error::OutOfRange {
                    what: "scale factor",
                    index: i,
                    value: s,
                    range: Self::SCALE_RANGE,
                });
            }
        }
        for (i, &e) in misalignment.transpose().iter().enumerate() {
            if e.abs() > Self::MAX_MISALIGNMENT_RAD {
                return Err(Error::OutOfRange {
                    what: "misalignment [rad]",
                    index: i,
                    value: e,
                    range: (-Self::MAX_MISALIGNMENT_RAD, Self::MAX_MISALIGNMENT_RAD),
                });
            }
        }
        for (i, &b) in bias.iter().enumerate() {
            let limit = Self::MAX_BIAS_PER_SCALE * scale[i];
            if b.abs() > limit {
                return Err(Error::OutOfRange {
                    what: "bias (output units)",
                    index: i,
                    value: b,
                    range: (-limit, limit),
                });
            }
        }
        let k = Matrix3::from_diagonal(&scale) * (Matrix3::identity() + misalignment);
        let k_inv = k.try_inverse().ok_or(Error::IllConditioned {
            condition: f64::INFINITY,
            limit: Self::CONDITION_LIMIT,
        })?;
        let condition = one_norm(&k) * one_norm(&k_inv);
        if condition.is_nan() || condition > Self::CONDITION_LIMIT {
            return Err(Error::IllConditioned {
                condition,
                limit: Self::CONDITION_LIMIT,
            });
        }
        Ok(Self {
            scale,
            misalignment,
            bias,
            k,
            k_inv,
        })
    }

    /// The error-free triad: `S = 1`, `E = 0`, `b = 0`.
    pub fn ideal() -> Self {
        let i = Matrix3::identity();
        Self {
            scale: Vector3::repeat(1.0),
            misalignment: Matrix3::zeros(),
            bias: Vector3::zeros(),
            k: i,
            k_inv: i,
        }
    }

    /// Decomposes a fitted `K` into `S` and `E` (docs/error-model.md §1.5): `S_i = K_ii`, `E_ij = K_ij / K_ii`.
    /// The decomposition is exact and unique because `E` has a zero diagonal.
    pub fn from_k(k: &Matrix3<f64>, bias: Vector3<f64>) -> Result<Self> {
        check_finite("K", k.transpose().iter())?;
        let scale = k.diagonal();
        for axis in 0..3 {
            if scale[axis] <= 0.0 {
                return Err(Error::NonPositiveScale {
                    axis,
                    value: scale[axis],
                });
            }
        }
        let mut e = Matrix3::zeros();
        for (i, j) in OFF_DIAGONAL {
            e[(i, j)] = k[(i, j)] / k[(i, i)];
        }
        Self::new(scale, e, bias)
    }

    /// From the 12-parameter vector in the order of [`TRIAD_PARAM_NAMES`]:
    /// `[S_x, S_y, S_z, E_xy, E_xz, E_yx, E_yz, E_zx, E_zy, b_x, b_y, b_z]`.
    pub fn from_params(p: &[f64; 12]) -> Result<Self> {
        let mut e = Matrix3::zeros();
        for (n, (i, j)) in OFF_DIAGONAL.into_iter().enumerate() {
            e[(i, j)] = p[3 + n];
        }
        Self::new(
            Vector3::new(p[0], p[1], p[2]),
            e,
            Vector3::new(p[9], p[10], p[11]),
        )
    }

    /// The 12-parameter vector in the order of [`TRIAD_PARAM_NAMES`].
    pub fn params(&self) -> [f64; 12] {
        let mut p = [0.0; 12];
        p[..3].copy_from_slice(self.scale.as_slice());
        for (n, (i, j)) in OFF_DIAGONAL.into_iter().enumerate() {
            p[3 + n] = self.misalignment[(i, j)];
        }
        p[9..].copy_from_slice(self.bias.as_slice());
        p
    }

    /// The triad of `y = self(inner(x))`: `K = K_self K_inner`, `b = K_self b_inner + b_self`
    /// (a model of the residual errors of data already described by `self`, see
    /// [`crate::Corrected`]). Validated like any other triad.
    pub fn compose(&self, inner: &TriadModel) -> Result<Self> {
        Self::from_k(&(self.k * inner.k), self.k * inner.bias + self.bias)
    }

    /// The same triad with another bias (validated).
    pub fn with_bias(&self, bias: Vector3<f64>) -> Result<Self> {
        Self::new(self.scale, self.misalignment, bias)
    }

    /// The same triad with other scale factors (validated).
    pub fn with_scale(&self, scale: Vector3<f64>) -> Result<Self> {
        Self::new(scale, self.misalignment, self.bias)
    }

    /// Scale factors `S` (diagonal).
    #[inline]
    pub fn scale(&self) -> &Vector3<f64> {
        &self.scale
    }
    /// Misalignment `E` \[rad\], zero diagonal, row i = sensor i.
    #[inline]
    pub fn misalignment(&self) -> &Matrix3<f64> {
        &self.misalignment
    }
    /// Bias `b` in output units.
    #[inline]
    pub fn bias(&self) -> &Vector3<f64> {
        &self.bias
    }
    /// `K = S (I + E)`.
    #[inline]
    pub fn k(&self) -> &Matrix3<f64> {
        &self.k
    }
    /// `K⁻¹`, precomputed.
    #[inline]
    pub fn k_inv(&self) -> &Matrix3<f64> {
        &self.k_inv
    }
    /// Input-referred bias `b_i / S_i` (the drift, in input units).
    #[inline]
    pub fn input_referred_bias(&self) -> Vector3<f64> {
        self.bias.component_div(&self.scale)
    }
    /// The 1-norm condition number of `K`.
    pub fn condition_number(&self) -> f64 {
        one_norm(&self.k) * one_norm(&self.k_inv)
    }
    /// The symmetric part of `E` (non-orthogonality of the sensor axes, docs/error-model.md §1.5 \[O\]).
    pub fn non_orthogonality(&self) -> Matrix3<f64> {
        (self.misalignment + self.misalignment.transpose()) * 0.5
    }
    /// The antisymmetric part of `E` (a small rotation of the triad relative to the fixture).
    pub fn triad_rotation(&self) -> Matrix3<f64> {
        (self.misalignment - self.misalignment.transpose()) * 0.5
    }

    /// Forward model for a rate: `y = K x + b`.
    #[inline]
    pub fn measure_rate(&self, input: &Vector3<f64>) -> Vector3<f64> {
        self.k * input + self.bias
    }
    /// Compensation of a rate: `x̂ = K⁻¹ (y - b)`.
    #[inline]
    pub fn compensate_rate(&self, output: &Vector3<f64>) -> Vector3<f64> {
        self.k_inv * (output - self.bias)
    }
    /// Forward model for an increment over `dt_s`: `ΔN = K Δx + b Δt`.
    #[inline]
    pub fn measure_increment(&self, input: &Vector3<f64>, dt_s: f64) -> Vector3<f64> {
        self.k * input + self.bias * dt_s
    }
    /// Compensation of an increment over `dt_s`: `Δx̂ = K⁻¹ (ΔN - b Δt)`.
    #[inline]
    pub fn compensate_increment(&self, output: &Vector3<f64>, dt_s: f64) -> Vector3<f64> {
        self.k_inv * (output - self.bias * dt_s)
    }
    /// Forward model for either sample kind over an interval of `interval_s`.
    #[inline]
    pub fn measure<K: SampleKind>(&self, input: &Vector3<f64>, interval_s: f64) -> Vector3<f64> {
        self.k * input + self.bias * K::bias_weight(interval_s)
    }
    /// Compensation for either sample kind over an interval of `interval_s`.
    #[inline]
    pub fn compensate<K: SampleKind>(
        &self,
        output: &Vector3<f64>,
        interval_s: f64,
    ) -> Vector3<f64> {
        self.k_inv * (output - self.bias * K::bias_weight(interval_s))
    }
}

impl Default for TriadModel {
    fn default() -> Self {
        Self::ideal()
    }
}

/// The induced 1-norm (largest absolute column sum); NaN when any entry is NaN (`f64::max`
/// would drop it).
fn one_norm(m: &Matrix3<f64>) -> f64 {
    (0..3)
        .map(|j| m.column(j).abs().sum())
        .fold(0.0, |a: f64, b: f64| {
            if a.is_nan() || b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        })
}
