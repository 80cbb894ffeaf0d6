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
//!
//! Every float is written in its shortest round-trip form.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;

use sins_calib::sim::{RunTruth, SimulationConfig, derive_seed, simulate_run};
use sins_calib::{Plan, Site, WindowSelection, means_from_increments, session_file::SessionFile};
use sins_model::io::csv::write_increments_csv;
use sins_model::io::output::write_atomically;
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

fn drive(dir: &Path, truth: &ThermalTruth) -> Result<(), Failure> {
    let rate_hz = 50.0;
    let profile = MotionProfile::vehicle_route(120.0, 120.0);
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
    Ok(())
}

/// Regenerates the sample inputs shipped with the examples (deterministic; see the module docs).
#[derive(Parser)]
#[command(version)]
struct Args {
    /// The workspace root to write under (default: this workspace).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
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
        write_text(&tempcomp.join("nodes.json"), &(table.to_json() + "\n"))?;
        drive(&nav, &truth)?;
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
