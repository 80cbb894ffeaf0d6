//! The track of a run for a map viewer: KML (Google Earth, QGIS) and GeoJSON (any web map),
//! with the GNSS outages and the resets marked (docs/filter.md §8.26).
//!
//! The track is the written solution (smoothed with `--smooth`) decimated to one point per
//! [`TRACK_INTERVAL_NS`] (and the last row), kept by the run ([`IntegrationSummary::track`]).
//! Marked on it: each GNSS outage (consecutive fixes at least 5 s apart inside the
//! run) as the stretch of track it spans, each reset as a point with its reason, and the GNSS
//! fixes used as points. Coordinates are longitude, latitude in degrees and the ellipsoidal
//! height in metres, in their shortest round-trip form; KML clamps the track to the ground (its
//! absolute altitudes are above the geoid, not the ellipsoid).

use std::io::Write;
use std::string::String;
use std::vec::Vec;

use sins_model::units::DEG;
use sins_nav::filter::OUTAGE_S;

use crate::error::{Error, Result};
use crate::integrate::{GnssFile, IntegrationSummary};

/// One track point per this interval \[ns\] (1 s).
pub const TRACK_INTERVAL_NS: i64 = 1_000_000_000;

/// A point of the decimated track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackPoint {
    /// \[ns\].
    pub time_ns: i64,
    /// \[rad\].
    pub lat_rad: f64,
    /// \[rad\].
    pub lon_rad: f64,
    /// Ellipsoidal \[m\].
    pub height_m: f64,
    /// Horizontal position sigma `√(σ_e² + σ_n²)` \[m\].
    pub sigma_h_m: f64,
    /// Every sigma of the solution there.
    pub sigmas: sins_nav::filter::NavSigmas,
}

impl TrackPoint {
    /// The point of a navigation state and its sigmas.
    pub fn new(state: &sins_nav::NavState, sigmas: &sins_nav::filter::NavSigmas) -> Self {
        Self {
            time_ns: state.time_ns(),
            lat_rad: state.lat_rad(),
            lon_rad: state.lon_rad(),
            height_m: state.height_m(),
            sigma_h_m: sigmas.position_enu_m.x.hypot(sigmas.position_enu_m.y),
            sigmas: *sigmas,
        }
    }
}

/// Decimates a stream of points to one per [`TRACK_INTERVAL_NS`] and keeps the last.
#[derive(Clone, Debug, Default)]
pub(crate) struct TrackRecorder {
    points: Vec<TrackPoint>,
    tail: Option<TrackPoint>,
}

impl TrackRecorder {
    /// Offers a point.
    pub(crate) fn push(&mut self, point: TrackPoint) {
        if self
            .points
            .last()
            .is_none_or(|p| point.time_ns - p.time_ns >= TRACK_INTERVAL_NS)
        {
            self.points.push(point);
        }
        self.tail = Some(point);
    }

    /// The decimated points and the last one.
    pub(crate) fn take(&mut self) -> Vec<TrackPoint> {
        let mut points = core::mem::take(&mut self.points);
        if let Some(tail) = self.tail.take()
            && points.last() != Some(&tail)
        {
            points.push(tail);
        }
        points
    }
}

/// What the map shows.
struct Marks<'a> {
    track: &'a [TrackPoint],
    /// Outages `[start, end]` \[ns\] (the fixes around them).
    outages: Vec<(i64, i64)>,
    /// Resets: time \[ns\] and reason.
    resets: Vec<(i64, &'static str)>,
    fixes: Vec<[f64; 3]>,
}

fn marks<'a>(summary: &'a IntegrationSummary, gnss: &GnssFile) -> Marks<'a> {
    let track = &summary.track[..];
    let (first, last) = match (track.first(), track.last()) {
        (Some(a), Some(b)) => (a.time_ns, b.time_ns),
        _ => (0, -1),
    };
    let inside: Vec<_> = gnss
        .epochs
        .iter()
        .filter(|e| (first..=last).contains(&e.time_ns))
        .collect();
    let outages = inside
        .windows(2)
        .filter(|w| (w[1].time_ns - w[0].time_ns) as f64 * 1e-9 >= OUTAGE_S)
        .map(|w| (w[0].time_ns, w[1].time_ns))
        .collect();
    let report = summary.report();
    let resets = summary
        .resets
        .iter()
        .zip(&report.resets)
        .map(|(r, j)| (r.time_ns, j.reason))
        .collect();
    let fixes = inside
        .iter()
        .map(|e| [e.lon_rad / DEG, e.lat_rad / DEG, e.height_m])
        .collect();
    Marks {
        track,
        outages,
        resets,
        fixes,
    }
}

/// The track point nearest `time_ns` (the track is in time order).
fn nearest(track: &[TrackPoint], time_ns: i64) -> Option<&TrackPoint> {
    let k = track.partition_point(|p| p.time_ns < time_ns);
    [k.checked_sub(1), Some(k)]
        .into_iter()
        .flatten()
        .filter_map(|i| track.get(i))
        .min_by_key(|p| (p.time_ns - time_ns).unsigned_abs())
}

/// `lon,lat,h` of a point, shortest round-trip floats.
fn push_coordinates(out: &mut Vec<u8>, lon_deg: f64, lat_deg: f64, h_m: f64, sep: &[u8]) {
    let mut buffer = zmij::Buffer::new();
    for (k, x) in [lon_deg, lat_deg, h_m].into_iter().enumerate() {
        if k > 0 {
            out.extend_from_slice(sep);
        }
        out.extend_from_slice(buffer.format(x).as_bytes());
    }
}

fn seconds(ns: i64) -> String {
    crate::numbers::format_ns_as_seconds(ns)
}

fn write_all(w: &mut dyn Write, what: &str, bytes: &[u8]) -> Result<()> {
    w.write_all(bytes).map_err(|source| Error::Output {
        path: what.into(),
        source,
    })
}

/// Writes the KML of a run (see the module docs).
pub fn write_kml(w: &mut dyn Write, summary: &IntegrationSummary, gnss: &GnssFile) -> Result<()> {
    let m = marks(summary, gnss);
    let mut out = Vec::with_capacity(64 * m.track.len() + 4096);
    out.extend_from_slice(
        b"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n<name>sins integrate</name>\n\
<Style id=\"track\"><LineStyle><color>ffff7f00</color><width>3</width></LineStyle></Style>\n\
<Style id=\"outage\"><LineStyle><color>ff0000ff</color><width>5</width></LineStyle></Style>\n\
<Style id=\"reset\"><IconStyle><color>ff00ffff</color></IconStyle></Style>\n\
<Style id=\"fix\"><IconStyle><scale>0.4</scale></IconStyle></Style>\n",
    );
    let line = |out: &mut Vec<u8>, name: &str, style: &str, points: &[TrackPoint]| {
        out.extend_from_slice(
            format!("<Placemark><name>{name}</name><styleUrl>#{style}</styleUrl><LineString><tessellate>1</tessellate><altitudeMode>clampToGround</altitudeMode><coordinates>\n").as_bytes(),
        );
        for p in points {
            push_coordinates(out, p.lon_rad / DEG, p.lat_rad / DEG, p.height_m, b",");
            out.push(b'\n');
        }
        out.extend_from_slice(b"</coordinates></LineString></Placemark>\n");
    };
    line(&mut out, "trajectory", "track", m.track);
    out.extend_from_slice(b"<Folder><name>GNSS outages</name>\n");
    for &(a, b) in &m.outages {
        let points: Vec<TrackPoint> = m
            .track
            .iter()
            .filter(|p| (a..=b).contains(&p.time_ns))
            .copied()
            .collect();
        line(
            &mut out,
            &format!("outage {} s to {} s", seconds(a), seconds(b)),
            "outage",
            &points,
        );
    }
    out.extend_from_slice(b"</Folder>\n<Folder><name>resets</name>\n");
    for &(t, reason) in &m.resets {
        if let Some(p) = nearest(m.track, t) {
            out.extend_from_slice(
                format!(
                    "<Placemark><name>reset: {reason} at {} s</name><styleUrl>#reset</styleUrl><Point><coordinates>",
                    seconds(t)
                )
                .as_bytes(),
            );
            push_coordinates(&mut out, p.lon_rad / DEG, p.lat_rad / DEG, p.height_m, b",");
            out.extend_from_slice(b"</coordinates></Point></Placemark>\n");
        }
    }
    out.extend_from_slice(
        b"</Folder>\n<Folder><name>GNSS fixes</name><visibility>0</visibility>\n",
    );
    for f in &m.fixes {
        out.extend_from_slice(b"<Placemark><styleUrl>#fix</styleUrl><Point><coordinates>");
        push_coordinates(&mut out, f[0], f[1], f[2], b",");
        out.extend_from_slice(b"</coordinates></Point></Placemark>\n");
    }
    out.extend_from_slice(b"</Folder>\n</Document>\n</kml>\n");
    write_all(w, "the KML", &out)
}

/// Writes the GeoJSON of a run (see the module docs): a `FeatureCollection` whose features have
/// a `kind` property: `trajectory` (a `LineString`, with `start_s` and `end_s`), `outage`
/// (`LineString`, `start_s`, `end_s`), `reset` (`Point`, `time_s`, `reason`), `gnss_fixes`
/// (`MultiPoint`).
pub fn write_geojson(
    w: &mut dyn Write,
    summary: &IntegrationSummary,
    gnss: &GnssFile,
) -> Result<()> {
    let m = marks(summary, gnss);
    let mut out = Vec::with_capacity(64 * m.track.len() + 4096);
    let coordinates = |out: &mut Vec<u8>, points: &mut dyn Iterator<Item = [f64; 3]>| {
        out.push(b'[');
        for (k, p) in points.enumerate() {
            if k > 0 {
                out.push(b',');
            }
            out.push(b'[');
            push_coordinates(out, p[0], p[1], p[2], b",");
            out.push(b']');
        }
        out.push(b']');
    };
    let degrees = |p: &TrackPoint| [p.lon_rad / DEG, p.lat_rad / DEG, p.height_m];
    out.extend_from_slice(b"{\"type\":\"FeatureCollection\",\"features\":[\n");
    let span = |points: &[TrackPoint]| match (points.first(), points.last()) {
        (Some(a), Some(b)) => (seconds(a.time_ns), seconds(b.time_ns)),
        _ => ("0".into(), "0".into()),
    };
    let (a, b) = span(m.track);
    out.extend_from_slice(
        format!("{{\"type\":\"Feature\",\"properties\":{{\"kind\":\"trajectory\",\"start_s\":{a},\"end_s\":{b}}},\"geometry\":{{\"type\":\"LineString\",\"coordinates\":").as_bytes(),
    );
    coordinates(&mut out, &mut m.track.iter().map(degrees));
    out.extend_from_slice(b"}}");
    for &(a, b) in &m.outages {
        out.extend_from_slice(
            format!(
                ",\n{{\"type\":\"Feature\",\"properties\":{{\"kind\":\"outage\",\"start_s\":{},\"end_s\":{}}},\"geometry\":{{\"type\":\"LineString\",\"coordinates\":",
                seconds(a),
                seconds(b)
            )
            .as_bytes(),
        );
        coordinates(
            &mut out,
            &mut m
                .track
                .iter()
                .filter(|p| (a..=b).contains(&p.time_ns))
                .map(degrees),
        );
        out.extend_from_slice(b"}}");
    }
    for &(t, reason) in &m.resets {
        if let Some(p) = nearest(m.track, t) {
            out.extend_from_slice(
                format!(
                    ",\n{{\"type\":\"Feature\",\"properties\":{{\"kind\":\"reset\",\"time_s\":{},\"reason\":\"{reason}\"}},\"geometry\":{{\"type\":\"Point\",\"coordinates\":[",
                    seconds(t)
                )
                .as_bytes(),
            );
            let d = degrees(p);
            push_coordinates(&mut out, d[0], d[1], d[2], b",");
            out.extend_from_slice(b"]}}");
        }
    }
    out.extend_from_slice(
        b",\n{\"type\":\"Feature\",\"properties\":{\"kind\":\"gnss_fixes\"},\"geometry\":{\"type\":\"MultiPoint\",\"coordinates\":",
    );
    coordinates(&mut out, &mut m.fixes.iter().copied());
    out.extend_from_slice(b"}}\n]}\n");
    write_all(w, "the GeoJSON", &out)
}
