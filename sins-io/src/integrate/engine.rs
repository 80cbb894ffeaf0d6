//! The integration run: start, filter, measurements, output (see the module docs of
//! [`super`]).

use std::io::Write;
use std::vec::Vec;

use nalgebra::Vector3;
use sins_model::frames::{Rfu, Vector};
use sins_model::units::DEG;
use sins_model::{
    BodySample, EnuRfu, EulerAngles, IncrementSample, LocalLevel, Mechanization, NavFlags, NedFrd,
};

use super::config_file::ConfigFile;
use super::gnss_file::GnssFile;
use super::rows::RowWriter;
use super::start::{LEVEL_S, StartConditions, level_from_specific_force};
use super::{
    EndCheck, ImuSource, IntegrateOptions, IntegrationSummary, MountingSource, Outputs, StartReport,
};
use crate::GnssReportPoint;
use crate::error::{Error, Result};
use crate::map::{TrackPoint, TrackRecorder};
use crate::replay::Convention;
use crate::text::parse_error;
use sins_nav::Config;
use sins_nav::Earth;
use sins_nav::Error as NavError;
use sins_nav::NavState;
use sins_nav::Navigator;
use sins_nav::filter::{
    GnssIns, MeasurementReport, MountingEstimator, SmootherLog, StatisticKind, StraightDriving,
    VehicleMounting,
};
use sins_nav::stationary::{StationaryConfig, StationaryDetector, WindowStatistics};

/// Integrates the IMU rows (body axes of `options.frame`) with `gnss` from `start`, writing the
/// trajectory to `traj` and, when given, the states to `states` (headers included). An error
/// leaves the writers half-filled: write into [`crate::AtomicFile`]s and
/// commit only on success.
///
/// GNSS/INS integration of recorded logs: the engine of `sins integrate`
/// (docs/filter.md §8.10, §8.12–§8.17).
///
/// * IMU: the increments CSV in the body axes of the chosen convention (the first row is not
///   integrated: it precedes the start).
/// * `INIT.json` ([`StartConditions`]): `navigate`'s keys, each optional: a missing position is
///   taken from the first GNSS fix, missing roll and pitch are levelled from the accelerometers
///   at rest, a missing velocity is zero at rest, a missing heading is aligned in motion.
/// * GNSS ([`read_gnss_csv`](crate::read_gnss_csv)): `time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m`,
///   optionally followed by `vn_mps,ve_mps,vd_mps,sigma_vn_mps,sigma_ve_mps,sigma_vd_mps`;
///   sigmas always north/east/down; rows in strictly increasing time; a gap in the rows is an
///   outage; fixes outside the IMU's span are ignored and counted. Every malformed value is an
///   error naming the file, the line and the column.
/// * Configuration ([`ConfigFile`]): every key optional with the documented default, an
///   unknown key or a value out of range an error naming it.
/// * Output: the trajectory (`navigate`'s columns, then
///   `sigma_p1_m,sigma_p2_m,sigma_p3_m,sigma_v1_mps,sigma_v2_mps,sigma_v3_mps,sigma_roll_deg,
///   sigma_pitch_deg,sigma_heading_deg`, axes of the convention) one row per navigation update
///   from the start, forward or smoothed; the sensor-error states ([`STATES_COLUMNS`](crate::STATES_COLUMNS)) one row
///   per GNSS epoch; and what the run did ([`IntegrationSummary`]: its messages for stderr and
///   its JSON report). Every float in its shortest round-trip form.
///
/// What the engine does besides the filter: the stationary detector and the zero-velocity and
/// zero-angular-rate updates at rest, the non-holonomic constraint in the vehicle's axes (the
/// mounting given or estimated), and a restart (not a stop) after an IMU gap too long to bridge.
/// A covariance that fails its check, a navigation update refused, or a malformed row stops the
/// run with the time or the line named.
pub fn integrate<S: ImuSource + ?Sized>(
    imu: &S,
    gnss: &GnssFile,
    start: &StartConditions,
    config: &ConfigFile,
    options: &IntegrateOptions,
    traj: &mut dyn Write,
    states: Option<&mut dyn Write>,
) -> Result<IntegrationSummary> {
    let outputs = Outputs {
        trajectory: traj,
        // (The two references' lifetimes shortened to one.)
        states: states.map(|w| w as &mut dyn Write),
        sbet: None,
        smrmsg: None,
        events: None,
        progress: None,
    };
    integrate_to(imu, gnss, start, config, options, outputs)
}

/// [`integrate`] into every output of `outputs` (the SBET and smrmsg beside the CSVs).
pub fn integrate_to<S: ImuSource + ?Sized>(
    imu: &S,
    gnss: &GnssFile,
    start: &StartConditions,
    config: &ConfigFile,
    options: &IntegrateOptions,
    outputs: Outputs<'_>,
) -> Result<IntegrationSummary> {
    match options.frame {
        Convention::Ned => integrate_in::<NedFrd, S>(imu, gnss, start, config, options, outputs),
        Convention::Enu => integrate_in::<EnuRfu, S>(imu, gnss, start, config, options, outputs),
    }
}

/// The progress callback is called every this many rows.
const PROGRESS_ROWS: usize = 4096;

/// What the start is still waiting for, and what it has collected.
struct Pending {
    /// Sum of `f dt` and of `dt` over rest (for levelling), RFU.
    level_sum: Vector3<f64>,
    level_s: f64,
    /// The latest fix at or before the current sample (its index).
    last_fix: Option<usize>,
    /// The current window is at rest.
    at_rest: bool,
}

/// The configured rest intervals \[s\], sorted by start, with a cursor past those that ended
/// before the current time (which only increases), so that each sample looks at the few
/// intervals around it.
struct GivenRest {
    intervals: Vec<[f64; 2]>,
    ended: usize,
}

impl GivenRest {
    fn new(intervals: &[[f64; 2]]) -> Self {
        let mut intervals = intervals.to_vec();
        intervals.sort_by(|a, b| a[0].total_cmp(&b[0]));
        Self {
            intervals,
            ended: 0,
        }
    }

    /// True when `t_s` is inside one of the intervals.
    fn contains(&mut self, t_s: f64) -> bool {
        while self.ended < self.intervals.len() && self.intervals[self.ended][1] < t_s {
            self.ended += 1;
        }
        self.intervals[self.ended..]
            .iter()
            .take_while(|iv| iv[0] <= t_s)
            .any(|iv| t_s <= iv[1])
    }
}

/// The sample in RFU axes.
fn rfu<C: LocalLevel>(s: &IncrementSample) -> IncrementSample {
    *BodySample::<C::Body>::new(*s).to_frame::<Rfu>().sample()
}

/// The expected number of smoother epochs (checked arithmetic; saturates).
fn expected_epochs(span_s: f64, config: &ConfigFile, fixes: usize) -> usize {
    let per_s = 1.0 / config.smoother_interval_s
        + config
            .zero_velocity
            .as_ref()
            .map_or(0.0, |z| 1.0 / z.interval_s)
        + config
            .non_holonomic
            .as_ref()
            .map_or(0.0, |n| 1.0 / n.interval_s);
    let n = span_s * per_s + fixes as f64 + 16.0;
    if n.is_finite() && n < usize::MAX as f64 {
        n as usize
    } else {
        usize::MAX
    }
}

#[allow(clippy::too_many_arguments)]
fn integrate_in<C: LocalLevel, S: ImuSource + ?Sized>(
    imu: &S,
    gnss: &GnssFile,
    start: &StartConditions,
    config_file: &ConfigFile,
    options: &IntegrateOptions,
    mut outputs: Outputs<'_>,
) -> Result<IntegrationSummary> {
    let mut progress = outputs.progress.take();
    if imu.row_count() < 3 {
        return Err(Error::from(NavError::TooFewSamples {
            what: "an integration",
            needed: 3,
            found: imu.row_count(),
        }));
    }
    let (first, last) = imu.span_ns();
    start.check_time(first)?;
    start.validate()?;
    let filter_config = config_file.filter_config::<C::Body>()?;
    let mut summary = IntegrationSummary::default();
    // Fixes outside the IMU's span are ignored (counted).
    let inside: Vec<usize> = (0..gnss.epochs.len())
        .filter(|&k| (first..=last).contains(&gnss.epochs[k].time_ns))
        .collect();
    summary.fixes_outside = (
        gnss.epochs.iter().filter(|e| e.time_ns < first).count(),
        gnss.epochs.iter().filter(|e| e.time_ns > last).count(),
    );
    if inside.is_empty()
        && let (Some(a), Some(b)) = (gnss.epochs.first(), gnss.epochs.last())
    {
        // A run without a single fix would be pure inertial under an integration's name.
        let s = |ns: i64| ns as f64 * 1e-9;
        return Err(Error::NoGnssInSpan {
            gnss: gnss.source_name.clone(),
            fixes: gnss.epochs.len(),
            first_fix_s: s(a.time_ns),
            last_fix_s: s(b.time_ns),
            imu_first_s: s(first),
            imu_last_s: s(last),
        });
    }
    let earth = Earth::wgs84();
    let nominal = imu.nominal_interval_ns();
    let nav_config = Config {
        earth,
        nominal_interval_ns: nominal,
        ..Config::at_rate(1.0)
    };
    // Gravity for the detector: at the given position or the first fix's.
    let (lat0, h0) = match (start.position(), inside.first()) {
        (Some(p), _) => (p[0], p[2]),
        (None, Some(&k)) => (gnss.epochs[k].lat_rad, gnss.epochs[k].height_m),
        (None, None) => {
            return Err(Error::from(NavError::InvalidParameter {
                what: "INIT.json position",
                value: f64::NAN,
                reason: "absent, and no GNSS fix inside the IMU's span to take it from",
            }));
        }
    };
    let zupt = config_file.zero_velocity.as_ref();
    let detector_config = zupt.map_or(StationaryConfig::default(), |z| z.detector());
    let mut detector =
        StationaryDetector::new(detector_config, nominal, earth.gravity_magnitude(lat0, h0));

    let mut out = RowWriter::<C>::new(outputs, options.frame)?;
    let mut forward_track = TrackRecorder::default();
    let mut nav: Option<Navigator<C, GnssIns>> = None;
    let mut pending = Pending {
        level_sum: Vector3::zeros(),
        level_s: 0.0,
        last_fix: None,
        at_rest: false,
    };
    let nhc = config_file.non_holonomic;
    let nhc_interval_ns = nhc.map_or(i64::MAX, |n| {
        sins_model::units::s_to_ns(n.interval_s).unwrap_or(i64::MAX)
    });
    let mut next_nhc_ns = i64::MIN;
    let mut estimator = nhc.map(|n| {
        MountingEstimator::new(StraightDriving {
            min_speed_mps: n.min_speed_mps,
            max_yaw_rate_rad_s: n.max_yaw_rate_deg_s * DEG,
            needed_s: n.mounting_estimate_s,
        })
    });
    if let Some(m) = nhc.and_then(|n| n.mounting_rpy_deg) {
        summary.mounting = Some(MountingSource::Given(VehicleMounting::from_degrees(
            m[0], m[1], m[2],
        )));
    }
    let zupt_interval_ns = zupt.map_or(i64::MAX, |z| {
        sins_model::units::s_to_ns(z.interval_s).unwrap_or(i64::MAX)
    });
    let mut last_zupt_ns = i64::MIN;
    let mut given_rest = GivenRest::new(zupt.map_or(&[], |z| z.intervals.as_slice()));
    let mut rest: Option<(i64, i64)> = None;
    let mut next_fix = 0;
    let mut last_report: Option<MeasurementReport> = None;
    let mut navigation = crate::replay::ReplaySummary::default();

    // The first row precedes the start: it is not integrated (its increment ends at the start)
    // and the detector does not see it, but the start may be at its time.
    let span_ns = (last - first).max(1) as f64;
    for (row, s) in imu.rows()?.enumerate() {
        let s = s?;
        if row.is_multiple_of(PROGRESS_ROWS)
            && let Some(p) = progress.as_mut()
        {
            p("forward", (s.time_ns - first) as f64 / span_ns);
        }
        let body = rfu::<C>(&s);
        let mut window: Option<WindowStatistics> =
            if row == 0 { None } else { detector.push(&body) };
        let Some(navigator) = nav.as_mut() else {
            if row == 0 && !start.is_complete() {
                continue;
            }
            // Waiting for the start: the latest fix so far.
            while next_fix < inside.len() && gnss.epochs[inside[next_fix]].time_ns <= s.time_ns {
                pending.last_fix = Some(inside[next_fix]);
                next_fix += 1;
            }
            pending.at_rest = window.is_some_and(|w| w.at_rest);
            if pending.at_rest && row > 0 {
                pending.level_sum += body.accel;
                pending.level_s += body.interval_s();
            }
            if let Some(n) = try_start::<C>(
                start,
                &pending,
                gnss,
                &filter_config,
                nav_config,
                s.time_ns,
                &mut summary.start,
            )? {
                let mut filter = n;
                if options.smooth {
                    let span_s = (last - s.time_ns) as f64 * 1e-9;
                    filter.enable_smoothing(expected_epochs(span_s, config_file, inside.len()))?;
                }
                nav = Some(Navigator::new(filter));
                summary.start.time_ns = s.time_ns;
                // A fix at the start's time is applied unless the position came from it; the
                // ones before are behind the start.
                if summary.start.position_from_fix_line.is_none()
                    && let Some(k) = pending.last_fix
                    && gnss.epochs[k].time_ns == s.time_ns
                {
                    next_fix = inside.iter().position(|&i| i == k).unwrap_or(next_fix);
                }
            }
            continue;
        };
        let step = navigator.push(&BodySample::<C::Body>::new(s));
        if step.flags.contains(NavFlags::ESTIMATE_INVALID) {
            let failure = navigator.inner().failure().copied();
            return Err(failure.map_or(
                Error::from(NavError::StateLost {
                    time_ns: s.time_ns,
                    flags: step.flags,
                }),
                |failure| Error::from(NavError::from(failure)),
            ));
        }
        if step.flags.contains(NavFlags::GAP_TOO_LONG) {
            summary.restarts.push(s.time_ns);
            detector.reset();
            window = None;
        } else {
            if step.flags.contains(NavFlags::GAP_BRIDGED) {
                detector.reset();
                window = None;
            }
            navigation.record(&step, s.time_ns)?;
        }
        let now = navigator.state().time_ns();
        while next_fix < inside.len() && gnss.epochs[inside[next_fix]].time_ns <= now {
            let k = inside[next_fix];
            let report = match navigator.inner_mut().push_gnss(&gnss.epochs[k]) {
                Ok(r) => r,
                Err(NavError::MeasurementTooOld { .. }) => {
                    // Inside an IMU gap: no navigation state to compare it with.
                    summary.fixes_in_gaps += 1;
                    next_fix += 1;
                    continue;
                }
                Err(e @ NavError::CovarianceInvalid { .. }) => return Err(Error::from(e)),
                Err(other) => {
                    return Err(parse_error(
                        &gnss.source_name,
                        gnss.lines[k],
                        std::format!("the fix could not be applied: {other}"),
                    ));
                }
            };
            if let Some(r) = report.reset {
                summary.resets.push(r);
            }
            let f = navigator.inner();
            summary.gnss_reports.push(GnssReportPoint {
                time_ns: report.time_ns,
                innovation_enu_m: [0, 1, 2].map(|i| report.innovation[i]),
                innovation_sigma_enu_m: [0, 1, 2].map(|i| report.innovation_sigma[i]),
                nis: report.nis_parts[0],
                accepted: report.accepted,
            });
            summary
                .sensor_track
                .push((report.time_ns, *f.sensor_errors(), f.sensor_sigmas()));
            last_report = Some(report);
            if !options.smooth && out.has_states() {
                let f = navigator.inner();
                out.states(report.time_ns, f.sensor_errors(), &f.sensor_sigmas())?;
            }
            next_fix += 1;
        }
        // Rest: detected while the filter is slow, or given.
        let detected = window.is_some_and(|w| w.at_rest);
        let at_rest = zupt.is_some_and(|z| {
            given_rest.contains(now as f64 * 1e-9)
                || (z.detect && detected && navigator.state().ground_speed_mps() <= z.max_speed_mps)
        });
        rest = match (rest, at_rest) {
            (Some((a, _)), true) => Some((a, now)),
            (None, true) => Some((window.map_or(now, |w| w.start_ns), now)),
            (Some(r), false) => {
                summary.rest_intervals.push(r);
                None
            }
            (None, false) => None,
        };
        if let Some(z) = zupt
            && step.advanced
            && at_rest
            && now.saturating_sub(last_zupt_ns) >= zupt_interval_ns
        {
            {
                let f = navigator.inner_mut();
                f.push_zero_velocity(z.sigma_mps)?;
                if let Some(w) = window {
                    f.push_zero_angular_rate(&w.mean_rate, z.rate_sigma_deg_s * DEG)?;
                }
                last_zupt_ns = now;
            }
        }
        if let (Some(n), Some(est)) = (&nhc, estimator.as_mut())
            && step.advanced
        {
            let f = navigator.inner();
            let rate = body.gyro / body.interval_s().max(1e-9);
            if summary.mounting.is_none() && f.heading_known() {
                let aided = f.statistics().kind(StatisticKind::GnssPosition).applied > 0;
                if aided && let Some(e) = est.push(f.state(), &rate, body.interval_s()) {
                    summary.mounting = Some(MountingSource::Estimated(e, now));
                }
            }
            let mounting = match summary.mounting {
                Some(MountingSource::Given(m)) => Some(m),
                Some(MountingSource::Estimated(e, _)) => Some(e.mounting),
                None => None,
            };
            let state = f.state();
            let yaw_rate = (state.attitude_enu().quaternion() * rate).z.abs();
            if let Some(m) = mounting
                && f.heading_known()
                && now >= next_nhc_ns
                && state.ground_speed_mps() >= n.min_speed_mps
                && yaw_rate <= n.max_yaw_rate_deg_s * DEG
            {
                navigator.inner_mut().push_non_holonomic_in(
                    &m.matrix(),
                    n.sigma_lateral_mps,
                    n.sigma_vertical_mps,
                )?;
                next_nhc_ns = now.saturating_add(nhc_interval_ns);
            }
        }
        if step.advanced {
            if options.smooth {
                forward_track.push(TrackPoint::new(
                    navigator.state(),
                    &navigator.inner().sigmas(),
                ));
            } else {
                out.trajectory(navigator.state(), &navigator.inner().sigmas())?;
            }
        }
    }
    if let Some(r) = rest {
        summary.rest_intervals.push(r);
    }
    let Some(mut nav) = nav else {
        return Err(not_started(start, &pending));
    };
    summary.bridged_gaps = navigation.bridged_gaps;
    summary.replaced_samples = navigation.replaced_samples;
    let filter = nav.inner_mut();
    let stats = *filter.statistics();
    let gnss_stats = stats.kind(StatisticKind::GnssPosition);
    summary.applied = gnss_stats.applied;
    summary.rejected = gnss_stats.rejected;
    summary.mean_nis = gnss_stats.mean_nis();
    summary.statistics = Some(stats);
    summary.noise_scales = filter.noise_scales();
    summary.heading_evidence = filter.heading_evidence();
    summary.gnss_time_offset_s = (
        filter.gnss_time_offset_s(),
        filter.gnss_time_offset_sigma_s(),
    );
    if let Some(r) = last_report {
        summary.end = EndCheck {
            last_fix_ns: r.time_ns,
            last_rejected: !r.accepted && !r.deferred,
            rejected_run: filter.rejected_run(),
            innovation_m: r.innovation[0].hypot(r.innovation[1]),
            innovation_sigma_m: r.innovation_sigma[0].hypot(r.innovation_sigma[1]),
        };
    }
    if options.smooth {
        let log = filter.take_smoother_log().ok_or(NavError::Smoother {
            reason: "smoothing was not recorded",
        })?;
        smoothed_output::<C, S>(imu, log, &mut out, progress)?;
    }
    out.finish()?;
    summary.rows = out.rows();
    summary.track = out.take_track();
    summary.forward_track = forward_track.take();
    Ok(summary)
}

/// The error when the run ended before it could start.
fn not_started(start: &StartConditions, pending: &Pending) -> Error {
    if start.level().is_none() && pending.level_s < LEVEL_S {
        Error::from(NavError::InvalidParameter {
            what: "INIT.json roll_deg and pitch_deg",
            value: pending.level_s,
            reason: "absent, and the IMU is never at rest for the 1 s levelling needs: give roll_deg and pitch_deg",
        })
    } else {
        Error::from(NavError::InvalidParameter {
            what: "INIT.json position or velocity",
            value: f64::NAN,
            reason: "absent, and no usable GNSS fix (with velocity when the IMU is moving) came to take it from",
        })
    }
}

/// The filter at time `time_ns` once everything the start needs is known (see
/// [`StartConditions`]).
fn try_start<C: LocalLevel>(
    start: &StartConditions,
    pending: &Pending,
    gnss: &GnssFile,
    filter_config: &sins_nav::filter::FilterConfig,
    nav_config: Config,
    time_ns: i64,
    report: &mut StartReport,
) -> Result<Option<GnssIns>> {
    let mut config = *filter_config;
    let (roll, pitch) = match start.level() {
        Some(rp) => rp,
        None => {
            if pending.level_s < LEVEL_S {
                return Ok(None);
            }
            let f = pending.level_sum / pending.level_s;
            let (r, p) = level_from_specific_force(&f);
            // The levelling error: the horizontal accelerometer bias over g.
            let g = f.norm();
            for k in 0..2 {
                let bias = config.initial.accel_bias_rfu[k] / g;
                config.initial.attitude_rad[k] = config.initial.attitude_rad[k].max(bias);
            }
            report.levelled = Some((pending.level_s, r, p));
            (r, p)
        }
    };
    let fix = pending.last_fix.map(|k| &gnss.epochs[k]);
    let heading_unknown = start.heading_deg.is_none();
    if heading_unknown {
        config.initial.attitude_rad[2] = core::f64::consts::PI;
    }
    report.heading_unknown = heading_unknown
        || config.initial.attitude_rad[2] > config.recovery.max_linear_heading_sigma_rad;
    let euler = EulerAngles {
        roll_rad: roll,
        pitch_rad: pitch,
        heading_rad: start.heading_deg.map_or(0.0, |h| h * DEG),
    };
    // Velocity (navigation axes of C).
    let velocity: Vector3<f64> = match start.vel_mps {
        Some(v) => v.into(),
        None if pending.at_rest => {
            report.velocity_at_rest = Some(true);
            Vector3::zeros()
        }
        None => match fix.and_then(|f| f.velocity) {
            Some(v) => {
                report.velocity_at_rest = Some(false);
                let enu = Vector3::from(v.enu_mps);
                config.initial.velocity_enu_mps = v.sigma_enu_mps.map(|s| 2.0 * s);
                C::vector_from_enu(&enu)
            }
            None => return Ok(None),
        },
    };
    let attitude = C::attitude_from_euler(&euler);
    let provisional =
        NavState::new::<C>(time_ns, 0.0, 0.0, 0.0, Vector::from_raw(velocity), attitude)?;
    // Position: given, or the latest fix through the lever arm.
    let position = match start.position() {
        Some(p) => p,
        None => {
            let Some(f) = fix else {
                return Ok(None);
            };
            let k = pending.last_fix.unwrap_or(0);
            report.position_from_fix_line = Some(gnss.lines[k]);
            let earth = nav_config.earth;
            let eq = earth.quantities(f.lat_rad, f.height_m, &Vector3::zeros());
            let (rm, rn_cos) = (eq.r_m + f.height_m, (eq.r_n + f.height_m) * f.lat_rad.cos());
            let cl = provisional.attitude_enu().quaternion() * config.lever_arm_rfu_m;
            let dt = (time_ns - f.time_ns) as f64 * 1e-9;
            let v = provisional.velocity::<EnuRfu>().into_raw();
            let imu = -cl + v * dt;
            let lever_h = if heading_unknown {
                cl.x.hypot(cl.y)
            } else {
                0.0
            };
            let [se, sn, su] = f.sigma_enu_m;
            config.initial.position_enu_m = [2.0 * se + lever_h, 2.0 * sn + lever_h, 2.0 * su];
            offset_by_m(&[f.lat_rad, f.lon_rad, f.height_m], &imu, rm, rn_cos)
        }
    };
    let state = provisional.with_position(position[0], position[1], position[2])?;
    Ok(Some(GnssIns::new(nav_config, state, config)?))
}

/// The smoother's backward pass and output pass over a second reading of the IMU rows.
fn smoothed_output<'p, C: LocalLevel, S: ImuSource + ?Sized>(
    imu: &S,
    log: SmootherLog,
    out: &mut RowWriter<'_, C>,
    mut progress: Option<&mut (dyn FnMut(&'static str, f64) + 'p)>,
) -> Result<()> {
    let (first, last) = imu.span_ns();
    let span_ns = (last - first).max(1) as f64;
    let run = log.smooth()?;
    let mut rows_done = 0usize;
    let mut failure: Option<Error> = None;
    let mut rows = imu.rows()?;
    rows.next().transpose()?;
    let samples = rows.map_while(|r| match r {
        Ok(s) => Some(BodySample::<C::Body>::new(s)),
        Err(e) => {
            failure = Some(e);
            None
        }
    });
    let mut write_failure: Option<Error> = None;
    run.replay(samples, |row| {
        if rows_done.is_multiple_of(PROGRESS_ROWS)
            && let Some(p) = progress.as_mut()
        {
            p("smoothing", (row.state.time_ns() - first) as f64 / span_ns);
        }
        rows_done += 1;
        if write_failure.is_none()
            && let Err(e) = out.trajectory(&row.state, &row.sigmas)
        {
            write_failure = Some(e);
        }
    })?;
    if let Some(e) = failure.or(write_failure) {
        return Err(e);
    }
    for e in run.epochs().iter().filter(|e| e.gnss) {
        out.states(e.time_ns, &e.sensor, &e.sensor_sigma)?;
    }
    Ok(())
}

/// `[lat, lon, h]` of the point `d` local metres (east, north, up) from `origin`, with the
/// meridian radius `rm` and the parallel's radius `rn_cos` (`(R_N + h) cos L`), the longitude
/// wrapped.
fn offset_by_m(origin: &[f64; 3], d: &Vector3<f64>, rm: f64, rn_cos: f64) -> [f64; 3] {
    [
        origin[0] + d.y / rm,
        sins_nav::wrap_longitude(origin[1] + d.x / rn_cos),
        origin[2] + d.z,
    ]
}

#[cfg(test)]
mod tests {
    use super::GivenRest;

    /// The cursor answers as the plain search over every interval does, for unsorted, nested and
    /// overlapping intervals.
    #[test]
    fn given_rest_agrees_with_the_plain_search() {
        let intervals = [
            [30.0, 31.0],
            [10.0, 20.0],
            [12.0, 13.0],
            [19.5, 25.0],
            [40.0, 40.0],
        ];
        let mut cursor = GivenRest::new(&intervals);
        for k in 0..5000 {
            let t = k as f64 * 0.01;
            let plain = intervals.iter().any(|iv| (iv[0]..=iv[1]).contains(&t));
            assert_eq!(cursor.contains(t), plain, "{t}");
        }
        assert!(!GivenRest::new(&[]).contains(1.0));
    }
}
