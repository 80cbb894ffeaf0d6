//! Strapdown mechanization in the local-level frame (docs/navigation.md §4.3, §4.4).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use sins_model::frames::Rfu;
use sins_model::rotation::{quat_from_rotation_vector, skew};
use sins_model::{BodySample, Mechanization, NavFlags, NavStep, math};

use crate::config::{Algorithm, Config, VerticalChannel};
use crate::error::Result;
use crate::state::{NavState, wrap_longitude};

/// The strapdown navigator of this crate.
///
/// Strapdown mechanization in the local-level frame (docs/navigation.md §4.3, §4.4).
///
/// **Two-sample update** of length `T = 2Δt` from compensated increments `Δθ_1, Δθ_2, Δv_1, Δv_2`
/// (Savage; PSINS `insupdate` with two subsamples):
///
/// 1. coning: `φ = Δθ + ⅔ Δθ_1 × Δθ_2`, `Δθ = Δθ_1 + Δθ_2`;
/// 2. rotation and sculling: `Δv_b = Δv + ½ Δθ × Δv + ⅔ (Δθ_1 × Δv_2 + Δv_1 × Δθ_2)`;
/// 3. Earth quantities at mid-interval, from the extrapolated `v_{k−½} = v_{k−1} + ½(v_{k−1} −
///    v_{k−2})` and latitude and height likewise;
/// 4. `Δv_sf^n = [I − T/2 [ω_in^n ×]] C_b^n(q_{k−1}) Δv_b`;
/// 5. `v_k = v_{k−1} + Δv_sf^n + T [g^n − (2ω_ie^n + ω_en^n) × v^n]_{k−½}`;
/// 6. trapezoidal position with `v̄ = (v_{k−1} + v_k)/2`: `L_k = L_{k−1} + T v̄_N/(R_M + h)`,
///    `λ_k = λ_{k−1} + T v̄_E/((R_N + h) cos L_{k−½})`, `h_k = h_{k−1} + T v̄_U`;
/// 7. `q_k = q(−ω_in^n T) ⊗ q_{k−1} ⊗ q(φ)`, normalised.
///
/// **One-sample update** (every sample is an update, `T = Δt`), with the previous sample for the
/// corrections (Savage's "one plus previous"): `φ = Δθ + 1/12 Δθ_{k−1} × Δθ`,
/// `Δv_b = Δv + ½ Δθ × Δv + 1/12 (Δθ_{k−1} × Δv + Δv_{k−1} × Δθ)`, then steps 3–7. For classical
/// coning its drift equals the two-sample algorithm's at the same sample rate,
/// `Ω α² (Ω Δt)⁴ / 60`.
///
/// Everything runs in ENU with RFU body axes; [`crate::Navigator`] converts the NED/FRD
/// convention at its edges with the exact permutation of `sins_model::convention`.
///
/// ## Bad samples and gaps: the policy
///
/// [`Strapdown`] never stops on a sample. With `dt` the time since the previous accepted sample:
///
/// | condition | what happens | flag |
/// |---|---|---|
/// | `dt ≤ 0` (time stamp repeated or going back) | sample rejected, nothing changes | `TIME_NOT_INCREASING` |
/// | `dt` > `max_bridge_ns` + nominal | time base restarted at the sample, state **not** propagated | `GAP_TOO_LONG` |
/// | interval field ≤ 0 or longer than `dt` (beyond tolerance) | the sample is taken to cover `dt` (or one nominal interval when `dt` is a gap) | `BAD_INTERVAL` |
/// | `dt` − interval > tolerance × nominal (dropped samples) | the gap is integrated with the last good rates held, then the sample | `GAP_BRIDGED` |
/// | an increment non-finite, or beyond [`crate::SampleLimits`] | the sample is replaced by the last good rates held over its interval | `SAMPLE_REPLACED` + `NON_FINITE_SAMPLE` / `ABSURD_SAMPLE` |
///
/// "Held rates": the specific force of the last good sample in the body, and its angular rate
/// relative to the navigation frame (`ω_ib^b − C_n^b ω_in^n`, with `C_n^b ω_in^n` of the current
/// state added back for each bridged piece), so that a gap in a turn does not also freeze the
/// Earth rate's direction in the body. On the docs/experiment.md §6.4 route at 100 Hz a dropped sample adds
/// millimetres after an hour; 100 dropped samples (1 s) in a 3 °/s turn add
/// a few metres ([`sins_model::NavStep::bridged_ns`] says how much time was bridged).
/// | the updated state non-finite or beyond [`crate::MAX_LATITUDE_RAD`] | the update is refused (state kept, its time moved on) | `STATE_INVALID` |
///
/// Before the first good sample the held rates are those of rest (Earth rate and gravity in the
/// body axes of the current attitude). The step reports the bridged time
/// ([`sins_model::NavStep::bridged_ns`]); a rejected sample never changes what the next one is
/// judged against, so one bad sample cannot wedge the navigator.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Strapdown {
    config: Config,
    state: NavState,
    /// Velocity, latitude and height of the update before the last, for the extrapolation.
    previous: (Vector3<f64>, f64, f64),
    /// Two-sample: the first sample of the pair being built. One-sample: the previous sample.
    held: Option<(Vector3<f64>, Vector3<f64>)>,
    /// Time of the last accepted sample.
    last_time_ns: i64,
    /// The last good angular rate \[rad/s\] and specific force \[m/s²\], body axes, and the
    /// interval they were measured over \[ns\], for bridging.
    held_rates: Option<(Vector3<f64>, Vector3<f64>, i64)>,
    external_height_m: Option<f64>,
}

impl Strapdown {
    /// A navigator starting at `initial`.
    pub fn new(config: Config, initial: NavState) -> Result<Self> {
        config.validate()?;
        initial.validate()?;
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
            held_rates: None,
            external_height_m: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// One-sample algorithm: the sample before the start, for the first update's corrections
    /// (for example the first row of a log, whose own increment precedes the initial time).
    pub fn seed_previous(&mut self, sample: &BodySample<Rfu>) {
        let s = sample.sample();
        if self.config.algorithm == Algorithm::OneSample && s.is_finite() {
            self.held = Some((s.gyro, s.accel));
        }
    }

    /// The external height for [`VerticalChannel::Damped`] \[m\].
    pub fn set_external_height(&mut self, height_m: f64) {
        if height_m.is_finite() {
            self.external_height_m = Some(height_m);
        }
    }

    /// Replaces the state (a fine alignment's or a filter's correction); the extrapolation
    /// history restarts. A state whose time is not the navigator's leaves the half-built pair of
    /// the two-sample algorithm behind.
    pub fn reset_state(&mut self, state: NavState) {
        if state.time_ns != self.state.time_ns || self.config.algorithm == Algorithm::OneSample {
            self.last_time_ns = state.time_ns;
        }
        if state.time_ns != self.state.time_ns && self.config.algorithm == Algorithm::TwoSample {
            self.held = None;
        }
        self.state = state;
        self.previous = (state.vel_enu_mps, state.lat_rad, state.height_m);
    }

    /// Corrects the state in place without touching the pair being built or the time base (the
    /// closed-loop feedback of a filter between samples). `f` receives the state and may change
    /// anything but the time; the extrapolation history moves by the same velocity, latitude
    /// and height corrections, so the next update's mid-interval extrapolation is undisturbed.
    /// Returns false, changing nothing, when the corrected state would be invalid.
    pub fn correct_state(&mut self, f: impl FnOnce(&mut NavState)) -> bool {
        let time = self.state.time_ns;
        let mut s = self.state;
        f(&mut s);
        s.time_ns = time;
        if !s.is_valid() {
            return false;
        }
        let (pv, pl, ph) = self.previous;
        self.previous = (
            pv + (s.vel_enu_mps - self.state.vel_enu_mps),
            pl + (s.lat_rad - self.state.lat_rad),
            ph + (s.height_m - self.state.height_m),
        );
        self.state = s;
        true
    }

    /// True when a two-sample pair is half built (the state lags the last sample by one).
    pub fn pair_pending(&self) -> bool {
        self.config.algorithm == Algorithm::TwoSample && self.held.is_some()
    }

    /// The time of the last accepted sample \[ns\] (the state's time, or one sample later while a
    /// two-sample pair is half built).
    pub fn last_sample_time_ns(&self) -> i64 {
        self.last_time_ns
    }

    /// The rates of rest in body axes: Earth rate and the specific force of gravity.
    fn rest_rates(&self) -> (Vector3<f64>, Vector3<f64>) {
        let s = &self.state;
        let earth = &self.config.earth;
        let c_n_b = s.q_b_n.inverse();
        let w = c_n_b * earth.earth_rate_enu(s.lat_rad);
        let f = c_n_b * Vector3::new(0.0, 0.0, earth.gravity_magnitude(s.lat_rad, s.height_m));
        (w, f)
    }

    /// True when the increments over `interval_ns` are finite and within the limits; sets flags.
    #[inline]
    fn plausible(
        &self,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
        interval_ns: i64,
        flags: &mut NavFlags,
    ) -> bool {
        // One sum tells finite from not (a NaN or an infinity anywhere makes it non-finite;
        // huge finite values that overflow it are told apart below).
        let sum = dtheta.x + dtheta.y + dtheta.z + dv.x + dv.y + dv.z;
        if !sum.is_finite() && !dtheta.iter().chain(dv.iter()).all(|v| v.is_finite()) {
            *flags |= NavFlags::NON_FINITE_SAMPLE | NavFlags::SAMPLE_REPLACED;
            return false;
        }
        let (a, b) = (dtheta.norm_squared(), dv.norm_squared());
        let dt = interval_ns as f64 * 1e-9;
        let limits = &self.config.limits;
        let (ra, rb) = (
            limits.max_rate_rad_s * dt,
            limits.max_specific_force_mps2 * dt,
        );
        // `!(x <= limit)` also catches a square that overflowed to infinity.
        if !(a <= ra * ra && b <= rb * rb) {
            *flags |= NavFlags::ABSURD_SAMPLE | NavFlags::SAMPLE_REPLACED;
            return false;
        }
        true
    }

    /// `C_n^b ω_in^n` at the current state: the navigation frame's rate seen in the body.
    fn navigation_rate_in_body(&self) -> Vector3<f64> {
        let s = &self.state;
        let eq = self
            .config
            .earth
            .quantities(s.lat_rad, s.height_m, &s.vel_enu_mps);
        s.q_b_n.inverse() * eq.w_in()
    }

    /// Integrates held rates from the last sample time to `end_ns`, in pieces of at most the
    /// nominal interval. The angular rate is held relative to the navigation frame (the last
    /// good `ω_ib^b − C_n^b ω_in^n`, plus `C_n^b ω_in^n` of the current state for each piece), so
    /// that the Earth and transport rates follow the attitude through a turn; the specific force
    /// is held in the body.
    fn bridge(&mut self, end_ns: i64, step: &mut NavStep) {
        let (w_held, f, held_ns) = self.held_rates.unwrap_or_else(|| {
            let (w, f) = self.rest_rates();
            (w, f, 0)
        });
        // The held rate is the mean over the last sample, i.e. at its middle, half a sample
        // before the state: the navigation rate seen in the body there (a vector fixed in `n`
        // turns in `b` at −ω_nb^b) is `w_in − ½ Δt_h ω_nb × w_in` back from the state's.
        let w_in = self.navigation_rate_in_body();
        let half_held = 0.5 * held_ns as f64 * 1e-9;
        let mut w_relative = w_held - w_in;
        w_relative = w_held - (w_in + w_relative.cross(&w_in) * half_held);
        let nominal = self.config.nominal_interval_ns;
        while self.last_time_ns < end_ns {
            let piece_end = end_ns.min(self.last_time_ns.saturating_add(nominal));
            let dt = (piece_end - self.last_time_ns) as f64 * 1e-9;
            step.bridged_ns += piece_end - self.last_time_ns;
            // The navigation rate at the middle of the piece.
            let w_in = self.navigation_rate_in_body();
            let w = w_relative + w_in - w_relative.cross(&w_in) * (0.5 * dt);
            self.integrate(w * dt, f * dt, piece_end, step);
        }
    }

    /// Feeds one increment ending at `end_ns` through the algorithm (the sample is known good).
    #[inline]
    fn integrate(&mut self, dth: Vector3<f64>, dv: Vector3<f64>, end_ns: i64, step: &mut NavStep) {
        match self.config.algorithm {
            Algorithm::TwoSample => match self.held.take() {
                None => {
                    self.held = Some((dth, dv));
                }
                Some((dth1, dv1)) => {
                    let dth_sum = dth1 + dth;
                    let dv_sum = dv1 + dv;
                    let phi = dth_sum + dth1.cross(&dth) * (2.0 / 3.0);
                    let dv_b = dv_sum
                        + dth_sum.cross(&dv_sum) * 0.5
                        + (dth1.cross(&dv) + dv1.cross(&dth)) * (2.0 / 3.0);
                    let t_s = (end_ns - self.state.time_ns) as f64 * 1e-9;
                    self.advance_checked(&phi, &dv_b, t_s, end_ns, step);
                }
            },
            Algorithm::OneSample => {
                let (dth0, dv0) = self.held.unwrap_or((Vector3::zeros(), Vector3::zeros()));
                let phi = dth + dth0.cross(&dth) * (1.0 / 12.0);
                let dv_b =
                    dv + dth.cross(&dv) * 0.5 + (dth0.cross(&dv) + dv0.cross(&dth)) * (1.0 / 12.0);
                let t_s = (end_ns - self.state.time_ns) as f64 * 1e-9;
                self.advance_checked(&phi, &dv_b, t_s, end_ns, step);
                self.held = Some((dth, dv));
            }
        }
        self.last_time_ns = end_ns;
    }

    /// [`Self::advance`], refused when the new state would be invalid.
    #[inline]
    fn advance_checked(
        &mut self,
        phi: &Vector3<f64>,
        dv_b: &Vector3<f64>,
        t_s: f64,
        end_ns: i64,
        step: &mut NavStep,
    ) {
        let before = (self.state, self.previous);
        self.advance(phi, dv_b, t_s, end_ns);
        if self.state.is_valid() {
            step.advanced = true;
        } else {
            (self.state, self.previous) = before;
            self.state.time_ns = end_ns;
            step.flags |= NavFlags::STATE_INVALID;
        }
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
                    let schuler2 = -2.0 * eq.g.z / math::sqrt(eq.r_m * eq.r_n);
                    let k2 = 1.0 / (time_constant_s * time_constant_s) + schuler2;
                    h_new -= k1 * err * t_s;
                    v_new.z -= k2 * err * t_s;
                }
            }
        }
        let v_bar = (s.vel_enu_mps + v_new) * 0.5;
        let lat_new = s.lat_rad + t_s * v_bar.y / (eq.r_m + h_mid);
        let lat_half = 0.5 * (s.lat_rad + lat_new);
        let lon_new =
            wrap_longitude(s.lon_rad + t_s * v_bar.x / ((eq.r_n + h_mid) * math::cos(lat_half)));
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
    type Body = Rfu;
    type State = NavState;

    #[inline]
    fn push(&mut self, sample: &BodySample<Rfu>) -> NavStep {
        let s = sample.sample();
        let mut step = NavStep::default();
        let dt_ns = match s.time_ns.checked_sub(self.last_time_ns) {
            Some(dt) if dt > 0 => dt,
            Some(_) => {
                step.flags |= NavFlags::TIME_NOT_INCREASING;
                return step;
            }
            // Overflow: only a time stamp far beyond the previous one does that.
            None if s.time_ns > self.last_time_ns => i64::MAX,
            None => {
                step.flags |= NavFlags::TIME_NOT_INCREASING;
                return step;
            }
        };
        let nominal = self.config.nominal_interval_ns;
        if dt_ns > self.config.gaps.max_bridge_ns.saturating_add(nominal) {
            // Not bridged: restart the time base here (the state is not propagated).
            step.flags |= NavFlags::GAP_TOO_LONG;
            self.state.time_ns = s.time_ns;
            self.last_time_ns = s.time_ns;
            self.previous = (
                self.state.vel_enu_mps,
                self.state.lat_rad,
                self.state.height_m,
            );
            if self.config.algorithm == Algorithm::TwoSample {
                self.held = None;
            }
            return step;
        }
        let tolerance_ns = (self.config.interval_tolerance * nominal as f64) as i64;
        let covered_ns = if s.interval_ns > 0 && s.interval_ns <= dt_ns.saturating_add(tolerance_ns)
        {
            s.interval_ns.min(dt_ns)
        } else {
            step.flags |= NavFlags::BAD_INTERVAL;
            if dt_ns <= nominal.saturating_add(tolerance_ns) {
                dt_ns
            } else {
                nominal
            }
        };
        let gap_ns = dt_ns - covered_ns;
        // Within the tolerance the sample simply covers the whole dt (time-stamp jitter).
        let sample_ns = if gap_ns > tolerance_ns {
            step.flags |= NavFlags::GAP_BRIDGED;
            self.bridge(s.time_ns - covered_ns, &mut step);
            covered_ns
        } else {
            dt_ns
        };
        if self.plausible(&s.gyro, &s.accel, sample_ns, &mut step.flags) {
            let dt = sample_ns as f64 * 1e-9;
            self.held_rates = Some((s.gyro / dt, s.accel / dt, sample_ns));
            self.integrate(s.gyro, s.accel, s.time_ns, &mut step);
        } else {
            // The unusable sample's own interval, bridged like a gap.
            self.bridge(s.time_ns, &mut step);
        }
        step
    }

    #[inline]
    fn state(&self) -> &NavState {
        &self.state
    }
}
