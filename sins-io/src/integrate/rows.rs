//! The trajectory and states files of an integration, written row by row in one format
//! whichever pass produces the rows (the forward filter or the smoother's output pass).

use std::io::Write;
use std::marker::PhantomData;

use sins_model::LocalLevel;
use sins_model::units::{DEG, DEG_PER_H, MICRO_G, PPM};
use sins_nav::NavState;
use sins_nav::filter::{NavSigmas, SensorErrors};

use super::{Outputs, SIGMA_COLUMNS, STATES_COLUMNS};
use crate::error::{Error, Result};
use crate::events::EventSink;
use crate::map::{TrackPoint, TrackRecorder};
use crate::numbers::{push_f64, push_ns_as_seconds};
use crate::replay::{Convention, TRAJECTORY_COLUMNS, push_trajectory_row};
use crate::sbet::{sbet_record, smrmsg_record, write_record};

/// One row of the trajectory's columns and its sigmas (axes of `C`), with its newline.
fn push_row<C: LocalLevel>(
    line: &mut Vec<u8>,
    state: &NavState,
    sigmas: &NavSigmas,
    frame: Convention,
    buffer: &mut zmij::Buffer,
) {
    push_trajectory_row(line, state.time_ns(), state, frame, buffer);
    let p = sigmas.position::<C>();
    let v = sigmas.velocity::<C>();
    for x in p
        .iter()
        .chain(v.iter())
        .copied()
        .chain(sigmas.attitude_rad.iter().map(|a| a / DEG))
    {
        line.push(b',');
        push_f64(line, x, buffer);
    }
    line.push(b'\n');
}

/// Writes the trajectory (the navigation columns and their sigmas, axes of convention `C`) and,
/// when given, the sensor-error states (body axes of `C`), headers first, and the SBET and
/// smrmsg records of the same rows.
pub(super) struct RowWriter<'a, C> {
    trajectory: &'a mut dyn Write,
    states: Option<&'a mut dyn Write>,
    sbet: Option<&'a mut dyn Write>,
    smrmsg: Option<&'a mut dyn Write>,
    /// The previous row's state and sigmas (the SBET's derived rates, the events).
    previous: Option<(NavState, NavSigmas)>,
    /// The first row's time.
    first_ns: Option<i64>,
    events: Option<EventSink<'a>>,
    /// The decimated track (one point per second and the last row).
    track: TrackRecorder,
    frame: Convention,
    line: Vec<u8>,
    buffer: zmij::Buffer,
    rows: usize,
    convention: PhantomData<C>,
}

fn output_error(what: &str) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Output {
        path: what.to_string(),
        source,
    }
}

impl<'a, C: LocalLevel> RowWriter<'a, C> {
    /// Writes the headers.
    pub(super) fn new(outputs: Outputs<'a>, frame: Convention) -> Result<Self> {
        let Outputs {
            trajectory,
            mut states,
            sbet,
            smrmsg,
            events,
            progress: _,
        } = outputs;
        let events = match events {
            Some(e) => {
                let extra = if e.times.extra_columns.is_empty() {
                    String::new()
                } else {
                    format!(",{}", e.times.extra_columns)
                };
                e.writer
                    .write_all(format!("{TRAJECTORY_COLUMNS},{SIGMA_COLUMNS}{extra}\n").as_bytes())
                    .map_err(output_error("the events"))?;
                Some(EventSink {
                    events: e.times,
                    mount: e.mount,
                    writer: e.writer,
                    next: 0,
                    earth: sins_nav::Earth::wgs84(),
                })
            }
            None => None,
        };
        let header = format!("{TRAJECTORY_COLUMNS},{SIGMA_COLUMNS}\n");
        trajectory
            .write_all(header.as_bytes())
            .map_err(output_error("the trajectory"))?;
        if let Some(w) = states.as_deref_mut() {
            w.write_all(format!("{STATES_COLUMNS}\n").as_bytes())
                .map_err(output_error("the states"))?;
        }
        Ok(Self {
            trajectory,
            states,
            sbet,
            smrmsg,
            previous: None,
            first_ns: None,
            events,
            track: TrackRecorder::default(),
            frame,
            line: Vec::with_capacity(512),
            buffer: zmij::Buffer::new(),
            rows: 0,
            convention: PhantomData,
        })
    }

    /// One trajectory row: the state at its own time and its sigmas (and the events up to it).
    pub(super) fn trajectory(&mut self, state: &NavState, sigmas: &NavSigmas) -> Result<()> {
        if let Some(mut sink) = self.events.take() {
            let (frame, line, buffer) = (self.frame, &mut self.line, &mut self.buffer);
            let previous = self.previous.as_ref().map(|(s, g)| (s, g));
            let result = sink.due::<C>(previous, (state, sigmas), |w, at, extra| {
                line.clear();
                push_row::<C>(line, &at.state, &at.sigmas, frame, buffer);
                if !extra.is_empty() {
                    line.pop();
                    line.push(b',');
                    line.extend_from_slice(extra.as_bytes());
                    line.push(b'\n');
                }
                w.write_all(line).map_err(output_error("the events"))
            });
            self.events = Some(sink);
            result?;
        }
        self.line.clear();
        push_row::<C>(&mut self.line, state, sigmas, self.frame, &mut self.buffer);
        let line = &self.line;
        self.trajectory
            .write_all(line)
            .map_err(output_error("the trajectory"))?;
        if let Some(w) = self.sbet.as_deref_mut() {
            write_record(w, &sbet_record(state, self.previous.as_ref().map(|p| &p.0)))
                .map_err(output_error("the SBET"))?;
        }
        if let Some(w) = self.smrmsg.as_deref_mut() {
            write_record(w, &smrmsg_record(state.time_ns(), sigmas))
                .map_err(output_error("the smrmsg"))?;
        }
        // One point a second from the first row, and the last row.
        self.track.push(TrackPoint::new(state, sigmas));
        self.previous = Some((*state, *sigmas));
        self.first_ns.get_or_insert(state.time_ns());
        self.rows += 1;
        Ok(())
    }

    /// The decimated track, taken.
    pub(super) fn take_track(&mut self) -> Vec<TrackPoint> {
        self.track.take()
    }

    /// After the last row: every event must have been written.
    pub(super) fn finish(&mut self) -> Result<()> {
        if let Some(sink) = &self.events
            && sink.next < sink.events.times_ns.len()
        {
            let first = self.first_ns.unwrap_or(i64::MIN);
            let last = self.previous.as_ref().map(|p| p.0.time_ns());
            return Err(sink.outside(sink.next, first, last));
        }
        Ok(())
    }

    /// True when the states file is written.
    pub(super) fn has_states(&self) -> bool {
        self.states.is_some()
    }

    /// One states row (nothing without a states file): the estimates and their sigmas at
    /// `time_ns`, in °/h, µg and ppm.
    pub(super) fn states(
        &mut self,
        time_ns: i64,
        estimate: &SensorErrors,
        sigma: &SensorErrors,
    ) -> Result<()> {
        let Some(w) = self.states.as_deref_mut() else {
            return Ok(());
        };
        let (line, buffer) = (&mut self.line, &mut self.buffer);
        line.clear();
        push_ns_as_seconds(line, time_ns);
        let units = [DEG_PER_H, MICRO_G, PPM, PPM];
        for values in [
            estimate.in_body::<C::Body>(false),
            sigma.in_body::<C::Body>(true),
        ] {
            for (v, unit) in values.iter().zip(units) {
                for x in v {
                    line.push(b',');
                    push_f64(line, x / unit, buffer);
                }
            }
        }
        line.push(b'\n');
        w.write_all(line).map_err(output_error("the states"))
    }

    /// Trajectory rows written.
    pub(super) fn rows(&self) -> usize {
        self.rows
    }
}
