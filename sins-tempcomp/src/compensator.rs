//! The real-time compensator (docs/temperature.md §3.5).
//!
//! Per sample with increments `(ΔN_g, ΔN_a)` over `Δt` (or rates, with `Δt → 1` for the bias)
//! and temperature `T`:
//!
//! 1. `T` passes the out-of-range policy ([`RangeGuard`]); flags are raised.
//! 2. The temperature model gives `G_b(T)`, `A_b(T)`, `S_a(T)` (the paper's layout).
//! 3. `Δθ̂ = K_g⁻¹ (ΔN_g − G_b(T) Δt)` with `K_g⁻¹ = [S_g(I+E)]⁻¹` precomputed.
//! 4. `Δv̂ = (I+M)⁻¹ diag(1/S_a(T)) (ΔN_a − A_b(T) Δt)` with `(I+M)⁻¹` precomputed.
//!
//! That is the fast path: 1 subtraction and 9 multiply-adds for the parameters, 29 multiplies
//! and multiply-adds and 2 divisions for the compensation (`1/S_x`, `1/S_y` share one). With any
//! other layout (tabulated misalignments or gyro scale factors) the general path rebuilds both
//! `K` matrices and inverts them per sample.
//!
//! A sample carries one IMU temperature or one per sensor: with per-sensor temperatures each
//! parameter is evaluated at its own sensor's temperature (a cursor per sensor). A NaN or missing
//! temperature, or a non-finite input, is flagged and gives a NaN output, never a finite wrong
//! number. Nothing here allocates or panics.

use core::marker::PhantomData;

use sins_model::{
    Celsius, Compensated, CompensationFlags, Compensator, ImuSample, SampleKind, SensorTemperature,
    TriadModel,
};

use crate::arithmetic::{Arithmetic, FusedOps, Ops, SeparateOps};
use crate::batch::BatchLoops;
use crate::error::Result;
use crate::model::{ChunkKernel, ModelVisitor, TemperatureModel};
use crate::params::{PAPER_LAYOUT, PARAM_SENSOR};
use crate::range::{OutOfRange, RangeGuard};
use crate::real::Real;

/// A 3×3 matrix in the compensator's scalar type, row-major.
pub(crate) type M3<F> = [[F; 3]; 3];

/// `m v`, each row `m₀v₀ + m₁v₁ + m₂v₂` summed left to right (the first product rounded, the
/// next two fused with the sum under [`FusedOps`]).
#[inline(always)]
pub(crate) fn mat_vec<F: Real, O: Ops>(m: &M3<F>, v: [F; 3]) -> [F; 3] {
    let row = |r: &[F; 3]| O::fma(r[2], v[2], O::fma(r[1], v[1], r[0] * v[0]));
    [row(&m[0]), row(&m[1]), row(&m[2])]
}

/// The longest interval a sample may have \[s\] (one hour): a longer one, or one that is not
/// positive, is flagged [`CompensationFlags::BAD_INTERVAL`] (it is not an IMU sample; in the
/// batch path the bias weight of an increment is its interval).
pub const MAX_INTERVAL_S: f64 = 3600.0;

/// The fast-path compensation of one sample: `v = [G_b(3), A_b(3), S_a(3)]`, `w` the bias weight
/// (`Δt` for increments, 1 for rates).
///
/// Each accelerometer component is divided by its own scale factor (one correctly rounded
/// division each). A scale factor that is not positive (a wild extrapolation) makes the whole
/// accelerometer output NaN, which [`sample_flags`] reports as
/// [`CompensationFlags::INVALID_PARAMETERS`].
#[inline(always)]
pub(crate) fn fast_kernel<F: Real, O: Ops>(
    kg_inv: &M3<F>,
    m_inv: &M3<F>,
    v: [F; 9],
    gyro: [F; 3],
    accel: [F; 3],
    w: F,
) -> ([F; 3], [F; 3]) {
    let [g0, g1, g2, a0, a1, a2, sx, sy, sz] = v;
    (
        gyro_kernel::<F, O>(kg_inv, [g0, g1, g2], gyro, w),
        accel_kernel::<F, O>(m_inv, [a0, a1, a2, sx, sy, sz], accel, w),
    )
}

/// `x − b w` as `(−b) w + x`: the same bits as the subtraction when not fused.
#[inline(always)]
fn less_bias<F: Real, O: Ops>(x: F, b: F, w: F) -> F {
    O::fma(-b, w, x)
}

/// The gyro half of [`fast_kernel`]: `K_g⁻¹ (ΔN_g − G_b w)`.
#[inline(always)]
pub(crate) fn gyro_kernel<F: Real, O: Ops>(
    kg_inv: &M3<F>,
    bias: [F; 3],
    gyro: [F; 3],
    w: F,
) -> [F; 3] {
    mat_vec::<F, O>(kg_inv, gyro_unbiased::<F, O>(bias, gyro, w))
}

/// `ΔN_g − G_b w`, the gyro input of the matrix product.
#[inline(always)]
pub(crate) fn gyro_unbiased<F: Real, O: Ops>(bias: [F; 3], gyro: [F; 3], w: F) -> [F; 3] {
    [
        less_bias::<F, O>(gyro[0], bias[0], w),
        less_bias::<F, O>(gyro[1], bias[1], w),
        less_bias::<F, O>(gyro[2], bias[2], w),
    ]
}

/// The accelerometer half of [`fast_kernel`]: `(I+M)⁻¹ diag(1/S_a) (ΔN_a − A_b w)`, with
/// `v = [A_b(3), S_a(3)]`.
#[inline(always)]
pub(crate) fn accel_kernel<F: Real, O: Ops>(
    m_inv: &M3<F>,
    v: [F; 6],
    accel: [F; 3],
    w: F,
) -> [F; 3] {
    mat_vec::<F, O>(m_inv, accel_scaled::<F, O>(v, accel, w))
}

/// `diag(1/S_a) (ΔN_a − A_b w)`, the accelerometer input of the matrix product, with
/// `v = [A_b(3), S_a(3)]`: NaN unless every scale factor is positive.
#[inline(always)]
pub(crate) fn accel_scaled<F: Real, O: Ops>(v: [F; 6], accel: [F; 3], w: F) -> [F; 3] {
    let positive = (v[3] > F::ZERO) & (v[4] > F::ZERO) & (v[5] > F::ZERO);
    // A NaN scale factor makes every output NaN (selects on two values, not a branch).
    let (sy, sz) = if positive {
        (v[4], v[5])
    } else {
        (F::NAN, F::NAN)
    };
    accel_scaled_positive::<F, O>([v[0], v[1], v[2], v[3], sy, sz], accel, w)
}

/// [`accel_scaled`] for scale factors known to be positive (the fused batch loop proves it for
/// a whole run: [`crate::LocalPolynomial::positive_on_valid`]): the same bits without the test.
#[inline(always)]
pub(crate) fn accel_scaled_positive<F: Real, O: Ops>(v: [F; 6], accel: [F; 3], w: F) -> [F; 3] {
    let (sx, sy, sz) = (v[3], v[4], v[5]);
    let r_xy = F::ONE / (sx * sy);
    [
        less_bias::<F, O>(accel[0], v[0], w) * (sy * r_xy),
        less_bias::<F, O>(accel[1], v[1], w) * (sx * r_xy),
        less_bias::<F, O>(accel[2], v[2], w) / sz,
    ]
}

/// The flags of one compensated sample, the same on every path (per sample, batch, fused):
/// the range flags of its temperature, plus
/// * [`CompensationFlags::NON_FINITE_INPUT`] when an input is NaN or infinite, or when a triad's
///   inputs are so large that the sum of its outputs and the sum of its inputs both overflow;
/// * [`CompensationFlags::BAD_INTERVAL`] when the bias weight `w` is not in `(0, MAX_INTERVAL_S]`
///   (for increments the weight is the interval);
/// * [`CompensationFlags::INVALID_PARAMETERS`] when the sum of a triad's outputs is not finite
///   (an output NaN or infinite, or so large that the sum overflows) although the inputs and
///   the temperature are good (parameters that do not form a usable model there).
///
/// A sample with a flag other than the range's or the interval's therefore always has a triad
/// whose output sum is not finite (a NaN or infinite input makes every output of its triad NaN or
/// infinite, through finite matrices): the fused batch loop counts only those sums.
#[inline(always)]
pub(crate) fn sample_flags<F: Real>(
    range: CompensationFlags,
    gyro: [F; 3],
    accel: [F; 3],
    w: F,
    g: [F; 3],
    a: [F; 3],
) -> CompensationFlags {
    let finite = |v: [F; 3]| v[0].is_finite() & v[1].is_finite() & v[2].is_finite();
    let overflowing =
        |input: [F; 3], output: [F; 3]| !sum3(input).is_finite() & !sum3(output).is_finite();
    let bad_input = !finite(gyro) | !finite(accel) | overflowing(gyro, g) | overflowing(accel, a);
    let bad_weight = !weight_ok(w);
    let bad_temperature = range.intersects(
        CompensationFlags::NON_FINITE_TEMPERATURE | CompensationFlags::MISSING_TEMPERATURE,
    );
    let bad_output = !(sum3(g).is_finite() & sum3(a).is_finite());
    let invalid = bad_output & !bad_input & !bad_temperature;
    let bits = range.bits()
        | (bad_input as u8 * CompensationFlags::NON_FINITE_INPUT.bits())
        | (bad_weight as u8 * CompensationFlags::BAD_INTERVAL.bits())
        | (invalid as u8 * CompensationFlags::INVALID_PARAMETERS.bits());
    CompensationFlags::from_bits(bits)
}

/// The sum of a triad's three values, left to right (infinite or NaN when one of them is, or
/// when they are so large that the sum overflows).
#[inline(always)]
pub(crate) fn sum3<F: Real>(v: [F; 3]) -> F {
    v[0] + v[1] + v[2]
}

/// True when a sample's interval is in `(0, MAX_INTERVAL_S]`.
#[inline(always)]
pub(crate) fn interval_ok(interval_ns: i64) -> bool {
    interval_ns > 0 && (interval_ns as f64) * 1e-9 <= MAX_INTERVAL_S
}

/// True when a bias weight is in `(0, MAX_INTERVAL_S]`.
#[inline(always)]
pub(crate) fn weight_ok<F: Real>(w: F) -> bool {
    (w > F::ZERO) & (w <= F::from_f64(MAX_INTERVAL_S))
}

/// `[S(I+E)]⁻¹` from the 12 triad parameters, by cofactors; `None` when singular or non-finite.
pub(crate) fn k_inverse<F: Real>(p: &[f64]) -> Option<M3<F>> {
    let (s, e) = ([p[0], p[1], p[2]], [p[3], p[4], p[5], p[6], p[7], p[8]]);
    let k = [
        [s[0], s[0] * e[0], s[0] * e[1]],
        [s[1] * e[2], s[1], s[1] * e[3]],
        [s[2] * e[4], s[2] * e[5], s[2]],
    ];
    inverse3(&k).map(|m| m.map(|r| r.map(F::from_f64)))
}

/// The inverse of a 3×3 matrix by cofactors, or `None` when singular or not finite.
pub(crate) fn inverse3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    let c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    let c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let inv = 1.0 / det;
    Some([
        [
            c00 * inv,
            (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv,
            (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv,
        ],
        [
            c01 * inv,
            (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv,
            (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv,
        ],
        [
            c02 * inv,
            (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv,
            (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv,
        ],
    ])
}

/// Temperature-table compensation of a raw IMU sample, over any [`TemperatureModel`].
///
/// Built from the model alone ([`ThermalCompensator::new`]): the model carries the layout, the
/// constant parameters and the node range it was fitted on ([`crate::ModelBasis`]). Not `Copy`:
/// it holds the cached table segments of its temperature streams, which a copy would fork.
#[derive(Clone, Debug)]
pub struct ThermalCompensator<M: TemperatureModel<P>, const P: usize> {
    pub(crate) model: M,
    pub(crate) guard: RangeGuard<M::Scalar>,
    layout: [usize; P],
    sensor_of_slot: [u8; P],
    pub(crate) fast: bool,
    /// All 24 parameters at their node means (the constant ones, and defaults for the general path).
    constants: [f64; 24],
    pub(crate) kg_inv: M3<M::Scalar>,
    pub(crate) m_inv: M3<M::Scalar>,
    /// Cursor 0 serves the IMU temperature, 1..=6 the per-sensor temperatures.
    pub(crate) cursors: [M::Cursor; 7],
    /// The kernel's rounding, chosen once.
    pub(crate) arithmetic: Arithmetic,
    /// The shape of the fused batch loops.
    pub(crate) batch_loops: BatchLoops,
    /// The AVX2/FMA token under which the fused per-sample kernel runs (x86-64).
    #[cfg(target_arch = "x86_64")]
    v3: Option<pulp::x86::V3>,
}

impl<M: TemperatureModel<P>, const P: usize> ThermalCompensator<M, P> {
    /// A compensator over `model`, with `policy` outside the node range.
    pub fn new(model: M, policy: OutOfRange) -> Result<Self> {
        let basis = *model.basis();
        let (lo, hi) = basis.range_c;
        let guard = RangeGuard::new(policy, lo, hi)?;
        let constants = basis.constants;
        let layout = basis.layout;
        // The constant model must be valid (positive scale factors, invertible K).
        let gyro = TriadModel::from_params(&core::array::from_fn(|i| constants[i]))?;
        let accel = TriadModel::from_params(&core::array::from_fn(|i| constants[12 + i]))?;
        let to_f = |m: &nalgebra::Matrix3<f64>| -> M3<M::Scalar> {
            core::array::from_fn(|r| core::array::from_fn(|c| M::Scalar::from_f64(m[(r, c)])))
        };
        let kg_inv = to_f(gyro.k_inv());
        let i_plus_m = nalgebra::Matrix3::identity() + accel.misalignment();
        let m_inv = to_f(
            &i_plus_m
                .try_inverse()
                .ok_or(sins_model::Error::IllConditioned {
                    condition: f64::INFINITY,
                    limit: TriadModel::CONDITION_LIMIT,
                })?,
        );
        let fast = P == 9 && layout.iter().zip(PAPER_LAYOUT.iter()).all(|(a, b)| a == b);
        Ok(Self {
            model,
            guard,
            layout,
            sensor_of_slot: core::array::from_fn(|j| PARAM_SENSOR[layout[j] % 24]),
            fast,
            constants,
            kg_inv,
            m_inv,
            cursors: [M::Cursor::default(); 7],
            arithmetic: Arithmetic::Separate,
            batch_loops: BatchLoops::Auto,
            #[cfg(target_arch = "x86_64")]
            v3: None,
        }
        .with_arithmetic(Arithmetic::detect()))
    }

    /// The same compensator with the kernel's arithmetic chosen rather than detected (a
    /// reproduction of another machine's results, or the portable arithmetic everywhere).
    pub fn with_arithmetic(mut self, arithmetic: Arithmetic) -> Self {
        self.arithmetic = arithmetic;
        #[cfg(target_arch = "x86_64")]
        {
            self.v3 = match arithmetic {
                Arithmetic::Fused => pulp::x86::V3::try_new(),
                Arithmetic::Separate => None,
            };
        }
        self
    }

    /// The kernel's arithmetic (see [`Arithmetic`]).
    pub fn arithmetic(&self) -> Arithmetic {
        self.arithmetic
    }

    /// The same compensator with the shape of the fused batch loops forced (for tests and
    /// benchmarks; the results are the same bits, see [`BatchLoops`]).
    pub fn with_batch_loops(mut self, loops: BatchLoops) -> Self {
        self.batch_loops = loops;
        self
    }

    /// The shape of the fused batch loops (see [`BatchLoops`]).
    pub fn batch_loops(&self) -> BatchLoops {
        self.batch_loops
    }

    /// The temperature model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// True when the fast path (the paper's layout) is used.
    pub fn is_fast_path(&self) -> bool {
        self.fast
    }

    /// The parameters at one IMU temperature (policy applied), with the range flags, in the
    /// compensator's arithmetic.
    #[inline]
    pub fn parameters_at(&mut self, t_c: M::Scalar) -> ([M::Scalar; P], CompensationFlags) {
        self.parameters_at_with(t_c, self.arithmetic)
    }

    #[inline(always)]
    fn parameters_at_with(
        &mut self,
        t_c: M::Scalar,
        arithmetic: Arithmetic,
    ) -> ([M::Scalar; P], CompensationFlags) {
        let (t, flags) = self.guard.apply(t_c);
        let mut v = [M::Scalar::ZERO; P];
        self.model
            .evaluate_with(&mut self.cursors[0], t, &mut v, arithmetic);
        (v, flags)
    }

    /// The parameters for a sample's temperature reading(s).
    #[inline(always)]
    fn parameters_for(
        &mut self,
        temperature: &SensorTemperature,
        arithmetic: Arithmetic,
    ) -> ([M::Scalar; P], CompensationFlags) {
        match temperature {
            SensorTemperature::Unknown => {
                ([M::Scalar::NAN; P], CompensationFlags::MISSING_TEMPERATURE)
            }
            SensorTemperature::Imu(Celsius(t)) => {
                self.parameters_at_with(M::Scalar::from_f64(*t), arithmetic)
            }
            SensorTemperature::PerSensor { gyro, accel } => {
                let mut v = [M::Scalar::ZERO; P];
                let mut flags = CompensationFlags::empty();
                let mut one = [M::Scalar::ZERO; P];
                for sensor in 0..6 {
                    let t = if sensor < 3 {
                        gyro[sensor].0
                    } else {
                        accel[sensor - 3].0
                    };
                    let (t, f) = self.guard.apply(M::Scalar::from_f64(t));
                    flags |= f;
                    self.model.evaluate_with(
                        &mut self.cursors[1 + sensor],
                        t,
                        &mut one,
                        arithmetic,
                    );
                    for j in 0..P {
                        if self.sensor_of_slot[j] as usize == sensor {
                            v[j] = one[j];
                        }
                    }
                }
                (v, flags)
            }
        }
    }

    /// The general path: rebuild both `K` from the constants and the tabulated values.
    pub(crate) fn general_kernel(
        &self,
        v: &[M::Scalar; P],
        gyro: [f64; 3],
        accel: [f64; 3],
        w: f64,
    ) -> Option<([f64; 3], [f64; 3])> {
        let mut p = self.constants;
        for j in 0..P {
            p[self.layout[j]] = v[j].to_f64();
        }
        // A scale factor that is not positive is not a sensor (a wild extrapolation).
        if [p[0], p[1], p[2], p[12], p[13], p[14]]
            .iter()
            .any(|s| !(*s > 0.0))
        {
            return None;
        }
        let kg_inv: M3<f64> = k_inverse(&p[..12])?;
        let ka_inv: M3<f64> = k_inverse(&p[12..])?;
        let ug = [gyro[0] - p[9] * w, gyro[1] - p[10] * w, gyro[2] - p[11] * w];
        let ua = [
            accel[0] - p[21] * w,
            accel[1] - p[22] * w,
            accel[2] - p[23] * w,
        ];
        Some((
            mat_vec::<f64, SeparateOps>(&kg_inv, ug),
            mat_vec::<f64, SeparateOps>(&ka_inv, ua),
        ))
    }
}

impl<M: ChunkKernel<P, Scalar = f64>, const P: usize> Compensator for ThermalCompensator<M, P> {
    /// Through the batch path, bit-identical to [`Self::compensate`] on each sample
    /// (`crate::block`, docs/temperature.md §3.5.4).
    #[inline]
    fn compensate_block<K: SampleKind, R: AsRef<ImuSample<K>>>(
        &mut self,
        raw: &[R],
        out: &mut [Compensated<K>],
    ) -> usize {
        self.compensate_staged(raw, out)
    }

    #[inline]
    fn compensate<K: SampleKind>(&mut self, raw: &ImuSample<K>) -> Compensated<K> {
        match self.arithmetic {
            Arithmetic::Separate => self.compensate_with::<K, SeparateOps>(raw),
            Arithmetic::Fused => {
                #[cfg(target_arch = "x86_64")]
                if let Some(v3) = self.v3 {
                    return pulp::Simd::vectorize(v3, PerSample { comp: self, raw });
                }
                self.compensate_with::<K, FusedOps>(raw)
            }
        }
    }
}

/// One sample compensated with fused multiply-add under the AVX2/FMA token.
#[cfg(target_arch = "x86_64")]
struct PerSample<'c, 'r, M: TemperatureModel<P, Scalar = f64>, K: SampleKind, const P: usize> {
    comp: &'c mut ThermalCompensator<M, P>,
    raw: &'r ImuSample<K>,
}

#[cfg(target_arch = "x86_64")]
impl<M: TemperatureModel<P, Scalar = f64>, K: SampleKind, const P: usize> pulp::WithSimd
    for PerSample<'_, '_, M, K, P>
{
    type Output = Compensated<K>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Compensated<K> {
        self.comp.compensate_with::<K, FusedOps>(self.raw)
    }
}

impl<M: TemperatureModel<P, Scalar = f64>, const P: usize> ThermalCompensator<M, P> {
    /// The per-sample path in the arithmetic `O`.
    #[inline(always)]
    fn compensate_with<K: SampleKind, O: Ops>(&mut self, raw: &ImuSample<K>) -> Compensated<K> {
        if let (true, SensorTemperature::Imu(Celsius(t))) = (self.fast, raw.temperature) {
            // The common case, compiled for each concrete model (`TemperatureModel::visit`):
            // an `AnyModel`'s choice of model made once, around the whole computation.
            let (t, range_flags) = self.guard.apply(t);
            let sample = FastSample::<K, O> {
                raw,
                t,
                range_flags,
                kg_inv: &self.kg_inv,
                m_inv: &self.m_inv,
                arithmetic: PhantomData,
            };
            return self.model.visit(&mut self.cursors[0], sample);
        }
        let (v, range_flags) = self.parameters_for(&raw.temperature, O::ARITHMETIC);
        if self.fast {
            return fast_sample::<K, O, P>(raw, &v, range_flags, &self.kg_inv, &self.m_inv);
        }
        let w = K::bias_weight(raw.interval_s());
        let gyro = [raw.gyro.x, raw.gyro.y, raw.gyro.z];
        let accel = [raw.accel.x, raw.accel.y, raw.accel.z];
        let (g, a) = self
            .general_kernel(&v, gyro, accel, w)
            .unwrap_or(([f64::NAN; 3], [f64::NAN; 3]));
        output(raw, range_flags, w, g, a)
    }
}

/// The fast kernel on one sample with its parameters `v` (`range_flags` from the out-of-range
/// policy).
#[inline(always)]
fn fast_sample<K: SampleKind, O: Ops, const P: usize>(
    raw: &ImuSample<K>,
    v: &[f64; P],
    range_flags: CompensationFlags,
    kg_inv: &M3<f64>,
    m_inv: &M3<f64>,
) -> Compensated<K> {
    let w = K::bias_weight(raw.interval_s());
    let gyro = [raw.gyro.x, raw.gyro.y, raw.gyro.z];
    let accel = [raw.accel.x, raw.accel.y, raw.accel.z];
    let v9: [f64; 9] = core::array::from_fn(|j| v[j % P]);
    let (g, a) = fast_kernel::<f64, O>(kg_inv, m_inv, v9, gyro, accel, w);
    output(raw, range_flags, w, g, a)
}

/// The compensated sample `(g, a)` of `raw` with its flags: the range's, the interval's (for
/// rates the weight `w` is 1, so the interval is tested on its own) and [`sample_flags`].
#[inline(always)]
fn output<K: SampleKind>(
    raw: &ImuSample<K>,
    mut range_flags: CompensationFlags,
    w: f64,
    g: [f64; 3],
    a: [f64; 3],
) -> Compensated<K> {
    range_flags.set_if(
        CompensationFlags::BAD_INTERVAL,
        !interval_ok(raw.interval_ns),
    );
    let gyro = [raw.gyro.x, raw.gyro.y, raw.gyro.z];
    let accel = [raw.accel.x, raw.accel.y, raw.accel.z];
    let flags = sample_flags(range_flags, gyro, accel, w, g, a);
    let sample = raw.with_values(nalgebra::Vector3::from(g), nalgebra::Vector3::from(a));
    Compensated { sample, flags }
}

/// The fast path of one sample at one IMU temperature `t` (after the out-of-range policy, which
/// raised `range_flags`), as a visit of the concrete model: the evaluation and [`fast_sample`],
/// as in the general form of [`ThermalCompensator::compensate_with`] (docs/temperature.md
/// §3.5.1).
struct FastSample<'a, K: SampleKind, O: Ops> {
    raw: &'a ImuSample<K>,
    t: f64,
    range_flags: CompensationFlags,
    kg_inv: &'a M3<f64>,
    m_inv: &'a M3<f64>,
    arithmetic: PhantomData<O>,
}

impl<const P: usize, K: SampleKind, O: Ops> ModelVisitor<P, f64> for FastSample<'_, K, O> {
    type Output = Compensated<K>;

    #[inline(always)]
    fn visit<M: TemperatureModel<P, Scalar = f64>>(
        self,
        model: &M,
        cursor: &mut M::Cursor,
    ) -> Compensated<K> {
        let mut v = [0.0; P];
        model.evaluate_with(cursor, self.t, &mut v, O::ARITHMETIC);
        fast_sample::<K, O, P>(self.raw, &v, self.range_flags, self.kg_inv, self.m_inv)
    }
}
