//! The solution at any time, at the IMU or at a sensor on a lever arm (docs/filter.md §8.18).

use nalgebra::Vector3;
use sins_model::frames::{BodyFrame, Vector};

use super::config::body_to_rfu;
use super::history::{interpolate_state, radii};
use super::outputs::NavSigmas;
use super::recovery::offset_by_m;
use crate::earth::Earth;
use crate::state::NavState;

/// The solution at a time.
///
/// The solution at any time, at the IMU or at a sensor on a lever arm (docs/filter.md §8.18).
///
/// Between two navigation updates `a`, `b` (`h = t_b − t_a`) the state is interpolated as in
/// [`super::history`]: position by the cubic Hermite polynomial through both positions and
/// velocities, velocity linearly, attitude by normalised linear interpolation; the sigmas
/// linearly. The interpolation error is bounded by `h⁴/384 · max|r⁗|`, `h²/8 · max|a'|` and
/// `(ω h)³/240`: 1.1e-11 m, 1.5e-5 m/s and 1.8e-10 rad at 100 updates per second in a 20 °/s turn
/// at 10 m/s, far below the solution's own sigmas.
///
/// **Lever arm.** A sensor at `l` (body axes) from the IMU is at `r + C_b^n l` and moves at
/// `v + C_b^n (ω_nb^b × l)`, with `ω_nb^b` the body's rate relative to the navigation frame
/// from the attitude change between `a` and `b`. Its position sigmas add the attitude's,
/// `σ_i² + |l|² (σ_roll² + σ_pitch² + σ_heading²)` (a bound: it ignores the correlation of
/// position and attitude errors, so it is never optimistic by it); its velocity sigmas are the
/// IMU's (the rate is not a state).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StateAt {
    /// Position, velocity (ENU) and attitude (RFU to ENU) at the requested time.
    pub state: NavState,
    /// Their one-sigma uncertainties.
    pub sigmas: NavSigmas,
    /// The body's angular rate relative to the navigation frame \[rad/s\], RFU body axes.
    pub rate_nb_rfu_rad_s: Vector3<f64>,
}

impl StateAt {
    /// The state at `time_ns` between navigation states `a` and `b` (`a` no later than `b`)
    /// with sigmas `sigmas` (see the module docs; [`NavSigmas::lerp`] interpolates the sigmas).
    pub fn between(
        a: &NavState,
        b: &NavState,
        time_ns: i64,
        sigmas: NavSigmas,
        earth: &Earth,
    ) -> Self {
        let state = interpolate_state(a, b, time_ns, earth);
        let dt = (b.time_ns - a.time_ns) as f64 * 1e-9;
        let rate_nb_rfu_rad_s = if dt > 0.0 {
            // C_b^n(t_b) = C_b^n(t_a) C(Δ): Δ = q_a⁻¹ q_b in body axes.
            (a.q_b_n.inverse() * b.q_b_n).scaled_axis() / dt
        } else {
            Vector3::zeros()
        };
        Self {
            state,
            sigmas,
            rate_nb_rfu_rad_s,
        }
    }

    /// The same solution at a sensor `lever_arm_m` from the IMU in body frame `B`'s axes (see
    /// the module docs).
    pub fn at_lever_arm<B: BodyFrame>(&self, lever_arm_m: &Vector<B>, earth: &Earth) -> Self {
        let l = body_to_rfu(lever_arm_m);
        let c = self.state.q_b_n.to_rotation_matrix().into_inner();
        let s = &self.state;
        let (rm, rn_cos) = radii(s, earth);
        let [lat_rad, lon_rad, height_m] =
            offset_by_m(&[s.lat_rad, s.lon_rad, s.height_m], &(c * l), rm, rn_cos);
        let state = NavState {
            lat_rad,
            lon_rad,
            height_m,
            vel_enu_mps: s.vel_enu_mps + c * self.rate_nb_rfu_rad_s.cross(&l),
            ..*s
        };
        let a = &self.sigmas.attitude_rad;
        let extra = l.norm_squared() * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        let mut sigmas = self.sigmas;
        sigmas.position_enu_m = sigmas
            .position_enu_m
            .map(|p| sins_model::math::sqrt(p * p + extra));
        Self {
            state,
            sigmas,
            rate_nb_rfu_rad_s: self.rate_nb_rfu_rad_s,
        }
    }
}
