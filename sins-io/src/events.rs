//! Events: the pose of a sensor at given times (camera exposures, SAR pulse or burst times),
//! interpolated on the solution as its rows are written (docs/filter.md §8.25).
//!
//! The events CSV has a header whose first column is `time` (seconds, the IMU's time base, read
//! exactly); further columns (an exposure number, a file name) are carried to the output row as
//! they are. Times must increase strictly. Each event between two trajectory rows `a`, `b` gets
//! the state of [`StateAt::between`] (cubic Hermite position, linear velocity, normalised linear
//! attitude, linear sigmas), moved to the sensor by [`StateAt::at_lever_arm`] and turned by the
//! boresight. Every event must fall inside the solution's span: one outside is an error that
//! names its line (nothing is written then), never a dropped row.

use std::string::{String, ToString};
use std::vec::Vec;

use nalgebra::UnitQuaternion;
use sins_model::frames::{Rotation, Vector};
use sins_model::{LocalLevel, NedFrd};
use sins_nav::filter::{NavSigmas, StateAt};
use sins_nav::{Earth, NavState};

use crate::error::{Error, Result};
use crate::numbers::parse_seconds_to_ns;
use crate::text::{excerpt, field_error, parse_error};

/// The event times of a file, with the extra columns of each row.
#[derive(Clone, Debug, PartialEq)]
pub struct EventTimes {
    /// The file name (for errors).
    pub source_name: String,
    /// The names of the columns after `time` (empty when there are none).
    pub extra_columns: String,
    /// The times \[ns\], strictly increasing.
    pub times_ns: Vec<i64>,
    /// Each row's columns after `time`, as written.
    pub extra: Vec<String>,
    /// The 1-based line of each event.
    pub lines: Vec<usize>,
}

/// Reads an events CSV (see the module docs).
pub fn read_event_times(path: impl AsRef<std::path::Path>) -> Result<EventTimes> {
    let path = path.as_ref();
    let bytes = crate::text::read_bytes(path)?;
    parse_event_times(&bytes, &path.display().to_string())
}

/// Parses events CSV text; errors name `source_name`, the line and the field.
pub fn parse_event_times(bytes: &[u8], source_name: &str) -> Result<EventTimes> {
    let text = crate::text::utf8_text(bytes, source_name)?;
    let mut lines = crate::text::numbered_lines(text);
    let (header_line, header) = crate::text::csv_header(&mut lines, source_name)?;
    let (first, rest) = header.split_once(',').unwrap_or((header, ""));
    if first.trim() != "time" {
        return Err(parse_error(
            source_name,
            header_line,
            format!(
                "the first column is {}, expected `time`",
                excerpt(first.trim())
            ),
        ));
    }
    let columns = if rest.is_empty() {
        0
    } else {
        rest.split(',').count()
    };
    let mut out = EventTimes {
        source_name: source_name.to_string(),
        extra_columns: rest.to_string(),
        times_ns: Vec::new(),
        extra: Vec::new(),
        lines: Vec::new(),
    };
    for (line, row) in lines {
        let (time, extra) = row.split_once(',').unwrap_or((row, ""));
        let found = if extra.is_empty() && !row.contains(',') {
            0
        } else {
            extra.split(',').count()
        };
        if found != columns {
            return Err(parse_error(
                source_name,
                line,
                format!("{} fields, expected {}", found + 1, columns + 1),
            ));
        }
        let t = parse_seconds_to_ns(time.trim()).ok_or_else(|| {
            field_error(
                source_name,
                line,
                0,
                "time",
                format!("not a time in seconds: {}", excerpt(time)),
            )
        })?;
        if let Some(&p) = out.times_ns.last()
            && t <= p
        {
            return Err(Error::NonIncreasingTime {
                source_name: source_name.to_string(),
                line,
                previous_ns: p,
                time_ns: t,
            });
        }
        out.times_ns.push(t);
        out.extra.push(extra.to_string());
        out.lines.push(line);
    }
    if out.times_ns.is_empty() {
        return Err(parse_error(
            source_name,
            header_line,
            "no events after the header",
        ));
    }
    Ok(out)
}

/// Where the sensor of the events sits on the IMU.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorMount {
    /// The sensor's position from the IMU \[m\], in the body axes of the run's convention.
    pub lever_arm_m: [f64; 3],
    /// The sensor's roll, pitch and yaw relative to the IMU's forward-right-down axes \[rad\]
    /// (the aerospace z-y-x sequence, whatever the convention).
    pub boresight_rad: [f64; 3],
}

impl SensorMount {
    /// The sensor's state from the IMU's at one time.
    pub(crate) fn apply<C: LocalLevel>(&self, at: &StateAt, earth: &Earth) -> StateAt {
        let [x, y, z] = self.lever_arm_m;
        let l = Vector::<C::Body>::new(x, y, z);
        let moved = at.at_lever_arm(&l, earth);
        let [r, p, y] = self.boresight_rad;
        if r == 0.0 && p == 0.0 && y == 0.0 {
            return moved;
        }
        let q_b_n = *moved.state.attitude::<NedFrd>().quaternion();
        let q_s_b = UnitQuaternion::from_euler_angles(r, p, y);
        StateAt {
            state: moved
                .state
                .with_attitude::<NedFrd>(Rotation::from_quaternion(q_b_n * q_s_b)),
            ..moved
        }
    }
}

/// The events of a run as its rows go by.
pub(crate) struct EventSink<'a> {
    pub events: &'a EventTimes,
    pub mount: SensorMount,
    pub writer: &'a mut dyn std::io::Write,
    /// The next event to write.
    pub next: usize,
    pub earth: Earth,
}

impl EventSink<'_> {
    /// The events in `(a, b]` (or at `b` when there is no `a`): each state and its sigmas.
    pub(crate) fn due<C: LocalLevel>(
        &mut self,
        a: Option<(&NavState, &NavSigmas)>,
        b: (&NavState, &NavSigmas),
        mut write: impl FnMut(&mut dyn std::io::Write, &StateAt, &str) -> Result<()>,
    ) -> Result<()> {
        let (sb, gb) = b;
        while let Some(&t) = self.events.times_ns.get(self.next) {
            if t > sb.time_ns() {
                break;
            }
            let (sa, ga) = a.unwrap_or(b);
            if t < sa.time_ns() {
                return Err(self.outside(self.next, sa.time_ns(), None));
            }
            let span = (sb.time_ns() - sa.time_ns()) as f64;
            let s = if span > 0.0 {
                (t - sa.time_ns()) as f64 / span
            } else {
                1.0
            };
            let at = StateAt::between(sa, sb, t, NavSigmas::lerp(ga, gb, s), &self.earth);
            let sensor = self.mount.apply::<C>(&at, &self.earth);
            write(self.writer, &sensor, &self.events.extra[self.next])?;
            self.next += 1;
        }
        Ok(())
    }

    /// The error of an event outside the solution's span `[first, last]`.
    pub(crate) fn outside(&self, k: usize, first_ns: i64, last_ns: Option<i64>) -> Error {
        let s = crate::numbers::format_ns_as_seconds;
        parse_error(
            &self.events.source_name,
            self.events.lines[k],
            format!(
                "the event at {} s is outside the solution ({} s to {}): an event needs the solution on both sides",
                s(self.events.times_ns[k]),
                s(first_ns),
                last_ns.map_or("its end".to_string(), |l| format!("{} s", s(l)))
            ),
        )
    }
}
