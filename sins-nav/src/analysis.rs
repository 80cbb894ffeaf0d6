//! Linear covariance analysis of pure-inertial navigation along a trajectory (docs/budget.md
//! §9.1): what a set of sensor errors does to the navigation error, predicted without
//! simulating a single sample.
//!
//! The navigation error `x = [δr, δv, φ]` (ENU, the first nine states of
//! [`crate::filter::StateBlock`]) obeys `ẋ = F(t) x + G(t) u(t) + w(t)` with `F` the filter's own
//! model ([`crate::filter::continuous_model`]) at the true trajectory, `u = [δω_ib^b, δf^b]` the residual
//! sensor errors in body axes (RFU), `G = [0; C; −C]` (velocity from `C δf`, attitude from
//! `−C δω`), and `w` the white noise (ARW, VRW). With the height held, the vertical position and
//! velocity rows and columns are removed.
//!
//! Over each step `[t_k, t_{k+1}]` of the trajectory (`Δ` its length, `F` and `C` at mid-step):
//! `Φ_k = I + F Δ + ½ (F Δ)²`, `Γ_k = (Δ I + ½ F Δ² + ⅙ F² Δ³) G` (the exact response to an
//! input held constant over the step, to third order), and for unit white noise on the gyros
//! or the accelerometers `Q_k = Δ GGᵀ + ½ Δ² (F GGᵀ + GGᵀ Fᵀ) + ⅓ Δ³ F GGᵀ Fᵀ`.
//!
//! [`ErrorPropagation`] holds these per step and propagates either *columns* (the deterministic
//! response of the error to an input history: `x_{k+1} = Φ_k x_k + Γ_k u_k`, one column per error
//! source, so that a covariance of sources maps to a covariance of errors) or a white-noise
//! covariance (`P_{k+1} = Φ_k P_k Φ_kᵀ + ARW² Q_k^g + VRW² Q_k^a`).
//! [`linear_covariance_analysis`] combines both for independent random-constant sensor errors
//! and an initial covariance, the 1-sigma of every navigation error against time.

use alloc::vec::Vec;

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::filter::model::{ModelInputs, continuous_f_enu};
use crate::filter::{ActiveStates, ImuErrorModel, euler_sigmas};
use crate::state::NavState;
use crate::trajectory::GeneratedSample;

/// A navigation error vector `[δr, δv, φ]` (ENU).
pub type NavVector = SVector<f64, 9>;
/// A 9 × 9 navigation error matrix.
pub type NavMatrix = SMatrix<f64, 9, 9>;
/// A body-axis sensor input `[δω_ib^b, δf^b]` (RFU).
pub type SensorInput = SVector<f64, 6>;

/// One point of a trajectory: the true state at the end of a step and the mean angular rate and
/// specific force over the step (RFU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalysisPoint {
    /// The true state at the end of the step.
    pub state: NavState,
    /// Mean `ω_ib^b` over the step \[rad/s\].
    pub angular_rate: Vector3<f64>,
    /// Mean `f^b` over the step \[m/s²\].
    pub specific_force: Vector3<f64>,
}

impl AnalysisPoint {
    /// The points of generated samples (the generator's truth and its ideal increments).
    pub fn from_generated(samples: &[GeneratedSample]) -> Vec<AnalysisPoint> {
        samples
            .iter()
            .map(|g| {
                let dt = g.imu.interval_s();
                AnalysisPoint {
                    state: g.truth,
                    angular_rate: g.imu.gyro / dt,
                    specific_force: g.imu.accel / dt,
                }
            })
            .collect()
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Step {
    end_ns: i64,
    phi: NavMatrix,
    gamma: SMatrix<f64, 9, 6>,
    q_gyro: NavMatrix,
    q_accel: NavMatrix,
}

/// The per-step transition, input and noise matrices of a trajectory (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorPropagation {
    start_ns: i64,
    steps: Vec<Step>,
}

impl ErrorPropagation {
    /// The propagation along `points` from `start` (their times must increase), with the Earth
    /// model of the trajectory; `height_held` removes the vertical channel.
    pub fn new(
        start: &NavState,
        points: &[AnalysisPoint],
        earth: &Earth,
        height_held: bool,
    ) -> Result<Self> {
        let mut steps = Vec::with_capacity(points.len());
        let mut prev = *start;
        let active = ActiveStates::core();
        let imu = ImuErrorModel::default();
        for p in points {
            let s = &p.state;
            if s.time_ns <= prev.time_ns {
                return Err(Error::NonIncreasingTime {
                    previous_ns: prev.time_ns,
                    time_ns: s.time_ns,
                });
            }
            let dt = (s.time_ns - prev.time_ns) as f64 * 1e-9;
            let (qa, mut qb) = (prev.q_b_n.into_inner(), s.q_b_n.into_inner());
            if qa.dot(&qb) < 0.0 {
                qb = -qb;
            }
            let c = UnitQuaternion::new_normalize((qa + qb) * 0.5)
                .to_rotation_matrix()
                .into_inner();
            let inputs = ModelInputs {
                lat_rad: 0.5 * (prev.lat_rad + s.lat_rad),
                height_m: 0.5 * (prev.height_m + s.height_m),
                vel_enu: (prev.vel_enu_mps + s.vel_enu_mps) * 0.5,
                c_b_n: c,
                c_omega: Matrix3::zeros(),
                c_force: Matrix3::zeros(),
                force_n: c * p.specific_force,
            };
            let full = continuous_f_enu(&inputs, earth, &imu, &active);
            let mut f: NavMatrix = full.fixed_view::<9, 9>(0, 0).into_owned();
            let mut g = SMatrix::<f64, 9, 6>::zeros();
            g.fixed_view_mut::<3, 3>(3, 3).copy_from(&c);
            g.fixed_view_mut::<3, 3>(6, 0).copy_from(&(-c));
            if height_held {
                for k in [2, 5] {
                    f.row_mut(k).fill(0.0);
                    f.column_mut(k).fill(0.0);
                    g.row_mut(k).fill(0.0);
                }
            }
            let fd = f * dt;
            let f2 = fd * fd;
            let phi = NavMatrix::identity() + fd + f2 * 0.5;
            let gamma = (NavMatrix::identity() + fd * 0.5 + f2 / 6.0) * g * dt;
            let q = |rows: usize| -> NavMatrix {
                let mut ggt = NavMatrix::zeros();
                for i in rows..rows + 3 {
                    if !(height_held && i == 5) {
                        ggt[(i, i)] = 1.0;
                    }
                }
                let fq = fd * ggt;
                ggt * dt
                    + (fq + fq.transpose()) * (0.5 * dt)
                    + fd * ggt * fd.transpose() * (dt / 3.0)
            };
            steps.push(Step {
                end_ns: s.time_ns,
                phi,
                gamma,
                q_gyro: q(6),
                q_accel: q(3),
            });
            prev = *s;
        }
        Ok(Self {
            start_ns: start.time_ns,
            steps,
        })
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// True without steps.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// The start time \[ns\].
    pub fn start_ns(&self) -> i64 {
        self.start_ns
    }

    /// The end time of step `k` \[ns\].
    pub fn step_end_ns(&self, k: usize) -> i64 {
        self.steps[k].end_ns
    }

    /// Propagates `columns` (initial values, one per error source) over every step with the
    /// inputs `input(k, j)` (the mean sensor input of source `j` over step `k`), calling
    /// `after(k, columns)` after each step.
    pub fn propagate_columns(
        &self,
        columns: &mut [NavVector],
        mut input: impl FnMut(usize, usize) -> SensorInput,
        mut after: impl FnMut(usize, &[NavVector]),
    ) {
        for (k, step) in self.steps.iter().enumerate() {
            for (j, x) in columns.iter_mut().enumerate() {
                *x = step.phi * *x + step.gamma * input(k, j);
            }
            after(k, columns);
        }
    }

    /// Propagates the covariance of white sensor noise (gyro ARW \[rad/√s\], accelerometer VRW
    /// \[(m/s)/√s\]) from `p0`, calling `after(k, P)` after each step.
    pub fn propagate_white_noise(
        &self,
        p0: &NavMatrix,
        arw: f64,
        vrw: f64,
        mut after: impl FnMut(usize, &NavMatrix),
    ) {
        let mut p = *p0;
        let (a2, v2) = (arw * arw, vrw * vrw);
        for (k, step) in self.steps.iter().enumerate() {
            let next = step.phi * p * step.phi.transpose() + step.q_gyro * a2 + step.q_accel * v2;
            p = (next + next.transpose()) * 0.5;
            after(k, &p);
        }
    }
}

/// The predicted one-sigma navigation errors at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictedSigmas {
    /// Time \[ns\].
    pub time_ns: i64,
    /// Position \[m\], east, north, up.
    pub position_enu_m: Vector3<f64>,
    /// Velocity \[m/s\], ENU.
    pub velocity_enu_mps: Vector3<f64>,
    /// Attitude \[rad\]: roll, pitch, heading.
    pub attitude_rad: [f64; 3],
}

/// Independent random-constant sensor errors and white noise for
/// [`linear_covariance_analysis`] (RFU body axes, SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorUncertainty {
    /// Gyro bias sigmas \[rad/s\].
    pub gyro_bias: Vector3<f64>,
    /// Accelerometer bias sigmas \[m/s²\].
    pub accel_bias: Vector3<f64>,
    /// Gyro scale-factor sigmas \[1\].
    pub gyro_scale: Vector3<f64>,
    /// Accelerometer scale-factor sigmas \[1\].
    pub accel_scale: Vector3<f64>,
    /// Gyro angle random walk \[rad/√s\].
    pub gyro_arw: f64,
    /// Accelerometer velocity random walk \[(m/s)/√s\].
    pub accel_vrw: f64,
}

/// The pure-inertial error covariance along `points` from the initial navigation covariance
/// `p0` (ENU, `[δr, δv, φ]`) with the sensor errors `sensor`, recorded every `record_every`
/// steps (and at the last).
pub fn linear_covariance_analysis(
    start: &NavState,
    points: &[AnalysisPoint],
    earth: &Earth,
    height_held: bool,
    p0: &NavMatrix,
    sensor: &SensorUncertainty,
    record_every: usize,
) -> Result<Vec<PredictedSigmas>> {
    let propagation = ErrorPropagation::new(start, points, earth, height_held)?;
    let n = propagation.len();
    let every = record_every.max(1);
    let recorded = |k: usize| k % every == every - 1 || k + 1 == n;
    // Twelve unit-sigma sources: biases (constant inputs) and scale factors (inputs
    // proportional to the true rate and force).
    let sigmas: [f64; 12] = core::array::from_fn(|j| match j / 3 {
        0 => sensor.gyro_bias[j % 3],
        1 => sensor.accel_bias[j % 3],
        2 => sensor.gyro_scale[j % 3],
        _ => sensor.accel_scale[j % 3],
    });
    let mut columns = [NavVector::zeros(); 12];
    let mut constant: Vec<NavMatrix> = Vec::new();
    propagation.propagate_columns(
        &mut columns,
        |k, j| {
            let mut u = SensorInput::zeros();
            let axis = j % 3;
            match j / 3 {
                0 => u[axis] = sigmas[j],
                1 => u[3 + axis] = sigmas[j],
                2 => u[axis] = sigmas[j] * points[k].angular_rate[axis],
                _ => u[3 + axis] = sigmas[j] * points[k].specific_force[axis],
            }
            u
        },
        |k, cols| {
            if recorded(k) {
                constant.push(cols.iter().map(|c| c * c.transpose()).sum());
            }
        },
    );
    let mut out = Vec::with_capacity(constant.len());
    let mut r = 0;
    propagation.propagate_white_noise(p0, sensor.gyro_arw, sensor.accel_vrw, |k, p| {
        if recorded(k) {
            let total = p + constant[r];
            r += 1;
            let d = |i: usize| sins_model::math::sqrt(total[(i, i)].max(0.0));
            out.push(PredictedSigmas {
                time_ns: propagation.step_end_ns(k),
                position_enu_m: Vector3::new(d(0), d(1), d(2)),
                velocity_enu_mps: Vector3::new(d(3), d(4), d(5)),
                attitude_rad: euler_sigmas(
                    &points[k].state.q_b_n,
                    &total.fixed_view::<3, 3>(6, 6).into_owned(),
                ),
            });
        }
    });
    Ok(out)
}
