//! The GNSS/INS simulation harness of the filter tests: the trajectory generator's vehicle
//! route, a tactical IMU with random scale factors, Gauss-Markov biases and white noise, GNSS
//! fixes with noise and outages, and the filter and smoother run against the truth.
#![allow(dead_code)]

pub mod faults;

use nalgebra::{SMatrix, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sins_model::frames::Rfu;
use sins_model::units::{DEG, DEG_PER_H, DEG_PER_SQRT_H, MICRO_G, PPM};
use sins_model::{BodySample, IncrementSample, Mechanization};
use sins_nav::filter::{
    ErrorProcess, FilterConfig, GnssEpoch, GnssIns, GnssVelocity, ImuErrorModel,
    InitialUncertainty, NavSigmas, SensorErrors, navigation_error,
};
use sins_nav::{Config, Earth, GeneratedSample, MotionProfile, NavState, TrajectoryGenerator};

/// A generated route: the true states and the ideal increments.
pub struct Scenario {
    pub rate_hz: f64,
    pub start: NavState,
    pub samples: Vec<GeneratedSample>,
}

impl Scenario {
    /// The vehicle route: `static_s` parked, then driving (turns every 570 s) for `drive_s`.
    pub fn route(static_s: f64, drive_s: f64, rate_hz: f64) -> Self {
        let profile = MotionProfile::vehicle_route(static_s, drive_s);
        let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), rate_hz).unwrap();
        Self {
            rate_hz,
            start: generator.initial_state(),
            samples: generator.collect(),
        }
    }

    /// Any profile.
    pub fn from_profile(profile: &MotionProfile, rate_hz: f64) -> Self {
        let mut generator = TrajectoryGenerator::new(profile, Earth::wgs84(), rate_hz).unwrap();
        Self {
            rate_hz,
            start: generator.initial_state(),
            samples: generator.collect(),
        }
    }

    pub fn interval_ns(&self) -> i64 {
        (1e9 / self.rate_hz).round() as i64
    }

    /// The true state at `time_ns` (a sample time).
    pub fn truth_at(&self, time_ns: i64) -> &NavState {
        let k = (time_ns / self.interval_ns()) as usize;
        if k == 0 {
            &self.start
        } else {
            &self.samples[k - 1].truth
        }
    }
}

/// The true sensor errors of a simulated IMU (RFU) and their noise.
#[derive(Clone, Copy, Debug)]
pub struct ImuTruth {
    /// Initial biases (Gauss-Markov processes start here).
    pub gyro_bias: Vector3<f64>,
    pub accel_bias: Vector3<f64>,
    pub gyro_scale: Vector3<f64>,
    pub accel_scale: Vector3<f64>,
    /// Gauss-Markov (sigma, tau) of the biases; tau = inf for constants.
    pub gyro_gm: (f64, f64),
    pub accel_gm: (f64, f64),
    pub arw: f64,
    pub vrw: f64,
}

/// The tactical IMU of the issue: biases 0.5 °/h and 200 µg as slow Gauss-Markov processes
/// (τ = 3600 s), scale factors 200 ppm, ARW 0.003 °/√h, VRW 0.03 m/s/√h.
pub const GYRO_BIAS_SIGMA: f64 = 0.5 * DEG_PER_H;
pub const ACCEL_BIAS_SIGMA: f64 = 200.0 * MICRO_G;
pub const SCALE_SIGMA: f64 = 200.0 * PPM;
pub const TAU_S: f64 = 3600.0;
pub const ARW: f64 = 0.003 * DEG_PER_SQRT_H;
pub const VRW: f64 = 0.03 / 60.0;

/// The filter configuration that matches the simulated IMU exactly.
pub fn matched_config() -> FilterConfig {
    FilterConfig {
        imu: ImuErrorModel {
            gyro_arw: ARW,
            accel_vrw: VRW,
            gyro_bias: ErrorProcess::GaussMarkov {
                sigma: GYRO_BIAS_SIGMA,
                correlation_time_s: TAU_S,
            },
            accel_bias: ErrorProcess::GaussMarkov {
                sigma: ACCEL_BIAS_SIGMA,
                correlation_time_s: TAU_S,
            },
            gyro_scale: ErrorProcess::RandomConstant,
            accel_scale: ErrorProcess::RandomConstant,
        },
        initial: InitialUncertainty {
            position_enu_m: [1.0, 1.0, 2.0],
            velocity_enu_mps: [0.1; 3],
            attitude_rad: [0.1 * DEG, 0.1 * DEG, 1.0 * DEG],
            gyro_bias_rfu: [GYRO_BIAS_SIGMA; 3],
            accel_bias_rfu: [ACCEL_BIAS_SIGMA; 3],
            gyro_scale_rfu: [SCALE_SIGMA; 3],
            accel_scale_rfu: [SCALE_SIGMA; 3],
            lever_arm_rfu_m: [0.1; 3],
            time_offset_s: 0.1,
        },
        ..FilterConfig::default()
    }
}

pub struct Rng(ChaCha8Rng);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.0)
    }
    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        rand_distr::StandardUniform.sample(&mut self.0)
    }
    pub fn normal3(&mut self) -> Vector3<f64> {
        Vector3::new(self.normal(), self.normal(), self.normal())
    }
}

impl ImuTruth {
    /// Errors drawn from the matched model.
    pub fn draw(rng: &mut Rng) -> Self {
        Self {
            gyro_bias: rng.normal3() * GYRO_BIAS_SIGMA,
            accel_bias: rng.normal3() * ACCEL_BIAS_SIGMA,
            gyro_scale: rng.normal3() * SCALE_SIGMA,
            accel_scale: rng.normal3() * SCALE_SIGMA,
            gyro_gm: (GYRO_BIAS_SIGMA, TAU_S),
            accel_gm: (ACCEL_BIAS_SIGMA, TAU_S),
            arw: ARW,
            vrw: VRW,
        }
    }

    /// No error at all.
    pub fn perfect() -> Self {
        Self {
            gyro_bias: Vector3::zeros(),
            accel_bias: Vector3::zeros(),
            gyro_scale: Vector3::zeros(),
            accel_scale: Vector3::zeros(),
            gyro_gm: (0.0, f64::INFINITY),
            accel_gm: (0.0, f64::INFINITY),
            arw: 0.0,
            vrw: 0.0,
        }
    }
}

/// A simulated IMU: corrupts the ideal increments sample by sample.
pub struct ImuSimulator {
    truth: ImuTruth,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    rng: Rng,
}

impl ImuSimulator {
    pub fn new(truth: ImuTruth, seed: u64) -> Self {
        Self {
            gyro_bias: truth.gyro_bias,
            accel_bias: truth.accel_bias,
            truth,
            rng: Rng::new(seed ^ 0x5EED_1A0D),
        }
    }

    /// The biases now (RFU).
    pub fn biases(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.gyro_bias, self.accel_bias)
    }

    pub fn corrupt(&mut self, ideal: &IncrementSample) -> IncrementSample {
        let t = &self.truth;
        let dt = ideal.interval_s();
        let one = Vector3::repeat(1.0);
        let white_g = self.rng.normal3() * (t.arw * dt.sqrt());
        let white_a = self.rng.normal3() * (t.vrw * dt.sqrt());
        let out = ideal.with_values(
            (one + t.gyro_scale).component_mul(&ideal.gyro) + self.gyro_bias * dt + white_g,
            (one + t.accel_scale).component_mul(&ideal.accel) + self.accel_bias * dt + white_a,
        );
        for (b, (sigma, tau)) in [
            (&mut self.gyro_bias, t.gyro_gm),
            (&mut self.accel_bias, t.accel_gm),
        ] {
            if sigma > 0.0 && tau.is_finite() {
                let phi = (-dt / tau).exp();
                let n = self.rng.normal3();
                *b = *b * phi + n * (sigma * (1.0 - phi * phi).sqrt());
            }
        }
        out
    }
}

/// GNSS fixes of a run.
#[derive(Clone, Debug)]
pub struct GnssPlan {
    pub interval_ns: i64,
    /// Offset of the fix times from the whole intervals \[ns\].
    pub offset_ns: i64,
    pub sigma_ned_m: [f64; 3],
    /// Whether to add noise of those sigmas.
    pub noisy: bool,
    /// Outages [start, end) \[s\].
    pub outages: Vec<(f64, f64)>,
    /// The true lever arm (RFU) \[m\].
    pub lever_arm_rfu: Vector3<f64>,
    /// With velocity: its sigmas, north, east, down \[m/s\].
    pub velocity_sigma_ned: Option<[f64; 3]>,
}

impl GnssPlan {
    /// 1 Hz, 0.05 m horizontal, 0.1 m vertical, noisy, no outage, no lever arm.
    pub fn standard() -> Self {
        Self {
            interval_ns: 1_000_000_000,
            offset_ns: 0,
            sigma_ned_m: [0.05, 0.05, 0.1],
            noisy: true,
            outages: Vec::new(),
            lever_arm_rfu: Vector3::zeros(),
            velocity_sigma_ned: None,
        }
    }

    pub fn in_outage(&self, t_s: f64) -> bool {
        self.outages.iter().any(|&(a, b)| t_s >= a && t_s < b)
    }

    /// The fix of the antenna at `truth` (its time), with noise drawn from `rng` when noisy;
    /// `rate_rfu` is the true angular rate `ω_ib^b` then (for the antenna's velocity).
    pub fn fix(&self, truth: &NavState, rate_rfu: &Vector3<f64>, rng: &mut Rng) -> GnssEpoch {
        let earth = Earth::wgs84();
        let eq = earth.quantities(
            truth.lat_rad(),
            truth.height_m(),
            &truth.velocity::<sins_model::EnuRfu>().into_raw(),
        );
        let c = truth.attitude_enu().dcm();
        let cl = c * self.lever_arm_rfu;
        let mut enu = cl;
        if self.noisy {
            enu += Vector3::new(
                rng.normal() * self.sigma_ned_m[1],
                rng.normal() * self.sigma_ned_m[0],
                rng.normal() * self.sigma_ned_m[2],
            );
        }
        let rm = eq.r_m + truth.height_m();
        let rn = (eq.r_n + truth.height_m()) * truth.lat_rad().cos();
        let velocity = self.velocity_sigma_ned.map(|sigma| {
            let v = truth.velocity::<sins_model::EnuRfu>().into_raw()
                + c * rate_rfu.cross(&self.lever_arm_rfu)
                - eq.w_in().cross(&cl);
            let mut ned = [v.y, v.x, -v.z];
            if self.noisy {
                for i in 0..3 {
                    ned[i] += rng.normal() * sigma[i];
                }
            }
            GnssVelocity::from_ned(ned, sigma)
        });
        GnssEpoch {
            time_ns: truth.time_ns(),
            lat_rad: truth.lat_rad() + enu.y / rm,
            lon_rad: truth.lon_rad() + enu.x / rn,
            height_m: truth.height_m() + enu.z,
            sigma_enu_m: sins_model::convention::permute_sigmas(&self.sigma_ned_m),
            cross_covariance_m2: [0.0; 3],
            velocity,
        }
    }
}

/// Options of a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Draw the initial navigation errors from the initial covariance.
    pub initial_error: bool,
    /// Run the smoother too.
    pub smooth: bool,
    /// Apply the non-holonomic constraint `(sigma_lateral, sigma_vertical)` at every whole
    /// tenth of a second.
    pub nhc: Option<(f64, f64)>,
}

/// The errors at one epoch.
#[derive(Clone, Copy, Debug)]
pub struct EpochErrors {
    pub time_s: f64,
    pub dr: Vector3<f64>,
    pub dv: Vector3<f64>,
    pub phi: Vector3<f64>,
    /// The navigation block of the filter's covariance.
    pub p_nav: SMatrix<f64, 9, 9>,
    pub sigmas: NavSigmas,
    pub in_outage: bool,
}

impl EpochErrors {
    /// NEES of position, velocity and attitude.
    pub fn nees(&self) -> [f64; 3] {
        let part = |o: usize, e: &Vector3<f64>| -> f64 {
            let p = self.p_nav.fixed_view::<3, 3>(o, o).into_owned();
            let inv = p.cholesky().expect("positive definite").inverse();
            (e.transpose() * inv * e)[0]
        };
        [part(0, &self.dr), part(3, &self.dv), part(6, &self.phi)]
    }
}

/// Smoothed errors at one update: `(time_s, dr, dv, phi, sigmas)`.
pub type SmoothedErrors = (f64, Vector3<f64>, Vector3<f64>, Vector3<f64>, NavSigmas);

/// What a run produced.
pub struct RunOutput {
    /// Forward errors at every whole second.
    pub epochs: Vec<EpochErrors>,
    /// NIS of every accepted fix.
    pub nis: Vec<f64>,
    pub rejected: u64,
    /// The true sensor errors at the end, the estimates and their sigmas (RFU).
    pub truth_end: SensorErrors,
    pub estimate_end: SensorErrors,
    pub sigma_end: SensorErrors,
    /// Smoothed errors at every navigation update `(time_s, dr, dv, phi, sigmas)`.
    pub smoothed: Vec<SmoothedErrors>,
    /// Forward errors at every navigation update `(time_s, dr)`.
    pub forward: Vec<(f64, Vector3<f64>)>,
    pub peak_log_bytes: usize,
}

/// Runs the filter (and with `smooth` the smoother) over the scenario.
pub fn run(
    scenario: &Scenario,
    imu: ImuTruth,
    config: FilterConfig,
    gnss: &GnssPlan,
    seed: u64,
    options: &RunOptions,
) -> RunOutput {
    let (initial_error, smooth) = (options.initial_error, options.smooth);
    let mut rng = Rng::new(seed);
    let mut sim = ImuSimulator::new(imu, seed);
    let mut start = scenario.start;
    if initial_error {
        let i = &config.initial;
        let eq = Earth::wgs84().quantities(start.lat_rad(), 0.0, &Vector3::zeros());
        let de = rng.normal() * i.position_enu_m[0];
        let dn = rng.normal() * i.position_enu_m[1];
        let du = rng.normal() * i.position_enu_m[2];
        let v = Vector3::new(
            rng.normal() * i.velocity_enu_mps[0],
            rng.normal() * i.velocity_enu_mps[1],
            rng.normal() * i.velocity_enu_mps[2],
        );
        // The attitude error: roll, pitch, heading errors at a level start heading north
        // (φ_N = −δroll... mapped through the same Jacobian as the filter's P₀).
        let e = start.euler();
        let mut e2 = e;
        e2.roll_rad += rng.normal() * i.attitude_rad[0];
        e2.pitch_rad += rng.normal() * i.attitude_rad[1];
        e2.heading_rad += rng.normal() * i.attitude_rad[2];
        start = NavState::from_euler::<sins_model::EnuRfu>(
            0,
            start.lat_rad() + dn / eq.r_m,
            start.lon_rad() + de / (eq.r_n * start.lat_rad().cos()),
            start.height_m() + du,
            sins_model::frames::Vector::from_raw(
                start.velocity::<sins_model::EnuRfu>().into_raw() + v,
            ),
            e2,
        )
        .unwrap();
    }
    let nav_config = Config::at_rate(scenario.rate_hz);
    let mut filter = GnssIns::new(nav_config, start, config).unwrap();
    let duration_s = scenario.samples.len() as f64 / scenario.rate_hz;
    if smooth {
        filter.enable_smoothing(duration_s as usize + 16).unwrap();
    }
    let mut used: Vec<IncrementSample> = Vec::new();
    if smooth {
        used.reserve(scenario.samples.len());
    }
    let mut out = RunOutput {
        epochs: Vec::new(),
        nis: Vec::new(),
        rejected: 0,
        truth_end: SensorErrors::default(),
        estimate_end: SensorErrors::default(),
        sigma_end: SensorErrors::default(),
        smoothed: Vec::new(),
        forward: Vec::new(),
        peak_log_bytes: 0,
    };
    let mut next_fix_ns = gnss.interval_ns + gnss.offset_ns;
    let mut next_second_ns = 1_000_000_000;
    for g in &scenario.samples {
        let s = sim.corrupt(&g.imu);
        if smooth {
            used.push(s);
        }
        let step = filter.push(&BodySample::<Rfu>::new(s));
        let now = filter.state().time_ns();
        if step.advanced {
            let (dr, _, _) = navigation_error(filter.state(), &g.truth);
            out.forward.push((now as f64 * 1e-9, dr));
        }
        while next_fix_ns <= now {
            let t_s = next_fix_ns as f64 * 1e-9;
            if !gnss.in_outage(t_s) {
                let truth = if gnss.offset_ns == 0 {
                    *scenario.truth_at(next_fix_ns)
                } else {
                    panic!("off-sample fixes need their own truth")
                };
                let rate = g.imu.gyro / g.imu.interval_s();
                let fix = gnss.fix(&truth, &rate, &mut rng);
                let report = filter.push_gnss(&fix).unwrap();
                if report.accepted {
                    out.nis.push(report.nis);
                }
            }
            next_fix_ns += gnss.interval_ns;
        }
        if let Some((lateral, vertical)) = options.nhc
            && step.advanced
            && now % 100_000_000 == 0
        {
            filter.push_non_holonomic(lateral, vertical).unwrap();
        }
        if now >= next_second_ns && now == next_second_ns {
            let truth = scenario.truth_at(now);
            let (dr, dv, phi) = navigation_error(filter.state(), truth);
            // The covariance is at the state's time at whole seconds (covariance epochs every
            // 0.1 s fall on them).
            assert_eq!(filter.covariance_time_ns(), now);
            out.epochs.push(EpochErrors {
                time_s: now as f64 * 1e-9,
                dr,
                dv,
                phi,
                p_nav: filter.covariance().fixed_view::<9, 9>(0, 0).into_owned(),
                sigmas: filter.sigmas(),
                in_outage: gnss.in_outage(now as f64 * 1e-9),
            });
            next_second_ns += 1_000_000_000;
        }
    }
    out.rejected = filter.statistics().rejected;
    let (bg, ba) = sim.biases();
    out.truth_end = SensorErrors {
        gyro_bias_rfu_rad_s: bg,
        accel_bias_rfu_mps2: ba,
        gyro_scale_rfu: imu.gyro_scale,
        accel_scale_rfu: imu.accel_scale,
    };
    out.estimate_end = *filter.sensor_errors();
    out.sigma_end = filter.sensor_sigmas();
    if smooth {
        let log = filter.take_smoother_log().unwrap();
        out.peak_log_bytes = log.memory_bytes();
        let run = log.smooth().unwrap();
        let mut rows = Vec::with_capacity(scenario.samples.len() / 2);
        run.replay(used.into_iter().map(BodySample::<Rfu>::new), |row| {
            let truth = scenario.truth_at(row.state.time_ns());
            let (dr, dv, phi) = navigation_error(&row.state, truth);
            rows.push((row.state.time_ns() as f64 * 1e-9, dr, dv, phi, row.sigmas));
        })
        .unwrap();
        out.smoothed = rows;
    }
    out
}

/// The horizontal norm.
pub fn horizontal(v: &Vector3<f64>) -> f64 {
    (v.x * v.x + v.y * v.y).sqrt()
}
