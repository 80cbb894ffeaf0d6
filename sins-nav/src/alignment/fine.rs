//! Kalman fine alignment on zero velocity (docs/navigation.md §4.8 at rest).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use sins_model::frames::Rfu;
use sins_model::rotation::{dcm_from_quat, quat_from_rotation_vector, skew};
use sins_model::units::ns_to_s;
use sins_model::{BodySample, IncrementSample, Mechanization, NavFlags};

use super::motion::{MotionLimits, MotionMonitor};
use super::{Alignment, AlignmentMethod, Position, check_sample};
use crate::config::{Algorithm, Config, VerticalChannel};
use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::mechanization::Strapdown;
use crate::state::NavState;

/// Settings of the fine alignment filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FineAlignmentConfig {
    /// Gyro angle random walk \[rad/√s\].
    pub gyro_arw: f64,
    /// Accelerometer velocity random walk \[(m/s²)/√Hz\].
    pub accel_vrw: f64,
    /// Initial attitude standard deviation: tilt \[rad\].
    pub initial_tilt_sigma_rad: f64,
    /// Initial heading standard deviation \[rad\].
    pub initial_heading_sigma_rad: f64,
    /// Initial gyro bias standard deviation \[rad/s\].
    pub gyro_bias_sigma: f64,
    /// Initial accelerometer bias standard deviation \[m/s²\].
    pub accel_bias_sigma: f64,
    /// Zero-velocity measurement noise (base sway included) \[m/s\].
    pub velocity_noise_mps: f64,
    /// Time between filter updates \[s\].
    pub update_interval_s: f64,
    /// The motion the window may show.
    pub motion_limits: MotionLimits,
}

impl Default for FineAlignmentConfig {
    /// Navigation grade: ARW 0.002 °/√h, VRW 5 µg/√Hz, 1° tilt and 10° heading uncertainty,
    /// 0.01 °/h and 100 µg bias uncertainty, 1 cm/s zero-velocity noise, 10 Hz updates, default
    /// motion limits.
    fn default() -> Self {
        use sins_model::units::{DEG, DEG_PER_H, DEG_PER_SQRT_H, MICRO_G};
        Self {
            gyro_arw: 0.002 * DEG_PER_SQRT_H,
            accel_vrw: 5.0 * MICRO_G,
            initial_tilt_sigma_rad: 1.0 * DEG,
            initial_heading_sigma_rad: 10.0 * DEG,
            gyro_bias_sigma: 0.01 * DEG_PER_H,
            accel_bias_sigma: 100.0 * MICRO_G,
            velocity_noise_mps: 0.01,
            update_interval_s: 0.1,
            motion_limits: MotionLimits::default(),
        }
    }
}

impl FineAlignmentConfig {
    fn validate(&self) -> Result<()> {
        for (what, value) in [
            ("gyro ARW", self.gyro_arw),
            ("accelerometer VRW", self.accel_vrw),
            ("initial tilt sigma", self.initial_tilt_sigma_rad),
            ("initial heading sigma", self.initial_heading_sigma_rad),
            ("gyro bias sigma", self.gyro_bias_sigma),
            ("accelerometer bias sigma", self.accel_bias_sigma),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        for (what, value) in [
            ("zero-velocity noise", self.velocity_noise_mps),
            ("update interval", self.update_interval_s),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite and > 0",
                });
            }
        }
        Ok(())
    }
}

type M12 = SMatrix<f64, 12, 12>;
type V12 = SVector<f64, 12>;

/// Streaming Kalman fine alignment on zero velocity, started from a coarse alignment, at a known
/// position (RFU body axes, compensated samples at a fixed rate).
///
/// States: `φ` (ENU), `δv` (ENU), gyro bias `ε` and accelerometer bias `∇` (body). At rest:
/// `φ̇ = −ω_ie × φ − C ε`, `δv̇ = f^n × φ − 2ω_ie × δv + C ∇`. The navigator runs with the
/// position held; every `update_interval_s` the computed velocity is the measurement of `δv`,
/// and the estimate is fed back (attitude, velocity, biases), closed loop. Nothing is stored per
/// sample.
#[derive(Clone, Debug, PartialEq)]
pub struct FineAligner {
    config: FineAlignmentConfig,
    position: Position,
    nav: Strapdown,
    p: M12,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    gravity: f64,
    w_ie: Vector3<f64>,
    per_update: usize,
    interval_ns: i64,
    count: usize,
    motion: MotionMonitor,
}

impl FineAligner {
    /// A fine alignment from `start` (whose time is the end of the coarse window, or the start
    /// of these data), for samples every `interval_ns`.
    pub fn new(
        start: &Alignment,
        position: &Position,
        earth: &Earth,
        interval_ns: i64,
        config: &FineAlignmentConfig,
    ) -> Result<Self> {
        config.validate()?;
        position.validate()?;
        if interval_ns <= 0 {
            return Err(Error::BadInterval {
                interval_ns,
                nominal_ns: interval_ns,
            });
        }
        let initial = start.initial_state(position)?;
        let nav_config = Config {
            earth: *earth,
            algorithm: Algorithm::OneSample,
            vertical: VerticalChannel::Hold {
                height_m: position.height_m,
            },
            nominal_interval_ns: interval_ns,
            interval_tolerance: 0.5,
            midpoint_extrapolation: false,
            ..Config::at_rate(1e9 / interval_ns as f64)
        };
        let nav = Strapdown::new(nav_config, initial)?;
        let mut p = M12::zeros();
        let tilt2 = config.initial_tilt_sigma_rad * config.initial_tilt_sigma_rad;
        let heading2 = config.initial_heading_sigma_rad * config.initial_heading_sigma_rad;
        for (i, v) in [tilt2, tilt2, heading2].into_iter().enumerate() {
            p[(i, i)] = v;
        }
        for i in 0..3 {
            p[(3 + i, 3 + i)] = 0.01 * 0.01;
            p[(6 + i, 6 + i)] = config.gyro_bias_sigma * config.gyro_bias_sigma;
            p[(9 + i, 9 + i)] = config.accel_bias_sigma * config.accel_bias_sigma;
        }
        let per_update =
            (sins_model::math::round(config.update_interval_s * 1e9 / interval_ns as f64) as usize)
                .max(1);
        Ok(Self {
            config: *config,
            position: *position,
            nav,
            p,
            gyro_bias: Vector3::zeros(),
            accel_bias: Vector3::zeros(),
            gravity: earth.gravity_magnitude(position.lat_rad, position.height_m),
            w_ie: earth.earth_rate_enu(position.lat_rad),
            per_update,
            interval_ns,
            count: 0,
            motion: MotionMonitor::default(),
        })
    }

    /// Samples used so far.
    pub fn samples(&self) -> usize {
        self.count
    }

    /// Adds one sample; a non-finite sample or a time that does not increase is refused (the
    /// aligner is unchanged).
    pub fn push(&mut self, sample: &BodySample<Rfu>) -> Result<()> {
        let s = sample.sample();
        check_sample(s, Some(self.nav.last_sample_time_ns()))?;
        let dt = ns_to_s(s.time_ns.saturating_sub(self.nav.state().time_ns));
        let corrected = s.with_values(s.gyro - self.gyro_bias * dt, s.accel - self.accel_bias * dt);
        let step = self.nav.push(&BodySample::new(corrected));
        if step
            .flags
            .intersects(NavFlags::STATE_INVALID | NavFlags::GAP_TOO_LONG)
        {
            return Err(Error::Unobservable {
                reason: "the fine alignment's navigator could not follow the data",
            });
        }
        self.motion.push(&s.gyro, &s.accel, s.interval_ns);
        self.count += 1;
        // Position known: hold it.
        let lat = self.position.lat_rad;
        let lon = self.position.lon_rad;
        if !self.count.is_multiple_of(self.per_update) {
            self.nav.correct_state(|st| {
                st.lat_rad = lat;
                st.lon_rad = lon;
            });
            return Ok(());
        }
        let mut st = *self.nav.state();
        st.lat_rad = lat;
        st.lon_rad = lon;
        let t_u = self.per_update as f64 * ns_to_s(self.interval_ns);
        let c = dcm_from_quat(&st.q_b_n);
        let mut f = M12::zeros();
        f.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(-skew(&self.w_ie)));
        f.fixed_view_mut::<3, 3>(0, 6).copy_from(&(-c));
        f.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&skew(&Vector3::new(0.0, 0.0, self.gravity)));
        f.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-skew(&(self.w_ie * 2.0))));
        f.fixed_view_mut::<3, 3>(3, 9).copy_from(&c);
        let fd = f * t_u;
        let phi = M12::identity() + fd + fd * fd * 0.5;
        let mut q = M12::zeros();
        for i in 0..3 {
            q[(i, i)] = self.config.gyro_arw * self.config.gyro_arw * t_u;
            q[(3 + i, 3 + i)] = self.config.accel_vrw * self.config.accel_vrw * t_u;
        }
        let p = phi * self.p * phi.transpose() + q;
        // Zero-velocity measurement: z = v̂ = δv (H = [0 I 0 0]).
        let r = self.config.velocity_noise_mps * self.config.velocity_noise_mps;
        let z = st.vel_enu_mps;
        let s_mat = p.fixed_view::<3, 3>(3, 3).into_owned() + Matrix3::identity() * r;
        let s_inv = s_mat.try_inverse().ok_or(Error::Unobservable {
            reason: "singular innovation covariance",
        })?;
        let gain: SMatrix<f64, 12, 3> = p.fixed_view::<12, 3>(0, 3).into_owned() * s_inv;
        let x: V12 = gain * z;
        let mut ikh = M12::identity();
        ikh.fixed_view_mut::<12, 3>(0, 3).copy_from(
            &(-gain + SMatrix::<f64, 12, 3>::from_fn(|i, j| if i == 3 + j { 1.0 } else { 0.0 })),
        );
        let rr = Matrix3::identity() * r;
        self.p = ikh * p * ikh.transpose() + gain * rr * gain.transpose();
        // Feedback: C_b^n = (I + [φ×]) C_b^{n̂}, v = v̂ − δv, biases accumulated.
        let phi_hat = Vector3::new(x[0], x[1], x[2]);
        let q_new = quat_from_rotation_vector(&phi_hat) * st.q_b_n;
        let v_new = st.vel_enu_mps - Vector3::new(x[3], x[4], x[5]);
        self.gyro_bias += Vector3::new(x[6], x[7], x[8]);
        self.accel_bias += Vector3::new(x[9], x[10], x[11]);
        self.nav.correct_state(|st| {
            st.lat_rad = lat;
            st.lon_rad = lon;
            st.q_b_n = q_new;
            st.vel_enu_mps = v_new;
        });
        Ok(())
    }

    /// The alignment now.
    pub fn finish(&self) -> Result<Alignment> {
        if self.count < 20 {
            return Err(Error::TooFewSamples {
                what: "fine alignment",
                needed: 20,
                found: self.count,
            });
        }
        let motion = self.motion.statistics();
        self.config.motion_limits.check(&motion)?;
        let cov = self.p.fixed_view::<3, 3>(0, 0).into_owned();
        let state: &NavState = self.nav.state();
        let mut a = Alignment::new(
            AlignmentMethod::Fine,
            state.time_ns,
            state.q_b_n,
            &cov,
            motion,
        );
        a.gyro_bias_rad_s = self.gyro_bias.into();
        a.accel_bias_mps2 = self.accel_bias.into();
        Ok(a)
    }
}

/// Kalman fine alignment on zero velocity (see [`FineAligner`]), started from `start` (a coarse
/// alignment), over `samples` at a known position.
pub fn fine_alignment(
    samples: &[IncrementSample],
    start: &Alignment,
    lat_rad: f64,
    lon_rad: f64,
    height_m: f64,
    earth: &Earth,
    config: &FineAlignmentConfig,
) -> Result<Alignment> {
    if samples.len() < 20 {
        return Err(Error::TooFewSamples {
            what: "fine alignment",
            needed: 20,
            found: samples.len(),
        });
    }
    let dt_ns = samples[1].time_ns.saturating_sub(samples[0].time_ns);
    if dt_ns <= 0 {
        return Err(Error::NonIncreasingTime {
            previous_ns: samples[0].time_ns,
            time_ns: samples[1].time_ns,
        });
    }
    let position = Position::new(lat_rad, lon_rad, height_m)?;
    // The filter starts at the beginning of these samples with the coarse attitude.
    let mut from = *start;
    from.time_ns = samples[0]
        .time_ns
        .checked_sub(samples[0].interval_ns)
        .ok_or(Error::BadInterval {
            interval_ns: samples[0].interval_ns,
            nominal_ns: dt_ns,
        })?;
    let mut aligner = FineAligner::new(&from, &position, earth, dt_ns, config)?;
    for s in samples {
        aligner.push(&BodySample::new(*s))?;
    }
    aligner.finish()
}
