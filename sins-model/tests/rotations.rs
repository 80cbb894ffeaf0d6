//! Rotation round trips and the ENU/NED identity (docs/navigation.md §4.1).

use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use sins_model::convention::{P, permute_dcm, permute_quat};
use sins_model::frames::{Enu, Frd, Ned, Rfu, Rotation, Vector};
use sins_model::proptest_support::{euler_angles, rotation, vector3};
use sins_model::rotation::*;
use sins_model::units::DEG;
use sins_model::{EnuRfu, EulerAngles, LocalLevel, NedFrd};

/// Angle between two quaternions' rotations (sign-insensitive).
fn angle_between(a: &nalgebra::UnitQuaternion<f64>, b: &nalgebra::UnitQuaternion<f64>) -> f64 {
    rotation_vector_from_quat(&(a.inverse() * b)).norm()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn dcm_quaternion_round_trip(q in rotation()) {
        let c = dcm_from_quat(&q);
        let (ortho, det) = orthonormality_error(&c);
        // Each DCM entry carries a few roundings; over 1e6 random quaternions the worst seen was
        // 6 eps for CᵀC - I and 8.5 eps for det - 1.
        prop_assert!(ortho <= 8.0 * f64::EPSILON && (det - 1.0).abs() <= 12.0 * f64::EPSILON, "{ortho:e} {det}");
        let q2 = quat_from_dcm(&c);
        // A few ulps: the DCM has rounding of 2e-16 per entry.
        prop_assert!(angle_between(&q, &q2) < 2e-15, "{}", angle_between(&q, &q2));
    }

    #[test]
    fn euler_dcm_round_trip_both_conventions(e in euler_angles()) {
        for (c, back) in [
            (e.dcm_enu(), EulerAngles::from_dcm_enu(&e.dcm_enu())),
            (e.dcm_ned(), EulerAngles::from_dcm_ned(&e.dcm_ned())),
        ] {
            // Pitch is kept 1e-3 rad from ±90°, where d(angle)/d(entry) <= 1/cos(pitch) = 1e3.
            let tol = 1e-15 / e.pitch_rad.cos();
            prop_assert!((back.pitch_rad - e.pitch_rad).abs() < 4.0 * tol);
            let wrap = |a: f64| (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
            prop_assert!(wrap(back.roll_rad - e.roll_rad).abs() < 4.0 * tol);
            prop_assert!(wrap(back.heading_rad - e.heading_rad).abs() < 4.0 * tol);
            let _ = c;
        }
    }

    #[test]
    fn euler_quaternion_round_trip(e in euler_angles()) {
        let a = Rotation::<Rfu, Enu>::from_euler(e);
        let b = Rotation::<Rfu, Enu>::from_euler(a.euler());
        prop_assert!(a.angle_to(&b) < 1e-14 / e.pitch_rad.cos());
    }

    #[test]
    fn rotation_vector_round_trip(axis in vector3(1.0), angle in 0.0..std::f64::consts::PI) {
        prop_assume!(axis.norm() > 1e-3);
        let phi = axis.normalize() * angle;
        let back = rotation_vector_from_quat(&quat_from_rotation_vector(&phi));
        // sin/cos of θ/2 then atan2: a few ulps of the angle (ulp(π) = 4.4e-16).
        prop_assert!((back - phi).norm() <= 4.0 * f64::EPSILON * angle.max(1.0), "{:e}", (back - phi).norm());
    }

    #[test]
    fn tiny_rotation_vectors_round_trip_relatively(axis in vector3(1.0), exponent in -16.0..-6.0f64) {
        prop_assume!(axis.norm() > 1e-3);
        let phi = axis.normalize() * 10f64.powf(exponent);
        let q = quat_from_rotation_vector(&phi);
        let back = rotation_vector_from_quat(&q);
        // Relative accuracy at every scale, including below 1e-8 rad where the series are used.
        prop_assert!((back - phi).norm() <= 4e-16 * phi.norm(), "{:e}", (back - phi).norm() / phi.norm());
        prop_assert!((q.into_inner().norm() - 1.0).abs() <= 2e-16);
    }

    #[test]
    fn enu_ned_identity(e in euler_angles()) {
        // docs/navigation.md §4.1: P C_ENU P equals the NED/FRD construction to machine precision.
        let diff = (P * e.dcm_enu() * P - e.dcm_ned()).abs().max();
        prop_assert!(diff < 4e-16, "{diff:e}");
        // The exact permutations agree with the matrix products.
        prop_assert_eq!(permute_dcm(&e.dcm_enu()), P * e.dcm_enu() * P);
        let q = Rotation::<Rfu, Enu>::from_euler(e);
        let ned = q.to_ned();
        prop_assert!((ned.dcm() - P * q.dcm() * P).abs().max() < 4e-16);
        prop_assert_eq!(ned.to_enu(), q);
        prop_assert_eq!(*permute_quat(&permute_quat(q.quaternion())).quaternion(), *q.quaternion().quaternion());
        // And the Euler angles are the same three numbers in both conventions.
        let e_ned = ned.euler();
        let e_enu = q.euler();
        prop_assert!((e_ned.heading_rad - e_enu.heading_rad).abs() < 1e-12);
        prop_assert!((e_ned.pitch_rad - e_enu.pitch_rad).abs() < 1e-12);
        prop_assert!((e_ned.roll_rad - e_enu.roll_rad).abs() < 1e-12);
    }

    #[test]
    fn typed_vectors_convert_consistently(e in euler_angles(), v in vector3(10.0)) {
        let c_enu = Rotation::<Rfu, Enu>::from_euler(e);
        let c_ned: Rotation<Frd, Ned> = c_enu.to_ned();
        let vb = Vector::<Rfu>::from_raw(v);
        let a: Vector<Ned> = (c_enu * vb).to_ned();
        let b: Vector<Ned> = c_ned * vb.to_frd();
        prop_assert!((a - b).norm() < 1e-14 * v.norm().max(1.0));
        prop_assert_eq!(vb.to_frd().to_rfu(), vb);
    }
}

#[test]
fn zero_and_exact_tiny_rotation_vector() {
    let q = quat_from_rotation_vector(&Vector3::zeros());
    assert_eq!(wxyz(&q), [1.0, 0.0, 0.0, 0.0]);
    assert_eq!(rotation_vector_from_quat(&q), Vector3::zeros());
    let phi = Vector3::new(1e-12, -2e-12, 3e-12);
    let back = rotation_vector_from_quat(&quat_from_rotation_vector(&phi));
    assert_relative_eq!(back, phi, max_relative = 1e-15);
}

#[test]
fn rotations_near_180_degrees() {
    for axis in [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        Vector3::new(1.0, 1.0, 0.0).normalize(),
        Vector3::new(-1.0, 2.0, 3.0).normalize(),
    ] {
        for delta in [0.0, 1e-12, 1e-9, 1e-6] {
            let angle = std::f64::consts::PI - delta;
            let phi = axis * angle;
            let q = quat_from_rotation_vector(&phi);
            let back = rotation_vector_from_quat(&q);
            assert!(
                (back - phi).norm() < 1e-15,
                "axis {axis:?} delta {delta}: {:e}",
                (back - phi).norm()
            );
            // Through the DCM (Shepperd picks a diagonal pivot here).
            let q2 = quat_from_dcm(&dcm_from_quat(&q));
            assert!(angle_between(&q, &q2) < 1e-15 * 4.0);
        }
    }
}

#[test]
fn elementary_rotations_are_right_handed() {
    // R_z(90°) maps x to y.
    let v = rot_z(90.0 * DEG) * Vector3::x();
    assert_relative_eq!(v, Vector3::y(), epsilon = 1e-16);
    let v = rot_x(90.0 * DEG) * Vector3::y();
    assert_relative_eq!(v, Vector3::z(), epsilon = 1e-16);
    let v = rot_y(90.0 * DEG) * Vector3::z();
    assert_relative_eq!(v, Vector3::x(), epsilon = 1e-16);
    // The quaternion of a rotation vector about z agrees with R_z.
    let q = quat_from_rotation_vector(&(Vector3::z() * 0.3));
    assert_relative_eq!(dcm_from_quat(&q), rot_z(0.3), epsilon = 1e-16);
    assert_eq!(
        skew(&Vector3::new(1.0, 2.0, 3.0)) * Vector3::new(4.0, 5.0, 6.0),
        Vector3::new(1.0, 2.0, 3.0).cross(&Vector3::new(4.0, 5.0, 6.0))
    );
}

#[test]
fn euler_definitions() {
    // Heading 90° (East), level: body forward (RFU y, FRD x) points East.
    let e = EulerAngles::from_degrees(0.0, 0.0, 90.0);
    assert_relative_eq!(e.dcm_enu() * Vector3::y(), Vector3::x(), epsilon = 1e-16);
    assert_relative_eq!(e.dcm_ned() * Vector3::x(), Vector3::y(), epsilon = 1e-16);
    // Pitch 30° nose up: forward gains an Up (ENU z) component.
    let e = EulerAngles::from_degrees(0.0, 30.0, 0.0);
    assert_relative_eq!((e.dcm_enu() * Vector3::y()).z, 0.5, epsilon = 1e-15);
    assert_relative_eq!((e.dcm_ned() * Vector3::x()).z, -0.5, epsilon = 1e-15);
    // Roll 30° right side down: body right gets a Down component.
    let e = EulerAngles::from_degrees(30.0, 0.0, 0.0);
    assert_relative_eq!((e.dcm_enu() * Vector3::x()).z, -0.5, epsilon = 1e-15);
    assert_relative_eq!((e.dcm_ned() * Vector3::y()).z, 0.5, epsilon = 1e-15);
    assert_eq!(
        EulerAngles::from_degrees(0.0, 0.0, -90.0).heading_deg_0_360(),
        270.0
    );
    let psins = EulerAngles::from_psins_deg(1.0, 2.0, -90.6);
    assert_relative_eq!(psins.heading_rad, 90.6 * DEG);
    // Generic access through the convention trait.
    let c: Matrix3<f64> = NedFrd::dcm_from_euler(&psins);
    assert_eq!(c, psins.dcm_ned());
    assert_eq!(EnuRfu::NAME, "enu");
}
