//! RTKLIB's solution file (`.pos`, from `rnx2rtkp` and `rtkpost`), the latitude/longitude/height
//! form (docs/filter.md §8.23).
//!
//! The file opens with `%` comment lines; the last one before the data names the columns, and
//! its first name is the time system (`GPST`, `UTC` or `JST`):
//!
//! ```text
//! %  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio
//! 2025/08/28 17:30:39.749   40.096691600 -105.147166500  1601.4350   1  25   0.0099   0.0099   0.0100   0.0000   0.0000   0.0000   0.00    0.0
//! ```
//!
//! A row's time is a calendar date and time (`yyyy/mm/dd hh:mm:ss.sss`) or a GPS week and
//! seconds of week (`2381 491439.749`); fields are separated by blanks or commas. The columns are
//! found by name: `latitude(deg)`, `longitude(deg)`, `height(m)` (ellipsoidal), `Q`, `sdn(m)`,
//! `sde(m)`, `sdu(m)` are required; the cross terms `sdne sdeu sdun` (RTKLIB's signed square
//! roots: the covariance is `sign(x) x²`) are used when present, as are the velocity `vn ve vu`
//! (m/s) with `sdvn sdve sdvu` and `sdvne sdveu sdvun`; other columns (`ns`, `age`, `ratio`) are
//! read past. The quality `Q` (1 fix, 2 float, 3 SBAS, 4 DGPS, 5 single, 6 PPP, 7 dead
//! reckoning) goes through a [`QualityPolicy`]; the rows it leaves out are counted, never
//! dropped silently ([`RtklibPos::quality_counts`], [`RtklibPos::used`]).
//!
//! Refused with the line and the field: a missing or unknown header, the ECEF, ENU-baseline and
//! degree-minute-second forms (write the file with `out-solformat = llh`, `out-degform = deg`),
//! a row with another number of fields, a value that is not a number, a quality outside 1–7,
//! a sigma not in `(0, 1e7]` m, cross terms that do not form a positive-definite covariance
//! with the sigmas, a latitude beyond ±89.5°, times that do not increase. A velocity whose six
//! sigma fields are all zero is RTKLIB's "no velocity at this epoch": that epoch has none, and
//! the count says how many.

use std::string::{String, ToString};
use std::vec::Vec;

use crate::error::{Error, Result};
use crate::gnss_time::{
    TimeBase, TimeSystem, calendar_to_gps_ns, gps_week, parse_calendar_ns, to_time_base,
    week_to_gps_ns,
};
use crate::integrate::GnssFile;
use crate::numbers::parse_seconds_to_ns;
use crate::text::{excerpt, field_error, parse_error};
use sins_model::units::DEG;
use sins_nav::filter::{GnssEpoch, GnssVelocity, MAX_POSITION_SIGMA_M, MAX_VELOCITY_SIGMA_MPS};
use sins_nav::{MAX_LATITUDE_RAD, wrap_longitude};

/// Which RTKLIB solutions are used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum QualityPolicy {
    /// Fixed ambiguities only (`Q = 1`).
    Fixed,
    /// Fixed and float (`Q = 1, 2`), the float sigmas scaled by
    /// [`RtklibOptions::float_sigma_scale`].
    #[default]
    FixedFloat,
    /// Every solution (`Q = 1 … 7`), float sigmas scaled as above, the others by
    /// [`RtklibOptions::other_sigma_scale`].
    All,
}

/// How an RTKLIB file is read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RtklibOptions {
    /// Which solutions are used.
    pub quality: QualityPolicy,
    /// The factor on a float solution's sigmas (its variances and cross terms by the square):
    /// RTKLIB's float sigmas are formal and optimistic. Default 2 (docs/filter.md §8.23).
    pub float_sigma_scale: f64,
    /// The factor on the sigmas of the other solutions (SBAS, DGPS, single, PPP, dead
    /// reckoning). Default 5.
    pub other_sigma_scale: f64,
    /// The IMU log's time base, which every epoch is converted to.
    pub time_base: TimeBase,
}

impl Default for RtklibOptions {
    fn default() -> Self {
        Self {
            quality: QualityPolicy::default(),
            float_sigma_scale: 2.0,
            other_sigma_scale: 5.0,
            time_base: TimeBase::default(),
        }
    }
}

/// An RTKLIB solution file read: the epochs used, and what was left out.
#[derive(Clone, Debug, PartialEq)]
pub struct RtklibPos {
    /// The epochs the policy kept, in the time base asked for, with the line of each.
    pub file: GnssFile,
    /// The time system of the file's time tags.
    pub time_system: TimeSystem,
    /// The GPS week of the first row (where [`TimeBase::GpsWeek`] counts from).
    pub first_week: i64,
    /// Rows per quality `Q` (index 1 … 7; index 0 unused).
    pub quality_counts: [usize; 8],
    /// Rows used (the others were left out by the quality policy).
    pub used: usize,
    /// Whether the file has the cross-covariance columns.
    pub with_cross_covariance: bool,
    /// Whether the file has velocity columns.
    pub with_velocity: bool,
    /// Epochs used whose velocity RTKLIB did not estimate (its six sigmas all zero).
    pub without_velocity: usize,
}

impl RtklibPos {
    /// One line saying what was read and used, for a tool's stderr.
    pub fn summary(&self) -> String {
        let names = ["", "fix", "float", "SBAS", "DGPS", "single", "PPP", "DR"];
        let counts: Vec<String> = (1..8)
            .filter(|&q| self.quality_counts[q] > 0)
            .map(|q| format!("{} {}", self.quality_counts[q], names[q]))
            .collect();
        let total: usize = self.quality_counts.iter().sum();
        let mut s = format!(
            "{}: {} RTKLIB epochs ({}; {:?} time), {} used, {} left out by the quality policy",
            self.file.source_name,
            total,
            counts.join(", "),
            self.time_system,
            self.used,
            total - self.used
        );
        if !self.with_cross_covariance {
            s += "; no cross-covariance columns";
        }
        if self.with_velocity {
            if self.without_velocity > 0 {
                s += &format!("; {} epochs without velocity", self.without_velocity);
            }
        } else {
            s += "; no velocity columns";
        }
        s
    }
}

/// Reads an RTKLIB `.pos` file (see the module docs).
pub fn read_rtklib_pos(
    path: impl AsRef<std::path::Path>,
    options: &RtklibOptions,
) -> Result<RtklibPos> {
    let path = path.as_ref();
    let bytes = crate::text::read_bytes(path)?;
    parse_rtklib_pos(&bytes, &path.display().to_string(), options)
}

/// The named columns, by their name without the unit.
#[derive(Default)]
struct Columns {
    lat: Option<usize>,
    lon: Option<usize>,
    height: Option<usize>,
    q: Option<usize>,
    sd: [Option<usize>; 3],
    cross: [Option<usize>; 3],
    vel: [Option<usize>; 3],
    sdv: [Option<usize>; 3],
    cross_v: [Option<usize>; 3],
}

/// Parses RTKLIB `.pos` text; errors name `source_name`, the line and the field.
pub fn parse_rtklib_pos(
    bytes: &[u8],
    source_name: &str,
    options: &RtklibOptions,
) -> Result<RtklibPos> {
    check_options(options)?;
    let text = crate::text::utf8_text(bytes, source_name)?;
    let lines: Vec<(usize, &str)> = crate::text::numbered_lines(text).collect();
    let first_data = lines
        .iter()
        .position(|(_, l)| !l.starts_with('%'))
        .unwrap_or(lines.len());
    let Some(&(header_line, header)) = lines[..first_data].iter().rev().find(|(_, l)| {
        ["latitude(", "x-ecef(", "e-baseline(", "n-baseline("]
            .iter()
            .any(|k| l.contains(k))
    }) else {
        let line = lines.get(first_data).map_or(1, |l| l.0);
        return Err(parse_error(
            source_name,
            line,
            "no RTKLIB header line naming the columns (`%  GPST  latitude(deg) longitude(deg) height(m) Q ...`): write the solution with its header (out-outhead = on)",
        ));
    };
    if header.contains("x-ecef(") || header.contains("-baseline(") || header.contains("latitude(d'")
    {
        return Err(parse_error(
            source_name,
            header_line,
            "only the latitude/longitude/height form in degrees is read: write the solution with out-solformat = llh and out-degform = deg",
        ));
    }
    let names: Vec<&str> = header
        .trim_start_matches('%')
        .split([' ', '\t', ','])
        .filter(|s| !s.is_empty())
        .collect();
    let time_system = match names.first().copied() {
        Some("GPST") => TimeSystem::Gpst,
        Some("UTC") => TimeSystem::Utc,
        Some("JST") => TimeSystem::Jst,
        other => {
            return Err(parse_error(
                source_name,
                header_line,
                format!(
                    "the first column is {}, expected the time system `GPST`, `UTC` or `JST`",
                    other.map_or("missing".to_string(), excerpt)
                ),
            ));
        }
    };
    // Data fields after the two of the time.
    let fields: Vec<&str> = names[1..].to_vec();
    let mut c = Columns::default();
    for (k, name) in fields.iter().enumerate() {
        let bare = name.split('(').next().unwrap_or(name);
        let slot = match bare {
            "latitude" => &mut c.lat,
            "longitude" => &mut c.lon,
            "height" => &mut c.height,
            "Q" => &mut c.q,
            "sdn" => &mut c.sd[1],
            "sde" => &mut c.sd[0],
            "sdu" => &mut c.sd[2],
            // ENU order of the cross terms: east–north, north–up, up–east.
            "sdne" => &mut c.cross[0],
            "sdun" => &mut c.cross[1],
            "sdeu" => &mut c.cross[2],
            "vn" => &mut c.vel[1],
            "ve" => &mut c.vel[0],
            "vu" => &mut c.vel[2],
            "sdvn" => &mut c.sdv[1],
            "sdve" => &mut c.sdv[0],
            "sdvu" => &mut c.sdv[2],
            "sdvne" => &mut c.cross_v[0],
            "sdvun" => &mut c.cross_v[1],
            "sdveu" => &mut c.cross_v[2],
            _ => continue,
        };
        if slot.is_some() {
            return Err(parse_error(
                source_name,
                header_line,
                format!("column `{}` appears twice", excerpt(name)),
            ));
        }
        *slot = Some(k);
    }
    let required = [
        ("latitude(deg)", c.lat),
        ("longitude(deg)", c.lon),
        ("height(m)", c.height),
        ("Q", c.q),
        ("sdn(m)", c.sd[1]),
        ("sde(m)", c.sd[0]),
        ("sdu(m)", c.sd[2]),
    ];
    for (name, col) in required {
        if col.is_none() {
            return Err(parse_error(
                source_name,
                header_line,
                format!("missing column `{name}`"),
            ));
        }
    }
    let all_or_none = |group: &[Option<usize>], what: &str| -> Result<bool> {
        let n = group.iter().filter(|x| x.is_some()).count();
        if n == 0 || n == group.len() {
            Ok(n > 0)
        } else {
            Err(parse_error(
                source_name,
                header_line,
                format!("only some of the {what} columns are present"),
            ))
        }
    };
    let with_cross = all_or_none(&c.cross, "cross-covariance (sdne, sdeu, sdun)")?;
    let with_velocity = all_or_none(&c.vel, "velocity (vn, ve, vu)")?;
    let with_velocity_sigma = all_or_none(&c.sdv, "velocity sigma (sdvn, sdve, sdvu)")?;
    let with_velocity_cross = all_or_none(
        &c.cross_v,
        "velocity cross-covariance (sdvne, sdveu, sdvun)",
    )?;
    if with_velocity != with_velocity_sigma {
        return Err(parse_error(
            source_name,
            header_line,
            "a velocity needs its sigmas (vn, ve, vu with sdvn, sdve, sdvu)",
        ));
    }
    let mut out = RtklibPos {
        file: GnssFile {
            source_name: source_name.to_string(),
            epochs: Vec::new(),
            lines: Vec::new(),
        },
        time_system,
        first_week: 0,
        quality_counts: [0; 8],
        used: 0,
        with_cross_covariance: with_cross,
        with_velocity,
        without_velocity: 0,
    };
    let mut previous: Option<i64> = None;
    let mut first_week = None;
    for &(line, row) in &lines[first_data..] {
        if row.starts_with('%') {
            continue;
        }
        let tokens: Vec<&str> = row
            .split([' ', '\t', ','])
            .filter(|s| !s.is_empty())
            .collect();
        if tokens.len() != fields.len() + 2 {
            return Err(parse_error(
                source_name,
                line,
                format!(
                    "{} fields, expected {} (the two of the time, then the header's {})",
                    tokens.len(),
                    fields.len() + 2,
                    fields.len()
                ),
            ));
        }
        let gps_ns = row_time(source_name, line, tokens[0], tokens[1], time_system, &names)?;
        if let Some(p) = previous
            && gps_ns <= p
        {
            return Err(Error::NonIncreasingTime {
                source_name: source_name.to_string(),
                line,
                previous_ns: p,
                time_ns: gps_ns,
            });
        }
        previous = Some(gps_ns);
        let week = *first_week.get_or_insert(gps_week(gps_ns));
        let value = |col: usize| -> Result<f64> {
            let text = tokens[col + 2];
            let v: f64 = text.parse().map_err(|_| {
                field_error(
                    source_name,
                    line,
                    col + 2,
                    fields[col],
                    format!("not a number: {}", excerpt(text)),
                )
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(field_error(
                    source_name,
                    line,
                    col + 2,
                    fields[col],
                    format!("not finite ({v})"),
                ))
            }
        };
        let at = |col: Option<usize>| col.expect("checked at the header");
        let q_col = at(c.q);
        let q = value(q_col)?;
        if !(q.fract() == 0.0 && (1.0..=7.0).contains(&q)) {
            return Err(field_error(
                source_name,
                line,
                q_col + 2,
                fields[q_col],
                format!("the quality must be an integer from 1 to 7, got {q}"),
            ));
        }
        let q = q as usize;
        out.quality_counts[q] += 1;
        let scale = match (options.quality, q) {
            (_, 1) => 1.0,
            (QualityPolicy::FixedFloat | QualityPolicy::All, 2) => options.float_sigma_scale,
            (QualityPolicy::All, _) => options.other_sigma_scale,
            _ => continue,
        };
        let lat_col = at(c.lat);
        let lat_deg = value(lat_col)?;
        if lat_deg.abs() > MAX_LATITUDE_RAD / DEG {
            return Err(field_error(
                source_name,
                line,
                lat_col + 2,
                fields[lat_col],
                format!("{lat_deg} is beyond ±89.5°"),
            ));
        }
        let lon_col = at(c.lon);
        let lon_deg = value(lon_col)?;
        if !(-180.0..360.0).contains(&lon_deg) {
            return Err(field_error(
                source_name,
                line,
                lon_col + 2,
                fields[lon_col],
                format!("{lon_deg} is outside [-180, 360)"),
            ));
        }
        let height_m = value(at(c.height))?;
        let triad = |cols: &[Option<usize>; 3]| -> Result<[f64; 3]> {
            Ok([
                value(at(cols[0]))?,
                value(at(cols[1]))?,
                value(at(cols[2]))?,
            ])
        };
        let sigma_col = |k: usize| at(c.sd[k]);
        let sigma = triad(&c.sd)?;
        for k in 0..3 {
            check_sigma(
                source_name,
                line,
                sigma_col(k),
                fields[sigma_col(k)],
                sigma[k],
                MAX_POSITION_SIGMA_M,
            )?;
        }
        let cross = if with_cross {
            signed_squares(triad(&c.cross)?)
        } else {
            [0.0; 3]
        };
        let sigma_enu_m = sigma.map(|s| s * scale);
        let cross_covariance_m2 = cross.map(|x| x * scale * scale);
        if let Some(k) = not_positive_definite(&sigma_enu_m, &cross_covariance_m2) {
            let col = at(c.cross[k]);
            return Err(field_error(
                source_name,
                line,
                col + 2,
                fields[col],
                "with the sigmas, the cross-covariances do not form a positive-definite covariance",
            ));
        }
        let velocity = if with_velocity {
            let v = triad(&c.vel)?;
            let sv = triad(&c.sdv)?;
            let cv = if with_velocity_cross {
                signed_squares(triad(&c.cross_v)?)
            } else {
                [0.0; 3]
            };
            if sv.iter().chain(cv.iter()).all(|&x| x == 0.0) {
                out.without_velocity += 1;
                None
            } else {
                for k in 0..3 {
                    let col = at(c.sdv[k]);
                    check_sigma(
                        source_name,
                        line,
                        col,
                        fields[col],
                        sv[k],
                        MAX_VELOCITY_SIGMA_MPS,
                    )?;
                }
                let sigma_enu_mps = sv.map(|s| s * scale);
                let cross_covariance_m2ps2 = cv.map(|x| x * scale * scale);
                if let Some(k) = not_positive_definite(&sigma_enu_mps, &cross_covariance_m2ps2) {
                    let col = at(c.cross_v[k]);
                    return Err(field_error(
                        source_name,
                        line,
                        col + 2,
                        fields[col],
                        "with the sigmas, the velocity cross-covariances do not form a positive-definite covariance",
                    ));
                }
                Some(GnssVelocity {
                    enu_mps: v,
                    sigma_enu_mps,
                    cross_covariance_m2ps2,
                })
            }
        } else {
            None
        };
        out.file.epochs.push(GnssEpoch {
            time_ns: to_time_base(gps_ns, options.time_base, week),
            lat_rad: lat_deg * DEG,
            lon_rad: wrap_longitude(lon_deg * DEG),
            height_m,
            sigma_enu_m,
            cross_covariance_m2,
            velocity,
        });
        out.file.lines.push(line);
        out.used += 1;
    }
    out.first_week = first_week.unwrap_or(0);
    let total: usize = out.quality_counts.iter().sum();
    if total == 0 {
        return Err(parse_error(
            source_name,
            header_line,
            "no solution rows after the header",
        ));
    }
    if out.used == 0 {
        return Err(parse_error(
            source_name,
            header_line,
            format!(
                "none of the {total} solutions passes the quality policy {:?} (by Q 1..7: {:?})",
                options.quality,
                &out.quality_counts[1..]
            ),
        ));
    }
    Ok(out)
}

/// The sigma scales must be finite and at least 1.
pub(crate) fn check_options(options: &RtklibOptions) -> Result<()> {
    for (what, value) in [
        ("float_sigma_scale", options.float_sigma_scale),
        ("other_sigma_scale", options.other_sigma_scale),
    ] {
        if !(value.is_finite() && value >= 1.0) {
            return Err(Error::InvalidOption {
                what,
                value,
                range: "[1, ∞)",
            });
        }
    }
    Ok(())
}

/// The GPS nanoseconds of a row's two time fields.
fn row_time(
    source_name: &str,
    line: usize,
    first: &str,
    second: &str,
    system: TimeSystem,
    names: &[&str],
) -> Result<i64> {
    let time_name = names[0];
    if first.contains('/') || first.contains('-') {
        let calendar = parse_calendar_ns(first, second).ok_or_else(|| {
            field_error(
                source_name,
                line,
                0,
                time_name,
                format!(
                    "not a calendar date and time (yyyy/mm/dd hh:mm:ss.sss): {} {}",
                    excerpt(first),
                    excerpt(second)
                ),
            )
        })?;
        return Ok(calendar_to_gps_ns(calendar, system));
    }
    // GPS week and seconds of week (RTKLIB writes them only for GPST).
    if system != TimeSystem::Gpst {
        return Err(field_error(
            source_name,
            line,
            0,
            time_name,
            format!("a week and seconds of week are GPS time, but the header says {time_name}"),
        ));
    }
    let week: Option<i64> =
        (!first.is_empty() && first.len() <= 5 && first.bytes().all(|b| b.is_ascii_digit()))
            .then(|| first.parse().ok())
            .flatten();
    let tow = parse_seconds_to_ns(second).filter(|&t| (0..604_800_000_000_000).contains(&t));
    match (week, tow) {
        (Some(w), Some(t)) => Ok(week_to_gps_ns(w, t)),
        _ => Err(field_error(
            source_name,
            line,
            0,
            time_name,
            format!(
                "not a GPS week and seconds of week in [0, 604800): {} {}",
                excerpt(first),
                excerpt(second)
            ),
        )),
    }
}

/// RTKLIB's signed square roots back to covariances: `sign(x) x²`.
fn signed_squares(x: [f64; 3]) -> [f64; 3] {
    x.map(|v| v * v.abs())
}

fn check_sigma(
    source_name: &str,
    line: usize,
    col: usize,
    name: &str,
    value: f64,
    largest: f64,
) -> Result<()> {
    if value > 0.0 && value <= largest {
        Ok(())
    } else {
        Err(field_error(
            source_name,
            line,
            col + 2,
            name,
            format!("a sigma must be in (0, {largest:e}], got {value}"),
        ))
    }
}

/// `None` when the covariance of three axes with these sigmas and cross terms (east–north,
/// north–up, up–east) is positive definite; otherwise the cross term to blame (the largest in
/// correlation).
fn not_positive_definite(sigma: &[f64; 3], cross: &[f64; 3]) -> Option<usize> {
    if cross.iter().all(|&x| x == 0.0) {
        return None;
    }
    let [e, n, u] = sigma.map(|s| s * s);
    let [en, nu, ue] = *cross;
    // Leading principal minors (Sylvester's criterion).
    let m2 = e * n - en * en;
    let det = e * (n * u - nu * nu) - en * (en * u - nu * ue) + ue * (en * nu - n * ue);
    if e > 0.0 && m2 > 0.0 && det > 0.0 {
        return None;
    }
    let rho = [
        en.abs() / (sigma[0] * sigma[1]),
        nu.abs() / (sigma[1] * sigma[2]),
        ue.abs() / (sigma[2] * sigma[0]),
    ];
    (0..3).max_by(|&a, &b| rho[a].total_cmp(&rho[b]))
}
