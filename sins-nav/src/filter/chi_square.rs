//! Chi-square probabilities and quantiles, for the innovation gate and the consistency tests
//! (docs/filter.md §8.5).
//!
//! `P(χ²_m ≤ x)` is the regularised lower incomplete gamma function `P(m/2, x/2)`, evaluated by
//! its power series below `x/2 < m/2 + 1` and by the Legendre continued fraction (modified Lentz)
//! above, each to about 1e-15 relative; `ln Γ` by the Lanczos approximation (g = 7, nine terms).
//! Quantiles are found by bisection to the last bit of the bracket, so they are exact to the
//! accuracy of the distribution function. Upper-tail probabilities are computed directly (never
//! as `1 − P`), so tails down to 1e-300 are resolved.

use sins_model::math;

/// `ln Γ(a)` for `a > 0` (Lanczos, g = 7).
pub fn ln_gamma(a: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if a < 0.5 {
        // Reflection: Γ(a) Γ(1 − a) = π / sin(π a).
        let pi = core::f64::consts::PI;
        return math::ln(pi / math::sin(pi * a).abs()) - ln_gamma(1.0 - a);
    }
    let x = a - 1.0;
    let mut sum = C[0];
    for (k, &c) in C.iter().enumerate().skip(1) {
        sum += c / (x + k as f64);
    }
    let t = x + G + 0.5;
    0.5 * math::ln(2.0 * core::f64::consts::PI) + (x + 0.5) * math::ln(t) - t + math::ln(sum)
}

/// The regularised incomplete gamma functions `(P(a, x), Q(a, x))`, `P + Q = 1`, for `a > 0`,
/// `x ≥ 0`.
pub fn regularized_gamma(a: f64, x: f64) -> (f64, f64) {
    if !(a > 0.0) || !(x >= 0.0) {
        return (f64::NAN, f64::NAN);
    }
    if x == 0.0 {
        return (0.0, 1.0);
    }
    if x.is_infinite() {
        return (1.0, 0.0);
    }
    let log_prefix = a * math::ln(x) - x - ln_gamma(a);
    if x < a + 1.0 {
        // Series: P = e^{−x} x^a / Γ(a + 1) Σ x^n / ((a + 1)…(a + n)).
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-17 {
                break;
            }
        }
        let p = (math::exp(log_prefix) * sum).min(1.0);
        (p, 1.0 - p)
    } else {
        // Continued fraction for Q (modified Lentz).
        const TINY: f64 = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        let q = (math::exp(log_prefix) * h).min(1.0);
        (1.0 - q, q)
    }
}

/// `P(χ²_dof ≤ x)`.
pub fn chi_square_cdf(dof: f64, x: f64) -> f64 {
    regularized_gamma(0.5 * dof, 0.5 * x).0
}

/// `P(χ²_dof > x)`, computed directly (accurate in the far tail).
pub fn chi_square_tail(dof: f64, x: f64) -> f64 {
    regularized_gamma(0.5 * dof, 0.5 * x).1
}

/// The `x` with `P(χ²_dof > x) = tail` (`0 < tail < 1`), by bisection.
pub fn chi_square_upper_quantile(dof: f64, tail: f64) -> f64 {
    if !(dof > 0.0 && tail > 0.0 && tail < 1.0) {
        return f64::NAN;
    }
    let mut hi = dof.max(1.0);
    while chi_square_tail(dof, hi) > tail {
        hi *= 2.0;
        if hi > 1e300 {
            return f64::INFINITY;
        }
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if chi_square_tail(dof, mid) > tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The `x` with `P(χ²_dof ≤ x) = p` (`0 < p < 1`).
pub fn chi_square_quantile(dof: f64, p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    // Bisection on the lower tail for small p (accurate there), on the upper tail otherwise.
    if p > 0.5 {
        return chi_square_upper_quantile(dof, 1.0 - p);
    }
    let mut hi = dof.max(1.0);
    while chi_square_cdf(dof, hi) < p {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if chi_square_cdf(dof, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The probability that a standard normal deviate exceeds `k` in magnitude: `P(χ²_1 > k²)`.
pub fn normal_two_sided_tail(k: f64) -> f64 {
    chi_square_tail(1.0, k * k)
}

/// The innovation gate of a `dof`-dimensional measurement for `gating_sigma = k`: the
/// chi-square quantile whose upper tail equals the two-sided tail of a `k`-sigma normal deviate
/// (for one dimension exactly `k²`).
pub fn gate_threshold(dof: usize, k: f64) -> f64 {
    chi_square_upper_quantile(dof as f64, normal_two_sided_tail(k))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_function_at_integers_and_halves() {
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-13);
        assert!((ln_gamma(0.5) - core::f64::consts::PI.sqrt().ln()).abs() < 1e-13);
        assert!((ln_gamma(75.0) - (1..75).map(|k| (k as f64).ln()).sum::<f64>()).abs() < 1e-10);
    }

    #[test]
    fn known_quantiles() {
        // Tabulated chi-square quantiles.
        for (dof, p, x) in [
            (1.0, 0.95, 3.841_458_820_694_124),
            (3.0, 0.99, 11.344_866_730_144_373),
            (3.0, 0.005, 0.071_721_774_586_492),
            (6.0, 0.995, 18.547_584_178_511_1),
            (150.0, 0.995, 198.360_205_998_645_43),
        ] {
            let q = chi_square_quantile(dof, p);
            assert!((q - x).abs() < 1e-9 * x, "dof {dof} p {p}: {q} vs {x}");
        }
    }

    #[test]
    fn one_dimensional_gate_is_k_squared() {
        for k in [1.0, 3.0, 5.0, 8.0] {
            let g = gate_threshold(1, k);
            assert!((g - k * k).abs() < 1e-9 * k * k, "{k}: {g}");
        }
        // The far tail is resolved: 5 sigma is 5.7e-7.
        assert!((normal_two_sided_tail(5.0) - 5.733_031_437_583_892e-7).abs() < 1e-18);
    }
}
