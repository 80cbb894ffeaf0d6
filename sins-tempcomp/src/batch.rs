//! The batch entry point: structure-of-arrays slices, in `f64` or `f32`.
//!
//! Samples are processed in blocks of 512. When every temperature of a block is inside the nodes
//! and one polynomial describes the model over it (one segment of a piecewise model, or a global
//! fit: [`crate::LocalPolynomial`]), a single fused loop evaluates the parameters by Horner's rule
//! and applies the fast kernel, with loop-invariant coefficients and matrices, which the compiler
//! vectorises. Otherwise chunks of [`CHUNK`] go through the general path: the out-of-range policy
//! per sample, the model into a scratch block (`params[j][i]`), then the kernel. The arithmetic is the per-sample path's, operation for
//! operation, so an `f64` batch is **bit-identical** to compensating the samples one by one. One
//! IMU temperature per sample (per-sensor temperatures go through the per-sample path).

use sins_model::CompensationFlags;

use crate::compensator::{ThermalCompensator, fast_kernel};
use crate::error::{Error, Result};
use crate::model::{CHUNK, LocalPolynomial, TemperatureModel};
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

/// The fast kernel over one chunk, written so that every slice has the chunk's length (no bounds
/// checks in the loop) and the compiler vectorises across samples.
#[inline(always)]
fn fast_chunk<F: Real, const P: usize>(
    kg: &crate::compensator::M3<F>,
    mi: &crate::compensator::M3<F>,
    params: &[[F; CHUNK]; P],
    ins: [&[F]; 6],
    outs: [&mut [F]; 6],
    weight: impl Fn(usize) -> F,
    len: usize,
) {
    let p: [&[F]; 9] = core::array::from_fn(|j| &params[j][..len]);
    let x: [&[F]; 6] = ins.map(|s| &s[..len]);
    let [o0, o1, o2, o3, o4, o5] = outs;
    let (o0, o1, o2, o3, o4, o5) = (
        &mut o0[..len],
        &mut o1[..len],
        &mut o2[..len],
        &mut o3[..len],
        &mut o4[..len],
        &mut o5[..len],
    );
    for i in 0..len {
        let v = [
            p[0][i], p[1][i], p[2][i], p[3][i], p[4][i], p[5][i], p[6][i], p[7][i], p[8][i],
        ];
        let (g, a) = fast_kernel(
            kg,
            mi,
            v,
            [x[0][i], x[1][i], x[2][i]],
            [x[3][i], x[4][i], x[5][i]],
            weight(i),
        );
        o0[i] = g[0];
        o1[i] = g[1];
        o2[i] = g[2];
        o3[i] = a[0];
        o4[i] = a[1];
        o5[i] = a[2];
    }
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

impl<M: TemperatureModel<P>, const P: usize> ThermalCompensator<M, P> {
    /// Compensates a batch; returns the union of the flags. Slices of different lengths are an
    /// error (nothing is written then). The general path (not the paper's layout) runs sample
    /// by sample in `f64`.
    pub fn compensate_batch(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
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
        // the code is the same safe Rust, vectorised by the compiler for the wider registers. No
        // FMA contraction happens (Rust never fuses a*b+c), so every path gives the same bits.
        Ok(pulp::Arch::new().dispatch(BatchOp {
            comp: self,
            input,
            output,
            n,
        }))
    }

    /// The common case over a block: every temperature inside the nodes and one polynomial for
    /// the whole block (one segment, or a global fit): a single fused loop, no scratch.
    #[inline(always)]
    fn try_fused(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
    ) -> Option<CompensationFlags> {
        if !self.fast {
            return None;
        }
        let range = start..start + len;
        let t = &input.temperature_c[range];
        let (lo, hi) = self.guard.node_range();
        // Counting (an integer sum) rather than and-ing booleans lets the compiler vectorise.
        let in_range = t
            .iter()
            .map(|&x| ((x >= lo) & (x <= hi)) as u32)
            .sum::<u32>() as usize
            == t.len();
        if !in_range {
            return None;
        }
        let poly = self.model.local_polynomial(&mut self.cursors[0], t)?;
        match poly.degree {
            1 => Some(self.fused::<1>(&poly, input, output, start, len)),
            2 => Some(self.fused::<2>(&poly, input, output, start, len)),
            3 => Some(self.fused::<3>(&poly, input, output, start, len)),
            _ => None,
        }
    }

    /// One chunk of at most [`CHUNK`] samples by the general path: the policy per sample, the
    /// model into the scratch block, then the kernel.
    #[inline(always)]
    fn chunk(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
    ) -> CompensationFlags {
        let range = start..start + len;
        let flags = &mut output.flags[range.clone()];
        let guard = self.guard;
        for ((slot, flag), &raw) in self.scratch_t[..len]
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
            &self.scratch_t[..len],
            &mut self.scratch_params,
        );
        let params = &self.scratch_params;
        let [gx, gy, gz] = input.gyro.map(|s| &s[range.clone()]);
        let [ax, ay, az] = input.accel.map(|s| &s[range.clone()]);
        let weight = |i: usize| match input.bias_weight {
            BiasWeight::Constant(w) => w,
            BiasWeight::PerSample(w) => w[start + i],
        };
        if self.fast {
            let (kg, mi) = (self.kg_inv, self.m_inv);
            let [ogx, ogy, ogz] = &mut output.gyro;
            let [oax, oay, oaz] = &mut output.accel;
            let outs = [
                &mut ogx[range.clone()],
                &mut ogy[range.clone()],
                &mut ogz[range.clone()],
                &mut oax[range.clone()],
                &mut oay[range.clone()],
                &mut oaz[range.clone()],
            ];
            let ins = [gx, gy, gz, ax, ay, az];
            match input.bias_weight {
                BiasWeight::Constant(w) => fast_chunk(&kg, &mi, params, ins, outs, |_| w, len),
                BiasWeight::PerSample(w) => {
                    let w = &w[range.clone()];
                    fast_chunk(&kg, &mi, params, ins, outs, |i| w[i], len)
                }
            }
        } else {
            for i in 0..len {
                let v: [M::Scalar; P] = core::array::from_fn(|j| params[j][i]);
                let f = |x: M::Scalar| x.to_f64();
                let out = self.general_kernel(
                    &v,
                    [f(gx[i]), f(gy[i]), f(gz[i])],
                    [f(ax[i]), f(ay[i]), f(az[i])],
                    f(weight(i)),
                );
                let (g, a) = out.unwrap_or_else(|| {
                    flags[i] |= CompensationFlags::INVALID_PARAMETERS;
                    ([f64::NAN; 3], [f64::NAN; 3])
                });
                for axis in 0..3 {
                    output.gyro[axis][start + i] = M::Scalar::from_f64(g[axis]);
                    output.accel[axis][start + i] = M::Scalar::from_f64(a[axis]);
                }
            }
        }
        // One finiteness test per sample: a NaN or an infinity anywhere makes the sum non-finite.
        let mut union = CompensationFlags::empty();
        for i in 0..len {
            let sum = gx[i] + gy[i] + gz[i] + ax[i] + ay[i] + az[i];
            flags[i].set_if(CompensationFlags::NON_FINITE_INPUT, !sum.is_finite());
            union |= flags[i];
        }
        union
    }
}

impl<M: TemperatureModel<P>, const P: usize> ThermalCompensator<M, P> {
    /// Parameters by Horner's rule of degree `D`, the fast kernel and the finiteness flag, in one
    /// loop over the chunk (fast path only, so `P = 9`).
    #[inline(always)]
    fn fused<const D: usize>(
        &self,
        poly: &LocalPolynomial<M::Scalar, P>,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
    ) -> CompensationFlags {
        let range = start..start + len;
        let split = |c: &[[M::Scalar; crate::poly::MAX_DEGREE + 1]; P]| -> ([[M::Scalar; D]; 9], [M::Scalar; 9]) {
            (core::array::from_fn(|j| core::array::from_fn(|m| c[j % P][m])), core::array::from_fn(|j| c[j % P][D]))
        };
        let (c, top) = split(&poly.coefficients);
        let (center, scale) = (poly.center, poly.scale);
        let (kg, mi) = (self.kg_inv, self.m_inv);
        let t = &input.temperature_c[range.clone()];
        let x: [&[M::Scalar]; 6] = [
            input.gyro[0],
            input.gyro[1],
            input.gyro[2],
            input.accel[0],
            input.accel[1],
            input.accel[2],
        ]
        .map(|s| &s[range.clone()]);
        let [ogx, ogy, ogz] = &mut output.gyro;
        let [oax, oay, oaz] = &mut output.accel;
        let (o0, o1, o2) = (
            &mut ogx[range.clone()],
            &mut ogy[range.clone()],
            &mut ogz[range.clone()],
        );
        let (o3, o4, o5) = (
            &mut oax[range.clone()],
            &mut oay[range.clone()],
            &mut oaz[range.clone()],
        );
        let flags = &mut output.flags[range.clone()];
        let outs = [o0, o1, o2, o3, o4, o5];
        let coefficients = FusedCoefficients {
            c,
            top,
            center,
            scale,
            kg,
            mi,
        };
        match (poly.upper, input.bias_weight) {
            (None, BiasWeight::Constant(w)) => {
                fused_loop(&coefficients, None, t, x, outs, flags, |_| w)
            }
            (None, BiasWeight::PerSample(w)) => {
                let w = &w[range.clone()];
                fused_loop(&coefficients, None, t, x, outs, flags, |i| w[i])
            }
            (Some(upper), weight) => {
                let (c, top) = split(&upper.coefficients);
                let second = FusedCoefficients {
                    c,
                    top,
                    center: upper.center,
                    scale,
                    kg,
                    mi,
                };
                match weight {
                    BiasWeight::Constant(w) => fused_loop(
                        &coefficients,
                        Some((upper.from, &second)),
                        t,
                        x,
                        outs,
                        flags,
                        |_| w,
                    ),
                    BiasWeight::PerSample(w) => {
                        let w = &w[range.clone()];
                        fused_loop(
                            &coefficients,
                            Some((upper.from, &second)),
                            t,
                            x,
                            outs,
                            flags,
                            |i| w[i],
                        )
                    }
                }
            }
        }
    }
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

/// The fused loop: every slice has the chunk's length, so there are no bounds checks and the
/// compiler vectorises across samples.
#[inline(always)]
fn fused_loop<F: Real, const D: usize>(
    k: &FusedCoefficients<F, D>,
    upper: Option<(F, &FusedCoefficients<F, D>)>,
    t: &[F],
    x: [&[F]; 6],
    outs: [&mut [F]; 6],
    flags: &mut [CompensationFlags],
    weight: impl Fn(usize) -> F,
) -> CompensationFlags {
    let len = t.len();
    let x: [&[F]; 6] = x.map(|s| &s[..len]);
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
    let mut union = 0u8;
    // Without a second piece it never applies (the threshold is +∞ and the selects fold away).
    let (from, k2) = upper.unwrap_or((F::INFINITY, k));
    for i in 0..len {
        // Branch-free choice of the piece: the compiler emits blends.
        let hi = t[i] >= from;
        let center = if hi { k2.center } else { k.center };
        let u = (t[i] - center) * k.scale;
        let v: [F; 9] = core::array::from_fn(|j| {
            let mut p = if hi { k2.top[j] } else { k.top[j] };
            for m in (0..D).rev() {
                p = p * u + if hi { k2.c[j][m] } else { k.c[j][m] };
            }
            p
        });
        let (g, a) = fast_kernel(
            &k.kg,
            &k.mi,
            v,
            [x[0][i], x[1][i], x[2][i]],
            [x[3][i], x[4][i], x[5][i]],
            weight(i),
        );
        o0[i] = g[0];
        o1[i] = g[1];
        o2[i] = g[2];
        o3[i] = a[0];
        o4[i] = a[1];
        o5[i] = a[2];
        let sum = x[0][i] + x[1][i] + x[2][i] + x[3][i] + x[4][i] + x[5][i];
        let bad = (!sum.is_finite()) as u8 * CompensationFlags::NON_FINITE_INPUT.bits();
        flags[i] = CompensationFlags::from_bits(bad);
        union |= bad;
    }
    CompensationFlags::from_bits(union)
}

/// The whole batch as one operation for [`pulp::Arch::dispatch`].
struct BatchOp<'c, 'i, 'b, 'o, 'p, M: TemperatureModel<P>, const P: usize> {
    comp: &'c mut ThermalCompensator<M, P>,
    input: &'i BatchInput<'b, M::Scalar>,
    output: &'o mut BatchOutput<'p, M::Scalar>,
    n: usize,
}

impl<M: TemperatureModel<P>, const P: usize> pulp::WithSimd for BatchOp<'_, '_, '_, '_, '_, M, P> {
    type Output = CompensationFlags;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> CompensationFlags {
        let mut all = CompensationFlags::empty();
        let mut block = 0;
        while block < self.n {
            let block_len = FUSED_BLOCK.min(self.n - block);
            if let Some(flags) = self
                .comp
                .try_fused(self.input, self.output, block, block_len)
            {
                all |= flags;
            } else {
                let mut start = block;
                while start < block + block_len {
                    let len = CHUNK.min(block + block_len - start);
                    all |= self
                        .comp
                        .try_fused(self.input, self.output, start, len)
                        .unwrap_or_else(|| self.comp.chunk(self.input, self.output, start, len));
                    start += len;
                }
            }
            block += block_len;
        }
        all
    }
}
