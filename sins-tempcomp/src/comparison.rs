//! Model comparison (feature `std`): leave-one-node-out cross-validation per parameter and
//! model, and the error against a known truth function on a dense temperature grid, printed as a
//! table in customary units (paper layout: gyro bias °/h, accelerometer bias µg, accelerometer
//! scale factor ppm).

use std::fmt;
use std::string::String;
use std::vec::Vec;

use sins_model::units::{DEG_PER_H, MICRO_G, PPM};

use crate::any::ModelSpec;
use crate::error::Result;
use crate::model::{ModelInfo, TemperatureModel};
use crate::params::PAPER_LAYOUT;
use crate::range::{OutOfRange, RangeGuard};
use crate::segments::SegmentCursor;
use crate::table::NodeTable;

/// One model's scores, per parameter of the layout (SI output units).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelScore<const P: usize> {
    /// The model's name.
    pub name: String,
    /// Leave-one-node-out: the largest absolute error at a left-out node, per parameter. End nodes
    /// are predicted by the policy's extrapolation.
    pub loocv_max: [f64; P],
    /// Leave-one-node-out: the RMS error over the left-out nodes, per parameter.
    pub loocv_rms: [f64; P],
    /// The largest absolute error against the truth on the grid, per parameter (when a truth
    /// is given).
    pub truth_max: Option<[f64; P]>,
    /// Floating-point operations per evaluation.
    pub flops: usize,
}

/// Leave-one-node-out errors of a model: `(max, rms)` per parameter.
pub fn leave_one_out<const P: usize>(
    table: &NodeTable,
    layout: &[usize; P],
    spec: ModelSpec,
    policy: OutOfRange,
) -> Result<([f64; P], [f64; P])> {
    let n = table.len();
    let mut max = [0.0f64; P];
    let mut sum2 = [0.0f64; P];
    for k in 0..n {
        let sub = table.without(k)?;
        let model = spec.build(&sub, layout)?;
        let (lo, hi) = sub.range_c();
        let (t, _) = RangeGuard::<f64>::new(policy, lo, hi)?.apply(table.temperatures_c()[k]);
        let mut v = [0.0; P];
        model.evaluate(&mut SegmentCursor::default(), t, &mut v);
        for j in 0..P {
            let e = (v[j] - table.row(k)[layout[j]]).abs();
            max[j] = max[j].max(e);
            sum2[j] += e * e;
        }
    }
    Ok((max, sum2.map(|s| (s / n as f64).sqrt())))
}

/// The largest absolute error of `model` against `truth` over `grid_c` (temperatures \[°C\]).
pub fn truth_error<const P: usize, M: TemperatureModel<P, Scalar = f64>>(
    model: &M,
    guard: &RangeGuard<f64>,
    truth: &dyn Fn(f64) -> [f64; P],
    grid_c: &[f64],
) -> [f64; P] {
    let mut cursor = M::Cursor::default();
    let mut max = [0.0f64; P];
    let mut v = [0.0; P];
    for &t in grid_c {
        let (te, _) = guard.apply(t);
        model.evaluate(&mut cursor, te, &mut v);
        let want = truth(t);
        for j in 0..P {
            max[j] = max[j].max((v[j] - want[j]).abs());
        }
    }
    max
}

/// The true paper-layout parameters at a temperature: `[G_b(3) rad/s, A_b(3) m/s², S_a(3)]`.
pub type TruthFn<'a> = &'a dyn Fn(f64) -> [f64; 9];

/// The comparison of several models on the paper's layout.
#[derive(Clone, Debug, PartialEq)]
pub struct ComparisonReport {
    /// One row per model.
    pub rows: Vec<ModelScore<9>>,
    /// The truth grid's range \[°C\], when a truth was given.
    pub grid_c: Option<(f64, f64)>,
}

/// Compares `specs` on the paper's layout of `table`; with `truth` (the true `[G_b(3) rad/s,
/// A_b(3) m/s², S_a(3)]` at a temperature), also on `grid_c`.
pub fn compare_paper_layout(
    table: &NodeTable,
    specs: &[ModelSpec],
    policy: OutOfRange,
    truth: Option<(TruthFn<'_>, &[f64])>,
) -> Result<ComparisonReport> {
    let (lo, hi) = table.range_c();
    let guard = RangeGuard::new(policy, lo, hi)?;
    let mut rows = Vec::with_capacity(specs.len());
    for &spec in specs {
        let model = spec.build(table, &PAPER_LAYOUT)?;
        let (loocv_max, loocv_rms) = leave_one_out(table, &PAPER_LAYOUT, spec, policy)?;
        let truth_max = truth.map(|(f, grid)| truth_error(&model, &guard, f, grid));
        rows.push(ModelScore {
            name: spec.name().into(),
            loocv_max,
            loocv_rms,
            truth_max,
            flops: model.flops_per_evaluation(),
        });
    }
    let grid_c = truth.and_then(|(_, g)| Some((*g.first()?, *g.last()?)));
    Ok(ComparisonReport { rows, grid_c })
}

fn group_max(v: &[f64; 9], group: usize, unit: f64) -> f64 {
    v[3 * group..3 * group + 3]
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()))
        / unit
}

impl fmt::Display for ComparisonReport {
    /// Worst axis of each parameter group.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let units = [DEG_PER_H, MICRO_G, PPM];
        writeln!(
            f,
            "| model | LOOCV max: gyro bias [°/h] | accel bias [µg] | accel SF [ppm] | truth max: gyro bias [°/h] | accel bias [µg] | accel SF [ppm] | flops |"
        )?;
        writeln!(f, "|---|---|---|---|---|---|---|---|")?;
        for r in &self.rows {
            write!(f, "| {} ", r.name)?;
            for (g, &unit) in units.iter().enumerate() {
                write!(f, "| {:.4} ", group_max(&r.loocv_max, g, unit))?;
            }
            for (g, &unit) in units.iter().enumerate() {
                match &r.truth_max {
                    Some(t) => write!(f, "| {:.4} ", group_max(t, g, unit))?,
                    None => write!(f, "| – ")?,
                }
            }
            writeln!(f, "| {} |", r.flops)?;
        }
        if let Some((lo, hi)) = self.grid_c {
            write!(
                f,
                "(truth errors over {lo}…{hi} °C; LOOCV over every node, end nodes extrapolated)"
            )?;
        }
        Ok(())
    }
}
