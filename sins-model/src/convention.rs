//! The two local-level conventions and the conversion between them (docs/navigation.md §4.1).
//!
//! | convention | navigation axes | body axes | gravity `g^n` | Earth rate `ω_ie^n` |
//! |---|---|---|---|---|
//! | [`EnuRfu`](crate::EnuRfu) | East, North, Up | Right, Forward, Up | `[0, 0, -γ]` | `[0, ω cos L, ω sin L]` |
//! | [`NedFrd`](crate::NedFrd) | North, East, Down | Forward, Right, Down | `[0, 0, +γ]` | `[ω cos L, 0, -ω sin L]` |
//!
//! The involutory matrix `P = [[0,1,0],[1,0,0],[0,0,-1]]` (`P = Pᵀ = P⁻¹`, det +1, the 180°
//! rotation about `(1,1,0)/√2`) converts both the navigation and the body axes:
//! `v^NED = P v^ENU`, `v^FRD = P v^RFU`, `C_FRD^NED = P C_RFU^ENU P`. For a quaternion
//! `[w, x, y, z]` this is `[w, y, x, -z]`, exact in floating point.
//!
//! ```
//! use sins_model::{EnuRfu, LocalLevel, NedFrd};
//! use sins_model::EulerAngles;
//! let e = EulerAngles::from_degrees(-3.0, 2.0, 30.0);
//! let c_enu = EnuRfu::dcm_from_euler(&e);
//! let c_ned = NedFrd::dcm_from_euler(&e);
//! let p = sins_model::convention::P;
//! assert!((p * c_enu * p - c_ned).abs().max() < 1e-15);
//! ```

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::frames::{Enu, Frd, Ned, Rfu, Vector};
use crate::rotation::quat_wxyz;

/// The ENU <-> NED (and RFU <-> FRD) permutation `[[0,1,0],[1,0,0],[0,0,-1]]`.
pub const P: Matrix3<f64> = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);

/// Swaps the first two components and negates the third: `P v`, exact.
#[inline]
pub fn permute(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.y, v.x, -v.z)
}

/// The same permutation for per-axis magnitudes (standard deviations, scale factors), which
/// change axes without a sign: `[a₁, a₂, a₃] -> [a₂, a₁, a₃]`, exact.
#[inline]
pub fn permute_sigmas(s: &[f64; 3]) -> [f64; 3] {
    [s[1], s[0], s[2]]
}

/// `P C P` for a DCM, exact (a permutation of entries with sign changes).
#[inline]
pub fn permute_dcm(c: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        c[(1, 1)],
        c[(1, 0)],
        -c[(1, 2)],
        c[(0, 1)],
        c[(0, 0)],
        -c[(0, 2)],
        -c[(2, 1)],
        -c[(2, 0)],
        c[(2, 2)],
    )
}

/// The quaternion of `P C P`: `[w, x, y, z] -> [w, y, x, -z]`, exact.
#[inline]
pub fn permute_quat(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    quat_wxyz(q.w, q.j, q.i, -q.k)
}

macro_rules! vector_conversion {
    ($from:ty, $to:ty, $name:ident) => {
        impl Vector<$from> {
            #[doc = concat!("The same vector in ", stringify!($to), " axes (`P v`, exact).")]
            #[inline]
            pub fn $name(&self) -> Vector<$to> {
                Vector::from_raw(permute(self.raw()))
            }
        }
    };
}

vector_conversion!(Enu, Ned, to_ned);
vector_conversion!(Ned, Enu, to_enu);
vector_conversion!(Rfu, Frd, to_frd);
vector_conversion!(Frd, Rfu, to_rfu);
