//! Rotation arithmetic on plain nalgebra types: elementary rotations, DCM <-> quaternion, and
//! rotation vector <-> quaternion with the small-angle series (docs/navigation.md §4.1).
//!
//! Quaternions are Hamilton, scalar first: `q = [w, x, y, z]`, `v' = q ⊗ v ⊗ q*`, and the DCM of
//! `q` maps the same way (`v' = C v`). A `C_a^b` DCM maps coordinates in frame `a` to frame `b`.
//! These functions carry no frame tags; the typed layer is [`crate::frames`].

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::math;

/// Below this angle \[rad\] the quaternion <-> rotation-vector maps use their Taylor series. The
/// series are carried to the fourth order, so their truncation error (< 1e-30) is far below an
/// ulp; above the threshold the closed forms are accurate to an ulp.
pub const SMALL_ANGLE_RAD: f64 = 1e-5;

/// The skew-symmetric matrix `[v×]` with `[v×] u = v × u`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Right-handed elementary rotation about x by `angle_rad`: `[[1,0,0],[0,c,-s],[0,s,c]]`.
#[inline]
pub fn rot_x(angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = math::sin_cos(angle_rad);
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Right-handed elementary rotation about y by `angle_rad`: `[[c,0,s],[0,1,0],[-s,0,c]]`.
#[inline]
pub fn rot_y(angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = math::sin_cos(angle_rad);
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Right-handed elementary rotation about z by `angle_rad`: `[[c,-s,0],[s,c,0],[0,0,1]]`.
#[inline]
pub fn rot_z(angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = math::sin_cos(angle_rad);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// A unit quaternion from its scalar-first components, without normalising.
///
/// The caller promises `w² + x² + y² + z² = 1` to rounding.
#[inline]
pub fn quat_wxyz(w: f64, x: f64, y: f64, z: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z))
}

/// The scalar-first components `[w, x, y, z]` of a quaternion.
#[inline]
pub fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// The DCM of a unit quaternion: `C v = q ⊗ v ⊗ q*`.
#[inline]
pub fn dcm_from_quat(q: &UnitQuaternion<f64>) -> Matrix3<f64> {
    let [w, x, y, z] = wxyz(q);
    let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
    let (xy, xz, yz, wx, wy, wz) = (x * y, x * z, y * z, w * x, w * y, w * z);
    Matrix3::new(
        ww + xx - yy - zz,
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        ww - xx + yy - zz,
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        ww - xx - yy + zz,
    )
}

/// The unit quaternion of a DCM, by Shepperd's method (the largest of the four squared
/// components is taken first, so the result is accurate for every angle including 180°).
///
/// The scalar part is made non-negative. The input should be orthonormal; small departures are
/// projected away by the final normalisation.
pub fn quat_from_dcm(c: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let (c11, c22, c33) = (c[(0, 0)], c[(1, 1)], c[(2, 2)]);
    let trace = c11 + c22 + c33;
    let candidates = [trace, c11, c22, c33];
    let mut best = 0;
    for (i, &v) in candidates.iter().enumerate().skip(1) {
        if v > candidates[best] {
            best = i;
        }
    }
    let (w, x, y, z) = match best {
        0 => {
            let s = 2.0 * math::sqrt(1.0 + trace); // s = 4w
            (
                0.25 * s,
                (c[(2, 1)] - c[(1, 2)]) / s,
                (c[(0, 2)] - c[(2, 0)]) / s,
                (c[(1, 0)] - c[(0, 1)]) / s,
            )
        }
        1 => {
            let s = 2.0 * math::sqrt(1.0 + c11 - c22 - c33); // s = 4x
            (
                (c[(2, 1)] - c[(1, 2)]) / s,
                0.25 * s,
                (c[(0, 1)] + c[(1, 0)]) / s,
                (c[(0, 2)] + c[(2, 0)]) / s,
            )
        }
        2 => {
            let s = 2.0 * math::sqrt(1.0 - c11 + c22 - c33); // s = 4y
            (
                (c[(0, 2)] - c[(2, 0)]) / s,
                (c[(0, 1)] + c[(1, 0)]) / s,
                0.25 * s,
                (c[(1, 2)] + c[(2, 1)]) / s,
            )
        }
        _ => {
            let s = 2.0 * math::sqrt(1.0 - c11 - c22 + c33); // s = 4z
            (
                (c[(1, 0)] - c[(0, 1)]) / s,
                (c[(0, 2)] + c[(2, 0)]) / s,
                (c[(1, 2)] + c[(2, 1)]) / s,
                0.25 * s,
            )
        }
    };
    let sign = if w < 0.0 { -1.0 } else { 1.0 };
    normalized(sign * w, sign * x, sign * y, sign * z)
}

/// Normalises `[w, x, y, z]` to a unit quaternion.
#[inline]
pub fn normalized(w: f64, x: f64, y: f64, z: f64) -> UnitQuaternion<f64> {
    let n = math::sqrt(w * w + x * x + y * y + z * z);
    quat_wxyz(w / n, x / n, y / n, z / n)
}

/// The quaternion `q(φ) = [cos(|φ|/2), sin(|φ|/2) φ/|φ|]` of a rotation vector (docs/navigation.md §4.1).
///
/// Below [`SMALL_ANGLE_RAD`] the series `cos(θ/2) = 1 - θ²/8 + θ⁴/384` and
/// `sin(θ/2)/θ = 1/2 - θ²/48 + θ⁴/3840` are used, so `φ = 0` and angles of 1e-12 rad are exact.
#[inline]
pub fn quat_from_rotation_vector(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let theta2 = phi.norm_squared();
    let (c, s_over_theta) = if theta2 < SMALL_ANGLE_RAD * SMALL_ANGLE_RAD {
        let theta4 = theta2 * theta2;
        (
            1.0 - theta2 / 8.0 + theta4 / 384.0,
            0.5 - theta2 / 48.0 + theta4 / 3840.0,
        )
    } else {
        let theta = math::sqrt(theta2);
        let (s, c) = math::sin_cos(0.5 * theta);
        (c, s / theta)
    };
    quat_wxyz(
        c,
        s_over_theta * phi.x,
        s_over_theta * phi.y,
        s_over_theta * phi.z,
    )
}

/// The rotation vector of a unit quaternion, with angle in `[0, π]` (the quaternion's sign is
/// chosen so that the scalar part is non-negative).
///
/// Uses `θ = 2 atan2(|v|, w)`, accurate near 0 and near π; below [`SMALL_ANGLE_RAD`] the factor
/// `θ/|v| = (2/w)(1 - r²/3 + r⁴/5)` with `r = |v|/w` is used.
pub fn rotation_vector_from_quat(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let [mut w, mut x, mut y, mut z] = wxyz(q);
    if w < 0.0 {
        (w, x, y, z) = (-w, -x, -y, -z);
    }
    let n2 = x * x + y * y + z * z;
    let n = math::sqrt(n2);
    let factor = if n < 0.5 * SMALL_ANGLE_RAD {
        let r2 = n2 / (w * w);
        2.0 / w * (1.0 - r2 / 3.0 + r2 * r2 / 5.0)
    } else {
        2.0 * math::atan2(n, w) / n
    };
    Vector3::new(factor * x, factor * y, factor * z)
}

/// The DCM of a rotation vector, through its quaternion.
#[inline]
pub fn dcm_from_rotation_vector(phi: &Vector3<f64>) -> Matrix3<f64> {
    dcm_from_quat(&quat_from_rotation_vector(phi))
}

/// How far `c` is from a rotation: the largest entry of `|CᵀC - I|`, and the determinant.
pub fn orthonormality_error(c: &Matrix3<f64>) -> (f64, f64) {
    let e = c.transpose() * c - Matrix3::identity();
    (e.abs().max(), c.determinant())
}

/// The nearest rotation matrix to an approximately orthonormal `c` (through Shepperd's method and
/// normalisation; good for re-orthonormalising a DCM that drifted by rounding).
#[inline]
pub fn orthonormalize(c: &Matrix3<f64>) -> Matrix3<f64> {
    dcm_from_quat(&quat_from_dcm(c))
}
