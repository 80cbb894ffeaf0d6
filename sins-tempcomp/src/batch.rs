//! The batch entry point: structure-of-arrays slices, in `f64` or `f32`.
//!
//! Samples are processed in blocks of 1024. Where the temperatures stay inside the nodes on one
//! polynomial of the model (one segment of a piecewise model, or a global fit:
//! [`crate::LocalPolynomial`]), fused loops evaluate the parameters by Horner's rule and apply
//! the fast kernel, vectorised by the compiler, over as many blocks as stay on it: the
//! polynomial is the model's candidate for the first temperature
//! ([`crate::ChunkKernel::candidate_polynomial`]), set up once per run, and the loops check every
//! temperature against its valid interval as they go. A block that leaves it is tried with the
//! polynomial the model finds for the whole block (two pieces across a node); the accelerometer
//! scale factors are proven positive over the run, so the loops divide without a test per
//! sample; the flags of a fused block are proven clean, or built sample by sample when they are
//! not (docs/temperature.md §3.5.3). Otherwise chunks of [`CHUNK`] go through the general path:
//! the out-of-range policy per sample, the model into a scratch block ([`BatchScratch`],
//! `params[j][i]`, the caller's or made on first use), then the kernel. The arithmetic is the
//! per-sample path's, operation for operation, so an `f64` batch is **bit-identical** to
//! compensating the samples one by one, and every path raises the same flags for the same sample
//! ([`crate::compensator::sample_flags`]).
//! One IMU temperature per sample (per-sensor temperatures go through the per-sample path).

use sins_model::CompensationFlags;

use crate::arithmetic::{Arithmetic, FusedOps, Ops, SeparateOps};
use crate::compensator::{
    ThermalCompensator, accel_scaled_positive, fast_kernel, gyro_kernel, gyro_unbiased, mat_vec,
    sample_flags, sum3, weight_ok,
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

/// A fused run longer than this (about 430 KiB of `f64` samples, in and out) is streamed from
/// memory, with one loop per triad whatever the registers ([`BatchLoops`]).
const STREAMING_SAMPLES: usize = 4096;

/// How the fused batch loops split a triad's kernel for a run in cache (a run from memory, longer
/// than 4096 samples, always makes one loop per triad: a pass less over the outputs is worth
/// more there). The bits are the same either way; only the speed differs (docs/temperature.md
/// §3.5.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BatchLoops {
    /// By the vector registers of the instruction set the batch is dispatched to: one loop per
    /// triad with 32 (AVX-512), two with 16 (AVX2, SSE2).
    #[default]
    Auto,
    /// Two loops per triad (the parameters and the unbiased input, then the matrix product in
    /// place), so that each one's loop-invariant coefficients fit in 16 registers.
    SplitTriad,
    /// One loop per triad.
    WholeTriad,
}

impl BatchLoops {
    /// The shape for the instruction set `S`.
    #[inline(always)]
    fn resolve<S: pulp::Simd>(self) -> Self {
        match self {
            BatchLoops::Auto if S::REGISTER_COUNT >= 32 => BatchLoops::WholeTriad,
            BatchLoops::Auto => BatchLoops::SplitTriad,
            forced => forced,
        }
    }
}

/// Samples per block of the fused path (no scratch memory, so it can be long: the per-block
/// tests and coefficient set-up are then negligible).
const FUSED_BLOCK: usize = 1024;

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
    /// Compensates a batch with scratch on the stack, made only when a block needs the general
    /// path (zeroing it costs as much as compensating a hundred samples); see
    /// [`ThermalCompensator::compensate_batch_with_scratch`].
    pub fn compensate_batch(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
    ) -> Result<CompensationFlags> {
        let mut own = None;
        self.batch(input, output, Scratch::Own(&mut own))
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
        self.batch(input, output, Scratch::Caller(scratch))
    }

    /// The checks and the dispatch of both entry points.
    fn batch(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        scratch: Scratch<'_, M::Scalar, P>,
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

    /// The common case: every temperature inside the nodes and one polynomial for many blocks
    /// (one segment, or a global fit), fused, no scratch. The model's candidate (the segment of
    /// the first temperature) is set up once for as many blocks as stay on it, the fused loop
    /// checking the temperatures as it goes; when the first block leaves it, that block is
    /// tried with the polynomial [`ChunkKernel::local_polynomial`] finds by looking at the whole
    /// block (two pieces across a node). Returns how many samples from `start` are done (0:
    /// none, the first block needs the general path) and the union of their flags.
    #[inline(always)]
    fn try_fused_run<O: Ops>(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
        shape: BatchLoops,
    ) -> (usize, CompensationFlags) {
        let none = (0, CompensationFlags::empty());
        if !self.fast || len == 0 {
            return none;
        }
        let range = self.guard.node_range();
        let first = input.temperature_c[start];
        if let Some(poly) = self
            .model
            .candidate_polynomial(&mut self.cursors[0], first, range)
        {
            let run = self.fused_any::<O>(&poly, input, output, start, len, shape);
            if run.0 > 0 {
                return run;
            }
        }
        let block = FUSED_BLOCK.min(len);
        self.try_fused_exact::<O>(input, output, start, block, shape)
            .map_or(none, |flags| (block, flags))
    }

    /// `[start, start + len)` fused with the polynomial [`ChunkKernel::local_polynomial`] finds
    /// for it, or `None` (nothing usable written).
    #[inline(always)]
    fn try_fused_exact<O: Ops>(
        &mut self,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
        shape: BatchLoops,
    ) -> Option<CompensationFlags> {
        if !self.fast {
            return None;
        }
        let t = &input.temperature_c[start..start + len];
        let poly = self
            .model
            .local_polynomial(&mut self.cursors[0], t, self.guard.node_range())?;
        let (done, flags) = self.fused_any::<O>(&poly, input, output, start, len, shape);
        (done == len).then_some(flags)
    }

    /// [`Self::fused`] at the polynomial's degree.
    #[inline(always)]
    fn fused_any<O: Ops>(
        &self,
        poly: &LocalPolynomial<M::Scalar, P>,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
        shape: BatchLoops,
    ) -> (usize, CompensationFlags) {
        match poly.degree {
            1 => self.fused::<1, O>(poly, input, output, start, len, shape),
            2 => self.fused::<2, O>(poly, input, output, start, len, shape),
            3 => self.fused::<3, O>(poly, input, output, start, len, shape),
            _ => (0, CompensationFlags::empty()),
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

    /// Parameters by Horner's rule of degree `D`, the fast kernel and the flags, fused over the
    /// blocks of `[start, start + len)` (fast path only, so `P = 9`) up to the first block with
    /// a temperature outside the polynomial's valid interval: the samples done, and their flags.
    #[inline(always)]
    fn fused<const D: usize, O: Ops>(
        &self,
        poly: &LocalPolynomial<M::Scalar, P>,
        input: &BatchInput<'_, M::Scalar>,
        output: &mut BatchOutput<'_, M::Scalar>,
        start: usize,
        len: usize,
        shape: BatchLoops,
    ) -> (usize, CompensationFlags) {
        // The accelerometer scale factors must be provably positive over the run, so that the
        // loop divides without a per-sample test (else the general path tests each sample).
        if !poly.positive_on_valid(6..9) {
            return (0, CompensationFlags::empty());
        }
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
        let valid = poly.valid;
        // Two instantiations of the loop: one segment (no selects at all), or two pieces.
        match (&upper, input.bias_weight) {
            (None, BiasWeight::Constant(w)) => fused_run::<_, O, D, false, _>(
                &lower,
                &lower,
                M::Scalar::INFINITY,
                valid,
                t,
                x,
                outs,
                flags,
                ConstantWeight(w),
                shape,
            ),
            (None, BiasWeight::PerSample(w)) => fused_run::<_, O, D, false, _>(
                &lower,
                &lower,
                M::Scalar::INFINITY,
                valid,
                t,
                x,
                outs,
                flags,
                &w[range],
                shape,
            ),
            (Some((from, k2)), BiasWeight::Constant(w)) => fused_run::<_, O, D, true, _>(
                &lower,
                k2,
                *from,
                valid,
                t,
                x,
                outs,
                flags,
                ConstantWeight(w),
                shape,
            ),
            (Some((from, k2)), BiasWeight::PerSample(w)) => fused_run::<_, O, D, true, _>(
                &lower, k2, *from, valid, t, x, outs, flags, &w[range], shape,
            ),
        }
    }
}

/// The bias weights of a fused run: one for all, or one per sample.
trait Weights<F>: Copy {
    /// `Some(all good)` when every sample has the same weight (tested once, not per sample).
    fn constant_ok(&self) -> Option<bool>;
    /// The weight of sample `i`.
    fn at(&self, i: usize) -> F;
    /// The weights of samples `range`.
    fn sub(self, range: core::ops::Range<usize>) -> Self;
}

/// One weight for every sample.
#[derive(Clone, Copy)]
struct ConstantWeight<F>(F);

impl<F: Real> Weights<F> for ConstantWeight<F> {
    #[inline(always)]
    fn constant_ok(&self) -> Option<bool> {
        Some(weight_ok(self.0))
    }

    #[inline(always)]
    fn at(&self, _: usize) -> F {
        self.0
    }

    #[inline(always)]
    fn sub(self, _: core::ops::Range<usize>) -> Self {
        self
    }
}

impl<F: Real> Weights<F> for &[F] {
    #[inline(always)]
    fn constant_ok(&self) -> Option<bool> {
        None
    }

    #[inline(always)]
    fn at(&self, i: usize) -> F {
        self[i]
    }

    #[inline(always)]
    fn sub(self, range: core::ops::Range<usize>) -> Self {
        &self[range]
    }
}

/// [`fused_loop`] over the blocks of a run, with its coefficients set up once, up to the first
/// block with a temperature outside `valid`: the samples done, and the union of their flags.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the loop's data, kept in locals for the vectoriser
fn fused_run<F: Real, O: Ops, const D: usize, const TWO: bool, W: Weights<F>>(
    k: &FusedCoefficients<F, D>,
    k2: &FusedCoefficients<F, D>,
    from: F,
    valid: (F, F),
    t: &[F],
    x: [&[F]; 6],
    outs: [&mut [F]; 6],
    flags: &mut [CompensationFlags],
    weights: W,
    shape: BatchLoops,
) -> (usize, CompensationFlags) {
    let n = t.len();
    // One loop per triad from memory, or where the registers hold a whole triad's kernel.
    let whole = n > STREAMING_SAMPLES || shape == BatchLoops::WholeTriad;
    let [o0, o1, o2, o3, o4, o5] = outs;
    let (mut done, mut union) = (0, CompensationFlags::empty());
    while done < n {
        let r = done..done + FUSED_BLOCK.min(n - done);
        let block = fused_loop::<F, O, D, TWO>(
            k,
            k2,
            from,
            valid,
            &t[r.clone()],
            [
                &x[0][r.clone()],
                &x[1][r.clone()],
                &x[2][r.clone()],
                &x[3][r.clone()],
                &x[4][r.clone()],
                &x[5][r.clone()],
            ],
            [
                &mut o0[r.clone()],
                &mut o1[r.clone()],
                &mut o2[r.clone()],
                &mut o3[r.clone()],
                &mut o4[r.clone()],
                &mut o5[r.clone()],
            ],
            &mut flags[r.clone()],
            weights.sub(r.clone()),
            whole,
        );
        match block {
            Some(f) => union |= f,
            None => break,
        }
        done = r.end;
    }
    (done, union)
}

/// The loop-invariant data of the fused kernel.
#[derive(Clone, Copy)]
struct FusedCoefficients<F: Real, const D: usize> {
    c: [[F; D]; 9],
    top: [F; 9],
    center: F,
    scale: F,
    kg: crate::compensator::M3<F>,
    mi: crate::compensator::M3<F>,
}

/// The fused loop over one block: every slice has the block's length, so there are no bounds
/// checks and the compiler vectorises across samples. With `TWO`, samples from `from` on use
/// the second piece `k2` (branch-free selects); without, there is one piece and no select.
///
/// With `whole`, one loop per triad (32 vector registers hold its invariants, or the run is
/// streamed from memory, where a pass less over the outputs is worth more than spills);
/// without, two loops per triad so that each one's loop-invariant coefficients fit in 16
/// registers ([`BatchLoops`], docs/temperature.md §3.5.3): the parameters and the unbiased (and,
/// for the accelerometer, scaled) input, written to the outputs, then the matrix product in
/// place. The first loop also tests the temperatures against `valid`: one outside, and the
/// block is left to the caller (`None`). The scale factors are divided by without a sign test:
/// the caller has proven them positive ([`LocalPolynomial::positive_on_valid`]). Each
/// operation is the per-sample kernel's ([`fast_kernel`]), in its order, so the bits are the
/// same.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the loop's data, kept in locals for the vectoriser
fn fused_loop<F: Real, O: Ops, const D: usize, const TWO: bool>(
    k: &FusedCoefficients<F, D>,
    k2: &FusedCoefficients<F, D>,
    from: F,
    valid: (F, F),
    t: &[F],
    x: [&[F]; 6],
    outs: [&mut [F]; 6],
    flags: &mut [CompensationFlags],
    weights: impl Weights<F>,
    whole: bool,
) -> Option<CompensationFlags> {
    // The pieces by value: a select between two of their coefficients is then a blend of two
    // registers, where between two places in memory the compiler made it a gather.
    let (k, k2) = (&{ *k }, &{ *k2 });
    let len = t.len();
    let weights = weights.sub(0..len);
    let weight = |i: usize| weights.at(i);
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
    let none = F::Count::default();
    // A constant weight is tested once; per-sample weights in the accelerometer loop.
    let per_sample_weights = weights.constant_ok().is_none();
    let mut bad_weights = F::count(weights.constant_ok() == Some(false));
    let mut inside = true;
    // OR of `non_finite_bits` of each triad's output sum: not zero when one is not finite.
    let mut suspects = none;
    // The flags are not built in the loops. In range, a sample with a good weight has a flag only
    // when the sum of a triad's outputs is not finite (`sample_flags`: a NaN or infinite input
    // makes its whole triad's output so): the loops test those sums and the bad weights, and
    // only a block where one fails has its flags built sample by sample, by the function every
    // other path uses.
    if whole {
        for i in 0..len {
            let hi = TWO && t[i] >= from;
            let u = local_u(k, k2, hi, t[i]);
            let b: [F; 3] = core::array::from_fn(|j| horner::<F, O, D>(k, k2, hi, j, u));
            let g = gyro_kernel::<F, O>(&k.kg, b, [x[0][i], x[1][i], x[2][i]], weight(i));
            (o0[i], o1[i], o2[i]) = (g[0], g[1], g[2]);
            inside &= (t[i] >= valid.0) & (t[i] < valid.1);
            suspects = suspects | sum3(g).non_finite_bits();
        }
        if !inside {
            return None;
        }
        for i in 0..len {
            let hi = TWO && t[i] >= from;
            let u = local_u(k, k2, hi, t[i]);
            let v: [F; 6] = core::array::from_fn(|j| horner::<F, O, D>(k, k2, hi, j + 3, u));
            let w = weight(i);
            let a = mat_vec::<F, O>(
                &k.mi,
                accel_scaled_positive::<F, O>(v, [x[3][i], x[4][i], x[5][i]], w),
            );
            (o3[i], o4[i], o5[i]) = (a[0], a[1], a[2]);
            suspects = suspects | sum3(a).non_finite_bits();
            if per_sample_weights {
                bad_weights = bad_weights | F::count(!weight_ok(w));
            }
        }
    } else {
        for i in 0..len {
            let hi = TWO && t[i] >= from;
            let u = local_u(k, k2, hi, t[i]);
            let b: [F; 3] = core::array::from_fn(|j| horner::<F, O, D>(k, k2, hi, j, u));
            let ug = gyro_unbiased::<F, O>(b, [x[0][i], x[1][i], x[2][i]], weight(i));
            (o0[i], o1[i], o2[i]) = (ug[0], ug[1], ug[2]);
            inside &= (t[i] >= valid.0) & (t[i] < valid.1);
        }
        if !inside {
            return None;
        }
        for i in 0..len {
            let g = mat_vec::<F, O>(&k.kg, [o0[i], o1[i], o2[i]]);
            (o0[i], o1[i], o2[i]) = (g[0], g[1], g[2]);
            suspects = suspects | sum3(g).non_finite_bits();
        }
        for i in 0..len {
            let hi = TWO && t[i] >= from;
            let u = local_u(k, k2, hi, t[i]);
            let v: [F; 6] = core::array::from_fn(|j| horner::<F, O, D>(k, k2, hi, j + 3, u));
            let w = weight(i);
            let ua = accel_scaled_positive::<F, O>(v, [x[3][i], x[4][i], x[5][i]], w);
            (o3[i], o4[i], o5[i]) = (ua[0], ua[1], ua[2]);
            if per_sample_weights {
                bad_weights = bad_weights | F::count(!weight_ok(w));
            }
        }
        for i in 0..len {
            let a = mat_vec::<F, O>(&k.mi, [o3[i], o4[i], o5[i]]);
            (o3[i], o4[i], o5[i]) = (a[0], a[1], a[2]);
            suspects = suspects | sum3(a).non_finite_bits();
        }
    }
    if suspects == none && bad_weights == none {
        flags.fill(CompensationFlags::empty());
        return Some(CompensationFlags::empty());
    }
    let mut union = CompensationFlags::empty();
    for (i, flag) in flags.iter_mut().enumerate() {
        let gyro = [x[0][i], x[1][i], x[2][i]];
        let accel = [x[3][i], x[4][i], x[5][i]];
        let (g, a) = ([o0[i], o1[i], o2[i]], [o3[i], o4[i], o5[i]]);
        *flag = sample_flags(CompensationFlags::empty(), gyro, accel, weight(i), g, a);
        union |= *flag;
    }
    Some(union)
}

/// The local variable of the sample's piece.
#[inline(always)]
fn local_u<F: Real, const D: usize>(
    k: &FusedCoefficients<F, D>,
    k2: &FusedCoefficients<F, D>,
    hi: bool,
    t: F,
) -> F {
    let center = if hi { k2.center } else { k.center };
    (t - center) * k.scale
}

/// Parameter `j` by Horner's rule in `u`, from the sample's piece.
#[inline(always)]
fn horner<F: Real, O: Ops, const D: usize>(
    k: &FusedCoefficients<F, D>,
    k2: &FusedCoefficients<F, D>,
    hi: bool,
    j: usize,
    u: F,
) -> F {
    let mut p = if hi { k2.top[j] } else { k.top[j] };
    for m in (0..D).rev() {
        p = O::fma(p, u, if hi { k2.c[j][m] } else { k.c[j][m] });
    }
    p
}

/// The whole batch as one operation for [`pulp::Arch::dispatch`].
struct BatchOp<'c, 's, 'i, 'b, 'o, 'p, M: TemperatureModel<P>, const P: usize> {
    comp: &'c mut ThermalCompensator<M, P>,
    scratch: Scratch<'s, M::Scalar, P>,
    input: &'i BatchInput<'b, M::Scalar>,
    output: &'o mut BatchOutput<'p, M::Scalar>,
    n: usize,
}

impl<M: ChunkKernel<P>, const P: usize> pulp::WithSimd for BatchOp<'_, '_, '_, '_, '_, '_, M, P> {
    type Output = CompensationFlags;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> CompensationFlags {
        let shape = self.comp.batch_loops.resolve::<S>();
        // Inside the dispatched function: `FusedOps` compiles to FMA instructions here.
        match self.comp.arithmetic {
            Arithmetic::Separate => self.blocks::<SeparateOps>(shape),
            Arithmetic::Fused => self.blocks::<FusedOps>(shape),
        }
    }
}

impl<M: ChunkKernel<P>, const P: usize> BatchOp<'_, '_, '_, '_, '_, '_, M, P> {
    /// The batch in the arithmetic `O`: fused runs where they apply, otherwise one block at a
    /// time in chunks, each fused if one polynomial covers it or by the general path.
    #[inline(always)]
    fn blocks<O: Ops>(mut self, shape: BatchLoops) -> CompensationFlags {
        let mut all = CompensationFlags::empty();
        let mut block = 0;
        while block < self.n {
            let (done, flags) =
                self.comp
                    .try_fused_run::<O>(self.input, self.output, block, self.n - block, shape);
            all |= flags;
            if done > 0 {
                block += done;
                continue;
            }
            let block_len = FUSED_BLOCK.min(self.n - block);
            let mut start = block;
            while start < block + block_len {
                let len = CHUNK.min(block + block_len - start);
                all |=
                    match self
                        .comp
                        .try_fused_exact::<O>(self.input, self.output, start, len, shape)
                    {
                        Some(flags) => flags,
                        None => self.comp.chunk::<O>(
                            self.scratch.get(),
                            self.input,
                            self.output,
                            start,
                            len,
                        ),
                    };
                start += len;
            }
            block += block_len;
        }
        all
    }
}

/// The general path's scratch: the caller's, or made on first use.
enum Scratch<'s, F: Real, const P: usize> {
    /// Given by the caller.
    Caller(&'s mut BatchScratch<F, P>),
    /// Made when a chunk first needs it (in the caller's frame: never moved).
    Own(&'s mut Option<BatchScratch<F, P>>),
}

impl<F: Real, const P: usize> Scratch<'_, F, P> {
    #[inline(always)]
    fn get(&mut self) -> &mut BatchScratch<F, P> {
        match self {
            Scratch::Caller(s) => s,
            Scratch::Own(own) => own.get_or_insert_with(BatchScratch::default),
        }
    }
}
