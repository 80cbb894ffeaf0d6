//! Strapdown mechanization in the local-level frame (SPEC §4.3, §4.4).
//!
//! **Two-sample update** of length `T = 2Δt` from compensated increments `Δθ_1, Δθ_2, Δv_1, Δv_2`
//! (Savage; PSINS `insupdate` with two subsamples):
//!
//! 1. coning: `φ = Δθ + ⅔ Δθ_1 × Δθ_2`, `Δθ = Δθ_1 + Δθ_2`;
//! 2. rotation and sculling: `Δv_b = Δv + ½ Δθ × Δv + ⅔ (Δθ_1 × Δv_2 + Δv_1 × Δθ_2)`;
//! 3. Earth quantities at mid-interval, from the extrapolated `v_{k−½} = v_{k−1} + ½(v_{k−1} −
//!    v_{k−2})` and latitude and height likewise;
//! 4. `Δv_sf^n = [I − T/2 [ω_in^n ×]] C_b^n(q_{k−1}) Δv_b`;
//! 5. `v_k = v_{k−1} + Δv_sf^n + T [g^n − (2ω_ie^n + ω_en^n) × v^n]_{k−½}`;
//! 6. trapezoidal position with `v̄ = (v_{k−1} + v_k)/2`: `L_k = L_{k−1} + T v̄_N/(R_M + h)`,
//!    `λ_k = λ_{k−1} + T v̄_E/((R_N + h) cos L_{k−½})`, `h_k = h_{k−1} + T v̄_U`;
//! 7. `q_k = q(−ω_in^n T) ⊗ q_{k−1} ⊗ q(φ)`, normalised.
//!
//! **One-sample update** (every sample is an update, `T = Δt`), with the previous sample for the
//! corrections (Savage's "one plus previous"): `φ = Δθ + 1/12 Δθ_{k−1} × Δθ`,
//! `Δv_b = Δv + ½ Δθ × Δv + 1/12 (Δθ_{k−1} × Δv + Δv_{k−1} × Δθ)`, then steps 3–7. For classical
//! coning its drift equals the two-sample algorithm's at the same sample rate,
//! `Ω α² (Ω Δt)⁴ / 60`.
//!
//! Everything runs in ENU with RFU body axes; [`crate::Navigator`] converts the NED/FRD
//! convention at its edges with the exact permutation of `sins_model::convention`.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use sins_model::IncrementSample;
use sins_model::rotation::{quat_from_rotation_vector, skew};

use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::state::NavState;

/// The update algorithm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Algorithm {
    /// Two samples per update, coning and sculling from the pair (SPEC §4.4). The default.
    #[default]
    TwoSample,
    /// One sample per update, coning and sculling from the previous sample.
    OneSample,
}

/// The vertical channel (SPEC §4.5).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum VerticalChannel {
    /// Free inertial height (diverges with a time constant of about 570 s).
    #[default]
    Free,
    /// Height held at a reference and vertical velocity zeroed after every update.
    Hold {
        /// The reference height \[m\].
        height_m: f64,
    },
    /// Second-order damping towards an external height (baro, reference) given with
    /// [`Strapdown::set_external_height`]: critically damped with time constant `time_constant_s`,
    /// the Schuler-like instability `2g/R` cancelled.
    Damped {
        /// The loop's time constant \[s\].
        time_constant_s: f64,
    },
}

/// Mechanization settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The Earth model (the generator must use the same).
    pub earth: Earth,
    /// Two-sample or one-sample updates.
    pub algorithm: Algorithm,
    /// The vertical channel.
    pub vertical: VerticalChannel,
    /// The nominal sample interval \[ns\].
    pub nominal_interval_ns: i64,
    /// The largest accepted relative departure of a sample interval from the nominal one.
    pub interval_tolerance: f64,
    /// Extrapolate velocity, latitude and height to mid-interval for the Earth quantities (on
    /// by default); off uses the values at the start of the update.
    pub midpoint_extrapolation: bool,
}

impl Config {
    /// Defaults for an IMU at `rate_hz`: WGS-84, two-sample, free vertical, 10% interval
    /// tolerance, mid-interval extrapolation.
    pub fn at_rate(rate_hz: f64) -> Self {
        Self {
            earth: Earth::wgs84(),
            algorithm: Algorithm::TwoSample,
            vertical: VerticalChannel::Free,
            nominal_interval_ns: (1e9 / rate_hz).round() as i64,
            interval_tolerance: 0.1,
            midpoint_extrapolation: true,
        }
    }
}

/// A mechanization: increments in, navigation state out. A POS can swap implementations.
pub trait Mechanization {
    /// Feeds one compensated increment sample (ENU/RFU body axes). Returns whether the state
    /// advanced (a two-sample algorithm advances on every second sample). On `Err` nothing
    /// changed.
    fn push(&mut self, sample: &IncrementSample) -> Result<bool>;
    /// The latest state.
    fn state(&self) -> &NavState;
}

/// The strapdown navigator of this crate (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strapdown {
    config: Config,
    state: NavState,
    /// Velocity, latitude and height of the update before the last, for the extrapolation.
    previous: (Vector3<f64>, f64, f64),
    /// Two-sample: the first sample of the pair being built. One-sample: the previous sample.
    held: Option<(Vector3<f64>, Vector3<f64>)>,
    /// Time of the last accepted sample.
    last_time_ns: i64,
    external_height_m: Option<f64>,
}

impl Strapdown {
    /// A navigator starting at `initial`.
    pub fn new(config: Config, initial: NavState) -> Result<Self> {
        if config.nominal_interval_ns <= 0 {
            return Err(Error::InvalidParameter {
                what: "nominal interval",
                value: config.nominal_interval_ns as f64,
                reason: "must be positive",
            });
        }
        if !(config.interval_tolerance.is_finite() && config.interval_tolerance >= 0.0) {
            return Err(Error::InvalidParameter {
                what: "interval tolerance",
                value: config.interval_tolerance,
                reason: "must be >= 0",
            });
        }
        if let VerticalChannel::Damped { time_constant_s } = config.vertical
            && !(time_constant_s.is_finite() && time_constant_s > 0.0)
        {
            return Err(Error::InvalidParameter {
                what: "vertical time constant",
                value: time_constant_s,
                reason: "must be positive",
            });
        }
        let mut state = initial;
        if let VerticalChannel::Hold { height_m } = config.vertical {
            state.height_m = height_m;
            state.vel_enu_mps.z = 0.0;
        }
        Ok(Self {
            config,
            state,
            previous: (state.vel_enu_mps, state.lat_rad, state.height_m),
            held: None,
            last_time_ns: initial.time_ns,
            external_height_m: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// One-sample algorithm: the sample before the start, for the first update's corrections
    /// (for example the first row of a log, whose own increment precedes the initial time).
    pub fn seed_previous(&mut self, sample: &IncrementSample) {
        if self.config.algorithm == Algorithm::OneSample && sample.is_finite() {
            self.held = Some((sample.gyro, sample.accel));
        }
    }

    /// The external height for [`VerticalChannel::Damped`] \[m\].
    pub fn set_external_height(&mut self, height_m: f64) {
        if height_m.is_finite() {
            self.external_height_m = Some(height_m);
        }
    }

    /// Replaces the state (a fine alignment's correction); the extrapolation history restarts.
    pub fn reset_state(&mut self, state: NavState) {
        self.state = state;
        self.previous = (state.vel_enu_mps, state.lat_rad, state.height_m);
        self.last_time_ns = state.time_ns;
        if self.config.algorithm == Algorithm::TwoSample {
            self.held = None;
        }
    }

    /// Checks a sample against the last one; nothing changes on error.
    #[inline]
    fn check(&self, sample: &IncrementSample) -> Result<i64> {
        let dt_ns = sample.time_ns - self.last_time_ns;
        if sample.time_ns <= self.last_time_ns {
            return Err(Error::NonIncreasingTime {
                previous_ns: self.last_time_ns,
                time_ns: sample.time_ns,
            });
        }
        let nominal = self.config.nominal_interval_ns;
        if ((dt_ns - nominal) as f64).abs() > self.config.interval_tolerance * nominal as f64 {
            return Err(Error::BadInterval {
                interval_ns: dt_ns,
                nominal_ns: nominal,
            });
        }
        let sum = sample.gyro.sum() + sample.accel.sum();
        if !sum.is_finite() {
            return Err(Error::NonFiniteIncrement {
                time_ns: sample.time_ns,
            });
        }
        Ok(dt_ns)
    }

    /// Steps 3–7 of the update with the body-frame rotation vector `phi` and velocity increment
    /// `dv_b` over `t_s` seconds, ending at `time_ns`.
    #[inline]
    fn advance(&mut self, phi: &Vector3<f64>, dv_b: &Vector3<f64>, t_s: f64, time_ns: i64) {
        let earth = &self.config.earth;
        let s = &self.state;
        let (v_mid, lat_mid, h_mid) = if self.config.midpoint_extrapolation {
            let (pv, pl, ph) = self.previous;
            (
                s.vel_enu_mps * 1.5 - pv * 0.5,
                1.5 * s.lat_rad - 0.5 * pl,
                1.5 * s.height_m - 0.5 * ph,
            )
        } else {
            (s.vel_enu_mps, s.lat_rad, s.height_m)
        };
        let eq = earth.quantities(lat_mid, h_mid, &v_mid);
        let w_in = eq.w_in();
        let c_b_n = s.q_b_n.to_rotation_matrix().into_inner();
        let dv_sf = (Matrix3::identity() - skew(&w_in) * (0.5 * t_s)) * (c_b_n * dv_b);
        let dv_cor = (eq.g - (eq.w_ie * 2.0 + eq.w_en).cross(&v_mid)) * t_s;
        let mut v_new = s.vel_enu_mps + dv_sf + dv_cor;
        let mut h_new = s.height_m + 0.5 * (s.vel_enu_mps.z + v_new.z) * t_s;
        match self.config.vertical {
            VerticalChannel::Free => {}
            VerticalChannel::Hold { height_m } => {
                v_new.z = 0.0;
                h_new = height_m;
            }
            VerticalChannel::Damped { time_constant_s } => {
                if let Some(h_ext) = self.external_height_m {
                    let err = h_new - h_ext;
                    let k1 = 2.0 / time_constant_s;
                    let schuler2 = -2.0 * eq.g.z / (eq.r_m * eq.r_n).sqrt();
                    let k2 = 1.0 / (time_constant_s * time_constant_s) + schuler2;
                    h_new -= k1 * err * t_s;
                    v_new.z -= k2 * err * t_s;
                }
            }
        }
        let v_bar = (s.vel_enu_mps + v_new) * 0.5;
        let lat_new = s.lat_rad + t_s * v_bar.y / (eq.r_m + h_mid);
        let lat_half = 0.5 * (s.lat_rad + lat_new);
        let lon_new = s.lon_rad + t_s * v_bar.x / ((eq.r_n + h_mid) * lat_half.cos());
        let q_new =
            quat_from_rotation_vector(&(-w_in * t_s)) * s.q_b_n * quat_from_rotation_vector(phi);
        self.previous = (s.vel_enu_mps, s.lat_rad, s.height_m);
        self.state = NavState {
            time_ns,
            lat_rad: lat_new,
            lon_rad: lon_new,
            height_m: h_new,
            vel_enu_mps: v_new,
            q_b_n: UnitQuaternion::new_normalize(q_new.into_inner()),
        };
    }
}

impl Mechanization for Strapdown {
    #[inline]
    fn push(&mut self, sample: &IncrementSample) -> Result<bool> {
        let dt_ns = self.check(sample)?;
        let (dth, dv) = (sample.gyro, sample.accel);
        match self.config.algorithm {
            Algorithm::TwoSample => match self.held.take() {
                None => {
                    self.held = Some((dth, dv));
                    self.last_time_ns = sample.time_ns;
                    Ok(false)
                }
                Some((dth1, dv1)) => {
                    let dth_sum = dth1 + dth;
                    let dv_sum = dv1 + dv;
                    let phi = dth_sum + dth1.cross(&dth) * (2.0 / 3.0);
                    let dv_b = dv_sum
                        + dth_sum.cross(&dv_sum) * 0.5
                        + (dth1.cross(&dv) + dv1.cross(&dth)) * (2.0 / 3.0);
                    let t_s = (sample.time_ns - self.state.time_ns) as f64 * 1e-9;
                    self.advance(&phi, &dv_b, t_s, sample.time_ns);
                    self.last_time_ns = sample.time_ns;
                    Ok(true)
                }
            },
            Algorithm::OneSample => {
                let (dth0, dv0) = self.held.unwrap_or((Vector3::zeros(), Vector3::zeros()));
                let phi = dth + dth0.cross(&dth) * (1.0 / 12.0);
                let dv_b =
                    dv + dth.cross(&dv) * 0.5 + (dth0.cross(&dv) + dv0.cross(&dth)) * (1.0 / 12.0);
                self.advance(&phi, &dv_b, dt_ns as f64 * 1e-9, sample.time_ns);
                self.held = Some((dth, dv));
                self.last_time_ns = sample.time_ns;
                Ok(true)
            }
        }
    }

    #[inline]
    fn state(&self) -> &NavState {
        &self.state
    }
}
