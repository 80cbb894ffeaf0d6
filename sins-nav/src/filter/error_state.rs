//! Navigation errors as error states, and the attitude error as roll, pitch and heading
//! (docs/filter.md §8.1, §8.6).
//!
//! For an estimate `x̂` of a true state `x` (ENU/RFU): `δr = [(λ̂ − λ)(R_N + h) cos L,
//! (L̂ − L)(R_M + h), ĥ − h]`, `δv = v̂ − v`, and `φ` from `C_b^{n̂} = (I − [φ×]) C_b^n`, i.e. the
//! rotation vector of `C_b^n (C_b^{n̂})ᵀ`. The correction of a state by an error estimate
//! ([`correct`]) is the inverse: `x = x̂ − δx`, `q = q(φ) ⊗ q̂`.
//!
//! **Euler-angle errors.** A navigation-frame rotation `−φ` turns the true attitude into the
//! computed one; the heading, pitch and roll rotations have axes `−U`, the right axis after the
//! heading `[cos ψ, −sin ψ, 0]`, and the forward axis after heading and pitch
//! `[sin ψ cos θ, cos ψ cos θ, sin θ]`. With `J` their columns, `φ = −J δe`: `δψ = φ_U` for a
//! level vehicle heading north, and `Σ_e = J⁻¹ Σ_φ J⁻ᵀ` (singular at ±90° pitch).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use sins_model::frames::Rotation;
use sins_model::math;
use sins_model::rotation::{quat_from_rotation_vector, rotation_vector_from_quat};
use sins_model::{EnuRfu, LocalLevel};

use crate::earth::Earth;
use crate::state::{NavState, wrap_longitude};

/// The errors of `estimate` against `truth` in error-state form: `(δr [m, ENU], δv [m/s, ENU],
/// φ [rad, ENU])`.
pub fn navigation_error(
    estimate: &NavState,
    truth: &NavState,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let eq = Earth::wgs84().quantities(truth.lat_rad, truth.height_m, &truth.vel_enu_mps);
    let lon_diff = wrap_longitude(estimate.lon_rad - truth.lon_rad);
    let dr = Vector3::new(
        lon_diff * (eq.r_n + truth.height_m) * math::cos(truth.lat_rad),
        (estimate.lat_rad - truth.lat_rad) * (eq.r_m + truth.height_m),
        estimate.height_m - truth.height_m,
    );
    let dv = estimate.vel_enu_mps - truth.vel_enu_mps;
    let phi = rotation_vector_from_quat(&(truth.q_b_n * estimate.q_b_n.inverse()));
    (dr, dv, phi)
}

/// `state` corrected by the error estimate `(δr, δv, φ)` (ENU): `x = x̂ − δx`, `q = q(φ) ⊗ q̂`.
/// The position conversion uses the radii at the estimate.
pub(crate) fn correct(
    state: &mut NavState,
    dr: &Vector3<f64>,
    dv: &Vector3<f64>,
    phi: &Vector3<f64>,
    earth: &Earth,
) {
    let eq = earth.quantities(state.lat_rad, state.height_m, &state.vel_enu_mps);
    let (rm, rn) = (eq.r_m + state.height_m, eq.r_n + state.height_m);
    state.lat_rad -= dr.y / rm;
    state.lon_rad = wrap_longitude(state.lon_rad - dr.x / (rn * math::cos(state.lat_rad)));
    state.height_m -= dr.z;
    state.vel_enu_mps -= dv;
    state.q_b_n =
        UnitQuaternion::new_normalize((quat_from_rotation_vector(phi) * state.q_b_n).into_inner());
}

/// `J` of the module docs at attitude `q_b_n` (columns for roll, pitch, heading) and `cos θ`.
fn euler_axes(q_b_n: &UnitQuaternion<f64>) -> (Matrix3<f64>, f64) {
    let e = EnuRfu::euler_of(&Rotation::from_quaternion(*q_b_n));
    let (sp, cp) = math::sin_cos(e.heading_rad);
    let (st, ct) = math::sin_cos(e.pitch_rad);
    let j = Matrix3::from_columns(&[
        Vector3::new(sp * ct, cp * ct, st),
        Vector3::new(cp, -sp, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
    ]);
    (j, ct)
}

/// `J⁻¹` of the module docs at attitude `q_b_n` (ENU/RFU): the Euler-angle errors
/// `[δroll, δpitch, δheading] = −J⁻¹ φ`. `None` within 1e-9 of gimbal lock.
pub fn euler_error_map(q_b_n: &UnitQuaternion<f64>) -> Option<Matrix3<f64>> {
    let (j, ct) = euler_axes(q_b_n);
    if ct.abs() < 1e-9 {
        return None;
    }
    j.try_inverse()
}

/// One-sigma roll, pitch and heading \[rad\] from the covariance of φ at attitude `q_b_n`
/// (infinite at gimbal lock).
pub fn euler_sigmas(q_b_n: &UnitQuaternion<f64>, cov_phi: &Matrix3<f64>) -> [f64; 3] {
    match euler_error_map(q_b_n) {
        Some(m) => {
            let s = m * cov_phi * m.transpose();
            [
                math::sqrt(s[(0, 0)].max(0.0)),
                math::sqrt(s[(1, 1)].max(0.0)),
                math::sqrt(s[(2, 2)].max(0.0)),
            ]
        }
        None => [f64::INFINITY; 3],
    }
}

/// The attitude covariance `Σ_φ = J Σ_e Jᵀ` of independent roll, pitch and heading sigmas.
pub(crate) fn phi_covariance_from_euler(
    q_b_n: &UnitQuaternion<f64>,
    sigmas: &[f64; 3],
) -> Matrix3<f64> {
    let (j, _) = euler_axes(q_b_n);
    let d = Matrix3::from_diagonal(&Vector3::new(
        sigmas[0] * sigmas[0],
        sigmas[1] * sigmas[1],
        sigmas[2] * sigmas[2],
    ));
    j * d * j.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use sins_model::EulerAngles;
    use sins_model::frames::Vector;

    #[test]
    fn euler_map_matches_a_perturbed_attitude() {
        let truth_e = EulerAngles::from_degrees(3.0, -7.0, 130.0);
        let q = *EnuRfu::attitude_from_euler(&truth_e).quaternion();
        let phi = Vector3::new(2e-6, -3e-6, 5e-6);
        // Computed attitude: C_b^n̂ = (I − [φ×]) C_b^n = R(−φ) C_b^n.
        let q_hat = quat_from_rotation_vector(&(-phi)) * q;
        let e_hat = EnuRfu::euler_of(&Rotation::from_quaternion(q_hat));
        let de = Vector3::new(
            e_hat.roll_rad - truth_e.roll_rad,
            e_hat.pitch_rad - truth_e.pitch_rad,
            e_hat.heading_rad - truth_e.heading_rad,
        );
        let predicted = -(euler_error_map(&q).unwrap() * phi);
        assert!((de - predicted).norm() < 1e-10, "{de} vs {predicted}");
        // And the state error helper recovers φ.
        let s = crate::NavState::from_euler::<EnuRfu>(0, 0.7, 2.0, 0.0, Vector::zeros(), truth_e)
            .unwrap();
        let s_hat = s.with_attitude::<EnuRfu>(Rotation::from_quaternion(q_hat));
        let (_, _, phi_back) = navigation_error(&s_hat, &s);
        assert!((phi_back - phi).norm() < 1e-15);
    }
}
