//! Measurements of the integration filter and the Kalman update (docs/filter.md §8.4, §8.5).
//!
//! Every update is Joseph-form, `P⁺ = (I − K H) P (I − K H)ᵀ + K R Kᵀ`, computed in `O(n² m)`
//! from `P Hᵀ` without forming `I − K H`, then symmetrised; when the update shrinks a variance
//! by more than [`FACTORED_RATIO`] (a fix of centimetres on a prior of kilometres), where that
//! form cancels catastrophically, the factored product `(I − KH) P (I − KH)ᵀ` is formed instead.
//! Before it, the innovation `z` is gated: with `S = H P Hᵀ + R`, the normalised innovation
//! squared `NIS = zᵀ S⁻¹ z` must not exceed the chi-square quantile of the configured gate; a
//! rejected measurement changes nothing and is counted ([`MeasurementReport::accepted`]).

use nalgebra::{SMatrix, SVector};

use super::recovery::ResetReport;
use super::robust::RobustWeighting;
use super::states::{STATES, StateMatrix, StateVector};

/// The largest GNSS position sigma accepted \[m\] (beyond, a fix says nothing; the square must
/// stay far from overflow in the covariance products).
pub const MAX_POSITION_SIGMA_M: f64 = 1.0e7;
/// The largest velocity sigma accepted \[m/s\] (GNSS, zero-velocity and vehicle constraints).
pub const MAX_VELOCITY_SIGMA_MPS: f64 = 1.0e4;
/// The largest angular-rate sigma accepted \[rad/s\] (zero-angular-rate updates).
pub const MAX_RATE_SIGMA_RAD_S: f64 = 10.0;

/// An update that leaves a variance below `1/FACTORED_RATIO` of its prior is recomputed in the
/// factored Joseph form (see the module docs).
pub const FACTORED_RATIO: f64 = 1.0e6;

/// One GNSS fix: a geodetic position with its east/north/up sigmas, optionally a velocity.
///
/// Every vector and sigma of the filter's API is in its navigation axes, east, north, up (the
/// axes of the filter's state and of the output sigmas); a receiver's north/east/
/// down values convert with [`sins_model::convention::permute`] (vectors) and
/// [`sins_model::convention::permute_sigmas`] (per-axis sigmas), or [`GnssVelocity::from_ned`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GnssEpoch {
    /// Time of validity \[ns\] (the IMU's time base).
    pub time_ns: i64,
    /// Latitude of the antenna \[rad\].
    pub lat_rad: f64,
    /// Longitude \[rad\].
    pub lon_rad: f64,
    /// Ellipsoidal height \[m\].
    pub height_m: f64,
    /// One-sigma position error \[m\] along east, north, up.
    pub sigma_enu_m: [f64; 3],
    /// The position error's cross-covariances \[m²\]: east–north, north–up, up–east (zeros:
    /// uncorrelated axes). With the sigmas they form the receiver's full 3 × 3 covariance, which
    /// must be positive definite; the update then whitens the fix by its Cholesky factor
    /// (docs/filter.md §8.22).
    pub cross_covariance_m2: [f64; 3],
    /// The antenna's velocity, when the receiver gives it.
    pub velocity: Option<GnssVelocity>,
}

/// A GNSS velocity: east, north, up, with sigmas in the same axes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GnssVelocity {
    /// Velocity \[m/s\], east, north, up.
    pub enu_mps: [f64; 3],
    /// One-sigma error \[m/s\], east, north, up.
    pub sigma_enu_mps: [f64; 3],
    /// Cross-covariances \[m²/s²\]: east–north, north–up, up–east (zeros: uncorrelated axes).
    pub cross_covariance_m2ps2: [f64; 3],
}

impl GnssVelocity {
    /// A velocity given north, east, down with its sigmas in the same axes, converted through
    /// [`sins_model::convention`] (exact).
    pub fn from_ned(velocity_ned_mps: [f64; 3], sigma_ned_mps: [f64; 3]) -> Self {
        let v = sins_model::convention::permute(&nalgebra::Vector3::from(velocity_ned_mps));
        Self {
            enu_mps: v.into(),
            sigma_enu_mps: sins_model::convention::permute_sigmas(&sigma_ned_mps),
            cross_covariance_m2ps2: [0.0; 3],
        }
    }
}

/// What a measurement observed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MeasurementKind {
    /// GNSS position (3 components).
    GnssPosition,
    /// GNSS position and velocity (6 components).
    GnssPositionVelocity,
    /// Zero velocity (3 components).
    ZeroVelocity,
    /// Zero angular rate: the corrected gyros see only the Earth's rate (3 components).
    ZeroAngularRate,
    /// Non-holonomic constraint: no lateral and no vertical velocity in the vehicle's axes (2
    /// components).
    NonHolonomic,
    /// A measurement defined by the user ([`super::Measurement`]): an identifier of the user's
    /// choosing and the number of components (1 to 6).
    User {
        /// The user's identifier (reports carry it back).
        id: u16,
        /// The number of components `m`.
        dimension: u8,
    },
}

impl MeasurementKind {
    /// The number of components `m`.
    pub const fn dimension(self) -> usize {
        match self {
            MeasurementKind::GnssPositionVelocity => 6,
            MeasurementKind::NonHolonomic => 2,
            MeasurementKind::User { dimension, .. } => dimension as usize,
            _ => 3,
        }
    }
}

/// The outcome of one measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MeasurementReport {
    /// What was measured.
    pub kind: MeasurementKind,
    /// The measurement's time \[ns\].
    pub time_ns: i64,
    /// The filter's time when it was applied \[ns\] (the measurement was mapped back to its own
    /// time).
    pub applied_at_ns: i64,
    /// Number of components `m`.
    pub dimension: usize,
    /// The innovation `z = predicted − measured` (first `m` entries): ENU axes for positions and
    /// velocities, body axes for angular rates, vehicle axes (right, up) for the non-holonomic
    /// constraint.
    pub innovation: [f64; 6],
    /// The innovation's standard deviations `√S_ii` (first `m` entries).
    pub innovation_sigma: [f64; 6],
    /// `zᵀ S⁻¹ z` with the measurement noise used (for GNSS, scaled by the adaptive scale of
    /// docs/filter.md §8.11.1): what the gate judged.
    pub nis: f64,
    /// The NIS of the position and of the velocity part of a GNSS fix with the receiver's own
    /// (nominal) sigmas, for the consistency statistics (NaN where absent).
    pub nis_parts: [f64; 2],
    /// The adaptive scales of the GNSS position and velocity variances applied (1 otherwise).
    pub noise_scale: [f64; 2],
    /// The gate it was compared with (infinite without a gate).
    pub gate: f64,
    /// False: rejected by the gate (or `S` not positive definite), or deferred while the
    /// heading is unknown; the state was not updated by it (unless it reset the state).
    pub accepted: bool,
    /// The robust weights of the components (first `m` entries; 1 = full weight, 0 = dropped).
    pub weights: [f64; 6],
    /// True when the fix came while the heading was unknown and in motion: kept for the heading
    /// alignment, not applied.
    pub deferred: bool,
    /// True when the fix was later than the filter's time: validated and held, applied by the
    /// `push` that reaches it (its own report then comes from
    /// [`super::GnssIns::take_held_report`]).
    pub held: bool,
    /// The reset this measurement caused, if any (the state was replaced from it).
    pub reset: Option<ResetReport>,
}

impl GnssEpoch {
    /// What the epoch measures: position, or position and velocity.
    pub fn kind(&self) -> MeasurementKind {
        if self.velocity.is_some() {
            MeasurementKind::GnssPositionVelocity
        } else {
            MeasurementKind::GnssPosition
        }
    }
}

impl MeasurementReport {
    /// The report of a GNSS epoch that was not applied (yet): held or deferred, no innovation.
    pub(crate) fn not_applied(epoch: &GnssEpoch, applied_at_ns: i64) -> Self {
        let kind = epoch.kind();
        Self {
            kind,
            time_ns: epoch.time_ns,
            applied_at_ns,
            dimension: kind.dimension(),
            innovation: [0.0; 6],
            innovation_sigma: [0.0; 6],
            nis: f64::NAN,
            nis_parts: [f64::NAN; 2],
            noise_scale: [1.0; 2],
            gate: f64::INFINITY,
            accepted: false,
            weights: [1.0; 6],
            deferred: false,
            held: false,
            reset: None,
        }
    }

    /// True when at least one component was down-weighted.
    pub fn downweighted(&self) -> bool {
        self.accepted && self.weights[..self.dimension].iter().any(|&w| w < 1.0)
    }
}

/// The result of a Kalman update.
pub(crate) struct Update {
    pub dx: StateVector,
    pub nis: f64,
    pub innovation_sigma: [f64; 6],
    pub accepted: bool,
}

/// Joseph-form update of `p` with innovation `z`, measurement matrix `h` and measurement noise
/// variances `r`, gated at `gate` (see the module docs). `p` is unchanged when rejected. (The
/// filter goes through [`weighted_update`]; this is its unweighted face, for the tests.)
#[cfg(test)]
pub(crate) fn kalman_update<const M: usize>(
    p: &mut StateMatrix,
    z: &SVector<f64, M>,
    h: &SMatrix<f64, M, STATES>,
    r: &SVector<f64, M>,
    gate: f64,
) -> Update {
    weighted_update(p, z, h, r, gate, &RobustWeighting::None).update
}

/// A gated, robustly weighted update (docs/filter.md §8.11).
pub(crate) struct WeightedUpdate {
    pub update: Update,
    /// The component weights (first `M`).
    pub weights: [f64; 6],
    /// The NIS of the first three and of the next three components (NaN where absent).
    pub nis_parts: [f64; 2],
    /// The prior innovation covariance `S = H P Hᵀ + R` (top-left `M × M`).
    pub s: SMatrix<f64, 6, 6>,
}

/// [`kalman_update`] with the robust weighting `robust` of the components (module
/// [`super::RobustWeighting`]): the gate judges the nominal NIS; the components are then down-weighted
/// by their standardised innovations and the update applied with the inflated noise.
pub(crate) fn weighted_update<const M: usize>(
    p: &mut StateMatrix,
    z: &SVector<f64, M>,
    h: &SMatrix<f64, M, STATES>,
    r: &SVector<f64, M>,
    gate: f64,
    robust: &RobustWeighting,
) -> WeightedUpdate {
    let pht: SMatrix<f64, STATES, M> = *p * h.transpose();
    let mut s: SMatrix<f64, M, M> = h * pht;
    for i in 0..M {
        s[(i, i)] += r[i];
    }
    let mut innovation_sigma = [0.0; 6];
    for i in 0..M {
        innovation_sigma[i] = sins_model::math::sqrt(s[(i, i)].max(0.0));
    }
    let mut out = WeightedUpdate {
        update: Update {
            dx: StateVector::zeros(),
            nis: f64::NAN,
            innovation_sigma,
            accepted: false,
        },
        weights: [1.0; 6],
        nis_parts: [f64::NAN; 2],
        s: SMatrix::<f64, 6, 6>::zeros(),
    };
    out.s.fixed_view_mut::<M, M>(0, 0).copy_from(&s);
    let Some(chol) = s.cholesky() else {
        return out;
    };
    let nis = z.dot(&chol.solve(z));
    out.update.nis = nis;
    for (part, start) in [(0, 0), (1, 3)] {
        if start + 3 <= M {
            let block = s.fixed_view::<3, 3>(start, start).into_owned();
            let zb = z.fixed_rows::<3>(start).into_owned();
            if let Some(c) = block.cholesky() {
                out.nis_parts[part] = zb.dot(&c.solve(&zb));
            }
        }
    }
    if !(nis <= gate) {
        return out;
    }
    let (mut z2, mut h2, mut r2) = (*z, *h, *r);
    let mut weighted = false;
    for i in 0..M {
        let w = robust.weight(z[i] / innovation_sigma[i]);
        out.weights[i] = w;
        if w < 1.0 {
            weighted = true;
            if w > 0.0 {
                r2[i] = r[i] / w;
            } else {
                // Dropped: no information from this component.
                z2[i] = 0.0;
                h2.row_mut(i).fill(0.0);
            }
        }
    }
    let dx = if weighted {
        let pht: SMatrix<f64, STATES, M> = *p * h2.transpose();
        let mut s: SMatrix<f64, M, M> = h2 * pht;
        for i in 0..M {
            s[(i, i)] += r2[i];
        }
        let Some(chol) = s.cholesky() else {
            return out;
        };
        joseph(p, &z2, &h2, &r2, &pht, &s, &chol)
    } else {
        joseph(p, z, h, r, &pht, &s, &chol)
    };
    out.update.dx = dx;
    out.update.accepted = true;
    out
}

/// The Joseph update itself (see the module docs), from `P Hᵀ`, `S` and its Cholesky factor;
/// returns `δx̂ = K z`.
fn joseph<const M: usize>(
    p: &mut StateMatrix,
    z: &SVector<f64, M>,
    h: &SMatrix<f64, M, STATES>,
    r: &SVector<f64, M>,
    pht: &SMatrix<f64, STATES, M>,
    s: &SMatrix<f64, M, M>,
    chol: &nalgebra::Cholesky<f64, nalgebra::Const<M>>,
) -> StateVector {
    // K = P Hᵀ S⁻¹, from S Kᵀ = (P Hᵀ)ᵀ.
    let k: SMatrix<f64, STATES, M> = chol.solve(&pht.transpose()).transpose();
    let dx = k * z;
    // A P = P − K (P Hᵀ)ᵀ;  (A P) Hᵀ = P Hᵀ − K (S − R);  P⁺ = A P − (A P Hᵀ) Kᵀ + K R Kᵀ.
    let ap = *p - k * pht.transpose();
    let mut s_minus_r = *s;
    for i in 0..M {
        s_minus_r[(i, i)] -= r[i];
    }
    let aph = pht - k * s_minus_r;
    let mut kr = k;
    for j in 0..M {
        kr.column_mut(j).scale_mut(r[j]);
    }
    let mut new = ap - aph * k.transpose() + kr * k.transpose();
    if (0..STATES).any(|i| !(new[(i, i)] * FACTORED_RATIO > p[(i, i)])) {
        // Catastrophic cancellation is possible: the factored form.
        let mut a = -(k * h);
        for i in 0..STATES {
            a[(i, i)] += 1.0;
        }
        new = a * *p * a.transpose() + kr * k.transpose();
    }
    *p = (new + new.transpose()) * 0.5;
    dx
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Joseph form equals the textbook `(I − KH) P (I − KH)ᵀ + K R Kᵀ`.
    #[test]
    fn joseph_update_matches_the_direct_formula() {
        let mut p = StateMatrix::from_fn(|i, j| if i == j { 1.0 + i as f64 } else { 0.0 });
        for i in 0..STATES - 1 {
            p[(i, i + 1)] = 0.3;
            p[(i + 1, i)] = 0.3;
        }
        let h = SMatrix::<f64, 3, STATES>::from_fn(|i, j| ((i * 5 + j * 3) % 7) as f64 - 3.0);
        let r = SVector::<f64, 3>::new(0.5, 0.7, 0.9);
        let z = SVector::<f64, 3>::new(0.1, -0.2, 0.3);
        let p0 = p;
        let u = kalman_update(&mut p, &z, &h, &r, f64::INFINITY);
        assert!(u.accepted);
        let s = h * p0 * h.transpose() + SMatrix::<f64, 3, 3>::from_diagonal(&r);
        let k = p0 * h.transpose() * s.try_inverse().unwrap();
        let a = StateMatrix::identity() - k * h;
        let direct =
            a * p0 * a.transpose() + k * SMatrix::<f64, 3, 3>::from_diagonal(&r) * k.transpose();
        assert!((p - direct).abs().max() < 1e-12 * direct.abs().max());
        assert!((u.dx - k * z).abs().max() < 1e-14);
        // Gated out: nothing changes.
        let mut q = p0;
        let u = kalman_update(&mut q, &(z * 100.0), &h, &r, 1.0);
        assert!(!u.accepted && q == p0 && u.nis > 1.0);
    }
}
