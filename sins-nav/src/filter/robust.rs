//! Robust weighting of the GNSS components (docs/filter.md §8.11).

/// How GNSS components are down-weighted.
///
/// Robust weighting of the GNSS components (docs/filter.md §8.11).
///
/// Beside the hard chi-square gate (which rejects a whole fix), each component `i` of a GNSS
/// innovation is judged by its standardised value `u_i = z_i / √S_ii` (with the nominal `R`), and
/// its noise variance is inflated, `R_ii ← R_ii / w(u_i)`, instead of dropping the fix:
///
/// * **IGG-III** (Yang, Song and Xu 2002): `w = 1` for `|u| ≤ k₀`,
///   `w = (k₀/|u|) ((k₁ − |u|)/(k₁ − k₀))²` for `k₀ < |u| ≤ k₁`, and the component is dropped
///   (`w = 0`, an infinite variance) beyond `k₁`;
/// * **Huber** (Huber 1964): `w = 1` for `|u| ≤ k`, `w = k/|u|` beyond.
///
/// A component in the core of the distribution keeps its weight, so a consistent filter is
/// unchanged; an outlying one pulls the state less, and the Joseph update with the inflated `R`
/// stays a valid covariance update. The weights are computed once from the prior innovation
/// covariance (one reweighting step, not an iteration).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum RobustWeighting {
    /// No down-weighting: only the gate.
    None,
    /// Huber's weight with threshold `k` (in sigmas).
    Huber {
        /// Threshold \[σ\], > 0.
        k: f64,
    },
    /// The IGG-III weight with thresholds `k0 < k1` (in sigmas).
    Igg3 {
        /// Below: full weight \[σ\], > 0.
        k0: f64,
        /// Beyond: the component is dropped \[σ\], > `k0`.
        k1: f64,
    },
}

impl Default for RobustWeighting {
    /// IGG-III with `k₀ = 3`, `k₁ = 6`: a consistent filter's components are down-weighted with
    /// probability 0.27% each.
    fn default() -> Self {
        RobustWeighting::Igg3 { k0: 3.0, k1: 6.0 }
    }
}

impl RobustWeighting {
    /// The weight of a component with standardised innovation `u` (in `[0, 1]`; 1 for a NaN).
    #[inline]
    pub fn weight(&self, u: f64) -> f64 {
        let a = u.abs();
        if !a.is_finite() {
            return if a.is_nan() { 1.0 } else { 0.0 };
        }
        match *self {
            RobustWeighting::None => 1.0,
            RobustWeighting::Huber { k } => {
                if a <= k {
                    1.0
                } else {
                    k / a
                }
            }
            RobustWeighting::Igg3 { k0, k1 } => {
                if a <= k0 {
                    1.0
                } else if a <= k1 {
                    let t = (k1 - a) / (k1 - k0);
                    k0 / a * t * t
                } else {
                    0.0
                }
            }
        }
    }

    /// Checks the thresholds.
    pub(crate) fn validate(&self) -> Result<(), (&'static str, f64, &'static str)> {
        match *self {
            RobustWeighting::None => Ok(()),
            RobustWeighting::Huber { k } => {
                if k.is_finite() && k > 0.0 {
                    Ok(())
                } else {
                    Err(("Huber threshold", k, "must be finite and > 0"))
                }
            }
            RobustWeighting::Igg3 { k0, k1 } => {
                if !(k0.is_finite() && k0 > 0.0) {
                    Err(("IGG-III k0", k0, "must be finite and > 0"))
                } else if !(k1.is_finite() && k1 > k0) {
                    Err(("IGG-III k1", k1, "must be finite and > k0"))
                } else {
                    Ok(())
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_follow_their_definitions() {
        let igg = RobustWeighting::Igg3 { k0: 3.0, k1: 6.0 };
        assert_eq!(igg.weight(0.0), 1.0);
        assert_eq!(igg.weight(-3.0), 1.0);
        // Halfway: (3/4.5) (1.5/3)² = 1/6.
        assert!((igg.weight(4.5) - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(igg.weight(6.0), 0.0);
        assert_eq!(igg.weight(-7.0), 0.0);
        // Continuous at k0 and decreasing.
        assert!((igg.weight(3.0 + 1e-9) - 1.0).abs() < 1e-8);
        let mut last = 1.0;
        for i in 0..100 {
            let w = igg.weight(3.0 + 0.03 * i as f64);
            assert!(w <= last);
            last = w;
        }
        let huber = RobustWeighting::Huber { k: 2.0 };
        assert_eq!(huber.weight(1.5), 1.0);
        assert!((huber.weight(-8.0) - 0.25).abs() < 1e-15);
        assert_eq!(RobustWeighting::None.weight(100.0), 1.0);
        assert_eq!(igg.weight(f64::INFINITY), 0.0);
        assert!(
            RobustWeighting::Igg3 { k0: 3.0, k1: 2.0 }
                .validate()
                .is_err()
        );
        assert!(RobustWeighting::Huber { k: -1.0 }.validate().is_err());
    }
}
