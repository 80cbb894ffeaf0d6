//! How the compensation kernel rounds: fused multiply-add or separate products and sums, chosen
//! once when a compensator is built (docs/temperature.md §3.5.2).

use crate::real::Real;

/// The rounding of the compensation kernel's products and sums.
///
/// Chosen once per compensator ([`Arithmetic::detect`] by default, or given with
/// [`crate::ThermalCompensator::with_arithmetic`]) and used by both the per-sample and the batch
/// paths, so that on one machine the two stay bit-identical. The polynomial models' Horner steps
/// ([`crate::TemperatureModel::evaluate_with`]) and the kernel `K⁻¹ (ΔN − b Δt)` fuse; the RBF
/// network's evaluation does not. The two arithmetics differ by at most
/// [`FUSED_DIFFERENCE_ULPS`] units in the last place of each component's magnitude scale
/// (docs/temperature.md §3.5.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Arithmetic {
    /// Each product and each sum rounded on its own (`a * b + c`): the portable arithmetic of
    /// every machine and of the `no_std` build, identical to the workspace before fused
    /// multiply-add.
    #[default]
    Separate,
    /// Fused multiply-add (`a.mul_add(b, c)`, one rounding): selected where the CPU has it
    /// (x86-64 with AVX2 and FMA, detected at run time). Forced on a CPU without it, the result
    /// is the same (the standard library's `mul_add` is correctly rounded) but slow.
    Fused,
}

/// The largest difference between [`Arithmetic::Fused`] and [`Arithmetic::Separate`] in a
/// compensated component, in units of `u = ε/2` (`f64::EPSILON / 2` or `f32::EPSILON / 2`, the
/// unit roundoff) of that component's magnitude scale `Σ_j |K⁻¹_ij| (|ΔN_j| + |b_j Δt|) / S_j`:
/// twice the bound `γ₁₀ ≈ 10u` of either evaluation against the exact one (at most ten roundings
/// in a row: three Horner steps of a cubic parameter, then seven in the kernel).
pub const FUSED_DIFFERENCE_ULPS: f64 = 20.0;

impl Arithmetic {
    /// `a · b + c` in this arithmetic (the models' Horner steps and the kernel's products).
    #[inline(always)]
    pub fn mul_add<F: Real>(self, a: F, b: F, c: F) -> F {
        match self {
            Arithmetic::Separate => a * b + c,
            Arithmetic::Fused => a.mul_add(b, c),
        }
    }

    /// The arithmetic of this machine: [`Arithmetic::Fused`] on x86-64 with AVX2 and FMA (run-time
    /// detection with `std`; the compile-time target features without), else
    /// [`Arithmetic::Separate`].
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if pulp::x86::V3::try_new().is_some() {
                return Arithmetic::Fused;
            }
        }
        Arithmetic::Separate
    }
}

/// The arithmetic as a type, for the kernels' monomorphised loops.
pub(crate) trait Ops {
    /// The arithmetic this type stands for.
    const ARITHMETIC: Arithmetic;
    /// `a · b + c`.
    #[inline(always)]
    fn fma<F: Real>(a: F, b: F, c: F) -> F {
        Self::ARITHMETIC.mul_add(a, b, c)
    }
}

/// [`Arithmetic::Separate`].
pub(crate) struct SeparateOps;

impl Ops for SeparateOps {
    const ARITHMETIC: Arithmetic = Arithmetic::Separate;
}

/// [`Arithmetic::Fused`].
pub(crate) struct FusedOps;

impl Ops for FusedOps {
    const ARITHMETIC: Arithmetic = Arithmetic::Fused;
}
