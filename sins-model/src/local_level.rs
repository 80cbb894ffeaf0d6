//! The two local-level conventions as types ([`EnuRfu`], [`NedFrd`]) and the trait generic
//! navigation code is written against ([`LocalLevel`]); the permutations between them are in
//! [`crate::convention`] (docs/conventions.md, docs/navigation.md §4.1).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::convention::{permute, permute_quat};
use crate::euler::EulerAngles;
use crate::frames::{BodyFrame, Enu, Frd, NavigationFrame, Ned, Rfu, Rotation};
use crate::rotation::quat_from_dcm;

/// A local-level convention: a navigation frame, a body frame, and their relation to ENU/RFU.
///
/// Generic navigation code is written once in ENU/RFU and converts at its edges with these
/// functions; for [`EnuRfu`] they are the identity, for [`NedFrd`] the exact permutation `P`.
pub trait LocalLevel: Copy + Default + core::fmt::Debug + 'static {
    /// The navigation frame tag.
    type Nav: NavigationFrame;
    /// The body frame tag.
    type Body: BodyFrame;
    /// `"enu"` or `"ned"`.
    const NAME: &'static str;

    /// A vector of this convention (navigation or body axes) in ENU/RFU axes.
    fn vector_to_enu(v: &Vector3<f64>) -> Vector3<f64>;
    /// A vector in ENU/RFU axes in this convention's axes.
    fn vector_from_enu(v: &Vector3<f64>) -> Vector3<f64>;
    /// `q_b^n` of this convention as the ENU/RFU `q_b^n`.
    fn quat_to_enu(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64>;
    /// The ENU/RFU `q_b^n` as `q_b^n` of this convention.
    fn quat_from_enu(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64>;
    /// `C_b^n` of this convention from heading, pitch and roll.
    fn dcm_from_euler(e: &EulerAngles) -> Matrix3<f64>;
    /// Heading, pitch and roll from `C_b^n` of this convention.
    fn euler_from_dcm(c: &Matrix3<f64>) -> EulerAngles;

    /// The typed attitude `C_b^n` from heading, pitch and roll.
    fn attitude_from_euler(e: &EulerAngles) -> Rotation<Self::Body, Self::Nav> {
        Rotation::from_quaternion(quat_from_dcm(&Self::dcm_from_euler(e)))
    }
    /// Heading, pitch and roll of a typed attitude.
    fn euler_of(attitude: &Rotation<Self::Body, Self::Nav>) -> EulerAngles {
        Self::euler_from_dcm(&attitude.dcm())
    }
}

/// East-North-Up navigation axes with Right-Forward-Up body axes (the workspace's default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EnuRfu;

/// North-East-Down navigation axes with Forward-Right-Down body axes (Groves, Titterton).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NedFrd;

impl LocalLevel for EnuRfu {
    type Nav = Enu;
    type Body = Rfu;
    const NAME: &'static str = "enu";
    #[inline]
    fn vector_to_enu(v: &Vector3<f64>) -> Vector3<f64> {
        *v
    }
    #[inline]
    fn vector_from_enu(v: &Vector3<f64>) -> Vector3<f64> {
        *v
    }
    #[inline]
    fn quat_to_enu(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        *q
    }
    #[inline]
    fn quat_from_enu(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        *q
    }
    fn dcm_from_euler(e: &EulerAngles) -> Matrix3<f64> {
        e.dcm_enu()
    }
    fn euler_from_dcm(c: &Matrix3<f64>) -> EulerAngles {
        EulerAngles::from_dcm_enu(c)
    }
}

impl LocalLevel for NedFrd {
    type Nav = Ned;
    type Body = Frd;
    const NAME: &'static str = "ned";
    #[inline]
    fn vector_to_enu(v: &Vector3<f64>) -> Vector3<f64> {
        permute(v)
    }
    #[inline]
    fn vector_from_enu(v: &Vector3<f64>) -> Vector3<f64> {
        permute(v)
    }
    #[inline]
    fn quat_to_enu(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        permute_quat(q)
    }
    #[inline]
    fn quat_from_enu(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        permute_quat(q)
    }
    fn dcm_from_euler(e: &EulerAngles) -> Matrix3<f64> {
        e.dcm_ned()
    }
    fn euler_from_dcm(c: &Matrix3<f64>) -> EulerAngles {
        EulerAngles::from_dcm_ned(c)
    }
}

impl Rotation<Rfu, Enu> {
    /// The attitude `C_RFU^ENU` from heading, pitch and roll.
    pub fn from_euler(e: EulerAngles) -> Self {
        EnuRfu::attitude_from_euler(&e)
    }
    /// Heading, pitch and roll of this attitude.
    pub fn euler(&self) -> EulerAngles {
        EnuRfu::euler_of(self)
    }
    /// The same attitude in the NED/FRD convention, `P C P` (exact).
    pub fn to_ned(&self) -> Rotation<Frd, Ned> {
        Rotation::from_quaternion(permute_quat(self.quaternion()))
    }
}

impl Rotation<Frd, Ned> {
    /// The attitude `C_FRD^NED` from heading, pitch and roll.
    pub fn from_euler(e: EulerAngles) -> Self {
        NedFrd::attitude_from_euler(&e)
    }
    /// Heading, pitch and roll of this attitude.
    pub fn euler(&self) -> EulerAngles {
        NedFrd::euler_of(self)
    }
    /// The same attitude in the ENU/RFU convention, `P C P` (exact).
    pub fn to_enu(&self) -> Rotation<Rfu, Enu> {
        Rotation::from_quaternion(permute_quat(self.quaternion()))
    }
}
