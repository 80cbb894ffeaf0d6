//! Navigation errors against a truth (docs/navigation.md §4.7).

use alloc::vec::Vec;
use serde::Serialize;
use sins_model::earth::{meridian_radius, prime_vertical_radius};
use sins_model::math;
use sins_model::rotation::rotation_vector_from_quat;
use sins_model::units::NAUTICAL_MILE;

use crate::state::{NavState, wrap_longitude};

/// The errors of one estimate.
///
/// Navigation errors against a truth (docs/navigation.md §4.7).
///
/// * Position: `δr_N = (L̂ − L)(R_M + h)`, `δr_E = (λ̂ − λ) cos L (R_N + h)` with the reference
///   `L` and `h` (`λ̂ − λ` wrapped into `[−π, π)`, so across the antimeridian too); horizontal
///   `√(δr_N² + δr_E²)`; reported in m and in nautical miles (1852 m).
/// * Velocity: `v̂ − v` in ENU.
/// * Attitude: `φ` with `C_b^{n̂} = (I − [φ×]) C_b^n`, ENU; the heading error (clockwise) is
///   `≈ +φ_U`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct NavErrors {
    /// Time since the start of the evaluation \[s\].
    pub time_s: f64,
    /// North position error \[m\].
    pub north_m: f64,
    /// East position error \[m\].
    pub east_m: f64,
    /// Height error \[m\].
    pub up_m: f64,
    /// Velocity error, ENU \[m/s\].
    pub velocity_enu_mps: [f64; 3],
    /// Attitude error φ, ENU \[rad\].
    pub attitude_enu_rad: [f64; 3],
}

impl NavErrors {
    /// The errors of `estimate` against `truth`, at `time_s` into the run.
    pub fn between(estimate: &NavState, truth: &NavState, time_s: f64) -> Self {
        let (lat, h) = (truth.lat_rad, truth.height_m);
        let north_m = (estimate.lat_rad - lat) * (meridian_radius(lat) + h);
        let east_m = wrap_longitude(estimate.lon_rad - truth.lon_rad)
            * math::cos(lat)
            * (prime_vertical_radius(lat) + h);
        // C_b^{n̂} C_n^b = I − [φ×]: the rotation from n to n̂ is −φ.
        let q = estimate.q_b_n * truth.q_b_n.inverse();
        let phi = -rotation_vector_from_quat(&q);
        Self {
            time_s,
            north_m,
            east_m,
            up_m: estimate.height_m - h,
            velocity_enu_mps: (estimate.vel_enu_mps - truth.vel_enu_mps).into(),
            attitude_enu_rad: phi.into(),
        }
    }

    /// Horizontal position error \[m\].
    pub fn horizontal_m(&self) -> f64 {
        math::hypot(self.north_m, self.east_m)
    }

    /// |north error| \[nmi\] (the paper's "latitude error").
    pub fn north_nmi(&self) -> f64 {
        self.north_m.abs() / NAUTICAL_MILE
    }

    /// |east error| \[nmi\] (the paper's "longitude error").
    pub fn east_nmi(&self) -> f64 {
        self.east_m.abs() / NAUTICAL_MILE
    }

    /// Horizontal error \[nmi\].
    pub fn horizontal_nmi(&self) -> f64 {
        self.horizontal_m() / NAUTICAL_MILE
    }

    /// Heading error, clockwise \[rad\] (`≈ φ_U`).
    pub fn heading_rad(&self) -> f64 {
        self.attitude_enu_rad[2]
    }
}

/// Errors accumulated over a run: the last, the largest horizontal, and a time series at a
/// chosen spacing.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ErrorTrack {
    /// The latest errors.
    pub last: NavErrors,
    /// The errors at the largest horizontal error so far.
    pub worst: NavErrors,
    /// Recorded errors, one per `record_every_s`.
    pub series: Vec<NavErrors>,
    record_every_s: f64,
    next_record_s: f64,
}

impl ErrorTrack {
    /// A track that records a series point every `record_every_s` (0: none).
    pub fn new(record_every_s: f64) -> Self {
        Self {
            record_every_s,
            next_record_s: 0.0,
            ..Self::default()
        }
    }

    /// Adds the errors of `estimate` against `truth` at `time_s`.
    pub fn push(&mut self, estimate: &NavState, truth: &NavState, time_s: f64) {
        let e = NavErrors::between(estimate, truth, time_s);
        if e.horizontal_m() >= self.worst.horizontal_m() {
            self.worst = e;
        }
        if self.record_every_s > 0.0 && time_s + 1e-9 >= self.next_record_s {
            self.series.push(e);
            self.next_record_s += self.record_every_s;
        }
        self.last = e;
    }

    /// The recorded errors nearest `time_s`.
    pub fn at(&self, time_s: f64) -> Option<&NavErrors> {
        self.series.iter().min_by(|a, b| {
            (a.time_s - time_s)
                .abs()
                .total_cmp(&(b.time_s - time_s).abs())
        })
    }

    /// Horizontal drift: the last horizontal error over the elapsed time \[nmi/h\].
    pub fn drift_nmi_per_h(&self) -> f64 {
        if self.last.time_s > 0.0 {
            self.last.horizontal_nmi() / (self.last.time_s / 3600.0)
        } else {
            0.0
        }
    }

    /// The largest horizontal error \[nmi\].
    pub fn max_horizontal_nmi(&self) -> f64 {
        self.worst.horizontal_nmi()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sins_model::frames::Vector;
    use sins_model::{EnuRfu, EulerAngles};

    #[test]
    fn the_east_error_across_the_antimeridian_is_the_short_way() {
        let pi = core::f64::consts::PI;
        let at = |lon: f64| {
            NavState::from_euler::<EnuRfu>(
                0,
                0.5,
                lon,
                10.0,
                Vector::new(0.0, 0.0, 0.0),
                EulerAngles::new(0.0, 0.0, 0.0),
            )
            .unwrap()
        };
        // 1e-6 rad east of the truth, the truth just west of the antimeridian.
        let e = NavErrors::between(&at(-pi + 0.5e-6), &at(pi - 0.5e-6), 0.0);
        let expected = 1e-6 * math::cos(0.5) * (prime_vertical_radius(0.5) + 10.0);
        assert!((e.east_m - expected).abs() < 1e-6, "{}", e.east_m);
    }
}
