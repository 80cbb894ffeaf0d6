//! Faulty runs of the simulation: what real logs do to a filter (wrong fixes, outliers, wrong
//! initial states, optimistic sigmas, IMU gaps, a mounted IMU), and the errors against the truth.

use nalgebra::{Matrix3, SMatrix, Vector3};
use sins_model::frames::Rfu;
use sins_model::{BodySample, EnuRfu, Mechanization};
use sins_nav::filter::{
    FilterConfig, FilterStatistics, GnssIns, MeasurementReport, ResetReport, SensorErrors,
    VehicleMounting, navigation_error,
};
use sins_nav::{Config, Earth, NavState};

use super::{EpochErrors, GnssPlan, ImuSimulator, ImuTruth, Rng, Scenario};

/// What goes wrong in a run.
#[derive(Clone, Debug, Default)]
pub struct Faults {
    /// The first fix is this far off (ENU, m), with its nominal sigma.
    pub first_fix_offset: Option<Vector3<f64>>,
    /// Share of fixes that are outliers, and their size (a random horizontal offset of up to this
    /// many metres, at least a third of it).
    pub outliers: Option<(f64, f64)>,
    /// A block of wrong fixes: start \[s\], duration \[s\], offset (ENU, m).
    pub block: Option<(f64, f64, Vector3<f64>)>,
    /// The initial state is this far off (ENU, m) and turned by this heading error \[rad\]
    /// (clockwise), with the configured sigmas.
    pub initial_position_offset: Vector3<f64>,
    pub initial_heading_offset_rad: f64,
    /// IMU samples missing over `[start, start + duration)` \[s\].
    pub imu_drop: Option<(f64, f64)>,
    /// The fixes' noise is this many times the sigma they report.
    pub noise_over_reported: f64,
    /// Longitudes written as `lon + 360°` when west of Greenwich (or always when `true` and
    /// negative).
    pub lon_plus_360: bool,
}

/// Options of a faulty run.
#[derive(Clone, Copy, Debug, Default)]
pub struct FaultOptions {
    /// The IMU is mounted in the vehicle at this attitude (the truth is the vehicle's).
    pub mounting: Option<VehicleMounting>,
    /// Apply the non-holonomic constraint every 0.1 s above 2 m/s with this mounting (`None`:
    /// the IMU's axes) and these sigmas.
    pub nhc: Option<(Option<VehicleMounting>, f64, f64)>,
    /// Zero-velocity (sigma m/s) and zero-angular-rate (sigma rad/s) updates every 0.5 s while
    /// the truth is at rest.
    pub zupt: Option<(f64, f64)>,
    /// Run the smoother too ([`FaultRun::smoothed`]).
    pub smooth: bool,
}

/// What a faulty run gave.
pub struct FaultRun {
    /// Forward errors at whole seconds (against the IMU's true state).
    pub epochs: Vec<EpochErrors>,
    pub resets: Vec<ResetReport>,
    pub statistics: FilterStatistics,
    pub reports: Vec<MeasurementReport>,
    pub heading_known_at_end: bool,
    pub failure: bool,
    /// The sensor-error estimates and their sigmas at the end (RFU).
    pub estimate_end: SensorErrors,
    pub sigma_end: SensorErrors,
    /// With [`FaultOptions::smooth`], every smoothed row: time \[s\], horizontal error against
    /// the truth \[m\] and horizontal sigma \[m\].
    pub smoothed: Vec<(f64, f64, f64)>,
}

impl FaultRun {
    /// RMS horizontal error over whole seconds in `[from_s, to_s)`.
    pub fn rms_horizontal(&self, from_s: f64, to_s: f64) -> f64 {
        let v: Vec<f64> = self
            .epochs
            .iter()
            .filter(|e| e.time_s >= from_s && e.time_s < to_s)
            .map(|e| super::horizontal(&e.dr))
            .collect();
        (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
    }

    /// Share of whole seconds in `[from_s, to_s)` whose horizontal error exceeds three times its
    /// horizontal sigma.
    pub fn beyond_3_sigma(&self, from_s: f64, to_s: f64) -> f64 {
        let v: Vec<bool> = self
            .epochs
            .iter()
            .filter(|e| e.time_s >= from_s && e.time_s < to_s)
            .map(|e| {
                let s = &e.sigmas.position_enu_m;
                super::horizontal(&e.dr) > 3.0 * (s.x * s.x + s.y * s.y).sqrt()
            })
            .collect();
        v.iter().filter(|&&b| b).count() as f64 / v.len().max(1) as f64
    }

    /// The first whole second from which the horizontal error stays below `limit_m`.
    pub fn settled_at(&self, limit_m: f64) -> Option<f64> {
        let mut at = None;
        for e in &self.epochs {
            if super::horizontal(&e.dr) < limit_m {
                at.get_or_insert(e.time_s);
            } else {
                at = None;
            }
        }
        at
    }

    /// The mean position, velocity and attitude NEES over whole seconds in `[from_s, to_s)`.
    pub fn mean_nees(&self, from_s: f64, to_s: f64) -> [f64; 3] {
        let mut sum = [0.0; 3];
        let mut n = 0.0;
        for e in self
            .epochs
            .iter()
            .filter(|e| e.time_s >= from_s && e.time_s < to_s)
        {
            let x = e.nees();
            for k in 0..3 {
                sum[k] += x[k];
            }
            n += 1.0;
        }
        sum.map(|s| s / n)
    }
}

/// The true IMU state: the vehicle's truth with the IMU's attitude.
fn imu_truth(vehicle: &NavState, mounting: &Option<VehicleMounting>) -> NavState {
    match mounting {
        None => *vehicle,
        Some(m) => {
            let c_b_v =
                sins_model::frames::Rotation::<Rfu, sins_model::frames::Enu>::from_dcm(&m.matrix());
            let q = *vehicle.attitude_enu().quaternion() * *c_b_v.quaternion();
            vehicle.with_attitude::<EnuRfu>(sins_model::frames::Rotation::from_quaternion(q))
        }
    }
}

/// Runs the filter over the scenario with the faults (see [`Faults`]).
pub fn run_faulty(
    scenario: &Scenario,
    imu: ImuTruth,
    config: FilterConfig,
    gnss: &GnssPlan,
    faults: &Faults,
    seed: u64,
    options: &FaultOptions,
) -> FaultRun {
    let mut rng = Rng::new(seed);
    let mut fault_rng = Rng::new(seed ^ 0xFA017);
    let mut sim = ImuSimulator::new(imu, seed);
    let earth = Earth::wgs84();
    let mounting = options.mounting;
    let c_v_b: Matrix3<f64> = mounting.map_or(Matrix3::identity(), |m| m.matrix().transpose());
    let start_truth = imu_truth(&scenario.start, &mounting);
    let eq = earth.quantities(start_truth.lat_rad(), 0.0, &Vector3::zeros());
    let d = faults.initial_position_offset;
    let mut e = start_truth.euler();
    e.heading_rad += faults.initial_heading_offset_rad;
    let start = NavState::from_euler::<EnuRfu>(
        0,
        start_truth.lat_rad() + d.y / eq.r_m,
        start_truth.lon_rad() + d.x / (eq.r_n * start_truth.lat_rad().cos()),
        start_truth.height_m() + d.z,
        start_truth.velocity::<EnuRfu>(),
        e,
    )
    .unwrap();
    let mut filter = GnssIns::new(Config::at_rate(scenario.rate_hz), start, config).unwrap();
    let mut out = FaultRun {
        epochs: Vec::new(),
        resets: Vec::new(),
        statistics: FilterStatistics::default(),
        reports: Vec::new(),
        heading_known_at_end: false,
        failure: false,
        estimate_end: SensorErrors::default(),
        sigma_end: SensorErrors::default(),
        smoothed: Vec::new(),
    };
    let mut used = Vec::new();
    if options.smooth {
        let duration_s = scenario.samples.len() as f64 / scenario.rate_hz;
        filter
            .enable_smoothing(2 * duration_s as usize + 16)
            .unwrap();
        used.reserve(scenario.samples.len());
    }
    let mut next_fix_ns = gnss.interval_ns;
    let mut next_second_ns = 1_000_000_000;
    let mut first_fix = true;
    let reported = gnss.sigma_ned_m;
    let mut noisy = gnss.clone();
    noisy.sigma_ned_m = reported.map(|s| s * faults.noise_over_reported.max(1.0));
    for g in &scenario.samples {
        let t_s = g.imu.time_ns as f64 * 1e-9;
        let mut ideal = g.imu;
        ideal.gyro = c_v_b * ideal.gyro;
        ideal.accel = c_v_b * ideal.accel;
        let s = sim.corrupt(&ideal);
        if let Some((a, b)) = faults.imu_drop
            && t_s >= a
            && t_s < a + b
        {
            continue;
        }
        if options.smooth {
            used.push(s);
        }
        let step = filter.push(&BodySample::<Rfu>::new(s));
        if filter.failure().is_some() {
            out.failure = true;
            break;
        }
        let now = filter.state().time_ns();
        while next_fix_ns <= now {
            let fix_s = next_fix_ns as f64 * 1e-9;
            let fix_ns = next_fix_ns;
            next_fix_ns += gnss.interval_ns;
            if gnss.in_outage(fix_s) || fix_ns < now - 400_000_000 {
                continue;
            }
            let truth = imu_truth(scenario.truth_at(fix_ns), &mounting);
            let rate = ideal.gyro / ideal.interval_s();
            let mut fix = noisy.fix(&truth, &rate, &mut rng);
            fix.sigma_enu_m = sins_model::convention::permute_sigmas(&reported);
            let mut offset = Vector3::zeros();
            if first_fix && let Some(o) = faults.first_fix_offset {
                offset += o;
            }
            first_fix = false;
            if let Some((a, dur, o)) = faults.block
                && fix_s >= a
                && fix_s < a + dur
            {
                offset += o;
            }
            if let Some((share, size)) = faults.outliers
                && fault_rng.uniform() < share
            {
                let angle = fault_rng.uniform() * std::f64::consts::TAU;
                let r = size * (1.0 + 2.0 * fault_rng.uniform()) / 3.0;
                offset += Vector3::new(angle.cos() * r, angle.sin() * r, 0.0);
            }
            let q = earth.quantities(fix.lat_rad, fix.height_m, &Vector3::zeros());
            fix.lat_rad += offset.y / q.r_m;
            fix.lon_rad += offset.x / (q.r_n * fix.lat_rad.cos());
            fix.height_m += offset.z;
            if faults.lon_plus_360 && fix.lon_rad < 0.0 {
                fix.lon_rad += std::f64::consts::TAU;
            }
            match filter.push_gnss(&fix) {
                Ok(report) => {
                    if let Some(r) = report.reset {
                        out.resets.push(r);
                    }
                    out.reports.push(report);
                }
                Err(e) => panic!("fix at {fix_s} s: {e}"),
            }
        }
        if step.advanced {
            let truth_now = scenario.truth_at(now);
            let moving = truth_now.ground_speed_mps() > 2.0;
            if let Some((m, lateral, vertical)) = options.nhc
                && moving
                && now % 100_000_000 == 0
                && filter.heading_known()
            {
                let c = m.unwrap_or(VehicleMounting::ALIGNED).matrix();
                filter.push_non_holonomic_in(&c, lateral, vertical).unwrap();
            }
            if let Some((sv, sw)) = options.zupt
                && truth_now.ground_speed_mps() == 0.0
                && now % 500_000_000 == 0
            {
                filter.push_zero_velocity(sv).unwrap();
                filter
                    .push_zero_angular_rate(&(s.gyro / s.interval_s()), sw)
                    .unwrap();
            }
        }
        if now >= next_second_ns && now == next_second_ns {
            let truth = imu_truth(scenario.truth_at(now), &mounting);
            let (dr, dv, phi) = navigation_error(filter.state(), &truth);
            out.epochs.push(EpochErrors {
                time_s: now as f64 * 1e-9,
                dr,
                dv,
                phi,
                p_nav: SMatrix::<f64, 9, 9>::from_fn(|i, j| filter.covariance()[(i, j)]),
                sigmas: filter.sigmas(),
                in_outage: gnss.in_outage(now as f64 * 1e-9),
            });
            next_second_ns += 1_000_000_000;
        }
        while next_second_ns < now {
            next_second_ns += 1_000_000_000;
        }
    }
    out.statistics = *filter.statistics();
    out.heading_known_at_end = filter.heading_known();
    out.estimate_end = *filter.sensor_errors();
    out.sigma_end = filter.sensor_sigmas();
    if options.smooth && !out.failure {
        let run = filter.take_smoother_log().unwrap().smooth().unwrap();
        let mut rows = Vec::with_capacity(used.len());
        run.replay(used.into_iter().map(BodySample::<Rfu>::new), |row| {
            let truth = imu_truth(scenario.truth_at(row.state.time_ns()), &mounting);
            let (dr, _, _) = navigation_error(&row.state, &truth);
            let sigma = row.sigmas.position_enu_m;
            rows.push((
                row.state.time_ns() as f64 * 1e-9,
                dr.x.hypot(dr.y),
                sigma.x.hypot(sigma.y),
            ));
        })
        .unwrap();
        out.smoothed = rows;
    }
    out
}
