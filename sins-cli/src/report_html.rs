//! `sins integrate --report DIR/`: an HTML page with SVG figures of what the run did
//! (docs/filter.md §8.28), beside its `report.json`.
//!
//! The figures, from the run's own records (`sins_io::IntegrationSummary`): the track on a local
//! map (east/north metres from its first point) with the GNSS fixes, the rejected ones, the outages
//! and the resets;
//! the position, velocity and attitude sigmas over time; the GNSS position innovations with their
//! ±3σ; the position NIS with the 95% band of a chi-square with 3 degrees of freedom; the
//! sensor-error estimates with their ±1σ; and, with smoothing, the forward filter's horizontal
//! distance from the smoothed track.

use std::fmt::Write as _;

use plotters::prelude::*;
use sins_io::{GnssFile, IntegrationSummary, TrackPoint};
use sins_model::units::{DEG, DEG_PER_H, MICRO_G};

/// χ²(3) 2.5% and 97.5% quantiles.
const NIS_BAND_3: (f64, f64) = (0.2158, 9.3484);
const EARTH_RADIUS_M: f64 = 6_378_137.0;

/// A named series of points in one colour.
struct Series {
    name: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    /// Drawn as points rather than a line.
    dots: bool,
}

fn series(name: &str, points: Vec<(f64, f64)>, color: RGBColor, dots: bool) -> Series {
    Series {
        name: name.to_string(),
        points,
        color,
        dots,
    }
}

const AXES: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
];

/// One chart as SVG text; `band` shades a horizontal band (the NIS's).
fn chart(
    title: &str,
    x_desc: &str,
    y_desc: &str,
    all: &[Series],
    band: Option<(f64, f64)>,
    equal_axes: bool,
) -> Result<String, Box<dyn std::error::Error>> {
    let mut svg = String::new();
    {
        let points = all
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in points {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if let Some((a, b)) = band {
            y0 = y0.min(a);
            y1 = y1.max(b);
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if equal_axes {
            let half = 0.5 * (x1 - x0).max(y1 - y0);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            (x0, x1, y0, y1) = (cx - half, cx + half, cy - half, cy + half);
        }
        let pad = |a: f64, b: f64| 0.05 * (b - a).max(1e-9);
        let (px, py) = (pad(x0, x1), pad(y0, y1));
        let size = if equal_axes { (760, 700) } else { (900, 380) };
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))?;
        c.configure_mesh().x_desc(x_desc).y_desc(y_desc).draw()?;
        if let Some((a, b)) = band {
            c.draw_series(std::iter::once(Rectangle::new(
                [(x0 - px, a), (x1 + px, b)],
                RGBColor(200, 200, 200).mix(0.4).filled(),
            )))?
            .label("χ²(3) 95% band")
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 4), (x + 18, y + 4)],
                    RGBColor(200, 200, 200).filled(),
                )
            });
        }
        for s in all {
            let color = s.color;
            let finite = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite());
            if s.dots {
                let a = c.draw_series(finite.map(|p| Circle::new(p, 2, color.filled())))?;
                if !s.name.is_empty() {
                    a.label(s.name.clone())
                        .legend(move |(x, y)| Circle::new((x + 9, y), 3, color.filled()));
                }
            } else {
                let a = c.draw_series(LineSeries::new(finite, color.stroke_width(2)))?;
                if !s.name.is_empty() {
                    a.label(s.name.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
                }
            }
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}

/// A lighter shade (the ±σ lines).
fn light(c: RGBColor) -> RGBColor {
    let l = |x: u8| ((x as u16 + 2 * 255) / 3) as u8;
    RGBColor(l(c.0), l(c.1), l(c.2))
}

fn seconds(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

/// The HTML page of a run.
pub fn html(
    summary: &IntegrationSummary,
    gnss: &GnssFile,
    smooth: bool,
) -> Result<String, Box<dyn std::error::Error>> {
    let track = &summary.track;
    let Some(origin) = track.first().copied() else {
        return Err("no trajectory rows to report".into());
    };
    let local = |lat: f64, lon: f64| {
        (
            (lon - origin.lon_rad) * EARTH_RADIUS_M * origin.lat_rad.cos(),
            (lat - origin.lat_rad) * EARTH_RADIUS_M,
        )
    };
    let (first, last) = (
        origin.time_ns,
        track.last().map_or(origin.time_ns, |p| p.time_ns),
    );
    let fixes: Vec<_> = gnss
        .epochs
        .iter()
        .filter(|e| (first..=last).contains(&e.time_ns))
        .collect();
    let mut figures: Vec<(String, String)> = Vec::new();

    // 1. The track.
    let xy = |points: &[TrackPoint]| {
        points
            .iter()
            .map(|p| local(p.lat_rad, p.lon_rad))
            .collect::<Vec<_>>()
    };
    let mut map = vec![series(
        if smooth { "smoothed" } else { "forward" },
        xy(track),
        RGBColor(31, 119, 180),
        false,
    )];
    if !summary.forward_track.is_empty() {
        map.push(series(
            "forward",
            xy(&summary.forward_track),
            RGBColor(255, 127, 14),
            false,
        ));
    }
    map.push(series(
        "GNSS fixes",
        fixes.iter().map(|e| local(e.lat_rad, e.lon_rad)).collect(),
        RGBColor(120, 120, 120),
        true,
    ));
    // The fixes the filter rejected (the gate, or a deferral), marked over the others.
    let rejected: std::collections::HashSet<i64> = summary
        .gnss_reports
        .iter()
        .filter(|r| !r.accepted)
        .map(|r| r.time_ns)
        .collect();
    let rejected_fixes: Vec<(f64, f64)> = fixes
        .iter()
        .filter(|e| rejected.contains(&e.time_ns))
        .map(|e| local(e.lat_rad, e.lon_rad))
        .collect();
    if !rejected_fixes.is_empty() {
        map.push(series(
            "rejected fixes",
            rejected_fixes,
            RGBColor(214, 39, 40),
            true,
        ));
    }
    for w in fixes.windows(2) {
        if seconds(w[1].time_ns - w[0].time_ns) >= sins_nav::filter::OUTAGE_S {
            let stretch: Vec<TrackPoint> = track
                .iter()
                .filter(|p| (w[0].time_ns..=w[1].time_ns).contains(&p.time_ns))
                .copied()
                .collect();
            map.push(series(
                &format!(
                    "outage {:.1}–{:.1} s",
                    seconds(w[0].time_ns),
                    seconds(w[1].time_ns)
                ),
                xy(&stretch),
                RGBColor(214, 39, 40),
                false,
            ));
        }
    }
    let report = summary.report();
    let resets: Vec<(f64, f64)> = summary
        .resets
        .iter()
        .filter_map(|r| {
            let k = track
                .partition_point(|p| p.time_ns < r.time_ns)
                .min(track.len() - 1);
            track.get(k).map(|p| local(p.lat_rad, p.lon_rad))
        })
        .collect();
    if !resets.is_empty() {
        map.push(series("resets", resets, RGBColor(148, 103, 189), true));
    }
    figures.push((
        "The track (east, north from its start)".into(),
        chart("Track", "east [m]", "north [m]", &map, None, true)?,
    ));

    // 2-4. Sigmas.
    let t = |p: &TrackPoint| seconds(p.time_ns);
    let names = ["east", "north", "up"];
    let sig = |f: &dyn Fn(&TrackPoint) -> [f64; 3], labels: [&str; 3]| -> Vec<Series> {
        (0..3)
            .map(|i| {
                series(
                    labels[i],
                    track.iter().map(|p| (t(p), f(p)[i])).collect(),
                    AXES[i],
                    false,
                )
            })
            .collect()
    };
    figures.push((
        "Position sigmas".into(),
        chart(
            "Position 1σ",
            "time [s]",
            "[m]",
            &sig(&|p| p.sigmas.position_enu_m.into(), names),
            None,
            false,
        )?,
    ));
    figures.push((
        "Velocity sigmas".into(),
        chart(
            "Velocity 1σ",
            "time [s]",
            "[m/s]",
            &sig(&|p| p.sigmas.velocity_enu_mps.into(), names),
            None,
            false,
        )?,
    ));
    figures.push((
        "Attitude sigmas".into(),
        chart(
            "Attitude 1σ",
            "time [s]",
            "[deg]",
            &sig(
                &|p| p.sigmas.attitude_rad.map(|a| a / DEG),
                ["roll", "pitch", "heading"],
            ),
            None,
            false,
        )?,
    ));

    // 5-6. Innovations and NIS.
    let reports = &summary.gnss_reports;
    let mut innovations = Vec::new();
    for i in 0..3 {
        innovations.push(series(
            names[i],
            reports
                .iter()
                .map(|r| (seconds(r.time_ns), r.innovation_enu_m[i]))
                .collect(),
            AXES[i],
            true,
        ));
    }
    innovations.push(series(
        "±3σ (horizontal)",
        reports
            .iter()
            .map(|r| {
                (
                    seconds(r.time_ns),
                    3.0 * r.innovation_sigma_enu_m[0].max(r.innovation_sigma_enu_m[1]),
                )
            })
            .collect(),
        RGBColor(80, 80, 80),
        false,
    ));
    innovations.push(series(
        "",
        reports
            .iter()
            .map(|r| {
                (
                    seconds(r.time_ns),
                    -3.0 * r.innovation_sigma_enu_m[0].max(r.innovation_sigma_enu_m[1]),
                )
            })
            .collect(),
        RGBColor(80, 80, 80),
        false,
    ));
    figures.push((
        "GNSS position innovations (predicted − measured)".into(),
        chart("Innovations", "time [s]", "[m]", &innovations, None, false)?,
    ));
    let nis = vec![
        series(
            "applied",
            reports
                .iter()
                .filter(|r| r.accepted && r.nis.is_finite())
                .map(|r| (seconds(r.time_ns), r.nis))
                .collect(),
            RGBColor(31, 119, 180),
            true,
        ),
        series(
            "rejected",
            reports
                .iter()
                .filter(|r| !r.accepted && r.nis.is_finite())
                .map(|r| (seconds(r.time_ns), r.nis))
                .collect(),
            RGBColor(214, 39, 40),
            true,
        ),
    ];
    figures.push((
        "GNSS position NIS".into(),
        chart(
            "NIS (3 dof)",
            "time [s]",
            "NIS",
            &nis,
            Some(NIS_BAND_3),
            false,
        )?,
    ));

    // 7. Sensor errors.
    let sensor = &summary.sensor_track;
    for (title, unit, label, pick) in [
        ("Gyro bias estimates ±1σ", DEG_PER_H, "[deg/h]", 0usize),
        ("Accelerometer bias estimates ±1σ", MICRO_G, "[µg]", 1usize),
    ] {
        let mut s = Vec::new();
        for i in 0..3 {
            let value = |e: &sins_nav::filter::SensorErrors| {
                let v = if pick == 0 {
                    e.gyro_bias_rfu_rad_s
                } else {
                    e.accel_bias_rfu_mps2
                };
                v[i] / unit
            };
            s.push(series(
                ["x", "y", "z"][i],
                sensor
                    .iter()
                    .map(|(t, e, _)| (seconds(*t), value(e)))
                    .collect(),
                AXES[i],
                false,
            ));
            s.push(series(
                "",
                sensor
                    .iter()
                    .map(|(t, e, g)| (seconds(*t), value(e) + value(g)))
                    .collect(),
                light(AXES[i]),
                false,
            ));
            s.push(series(
                "",
                sensor
                    .iter()
                    .map(|(t, e, g)| (seconds(*t), value(e) - value(g)))
                    .collect(),
                light(AXES[i]),
                false,
            ));
        }
        figures.push((
            format!("{title} (RFU body axes, forward filter)"),
            chart(title, "time [s]", label, &s, None, false)?,
        ));
    }

    // 8. Forward against smoothed.
    if !summary.forward_track.is_empty() {
        let mut gap = Vec::new();
        for p in &summary.forward_track {
            let k = track.partition_point(|q| q.time_ns < p.time_ns);
            if let Some(q) = track.get(k).filter(|q| q.time_ns == p.time_ns) {
                let (e0, n0) = local(p.lat_rad, p.lon_rad);
                let (e1, n1) = local(q.lat_rad, q.lon_rad);
                gap.push((seconds(p.time_ns), (e0 - e1).hypot(n0 - n1)));
            }
        }
        let sh: Vec<(f64, f64)> = track.iter().map(|p| (t(p), p.sigma_h_m)).collect();
        figures.push((
            "Forward filter against the smoothed solution".into(),
            chart(
                "Forward − smoothed (horizontal)",
                "time [s]",
                "[m]",
                &[
                    series("distance", gap, RGBColor(255, 127, 14), false),
                    series("smoothed 1σ horizontal", sh, RGBColor(31, 119, 180), false),
                ],
                None,
                false,
            )?,
        ));
    }

    let mut page = String::new();
    page.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>sins integrate report</title>\n<style>body{font-family:sans-serif;max-width:960px;margin:auto;padding:1em}figure{margin:1.5em 0}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}</style></head><body>\n<h1>sins integrate</h1>\n<table>\n");
    let kinds: Vec<String> = report
        .kinds
        .iter()
        .map(|k| {
            format!(
                "{}: {} applied, {} rejected, mean NIS {:.3} ({})",
                k.kind, k.applied, k.rejected, k.mean_nis, k.verdict
            )
        })
        .collect();
    for (k, v) in [
        ("rows", summary.rows.to_string()),
        (
            "solution",
            if smooth {
                "smoothed".into()
            } else {
                "forward".into()
            },
        ),
        (
            "GNSS fixes applied / rejected",
            format!("{} / {}", summary.applied, summary.rejected),
        ),
        ("resets", summary.resets.len().to_string()),
        (
            "GNSS outages drawn",
            format!(
                "{}",
                map.iter().filter(|s| s.name.starts_with("outage")).count()
            ),
        ),
        ("measurements", kinds.join("<br>")),
        ("warnings", summary.warnings().join("<br>")),
    ] {
        let _ = writeln!(page, "<tr><th>{k}</th><td>{v}</td></tr>");
    }
    page.push_str("</table>\n");
    for (k, (caption, svg)) in figures.iter().enumerate() {
        let _ = writeln!(
            page,
            "<figure id=\"figure-{}\">{svg}<figcaption>Figure {}: {caption}</figcaption></figure>",
            k + 1,
            k + 1
        );
    }
    page.push_str("</body></html>\n");
    Ok(page)
}
