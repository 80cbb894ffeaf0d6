//! Weighted least squares over any list of runs (docs/calibration.md §2.8).
//!
//! Each sensor row `i` of a triad is an independent problem
//! `ȳ_{i,r} = K_{i,:} x̄_r^{(i)} + b_i`, `r = 1…R`, with weights `w_r = T_r` (white rate noise),
//! or `w_r = T_r/σ²` when the noise density σ is given. The weighted design
//! `A = diag(√w) [x̄_rᵀ 1]` (R×4) is equilibrated (unit column norms) and factored by a
//! singular value decomposition (faer); the normal matrix is never formed or inverted:
//!
//! * rank: singular values above 1e-9 of the largest; below 4, the null vectors name the
//!   parameter groups the run list cannot separate ([`Error::RankDeficient`]);
//! * solution `p = D⁻¹ V Σ⁻¹ Uᵀ (√w ȳ)`;
//! * covariance `Cov(p) = σ² D⁻¹ V Σ⁻² Vᵀ D⁻¹` (σ² = 1 with the noise density in the weights, the
//!   weighted residual variance otherwise), propagated to `S`, `E`, `b` through
//!   `S_i = K_ii`, `E_ij = K_ij/K_ii`;
//! * the condition number `cond(X)` of the unweighted design (as in docs/calibration.md §2.2/§2.7) and
//!   `cond(XWXᵀ)`, with a warning above 1e6.

use faer::Mat;
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use sins_model::{ImuModel, TriadModel};

use crate::error::{Error, Result};
use crate::method::{CalibrationMethod, CalibrationWarning, Triad};
use crate::observation::{Observation, TriadObservation};

/// The observation of `triad`'s sensors, if the observation has one.
fn part(triad: Triad, obs: &Observation) -> Option<&TriadObservation> {
    match triad {
        Triad::Gyro => obs.gyro.as_ref(),
        Triad::Accel => obs.accel.as_ref(),
    }
}

/// Names of the four unknowns of a sensor row, for rank reports.
const UNKNOWN_NAMES: [&str; 4] = [
    "the response to input x",
    "the response to input y",
    "the response to input z",
    "the bias",
];

/// Relative singular-value threshold for the numerical rank.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// `cond(XWXᵀ)` above which a fit carries a warning (docs/calibration.md §2.8).
pub const CONDITION_WARNING: f64 = 1e6;

/// Options of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveOptions {
    /// White-noise density of the gyro outputs \[rad/√s = (rad/s)/√Hz\] (the ARW). When given, the
    /// weights are `T/σ²` and the covariance is absolute; otherwise it is scaled by the residuals.
    pub gyro_noise_density: Option<f64>,
    /// White-noise density of the accelerometer outputs \[(m/s²)/√Hz\] (the VRW).
    pub accel_noise_density: Option<f64>,
}

/// The fit of one triad.
#[derive(Clone, Debug, PartialEq)]
pub struct TriadFit {
    /// The fitted `K = S(I+E)`.
    pub k: Matrix3<f64>,
    /// The fitted bias (output units).
    pub bias: Vector3<f64>,
    /// Numerical rank of the design (4 when every parameter is determined).
    pub rank: usize,
    /// Condition number of the unweighted design `X` (largest over the three rows).
    pub condition_number: f64,
    /// Condition number of `XWXᵀ`.
    pub condition_weighted_normal: f64,
    /// Per-run residuals `ȳ_r − K x̄_r − b` (output units), labelled.
    pub residuals: Vec<(String, Vector3<f64>)>,
    /// Degrees of freedom, runs − 4.
    pub dof: usize,
    /// Covariance of the 12 parameters in [`sins_model::TRIAD_PARAM_NAMES`] order, when it can be
    /// stated (noise density given, or dof > 0).
    pub covariance: Option<[[f64; 12]; 12]>,
    /// Warnings (ill conditioning).
    pub warnings: Vec<CalibrationWarning>,
}

impl TriadFit {
    /// The fitted triad model, decomposed per docs/error-model.md §1.5 and validated.
    pub fn model(&self) -> Result<TriadModel> {
        Ok(TriadModel::from_k(&self.k, self.bias)?)
    }
    /// Standard deviations of the 12 parameters, when the covariance is known.
    pub fn sigma(&self) -> Option<[f64; 12]> {
        self.covariance
            .map(|c| core::array::from_fn(|i| c[i][i].sqrt()))
    }
    /// RMS of the residuals per sensor axis.
    pub fn residual_rms(&self) -> Vector3<f64> {
        let n = self.residuals.len().max(1) as f64;
        let sum: Vector3<f64> = self.residuals.iter().map(|(_, r)| r.component_mul(r)).sum();
        (sum / n).map(f64::sqrt)
    }
}

/// A full IMU calibration: the model and the fit of each triad.
#[derive(Clone, Debug, PartialEq)]
pub struct ImuCalibration {
    /// The calibrated model.
    pub model: ImuModel,
    /// The gyro fit.
    pub gyro: TriadFit,
    /// The accelerometer fit.
    pub accel: TriadFit,
    /// How it was obtained (the plan's method).
    pub method: CalibrationMethod,
}

impl ImuCalibration {
    /// The 24×24 covariance (gyro block then accelerometer block), when both are known.
    pub fn covariance(&self) -> Option<Vec<[f64; 24]>> {
        let (g, a) = (self.gyro.covariance?, self.accel.covariance?);
        let mut c = vec![[0.0; 24]; 24];
        for i in 0..12 {
            for j in 0..12 {
                c[i][j] = g[i][j];
                c[12 + i][12 + j] = a[i][j];
            }
        }
        Some(c)
    }
}

/// Calibrates both triads from one list of observations by the least squares above.
pub fn calibrate(observations: &[Observation], options: &SolveOptions) -> Result<ImuCalibration> {
    let gyro = fit_triad(Triad::Gyro, observations, options.gyro_noise_density)?;
    let accel = fit_triad(Triad::Accel, observations, options.accel_noise_density)?;
    let model = ImuModel::new(gyro.model()?, accel.model()?);
    Ok(ImuCalibration {
        model,
        gyro,
        accel,
        method: CalibrationMethod::LeastSquares,
    })
}

/// Fits one triad from the observations that carry a part for it: [`validate_observations`],
/// then per sensor row [`RowDesign::new`] (the weighted, equilibrated design) and
/// [`RowDesign::solve`] (SVD, rank, refined solution, covariance), then [`triad_residuals`] and
/// the covariance of the 12 parameters.
pub fn fit_triad(
    triad: Triad,
    observations: &[Observation],
    noise_density: Option<f64>,
) -> Result<TriadFit> {
    let used = validate_observations(triad, observations)?;
    let weights = run_weights(&used, noise_density);
    let mut k = Matrix3::zeros();
    let mut bias = Vector3::zeros();
    let mut condition_number: f64 = 0.0;
    let mut condition_weighted_normal: f64 = 0.0;
    let mut row_cov = [Matrix4::zeros(); 3];
    for row in 0..3 {
        let design = RowDesign::new(&used, row, &weights.normalised);
        let solution = design.solve(triad, &used, row)?;
        for j in 0..3 {
            k[(row, j)] = solution.parameters[j];
        }
        bias[row] = solution.parameters[3];
        // Back to the unnormalised weights for the covariance.
        row_cov[row] = solution.covariance / weights.max;
        // Conditioning as the notes quote it: cond(X) unweighted and unscaled, cond(XWXᵀ).
        condition_number = condition_number.max(condition(design.unweighted()));
        condition_weighted_normal =
            condition_weighted_normal.max(condition(&design.weighted).powi(2));
    }
    let residuals = triad_residuals(&k, &bias, &used);
    let dof = used.len().saturating_sub(4);
    let variance_scale = match noise_density {
        Some(_) => Some(Vector3::repeat(1.0)),
        None if dof > 0 => Some(Vector3::from_fn(|row, _| {
            weights
                .absolute
                .iter()
                .zip(&residuals)
                .map(|(w, (_, res))| w * res[row] * res[row])
                .sum::<f64>()
                / dof as f64
        })),
        None => None,
    };
    let covariance = variance_scale.map(|scale| parameter_covariance(&k, &row_cov, &scale));
    let mut warnings = Vec::new();
    if condition_weighted_normal > CONDITION_WARNING {
        warnings.push(CalibrationWarning::IllConditioned {
            triad,
            condition: condition_weighted_normal,
            limit: CONDITION_WARNING,
        });
    }
    Ok(TriadFit {
        k,
        bias,
        rank: 4,
        condition_number,
        condition_weighted_normal,
        residuals,
        dof,
        covariance,
        warnings,
    })
}

/// The observations that inform `triad`, checked: at least one, every mean finite, every
/// duration positive.
pub fn validate_observations(
    triad: Triad,
    observations: &[Observation],
) -> Result<Vec<(&Observation, &TriadObservation)>> {
    let used: Vec<(&Observation, &TriadObservation)> = observations
        .iter()
        .filter_map(|o| part(triad, o).map(|p| (o, p)))
        .collect();
    if used.is_empty() {
        return Err(Error::TooFewRuns {
            what: "a triad fit",
            needed: 4,
            found: 0,
        });
    }
    for (index, (o, part)) in used.iter().enumerate() {
        let finite = part
            .output
            .iter()
            .chain(part.input_per_sensor.iter().flat_map(|x| x.iter()))
            .all(|v| v.is_finite());
        if !finite {
            return Err(Error::NonFiniteSample {
                label: o.label.clone(),
                index,
                what: "mean input or output",
            });
        }
        if !(o.duration_s.is_finite() && o.duration_s > 0.0) {
            return Err(Error::InvalidRun {
                label: o.label.clone(),
                reason: format!("duration {} s must be positive", o.duration_s),
            });
        }
    }
    Ok(used)
}

/// The weight of each run, `T_r` or `T_r/σ²`, and normalised by the largest (the solution depends
/// only on the ratios; equal weights are then exactly 1 and add no rounding).
struct RunWeights {
    absolute: Vec<f64>,
    normalised: Vec<f64>,
    max: f64,
}

fn run_weights(
    used: &[(&Observation, &TriadObservation)],
    noise_density: Option<f64>,
) -> RunWeights {
    let absolute: Vec<f64> = used
        .iter()
        .map(|(o, _)| match noise_density {
            Some(sigma) => o.duration_s / (sigma * sigma),
            None => o.duration_s,
        })
        .collect();
    let max = absolute.iter().copied().fold(0.0, f64::max);
    let normalised = absolute.iter().map(|w| w / max).collect();
    RunWeights {
        absolute,
        normalised,
        max,
    }
}

/// The design of one sensor row, `A = diag(√w) [x̄_rᵀ 1]` (R×4), and its equilibration.
pub struct RowDesign {
    /// `diag(√w) X`.
    weighted: Mat<f64>,
    /// `A` with unit column norms.
    equilibrated: Mat<f64>,
    /// The column norms of `A`.
    norms: [f64; 4],
    /// `√w` per run.
    sqrt_w: Vec<f64>,
    /// The unweighted design `X`.
    x: Mat<f64>,
}

/// One row's solution: `(K_i0, K_i1, K_i2, b_i)` and its covariance for unit normalised weights.
pub struct RowSolution {
    /// The four unknowns.
    pub parameters: Vector4<f64>,
    /// Their covariance (normalised weights, σ² = 1).
    pub covariance: Matrix4<f64>,
}

impl RowDesign {
    /// The weighted and equilibrated design of sensor row `row`, with the run weights normalised
    /// by the largest.
    pub fn new(
        used: &[(&Observation, &TriadObservation)],
        row: usize,
        normalised_weights: &[f64],
    ) -> Self {
        let r = used.len();
        let design = |i: usize, j: usize| {
            let x = &used[i].1.input_per_sensor[row];
            if j < 3 { x[j] } else { 1.0 }
        };
        let sqrt_w: Vec<f64> = normalised_weights.iter().map(|w| w.sqrt()).collect();
        let weighted = Mat::<f64>::from_fn(r, 4, |i, j| sqrt_w[i] * design(i, j));
        let norms: [f64; 4] = core::array::from_fn(|j| {
            (0..r)
                .map(|i| weighted[(i, j)] * weighted[(i, j)])
                .sum::<f64>()
                .sqrt()
        });
        let equilibrated = Mat::<f64>::from_fn(r, 4, |i, j| {
            if norms[j] > 0.0 {
                weighted[(i, j)] / norms[j]
            } else {
                0.0
            }
        });
        Self {
            weighted,
            equilibrated,
            norms,
            sqrt_w,
            x: Mat::<f64>::from_fn(r, 4, design),
        }
    }

    /// The unweighted design `X` (for the condition number the notes quote).
    pub fn unweighted(&self) -> &Mat<f64> {
        &self.x
    }

    /// Solves the row by SVD: rank check naming the inseparable unknowns, `p = D⁻¹ V Σ⁻¹ Uᵀ (√w ȳ)`
    /// refined twice with residuals in twice the working precision, covariance
    /// `D⁻¹ V Σ⁻² Vᵀ D⁻¹`.
    pub fn solve(
        &self,
        triad: Triad,
        used: &[(&Observation, &TriadObservation)],
        row: usize,
    ) -> Result<RowSolution> {
        let r = used.len();
        // A decomposition that does not converge (not seen for finite data) determines nothing.
        let svd = self.equilibrated.svd().map_err(|_| Error::RankDeficient {
            triad: triad.name(),
            rank: 0,
            inseparable: UNKNOWN_NAMES.to_vec(),
        })?;
        let s = svd.S().column_vector();
        let n_sv = r.min(4);
        let s_max = if n_sv > 0 { s[0] } else { 0.0 };
        let row_rank = (0..n_sv).filter(|&j| s[j] > RANK_TOLERANCE * s_max).count();
        if row_rank < 4 {
            let v = svd.V();
            let mut involved = [false; 4];
            for col in row_rank..4 {
                for (j, flag) in involved.iter_mut().enumerate() {
                    if v[(j, col)].abs() > 0.1 {
                        *flag = true;
                    }
                }
            }
            let inseparable = (0..4)
                .filter(|&j| involved[j])
                .map(|j| UNKNOWN_NAMES[j])
                .collect();
            return Err(Error::RankDeficient {
                triad: triad.name(),
                rank: row_rank,
                inseparable,
            });
        }
        let (u, v) = (svd.U(), svd.V());
        let norms = &self.norms;
        let solve = |rhs: &[f64]| -> Vector4<f64> {
            let mut p = Vector4::zeros();
            for m in 0..4 {
                let coef = (0..r).map(|i| u[(i, m)] * rhs[i]).sum::<f64>() / s[m];
                for j in 0..4 {
                    p[j] += v[(j, m)] * coef / norms[j];
                }
            }
            p
        };
        let b: Vec<f64> = (0..r)
            .map(|i| self.sqrt_w[i] * used[i].1.output[row])
            .collect();
        let mut p = solve(&b);
        // Iterative refinement with residuals computed by error-free transformations from the
        // original data: the solution is then accurate to the last digits of the data, as the
        // closed form (8) is (docs/calibration.md §2.10 T2: errors <= 1e-15 from full-precision outputs).
        for _ in 0..2 {
            let residual: Vec<f64> = (0..r)
                .map(|i| {
                    let x = &used[i].1.input_per_sensor[row];
                    self.sqrt_w[i]
                        * dot2(
                            &[used[i].1.output[row], -x.x, -x.y, -x.z, -1.0],
                            &[1.0, p[0], p[1], p[2], p[3]],
                        )
                })
                .collect();
            p += solve(&residual);
        }
        let mut cov = Matrix4::zeros();
        for m in 0..4 {
            let inv_s2 = 1.0 / (s[m] * s[m]);
            for j in 0..4 {
                for l in 0..4 {
                    cov[(j, l)] += v[(j, m)] * v[(l, m)] * inv_s2 / (norms[j] * norms[l]);
                }
            }
        }
        Ok(RowSolution {
            parameters: p,
            covariance: cov,
        })
    }
}

/// Per-run residuals `ȳ_r − K x̄_r − b` (output units), labelled.
pub fn triad_residuals(
    k: &Matrix3<f64>,
    bias: &Vector3<f64>,
    used: &[(&Observation, &TriadObservation)],
) -> Vec<(String, Vector3<f64>)> {
    used.iter()
        .map(|(o, part)| {
            let fitted = Vector3::from_fn(|row, _| {
                k.row(row).dot(&part.input_per_sensor[row].transpose()) + bias[row]
            });
            (o.label.clone(), part.output - fitted)
        })
        .collect()
}

/// The bias of a triad whose `K` is known: the weighted mean of `ȳ_r − K x̄_r` (docs/calibration.md §5.1, §5.3:
/// the gyro bias of the static positions). Returns the bias and its standard deviation per axis
/// when the noise density is given.
pub fn fit_bias_known_k(
    triad: Triad,
    observations: &[Observation],
    k: &Matrix3<f64>,
    noise_density: Option<f64>,
) -> Result<(Vector3<f64>, Option<Vector3<f64>>)> {
    let mut sum = Vector3::zeros();
    let mut weights = 0.0;
    for o in observations {
        if let Some(part) = part(triad, o) {
            let w = o.duration_s;
            let predicted =
                Vector3::from_fn(|row, _| k.row(row).dot(&part.input_per_sensor[row].transpose()));
            sum += (part.output - predicted) * w;
            weights += w;
        }
    }
    if weights <= 0.0 {
        return Err(Error::TooFewRuns {
            what: "a bias fit",
            needed: 1,
            found: 0,
        });
    }
    let sigma = noise_density.map(|s| Vector3::repeat(s / weights.sqrt()));
    Ok((sum / weights, sigma))
}

/// `Σ x_i y_i` in twice the working precision (Ogita, Rump and Oishi's Dot2: error-free
/// products by FMA and error-free sums), rounded once at the end.
fn dot2(x: &[f64], y: &[f64]) -> f64 {
    let mut sum = 0.0f64;
    let mut err = 0.0f64;
    for (&a, &b) in x.iter().zip(y) {
        let prod = a * b;
        let prod_err = a.mul_add(b, -prod);
        let t = sum + prod;
        let z = t - sum;
        err += (sum - (t - z)) + (prod - z) + prod_err;
        sum = t;
    }
    sum + err
}

/// Ratio of the largest to the smallest singular value (infinite when singular).
fn condition(m: &Mat<f64>) -> f64 {
    match m.singular_values() {
        Ok(s) if !s.is_empty() => {
            let min = s[s.len() - 1];
            if s.len() < 4 || min == 0.0 {
                f64::INFINITY
            } else {
                s[0] / min
            }
        }
        _ => f64::INFINITY,
    }
}

/// Index of each row's (S_i, E_ij, E_ik, b_i) in the 12-parameter order.
const ROW_PARAM_INDEX: [[usize; 4]; 3] = [[0, 3, 4, 9], [1, 5, 6, 10], [2, 7, 8, 11]];

/// Propagates each row's covariance of `(K_i0, K_i1, K_i2, b_i)` to `(S_i, E_ij, E_ik, b_i)`.
fn parameter_covariance(
    k: &Matrix3<f64>,
    row_cov: &[Matrix4<f64>; 3],
    scale: &Vector3<f64>,
) -> [[f64; 12]; 12] {
    let mut out = [[0.0; 12]; 12];
    for row in 0..3 {
        // Unknown order within the row: K_i0, K_i1, K_i2, b_i. Output order: S_i, E_(others), b_i.
        let others: Vec<usize> = (0..3).filter(|&j| j != row).collect();
        let kii = k[(row, row)];
        let mut jac = Matrix4::zeros();
        jac[(0, row)] = 1.0;
        for (n, &j) in others.iter().enumerate() {
            jac[(1 + n, j)] = 1.0 / kii;
            jac[(1 + n, row)] = -k[(row, j)] / (kii * kii);
        }
        jac[(3, 3)] = 1.0;
        let c = jac * row_cov[row] * jac.transpose() * scale[row];
        let idx = ROW_PARAM_INDEX[row];
        for a in 0..4 {
            for b in 0..4 {
                out[idx[a]][idx[b]] = c[(a, b)];
            }
        }
    }
    out
}
