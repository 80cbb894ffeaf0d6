//! SVG plots of the experiment (plotters, no system libraries): the paper's Figures 4 and 5 in
//! simulation (gyro bias, accelerometer bias and scale factor against temperature: truth curve,
//! calibrated nodes, linear fit, piecewise-linear) and the horizontal position error against time
//! per method.

use std::path::Path;

use sins_io::AtomicFile;

use plotters::prelude::*;
use sins_model::reference::ThermalTruth;
use sins_model::units::{DEG_PER_H, MICRO_G, PPM};
use sins_tempcomp::{ModelSpec, NodeTable, PAPER_LAYOUT, SegmentCursor, TemperatureModel};

use crate::experiment::{CaseKey, ExperimentResult, PlanKind, ScenarioKind};

type PlotResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// One parameter group of the paper layout: slots, unit, title, file name, offset to subtract.
struct Group {
    slots: [usize; 3],
    unit: f64,
    unit_label: &'static str,
    title: &'static str,
    file: &'static str,
    offset: f64,
}

const GROUPS: [Group; 3] = [
    Group {
        slots: [0, 1, 2],
        unit: DEG_PER_H,
        unit_label: "deg/h",
        title: "Gyro bias vs sensor temperature (Figure 4)",
        file: "gyro_bias.svg",
        offset: 0.0,
    },
    Group {
        slots: [3, 4, 5],
        unit: MICRO_G,
        unit_label: "µg",
        title: "Accelerometer bias vs sensor temperature (Figure 5)",
        file: "accel_bias.svg",
        offset: 0.0,
    },
    Group {
        slots: [6, 7, 8],
        unit: PPM,
        unit_label: "ppm",
        title: "Accelerometer scale-factor error vs sensor temperature (Figure 5)",
        file: "accel_scale.svg",
        offset: 1.0,
    },
];

fn truth_params(truth: &ThermalTruth, t: f64) -> [f64; 9] {
    let (g, a, s) = (
        truth.gyro_bias(t),
        truth.accel_bias(t),
        truth.accel_scale(t),
    );
    [g.x, g.y, g.z, a.x, a.y, a.z, s.x, s.y, s.z]
}

/// Writes every plot into `dir`. All are rendered in memory first and then written through
/// atomic files committed together: a failure leaves no new plot, never some of them.
pub fn write_all(result: &ExperimentResult, dir: &Path) -> PlotResult {
    std::fs::create_dir_all(dir)?;
    let truth = ThermalTruth::new(result.config.nl);
    let Some(seed) = result.seeds.first() else {
        return Ok(());
    };
    let table = &seed.calibration.tables[0].1;
    let mut rendered: Vec<(String, String)> = Vec::new();
    for group in &GROUPS {
        let mut svg = String::new();
        curves(&truth, table, group, &mut svg)?;
        rendered.push((group.file.to_string(), svg));
    }
    for (scenario, file) in [
        (ScenarioKind::Vehicle, "position_error_vehicle.svg"),
        (ScenarioKind::Static, "position_error_static.svg"),
    ] {
        let mut svg = String::new();
        errors(result, scenario, &mut svg)?;
        rendered.push((file.to_string(), svg));
    }
    let mut files = Vec::with_capacity(rendered.len());
    for (file, svg) in &rendered {
        let mut f = AtomicFile::create(dir.join(file))?;
        std::io::Write::write_all(&mut f, svg.as_bytes())?;
        files.push(f);
    }
    for f in files {
        f.commit()?;
    }
    Ok(())
}

fn curves(truth: &ThermalTruth, table: &NodeTable, group: &Group, svg: &mut String) -> PlotResult {
    let (lo, hi) = (-20.0, 60.0);
    let grid: Vec<f64> = (0..=160).map(|k| lo + k as f64 * 0.5).collect();
    let linear = ModelSpec::Linear.build(table, &PAPER_LAYOUT)?;
    let pwl = ModelSpec::PiecewiseLinear.build(table, &PAPER_LAYOUT)?;
    let eval = |m: &sins_tempcomp::AnyModel<9>, t: f64| {
        let mut v = [0.0; 9];
        m.evaluate(&mut SegmentCursor::default(), t, &mut v);
        v
    };
    let value = |v: &[f64; 9], slot: usize| (v[slot] - group.offset) / group.unit;
    let mut ymin = f64::MAX;
    let mut ymax = f64::MIN;
    for &t in &grid {
        for &slot in &group.slots {
            for v in [
                value(&truth_params(truth, t), slot),
                value(&eval(&linear, t), slot),
            ] {
                ymin = ymin.min(v);
                ymax = ymax.max(v);
            }
        }
    }
    let pad = 0.08 * (ymax - ymin);
    let root = SVGBackend::with_string(svg, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(group.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(lo..hi, (ymin - pad)..(ymax + pad))?;
    chart
        .configure_mesh()
        .x_desc("sensor temperature [°C]")
        .y_desc(group.unit_label)
        .draw()?;
    for (axis, &slot) in group.slots.iter().enumerate() {
        let color = COLORS[axis];
        let name = ["x", "y", "z"][axis];
        chart
            .draw_series(LineSeries::new(
                grid.iter()
                    .map(|&t| (t, value(&truth_params(truth, t), slot))),
                color.stroke_width(2),
            ))?
            .label(format!("{name}: truth"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        chart
            .draw_series(DashedLineSeries::new(
                grid.iter().map(|&t| (t, value(&eval(&linear, t), slot))),
                6,
                4,
                color.stroke_width(1),
            ))?
            .label(format!("{name}: linear fit"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(1))
            });
        let temps = table.temperatures_c();
        let (t0, t1) = (temps[0], temps[temps.len() - 1]);
        chart.draw_series(LineSeries::new(
            grid.iter()
                .filter(|&&t| t >= t0 && t <= t1)
                .map(|&t| (t, value(&eval(&pwl, t), slot))),
            color.mix(0.6).stroke_width(1),
        ))?;
        chart
            .draw_series(temps.iter().enumerate().map(|(k, &t)| {
                Circle::new(
                    (
                        t,
                        (table.params(k).unwrap()[PAPER_LAYOUT[slot]] - group.offset) / group.unit,
                    ),
                    4,
                    color.filled(),
                )
            }))?
            .label(format!("{name}: calibrated nodes + PWL"))
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}

fn errors(result: &ExperimentResult, scenario: ScenarioKind, svg: &mut String) -> PlotResult {
    let Some(seed) = result.seeds.first() else {
        return Ok(());
    };
    let series = &seed.series[&scenario];
    let hybrid_linear = CaseKey::model(PlanKind::Hybrid24, ModelSpec::Linear);
    let keys: Vec<&CaseKey> = series
        .keys()
        .filter(|k| k.plan == PlanKind::FourDirection || **k == hybrid_linear)
        .collect();
    let tmax = series
        .values()
        .flat_map(|s| s.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let ymax = keys
        .iter()
        .flat_map(|k| series[*k].iter().map(|p| p.1))
        .fold(0.1, f64::max)
        * 1.08;
    let root = SVGBackend::with_string(svg, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Horizontal position error, {scenario} run (seed {})",
                seed.seed
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..tmax, 0.0..ymax)?;
    chart
        .configure_mesh()
        .x_desc("time after alignment [s]")
        .y_desc("nmi")
        .draw()?;
    for (i, key) in keys.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                series[*key].iter().copied(),
                color.stroke_width(2),
            ))?
            .label(key.to_string())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}

/// A line chart of named series, written atomically to `path` (used by the `budget` binary
/// for the predicted error curves).
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> PlotResult {
    let xmax = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let ymax = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.1))
        .fold(0.1, f64::max)
        * 1.08;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 560)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..xmax, 0.0..ymax)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()?;
        for (i, (name, points)) in series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()?;
        root.present()?;
    }
    let mut file = AtomicFile::create(path)?;
    std::io::Write::write_all(&mut file, svg.as_bytes())?;
    file.commit()?;
    Ok(())
}
