//! The paper's experiment in simulation (docs/calibration.md §5.4, §6): calibrate at six temperatures, build the
//! temperature models, align and navigate a warming sensor, compare position errors.
//!
//! Pipeline, per Monte Carlo seed (common random numbers, docs/experiment.md §6.6: every method sees the same
//! noise, drawn before and independently of any method-specific branch):
//!
//! 1. **Truth sensor** (docs/experiment.md §6.1): [`ThermalTruth`] with nonlinearity `nl`, white noise ARW and
//!    VRW.
//! 2. **Calibration** (§6.2): at each chamber point −25, −10, 5, 20, 30, 40 °C the sensor sits
//!    at chamber + 12 °C; the four-direction plan (10 °/s, 25 revolutions per direction) and the
//!    24-point hybrid (150 s per static position, rate test of 17 revolutions) are simulated
//!    sample by sample at 100 Hz through `sins-calib` and solved, giving two node tables.
//! 3. **Temperature models** (§6.3): each table feeds linear, piecewise-linear, cubic least
//!    squares, RBF and PCHIP models (`sins-tempcomp`); "truth" compensates with the true curves.
//! 4. **Runs** (§6.4): the vehicle route and the parked variant, generated once by `sins-nav`
//!    (ideal increments), corrupted by the truth sensor at `T(t) = 20 + 12(1 − e^{−t/1200 s})`
//!    with the seed's noise, compensated by each method, coarse-aligned over the first 300 s
//!    (§4.6), then navigated 3600 s with height held.
//! 5. **Errors** (§4.7): latitude, longitude and position error in nmi at the end, and the
//!    largest position error over the run.

use std::collections::BTreeMap;
use std::fmt;

use serde::Serialize;
use sins_calib::{
    Knowledge, Plan, PointMeans, Site, SolveOptions, TimeAssumptions, WindowSelection,
    calibrate_session, means_from_increments,
};
use sins_calib::{RunTruth, SimulationConfig, derive_seed, simulate_run};
use sins_model::frames::Rfu;
use sins_model::noise::{ImuNoise, NoiseSpec};
use sins_model::reference::ThermalTruth;
use sins_model::units::DEG;
use sins_model::{
    BodySample, Celsius, Compensator, EnuRfu, IncrementSample, Inverse, SensorModel,
    SensorTemperature,
};
use sins_nav::{
    Algorithm, AnalyticAligner, CompensatedNavigator, Config, Earth, ErrorTrack, GeneratedSample,
    MotionLimits, MotionProfile, NavState, Navigator, Position, Strapdown, TrajectoryGenerator,
    VerticalChannel,
};
use sins_tempcomp::{CloseNodes, ModelSpec, NodeTable, OutOfRange, ParameterSet};

/// The chamber set points of the paper \[°C\].
pub const CHAMBER_C: [f64; 6] = [-25.0, -10.0, 5.0, 20.0, 30.0, 40.0];
/// Self-heating: sensor temperature above the chamber at steady state \[°C\] (docs/experiment.md §6.2).
pub const SELF_HEATING_C: f64 = 12.0;

/// Everything the experiment can be told.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ExperimentConfig {
    /// Number of Monte Carlo seeds.
    pub seeds: u64,
    /// The first seed.
    pub first_seed: u64,
    /// Nonlinearity factor of the truth curves (2 = docs/experiment.md §6.1).
    pub nl: f64,
    /// Sensor noise on (calibration and runs).
    pub noise: bool,
    /// Gyro ARW \[deg/√h\].
    pub arw_deg_per_sqrt_h: f64,
    /// Accelerometer VRW \[µg/√Hz\].
    pub vrw_ug_per_sqrt_hz: f64,
    /// IMU rate of the navigation runs \[Hz\].
    pub imu_rate_hz: f64,
    /// Parked time before driving, the alignment window \[s\].
    pub static_s: f64,
    /// Navigation time after the alignment \[s\].
    pub navigate_s: f64,
    /// Revolutions per direction of the four-direction plan (at 10 °/s).
    pub four_direction_revolutions: f64,
    /// Duration of each static position of the 24-point plan \[s\].
    pub hybrid_static_s: f64,
    /// Revolutions of each rate-test run of the 24-point plan.
    pub hybrid_rate_revolutions: f64,
    /// Sample rate of the calibration data \[Hz\].
    pub calibration_rate_hz: f64,
    /// Spacing of the recorded error series (for the plots) \[s\].
    pub record_every_s: f64,
    /// Worker threads.
    pub threads: usize,
}

impl Default for ExperimentConfig {
    /// docs/experiment.md §6: 5 seeds, NL = 2, ARW 0.001 °/√h, VRW 5 µg/√Hz, 100 Hz, 300 s + 3600 s, full plans.
    fn default() -> Self {
        Self {
            seeds: 5,
            first_seed: 1,
            nl: 2.0,
            noise: true,
            arw_deg_per_sqrt_h: 0.001,
            vrw_ug_per_sqrt_hz: 5.0,
            imu_rate_hz: 100.0,
            static_s: 300.0,
            navigate_s: 3600.0,
            four_direction_revolutions: 25.0,
            hybrid_static_s: 150.0,
            hybrid_rate_revolutions: 17.0,
            calibration_rate_hz: 100.0,
            record_every_s: 10.0,
            threads: 2,
        }
    }
}

impl ExperimentConfig {
    /// Checks that the durations and rates make a run (at least 20 samples to align, a positive
    /// navigation time, at least one seed and thread).
    pub fn validate(&self) -> Result<(), String> {
        let ok = self.seeds >= 1
            && self.threads >= 1
            && self.nl.is_finite()
            && self.imu_rate_hz.is_finite()
            && self.imu_rate_hz > 0.0
            && self.static_s * self.imu_rate_hz >= 20.0
            && self.navigate_s.is_finite()
            && self.navigate_s > 0.0
            && self.calibration_rate_hz.is_finite()
            && self.calibration_rate_hz > 0.0;
        if ok {
            Ok(())
        } else {
            Err(format!("invalid experiment configuration: {self:?}"))
        }
    }

    fn noise_spec(&self) -> NoiseSpec {
        if self.noise {
            NoiseSpec::white(self.arw_deg_per_sqrt_h, self.vrw_ug_per_sqrt_hz)
        } else {
            NoiseSpec::default()
        }
    }
}

/// The two runs of the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// The docs/experiment.md §6.4 vehicle route.
    Vehicle,
    /// Parked for the whole run.
    Static,
}

impl ScenarioKind {
    /// Both, in report order.
    pub const ALL: [ScenarioKind; 2] = [ScenarioKind::Vehicle, ScenarioKind::Static];

    /// `"vehicle"` or `"static"`.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::Vehicle => "vehicle",
            ScenarioKind::Static => "static",
        }
    }
}

impl fmt::Display for ScenarioKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The two calibration plans compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanKind {
    /// The paper's four-direction rotation plan.
    FourDirection,
    /// The 24-point dynamic-static hybrid.
    Hybrid24,
}

impl PlanKind {
    /// Both, in report order.
    pub const ALL: [PlanKind; 2] = [PlanKind::FourDirection, PlanKind::Hybrid24];

    /// `"four_direction"` or `"hybrid24"`.
    pub fn name(self) -> &'static str {
        match self {
            PlanKind::FourDirection => "four_direction",
            PlanKind::Hybrid24 => "hybrid24",
        }
    }
}

impl fmt::Display for PlanKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How the runs are compensated: one of the temperature models, or the true curves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Compensation {
    /// A temperature model fitted on the plan's node table.
    Model(ModelSpec),
    /// The true curves of the simulated sensor (the noise floor).
    Truth,
}

impl Compensation {
    /// The five models, then the truth.
    pub const ALL: [Compensation; 6] = [
        Compensation::Model(ModelSpec::ALL[0]),
        Compensation::Model(ModelSpec::ALL[1]),
        Compensation::Model(ModelSpec::ALL[2]),
        Compensation::Model(ModelSpec::ALL[3]),
        Compensation::Model(ModelSpec::ALL[4]),
        Compensation::Truth,
    ];

    /// `linear`, `pwl`, `poly`, `rbf`, `pchip` or `truth`.
    pub fn name(self) -> &'static str {
        match self {
            Compensation::Model(spec) => spec.name(),
            Compensation::Truth => "truth",
        }
    }
}

/// One case of the experiment: a plan and a compensation, written `"<plan>+<model>"` in reports
/// and JSON (for example `"four_direction+pwl"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CaseKey {
    /// The calibration plan.
    pub plan: PlanKind,
    /// The compensation.
    pub compensation: Compensation,
}

impl CaseKey {
    /// The case of `plan` with `compensation`.
    pub fn new(plan: PlanKind, compensation: Compensation) -> Self {
        Self { plan, compensation }
    }

    /// The case of `plan` with the temperature model `spec`.
    pub fn model(plan: PlanKind, spec: ModelSpec) -> Self {
        Self::new(plan, Compensation::Model(spec))
    }
}

impl fmt::Display for CaseKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}+{}", self.plan, self.compensation.name())
    }
}

impl Serialize for CaseKey {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// The errors of one method in one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RunErrors {
    /// |north error| at the end \[nmi\].
    pub lat_nmi: f64,
    /// |east error| at the end \[nmi\].
    pub lon_nmi: f64,
    /// Horizontal error at the end \[nmi\].
    pub pos_nmi: f64,
    /// Largest horizontal error over the run \[nmi\].
    pub max_pos_nmi: f64,
    /// Signed north error at the end \[m\].
    pub north_m: f64,
    /// Signed east error at the end \[m\].
    pub east_m: f64,
}

impl RunErrors {
    fn from_track(t: &ErrorTrack) -> Self {
        Self {
            lat_nmi: t.last.north_nmi(),
            lon_nmi: t.last.east_nmi(),
            pos_nmi: t.last.horizontal_nmi(),
            max_pos_nmi: t.max_horizontal_nmi(),
            north_m: t.last.north_m,
            east_m: t.last.east_m,
        }
    }

    /// The mean over runs.
    pub fn mean(runs: &[RunErrors]) -> Self {
        let n = runs.len().max(1) as f64;
        let sum = |f: fn(&RunErrors) -> f64| runs.iter().map(f).sum::<f64>() / n;
        Self {
            lat_nmi: sum(|r| r.lat_nmi),
            lon_nmi: sum(|r| r.lon_nmi),
            pos_nmi: sum(|r| r.pos_nmi),
            max_pos_nmi: sum(|r| r.max_pos_nmi),
            north_m: sum(|r| r.north_m),
            east_m: sum(|r| r.east_m),
        }
    }
}

/// Per scenario and case: a value.
pub type ByScenario<T> = BTreeMap<ScenarioKind, BTreeMap<CaseKey, T>>;

/// A horizontal-error time series: `(time after alignment \[s\], error \[nmi\])`.
pub type ErrorSeries = Vec<(f64, f64)>;

/// The calibrated node tables of one seed.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedCalibration {
    /// `(plan, node table)`.
    pub tables: Vec<(PlanKind, NodeTable)>,
}

/// Everything one seed produced.
#[derive(Clone, Debug)]
pub struct SeedResult {
    /// The seed.
    pub seed: u64,
    /// The node tables.
    pub calibration: SeedCalibration,
    /// Per scenario and case: errors.
    pub errors: ByScenario<RunErrors>,
    /// Horizontal error series \[nmi\] per scenario and method (every `record_every_s`).
    pub series: ByScenario<ErrorSeries>,
}

/// The whole experiment's results.
#[derive(Clone, Debug)]
pub struct ExperimentResult {
    /// The configuration used.
    pub config: ExperimentConfig,
    /// One entry per seed, in seed order.
    pub seeds: Vec<SeedResult>,
    /// Calibration time per temperature point of each plan \[h\] (without soak).
    pub plan_hours: [(PlanKind, f64); 2],
}

impl ExperimentResult {
    /// The seed mean per scenario and case.
    pub fn means(&self) -> ByScenario<RunErrors> {
        let mut out: ByScenario<RunErrors> = BTreeMap::new();
        let Some(first) = self.seeds.first() else {
            return out;
        };
        for (scenario, cases) in &first.errors {
            for key in cases.keys() {
                let runs: Vec<RunErrors> =
                    self.seeds.iter().map(|s| s.errors[scenario][key]).collect();
                out.entry(*scenario)
                    .or_default()
                    .insert(*key, RunErrors::mean(&runs));
            }
        }
        out
    }
}

/// The sensor temperature of the runs at `t_s` after power-on \[°C\].
pub fn run_temperature_c(t_s: f64) -> f64 {
    20.0 + 12.0 * (1.0 - (-t_s / 1200.0).exp())
}

/// The plans of the experiment.
pub fn plans(config: &ExperimentConfig) -> sins_calib::Result<[(PlanKind, Plan); 2]> {
    let rate = 10.0 * DEG;
    Ok([
        (
            PlanKind::FourDirection,
            Plan::four_direction(rate, config.four_direction_revolutions)?,
        ),
        (
            PlanKind::Hybrid24,
            Plan::hybrid_24(
                config.hybrid_static_s,
                0.0,
                rate,
                config.hybrid_rate_revolutions,
            )?,
        ),
    ])
}

/// Calibrates one seed's sensor at the six chamber points with both plans.
pub fn calibrate(
    config: &ExperimentConfig,
    truth: &ThermalTruth,
    seed: u64,
) -> Result<SeedCalibration, Box<dyn std::error::Error + Send + Sync>> {
    let site = Site::from_degrees(40.0, 0.0)?;
    let sim = SimulationConfig {
        sample_rate_hz: config.calibration_rate_hz,
        noise: config.noise_spec(),
        ..SimulationConfig::default()
    };
    let mut tables = Vec::with_capacity(2);
    for (p, (name, plan)) in plans(config)?.iter().enumerate() {
        let mut points = Vec::with_capacity(CHAMBER_C.len());
        for (k, chamber) in CHAMBER_C.iter().enumerate() {
            let temperature = SensorTemperature::Imu(Celsius(chamber + SELF_HEATING_C));
            let means = plan
                .runs
                .iter()
                .enumerate()
                .map(|(r, planned)| {
                    let stream = ((p * 10 + k) * 100 + r) as u64;
                    let samples = simulate_run(
                        &planned.run,
                        &site,
                        truth,
                        &sim,
                        &RunTruth {
                            temperature,
                            ..RunTruth::default()
                        },
                        derive_seed(seed, stream),
                    )?;
                    let selection = WindowSelection::for_run(&planned.run);
                    Ok(means_from_increments(&planned.run.label(), &samples, selection)?.means)
                })
                .collect::<sins_calib::Result<Vec<_>>>()?;
            points.push(PointMeans {
                means,
                temperature_c: None,
            });
        }
        let nodes = calibrate_session(
            plan,
            &points,
            &site,
            &Knowledge::default(),
            &SolveOptions::default(),
        )?;
        tables.push((
            *name,
            NodeTable::new(
                &nodes.temperature_nodes(),
                ParameterSet::PAPER,
                CloseNodes::Merge,
            )?,
        ));
    }
    Ok(SeedCalibration { tables })
}

/// One scenario's ideal data, shared by every seed and method.
pub struct Scenario {
    /// Which one.
    pub kind: ScenarioKind,
    /// The true state at time 0.
    pub start: NavState,
    /// Ideal increments and truth at every sample.
    pub samples: Vec<GeneratedSample>,
}

/// Generates the vehicle and static scenarios.
pub fn scenarios(config: &ExperimentConfig) -> Result<[Scenario; 2], sins_nav::Error> {
    let earth = Earth::wgs84();
    let make = |kind, profile: MotionProfile| -> Result<Scenario, sins_nav::Error> {
        let mut generator = TrajectoryGenerator::new(&profile, earth, config.imu_rate_hz)?;
        let start = generator.initial_state();
        Ok(Scenario {
            kind,
            start,
            samples: generator.collect(),
        })
    };
    Ok([
        make(
            ScenarioKind::Vehicle,
            MotionProfile::vehicle_route(config.static_s, config.navigate_s),
        )?,
        make(
            ScenarioKind::Static,
            MotionProfile::parked(config.static_s + config.navigate_s),
        )?,
    ])
}

/// The raw samples of a scenario for one seed: the truth sensor at the run temperature plus the
/// seed's noise (drawn once, used by every method; `stream` selects the noise stream).
pub fn raw_samples(
    config: &ExperimentConfig,
    truth: &ThermalTruth,
    scenario: &Scenario,
    seed: u64,
    stream: u64,
) -> Result<Vec<IncrementSample>, sins_model::Error> {
    let mut noise = ImuNoise::new(&config.noise_spec(), derive_seed(seed, stream))?;
    Ok(scenario
        .samples
        .iter()
        .map(|g| {
            let mid_s = (g.imu.time_ns as f64 - 0.5 * g.imu.interval_ns as f64) * 1e-9;
            let ideal = g
                .imu
                .with_temperature(SensorTemperature::Imu(Celsius(run_temperature_c(mid_s))));
            let mut raw = truth.forward(&ideal);
            noise.add_to(&mut raw);
            raw
        })
        .collect())
}

/// Aligns over the static window (analytic coarse alignment on compensated samples) and
/// navigates the rest through the real-time chain; returns the error track.
pub fn navigate<C: Compensator>(
    config: &ExperimentConfig,
    scenario: &Scenario,
    raw: &[IncrementSample],
    mut compensator: C,
) -> Result<ErrorTrack, sins_nav::Error> {
    let n_align = (config.static_s * config.imu_rate_hz).round() as usize;
    let mut aligner = AnalyticAligner::new(n_align, MotionLimits::default())?;
    for s in &raw[..n_align] {
        aligner.push(&BodySample::<Rfu>::new(compensator.compensate(s).sample))?;
    }
    let alignment = aligner.finish()?;
    let truth0 = scenario.samples[n_align - 1].truth;
    let position = Position::new(truth0.lat_rad(), truth0.lon_rad(), truth0.height_m())?;
    let mut nav_config = Config::at_rate(config.imu_rate_hz);
    nav_config.algorithm = Algorithm::TwoSample;
    nav_config.vertical = VerticalChannel::Hold {
        height_m: truth0.height_m(),
    };
    let start = alignment.initial_state(&position)?;
    let navigator = Navigator::<EnuRfu>::new(Strapdown::new(nav_config, start)?);
    let mut chain = CompensatedNavigator::new(compensator, navigator);
    let mut track = ErrorTrack::new(config.record_every_s);
    let t0 = truth0.time_ns();
    for (s, g) in raw[n_align..].iter().zip(&scenario.samples[n_align..]) {
        if chain.push(&BodySample::new(*s)).advanced() {
            let truth = &g.truth;
            track.push(chain.state(), truth, (truth.time_ns() - t0) as f64 * 1e-9);
        }
    }
    Ok(track)
}

/// Runs one seed: calibration, then every method on both scenarios.
pub fn run_seed(
    config: &ExperimentConfig,
    scenarios: &[Scenario; 2],
    seed: u64,
) -> Result<SeedResult, Box<dyn std::error::Error + Send + Sync>> {
    let truth = ThermalTruth::new(config.nl);
    let calibration = calibrate(config, &truth, seed)?;
    let mut errors: ByScenario<RunErrors> = BTreeMap::new();
    let mut series: ByScenario<ErrorSeries> = BTreeMap::new();
    for (k, scenario) in scenarios.iter().enumerate() {
        let raw = raw_samples(config, &truth, scenario, seed, 1_000_000 + k as u64)?;
        let mut record = |key: CaseKey, track: ErrorTrack| {
            errors
                .entry(scenario.kind)
                .or_default()
                .insert(key, RunErrors::from_track(&track));
            series.entry(scenario.kind).or_default().insert(
                key,
                track
                    .series
                    .iter()
                    .map(|e| (e.time_s, e.horizontal_nmi()))
                    .collect(),
            );
        };
        let truth_track = navigate(config, scenario, &raw, Inverse(truth))?;
        for (plan, table) in &calibration.tables {
            for spec in ModelSpec::ALL {
                let compensator = spec.compensator(table, OutOfRange::default())?;
                let track = navigate(config, scenario, &raw, compensator)?;
                record(CaseKey::model(*plan, spec), track);
            }
            record(
                CaseKey::new(*plan, Compensation::Truth),
                truth_track.clone(),
            );
        }
    }
    Ok(SeedResult {
        seed,
        calibration,
        errors,
        series,
    })
}

/// The whole experiment, seeds spread over `config.threads` workers; `progress` is called with
/// each finished seed.
pub fn run(
    config: &ExperimentConfig,
    progress: impl Fn(&SeedResult) + Sync,
) -> Result<ExperimentResult, Box<dyn std::error::Error + Send + Sync>> {
    config.validate()?;
    let scenarios = scenarios(config)?;
    let seeds: Vec<u64> = (0..config.seeds).map(|i| config.first_seed + i).collect();
    let threads = config.threads.max(1).min(seeds.len().max(1));
    let mut results: Vec<SeedResult> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|w| {
                let (seeds, scenarios, progress) = (&seeds, &scenarios, &progress);
                s.spawn(
                    move || -> Result<Vec<SeedResult>, Box<dyn std::error::Error + Send + Sync>> {
                        let mut out = Vec::new();
                        for &seed in seeds.iter().skip(w).step_by(threads) {
                            let r = run_seed(config, scenarios, seed)?;
                            progress(&r);
                            out.push(r);
                        }
                        Ok(out)
                    },
                )
            })
            .collect();
        let mut all = Vec::new();
        for h in handles {
            all.extend(h.join().map_err(|_| "a worker thread panicked")??);
        }
        Ok::<_, Box<dyn std::error::Error + Send + Sync>>(all)
    })?;
    results.sort_by_key(|r| r.seed);
    let assumptions = TimeAssumptions::default();
    let hours = plans(config)?
        .map(|(name, plan)| (name, plan.time_budget(&assumptions).total_s() / 3600.0));
    Ok(ExperimentResult {
        config: *config,
        seeds: results,
        plan_hours: hours,
    })
}
