//! Regenerates the small sample inputs shipped with the examples, deterministically, from the
//! docs/experiment.md §6.1 truth sensor and the trajectory generator (public APIs only):
//!
//! ```sh
//! cargo run --release -p sins-benches --bin make_examples
//! ```
//!
//! | file | what | used by |
//! |---|---|---|
//! | `sins-calib/examples/data/session.json` (+ `point0_plus_z.csv`) | a four-direction session at six chamber points, one run as an increments CSV | `calibrate` |
//! | `sins-tempcomp/examples/data/nodes.json` | the node table `calibrate` makes of it | the README's chain |
//! | `sins-nav/examples/data/drive_raw.csv` | raw increments with temperature, RFU, 50 Hz: 120 s parked, 120 s driving | the README's chain |
//! | `sins-nav/examples/data/drive.csv`, `drive_init.json` | ideal (compensated) increments of the same drive and its start | `navigate` |
//! | `sins-nav/examples/data/drive_tactical.csv` | the same drive as a tactical IMU sees it after compensation: biases 0.5 °/h and 200 µg, scale factors 200 ppm, ARW 0.003 °/√h, VRW 0.03 m/s/√h | `integrate` |
//! | `sins-nav/examples/data/drive_gnss.csv`, `drive_filter.json` | 1 Hz GNSS fixes of an antenna 1.5 m from the IMU (σ 0.05 m / 0.1 m, an outage from 170 s to 200 s) and the filter settings | `integrate` |
//!
//! Every float is written in its shortest round-trip form. `--root DIR --drive-s S --rate-hz R`
//! writes the same files under `DIR` for a longer or faster drive (the README's timing inputs).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;

use sins_calib::{Plan, Site, WindowSelection, means_from_increments};
use sins_calib::{RunTruth, SimulationConfig, derive_seed, simulate_run};
use sins_io::SessionFile;
use sins_io::positive_f64;
use sins_io::write_atomically;
use sins_io::write_increments_csv;
use sins_model::noise::{ImuNoise, NoiseSpec};
use sins_model::reference::ThermalTruth;
use sins_model::units::DEG;
use sins_model::{Celsius, IncrementSample, SensorModel, SensorTemperature};
use sins_nav::{Earth, MotionProfile, TrajectoryGenerator};

const CHAMBER_C: [f64; 6] = [-25.0, -10.0, 5.0, 20.0, 30.0, 40.0];
const SELF_HEATING_C: f64 = 12.0;

type Failure = Box<dyn std::error::Error>;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace root")
        .to_path_buf()
}

/// The first row of an increments CSV only marks the start of the window: a copy of the first
/// sample at the start time.
fn with_start_row(samples: &[IncrementSample]) -> Vec<IncrementSample> {
    let first = samples[0];
    let mut out = Vec::with_capacity(samples.len() + 1);
    out.push(IncrementSample::new(
        first.time_ns - first.interval_ns,
        first.interval_ns,
        first.gyro,
        first.accel,
        first.temperature,
    ));
    out.extend_from_slice(samples);
    out
}

fn write_csv(path: &Path, samples: &[IncrementSample], temperature: bool) -> Result<(), Failure> {
    write_atomically(path, |w| write_increments_csv(w, samples, temperature))?;
    Ok(())
}

fn write_text(path: &Path, text: &str) -> Result<(), Failure> {
    write_atomically(path, |w| std::io::Write::write_all(w, text.as_bytes()))?;
    Ok(())
}

fn session(dir: &Path, truth: &ThermalTruth) -> Result<PathBuf, Failure> {
    let site = Site::from_degrees(40.0, 0.0)?;
    let sim = SimulationConfig {
        noise: NoiseSpec::white(0.001, 5.0),
        ..SimulationConfig::default()
    };
    let plan = Plan::four_direction(10.0 * DEG, 25.0)?;
    let mut points = Vec::new();
    for (k, chamber) in CHAMBER_C.iter().enumerate() {
        let temperature_c = chamber + SELF_HEATING_C;
        let run_truth = RunTruth {
            temperature: SensorTemperature::Imu(Celsius(temperature_c)),
            ..RunTruth::default()
        };
        let mut runs = Vec::new();
        for (r, planned) in plan.runs.iter().enumerate() {
            let up = planned.run.orientation.up_axis().map_or("?", |u| u.label());
            if k == 0 && r == 2 {
                // The +z run of the first point as an increments CSV: 2 revolutions at 30 °/s.
                let run = sins_calib::Run::rotating(sins_calib::UpAxis::PlusZ, 30.0 * DEG, 2.0)?;
                let samples =
                    simulate_run(&run, &site, truth, &sim, &run_truth, derive_seed(7, 99))?;
                write_csv(
                    &dir.join("point0_plus_z.csv"),
                    &with_start_row(&samples),
                    true,
                )?;
                runs.push(serde_json::json!({
                    "up_axis": up, "table_rate_deg_s": 30.0, "increments_csv": "point0_plus_z.csv"
                }));
                continue;
            }
            let samples = simulate_run(
                &planned.run,
                &site,
                truth,
                &sim,
                &run_truth,
                derive_seed(7, (k * 10 + r) as u64),
            )?;
            let means = means_from_increments(
                &planned.run.label(),
                &samples,
                WindowSelection::for_run(&planned.run),
            )?
            .means;
            runs.push(serde_json::json!({
                "up_axis": up,
                "table_rate_deg_s": planned.run.table_rate_rad_s / DEG,
                "duration_s": means.duration_s,
                "gyro_mean_rad_s": means.gyro_mean_rad_s,
                "accel_mean_mps2": means.accel_mean_mps2,
            }));
        }
        points.push(serde_json::json!({"temperature_c": temperature_c, "runs": runs}));
    }
    let session = serde_json::json!({
        "site": {"latitude_deg": 40.0, "height_m": 0.0},
        "points": points,
    });
    let path = dir.join("session.json");
    write_text(&path, &(serde_json::to_string_pretty(&session)? + "\n"))?;
    Ok(path)
}

fn drive(dir: &Path, truth: &ThermalTruth, drive: &DriveArgs) -> Result<(), Failure> {
    if !(drive.drive_s.is_finite() && (0.0..=86_400.0).contains(&drive.drive_s)) {
        return Err(format!("--drive-s must be in [0, 86400], got {}", drive.drive_s).into());
    }
    let rate_hz = drive.rate_hz;
    let profile = MotionProfile::vehicle_route(120.0, drive.drive_s);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), rate_hz)?;
    let start = generator.initial_state();
    let generated: Vec<_> = generator.collect();
    let ideal: Vec<IncrementSample> = generated.iter().map(|g| g.imu).collect();
    write_csv(&dir.join("drive.csv"), &with_start_row(&ideal), false)?;
    let e = start.euler();
    let init = serde_json::json!({
        "time_s": 0.0,
        "lat_deg": start.lat_rad() / DEG,
        "lon_deg": start.lon_rad() / DEG,
        "h_m": start.height_m(),
        "vel_mps": [0.0, 0.0, 0.0],
        "roll_deg": e.roll_rad / DEG,
        "pitch_deg": e.pitch_rad / DEG,
        "heading_deg": e.heading_rad / DEG,
    });
    write_text(
        &dir.join("drive_init.json"),
        &(serde_json::to_string_pretty(&init)? + "\n"),
    )?;
    let mut noise = ImuNoise::new(&NoiseSpec::white(0.001, 5.0), 2026)?;
    let raw: Vec<IncrementSample> = ideal
        .iter()
        .map(|s| {
            let t = s.time_ns as f64 * 1e-9;
            let temperature = 20.0 + 12.0 * (1.0 - (-t / 1200.0).exp());
            let mut r =
                truth.forward(&s.with_temperature(SensorTemperature::Imu(Celsius(temperature))));
            noise.add_to(&mut r);
            r
        })
        .collect();
    write_csv(&dir.join("drive_raw.csv"), &with_start_row(&raw), true)?;
    tactical_drive(dir, &generated)?;
    Ok(())
}

/// The drive through a tactical IMU's residual errors, and GNSS fixes of an antenna on a lever
/// arm, for `integrate`.
fn tactical_drive(dir: &Path, generated: &[sins_nav::GeneratedSample]) -> Result<(), Failure> {
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use sins_model::units::{DEG_PER_H, MICRO_G, PPM};
    let gyro_bias = Vector3::new(0.5, -0.3, 0.4) * DEG_PER_H;
    let accel_bias = Vector3::new(150.0, -100.0, 200.0) * MICRO_G;
    let gyro_scale = Vector3::new(200.0, -150.0, 100.0) * PPM;
    let accel_scale = Vector3::new(-100.0, 200.0, 150.0) * PPM;
    // 0.03 m/s/√h = 5e-4 (m/s²)/√Hz.
    let mut noise = ImuNoise::new(
        &NoiseSpec::white(0.003, 5e-4 / sins_model::units::MICRO_G),
        2027,
    )?;
    let one = Vector3::repeat(1.0);
    let tactical: Vec<IncrementSample> = generated
        .iter()
        .map(|g| {
            let s = g.imu;
            let dt = s.interval_s();
            let mut r = s.with_values(
                (one + gyro_scale).component_mul(&s.gyro) + gyro_bias * dt,
                (one + accel_scale).component_mul(&s.accel) + accel_bias * dt,
            );
            noise.add_to(&mut r);
            r
        })
        .collect();
    write_csv(
        &dir.join("drive_tactical.csv"),
        &with_start_row(&tactical),
        false,
    )?;
    let lever = Vector3::new(0.0, 1.2, 0.9); // RFU: 1.2 m forward, 0.9 m up
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2028);
    let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
    let earth = Earth::wgs84();
    let mut csv = String::from("time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m\n");
    let mut buffer = zmij::Buffer::new();
    let mut push = |csv: &mut String, x: f64| {
        csv.push(',');
        csv.push_str(buffer.format(x));
    };
    for g in generated
        .iter()
        .filter(|g| g.truth.time_ns() % 1_000_000_000 == 0)
    {
        let t = g.truth.time_ns() / 1_000_000_000;
        if (170..200).contains(&t) {
            continue; // an outage
        }
        let truth = &g.truth;
        let q = earth.quantities(truth.lat_rad(), truth.height_m(), &Vector3::zeros());
        let enu = truth.attitude_enu().dcm() * lever
            + Vector3::new(0.05 * normal(), 0.05 * normal(), 0.1 * normal());
        csv.push_str(&t.to_string());
        push(
            &mut csv,
            (truth.lat_rad() + enu.y / (q.r_m + truth.height_m())) / DEG,
        );
        push(
            &mut csv,
            (truth.lon_rad() + enu.x / ((q.r_n + truth.height_m()) * truth.lat_rad().cos())) / DEG,
        );
        push(&mut csv, truth.height_m() + enu.z);
        for s in [0.05, 0.05, 0.1] {
            push(&mut csv, s);
        }
        csv.push('\n');
    }
    write_text(&dir.join("drive_gnss.csv"), &csv)?;
    let config = serde_json::json!({
        "imu": {"arw_deg_per_sqrt_h": 0.003, "vrw_mps_per_sqrt_h": 0.03,
                "gyro_bias_sigma_deg_per_h": 0.027, "gyro_bias_tau_s": 3600,
                "accel_bias_sigma_ug": 15, "accel_bias_tau_s": 3600,
                "gyro_scale_sigma_ppm": 300, "accel_scale_sigma_ppm": 300},
        "initial_sigma": {"position_m": [1, 1, 2], "velocity_mps": [0.1, 0.1, 0.1],
                          "attitude_deg": [0.1, 0.1, 1.0], "gyro_bias_deg_per_h": [1, 1, 1],
                          "accel_bias_ug": [300, 300, 300], "gyro_scale_ppm": [300, 300, 300],
                          "accel_scale_ppm": [300, 300, 300]},
        "lever_arm_m": [0.0, 1.2, 0.9], "estimate_scale_factors": true, "gating_sigma": 5.0
    });
    write_text(
        &dir.join("drive_filter.json"),
        &(serde_json::to_string_pretty(&config)? + "\n"),
    )?;
    Ok(())
}

/// Regenerates the sample inputs shipped with the examples (deterministic; see the module docs).
#[derive(Parser)]
#[command(version)]
struct Args {
    /// The workspace root to write under (default: this workspace).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    #[command(flatten)]
    drive: DriveArgs,
}

/// The drives' length and rate (the defaults are the shipped files; longer ones, written under
/// another `--root`, are the timing inputs quoted in the README:
/// `--root /tmp/long --drive-s 1680 --rate-hz 200` gives 1800 s at 200 Hz).
#[derive(clap::Args)]
struct DriveArgs {
    /// Driving time after the 120 s parked \[s\].
    #[arg(long, default_value_t = 120.0, value_parser = positive_f64)]
    drive_s: f64,
    /// IMU rate \[Hz\].
    #[arg(long, default_value_t = 50.0, value_parser = positive_f64)]
    rate_hz: f64,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let run = || -> Result<(), Failure> {
        let root = args.root.clone().unwrap_or_else(root);
        let truth = ThermalTruth::new(2.0);
        let calib = root.join("sins-calib/examples/data");
        let tempcomp = root.join("sins-tempcomp/examples/data");
        let nav = root.join("sins-nav/examples/data");
        for d in [&calib, &tempcomp, &nav] {
            std::fs::create_dir_all(d)?;
        }
        let session_path = session(&calib, &truth)?;
        let table = SessionFile::read(&session_path)?.calibrate(&calib)?;
        write_text(
            &tempcomp.join("nodes.json"),
            &(sins_io::node_table_json(&table) + "\n"),
        )?;
        drive(&nav, &truth, &args.drive)?;
        eprintln!(
            "make_examples: sample inputs written under {}",
            root.display()
        );
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("make_examples: {e}");
            ExitCode::FAILURE
        }
    }
}
