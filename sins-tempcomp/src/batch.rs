//! The batch entry point: structure-of-arrays slices, in `f64` or `f32`.
//!
//! Samples are processed in blocks of 512. When every temperature of a block is inside the nodes
//! and one polynomial describes the model over it (one segment of a piecewise model, or a global
//! fit: [`crate::LocalPolynomial`]; one pass over the temperatures tests both), a single fused
//! loop evaluates the parameters by Horner's rule and applies the fast kernel, with
//! loop-invariant coefficients and matrices, which the compiler vectorises; its flags are proven
//! clean per block, or built sample by sample when they are not (docs/temperature.md §3.5.3).
//! Otherwise chunks of [`CHUNK`] go through the general path: the out-of-range policy per
//! sample, the model into a caller-owned scratch block ([`BatchScratch`], `params[j][i]`), then
//! the kernel. The arithmetic is the per-sample path's, operation for operation, so an `f64`
//! batch is **bit-identical** to compensating the samples one by one, and every path raises the
//! same flags for the same sample ([`crate::compensator::sample_flags`]). One IMU temperature per
//! sample (per-sensor temperatures go through the per-sample path).

use sins_model::CompensationFlags;

use crate::arithmetic::{Arithmetic, FusedOps, Ops, SeparateOps};
use crate::compensator::{
    ThermalCompensator, fast_kernel, input_and_output_sum, sample_flags, weight_ok,
};
use crate::error::{Error, Result};
use crate::model::{CHUNK, ChunkKernel, LocalPolynomial, MAX_DEGREE, TemperatureModel};
use crate::real::Real;

/// What multiplies the bias: the interval `Δt` \[s\] for increments, 1 for rates.
#[derive(Clone, Copy, Debug)]
pub enum BiasWeight<'a, F> {
    /// The same for every sample (a fixed sample rate, or 1 for rates).
    Constant(F),
    /// One per sample.
    PerSample(&'a [F]),
}

/// Raw samples as structure of arrays; all slices the same length.
#[derive(Clone, Copy, Debug)]
pub struct BatchInput<'a, F> {
    /// Gyro x, y, z (angle increments \[rad\] or rates \[rad/s\]).
    pub gyro: [&'a [F]; 3],
    /// Accelerometer x, y, z (velocity increments \[m/s\] or specific force \[m/s²\]).
    pub accel: [&'a [F]; 3],
    /// IMU temperature per sample \[°C\].
    pub temperature_c: &'a [F],
    /// The bias weight.
    pub bias_weight: BiasWeight<'a, F>,
}

/// Outputs as structure of arrays, the same length as the input.
#[derive(Debug)]
pub struct BatchOutput<'a, F> {
    /// Compensated gyro x, y, z.
    pub gyro: [&'a mut [F]; 3],
    /// Compensated accelerometer x, y, z.
    pub accel: [&'a mut [F]; 3],
    /// Flags per sample.
    pub flags: &'a mut [CompensationFlags],
}

/// The working memory of the general batch path (about 5 KiB for the paper's layout in `f64`),
/// owned by the caller so that the compensator holds no per-call state and a batch never
/// allocates (the shape of RustFFT's `process_with_scratch`).
#[derive(Clone, Debug)]
pub struct BatchScratch<F: Real, const P: usize> {
    /// A chunk's temperatures after the out-of-range policy.
    temperatures: [F; CHUNK],
    /// A chunk's parameters, `params[j][i]`.
    params: [[F; CHUNK]; P],
}

impl<F: Real, const P: usize> Default for BatchScratch<F, P> {
    fn default() -> Self {
        Self {
            temperatures: [F::ZERO; CHUNK],
            params: [[F::ZERO; CHUNK]; P],
        }
    }
}

impl<F: Real, const P: usize> BatchScratch<F, P> {
    /// Fresh scratch.
    pub fn new() -> Self {
        Self::default()
    }
}

/// The six input slices over `range`.
#[inline(always)]
fn input_slices<'a, F>(input: &BatchInput<'a, F>, range: core::ops::Range<usize>) -> [&'a [F]; 6] {
    let [gx, gy, gz] = input.gyro;
    let [ax, ay, az] = input.accel;
    [gx, gy, gz, ax, ay, az].map(|s| &s[range.clone()])
}

/// The six output slices over `range`, and the flags.
#[inline(always)]
fn output_slices<'o, F>(
    output: &'o mut BatchOutput<'_, F>,
    range: core::ops::Range<usize>,
) -> ([&'o mut [F]; 6], &'o mut [CompensationFlags]) {
    let [gx, gy, gz] = &mut output.gyro;
    let [ax, ay, az] = &mut output.accel;
    (
        [
            &mut gx[range.clone()],
            &mut gy[range.clone()],
            &mut gz[range.clone()],
            &mut ax[range.clone()],
            &mut ay[range.clone()],
            &mut az[range.clone()],
        ],
        &mut output.flags[range],
    )
}

/// Samples per block of the fused path (no scratch memory, so it can be long: the per-block
/// tests and coefficient set-up are then negligible).
const FUSED_BLOCK: usize = 512;

fn check(what: &'static str, found: usize, expected: usize) -> Result<()> {
    if found == expected {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            what,
            found,
            expected,
        })
    }
}

impl<M: ChunkKernel<P>, const P: usize> ThermalCompensator<M, P> {
    /// Compensates a batch with scratch on the stack; see
    /// [`ThermalCompensator::compensate_batch_with_scratch`].
    pub fn compensate_batch(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
    ) -> Result<CompensationFlags> {
        let mut scratch = BatchScratch::default();
        self.compensate_batch_with_scratch(input, output, &mut scratch)
    }

    /// Compensates a batch; returns the union of the flags. Slices of different lengths are an
    /// error (nothing is written then). The general path (not the paper's layout) runs sample
    /// by sample in `f64`. No allocation: the general path works in `scratch`.
    pub fn compensate_batch_with_scratch(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        scratch: &mut BatchScratch<M::Scalar, P>,
    ) -> Result<CompensationFlags> {
        let n = input.temperature_c.len();
        for (name, len) in [
            ("gyro x", input.gyro[0].len()),
            ("gyro y", input.gyro[1].len()),
            ("gyro z", input.gyro[2].len()),
            ("accel x", input.accel[0].len()),
            ("accel y", input.accel[1].len()),
            ("accel z", input.accel[2].len()),
            ("output gyro x", output.gyro[0].len()),
            ("output gyro y", output.gyro[1].len()),
            ("output gyro z", output.gyro[2].len()),
            ("output accel x", output.accel[0].len()),
            ("output accel y", output.accel[1].len()),
            ("output accel z", output.accel[2].len()),
            ("flags", output.flags.len()),
        ] {
            check(name, len, n)?;
        }
        if let BiasWeight::PerSample(w) = input.bias_weight {
            check("bias weight", w.len(), n)?;
        }
        // Runtime dispatch (pulp) to an AVX2/FMA-enabled copy of the loops where the CPU has them;
        // the code is the same safe Rust, vectorised by the compiler for the wider registers. Rust
        // never contracts `a*b+c` on its own: the kernel fuses exactly where the compensator's
        // `Arithmetic` says, the same as the per-sample path, so the two give the same bits.
        Ok(pulp::Arch::new().dispatch(BatchOp {
            comp: self,
            scratch,
            input,
            output,
            n,
        }))
    }

    /// The common case over a block: every temperature inside the nodes and one polynomial for
    /// the whole block (one segment, or a global fit): a single fused loop, no scratch.
    #[inline(always)]
    fn try_fused<O: Ops>(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
    ) -> Option<CompensationFlags> {
        if !self.fast {
            return None;
        }
        let t = &input.temperature_c[start..start + len];
        let poly = self
            .model
            .local_polynomial(&mut self.cursors[0], t, self.guard.node_range())?;
        match poly.degree {
            1 => Some(self.fused::<1, O>(&poly, input, output, start, len)),
            2 => Some(self.fused::<2, O>(&poly, input, output, start, len)),
            3 => Some(self.fused::<3, O>(&poly, input, output, start, len)),
            _ => None,
        }
    }

    /// One chunk of at most [`CHUNK`] samples by the general path: the policy per sample, the
    /// model into the scratch block, then the kernel.
    #[inline(always)]
    fn chunk<O: Ops>(
        &mut self,
        scratch: &mut BatchScratch<M::Scalar, P>,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
    ) -> CompensationFlags {
        let range = start..start + len;
        let guard = self.guard;
        let x = input_slices(input, range.clone());
        let (outs, flags) = output_slices(output, range.clone());
        for ((slot, flag), &raw) in scratch.temperatures[..len]
            .iter_mut()
            .zip(flags.iter_mut())
            .zip(&input.temperature_c[range.clone()])
        {
            let (te, f) = guard.apply(raw);
            *slot = te;
            *flag = f;
        }
        self.model.evaluate_chunk(
            &mut self.cursors[0],
            &scratch.temperatures[..len],
            &mut scratch.params,
            O::ARITHMETIC,
        );
        let params = &scratch.params;
        let weight = |i: usize| match input.bias_weight {
            BiasWeight::Constant(w) => w,
            BiasWeight::PerSample(w) => w[start + i],
        };
        let [o0, o1, o2, o3, o4, o5] = outs;
        let (o0, o1, o2, o3, o4, o5) = (
            &mut o0[..len],
            &mut o1[..len],
            &mut o2[..len],
            &mut o3[..len],
            &mut o4[..len],
            &mut o5[..len],
        );
        let flags = &mut flags[..len];
        let mut union = CompensationFlags::empty();
        for i in 0..len {
            let v: [M::Scalar; P] = core::array::from_fn(|j| params[j][i]);
            let (gyro, accel) = ([x[0][i], x[1][i], x[2][i]], [x[3][i], x[4][i], x[5][i]]);
            let w = weight(i);
            let (g, a) = if self.fast {
                let v9: [M::Scalar; 9] = core::array::from_fn(|j| v[j % P]);
                fast_kernel::<_, O>(&self.kg_inv, &self.m_inv, v9, gyro, accel, w)
            } else {
                let f = |x: M::Scalar| x.to_f64();
                let back = |y: [f64; 3]| y.map(M::Scalar::from_f64);
                self.general_kernel(&v, gyro.map(f), accel.map(f), f(w))
                    .map(|(g, a)| (back(g), back(a)))
                    .unwrap_or(([M::Scalar::NAN; 3], [M::Scalar::NAN; 3]))
            };
            (o0[i], o1[i], o2[i]) = (g[0], g[1], g[2]);
            (o3[i], o4[i], o5[i]) = (a[0], a[1], a[2]);
            flags[i] = sample_flags(flags[i], gyro, accel, w, g, a);
            union |= flags[i];
        }
        union
    }

    /// Parameters by Horner's rule of degree `D`, the fast kernel and the flags, in one loop over
    /// the block (fast path only, so `P = 9`).
    #[inline(always)]
    fn fused<const D: usize, O: Ops>(
        &self,
        poly: &LocalPolynomial<M::Scalar, P>,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
    ) -> CompensationFlags {
        let range = start..start + len;
        let split =
            |c: &[[M::Scalar; MAX_DEGREE + 1]; P]| -> ([[M::Scalar; D]; 9], [M::Scalar; 9]) {
                (
                    core::array::from_fn(|j| core::array::from_fn(|m| c[j % P][m])),
                    core::array::from_fn(|j| c[j % P][D]),
                )
            };
        let (c, top) = split(&poly.coefficients);
        let (kg, mi) = (self.kg_inv, self.m_inv);
        let lower = FusedCoefficients {
            c,
            top,
            center: poly.center,
            scale: poly.scale,
            kg,
            mi,
        };
        let upper = poly.upper.map(|u| {
            let (c, top) = split(&u.coefficients);
            (
                u.from,
                FusedCoefficients {
                    c,
                    top,
                    center: u.center,
                    scale: poly.scale,
                    kg,
                    mi,
                },
            )
        });
        let t = &input.temperature_c[range.clone()];
        let x = input_slices(input, range.clone());
        let (outs, flags) = output_slices(output, range.clone());
        // Two instantiations of the loop: one segment (no selects at all), or two pieces.
        match (&upper, input.bias_weight) {
            (None, BiasWeight::Constant(w)) => fused_loop::<_, O, D, false>(
                &lower,
                &lower,
                M::Scalar::INFINITY,
                t,
                x,
                outs,
                flags,
                |_| w,
                weight_ok(w),
            ),
            (None, BiasWeight::PerSample(w)) => {
                let w = &w[range];
                fused_loop::<_, O, D, false>(
                    &lower,
                    &lower,
                    M::Scalar::INFINITY,
                    t,
                    x,
                    outs,
                    flags,
                    |i| w[i],
                    weights_ok(w),
                )
            }
            (Some((from, k2)), BiasWeight::Constant(w)) => fused_loop::<_, O, D, true>(
                &lower,
                k2,
                *from,
                t,
                x,
                outs,
                flags,
                |_| w,
                weight_ok(w),
            ),
            (Some((from, k2)), BiasWeight::PerSample(w)) => {
                let w = &w[range];
                fused_loop::<_, O, D, true>(
                    &lower,
                    k2,
                    *from,
                    t,
                    x,
                    outs,
                    flags,
                    |i| w[i],
                    weights_ok(w),
                )
            }
        }
    }
}

/// True when every bias weight is good (one counting pass, which the compiler vectorises).
#[inline(always)]
fn weights_ok<F: Real>(w: &[F]) -> bool {
    w.iter()
        .map(|&w| F::count(!weight_ok(w)))
        .fold(F::Count::default(), |a, b| a + b)
        == F::Count::default()
}

/// The loop-invariant data of the fused kernel.
struct FusedCoefficients<F: Real, const D: usize> {
    c: [[F; D]; 9],
    top: [F; 9],
    center: F,
    scale: F,
    kg: crate::compensator::M3<F>,
    mi: crate::compensator::M3<F>,
}

/// The fused loop: every slice has the block's length, so there are no bounds checks and the
/// compiler vectorises across samples. With `TWO`, samples from `from` on use the second piece
/// `k2` (branch-free selects); without, there is one piece and no select at all.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the loop's data, kept in locals for the vectoriser
fn fused_loop<F: Real, O: Ops, const D: usize, const TWO: bool>(
    k: &FusedCoefficients<F, D>,
    k2: &FusedCoefficients<F, D>,
    from: F,
    t: &[F],
    x: [&[F]; 6],
    outs: [&mut [F]; 6],
    flags: &mut [CompensationFlags],
    weight: impl Fn(usize) -> F,
    weights_ok: bool,
) -> CompensationFlags {
    let len = t.len();
    let x: [&[F]; 6] = x.map(|s| &s[..len]);
    // Spelled out: `outs.map(|o| &mut o[..len])` measured 4-15% slower here.
    let [o0, o1, o2, o3, o4, o5] = outs;
    let (o0, o1, o2, o3, o4, o5) = (
        &mut o0[..len],
        &mut o1[..len],
        &mut o2[..len],
        &mut o3[..len],
        &mut o4[..len],
        &mut o5[..len],
    );
    let flags = &mut flags[..len];
    // The flags are not built in the loop. In range, a sample has a flag only when the sum of its
    // inputs or of its outputs is not finite, or its weight is bad: the loop counts the samples
    // whose two sums add up to a number that is not finite (a superset), and only a block with
    // such a sample or a bad weight has its flags built sample by sample, by the function every
    // other path uses ([`sample_flags`]).
    let mut suspects = F::Count::default();
    for i in 0..len {
        let hi = TWO && t[i] >= from;
        let center = if hi { k2.center } else { k.center };
        let u = (t[i] - center) * k.scale;
        let v: [F; 9] = core::array::from_fn(|j| {
            let mut p = if hi { k2.top[j] } else { k.top[j] };
            for m in (0..D).rev() {
                p = O::fma(p, u, if hi { k2.c[j][m] } else { k.c[j][m] });
            }
            p
        });
        let gyro = [x[0][i], x[1][i], x[2][i]];
        let accel = [x[3][i], x[4][i], x[5][i]];
        let w = weight(i);
        let (g, a) = fast_kernel::<F, O>(&k.kg, &k.mi, v, gyro, accel, w);
        (o0[i], o1[i], o2[i]) = (g[0], g[1], g[2]);
        (o3[i], o4[i], o5[i]) = (a[0], a[1], a[2]);
        let sum = input_and_output_sum(gyro, accel, g, a);
        suspects = suspects + F::count(!sum.is_finite());
    }
    if suspects == F::Count::default() && weights_ok {
        flags.fill(CompensationFlags::empty());
        return CompensationFlags::empty();
    }
    let mut union = CompensationFlags::empty();
    for (i, flag) in flags.iter_mut().enumerate() {
        let gyro = [x[0][i], x[1][i], x[2][i]];
        let accel = [x[3][i], x[4][i], x[5][i]];
        let (g, a) = ([o0[i], o1[i], o2[i]], [o3[i], o4[i], o5[i]]);
        *flag = sample_flags(CompensationFlags::empty(), gyro, accel, weight(i), g, a);
        union |= *flag;
    }
    union
}

/// The whole batch as one operation for [`pulp::Arch::dispatch`].
struct BatchOp<'c, 's, 'i, 'b, 'o, 'p, M: TemperatureModel<P>, const P: usize> {
    comp: &'c mut ThermalCompensator<M, P>,
    scratch: &'s mut BatchScratch<M::Scalar, P>,
    input: &'i BatchInput<'b, M::Scalar>,
    output: &'o mut BatchOutput<'p, M::Scalar>,
    n: usize,
}

impl<M: ChunkKernel<P>, const P: usize> pulp::WithSimd for BatchOp<'_, '_, '_, '_, '_, '_, M, P> {
    type Output = CompensationFlags;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> CompensationFlags {
        // Inside the dispatched function: `FusedOps` compiles to FMA instructions here.
        match self.comp.arithmetic {
            Arithmetic::Separate => self.blocks::<SeparateOps>(),
            Arithmetic::Fused => self.blocks::<FusedOps>(),
        }
    }
}

impl<M: ChunkKernel<P>, const P: usize> BatchOp<'_, '_, '_, '_, '_, '_, M, P> {
    /// The batch, block by block, in the arithmetic `O`.
    #[inline(always)]
    fn blocks<O: Ops>(self) -> CompensationFlags {
        let mut all = CompensationFlags::empty();
        let mut block = 0;
        while block < self.n {
            let block_len = FUSED_BLOCK.min(self.n - block);
            if let Some(flags) = self
                .comp
                .try_fused::<O>(self.input, self.output, block, block_len)
            {
                all |= flags;
            } else {
                let mut start = block;
                while start < block + block_len {
                    let len = CHUNK.min(block + block_len - start);
                    all |= self
                        .comp
                        .try_fused::<O>(self.input, self.output, start, len)
                        .unwrap_or_else(|| {
                            self.comp
                                .chunk::<O>(self.scratch, self.input, self.output, start, len)
                        });
                    start += len;
                }
            }
            block += block_len;
        }
        all
    }
}
