//! Navigating a recorded log: the engine of `sins navigate`.

use std::io::Write;
use std::vec::Vec;

use crate::numbers::{push_f64, push_ns_as_seconds};
use serde::Deserialize;
use sins_model::frames::Vector;
use sins_model::units::{DEG, s_to_ns};
use sins_model::{
    BodySample, EnuRfu, EulerAngles, IncrementSample, LocalLevel, NavFlags, NavStep, NedFrd,
};

use crate::error::{Error, Result};
use sins_model::earth::GravityModel;
use sins_nav::Earth;
use sins_nav::Error as NavError;
use sins_nav::NavState;
use sins_nav::Navigator;
use sins_nav::Strapdown;
use sins_nav::{Algorithm, Config, VerticalChannel};

/// The initial conditions file (`INIT.json`): every key required, no other key accepted.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitialConditions {
    /// Time of the first row \[s\].
    pub time_s: f64,
    /// Latitude \[deg\].
    pub lat_deg: f64,
    /// Longitude \[deg\].
    pub lon_deg: f64,
    /// Height \[m\].
    pub h_m: f64,
    /// Velocity in the navigation axes of the convention \[m/s\].
    pub vel_mps: [f64; 3],
    /// Roll \[deg\].
    pub roll_deg: f64,
    /// Pitch \[deg\].
    pub pitch_deg: f64,
    /// Heading, clockwise from North \[deg\].
    pub heading_deg: f64,
}

impl InitialConditions {
    /// Parses `INIT.json` text; errors name `source_name`.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self> {
        crate::text::parse_json(text, source_name)
    }

    /// Reads an `INIT.json` file; errors name the file, the line and the field.
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self> {
        crate::text::read_json(path.as_ref())
    }

    /// Refuses initial conditions that are not at the first row's time `first_ns` (within 1 µs).
    pub(crate) fn check_time(&self, first_ns: i64) -> Result<()> {
        let t0 = s_to_ns(self.time_s).ok_or(NavError::InvalidParameter {
            what: "initial time",
            value: self.time_s,
            reason: "must be finite",
        })?;
        if t0.checked_sub(first_ns).is_none_or(|d| d.abs() > 1_000) {
            return Err(Error::from(NavError::InvalidParameter {
                what: "initial time",
                value: self.time_s,
                reason: "must be the first row's time (within 1 µs)",
            }));
        }
        Ok(())
    }

    /// The navigation state at `time_ns` (velocity in the navigation axes of `C`).
    pub(crate) fn state<C: LocalLevel>(&self, time_ns: i64) -> Result<NavState> {
        let euler = EulerAngles::from_degrees(self.roll_deg, self.pitch_deg, self.heading_deg);
        Ok(NavState::from_euler::<C>(
            time_ns,
            self.lat_deg * DEG,
            self.lon_deg * DEG,
            self.h_m,
            Vector::from_raw(self.vel_mps.into()),
            euler,
        )?)
    }

    /// The initial conditions of a PSINS log's header: its position, velocity and (possibly
    /// inaccurate, the format says) attitude at `t0`, in ENU.
    pub fn from_psins(header: &crate::psins::PsinsHeader) -> Self {
        Self {
            time_s: header.t0_ns as f64 * 1e-9,
            lat_deg: header.lat_rad / DEG,
            lon_deg: header.lon_rad / DEG,
            h_m: header.height_m,
            vel_mps: header.initial_velocity_enu_mps,
            roll_deg: header.initial_attitude.roll_rad / DEG,
            pitch_deg: header.initial_attitude.pitch_rad / DEG,
            heading_deg: header.initial_attitude.heading_rad / DEG,
        }
    }
}

/// Which local-level convention the files use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// NED navigation axes, FRD body axes.
    Ned,
    /// ENU navigation axes, RFU body axes.
    Enu,
}

/// Options of a replay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayOptions {
    /// The convention of the input and output files.
    pub frame: Convention,
    /// The gravity model.
    pub gravity: GravityModel,
    /// Free or held vertical channel (held at the initial height).
    pub hold_height: bool,
    /// The update algorithm.
    pub algorithm: Algorithm,
}

/// One output row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryRow {
    /// Time stamp \[ns\].
    pub time_ns: i64,
    /// The state (ENU/RFU inside).
    pub state: NavState,
}

/// A replayed log: the trajectory and what the navigator had to do with the data.
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    /// One row per navigation update.
    pub rows: Vec<TrajectoryRow>,
    /// Samples after a gap that was bridged with held rates.
    pub bridged_gaps: usize,
    /// Samples whose increments were unusable and replaced by held rates.
    pub replaced_samples: usize,
    /// Total time integrated with held rates \[ns\].
    pub bridged_ns: i64,
}

/// What a streamed replay did with the data (the rows went to the caller).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReplaySummary {
    /// Rows produced (navigation updates).
    pub rows: usize,
    /// Samples after a gap that was bridged with held rates.
    pub bridged_gaps: usize,
    /// Samples whose increments were unusable and replaced by held rates.
    pub replaced_samples: usize,
    /// Total time integrated with held rates \[ns\].
    pub bridged_ns: i64,
}

impl ReplaySummary {
    /// Counts what the navigator did with the sample of time `time_ns`; a rejected sample or a
    /// lost state is an error naming that time (a replay never continues silently wrong).
    pub(crate) fn record(&mut self, step: &NavStep, time_ns: i64) -> Result<()> {
        if step.flags.is_rejected() || step.flags.state_lost() {
            return Err(Error::from(NavError::StateLost {
                time_ns,
                flags: step.flags,
            }));
        }
        self.bridged_gaps += step.flags.contains(NavFlags::GAP_BRIDGED) as usize;
        self.replaced_samples += step.flags.contains(NavFlags::SAMPLE_REPLACED) as usize;
        self.bridged_ns += step.bridged_ns;
        Ok(())
    }
}

/// Navigates `samples` (body axes of `options.frame`) from `init`. Gaps and unusable samples are
/// bridged and counted; a sample the navigator had to reject or a state it lost (time going
/// backwards, a gap too long to bridge, an update leaving the valid domain) is an error naming
/// its time, never a trajectory that continues silently wrong.
///
/// Navigating a recorded log: the engine of `sins navigate`.
///
/// Input: the `sins-model` increments CSV (`time,dtheta_x,…,dv_z`, body axes of the chosen
/// convention) and the initial conditions at the first row's time (the first row's increment is
/// not integrated: it precedes the start; the one-sample algorithm uses it for its first
/// corrections). Output: one row per update,
/// `time,lat_deg,lon_deg,h_m,v1_mps,v2_mps,v3_mps,roll_deg,pitch_deg,heading_deg`, velocity in the
/// navigation axes of the convention, heading in `[0, 360)`.
pub fn replay(
    samples: &[IncrementSample],
    init: &InitialConditions,
    options: &ReplayOptions,
) -> Result<Replay> {
    if samples.len() < 3 {
        return Err(Error::from(NavError::TooFewSamples {
            what: "a replay",
            needed: 3,
            found: samples.len(),
        }));
    }
    let mut rows = Vec::with_capacity(samples.len() / 2 + 1);
    let summary = replay_each(samples.iter().copied().map(Ok), init, options, |row| {
        rows.push(*row);
        Ok(())
    })?;
    Ok(Replay {
        rows,
        bridged_gaps: summary.bridged_gaps,
        replaced_samples: summary.replaced_samples,
        bridged_ns: summary.bridged_ns,
    })
}

/// [`replay`] over a stream of samples (a reader's pass, for example
/// [`crate::increments_stream::IncrementCsvStream::samples`]), handing each row to `row` as it
/// is produced: memory does not grow with the log. The first error of the stream, of the
/// navigator or of `row` ends the replay and is returned (rows already handed out stay with the
/// caller, who discards them: `sins navigate` writes into a file that appears only on
/// success).
pub fn replay_each(
    samples: impl IntoIterator<Item = Result<IncrementSample>>,
    init: &InitialConditions,
    options: &ReplayOptions,
    row: impl FnMut(&TrajectoryRow) -> Result<()>,
) -> Result<ReplaySummary> {
    match options.frame {
        Convention::Ned => replay_in::<NedFrd>(samples.into_iter(), init, options, row),
        Convention::Enu => replay_in::<EnuRfu>(samples.into_iter(), init, options, row),
    }
}

fn replay_in<C: LocalLevel>(
    mut samples: impl Iterator<Item = Result<IncrementSample>>,
    init: &InitialConditions,
    options: &ReplayOptions,
    mut row: impl FnMut(&TrajectoryRow) -> Result<()>,
) -> Result<ReplaySummary> {
    let too_few = |found| NavError::TooFewSamples {
        what: "a replay",
        needed: 3,
        found,
    };
    // The first row seeds the start; the second one's interval is the nominal one.
    let first = samples.next().transpose()?.ok_or(too_few(0))?;
    let second = samples.next().transpose()?.ok_or(too_few(1))?;
    init.check_time(first.time_ns)?;
    let start = init.state::<C>(first.time_ns)?;
    let config = Config {
        earth: Earth::wgs84().with_gravity(options.gravity),
        algorithm: options.algorithm,
        vertical: if options.hold_height {
            VerticalChannel::Hold { height_m: init.h_m }
        } else {
            VerticalChannel::Free
        },
        nominal_interval_ns: second.interval_ns,
        ..Config::at_rate(1.0)
    };
    let mut strapdown = Strapdown::new(config, start)?;
    // The first row precedes the start; it seeds the one-sample corrections.
    strapdown.seed_previous(&BodySample::<C::Body>::new(first).to_frame());
    let mut nav: Navigator<C> = Navigator::new(strapdown);
    let mut summary = ReplaySummary::default();
    let mut pushed = 0;
    for s in core::iter::once(Ok(second)).chain(samples) {
        let s = s?;
        pushed += 1;
        let step = nav.push(&BodySample::<C::Body>::new(s));
        summary.record(&step, s.time_ns)?;
        if step.advanced {
            summary.rows += 1;
            row(&TrajectoryRow {
                time_ns: s.time_ns,
                state: *nav.state(),
            })?;
        }
    }
    if pushed < 2 {
        return Err(Error::from(too_few(pushed + 1)));
    }
    Ok(summary)
}

/// The trajectory CSV header.
pub const TRAJECTORY_COLUMNS: &str =
    "time,lat_deg,lon_deg,h_m,v1_mps,v2_mps,v3_mps,roll_deg,pitch_deg,heading_deg";

/// Appends one trajectory row (without the newline) in the convention `frame`: exact time,
/// every float in its shortest round-trip form, heading in `[0, 360)`.
#[inline]
pub fn push_trajectory_row(
    out: &mut Vec<u8>,
    time_ns: i64,
    state: &NavState,
    frame: Convention,
    buffer: &mut zmij::Buffer,
) {
    let v = match frame {
        Convention::Ned => *state.velocity::<NedFrd>().raw(),
        Convention::Enu => *state.velocity::<EnuRfu>().raw(),
    };
    let e = state.euler();
    push_ns_as_seconds(out, time_ns);
    for x in [
        state.lat_rad() / DEG,
        state.lon_rad() / DEG,
        state.height_m(),
        v.x,
        v.y,
        v.z,
        e.roll_rad / DEG,
        e.pitch_rad / DEG,
        e.heading_deg_0_360(),
    ] {
        out.push(b',');
        push_f64(out, x, buffer);
    }
}

/// Trajectories longer than this are formatted on two threads.
const PARALLEL_ROWS: usize = 2048;

/// Writes rows as the trajectory CSV in the convention `frame` (see [`push_trajectory_row`]).
/// Long trajectories are formatted on two threads (each half, in order), then written.
pub fn write_trajectory<W: Write>(
    mut w: W,
    rows: &[TrajectoryRow],
    frame: Convention,
) -> std::io::Result<()> {
    let format = |rows: &[TrajectoryRow]| {
        let mut out: Vec<u8> = Vec::with_capacity(rows.len() * 200);
        let mut buffer = zmij::Buffer::new();
        for r in rows {
            push_trajectory_row(&mut out, r.time_ns, &r.state, frame, &mut buffer);
            out.push(b'\n');
        }
        out
    };
    w.write_all(TRAJECTORY_COLUMNS.as_bytes())?;
    w.write_all(b"\n")?;
    if rows.len() <= PARALLEL_ROWS {
        return w.write_all(&format(rows));
    }
    let (a, b) = rows.split_at(rows.len() / 2);
    let (first, second) = std::thread::scope(|scope| {
        let worker = scope.spawn(|| format(b));
        (format(a), worker.join())
    });
    w.write_all(&first)?;
    w.write_all(&second.map_err(|_| std::io::Error::other("a formatting thread failed"))?)
}
