//! The error budget of the Table 1 experiment (docs/budget.md): the 3600 s navigation error that a
//! calibration plan and a temperature model leave, predicted by linear covariance analysis, with
//! each source's share.
//!
//! 1. **Node statistics** (docs/budget.md §9.2): the calibration error of each node is zero-mean with
//!    the least-squares covariance of its plan, computed from the design alone (exact mean
//!    inputs of every run, weights from the white-noise densities of the sensor), independent
//!    across nodes.
//! 2. **The temperature model as weights** (§9.3): every model is (to first order) linear in the
//!    node values, parameter by parameter, `p̂_j(T) = p̄_j(T) + Σ_i w_ij(T) e_ij`; `w_ij(T)` is
//!    found by perturbing node `i`, `p̄_j(T)` is the model fitted on the true node values, and
//!    `s_j(T) = p̄_j(T) − p_j(T)` is the *systematic* error it leaves for the true curves (the
//!    linear fit's bow).
//! 3. **Residual sensor errors** (§9.4): a parameter error `δp` leaves the compensated sensors
//!    the error `δx = −K⁻¹ (δK x + δb)` for the true input `x` (rate or specific force).
//! 4. **Propagation** (§9.1, [`sins_nav::analysis`]): over the 300 s alignment the analytic
//!    double-vector attitude absorbs the mean residual (`φ₀ = A ū`, `A` by differentiating the
//!    aligner); then 3600 s of pure-inertial navigation with the height held. One column per
//!    node error (6 nodes × 24 parameters), one for the systematic error, three white-noise
//!    covariances (ARW, VRW over the navigation, both averaged over the alignment).
//! 5. **Budget** (§9.5): the predicted mean `m` and covariance `P` of the final north and east
//!    errors; each source's share of the horizontal mean square `m_N² + m_E² + P_NN + P_EE`.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::Serialize;
use sins_calib::{
    InputModel, Knowledge, LeverArms, Plan, RunMeans, Site, SolveOptions, TableGeometry,
};
use sins_model::reference::ThermalTruth;
use sins_model::rotation::rotation_vector_from_quat;
use sins_model::units::{DEG_PER_SQRT_H, MICRO_G};
use sins_model::{Celsius, ImuModel, TemperatureNode, TriadModel};
use sins_nav::analysis::{AnalysisPoint, ErrorPropagation, NavMatrix, NavVector, SensorInput};
use sins_nav::{Earth, MotionProfile, NavState, TrajectoryGenerator, double_vector};
use sins_tempcomp::{
    CloseNodes, ModelSpec, NodeTable, OutOfRange, PAPER_LAYOUT, ParameterSet, TemperatureModel,
    ThermalCompensator,
};

use crate::experiment::{
    CHAMBER_C, CaseKey, Compensation, ExperimentConfig, PlanKind, SELF_HEATING_C, ScenarioKind,
    plans, run_temperature_c,
};

type Failure = Box<dyn std::error::Error + Send + Sync>;

/// A 24 × 24 parameter covariance (gyro then accelerometer, `ImuModel::params` order).
pub type ParamMatrix = SMatrix<f64, 24, 24>;
/// The residual-error Jacobian `∂[δω; δf]/∂p` (6 × 24).
pub type Jacobian = SMatrix<f64, 6, 24>;

/// The calibrated nodes' error statistics of one plan.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeStatistics {
    /// Node temperatures \[°C\].
    pub temperatures_c: Vec<f64>,
    /// The covariance of each node's 24 parameters.
    pub covariances: Vec<ParamMatrix>,
}

/// The noise densities of the experiment's sensor: ARW \[rad/√s\], VRW \[(m/s²)/√Hz\].
pub fn noise_densities(config: &ExperimentConfig) -> (f64, f64) {
    if config.noise {
        (
            config.arw_deg_per_sqrt_h * DEG_PER_SQRT_H,
            config.vrw_ug_per_sqrt_hz * MICRO_G,
        )
    } else {
        (0.0, 0.0)
    }
}

/// The node statistics of `plan` (docs/budget.md §9.2): the plan solved on the exact mean inputs of its
/// runs at each node temperature, with the noise densities as weights (the covariance depends on
/// the design only).
pub fn node_statistics(
    plan: &Plan,
    truth: &ThermalTruth,
    config: &ExperimentConfig,
) -> Result<NodeStatistics, Failure> {
    let site = Site::from_degrees(40.0, 0.0)?;
    let (arw, vrw) = noise_densities(config);
    let mut out = NodeStatistics {
        temperatures_c: Vec::new(),
        covariances: Vec::new(),
    };
    for chamber in CHAMBER_C {
        let t = chamber + SELF_HEATING_C;
        let model = truth.model_at(t)?;
        let means: Vec<RunMeans> = plan
            .runs
            .iter()
            .map(|p| {
                let x = p.run.mean_inputs(
                    &site,
                    &TableGeometry::default(),
                    &LeverArms::default(),
                    InputModel::Exact,
                );
                RunMeans::new(
                    model.gyro.measure_rate(&x.angular),
                    model.accel.measure_rate(&x.specific_force),
                    p.run.duration_s,
                )
            })
            .collect();
        let mut covariance = ParamMatrix::zeros();
        if arw > 0.0 || vrw > 0.0 {
            let options = SolveOptions {
                gyro_noise_density: Some(arw.max(1e-300)),
                accel_noise_density: Some(vrw.max(1e-300)),
            };
            let calibration = plan.solve(&means, &site, &Knowledge::default(), &options)?;
            let c = calibration
                .covariance()
                .ok_or("the plan's fit states no covariance")?;
            for (i, row) in c.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    covariance[(i, j)] = *v;
                }
            }
        }
        out.temperatures_c.push(t);
        out.covariances.push(covariance);
    }
    Ok(out)
}

/// The 24 parameters a compensator applies at temperature `t_c`: the modelled ones from the
/// model, the others at their node means.
fn parameters_at(
    comp: &mut ThermalCompensator<sins_tempcomp::AnyModel<9>, 9>,
    t_c: f64,
) -> [f64; 24] {
    let mut p = comp.model().basis().constants;
    let (v, _) = comp.parameters_at(t_c);
    for (slot, &index) in PAPER_LAYOUT.iter().enumerate() {
        p[index] = v[slot];
    }
    p
}

/// A temperature model seen as weights on the node errors (docs/budget.md §9.3), on a list of
/// temperatures.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelWeights {
    /// `w[k][i][j]`: the weight of node `i`'s parameter `j` at temperature `k`.
    pub weights: Vec<[[f64; 24]; 6]>,
    /// `s[k][j]`: the systematic error at temperature `k`.
    pub systematic: Vec<[f64; 24]>,
}

/// The nodes at the true curves' values.
fn true_nodes(
    truth: &ThermalTruth,
    temperatures_c: &[f64],
) -> Result<Vec<TemperatureNode>, Failure> {
    temperatures_c
        .iter()
        .map(|&t| Ok(TemperatureNode::new(Celsius(t), truth.model_at(t)?)))
        .collect()
}

fn compensator(
    spec: ModelSpec,
    nodes: &[TemperatureNode],
) -> Result<ThermalCompensator<sins_tempcomp::AnyModel<9>, 9>, Failure> {
    let table = NodeTable::new(nodes, ParameterSet::PAPER, CloseNodes::Merge)?;
    Ok(spec.compensator(&table, OutOfRange::default())?)
}

/// The perturbation of each parameter for the numerical weights (exact for the linear models;
/// PCHIP is differentiated at the true nodes).
const PERTURBATION: [f64; 24] = {
    let mut p = [1e-7; 24];
    let mut k = 9;
    while k < 12 {
        p[k] = 1e-10; // gyro bias [rad/s]
        k += 1;
    }
    p
};

/// The weights and systematic errors of `spec` fitted on `nodes_c` at `temperatures_c`.
pub fn model_weights(
    spec: ModelSpec,
    truth: &ThermalTruth,
    nodes_c: &[f64],
    temperatures_c: &[f64],
) -> Result<ModelWeights, Failure> {
    let nodes = true_nodes(truth, nodes_c)?;
    let mut base = compensator(spec, &nodes)?;
    let base_values: Vec<[f64; 24]> = temperatures_c
        .iter()
        .map(|&t| parameters_at(&mut base, t))
        .collect();
    let mut weights = vec![[[0.0; 24]; 6]; temperatures_c.len()];
    for i in 0..nodes.len().min(6) {
        let mut perturbed = nodes.clone();
        let mut p = perturbed[i].model.params();
        for j in 0..24 {
            p[j] += PERTURBATION[j];
        }
        perturbed[i] = TemperatureNode::new(
            perturbed[i].temperature,
            ImuModel::new(
                TriadModel::from_params(&core::array::from_fn(|j| p[j]))?,
                TriadModel::from_params(&core::array::from_fn(|j| p[12 + j]))?,
            ),
        );
        let mut comp = compensator(spec, &perturbed)?;
        for (k, &t) in temperatures_c.iter().enumerate() {
            let v = parameters_at(&mut comp, t);
            for j in 0..24 {
                weights[k][i][j] = (v[j] - base_values[k][j]) / PERTURBATION[j];
            }
        }
    }
    let systematic = temperatures_c
        .iter()
        .zip(&base_values)
        .map(|(&t, v)| {
            let p = truth.model_at(t)?.params();
            Ok(core::array::from_fn(|j| v[j] - p[j]))
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    Ok(ModelWeights {
        weights,
        systematic,
    })
}

/// `∂δx/∂p` of one triad at input `x`: `δx = −K⁻¹ (δK x + δb)` with `K = S (I + E)`.
fn triad_jacobian(model: &TriadModel, x: &Vector3<f64>) -> SMatrix<f64, 3, 12> {
    const OFF: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)];
    let k_inv = model.k_inv();
    let s = model.scale();
    let i_plus_e = Matrix3::identity() + model.misalignment();
    let ex = i_plus_e * x;
    let mut j = SMatrix::<f64, 3, 12>::zeros();
    for i in 0..3 {
        // ∂K/∂S_i x = e_i ((I+E) x)_i
        j.set_column(i, &(-k_inv.column(i) * ex[i]));
        // ∂/∂b_i = e_i
        j.set_column(9 + i, &(-k_inv.column(i)));
    }
    for (n, (r, c)) in OFF.into_iter().enumerate() {
        // ∂K/∂E_rc x = e_r S_r x_c
        j.set_column(3 + n, &(-k_inv.column(r) * (s[r] * x[c])));
    }
    j
}

/// The residual-error Jacobian of the compensated IMU at the true model and inputs.
pub fn residual_jacobian(model: &ImuModel, rate: &Vector3<f64>, force: &Vector3<f64>) -> Jacobian {
    let mut j = Jacobian::zeros();
    j.fixed_view_mut::<3, 12>(0, 0)
        .copy_from(&triad_jacobian(&model.gyro, rate));
    j.fixed_view_mut::<3, 12>(3, 12)
        .copy_from(&triad_jacobian(&model.accel, force));
    j
}

/// The alignment's sensitivity `φ₀ = A [δω̄; δf̄]` at a static true attitude (central
/// differences of the double-vector aligner of the experiment).
pub fn alignment_sensitivity(
    truth: &NavState,
    earth: &Earth,
) -> Result<SMatrix<f64, 3, 6>, Failure> {
    let c_n_b = truth.attitude_enu().dcm().transpose();
    let w = c_n_b * earth.earth_rate_enu(truth.lat_rad());
    let f = c_n_b
        * Vector3::new(
            0.0,
            0.0,
            earth.gravity_magnitude(truth.lat_rad(), truth.height_m()),
        );
    let q_true = *truth.attitude_enu().quaternion();
    let mut a = SMatrix::<f64, 3, 6>::zeros();
    for k in 0..6 {
        let h = if k < 3 { 1e-10 } else { 1e-6 };
        let mut phi = [Vector3::zeros(); 2];
        for (n, sign) in [1.0, -1.0].into_iter().enumerate() {
            let (mut dw, mut df) = (w, f);
            if k < 3 {
                dw[k] += sign * h;
            } else {
                df[k - 3] += sign * h;
            }
            let q = double_vector(&dw, &df)?;
            phi[n] = rotation_vector_from_quat(&(q_true * q.inverse()));
        }
        a.set_column(k, &((phi[0] - phi[1]) / (2.0 * h)));
    }
    Ok(a)
}

/// One scenario prepared for prediction: the propagation, the residual Jacobians and
/// temperatures per step, the alignment.
pub struct PreparedScenario {
    /// Which run.
    pub kind: ScenarioKind,
    /// The propagation over the navigation.
    pub propagation: ErrorPropagation,
    /// Step length \[s\].
    pub step_s: f64,
    /// Steps of the alignment window (before the propagation).
    pub align_steps: usize,
    /// Sensor temperature at the middle of every step (alignment first) \[°C\].
    pub temperatures_c: Vec<f64>,
    /// The residual Jacobian at every step.
    pub jacobians: Vec<Jacobian>,
    /// The alignment sensitivity.
    pub alignment: SMatrix<f64, 3, 6>,
}

/// Prepares a scenario of the experiment at steps of `step_s`.
pub fn prepare(
    kind: ScenarioKind,
    config: &ExperimentConfig,
    truth: &ThermalTruth,
    step_s: f64,
) -> Result<PreparedScenario, Failure> {
    let earth = Earth::wgs84();
    let profile = match kind {
        ScenarioKind::Vehicle => MotionProfile::vehicle_route(config.static_s, config.navigate_s),
        ScenarioKind::Static => MotionProfile::parked(config.static_s + config.navigate_s),
    };
    let mut generator = TrajectoryGenerator::new(&profile, earth, 1.0 / step_s)?;
    let _ = generator.initial_state();
    let samples: Vec<_> = generator.collect();
    let points = AnalysisPoint::from_generated(&samples);
    let align_steps = (config.static_s / step_s).round() as usize;
    let mut temperatures_c = Vec::with_capacity(points.len());
    let mut jacobians = Vec::with_capacity(points.len());
    for g in &samples {
        let mid = (g.imu.time_ns as f64 - 0.5 * g.imu.interval_ns as f64) * 1e-9;
        let t = run_temperature_c(mid);
        let model = truth.model_at(t)?;
        let dt = g.imu.interval_s();
        temperatures_c.push(t);
        jacobians.push(residual_jacobian(
            &model,
            &(g.imu.gyro / dt),
            &(g.imu.accel / dt),
        ));
    }
    let start = samples[align_steps - 1].truth;
    let alignment = alignment_sensitivity(&start, &earth)?;
    let propagation = ErrorPropagation::new(&start, &points[align_steps..], &earth, true)?;
    Ok(PreparedScenario {
        kind,
        propagation,
        step_s,
        align_steps,
        temperatures_c,
        jacobians,
        alignment,
    })
}

/// The budget's sources (docs/budget.md §9.5), in report order.
pub const SOURCES: [&str; 15] = [
    "gyro bias x",
    "gyro bias y",
    "gyro bias z",
    "accel bias x",
    "accel bias y",
    "accel bias z",
    "gyro scale factor",
    "accel scale factor",
    "gyro misalignment",
    "accel misalignment",
    "correlation between calibration errors",
    "temperature-model residual",
    "ARW",
    "VRW",
    "initial alignment (noise)",
];

/// The parameter groups (the first ten [`SOURCES`]).
const SYSTEMATIC_GROUPS: usize = 10;

/// The source of parameter `j` (index into [`SOURCES`]).
fn source_of(j: usize) -> usize {
    match j {
        0..=2 => 6,
        3..=8 => 8,
        9..=11 => j - 9,
        12..=14 => 7,
        15..=20 => 9,
        _ => 3 + (j - 21),
    }
}

/// The prediction for one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Prediction {
    /// The final north and east errors (the table1 JSON's contract keys).
    pub predicted: PredictedErrors,
    /// Each source's share of the predicted horizontal RMS \[m\] (signed square root of its
    /// contribution to the mean square; the shares' squares add up to the mean square).
    pub budget: BTreeMap<&'static str, f64>,
    /// The same for the north error alone.
    pub budget_north: BTreeMap<&'static str, f64>,
    /// The same for the east error alone.
    pub budget_east: BTreeMap<&'static str, f64>,
    /// Predicted horizontal RMS at the end \[m\].
    pub horizontal_rms_m: f64,
    /// The systematic (temperature-model) error at the end split by the parameter group whose
    /// residual causes it: `[north, east, north through the alignment, east through the
    /// alignment]` \[m\] (the first two add up to the predicted means; the last two are the
    /// parts due to the attitude error the alignment made of the residual at its time).
    pub residual_by_source: BTreeMap<&'static str, [f64; 4]>,
    /// `(time after alignment [s], north mean, east mean, north sigma, east sigma [m])` every
    /// 60 s.
    pub curve: Vec<[f64; 5]>,
}

/// The predicted final errors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PredictedErrors {
    /// Mean north error \[m\].
    pub north_mean_m: f64,
    /// Mean east error \[m\].
    pub east_mean_m: f64,
    /// Standard deviation of the north error \[m\].
    pub north_sigma_m: f64,
    /// Standard deviation of the east error \[m\].
    pub east_sigma_m: f64,
    /// RMS north error \[m\].
    pub north_rms_m: f64,
    /// RMS east error \[m\].
    pub east_rms_m: f64,
}

fn signed_root(x: f64) -> f64 {
    x.signum() * x.abs().sqrt()
}

/// The prediction for one scenario and compensation (docs/budget.md §9.1–§9.5). `weights` is `None` for the
/// true curves (no calibration error, no systematic error).
pub fn predict(
    scenario: &PreparedScenario,
    nodes: &NodeStatistics,
    weights: Option<&ModelWeights>,
    config: &ExperimentConfig,
) -> Prediction {
    let n_nodes = nodes.covariances.len();
    let random_n = n_nodes * 24;
    // After the systematic columns, the same again without their alignment part (to tell what
    // the alignment absorbed from what the navigation integrated).
    let columns_n = if weights.is_some() {
        random_n + 2 * SYSTEMATIC_GROUPS
    } else {
        0
    };
    // Column c < n_nodes·24: node c / 24, parameter c % 24; then the systematic error of each
    // parameter group (sources 0..10).
    let input = |k: usize, c: usize| -> SensorInput {
        let Some(w) = weights else {
            return SensorInput::zeros();
        };
        let jac = &scenario.jacobians[k];
        if c >= random_n {
            let group = (c - random_n) % SYSTEMATIC_GROUPS;
            let s = SVector::<f64, 24>::from_fn(|j, _| {
                if source_of(j) == group {
                    w.systematic[k][j]
                } else {
                    0.0
                }
            });
            jac * s
        } else {
            let (i, j) = (c / 24, c % 24);
            jac.column(j) * w.weights[k][i][j]
        }
    };
    // Alignment: the mean residual over the window, through the aligner.
    let align = scenario.align_steps;
    let mut columns: Vec<NavVector> = (0..columns_n)
        .map(|c| {
            let mut x = NavVector::zeros();
            if c < random_n + SYSTEMATIC_GROUPS {
                let mean = (0..align).map(|k| input(k, c)).sum::<SensorInput>() / align as f64;
                x.fixed_rows_mut::<3>(6)
                    .copy_from(&(scenario.alignment * mean));
            }
            x
        })
        .collect();
    let record = (60.0 / scenario.step_s).round().max(1.0) as usize;
    let covariance_of =
        |cols: &[NavVector]| -> (Vector3<f64>, SMatrix<f64, 2, 2>, Vec<SMatrix<f64, 2, 2>>) {
            // (mean E N U of the systematic columns, random covariance of (N, E), per-source parts)
            let mean = if columns_n > 0 {
                cols[random_n..random_n + SYSTEMATIC_GROUPS]
                    .iter()
                    .map(|c| c.fixed_rows::<3>(0).into_owned())
                    .sum()
            } else {
                Vector3::zeros()
            };
            let mut total = SMatrix::<f64, 2, 2>::zeros();
            let mut parts = vec![SMatrix::<f64, 2, 2>::zeros(); SOURCES.len()];
            for i in 0..if columns_n > 0 { n_nodes } else { 0 } {
                let r = SMatrix::<f64, 2, 24>::from_fn(|row, j| cols[i * 24 + j][1 - row]);
                let cov = &nodes.covariances[i];
                total += r * cov * r.transpose();
                for source in 0..10 {
                    let mut masked = r;
                    for j in 0..24 {
                        if source_of(j) != source {
                            masked.column_mut(j).fill(0.0);
                        }
                    }
                    parts[source] += masked * cov * masked.transpose();
                }
            }
            (mean, total, parts)
        };
    let mut curve_random: Vec<(usize, Vector3<f64>, SMatrix<f64, 2, 2>)> = Vec::new();
    let mut residual_by_source: BTreeMap<&'static str, [f64; 4]> = BTreeMap::new();
    let mut finals = None;
    let steps = scenario.propagation.len();
    scenario.propagation.propagate_columns(
        &mut columns,
        |k, c| input(align + k, c),
        |k, cols| {
            if k % record == record - 1 || k + 1 == steps {
                let (m, p, parts) = covariance_of(cols);
                curve_random.push((k, m, p));
                if k + 1 == steps {
                    finals = Some((m, p, parts));
                    if columns_n > 0 {
                        for g in 0..SYSTEMATIC_GROUPS {
                            let (c, nav) =
                                (&cols[random_n + g], &cols[random_n + SYSTEMATIC_GROUPS + g]);
                            residual_by_source
                                .insert(SOURCES[g], [c[1], c[0], c[1] - nav[1], c[0] - nav[0]]);
                        }
                    }
                }
            }
        },
    );
    // White noise: ARW and VRW over the navigation; both averaged over the alignment window.
    let (arw, vrw) = noise_densities(config);
    let t_align = align as f64 * scenario.step_s;
    let a = &scenario.alignment;
    let mut sigma_u = SMatrix::<f64, 6, 6>::zeros();
    for i in 0..3 {
        sigma_u[(i, i)] = arw * arw / t_align;
        sigma_u[(3 + i, 3 + i)] = vrw * vrw / t_align;
    }
    let mut p_align = NavMatrix::zeros();
    p_align
        .fixed_view_mut::<3, 3>(6, 6)
        .copy_from(&(a * sigma_u * a.transpose()));
    let ne = |p: &NavMatrix| SMatrix::<f64, 2, 2>::new(p[(1, 1)], p[(1, 0)], p[(0, 1)], p[(0, 0)]);
    let mut white: [Vec<SMatrix<f64, 2, 2>>; 3] = Default::default();
    for (n, (p0, arw_n, vrw_n)) in [
        (NavMatrix::zeros(), arw, 0.0),
        (NavMatrix::zeros(), 0.0, vrw),
        (p_align, 0.0, 0.0),
    ]
    .into_iter()
    .enumerate()
    {
        scenario
            .propagation
            .propagate_white_noise(&p0, arw_n, vrw_n, |k, p| {
                if k % record == record - 1 || k + 1 == steps {
                    white[n].push(ne(p));
                }
            });
    }
    let (m, p_random, parts) = finals.unwrap_or((
        Vector3::zeros(),
        SMatrix::zeros(),
        vec![SMatrix::zeros(); SOURCES.len()],
    ));
    let last = white[0].len() - 1;
    let p_white = white[0][last] + white[1][last] + white[2][last];
    let p = p_random + p_white;
    let (mn, me) = (m.y, m.x);
    let predicted = PredictedErrors {
        north_mean_m: mn,
        east_mean_m: me,
        north_sigma_m: p[(0, 0)].max(0.0).sqrt(),
        east_sigma_m: p[(1, 1)].max(0.0).sqrt(),
        north_rms_m: (mn * mn + p[(0, 0)]).max(0.0).sqrt(),
        east_rms_m: (me * me + p[(1, 1)]).max(0.0).sqrt(),
    };
    // Contributions to the mean squares (north, east).
    let mut contrib = vec![[0.0; 2]; SOURCES.len()];
    let mut calibration_sum = [0.0; 2];
    for source in 0..10 {
        for axis in 0..2 {
            contrib[source][axis] = parts[source][(axis, axis)];
            calibration_sum[axis] += parts[source][(axis, axis)];
        }
    }
    for axis in 0..2 {
        contrib[10][axis] = p_random[(axis, axis)] - calibration_sum[axis];
        contrib[11][axis] = [mn * mn, me * me][axis];
        contrib[12][axis] = white[0][last][(axis, axis)];
        contrib[13][axis] = white[1][last][(axis, axis)];
        contrib[14][axis] = white[2][last][(axis, axis)];
    }
    let mut budget = BTreeMap::new();
    let mut budget_north = BTreeMap::new();
    let mut budget_east = BTreeMap::new();
    for (s, name) in SOURCES.iter().enumerate() {
        budget.insert(*name, signed_root(contrib[s][0] + contrib[s][1]));
        budget_north.insert(*name, signed_root(contrib[s][0]));
        budget_east.insert(*name, signed_root(contrib[s][1]));
    }
    let curve = curve_random
        .iter()
        .enumerate()
        .map(|(r, (k, m, pr))| {
            let pw = white[0][r] + white[1][r] + white[2][r];
            let t = (*k + 1) as f64 * scenario.step_s;
            [
                t,
                m.y,
                m.x,
                (pr[(0, 0)] + pw[(0, 0)]).max(0.0).sqrt(),
                (pr[(1, 1)] + pw[(1, 1)]).max(0.0).sqrt(),
            ]
        })
        .collect();
    Prediction {
        predicted,
        budget,
        budget_north,
        budget_east,
        horizontal_rms_m: (mn * mn + me * me + p[(0, 0)] + p[(1, 1)]).max(0.0).sqrt(),
        residual_by_source,
        curve,
    }
}

/// Every case of the experiment predicted: per scenario, per `"<plan>+<model>"`.
pub type Budget = BTreeMap<ScenarioKind, BTreeMap<CaseKey, Prediction>>;

/// Predicts the cases of `plans_wanted` × `models` (and the true curves) on both scenarios.
pub fn predict_all(
    config: &ExperimentConfig,
    plans_wanted: &[PlanKind],
    models: &[ModelSpec],
    step_s: f64,
) -> Result<Budget, Failure> {
    let truth = ThermalTruth::new(config.nl);
    let all_plans = plans(config)?;
    let mut stats = BTreeMap::new();
    for (kind, plan) in &all_plans {
        if plans_wanted.contains(kind) {
            stats.insert(*kind, node_statistics(plan, &truth, config)?);
        }
    }
    let mut out: Budget = BTreeMap::new();
    for kind in ScenarioKind::ALL {
        let scenario = prepare(kind, config, &truth, step_s)?;
        let cases = out.entry(kind).or_default();
        for (plan, nodes) in &stats {
            for spec in models {
                let w = model_weights(
                    *spec,
                    &truth,
                    &nodes.temperatures_c,
                    &scenario.temperatures_c,
                )?;
                cases.insert(
                    CaseKey::model(*plan, *spec),
                    predict(&scenario, nodes, Some(&w), config),
                );
            }
            cases.insert(
                CaseKey::new(*plan, Compensation::Truth),
                predict(&scenario, nodes, None, config),
            );
        }
    }
    Ok(out)
}
