//! Frame-typed vectors and rotations for the navigation boundary.
//!
//! A [`Vector<F>`] is a 3-vector resolved in frame `F`; a [`Rotation<From, To>`] maps coordinates
//! from `From` to `To` (it is `C_From^To`). Products only compile when the frames chain, so
//! resolving a vector in the wrong frame is a type error:
//!
//! ```
//! use sins_model::frames::{Enu, Rfu, Rotation, Vector};
//! use sins_model::EulerAngles;
//! let c_b_n = Rotation::<Rfu, Enu>::from_euler(EulerAngles::from_degrees(0.0, 0.0, 90.0));
//! let forward: Vector<Rfu> = Vector::new(0.0, 1.0, 0.0);
//! let v_n: Vector<Enu> = c_b_n * forward; // heading 90°: forward points East
//! assert!((v_n.x() - 1.0).abs() < 1e-15);
//! ```
//!
//! ```compile_fail
//! use sins_model::frames::{Enu, Ned, Rfu, Rotation, Vector};
//! let c_b_n: Rotation<Rfu, Enu> = Rotation::identity_between();
//! let f_ned: Vector<Ned> = Vector::new(0.0, 0.0, -9.8);
//! let wrong = c_b_n * f_ned; // C_b^n needs a body-frame vector
//! ```
//!
//! The tags are zero-sized; the wrappers cost nothing at run time. Keep them at API edges: the
//! least-squares internals and tables use plain nalgebra types.

use core::fmt;
use core::marker::PhantomData;
use core::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::rotation::{dcm_from_quat, quat_from_dcm, rotation_vector_from_quat};

/// A coordinate frame tag.
pub trait Frame: Copy + Default + fmt::Debug + 'static {
    /// A short name for messages.
    const NAME: &'static str;
}

/// A local-level navigation frame tag (NED or ENU).
pub trait NavigationFrame: Frame {}

/// A body frame tag (FRD or RFU), with its exact relation to RFU.
///
/// Axis `i` of the frame is `sign · e_j` of RFU for `(j, sign) = RFU_AXES[i]`: a permutation with
/// sign changes, so converting a vector (or a sample) between body frames is exact in floating
/// point.
pub trait BodyFrame: Frame {
    /// For each axis of this frame, the RFU axis it lies along and the sign.
    const RFU_AXES: [(usize, f64); 3];

    /// A vector in this frame's axes, in RFU axes (exact).
    #[inline]
    fn to_rfu(v: &Vector3<f64>) -> Vector3<f64> {
        let mut out = Vector3::zeros();
        for (i, (j, sign)) in Self::RFU_AXES.into_iter().enumerate() {
            out[j] = sign * v[i];
        }
        out
    }

    /// A vector in RFU axes, in this frame's axes (exact).
    #[inline]
    fn from_rfu(v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|i, _| {
            let (j, sign) = Self::RFU_AXES[i];
            sign * v[j]
        })
    }

    /// A vector in this frame's axes, in the axes of body frame `B` (exact).
    #[inline]
    fn convert<B: BodyFrame>(v: &Vector3<f64>) -> Vector3<f64> {
        B::from_rfu(&Self::to_rfu(v))
    }
}

macro_rules! frame {
    ($(#[$doc:meta])* $name:ident, $label:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct $name;
        impl Frame for $name {
            const NAME: &'static str = $label;
        }
    };
}

frame!(
    /// North-East-Down local-level navigation axes.
    Ned, "NED"
);
frame!(
    /// East-North-Up local-level navigation axes.
    Enu, "ENU"
);
frame!(
    /// Body axes forward-right-down (the NED convention's body frame).
    Frd, "FRD"
);
frame!(
    /// Body axes right-forward-up (the ENU convention's body frame, PSINS' "X-right, Y-forward, Z-up").
    Rfu, "RFU"
);

impl NavigationFrame for Ned {}
impl NavigationFrame for Enu {}

impl BodyFrame for Rfu {
    const RFU_AXES: [(usize, f64); 3] = [(0, 1.0), (1, 1.0), (2, 1.0)];
    #[inline]
    fn to_rfu(v: &Vector3<f64>) -> Vector3<f64> {
        *v
    }
    #[inline]
    fn from_rfu(v: &Vector3<f64>) -> Vector3<f64> {
        *v
    }
}

/// Forward = RFU y, right = RFU x, down = −RFU z.
impl BodyFrame for Frd {
    const RFU_AXES: [(usize, f64); 3] = [(1, 1.0), (0, 1.0), (2, -1.0)];
    #[inline]
    fn to_rfu(v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(v.y, v.x, -v.z)
    }
    #[inline]
    fn from_rfu(v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(v.y, v.x, -v.z)
    }
}

/// A 3-vector resolved in frame `F`.
pub struct Vector<F: Frame> {
    raw: Vector3<f64>,
    frame: PhantomData<fn() -> F>,
}

impl<F: Frame> Clone for Vector<F> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<F: Frame> Copy for Vector<F> {}
impl<F: Frame> PartialEq for Vector<F> {
    fn eq(&self, other: &Self) -> bool {
        self.raw == other.raw
    }
}
impl<F: Frame> Default for Vector<F> {
    fn default() -> Self {
        Self::from_raw(Vector3::zeros())
    }
}
impl<F: Frame> fmt::Debug for Vector<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Vector<{}>[{}, {}, {}]",
            F::NAME,
            self.raw.x,
            self.raw.y,
            self.raw.z
        )
    }
}

impl<F: Frame> Vector<F> {
    /// From components in frame `F`.
    #[inline]
    pub fn new(x: f64, y: f64, z: f64) -> Self {
        Self::from_raw(Vector3::new(x, y, z))
    }
    /// Tags a plain vector as resolved in `F`.
    #[inline]
    pub fn from_raw(raw: Vector3<f64>) -> Self {
        Self {
            raw,
            frame: PhantomData,
        }
    }
    /// The zero vector.
    #[inline]
    pub fn zeros() -> Self {
        Self::default()
    }
    /// The plain components.
    #[inline]
    pub fn raw(&self) -> &Vector3<f64> {
        &self.raw
    }
    /// The plain components, by value.
    #[inline]
    pub fn into_raw(self) -> Vector3<f64> {
        self.raw
    }
    /// First component.
    #[inline]
    pub fn x(&self) -> f64 {
        self.raw.x
    }
    /// Second component.
    #[inline]
    pub fn y(&self) -> f64 {
        self.raw.y
    }
    /// Third component.
    #[inline]
    pub fn z(&self) -> f64 {
        self.raw.z
    }
    /// Euclidean norm.
    #[inline]
    pub fn norm(&self) -> f64 {
        self.raw.norm()
    }
    /// Dot product of two vectors in the same frame.
    #[inline]
    pub fn dot(&self, other: &Self) -> f64 {
        self.raw.dot(&other.raw)
    }
    /// Cross product of two vectors in the same frame.
    #[inline]
    pub fn cross(&self, other: &Self) -> Self {
        Self::from_raw(self.raw.cross(&other.raw))
    }
}

impl<F: Frame> Add for Vector<F> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::from_raw(self.raw + rhs.raw)
    }
}
impl<F: Frame> Sub for Vector<F> {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::from_raw(self.raw - rhs.raw)
    }
}
impl<F: Frame> Neg for Vector<F> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::from_raw(-self.raw)
    }
}
impl<F: Frame> Mul<f64> for Vector<F> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: f64) -> Self {
        Self::from_raw(self.raw * rhs)
    }
}

/// The rotation `C_From^To` (coordinates in `From` -> coordinates in `To`), stored as a Hamilton
/// scalar-first unit quaternion `q_From^To` with `v^To = q ⊗ v^From ⊗ q*`.
pub struct Rotation<From: Frame, To: Frame> {
    q: UnitQuaternion<f64>,
    frames: PhantomData<fn() -> (From, To)>,
}

impl<A: Frame, B: Frame> Clone for Rotation<A, B> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<A: Frame, B: Frame> Copy for Rotation<A, B> {}
impl<A: Frame, B: Frame> PartialEq for Rotation<A, B> {
    fn eq(&self, other: &Self) -> bool {
        self.q == other.q
    }
}
impl<A: Frame, B: Frame> fmt::Debug for Rotation<A, B> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Rotation<{} -> {}>[{}, {}, {}, {}]",
            A::NAME,
            B::NAME,
            self.q.w,
            self.q.i,
            self.q.j,
            self.q.k
        )
    }
}

impl<A: Frame, B: Frame> Rotation<A, B> {
    /// From a unit quaternion `q_A^B` (scalar first, Hamilton).
    #[inline]
    pub fn from_quaternion(q: UnitQuaternion<f64>) -> Self {
        Self {
            q,
            frames: PhantomData,
        }
    }

    /// From a DCM `C_A^B`, by Shepperd's method. Small departures from orthonormality are
    /// projected away; use [`crate::rotation::orthonormality_error`] first if the input is
    /// untrusted.
    #[inline]
    pub fn from_dcm(c: &Matrix3<f64>) -> Self {
        Self::from_quaternion(quat_from_dcm(c))
    }

    /// The rotation with the same components between frames that coincide at this instant, for
    /// example a body frame aligned with the navigation frame.
    #[inline]
    pub fn identity_between() -> Self {
        Self::from_quaternion(UnitQuaternion::identity())
    }

    /// The quaternion `q_A^B`.
    #[inline]
    pub fn quaternion(&self) -> &UnitQuaternion<f64> {
        &self.q
    }

    /// The DCM `C_A^B`.
    #[inline]
    pub fn dcm(&self) -> Matrix3<f64> {
        dcm_from_quat(&self.q)
    }

    /// The inverse rotation `C_B^A`.
    #[inline]
    pub fn inverse(&self) -> Rotation<B, A> {
        Rotation::from_quaternion(self.q.inverse())
    }

    /// The rotation vector of `q_A^B`, angle in `[0, π]`.
    #[inline]
    pub fn rotation_vector(&self) -> Vector3<f64> {
        rotation_vector_from_quat(&self.q)
    }

    /// The angle between two rotations of the same frames \[rad\], in `[0, π]`.
    #[inline]
    pub fn angle_to(&self, other: &Self) -> f64 {
        rotation_vector_from_quat(&(self.q.inverse() * other.q)).norm()
    }
}

impl<A: Frame, B: Frame> Mul<Vector<A>> for Rotation<A, B> {
    type Output = Vector<B>;
    #[inline]
    fn mul(self, v: Vector<A>) -> Vector<B> {
        Vector::from_raw(self.dcm() * v.raw)
    }
}

impl<A: Frame, B: Frame, C: Frame> Mul<Rotation<A, B>> for Rotation<B, C> {
    type Output = Rotation<A, C>;
    #[inline]
    fn mul(self, rhs: Rotation<A, B>) -> Rotation<A, C> {
        Rotation::from_quaternion(self.q * rhs.q)
    }
}
