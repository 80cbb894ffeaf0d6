//! The turntable: base tilt, rotor-angle integrals and the exact inputs of docs/calibration.md §2.1–§2.4,
//! §2.9.3–§2.9.5.
//!
//! Frames: `n` is ENU; `p` the table base (stator), level unless tilted; `t` the rotor. The rotor
//! angle θ is right-handed about `Z_t` (counter-clockwise from above) from East to `X_t`, so
//! `C_t^p = R_z(θ)` and a vector constant in the base reads `v^t = R_z(θ)ᵀ v^p` in the rotor. The
//! rotor's own rate adds `Ω Z_t`. With θ = θ_s + Ω(t − t_s) over a window of length `T`, every
//! input is a trigonometric polynomial of degree ≤ 2 in θ, and its integral is exact in closed
//! form ([`RotorIntegrals`]). Whole revolutions make the first-degree terms vanish (docs/calibration.md §2.4);
//! a non-integer window keeps them (docs/calibration.md §2.9.3).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use sins_model::rotation::dcm_from_rotation_vector;

use crate::site::Site;

/// The table base's attitude: a small tilt `δ = (δ_E, δ_N)` with `C_p^n = R([δ_E, δ_N, 0])`, so
/// the spin axis in ENU is ≈ `[δ_N, −δ_E, 1]` (docs/calibration.md §2.9.4). Level by default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TableGeometry {
    /// Tilt about East δ_E \[rad\].
    pub tilt_east_rad: f64,
    /// Tilt about North δ_N \[rad\].
    pub tilt_north_rad: f64,
}

impl TableGeometry {
    /// A level table.
    pub fn level() -> Self {
        Self::default()
    }

    /// `C_n^p`: ENU -> base coordinates.
    pub fn c_n_p(&self) -> Matrix3<f64> {
        dcm_from_rotation_vector(&Vector3::new(self.tilt_east_rad, self.tilt_north_rad, 0.0))
            .transpose()
    }

    /// Earth rate and specific force at rest in base coordinates: `(C_n^p ω_ie^n, C_n^p [0,0,g])`.
    pub fn base_inputs(&self, site: &Site) -> (Vector3<f64>, Vector3<f64>) {
        let c = self.c_n_p();
        (c * site.earth_rate_enu(), c * site.specific_force_enu())
    }
}

/// Lever arms of the three accelerometers: the position of accelerometer `i` in body axes \[m\],
/// relative to the IMU reference point, which sits on the spin axis (a centred cube). They cause
/// the centripetal size effect `Δf_i = e_iᵀ [ω×]² r_i` (docs/calibration.md §2.9.5). Zero by default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LeverArms(pub [Vector3<f64>; 3]);

impl LeverArms {
    /// No lever arms.
    pub fn zero() -> Self {
        Self::default()
    }
    /// Each accelerometer at `distance_m` along its own sensing axis (the T6 geometry).
    pub fn along_own_axes(distance_m: f64) -> Self {
        Self([
            Vector3::x() * distance_m,
            Vector3::y() * distance_m,
            Vector3::z() * distance_m,
        ])
    }
    /// True when every arm is zero.
    pub fn is_zero(&self) -> bool {
        self.0.iter().all(|r| r.iter().all(|&v| v == 0.0))
    }
}

/// `sin(x)/x`, with its series below 1e-4 (error < x⁶/5040 < 2e-28).
#[inline]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        1.0 - x2 / 6.0 + x2 * x2 / 120.0
    } else {
        x.sin() / x
    }
}

/// Integrals over a window of length `T` of `1, cos θ, sin θ, cos²θ, sin²θ, sin θ cos θ`, with θ
/// linear from θ_s through Δθ. Exact for any rate, including Ω = 0 (static) and non-integer
/// windows; written with `sinc` so that short samples lose no digits:
///
/// `∫cos θ = T cos θ_m sinc(Δθ/2)`, `∫sin θ = T sin θ_m sinc(Δθ/2)`,
/// `∫cos²θ = T/2 (1 + cos 2θ_m sinc Δθ)`, `∫sin²θ = T/2 (1 − cos 2θ_m sinc Δθ)`,
/// `∫sin θ cos θ = T/2 sin 2θ_m sinc Δθ`, where θ_m = θ_s + Δθ/2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorIntegrals {
    /// ∫1 dt = T \[s\].
    pub t: f64,
    /// ∫cos θ dt.
    pub c: f64,
    /// ∫sin θ dt.
    pub s: f64,
    /// ∫cos²θ dt.
    pub cc: f64,
    /// ∫sin²θ dt.
    pub ss: f64,
    /// ∫sin θ cos θ dt.
    pub sc: f64,
    /// The rotor rate Ω = Δθ/T \[rad/s\].
    pub rate: f64,
}

impl RotorIntegrals {
    /// The integrals over `duration_s` starting at `start_angle_rad` at `rate_rad_s`.
    pub fn new(start_angle_rad: f64, rate_rad_s: f64, duration_s: f64) -> Self {
        let dtheta = rate_rad_s * duration_s;
        let mid = start_angle_rad + 0.5 * dtheta;
        let (s1, c1) = mid.sin_cos();
        let (s2, c2) = (2.0 * mid).sin_cos();
        let k1 = duration_s * sinc(0.5 * dtheta);
        let k2 = 0.5 * duration_s * sinc(dtheta);
        Self {
            t: duration_s,
            c: c1 * k1,
            s: s1 * k1,
            cc: 0.5 * duration_s + c2 * k2,
            ss: 0.5 * duration_s - c2 * k2,
            sc: s2 * k2,
            rate: rate_rad_s,
        }
    }

    /// `∫ R_z(θ)ᵀ v dt` for a vector `v` constant in the base: the rotor-frame integral.
    pub fn rotated(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.c * v.x + self.s * v.y,
            -self.s * v.x + self.c * v.y,
            self.t * v.z,
        )
    }

    /// `∫ ω^t dt` with `ω^t = R_z(θ)ᵀ ω^p + Ω Z_t` (rotor-frame inertial rate).
    pub fn rotor_rate_integral(&self, earth_rate_base: &Vector3<f64>) -> Vector3<f64> {
        let mut v = self.rotated(earth_rate_base);
        v.z += self.rate * self.t;
        v
    }

    /// `∫ ω^t ω^tᵀ dt` (for the centripetal term), with `ω^t` as in [`Self::rotor_rate_integral`].
    pub fn rotor_rate_outer_integral(&self, earth_rate_base: &Vector3<f64>) -> Matrix3<f64> {
        let (px, py) = (earth_rate_base.x, earth_rate_base.y);
        let q = earth_rate_base.z + self.rate;
        // u1 = c px + s py, u2 = c py − s px, u3 = q.
        let u11 = self.cc * px * px + 2.0 * self.sc * px * py + self.ss * py * py;
        let u22 = self.cc * py * py - 2.0 * self.sc * px * py + self.ss * px * px;
        let u12 = (self.cc - self.ss) * px * py + self.sc * (py * py - px * px);
        let u13 = q * (self.c * px + self.s * py);
        let u23 = q * (self.c * py - self.s * px);
        let u33 = q * q * self.t;
        Matrix3::new(u11, u12, u13, u12, u22, u23, u13, u23, u33)
    }
}

/// The integrated (or, divided by `T`, mean) body-frame inputs over a window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInputs {
    /// `∫ ω_ib^b dt` \[rad\] (or the mean rate \[rad/s\]).
    pub angular: Vector3<f64>,
    /// `∫ f^b dt` at the IMU reference point \[m/s\] (or the mean \[m/s²\]).
    pub specific_force: Vector3<f64>,
    /// `∫ f` at each accelerometer including its lever-arm term: component `i` of entry `i` is
    /// what accelerometer `i` senses; the full vectors are kept for the least squares.
    pub specific_force_per_sensor: [Vector3<f64>; 3],
}

impl BodyInputs {
    /// The integrals over a window given by `rotor`, for an IMU whose orientation is `c_t_b`.
    pub fn integrate(
        rotor: &RotorIntegrals,
        c_t_b: &Matrix3<f64>,
        site: &Site,
        table: &TableGeometry,
        lever_arms: &LeverArms,
    ) -> Self {
        let (w_p, f_p) = table.base_inputs(site);
        let angular = c_t_b * rotor.rotor_rate_integral(&w_p);
        let specific_force = c_t_b * rotor.rotated(&f_p);
        let mut per_sensor = [specific_force; 3];
        if !lever_arms.is_zero() {
            // ∫[ω×]² dt = ∫ωωᵀ dt − ∫|ω|² dt I, in body axes.
            let outer_t = rotor.rotor_rate_outer_integral(&w_p);
            let outer_b = c_t_b * outer_t * c_t_b.transpose();
            let centripetal = outer_b - Matrix3::identity() * outer_b.trace();
            for (f, r) in per_sensor.iter_mut().zip(&lever_arms.0) {
                *f += centripetal * r;
            }
        }
        Self {
            angular,
            specific_force,
            specific_force_per_sensor: per_sensor,
        }
    }

    /// The means: integrals divided by `duration_s`.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            angular: self.angular * factor,
            specific_force: self.specific_force * factor,
            specific_force_per_sensor: self.specific_force_per_sensor.map(|f| f * factor),
        }
    }

    /// The accelerometer outputs' inputs: component `i` from accelerometer `i`'s own vector.
    pub fn sensed_specific_force(&self) -> Vector3<f64> {
        Vector3::new(
            self.specific_force_per_sensor[0].x,
            self.specific_force_per_sensor[1].y,
            self.specific_force_per_sensor[2].z,
        )
    }
}
