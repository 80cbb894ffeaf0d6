//! Trajectory generation: a motion profile -> truth and the exact increments of an ideal IMU

use alloc::vec;
use alloc::vec::Vec;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use sins_model::math;
use sins_model::rotation::quat_wxyz;
use sins_model::units::ns_to_s;
use sins_model::{IncrementSample, SensorTemperature};

use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::state::NavState;

/// One piece of a motion profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    /// Standing still (speed must be 0).
    Static {
        /// Duration \[s\].
        duration_s: f64,
    },
    /// Constant speed and heading.
    Cruise {
        /// Duration \[s\].
        duration_s: f64,
    },
    /// A speed change at `accel_mps2`, reached and left along raised-cosine ramps of `ramp_s`.
    Accelerate {
        /// Speed at the end \[m/s\].
        to_speed_mps: f64,
        /// Acceleration magnitude between the ramps \[m/s²\].
        accel_mps2: f64,
        /// Ramp duration \[s\].
        ramp_s: f64,
    },
    /// A heading change at `rate_rad_s`, with raised-cosine ramps; positive angle turns right.
    Turn {
        /// Heading change \[rad\], positive clockwise (right).
        angle_rad: f64,
        /// Turn-rate magnitude between the ramps \[rad/s\].
        rate_rad_s: f64,
        /// Ramp duration \[s\].
        ramp_s: f64,
    },
}

/// A segment resolved in time: when it starts and with what speed and heading.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    start_s: f64,
    duration_s: f64,
    speed0: f64,
    heading0: f64,
    /// Signed magnitude of the ramped quantity (acceleration or turn rate), 0 otherwise.
    magnitude: f64,
    ramp_s: f64,
    hold_s: f64,
    turn: bool,
}

/// The raised-cosine profile `r(τ)` (0 -> 1 -> 0 over rise, hold, fall) and its integral.
fn ramp_profile(tau: f64, ramp: f64, hold: f64) -> (f64, f64) {
    use core::f64::consts::PI;
    if ramp > 0.0 && tau < ramp {
        let x = PI * tau / ramp;
        (
            (1.0 - math::cos(x)) * 0.5,
            0.5 * (tau - ramp / PI * math::sin(x)),
        )
    } else if tau < ramp + hold {
        (1.0, 0.5 * ramp + (tau - ramp))
    } else if ramp > 0.0 {
        let t2 = (tau - ramp - hold).min(ramp);
        let x = PI * t2 / ramp;
        (
            (1.0 + math::cos(x)) * 0.5,
            0.5 * ramp + hold + 0.5 * (t2 + ramp / PI * math::sin(x)),
        )
    } else {
        (0.0, hold)
    }
}

/// A motion profile: a start point and a list of segments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionProfile {
    /// Start latitude \[rad\].
    pub lat_rad: f64,
    /// Start longitude \[rad\].
    pub lon_rad: f64,
    /// Height \[m\] (constant: the motion is level).
    pub height_m: f64,
    /// Initial heading \[rad\].
    pub heading_rad: f64,
    /// The segments, in order.
    pub segments: Vec<Segment>,
}

impl MotionProfile {
    /// The docs/experiment.md §6.4 vehicle run: at 40° N, 116° E, heading North, `static_s` parked, then up to
    /// 15 m/s at 0.5 m/s² and, until `drive_s` of driving, cycles of 570 s straight and a 90°
    /// right turn at 3 °/s (ramps of 2 s).
    pub fn vehicle_route(static_s: f64, drive_s: f64) -> Self {
        let mut segments = vec![Segment::Static {
            duration_s: static_s,
        }];
        let accel = Segment::Accelerate {
            to_speed_mps: 15.0,
            accel_mps2: 0.5,
            ramp_s: 2.0,
        };
        segments.push(accel);
        let turn = Segment::Turn {
            angle_rad: 90f64.to_radians(),
            rate_rad_s: 3f64.to_radians(),
            ramp_s: 2.0,
        };
        let mut t = 32.0; // the acceleration: 30 s at 0.5 m/s² plus one ramp
        while t < drive_s {
            let cruise = (drive_s - t).min(570.0);
            segments.push(Segment::Cruise { duration_s: cruise });
            t += cruise;
            if t < drive_s {
                segments.push(turn);
                t += 32.0;
            }
        }
        Self {
            lat_rad: 40f64.to_radians(),
            lon_rad: 116f64.to_radians(),
            height_m: 0.0,
            heading_rad: 0.0,
            segments,
        }
    }

    /// Parked for `duration_s` at the docs/experiment.md §6.4 start.
    pub fn parked(duration_s: f64) -> Self {
        Self {
            lat_rad: 40f64.to_radians(),
            lon_rad: 116f64.to_radians(),
            height_m: 0.0,
            heading_rad: 0.0,
            segments: vec![Segment::Static { duration_s }],
        }
    }

    fn pieces(&self) -> Result<Vec<Piece>> {
        let mut pieces = Vec::with_capacity(self.segments.len());
        let (mut t, mut v, mut psi) = (0.0, 0.0, self.heading_rad);
        let bad = |what, value| Error::InvalidParameter {
            what,
            value,
            reason: "must be finite and positive",
        };
        for seg in &self.segments {
            let p = match *seg {
                Segment::Static { duration_s } | Segment::Cruise { duration_s } => {
                    if !(duration_s.is_finite() && duration_s >= 0.0) {
                        return Err(bad("segment duration", duration_s));
                    }
                    if matches!(seg, Segment::Static { .. }) && v != 0.0 {
                        return Err(Error::InvalidParameter {
                            what: "speed at a static segment",
                            value: v,
                            reason: "must be 0",
                        });
                    }
                    Piece {
                        start_s: t,
                        duration_s,
                        speed0: v,
                        heading0: psi,
                        magnitude: 0.0,
                        ramp_s: 0.0,
                        hold_s: duration_s,
                        turn: false,
                    }
                }
                Segment::Accelerate {
                    to_speed_mps,
                    accel_mps2,
                    ramp_s,
                } => {
                    if !(accel_mps2.is_finite() && accel_mps2 > 0.0) {
                        return Err(bad("acceleration", accel_mps2));
                    }
                    let dv = to_speed_mps - v;
                    let hold = dv.abs() / accel_mps2 - ramp_s;
                    if !(ramp_s >= 0.0 && hold >= 0.0) || to_speed_mps < 0.0 {
                        return Err(Error::InvalidParameter {
                            what: "acceleration ramp",
                            value: ramp_s,
                            reason: "ramps longer than the speed change allows",
                        });
                    }
                    let p = Piece {
                        start_s: t,
                        duration_s: hold + 2.0 * ramp_s,
                        speed0: v,
                        heading0: psi,
                        magnitude: accel_mps2 * dv.signum(),
                        ramp_s,
                        hold_s: hold,
                        turn: false,
                    };
                    v = to_speed_mps;
                    p
                }
                Segment::Turn {
                    angle_rad,
                    rate_rad_s,
                    ramp_s,
                } => {
                    if !(rate_rad_s.is_finite() && rate_rad_s > 0.0) {
                        return Err(bad("turn rate", rate_rad_s));
                    }
                    let hold = angle_rad.abs() / rate_rad_s - ramp_s;
                    if !(ramp_s >= 0.0 && hold >= 0.0) {
                        return Err(Error::InvalidParameter {
                            what: "turn ramp",
                            value: ramp_s,
                            reason: "ramps longer than the turn allows",
                        });
                    }
                    let p = Piece {
                        start_s: t,
                        duration_s: hold + 2.0 * ramp_s,
                        speed0: v,
                        heading0: psi,
                        magnitude: rate_rad_s * angle_rad.signum(),
                        ramp_s,
                        hold_s: hold,
                        turn: true,
                    };
                    psi += angle_rad;
                    p
                }
            };
            t += p.duration_s;
            pieces.push(p);
        }
        Ok(pieces)
    }

    /// The total duration \[s\].
    pub fn duration_s(&self) -> Result<f64> {
        Ok(self
            .pieces()?
            .last()
            .map_or(0.0, |p| p.start_s + p.duration_s))
    }
}

/// Speed, its rate, heading and its rate at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Kinematics {
    speed: f64,
    accel: f64,
    heading: f64,
    heading_rate: f64,
}

/// Generates the truth and the ideal increments of a profile at a sample rate.
///
/// Trajectory generation: a motion profile -> truth and the exact increments of an ideal IMU
/// (docs/experiment.md §6.5, inverse mechanization).
///
/// The vehicle moves level (pitch = roll = 0) with speed `V(t)` and heading `ψ(t)` (clockwise
/// from North). Speed and heading rate change along raised-cosine ramps, so acceleration and turn
/// rate are continuous. With `C_b^n = R_z(−ψ)` (ENU/RFU):
///
/// * `v^n = V [sin ψ, cos ψ, 0]`, `v̇^n = V̇ [sin ψ, cos ψ, 0] + V ψ̇ [cos ψ, −sin ψ, 0]`;
/// * `ω_ib^b = C_n^b (ω_ie^n + ω_en^n) + [0, 0, −ψ̇]` (heading is clockwise, body z is up);
/// * `f^b = C_n^b (v̇^n + (2ω_ie^n + ω_en^n) × v^n − g^n)`;
/// * `L̇ = v_N/(R_M + h)`, `λ̇ = v_E/((R_N + h) cos L)`, integrated by RK4 on a grid four times
///   finer than the sample interval;
/// * increments `Δθ_k = ∫ω_ib^b dt`, `Δv_k = ∫f^b dt` by composite Simpson on the same grid
///   (quadrature error of order (Δt/4)⁴, far below any sensor error).
///
/// Coning and sculling are not in the increments' definition: they are what the navigator
/// reconstructs. The generator and the navigator must share the [`Earth`] model.
#[derive(Clone, Debug)]
pub struct TrajectoryGenerator {
    earth: Earth,
    pieces: Vec<Piece>,
    piece: usize,
    interval_ns: i64,
    samples: usize,
    k: usize,
    lat: f64,
    lon: f64,
    height: f64,
}

/// Sub-intervals per sample for the quadrature and the position integration.
const SUBSTEPS: usize = 4;

impl TrajectoryGenerator {
    /// A generator of `profile` at `rate_hz` with the given Earth (the navigator's).
    pub fn new(profile: &MotionProfile, earth: Earth, rate_hz: f64) -> Result<Self> {
        if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= 1e5) {
            return Err(Error::InvalidParameter {
                what: "sample rate",
                value: rate_hz,
                reason: "must be in (0, 1e5] Hz",
            });
        }
        let pieces = profile.pieces()?;
        let interval_ns = math::round(1e9 / rate_hz) as i64;
        let duration = pieces.last().map_or(0.0, |p| p.start_s + p.duration_s);
        let samples = math::floor(duration / ns_to_s(interval_ns)) as usize;
        Ok(Self {
            earth,
            pieces,
            piece: 0,
            interval_ns,
            samples,
            k: 0,
            lat: profile.lat_rad,
            lon: profile.lon_rad,
            height: profile.height_m,
        })
    }

    /// The sample interval \[ns\].
    pub fn interval_ns(&self) -> i64 {
        self.interval_ns
    }

    /// Number of samples the profile yields.
    pub fn len(&self) -> usize {
        self.samples
    }

    /// True when the profile is shorter than one sample.
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// The true state at time 0.
    pub fn initial_state(&mut self) -> NavState {
        let kin = self.kinematics(0.0);
        self.state_at(0, &kin)
    }

    fn kinematics(&mut self, t: f64) -> Kinematics {
        while self.piece + 1 < self.pieces.len() && t >= self.pieces[self.piece + 1].start_s {
            self.piece += 1;
        }
        while self.piece > 0 && t < self.pieces[self.piece].start_s {
            self.piece -= 1;
        }
        let p = &self.pieces[self.piece];
        let tau = (t - p.start_s).clamp(0.0, p.duration_s.max(0.0));
        let (r, integral) = ramp_profile(tau, p.ramp_s, p.hold_s);
        let (rate, delta) = (p.magnitude * r, p.magnitude * integral);
        if p.turn {
            Kinematics {
                speed: p.speed0,
                accel: 0.0,
                heading: p.heading0 + delta,
                heading_rate: rate,
            }
        } else {
            Kinematics {
                speed: p.speed0 + delta,
                accel: rate,
                heading: p.heading0,
                heading_rate: 0.0,
            }
        }
    }

    fn velocity(kin: &Kinematics) -> Vector3<f64> {
        let (s, c) = math::sin_cos(kin.heading);
        Vector3::new(kin.speed * s, kin.speed * c, 0.0)
    }

    /// `(L̇, λ̇)` at latitude `lat` for velocity `v`.
    fn position_rate(&self, lat: f64, v: &Vector3<f64>) -> (f64, f64) {
        let q = self.earth.quantities(lat, self.height, v);
        (
            v.y / (q.r_m + self.height),
            v.x / ((q.r_n + self.height) * math::cos(lat)),
        )
    }

    /// `(ω_ib^b, f^b)` at one instant.
    fn body_inputs(&self, lat: f64, kin: &Kinematics) -> (Vector3<f64>, Vector3<f64>) {
        let v = Self::velocity(kin);
        let (s, c) = math::sin_cos(kin.heading);
        let vdot = Vector3::new(
            kin.accel * s + kin.speed * kin.heading_rate * c,
            kin.accel * c - kin.speed * kin.heading_rate * s,
            0.0,
        );
        let q = self.earth.quantities(lat, self.height, &v);
        // C_n^b = R_z(−ψ)ᵀ = R_z(ψ): [x_b; y_b; z_b] rows of the body axes in ENU.
        let to_body = |w: Vector3<f64>| Vector3::new(c * w.x - s * w.y, s * w.x + c * w.y, w.z);
        let w = to_body(q.w_ie + q.w_en) + Vector3::new(0.0, 0.0, -kin.heading_rate);
        let f = to_body(vdot + (q.w_ie * 2.0 + q.w_en).cross(&v) - q.g);
        (w, f)
    }

    fn state_at(&self, time_ns: i64, kin: &Kinematics) -> NavState {
        let half = -0.5 * kin.heading;
        NavState {
            time_ns,
            lat_rad: self.lat,
            lon_rad: crate::state::wrap_longitude(self.lon),
            height_m: self.height,
            vel_enu_mps: Self::velocity(kin),
            q_b_n: quat_wxyz(math::cos(half), 0.0, 0.0, math::sin(half)),
        }
    }
}

/// One generated sample: the ideal increments over the interval and the truth at its end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeneratedSample {
    /// Ideal increments in RFU body axes.
    pub imu: IncrementSample,
    /// The true state at the end of the interval.
    pub truth: NavState,
}

impl Iterator for TrajectoryGenerator {
    type Item = GeneratedSample;

    fn next(&mut self) -> Option<GeneratedSample> {
        if self.k >= self.samples {
            return None;
        }
        let t0_ns = self.k as i64 * self.interval_ns;
        let dt = ns_to_s(self.interval_ns);
        let h = dt / SUBSTEPS as f64;
        let (mut dth, mut dv) = (Vector3::zeros(), Vector3::zeros());
        let t0 = ns_to_s(t0_ns);
        // Simpson on each substep [t, t + h] with nodes t, t + h/2, t + h; RK4 for (L, λ).
        let mut kin = self.kinematics(t0);
        let (mut w_a, mut f_a) = self.body_inputs(self.lat, &kin);
        for j in 0..SUBSTEPS {
            let t = t0 + j as f64 * h;
            let kin_mid = self.kinematics(t + 0.5 * h);
            let kin_end = self.kinematics(t + h);
            let (v0, vm, v1) = (
                Self::velocity(&kin),
                Self::velocity(&kin_mid),
                Self::velocity(&kin_end),
            );
            let (k1l, k1o) = self.position_rate(self.lat, &v0);
            let (k2l, k2o) = self.position_rate(self.lat + 0.5 * h * k1l, &vm);
            let (k3l, k3o) = self.position_rate(self.lat + 0.5 * h * k2l, &vm);
            let (k4l, k4o) = self.position_rate(self.lat + h * k3l, &v1);
            let lat_mid = self.lat + 0.5 * h * k2l; // the RK4 stage estimate at mid-step
            let lat_end = self.lat + h / 6.0 * (k1l + 2.0 * k2l + 2.0 * k3l + k4l);
            let lon_end = self.lon + h / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
            let (w_m, f_m) = self.body_inputs(lat_mid, &kin_mid);
            let (w_b, f_b) = self.body_inputs(lat_end, &kin_end);
            dth += (w_a + w_m * 4.0 + w_b) * (h / 6.0);
            dv += (f_a + f_m * 4.0 + f_b) * (h / 6.0);
            self.lat = lat_end;
            self.lon = lon_end;
            kin = kin_end;
            (w_a, f_a) = (w_b, f_b);
        }
        self.k += 1;
        let time_ns = t0_ns + self.interval_ns;
        let truth = self.state_at(time_ns, &kin);
        Some(GeneratedSample {
            imu: IncrementSample::new(
                time_ns,
                self.interval_ns,
                dth,
                dv,
                SensorTemperature::Unknown,
            ),
            truth,
        })
    }
}
