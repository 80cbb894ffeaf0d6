//! GNSS/INS integration of a recorded log: forward Kalman filter, optionally smoothed, with a
//! one-sigma on every output, that survives real logs and says what it did.
//!
//! ```sh
//! sins integrate --imu IMU.csv --gnss GNSS.csv|SOLUTION.pos|LOG.nmea [--gnss-format csv|rtklib|nmea] \
//!     --init INIT.json --config CONFIG.json --frame ned|enu [--smooth] --out TRAJ.csv \
//!     [--states STATES.csv] [--report REPORT.json] [--accept-gaps] \
//!     [--gnss-quality fixed|float|all] [--float-sigma-scale K] [--other-sigma-scale K] \
//!     [--time-base gps-week|gps|unix] [--sbet OUT.sbet] [--smrmsg OUT.smrmsg] \
//!     [--events TIMES.csv --events-out POSES.csv [--event-lever-arm X,Y,Z] [--event-boresight R,P,Y]] \
//!     [--kml TRACK.kml] [--geojson TRACK.geojson]
//! ```
//!
//! * `IMU.csv`: as for `navigate` (compensated increments in the body axes of `--frame`; the
//!   first row's increment is not integrated). Gaps, irregular steps and rate changes are
//!   refused with the line unless `--accept-gaps`.
//! * `INIT.json`: `navigate`'s keys, each optional (docs/filter.md §8.13): without a position
//!   the first GNSS fix gives it, without roll and pitch the accelerometers level at rest,
//!   without a velocity it is zero at rest, without a heading (or with a heading sigma above
//!   10°) the heading is aligned in motion from the GNSS track. `{}` is a valid start.
//! * `GNSS.csv`: `time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m`, optionally followed
//!   by `vn_mps,ve_mps,vd_mps,sigma_vn_mps,sigma_ve_mps,sigma_vd_mps`; sigmas north/east/down
//!   whatever `--frame`; rows in increasing time; a gap in the rows is an outage; fixes outside
//!   the IMU's span are ignored and counted.
//! * `--imu-format kf-gins|rates-dps-g|psins`: the IMU log in the KF-GINS text format (FRD
//!   increments), as rates in °/s and g, or in the PSINS text format (docs/navigation.md §4.11),
//!   read whole through the same time-step policy and turned into the body axes of `--frame`.
//! * `--gnss-format rtklib`: an RTKLIB solution file (`.pos` from `rnx2rtkp` or `rtkpost`, the
//!   latitude/longitude/height form with its header; `sins_io::read_rtklib_pos`, docs/filter.md
//!   §8.23): GPST (calendar or week and seconds) or UTC (leap seconds applied) converted exactly to
//!   the IMU's `--time-base` (default `gps-week`: seconds since the start of the GPS week of the
//!   first solution); the cross-covariances and the velocity used when present; `--gnss-quality`
//!   keeps fixed solutions only, fixed and float (the default; float sigmas × `--float-sigma-scale`,
//!   default 2) or all (the others × `--other-sigma-scale`, default 5). What was read and left out
//!   is said on stderr.
//! * `--sbet`, `--smrmsg`: the trajectory (the same rows as `TRAJ.csv`) as an Applanix SBET and
//!   its sigmas as an smrmsg (binary `f64` records: docs/filter.md §8.24, `sins_io::sbet_record`);
//!   their time is the IMU's time stamp in seconds, GPS seconds of the week with the RTKLIB
//!   reader's default `--time-base gps-week`.
//! * `--events TIMES.csv` (a header whose first column is `time`, seconds in the IMU's time
//!   base; other columns carried along): the pose of a sensor at each time, interpolated on the
//!   written solution (smoothed with `--smooth`) and moved by `--event-lever-arm` (m, body axes
//!   of `--frame`) and `--event-boresight` (roll, pitch, yaw in degrees relative to the IMU's
//!   forward-right-down axes), into `--events-out` with the trajectory's and the sigmas' columns
//!   (docs/filter.md §8.25). An event outside the solution is refused with its line.
//! * `--kml`, `--geojson`: the track for a map viewer, one point a second, with the GNSS
//!   outages, the resets and the fixes marked (docs/filter.md §8.26).
//! * `--gnss-format nmea`: an NMEA 0183 log (`sins_io::read_nmea`, docs/filter.md §8.27): `GGA`
//!   fixes (checksums enforced) dated by `RMC`/`ZDA`, UTC converted with the leap seconds to
//!   `--time-base`, sigmas from `GST` or the documented default per fix quality; quality 4 (RTK
//!   fixed) counts as fixed and 5 (float) as float for `--gnss-quality`, 1–3 as the others;
//!   `--nmea-velocity` adds the `RMC`/`VTG` speed and course as a horizontal velocity.
//! * `CONFIG.json`: the filter settings (`imu`, `initial_sigma`, `lever_arm_m`,
//!   `estimate_scale_factors`, `estimate_lever_arm`, `gating_sigma`, `robust`,
//!   `adaptive_gnss_noise`, `recovery`, `covariance_interval_s`, `smoother_interval_s`,
//!   `zero_velocity`, `non_holonomic`), every key optional with a documented default
//!   (`sins_io::ConfigFile`, docs/filter.md §8.10), an unknown key or a value out of
//!   range an error naming it.
//! * `TRAJ.csv`: `navigate`'s columns then `sigma_p1_m,sigma_p2_m,sigma_p3_m,sigma_v1_mps,
//!   sigma_v2_mps,sigma_v3_mps,sigma_roll_deg,sigma_pitch_deg,sigma_heading_deg` (axes of
//!   `--frame`), one row per navigation update from the start; `STATES.csv`: biases and scale
//!   factors with their sigmas in the body axes of `--frame`, one row per GNSS epoch;
//!   `REPORT.json`: what the run did (`sins_io::IntegrationReport`, docs/filter.md §8.14).
//!
//! On stderr: the progress of both passes when stderr is a terminal, how the start was found, every reset (sustained rejection, after an outage, after
//! a long IMU gap, the heading alignment) with what it changed, the rest intervals, the counts
//! and mean NIS per measurement kind, and warnings when the data contradict the noise settings
//! or the end is not confirmed by the GNSS.
//!
//! Every float is written in its shortest round-trip form; outputs are written atomically (an
//! error or an interrupt leaves no file, a symbolic link is written through to its target), and
//! an output that names an input or another output, or an existing file that is not a regular
//! one, is refused before anything is read. The IMU log is read in passes, never held in
//! memory: memory grows with the smoother's epochs (about 15 KB per second of data), not with
//! the samples. Exit status: 0 written; 1 refused (errors name the file, the line and the
//! field, or the time); 2 bad arguments; 3 written, but its end disagrees with the last GNSS
//! fixes beyond doubt; 130 interrupted.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use sins_io::Convention;
use sins_io::CsvGaps;
use sins_io::IncrementCsvStream;
use sins_io::{AtomicFile, check_distinct, check_output_path, remove_partial_files_on_signal};
use sins_io::{
    ConfigFile, IntegrateOptions, Outputs, StartConditions, integrate_to, read_gnss_csv,
};
use sins_io::{EventOutput, SensorMount, read_event_times};
use sins_io::{NmeaOptions, QualityPolicy, RtklibOptions, TimeBase, read_nmea, read_rtklib_pos};

#[derive(Clone, Copy, ValueEnum)]
enum FrameArg {
    /// NED navigation axes, FRD body axes.
    Ned,
    /// ENU navigation axes, RFU body axes.
    Enu,
}

#[derive(Clone, Copy, ValueEnum)]
enum GnssFormat {
    /// The GNSS CSV (`time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m[,velocity]`).
    Csv,
    /// An RTKLIB solution file (`.pos`, latitude/longitude/height form).
    Rtklib,
    /// An NMEA 0183 log (GGA, RMC/ZDA, GST, VTG).
    Nmea,
}

#[derive(Clone, Copy, ValueEnum)]
enum QualityArg {
    /// Fixed solutions only (Q = 1).
    Fixed,
    /// Fixed and float (Q = 1, 2).
    Float,
    /// Every solution (Q = 1 to 7).
    All,
}

#[derive(Clone, Copy, ValueEnum)]
enum TimeBaseArg {
    /// Seconds since the start of the GPS week of the first solution.
    GpsWeek,
    /// Seconds since the GPS epoch (1980-01-06 GPST).
    Gps,
    /// POSIX seconds of UTC.
    Unix,
}

/// GNSS/INS integration (error-state Kalman filter, RTS smoother) of a log of compensated
/// increments and GNSS fixes.
#[derive(clap::Args)]
pub struct Args {
    /// The IMU log (the increments CSV in the body axes of --frame, or --imu-format).
    #[arg(long, value_name = "IMU.csv")]
    imu: PathBuf,
    /// The format of --imu; the others are read whole and turned into the body axes of --frame.
    #[arg(long, value_enum, default_value = "csv")]
    imu_format: ImuFormat,
    /// The GNSS fixes (a CSV, or an RTKLIB .pos with --gnss-format rtklib).
    #[arg(long, value_name = "GNSS.csv")]
    gnss: PathBuf,
    /// The format of --gnss.
    #[arg(long, value_enum, default_value = "csv")]
    gnss_format: GnssFormat,
    /// RTKLIB: which solutions are used.
    #[arg(long, value_enum, default_value = "float")]
    gnss_quality: QualityArg,
    /// RTKLIB: the factor on a float solution's sigmas (at least 1).
    #[arg(long, value_name = "K", default_value_t = RtklibOptions::default().float_sigma_scale,
          value_parser = sins_io::factor_at_least_one)]
    float_sigma_scale: f64,
    /// RTKLIB: the factor on the sigmas of SBAS, DGPS, single, PPP and dead-reckoning solutions.
    #[arg(long, value_name = "K", default_value_t = RtklibOptions::default().other_sigma_scale,
          value_parser = sins_io::factor_at_least_one)]
    other_sigma_scale: f64,
    /// NMEA: use the RMC/VTG speed and course as a horizontal velocity.
    #[arg(long)]
    nmea_velocity: bool,
    /// RTKLIB, NMEA: what the IMU log's time stamps count (the GNSS times are converted to it).
    #[arg(long, value_enum, default_value = "gps-week")]
    time_base: TimeBaseArg,
    /// The initial conditions at the first IMU row.
    #[arg(long, value_name = "INIT.json")]
    init: PathBuf,
    /// The filter settings.
    #[arg(long, value_name = "CONFIG.json")]
    config: PathBuf,
    /// The local-level convention of the input and output.
    #[arg(long, value_enum)]
    frame: FrameArg,
    /// Write the smoothed trajectory (forward filter and RTS smoother) instead of the forward
    /// filter's.
    #[arg(long)]
    smooth: bool,
    /// The trajectory CSV to write.
    #[arg(long, value_name = "TRAJ.csv")]
    out: PathBuf,
    /// The sensor-error states CSV to write.
    #[arg(long, value_name = "STATES.csv")]
    states: Option<PathBuf>,
    /// The trajectory as an Applanix SBET (binary, NED velocity, radians).
    #[arg(long, value_name = "OUT.sbet")]
    sbet: Option<PathBuf>,
    /// The trajectory's sigmas as an Applanix smrmsg (binary; attitude in arc minutes).
    #[arg(long, value_name = "OUT.smrmsg")]
    smrmsg: Option<PathBuf>,
    /// Event times (camera exposures, SAR pulses): the sensor's pose at each goes to
    /// --events-out.
    #[arg(long, value_name = "TIMES.csv", requires = "events_out")]
    events: Option<PathBuf>,
    /// The sensor poses at the event times.
    #[arg(long, value_name = "POSES.csv", requires = "events")]
    events_out: Option<PathBuf>,
    /// The sensor's position from the IMU (m), body axes of --frame.
    #[arg(long, value_name = "X,Y,Z", value_delimiter = ',', allow_hyphen_values = true,
          default_values_t = [0.0, 0.0, 0.0])]
    event_lever_arm: Vec<f64>,
    /// The sensor's roll, pitch, yaw relative to the IMU's forward-right-down axes (deg).
    #[arg(long, value_name = "R,P,Y", value_delimiter = ',', allow_hyphen_values = true,
          default_values_t = [0.0, 0.0, 0.0])]
    event_boresight: Vec<f64>,
    /// The track as KML (outages, resets and fixes marked).
    #[arg(long, value_name = "TRACK.kml")]
    kml: Option<PathBuf>,
    /// The track as GeoJSON (outages, resets and fixes marked).
    #[arg(long, value_name = "TRACK.geojson")]
    geojson: Option<PathBuf>,
    /// Accept gaps and irregular time steps in the IMU CSV (reported, then bridged).
    #[arg(long)]
    accept_gaps: bool,
    /// Write what the run did (counts and NIS per measurement kind, resets, rest intervals,
    /// warnings) as JSON; a directory (an existing one, or a path ending in `/`) gets
    /// `index.html` with the figures and `report.json`.
    #[arg(long, value_name = "REPORT.json|DIR/")]
    report: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
enum ImuFormat {
    /// The increments CSV (body axes of --frame), streamed.
    Csv,
    /// KF-GINS text: time, angle and velocity increments, forward-right-down.
    KfGins,
    /// A CSV of rates in deg/s and g (body axes of --frame), trapezoid per step.
    RatesDpsG,
    /// A PSINS text log (right-forward-up).
    Psins,
}

/// The IMU log: streamed from its CSV, or read whole from another format.
enum ImuInput {
    Stream(IncrementCsvStream),
    Memory(sins_io::IncrementCsv),
}

/// The log with its body axes swapped between FRD and RFU when `swap` (the permutation
/// `(x, y, z) → (y, x, −z)` is its own inverse).
fn in_frame(mut log: sins_io::IncrementCsv, swap: bool) -> sins_io::IncrementCsv {
    if swap {
        let p = |v: nalgebra::Vector3<f64>| nalgebra::Vector3::new(v.y, v.x, -v.z);
        for s in &mut log.samples {
            *s = s.with_values(p(s.gyro), p(s.accel));
        }
    }
    log
}

/// At most this many IMU irregularities are listed one by one.
const LISTED: usize = 5;

/// Runs the command.
pub fn run(args: &Args) -> Result<ExitCode, Box<dyn std::error::Error>> {
    remove_partial_files_on_signal();
    let mut outputs = vec![("--out", args.out.as_path())];
    outputs.extend(args.states.as_deref().map(|p| ("--states", p)));
    // A report directory holds the page and the JSON.
    let report_dir = args
        .report
        .as_ref()
        .filter(|p| p.is_dir() || p.as_os_str().to_string_lossy().ends_with('/'));
    let (report_json, report_html) = match (&args.report, report_dir) {
        (_, Some(dir)) => (Some(dir.join("report.json")), Some(dir.join("index.html"))),
        (Some(file), None) => (Some(file.clone()), None),
        (None, None) => (None, None),
    };
    // (The files of a report directory still to be made cannot clash with anything.)
    if report_dir.is_none_or(|d| d.is_dir()) {
        outputs.extend(report_json.as_deref().map(|p| ("--report", p)));
        outputs.extend(report_html.as_deref().map(|p| ("--report", p)));
    } else if let Some(dir) = report_dir
        && !dir
            .parent()
            .is_none_or(|p| p.as_os_str().is_empty() || p.is_dir())
    {
        return Err(format!(
            "--report: the directory of {} does not exist",
            dir.display()
        )
        .into());
    }
    outputs.extend(args.sbet.as_deref().map(|p| ("--sbet", p)));
    outputs.extend(args.smrmsg.as_deref().map(|p| ("--smrmsg", p)));
    outputs.extend(args.events_out.as_deref().map(|p| ("--events-out", p)));
    outputs.extend(args.kml.as_deref().map(|p| ("--kml", p)));
    outputs.extend(args.geojson.as_deref().map(|p| ("--geojson", p)));
    let mut inputs = vec![
        ("--imu", args.imu.as_path()),
        ("--gnss", args.gnss.as_path()),
        ("--init", args.init.as_path()),
        ("--config", args.config.as_path()),
    ];
    inputs.extend(args.events.as_deref().map(|p| ("--events", p)));
    check_distinct(&inputs, &outputs)?;
    for (flag, values) in [
        ("--event-lever-arm", &args.event_lever_arm),
        ("--event-boresight", &args.event_boresight),
    ] {
        if values.len() != 3 || values.iter().any(|v| !v.is_finite()) {
            return Err(format!("{flag}: three finite numbers, comma-separated").into());
        }
    }
    for (_, path) in &outputs {
        check_output_path(path)?;
    }
    let frame = match args.frame {
        FrameArg::Ned => Convention::Ned,
        FrameArg::Enu => Convention::Enu,
    };
    let config = ConfigFile::read(&args.config)?;
    let init = StartConditions::read(&args.init)?;
    let gnss_options = RtklibOptions {
        quality: match args.gnss_quality {
            QualityArg::Fixed => QualityPolicy::Fixed,
            QualityArg::Float => QualityPolicy::FixedFloat,
            QualityArg::All => QualityPolicy::All,
        },
        float_sigma_scale: args.float_sigma_scale,
        other_sigma_scale: args.other_sigma_scale,
        time_base: match args.time_base {
            TimeBaseArg::GpsWeek => TimeBase::GpsWeek,
            TimeBaseArg::Gps => TimeBase::Gps,
            TimeBaseArg::Unix => TimeBase::Unix,
        },
    };
    let gnss = match args.gnss_format {
        GnssFormat::Csv => read_gnss_csv(&args.gnss)?,
        GnssFormat::Rtklib => {
            let pos = read_rtklib_pos(&args.gnss, &gnss_options)?;
            eprintln!("sins integrate: {}", pos.summary());
            pos.file
        }
        GnssFormat::Nmea => {
            let log = read_nmea(
                &args.gnss,
                &NmeaOptions {
                    common: gnss_options,
                    velocity: args.nmea_velocity,
                },
            )?;
            eprintln!("sins integrate: {}", log.summary());
            log.file
        }
    };
    let gaps = if args.accept_gaps {
        CsvGaps::Accept
    } else {
        CsvGaps::Refuse
    };
    let imu = match args.imu_format {
        // Read in passes: the log is never held in memory (the smoother reads it twice).
        ImuFormat::Csv => ImuInput::Stream(IncrementCsvStream::open(&args.imu, gaps)?),
        // The other formats in memory, in the body axes of --frame.
        ImuFormat::KfGins => ImuInput::Memory(in_frame(
            sins_io::read_kf_gins_imu(&args.imu, gaps)?,
            frame == Convention::Enu,
        )),
        ImuFormat::RatesDpsG => ImuInput::Memory(sins_io::read_rates_dps_g(&args.imu, gaps)?),
        ImuFormat::Psins => {
            let log = sins_io::read_psins_imu(&args.imu)?;
            ImuInput::Memory(in_frame(
                sins_io::IncrementCsv {
                    samples: crate::convert::with_start_row(&log.samples),
                    first_interval_assumed: true,
                    nominal_interval_ns: log.header.interval_ns,
                    irregularities: Vec::new(),
                },
                frame == Convention::Ned,
            ))
        }
    };
    let (irregular, nominal_ns) = match &imu {
        ImuInput::Stream(s) => (s.irregularities().to_vec(), s.nominal_interval_ns()),
        ImuInput::Memory(m) => (m.irregularities.clone(), m.nominal_interval_ns),
    };
    for g in irregular.iter().take(LISTED) {
        eprintln!(
            "sins integrate: {}:{}: accepted {:?} (time step {} ns, nominal {} ns)",
            args.imu.display(),
            g.line,
            g.kind,
            g.step_ns,
            nominal_ns
        );
    }
    if irregular.len() > LISTED {
        eprintln!(
            "sins integrate: {}: {} more irregular time steps accepted",
            args.imu.display(),
            irregular.len() - LISTED
        );
    }
    let mut traj = AtomicFile::create(&args.out)?;
    let mut states = args.states.as_ref().map(AtomicFile::create).transpose()?;
    let mut sbet = args.sbet.as_ref().map(AtomicFile::create).transpose()?;
    let mut smrmsg = args.smrmsg.as_ref().map(AtomicFile::create).transpose()?;
    let events = args.events.as_ref().map(read_event_times).transpose()?;
    let mut events_out = args
        .events_out
        .as_ref()
        .map(AtomicFile::create)
        .transpose()?;
    let mount = SensorMount {
        lever_arm_m: [0, 1, 2].map(|k| args.event_lever_arm[k]),
        boresight_rad: [0, 1, 2].map(|k| args.event_boresight[k].to_radians()),
    };
    let t0 = std::time::Instant::now();
    // Progress on a terminal only (a log file gets the summary lines alone).
    let mut show_progress = std::io::IsTerminal::is_terminal(&std::io::stderr()).then_some(
        |pass: &'static str, fraction: f64| {
            eprint!(
                "\rsins integrate: {pass} {:5.1}%",
                100.0 * fraction.clamp(0.0, 1.0)
            );
        },
    );
    let options = IntegrateOptions {
        frame,
        smooth: args.smooth,
    };
    let outputs = Outputs {
        trajectory: &mut traj,
        states: states.as_mut().map(|s| s as &mut dyn std::io::Write),
        sbet: sbet.as_mut().map(|s| s as &mut dyn std::io::Write),
        smrmsg: smrmsg.as_mut().map(|s| s as &mut dyn std::io::Write),
        events: match (&events, events_out.as_mut()) {
            (Some(times), Some(writer)) => Some(EventOutput {
                times,
                mount,
                writer,
            }),
            _ => None,
        },
        progress: show_progress
            .as_mut()
            .map(|p| p as &mut dyn FnMut(&'static str, f64)),
    };
    let summary = match &imu {
        ImuInput::Stream(s) => integrate_to(s, &gnss, &init, &config, &options, outputs)?,
        ImuInput::Memory(m) => integrate_to(m, &gnss, &init, &config, &options, outputs)?,
    };
    if show_progress.is_some() {
        eprintln!();
    }
    if let Some(e) = &events {
        eprintln!(
            "sins integrate: {} event poses written to {}",
            e.times_ns.len(),
            args.events_out
                .as_ref()
                .map_or(String::new(), |p| p.display().to_string())
        );
    }
    for file in [states, sbet, smrmsg, events_out].into_iter().flatten() {
        file.commit()?;
    }
    traj.commit()?;
    for m in summary.messages() {
        eprintln!("sins integrate: {m}");
    }
    let warnings = summary.warnings();
    for w in &warnings {
        eprintln!("sins integrate: warning: {w}");
    }
    // The smoother does not bridge a reset of the position (docs/filter.md §8.8): name the
    // jumps it keeps.
    if args.smooth {
        for r in summary
            .resets
            .iter()
            .filter(|r| !matches!(r.reason, sins_nav::filter::ResetReason::HeadingAlignment))
        {
            eprintln!(
                "sins integrate: warning: the smoothed solution does not bridge the reset at {:.3} s (position moved {:.3} m): before it, it is the forward filter's solution with its drift and sigmas",
                r.time_ns as f64 * 1e-9,
                r.position_change_m
            );
        }
    }
    type MapWriter = fn(
        &mut dyn std::io::Write,
        &sins_io::IntegrationSummary,
        &sins_io::GnssFile,
    ) -> sins_io::Result<()>;
    for (path, write) in [
        (&args.kml, sins_io::write_kml as MapWriter),
        (&args.geojson, sins_io::write_geojson as MapWriter),
    ] {
        if let Some(path) = path {
            let mut bytes = Vec::new();
            write(&mut bytes, &summary, &gnss)?;
            sins_io::write_atomically(path, |f| std::io::Write::write_all(f, &bytes))?;
        }
    }
    if let Some(dir) = report_dir {
        // Created only now: a run refused leaves no directory behind.
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("--report: cannot create {}: {e}", dir.display()))?;
    }
    if let Some(path) = &report_json {
        let text = summary.report().to_json() + "\n";
        sins_io::write_atomically(path, |f| std::io::Write::write_all(f, text.as_bytes()))?;
    }
    if let Some(path) = &report_html {
        let page = crate::report_html::html(&summary, &gnss, args.smooth)?;
        sins_io::write_atomically(path, |f| std::io::Write::write_all(f, page.as_bytes()))?;
        eprintln!("sins integrate: report written to {}", path.display());
    }
    eprintln!(
        "sins integrate: {} rows written to {} ({}) in {:.2} s; {} GNSS epochs applied, {} rejected by the gate; mean NIS {:.3}",
        summary.rows,
        args.out.display(),
        if args.smooth { "smoothed" } else { "forward" },
        t0.elapsed().as_secs_f64(),
        summary.applied,
        summary.rejected,
        summary.mean_nis
    );
    if summary.bridged_gaps + summary.replaced_samples > 0 {
        eprintln!(
            "sins integrate: warning: {} gap(s) bridged and {} sample(s) replaced with held rates",
            summary.bridged_gaps, summary.replaced_samples
        );
    }
    if summary.end.unconfirmed() {
        // Written, but its end disagrees with the GNSS beyond doubt: say so in the status.
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}
