//! The turntable calibration session file read by `sins calibrate`: a contract for users' tooling.
//!
//! ```json
//! {"site": {"latitude_deg": 40.0, "height_m": 0.0, "gravity_mps2": 9.8016968628},
//!  "points": [{"temperature_c": 32.0,
//!              "runs": [{"up_axis": "+x", "table_rate_deg_s": 10.0, "duration_s": 900.0,
//!                        "gyro_mean_rad_s": [0.1745, 0.0, 0.0], "accel_mean_mps2": [9.80, 0.0, 0.0]},
//!                       {"up_axis": "+y", "table_rate_deg_s": 10.0, "increments_csv": "point1_y.csv"}]}]}
//! ```
//!
//! * `site.gravity_mps2` is optional (normal gravity otherwise).
//! * A run gives either its means in SI output units (`gyro_mean_rad_s`, `accel_mean_mps2`, with
//!   `duration_s`), or `increments_csv`, a file in the `sins-model` increments CSV format
//!   (relative paths are relative to the session file); the means are then taken over the whole
//!   revolutions of the data (all of it for a static run). The CSV's first row only marks the
//!   start of the window: its own interval is not in the file, so its increment is not used.
//! * Optional per run: `start_angle_deg` (table angle at the start of the window, default 0; it
//!   matters only for windows that are not whole revolutions, and for static runs) and
//!   `temperature_c` (the run's mean sensor temperature; otherwise the CSV's temperature column,
//!   otherwise the point's `temperature_c`).
//! * Optional per run: `accept_gaps` (default false). A CSV whose time steps show dropped rows is
//!   an error naming the line; with `accept_gaps: true` the means cover the rows present and the
//!   node's report carries a `gaps` warning.
//! * Every point is solved by the least squares over all its runs.

use std::path::{Path, PathBuf};

use crate::increments_csv::read_increments_csv_with;
use crate::time_steps::CsvGaps;
use serde::Deserialize;
use sins_model::units::DEG;

use sins_calib::{
    CalibrationMethod, CalibrationNode, CalibrationTable, CalibrationWarning, Error as CalibError,
    Knowledge, Observation, Orientation, Run, RunKind, RunMeans, Site, SolveOptions, UpAxis,
    WindowSelection, calibrate, means_from_increments_accepting_gaps,
};

use crate::error::Result;

/// Gaps accepted in a run's CSV: how many, and the missing time \[s\].
type AcceptedGaps = (usize, f64);

/// The site of a session file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteSpec {
    /// Latitude \[deg\].
    pub latitude_deg: f64,
    /// Height \[m\].
    pub height_m: f64,
    /// Local gravity \[m/s²\]; normal gravity when absent.
    #[serde(default)]
    pub gravity_mps2: Option<f64>,
}

/// One run of a session file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// The face up: `"+x"`, `"-x"`, `"+y"`, `"-y"`, `"+z"`, `"-z"`.
    pub up_axis: UpAxis,
    /// Table rate \[deg/s\], signed (0 for a static position).
    pub table_rate_deg_s: f64,
    /// Window length \[s\] (with means; from the data with a CSV).
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Mean gyro output \[rad/s\].
    #[serde(default)]
    pub gyro_mean_rad_s: Option<[f64; 3]>,
    /// Mean accelerometer output \[m/s²\].
    #[serde(default)]
    pub accel_mean_mps2: Option<[f64; 3]>,
    /// An increments CSV instead of means.
    #[serde(default)]
    pub increments_csv: Option<PathBuf>,
    /// Table angle at the start of the window \[deg\].
    #[serde(default)]
    pub start_angle_deg: Option<f64>,
    /// Mean sensor temperature of the run \[°C\].
    #[serde(default)]
    pub temperature_c: Option<f64>,
    /// Accept gaps (dropped rows) in the CSV: the means then cover the rows present and the
    /// node's report lists the gaps. Without it a gap is an error naming the line.
    #[serde(default)]
    pub accept_gaps: bool,
}

/// One temperature point of a session file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// The point's sensor temperature \[°C\], used for runs that carry none.
    #[serde(default)]
    pub temperature_c: Option<f64>,
    /// The runs.
    pub runs: Vec<RunSpec>,
}

/// A whole session file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionFile {
    /// The site.
    pub site: SiteSpec,
    /// The temperature points.
    pub points: Vec<PointSpec>,
}

impl SessionFile {
    /// Parses a session from JSON text.
    pub fn from_json(json: &str) -> Result<Self> {
        crate::text::parse_json(json, "session")
    }

    /// Reads a session file; errors name the file, the line and the field.
    pub fn read(path: &Path) -> Result<Self> {
        crate::text::read_json(path)
    }

    /// The increments CSV files the session reads, resolved against `base_dir` (so that a
    /// caller can refuse an output that would overwrite one of them).
    pub fn input_files(&self, base_dir: &Path) -> Vec<PathBuf> {
        self.points
            .iter()
            .flat_map(|p| p.runs.iter())
            .filter_map(|r| r.increments_csv.as_ref())
            .map(|csv| {
                if csv.is_absolute() {
                    csv.clone()
                } else {
                    base_dir.join(csv)
                }
            })
            .collect()
    }

    /// The site, validated.
    pub fn site(&self) -> Result<Site> {
        let lat = self.site.latitude_deg * DEG;
        Ok(match self.site.gravity_mps2 {
            Some(g) => Site::with_gravity(lat, self.site.height_m, g)?,
            None => Site::new(lat, self.site.height_m)?,
        })
    }

    /// Calibrates every point; `base_dir` resolves relative CSV paths.
    pub fn calibrate(&self, base_dir: &Path) -> Result<CalibrationTable> {
        let site = self.site()?;
        let mut nodes = Vec::with_capacity(self.points.len());
        for (index, point) in self.points.iter().enumerate() {
            let mut observations = Vec::with_capacity(point.runs.len());
            let mut temperatures = Vec::with_capacity(point.runs.len());
            let mut warnings = Vec::new();
            for (r, spec) in point.runs.iter().enumerate() {
                let label = format!("point {index} run {r} ({})", spec.up_axis);
                let (run, means, gaps) = spec.reduce(&label, base_dir)?;
                if let Some((gaps, missing_s)) = gaps {
                    warnings.push(CalibrationWarning::Gaps {
                        run: label.clone(),
                        gaps,
                        missing_s,
                    });
                }
                let revs = run.revolutions();
                if run.kind == RunKind::Rotating
                    && (revs - revs.round()).abs() > 1e-6
                    && spec.start_angle_deg.is_none()
                {
                    warnings.push(CalibrationWarning::NonIntegerRevolutions {
                        run: label.clone(),
                        revolutions: revs,
                    });
                }
                temperatures.push(
                    spec.temperature_c
                        .or(means.temperature_c)
                        .or(point.temperature_c),
                );
                observations.push(Observation::from_run(
                    &run,
                    &means,
                    &site,
                    &Default::default(),
                    &Default::default(),
                    Knowledge::default().input_model,
                ));
            }
            let temps: Option<Vec<f64>> = temperatures.into_iter().collect();
            let temperature = match temps {
                Some(t) if !t.is_empty() && t.iter().all(|x| x.is_finite()) => {
                    t.iter().sum::<f64>() / t.len() as f64
                }
                _ => return Err(CalibError::MissingTemperature { index }.into()),
            };
            sins_calib::check_node_temperature(temperature)?;
            let mut calibration = calibrate(&observations, &SolveOptions::default())?;
            calibration.method = CalibrationMethod::LeastSquares;
            nodes.push(CalibrationNode::new(
                sins_model::Celsius(temperature),
                &calibration,
                observations.len(),
                warnings,
            ));
        }
        Ok(CalibrationTable::new(nodes))
    }
}

impl RunSpec {
    /// The run and its means, from the given means or from the CSV, with the gaps accepted in the
    /// CSV (count and missing time) when there were any.
    fn reduce(
        &self,
        label: &str,
        base_dir: &Path,
    ) -> Result<(Run, RunMeans, Option<AcceptedGaps>)> {
        let rate = self.table_rate_deg_s * DEG;
        let start = self.start_angle_deg.unwrap_or(0.0) * DEG;
        let invalid = |reason: &str| CalibError::InvalidRun {
            label: label.into(),
            reason: reason.into(),
        };
        let mut gaps = None;
        let means = match (
            &self.increments_csv,
            self.gyro_mean_rad_s,
            self.accel_mean_mps2,
        ) {
            (Some(csv), None, None) => {
                let path = if csv.is_absolute() {
                    csv.clone()
                } else {
                    base_dir.join(csv)
                };
                let policy = if self.accept_gaps {
                    CsvGaps::Accept
                } else {
                    CsvGaps::Refuse
                };
                let data = read_increments_csv_with(&path, policy)?;
                // The CSV's first row has no interval of its own: start with the second row.
                let samples = &data.samples[1..];
                let selection = match RunKind::of_rate(rate) {
                    RunKind::Static => WindowSelection::All,
                    RunKind::Rotating => WindowSelection::WholeRevolutions {
                        table_rate_rad_s: rate,
                    },
                };
                let windowed = means_from_increments_accepting_gaps(label, samples, selection)?;
                if windowed.gaps > 0 {
                    gaps = Some((windowed.gaps, windowed.missing_s));
                }
                windowed.means
            }
            (None, Some(g), Some(a)) => {
                let duration = self
                    .duration_s
                    .ok_or_else(|| invalid("means need duration_s"))
                    .map_err(crate::Error::from)?;
                RunMeans {
                    gyro_mean_rad_s: g,
                    accel_mean_mps2: a,
                    duration_s: duration,
                    temperature_c: None,
                }
            }
            _ => {
                return Err(invalid(
                    "give either increments_csv or both gyro_mean_rad_s and accel_mean_mps2",
                )
                .into());
            }
        };
        let run = Run::new(
            Orientation::face(self.up_axis),
            rate,
            start,
            means.duration_s,
        )?;
        Ok((run, means, gaps))
    }
}
