//! Calibration plans: the four-direction method and the classic baselines (docs/calibration.md §2, §5), as run
//! lists with a solution method and a time budget.
//!
//! | plan | runs | accelerometers | gyros |
//! |---|---|---|---|
//! | [`Plan::four_direction`] | +x, +y, +z, −z rotating | LS | LS |
//! | [`Plan::six_direction`] | ±x, ±y, ±z rotating | LS | LS |
//! | [`Plan::static_six_position`] | ±x, ±y, ±z static, one heading | LS | bias only, `K_g` known |
//! | [`Plan::hybrid_24`] | 6 faces × 4 headings static + rate test ±Ω on +x, +y, +z | LS of the 24 | `K_g` from the rate test, bias from the 24 with `K_g` known |
//!
//! The time budget of a plan counts the recorded data, the spin-up before each rotating run, the
//! handling (mounting a new face, turning the table to a new static heading) and, separately, the
//! soak at the temperature point, from stated [`TimeAssumptions`].

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::means::RunMeans;
use crate::method::{CalibrationMethod, CalibrationWarning, Triad};
use crate::observation::Observation;
use crate::orientation::UpAxis;
use crate::run::{InputModel, Run, RunKind};
use crate::site::Site;
use crate::solver::{
    ImuCalibration, SolveOptions, TriadFit, calibrate, fit_bias_known_k, fit_triad,
};
use crate::turntable::{LeverArms, TableGeometry};

/// How a plan uses one of its runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunRole {
    /// A rotating run that informs both triads.
    Rotation,
    /// A static position: accelerometers, and the gyro bias.
    Static,
    /// A rate-test run: the gyro scale factors and misalignments.
    RateTest,
}

/// How a plan turns its runs into a model.
#[derive(Clone, Debug, PartialEq)]
pub enum Estimator {
    /// Every run informs both triads: the least squares of docs/calibration.md §2.8.
    LeastSquares,
    /// The 24-point hybrid (docs/calibration.md §5.3).
    Hybrid,
    /// Static positions only: accelerometer least squares, gyro bias with `K_g` known (§5.1).
    StaticPositions {
        /// The gyro `K` assumed known (identity for a nominal triad).
        gyro_k: Matrix3<f64>,
    },
}

/// One run of a plan and its role.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedRun {
    /// The run.
    pub run: Run,
    /// How the plan uses it.
    pub role: RunRole,
}

/// What is known about the setup when the inputs are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Knowledge {
    /// The known base tilt (level by default).
    pub table: TableGeometry,
    /// The known accelerometer lever arms (zero by default: then the size effect, if present,
    /// stays in the estimate, docs/calibration.md §2.9.5).
    pub lever_arms: LeverArms,
    /// Exact or whole-revolution mean inputs.
    pub input_model: InputModel,
}

/// A calibration plan at one temperature point.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// What the plan is (its name in reports).
    pub kind: CalibrationMethod,
    /// The solution method.
    pub estimator: Estimator,
    /// The runs, in the order they are recorded.
    pub runs: Vec<PlannedRun>,
}

/// The assumptions behind a time budget, per temperature point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeAssumptions {
    /// Stopping the table, opening the chamber, turning the cube to a new face, closing \[s\].
    pub face_change_s: f64,
    /// Turning the table to a new static heading \[s\].
    pub heading_change_s: f64,
    /// Spin-up and settling before a rotating run records (at least one revolution) \[s\].
    pub spin_up_s: f64,
    /// Soak at the temperature point before the first run \[s\] (the same for every plan).
    pub soak_s: f64,
}

impl Default for TimeAssumptions {
    /// 5 min per face change, 30 s per heading change, 60 s of spin-up (≥ 1 revolution at
    /// 10 °/s), 2 h of soak (docs/calibration.md §2.9.1: 1–3 h).
    fn default() -> Self {
        Self {
            face_change_s: 300.0,
            heading_change_s: 30.0,
            spin_up_s: 60.0,
            soak_s: 7200.0,
        }
    }
}

/// The time a plan takes at one temperature point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeBudget {
    /// Recorded data \[s\].
    pub data_s: f64,
    /// Spin-up before rotating runs \[s\].
    pub spin_up_s: f64,
    /// Face and heading changes \[s\].
    pub handling_s: f64,
    /// Soak \[s\] (not in [`TimeBudget::total_s`]).
    pub soak_s: f64,
    /// Number of runs.
    pub runs: usize,
    /// Number of face mountings (the first included).
    pub face_changes: usize,
    /// Number of static heading changes.
    pub heading_changes: usize,
}

impl TimeBudget {
    /// Data + spin-up + handling \[s\], the time the plan itself takes.
    pub fn total_s(&self) -> f64 {
        self.data_s + self.spin_up_s + self.handling_s
    }
    /// Including the soak \[s\].
    pub fn total_with_soak_s(&self) -> f64 {
        self.total_s() + self.soak_s
    }
}

impl Plan {
    /// The paper's plan: +x, +y, +z, −z at `table_rate_rad_s` over `revolutions` each (docs/calibration.md §2.2).
    pub fn four_direction(table_rate_rad_s: f64, revolutions: f64) -> Result<Self> {
        let mut plan = Self::rotating(&UpAxis::FOUR_DIRECTIONS, table_rate_rad_s, revolutions)?;
        plan.kind = CalibrationMethod::FourDirection;
        Ok(plan)
    }

    /// The symmetric six-direction upgrade: ±x, ±y, ±z rotating (docs/calibration.md §2.7).
    pub fn six_direction(table_rate_rad_s: f64, revolutions: f64) -> Result<Self> {
        let mut plan = Self::rotating(&UpAxis::ALL, table_rate_rad_s, revolutions)?;
        plan.kind = CalibrationMethod::SixDirection;
        Ok(plan)
    }

    /// Any list of rotating faces.
    pub fn rotating(faces: &[UpAxis], table_rate_rad_s: f64, revolutions: f64) -> Result<Self> {
        let runs = faces
            .iter()
            .map(|&up| {
                Ok(PlannedRun {
                    run: Run::rotating(up, table_rate_rad_s, revolutions)?,
                    role: RunRole::Rotation,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            kind: CalibrationMethod::RotatingFaces,
            estimator: Estimator::LeastSquares,
            runs,
        })
    }

    /// The classic static six-position test at one table angle (docs/calibration.md §5.1); gyro `K` assumed
    /// to be the identity.
    pub fn static_six_position(duration_s: f64, table_angle_rad: f64) -> Result<Self> {
        let runs = UpAxis::ALL
            .iter()
            .map(|&up| {
                Ok(PlannedRun {
                    run: Run::static_at(up, table_angle_rad, duration_s)?,
                    role: RunRole::Static,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            kind: CalibrationMethod::StaticSixPosition,
            estimator: Estimator::StaticPositions {
                gyro_k: Matrix3::identity(),
            },
            runs,
        })
    }

    /// The 24-point dynamic-static hybrid (docs/calibration.md §5.3): each of the six faces at four table
    /// headings `θ_0 + k·90°` for `static_duration_s`, and while +x, +y and +z are mounted a rate
    /// test at `+Ω` and `−Ω` over `rate_revolutions`.
    pub fn hybrid_24(
        static_duration_s: f64,
        first_angle_rad: f64,
        table_rate_rad_s: f64,
        rate_revolutions: f64,
    ) -> Result<Self> {
        let mut runs = Vec::with_capacity(30);
        for up in UpAxis::ALL {
            for k in 0..4 {
                let angle = first_angle_rad + k as f64 * core::f64::consts::FRAC_PI_2;
                runs.push(PlannedRun {
                    run: Run::static_at(up, angle, static_duration_s)?,
                    role: RunRole::Static,
                });
            }
            if matches!(up, UpAxis::PlusX | UpAxis::PlusY | UpAxis::PlusZ) {
                for sign in [1.0, -1.0] {
                    let run = Run::rotating(up, sign * table_rate_rad_s, rate_revolutions)?;
                    runs.push(PlannedRun {
                        run,
                        role: RunRole::RateTest,
                    });
                }
            }
        }
        Ok(Self {
            kind: CalibrationMethod::Hybrid24,
            estimator: Estimator::Hybrid,
            runs,
        })
    }

    /// The observations of this plan from one set of means per run (in plan order).
    pub fn observations(
        &self,
        means: &[RunMeans],
        site: &Site,
        knowledge: &Knowledge,
    ) -> Result<Vec<Observation>> {
        if means.len() != self.runs.len() {
            return Err(Error::PlanMismatch {
                plan: self.kind,
                expected: self.runs.len(),
                found: means.len(),
            });
        }
        Ok(self
            .runs
            .iter()
            .zip(means)
            .map(|(p, m)| {
                let obs = Observation::from_run(
                    &p.run,
                    m,
                    site,
                    &knowledge.table,
                    &knowledge.lever_arms,
                    knowledge.input_model,
                );
                match (&self.estimator, p.role) {
                    (Estimator::Hybrid, RunRole::RateTest) => obs.gyro_only(),
                    _ => obs,
                }
            })
            .collect())
    }

    /// Solves the plan from one set of means per run (in plan order).
    pub fn solve(
        &self,
        means: &[RunMeans],
        site: &Site,
        knowledge: &Knowledge,
        options: &SolveOptions,
    ) -> Result<ImuCalibration> {
        let obs = self.observations(means, site, knowledge)?;
        let mut calibration = match &self.estimator {
            Estimator::LeastSquares => calibrate(&obs, options)?,
            Estimator::Hybrid => {
                let by_role = |role: RunRole| -> Vec<Observation> {
                    self.runs
                        .iter()
                        .zip(&obs)
                        .filter(|(p, _)| p.role == role)
                        .map(|(_, o)| o.clone())
                        .collect()
                };
                let statics = by_role(RunRole::Static);
                let rates = by_role(RunRole::RateTest);
                let accel = fit_triad(Triad::Accel, &statics, options.accel_noise_density)?;
                let rate_fit = fit_triad(Triad::Gyro, &rates, options.gyro_noise_density)?;
                let (bias, sigma) = fit_bias_known_k(
                    Triad::Gyro,
                    &statics,
                    &rate_fit.k,
                    options.gyro_noise_density,
                )?;
                let gyro = with_bias(rate_fit, bias, sigma, &statics);
                ImuCalibration {
                    model: sins_model::ImuModel::new(gyro.model()?, accel.model()?),
                    gyro,
                    accel,
                    method: self.kind,
                }
            }
            Estimator::StaticPositions { gyro_k } => {
                let accel = fit_triad(Triad::Accel, &obs, options.accel_noise_density)?;
                let (bias, sigma) =
                    fit_bias_known_k(Triad::Gyro, &obs, gyro_k, options.gyro_noise_density)?;
                let gyro = bias_only_fit(*gyro_k, bias, sigma, &obs);
                ImuCalibration {
                    model: sins_model::ImuModel::new(gyro.model()?, accel.model()?),
                    gyro,
                    accel,
                    method: self.kind,
                }
            }
        };
        calibration.method = self.kind;
        Ok(calibration)
    }

    /// The plan's time at one temperature point under `assumptions`.
    pub fn time_budget(&self, assumptions: &TimeAssumptions) -> TimeBudget {
        let mut budget = TimeBudget {
            data_s: 0.0,
            spin_up_s: 0.0,
            handling_s: 0.0,
            soak_s: assumptions.soak_s,
            runs: self.runs.len(),
            face_changes: 0,
            heading_changes: 0,
        };
        let mut previous: Option<&Run> = None;
        for PlannedRun { run, .. } in &self.runs {
            budget.data_s += run.duration_s;
            let same_face = previous.is_some_and(|p| p.orientation == run.orientation);
            if !same_face {
                budget.face_changes += 1;
            } else if run.kind == RunKind::Static
                && previous.is_some_and(|p| {
                    p.kind == RunKind::Static && p.start_angle_rad != run.start_angle_rad
                })
            {
                budget.heading_changes += 1;
            }
            if run.kind == RunKind::Rotating {
                budget.spin_up_s += assumptions.spin_up_s;
            }
            previous = Some(run);
        }
        budget.handling_s = budget.face_changes as f64 * assumptions.face_change_s
            + budget.heading_changes as f64 * assumptions.heading_change_s;
        budget
    }
}

/// A fit whose `K` came from elsewhere and whose bias was fitted with `K` known: residuals over
/// the bias observations, covariance of the bias only.
fn bias_only_fit(
    k: Matrix3<f64>,
    bias: Vector3<f64>,
    sigma: Option<Vector3<f64>>,
    obs: &[Observation],
) -> TriadFit {
    let residuals = gyro_residuals(&k, &bias, obs);
    let covariance = sigma.map(|s| {
        let mut c = [[0.0; 12]; 12];
        for i in 0..3 {
            c[9 + i][9 + i] = s[i] * s[i];
        }
        c
    });
    TriadFit {
        k,
        bias,
        rank: 1,
        condition_number: 1.0,
        condition_weighted_normal: 1.0,
        dof: residuals.len().saturating_sub(1),
        residuals,
        covariance,
        warnings: vec![CalibrationWarning::GyroScaleNotEstimated],
    }
}

/// The rate-test fit with its bias replaced by the static one (docs/calibration.md §5.3); the bias block of the
/// covariance is replaced too, and the residuals cover the static runs.
fn with_bias(
    mut fit: TriadFit,
    bias: Vector3<f64>,
    sigma: Option<Vector3<f64>>,
    statics: &[Observation],
) -> TriadFit {
    fit.bias = bias;
    fit.residuals.extend(gyro_residuals(&fit.k, &bias, statics));
    if let (Some(c), Some(s)) = (fit.covariance.as_mut(), sigma) {
        // The bias (indices 9..12) now comes from other runs: no correlation with K.
        for (i, row) in c.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                if i >= 9 || j >= 9 {
                    *v = 0.0;
                }
            }
        }
        for i in 0..3 {
            c[9 + i][9 + i] = s[i] * s[i];
        }
    } else {
        fit.covariance = None;
    }
    fit
}

fn gyro_residuals(
    k: &Matrix3<f64>,
    bias: &Vector3<f64>,
    obs: &[Observation],
) -> Vec<(String, Vector3<f64>)> {
    obs.iter()
        .filter_map(|o| {
            o.gyro.as_ref().map(|g| {
                (
                    o.label.clone(),
                    g.output - (k * g.input_per_sensor[0] + bias),
                )
            })
        })
        .collect()
}
