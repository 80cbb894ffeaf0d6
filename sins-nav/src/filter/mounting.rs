//! The IMU's mounting in a land vehicle, for the non-holonomic constraint (docs/filter.md

use nalgebra::{Matrix3, Vector3};
use sins_model::frames::Rotation;
use sins_model::units::DEG;
use sins_model::{EnuRfu, EulerAngles, LocalLevel, math};

use crate::state::NavState;

/// The IMU's attitude relative to the vehicle: roll, pitch and yaw of the IMU's axes in the
/// vehicle's, as heading, pitch and roll are the body's in the navigation frame (see the module
/// docs). The same angles in either body convention.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleMounting {
    /// Roll \[rad\].
    pub roll_rad: f64,
    /// Pitch \[rad\].
    pub pitch_rad: f64,
    /// Yaw, clockwise seen from above \[rad\].
    pub yaw_rad: f64,
}

impl VehicleMounting {
    /// The IMU's axes are the vehicle's.
    pub const ALIGNED: Self = Self {
        roll_rad: 0.0,
        pitch_rad: 0.0,
        yaw_rad: 0.0,
    };

    /// From angles in degrees.
    pub fn from_degrees(roll_deg: f64, pitch_deg: f64, yaw_deg: f64) -> Self {
        Self {
            roll_rad: roll_deg * DEG,
            pitch_rad: pitch_deg * DEG,
            yaw_rad: yaw_deg * DEG,
        }
    }

    /// `C_b^v`: from the IMU's RFU axes to the vehicle's right, forward, up axes.
    pub fn matrix(&self) -> Matrix3<f64> {
        EnuRfu::attitude_from_euler(&EulerAngles {
            roll_rad: self.roll_rad,
            pitch_rad: self.pitch_rad,
            heading_rad: self.yaw_rad,
        })
        .dcm()
    }

    /// The mounting whose vehicle forward axis is the direction `d` in the IMU's RFU axes: the
    /// vehicle's axes are those of heading `atan2(d_R, d_F)` and pitch `asin(d_U/|d|)` in the
    /// IMU's (no roll about that axis, which the constraint does not see), and the angles are
    /// the IMU's attitude in them.
    pub fn from_forward_axis(d: &Vector3<f64>) -> Self {
        let n = d.norm();
        let vehicle_in_imu = EnuRfu::attitude_from_euler(&EulerAngles {
            roll_rad: 0.0,
            pitch_rad: math::asin((d.z / n).clamp(-1.0, 1.0)),
            heading_rad: math::atan2(d.x, d.y),
        });
        let imu_in_vehicle = Rotation::from_quaternion(vehicle_in_imu.quaternion().inverse());
        let e = EnuRfu::euler_of(&imu_in_vehicle);
        Self {
            roll_rad: e.roll_rad,
            pitch_rad: e.pitch_rad,
            yaw_rad: e.heading_rad,
        }
    }
}

/// A mounting estimate (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountingEstimate {
    /// The mounting (roll zero).
    pub mounting: VehicleMounting,
    /// Straight driving used \[s\].
    pub used_s: f64,
    /// The standard deviations of the one-second mean yaw and pitch over that time \[rad\]
    /// (the spread of the data, not the estimate's sigma).
    pub spread_rad: [f64; 2],
}

/// When [`MountingEstimator`] collects, and how much (named, so that the three numbers of
/// different units cannot be swapped).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StraightDriving {
    /// Collect only above this speed \[m/s\].
    pub min_speed_mps: f64,
    /// ... and below this yaw rate \[rad/s\].
    pub max_yaw_rate_rad_s: f64,
    /// Straight driving needed for the estimate \[s\].
    pub needed_s: f64,
}

/// Collects the filter's body-axis velocity while the vehicle drives straight and estimates
/// the mounting once enough is collected.
///
/// The IMU's mounting in a land vehicle, for the non-holonomic constraint (docs/filter.md
/// §8.4.4).
///
/// A land vehicle does not slide sideways nor jump: its velocity has no component along its
/// right and up axes. The IMU's axes are rarely exactly the vehicle's (a few degrees of yaw
/// and pitch are usual), and a constraint written in the IMU's axes then forces a wrong
/// velocity direction on every aided epoch. [`VehicleMounting`] gives the rotation `C_b^v` from
/// the IMU's RFU axes to the vehicle's right, forward, up axes; [`MountingEstimator`] finds its
/// yaw and pitch once, from the filter's own (GNSS-aided) velocity in the IMU's axes while the
/// vehicle drives straight: the vehicle's forward axis is the direction of that velocity,
/// `d = v^b/|v^b|` ([`VehicleMounting::from_forward_axis`]; to first order the IMU's yaw and
/// pitch in the vehicle are `−atan2(d_R, d_F)` and `−asin(d_U)`). The roll about the forward
/// axis does not change the constraint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountingEstimator {
    min_speed_mps: f64,
    max_yaw_rate_rad_s: f64,
    needed_s: f64,
    sum: Vector3<f64>,
    used_s: f64,
    /// The current one-second block: its direction sum and length.
    block: (Vector3<f64>, f64),
    /// Sums of the blocks' yaw and pitch and their squares, and the block count.
    angles: [f64; 5],
}

impl MountingEstimator {
    /// Collects samples above `min_speed_mps` turning slower than `max_yaw_rate_rad_s` until
    /// `needed_s` of them are in.
    pub fn new(when: StraightDriving) -> Self {
        let StraightDriving {
            min_speed_mps,
            max_yaw_rate_rad_s,
            needed_s,
        } = when;
        Self {
            min_speed_mps,
            max_yaw_rate_rad_s,
            needed_s,
            sum: Vector3::zeros(),
            used_s: 0.0,
            block: (Vector3::zeros(), 0.0),
            angles: [0.0; 5],
        }
    }

    /// Straight driving collected so far \[s\].
    pub fn used_s(&self) -> f64 {
        self.used_s
    }

    /// Adds the filter's state over `dt_s` with the IMU's angular rate `rate_rfu` \[rad/s\];
    /// returns the estimate once enough straight driving is in (and every time after).
    pub fn push(
        &mut self,
        state: &NavState,
        rate_rfu: &Vector3<f64>,
        dt_s: f64,
    ) -> Option<MountingEstimate> {
        let v = state.vel_enu_mps;
        let speed = v.norm();
        // The yaw rate about the local vertical, from the body rate.
        let yaw_rate = (state.q_b_n * rate_rfu).z.abs();
        if speed >= self.min_speed_mps && yaw_rate <= self.max_yaw_rate_rad_s && dt_s > 0.0 {
            let d = state.q_b_n.inverse() * (v / speed);
            self.sum += d * dt_s;
            self.used_s += dt_s;
            self.block.0 += d * dt_s;
            self.block.1 += dt_s;
            if self.block.1 >= 1.0 {
                let m = VehicleMounting::from_forward_axis(&self.block.0);
                self.angles[0] += m.yaw_rad;
                self.angles[1] += m.yaw_rad * m.yaw_rad;
                self.angles[2] += m.pitch_rad;
                self.angles[3] += m.pitch_rad * m.pitch_rad;
                self.angles[4] += 1.0;
                self.block = (Vector3::zeros(), 0.0);
            }
        }
        self.estimate()
    }

    /// The estimate, once enough straight driving is in.
    pub fn estimate(&self) -> Option<MountingEstimate> {
        if self.used_s < self.needed_s || self.sum.norm() == 0.0 {
            return None;
        }
        let n = self.angles[4].max(1.0);
        let sd = |s: f64, s2: f64| math::sqrt((s2 / n - (s / n) * (s / n)).max(0.0));
        Some(MountingEstimate {
            mounting: VehicleMounting::from_forward_axis(&self.sum),
            used_s: self.used_s,
            spread_rad: [
                sd(self.angles[0], self.angles[1]),
                sd(self.angles[2], self.angles[3]),
            ],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forward_axis_round_trips_through_the_mounting() {
        let m = VehicleMounting::from_degrees(0.0, -6.6, 5.35);
        let c = m.matrix();
        // The vehicle's forward axis in the IMU's axes.
        let d = c.transpose() * Vector3::y();
        let back = VehicleMounting::from_forward_axis(&(d * 3.0));
        // The same forward axis (the roll about it is free), close to the angles to first order.
        let d_back = back.matrix().transpose() * Vector3::y();
        assert!((d_back - d).norm() < 1e-14, "{back:?} {m:?} {d}");
        assert!(
            (back.yaw_rad - m.yaw_rad).abs() < 1e-2 && (back.pitch_rad - m.pitch_rad).abs() < 1e-2
        );
        // A velocity along the vehicle's forward axis has no right or up component there.
        let v_vehicle = c * (d * 12.0);
        assert!(v_vehicle.x.abs() < 1e-13 && v_vehicle.z.abs() < 1e-13);
        // An IMU yawed to the right sees the vehicle's forward axis to its left.
        assert!(d.x < 0.0 && d.z > 0.0);
    }
}
