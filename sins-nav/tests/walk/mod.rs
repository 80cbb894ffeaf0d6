//! The real walk of `tests/data/walk0827` (its README): read, converted to increments and GNSS
//! epochs, run through the integration engine, and judged against the RTK fixes.
#![allow(dead_code)]

use nalgebra::Vector3;
use sins_io::Convention;
use sins_io::{
    ConfigFile, GnssFile, IntegrateOptions, IntegrationSummary, StartConditions, integrate,
};
use sins_model::IncrementSample;
use sins_model::units::{DEG, STANDARD_GRAVITY as G};
use sins_nav::filter::{GnssEpoch, GnssVelocity};

// Relative to the workspace, so that sins-cli's tests share the helper and the data.
const DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../sins-nav/tests/data/walk0827"
);
const GPS_UTC_S: i64 = 315_964_800;
const WEEK_S: i64 = 604_800;

/// The walk: increments (IMU axes as RFU) and the RTK fixes, times in seconds of the GPS week.
pub struct Walk {
    pub samples: Vec<IncrementSample>,
    pub gnss: GnssFile,
}

/// Seconds of the GPS week, in nanoseconds, of a calendar GPST date and time.
fn gps_week_ns(date: &str, time: &str) -> i64 {
    let d: Vec<i64> = date.split('/').map(|x| x.parse().unwrap()).collect();
    let (y, m, day) = (d[0], d[1], d[2]);
    // Days from the civil date (proleptic Gregorian) to 1970-01-01.
    let (y2, m2) = if m <= 2 { (y - 1, m + 9) } else { (y, m - 3) };
    let era = y2.div_euclid(400);
    let yoe = y2 - era * 400;
    let doy = (153 * m2 + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    let t: Vec<&str> = time.split(':').collect();
    let secs = t[2].parse::<f64>().unwrap();
    let whole = secs.floor() as i64;
    let frac_ns = ((secs - secs.floor()) * 1e9).round() as i64;
    let gps_s = days * 86_400
        + t[0].parse::<i64>().unwrap() * 3600
        + t[1].parse::<i64>().unwrap() * 60
        + whole
        - GPS_UTC_S;
    gps_s.rem_euclid(WEEK_S) * 1_000_000_000 + frac_ns
}

impl Walk {
    pub fn load() -> Self {
        let tag = std::fs::read(format!("{DIR}/imu_1730.csv.tag")).unwrap();
        let time_t = u32::from_le_bytes(tag[64..68].try_into().unwrap()) as i64;
        let frac = f64::from_le_bytes(tag[68..76].try_into().unwrap());
        let start_ns = (time_t - GPS_UTC_S).rem_euclid(WEEK_S) * 1_000_000_000
            + (frac * 1e6).round() as i64 * 1_000;
        let text = std::fs::read_to_string(format!("{DIR}/imu_1730.csv")).unwrap();
        let rows: Vec<[f64; 7]> = text
            .lines()
            .filter_map(|l| {
                // The cut first line (and any other cut one) has fewer fields or an empty one.
                let f: Vec<f64> = l
                    .split(',')
                    .map(|x| x.trim().parse())
                    .collect::<Result<_, _>>()
                    .ok()?;
                (f.len() == 7).then(|| [f[0], f[1], f[2], f[3], f[4], f[5], f[6]])
            })
            .collect();
        let c0 = rows[0][6];
        let mut samples = Vec::with_capacity(rows.len());
        let mut previous: Option<(i64, [f64; 7])> = None;
        for r in &rows {
            let t = start_ns + ((r[6] - c0) as i64) * 1_000_000;
            if let Some((tp, p)) = previous {
                let dt = (t - tp) as f64 * 1e-9;
                let mean = |i: usize| 0.5 * (r[i] + p[i]) * dt;
                samples.push(IncrementSample::new(
                    t,
                    t - tp,
                    Vector3::new(mean(3), mean(4), mean(5)) * DEG,
                    Vector3::new(mean(0), mean(1), mean(2)) * G,
                    Default::default(),
                ));
            } else {
                // The first row: its interval is not in the file.
                samples.push(IncrementSample::new(
                    t,
                    6_000_000,
                    Vector3::new(r[3], r[4], r[5]) * DEG * 0.006,
                    Vector3::new(r[0], r[1], r[2]) * G * 0.006,
                    Default::default(),
                ));
            }
            previous = Some((t, *r));
        }
        let pos = std::fs::read_to_string(format!("{DIR}/gnss_1730_sf.pos")).unwrap();
        let mut epochs = Vec::new();
        let mut lines = Vec::new();
        for (k, l) in pos.lines().enumerate() {
            if l.starts_with('%') {
                continue;
            }
            let f: Vec<&str> = l.split_whitespace().collect();
            let v: Vec<f64> = f[2..].iter().map(|x| x.parse().unwrap()).collect();
            epochs.push(GnssEpoch {
                time_ns: gps_week_ns(f[0], f[1]),
                lat_rad: v[0] * DEG,
                lon_rad: v[1] * DEG,
                height_m: v[2],
                // RTKLIB's columns are north, east, up.
                sigma_enu_m: [v[6], v[5], v[7]],
                cross_covariance_m2: [0.0; 3],
                velocity: Some(GnssVelocity {
                    enu_mps: [v[14], v[13], v[15]],
                    sigma_enu_mps: [v[17], v[16], v[18]],
                    cross_covariance_m2ps2: [0.0; 3],
                }),
            });
            lines.push(k + 1);
        }
        Self {
            samples,
            gnss: GnssFile {
                source_name: "gnss_1730_sf.pos".into(),
                epochs,
                lines,
            },
        }
    }

    /// The IMU's datasheet noise times four (the recording project's tuning), biases as slow
    /// Gauss-Markov processes, no scale-factor states; everything else the defaults.
    pub fn config() -> ConfigFile {
        ConfigFile::from_json(
            r#"{"imu": {"arw_deg_per_sqrt_h": 0.912, "vrw_mps_per_sqrt_h": 0.165,
                "gyro_bias_sigma_deg_per_h": 50, "gyro_bias_tau_s": 300,
                "accel_bias_sigma_ug": 2000, "accel_bias_tau_s": 300},
              "initial_sigma": {"position_m": [0.05, 0.05, 0.1], "velocity_mps": [0.05, 0.05, 0.1],
                "attitude_deg": [2, 2, 10], "gyro_bias_deg_per_h": [720, 720, 720],
                "accel_bias_ug": [20000, 20000, 20000]},
              "estimate_scale_factors": false}"#,
            "walk.json",
        )
        .unwrap()
    }
}

/// A trajectory row: time and position \[rad, rad, m\], horizontal sigmas \[m\].
pub struct Row {
    pub time_ns: i64,
    pub lat_rad: f64,
    pub lon_rad: f64,
    pub sigma_h_m: f64,
}

/// The result of a run.
pub struct WalkRun {
    pub summary: IntegrationSummary,
    pub rows: Vec<Row>,
}

/// Runs the engine on the walk (ENU) with the fixes `gnss`, from `start`.
pub fn run(
    walk: &Walk,
    gnss: &GnssFile,
    start: &StartConditions,
    config: &ConfigFile,
    smooth: bool,
) -> Result<WalkRun, sins_io::Error> {
    let mut out = Vec::new();
    let summary = integrate(
        walk.samples.as_slice(),
        gnss,
        start,
        config,
        &IntegrateOptions {
            frame: Convention::Enu,
            smooth,
        },
        &mut out,
        None,
    )?;
    let text = String::from_utf8(out).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            Row {
                time_ns: (f[0] * 1e9).round() as i64,
                lat_rad: f[1] * DEG,
                lon_rad: f[2] * DEG,
                sigma_h_m: f[10].hypot(f[11]),
            }
        })
        .collect();
    Ok(WalkRun { summary, rows })
}

/// Horizontal errors and sigmas \[m\] of the trajectory at the fixes of `reference` whose times
/// fall in `[from_s, to_s)` (linear interpolation between rows).
pub fn errors(run: &WalkRun, reference: &GnssFile, from_s: f64, to_s: f64) -> Vec<(f64, f64)> {
    let r = 6_378_137.0;
    let mut out = Vec::new();
    for e in &reference.epochs {
        let t = e.time_ns as f64 * 1e-9;
        if t < from_s || t >= to_s {
            continue;
        }
        let k = run.rows.partition_point(|row| row.time_ns < e.time_ns);
        if k == 0 || k >= run.rows.len() {
            continue;
        }
        let (a, b) = (&run.rows[k - 1], &run.rows[k]);
        let u = (e.time_ns - a.time_ns) as f64 / (b.time_ns - a.time_ns) as f64;
        let lat = a.lat_rad + u * (b.lat_rad - a.lat_rad);
        let lon = a.lon_rad + u * (b.lon_rad - a.lon_rad);
        let dn = (lat - e.lat_rad) * r;
        let de = (lon - e.lon_rad) * r * e.lat_rad.cos();
        out.push((dn.hypot(de), a.sigma_h_m));
    }
    out
}

/// RMS of the first components.
pub fn rms(v: &[(f64, f64)]) -> f64 {
    (v.iter().map(|x| x.0 * x.0).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// The first and last fix times \[s\].
pub fn span_s(gnss: &GnssFile) -> (f64, f64) {
    (
        gnss.epochs[0].time_ns as f64 * 1e-9,
        gnss.epochs.last().unwrap().time_ns as f64 * 1e-9,
    )
}

/// The fixes outside `[from_s, to_s)`.
pub fn without(gnss: &GnssFile, from_s: f64, to_s: f64) -> GnssFile {
    let keep: Vec<usize> = (0..gnss.epochs.len())
        .filter(|&k| {
            let t = gnss.epochs[k].time_ns as f64 * 1e-9;
            t < from_s || t >= to_s
        })
        .collect();
    GnssFile {
        source_name: gnss.source_name.clone(),
        epochs: keep.iter().map(|&k| gnss.epochs[k]).collect(),
        lines: keep.iter().map(|&k| gnss.lines[k]).collect(),
    }
}
