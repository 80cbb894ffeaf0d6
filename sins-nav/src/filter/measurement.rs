//! Measurements of the integration filter and the Kalman update (docs/filter.md §8.4, §8.5).
//!
//! Every update is Joseph-form, `P⁺ = (I − K H) P (I − K H)ᵀ + K R Kᵀ`, computed in `O(n² m)`
//! from `P Hᵀ` without forming `I − K H`, then symmetrised. Before it, the innovation `z` is
//! gated: with `S = H P Hᵀ + R`, the normalised innovation squared `NIS = zᵀ S⁻¹ z` must not
//! exceed the chi-square quantile of the configured gate; a rejected measurement changes
//! nothing and is counted ([`MeasurementReport::accepted`]).

use nalgebra::{SMatrix, SVector};

use super::states::{STATES, StateMatrix, StateVector};

/// One GNSS fix: a geodetic position with its north/east/down sigmas, optionally a velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssEpoch {
    /// Time of validity \[ns\] (the IMU's time base).
    pub time_ns: i64,
    /// Latitude of the antenna \[rad\].
    pub lat_rad: f64,
    /// Longitude \[rad\].
    pub lon_rad: f64,
    /// Ellipsoidal height \[m\].
    pub height_m: f64,
    /// One-sigma position error \[m\], north, east, down.
    pub sigma_ned_m: [f64; 3],
    /// The antenna's velocity, when the receiver gives it.
    pub velocity: Option<GnssVelocity>,
}

/// A GNSS velocity: north, east, down, with sigmas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssVelocity {
    /// Velocity \[m/s\], north, east, down.
    pub ned_mps: [f64; 3],
    /// One-sigma error \[m/s\], north, east, down.
    pub sigma_ned_mps: [f64; 3],
}

/// What a measurement observed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeasurementKind {
    /// GNSS position (3 components).
    GnssPosition,
    /// GNSS position and velocity (6 components).
    GnssPositionVelocity,
    /// Zero velocity (3 components).
    ZeroVelocity,
    /// Non-holonomic constraint: no lateral and no vertical body velocity (2 components).
    NonHolonomic,
}

/// The outcome of one measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    /// velocities, body axes (right, up) for the non-holonomic constraint.
    pub innovation: [f64; 6],
    /// The innovation's standard deviations `√S_ii` (first `m` entries).
    pub innovation_sigma: [f64; 6],
    /// `zᵀ S⁻¹ z`.
    pub nis: f64,
    /// The gate it was compared with (infinite without a gate).
    pub gate: f64,
    /// False: rejected by the gate (or `S` not positive definite), nothing applied.
    pub accepted: bool,
}

/// The result of a Kalman update.
pub(crate) struct Update {
    pub dx: StateVector,
    pub nis: f64,
    pub innovation_sigma: [f64; 6],
    pub accepted: bool,
}

/// Joseph-form update of `p` with innovation `z`, measurement matrix `h` and measurement noise
/// variances `r`, gated at `gate` (see the module docs). `p` is unchanged when rejected.
pub(crate) fn kalman_update<const M: usize>(
    p: &mut StateMatrix,
    z: &SVector<f64, M>,
    h: &SMatrix<f64, M, STATES>,
    r: &SVector<f64, M>,
    gate: f64,
) -> Update {
    let pht: SMatrix<f64, STATES, M> = *p * h.transpose();
    let mut s: SMatrix<f64, M, M> = h * pht;
    for i in 0..M {
        s[(i, i)] += r[i];
    }
    let mut innovation_sigma = [0.0; 6];
    for i in 0..M {
        innovation_sigma[i] = sins_model::math::sqrt(s[(i, i)].max(0.0));
    }
    let rejected = Update {
        dx: StateVector::zeros(),
        nis: f64::NAN,
        innovation_sigma,
        accepted: false,
    };
    let Some(chol) = s.cholesky() else {
        return rejected;
    };
    let s_inv_z = chol.solve(z);
    let nis = z.dot(&s_inv_z);
    if !(nis <= gate) {
        return Update { nis, ..rejected };
    }
    // K = P Hᵀ S⁻¹, from S Kᵀ = (P Hᵀ)ᵀ.
    let k: SMatrix<f64, STATES, M> = chol.solve(&pht.transpose()).transpose();
    let dx = k * z;
    // A P = P − K (P Hᵀ)ᵀ;  (A P) Hᵀ = P Hᵀ − K (S − R);  P⁺ = A P − (A P Hᵀ) Kᵀ + K R Kᵀ.
    let ap = *p - k * pht.transpose();
    let mut s_minus_r = s;
    for i in 0..M {
        s_minus_r[(i, i)] -= r[i];
    }
    let aph = pht - k * s_minus_r;
    let mut kr = k;
    for j in 0..M {
        kr.column_mut(j).scale_mut(r[j]);
    }
    let new = ap - aph * k.transpose() + kr * k.transpose();
    *p = (new + new.transpose()) * 0.5;
    Update {
        dx,
        nis,
        innovation_sigma,
        accepted: true,
    }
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
