//! Navigating a recorded log: the engine of the `navigate` example.
//!
//! Input: the `sins-model` increments CSV (`time,dtheta_x,…,dv_z`, body axes of the chosen
//! convention) and the initial conditions at the first row's time (the first row's increment is
//! not integrated: it precedes the start; the one-sample algorithm uses it for its first
//! corrections). Output: one row per update,
//! `time,lat_deg,lon_deg,h_m,v1_mps,v2_mps,v3_mps,roll_deg,pitch_deg,heading_deg`, velocity in the
//! navigation axes of the convention, heading in `[0, 360)`.

use std::io::Write;

use serde::Deserialize;
use sins_model::frames::Vector;
use sins_model::io::csv::format_ns_as_seconds;
use sins_model::units::{DEG, s_to_ns};
use sins_model::{BodySample, EnuRfu, EulerAngles, IncrementSample, LocalLevel, NavFlags, NedFrd};

use crate::config::{Algorithm, Config, VerticalChannel};
use crate::earth::{Earth, GravityModel};
use crate::error::{Error, Result};
use crate::mechanization::Strapdown;
use crate::navigator::Navigator;
use crate::state::NavState;

/// The initial conditions file (`INIT.json`).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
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

/// Which local-level convention the files use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// NED navigation axes, FRD body axes.
    Ned,
    /// ENU navigation axes, RFU body axes.
    Enu,
}

/// Options of a replay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayOptions {
    /// The convention of the input and output files.
    pub frame: Frame,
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

/// Navigates `samples` (body axes of `options.frame`) from `init`. Gaps and unusable samples are
/// bridged and counted; a sample the navigator had to reject or a state it lost (time going
/// backwards, a gap too long to bridge, an update leaving the valid domain) is an error naming
/// its time, never a trajectory that continues silently wrong.
pub fn replay(
    samples: &[IncrementSample],
    init: &InitialConditions,
    options: &ReplayOptions,
) -> Result<Replay> {
    match options.frame {
        Frame::Ned => replay_in::<NedFrd>(samples, init, options),
        Frame::Enu => replay_in::<EnuRfu>(samples, init, options),
    }
}

fn replay_in<C: LocalLevel>(
    samples: &[IncrementSample],
    init: &InitialConditions,
    options: &ReplayOptions,
) -> Result<Replay> {
    if samples.len() < 3 {
        return Err(Error::TooFewSamples {
            what: "a replay",
            needed: 3,
            found: samples.len(),
        });
    }
    let t0 = s_to_ns(init.time_s).ok_or(Error::InvalidParameter {
        what: "initial time",
        value: init.time_s,
        reason: "must be finite",
    })?;
    if (t0 - samples[0].time_ns).abs() > 1_000 {
        return Err(Error::InvalidParameter {
            what: "initial time",
            value: init.time_s,
            reason: "must be the first row's time (within 1 µs)",
        });
    }
    let nominal = samples[1].interval_ns;
    let euler = EulerAngles::from_degrees(init.roll_deg, init.pitch_deg, init.heading_deg);
    let start = NavState::from_euler::<C>(
        samples[0].time_ns,
        init.lat_deg * DEG,
        init.lon_deg * DEG,
        init.h_m,
        Vector::from_raw(init.vel_mps.into()),
        euler,
    )?;
    let config = Config {
        earth: Earth::wgs84().with_gravity(options.gravity),
        algorithm: options.algorithm,
        vertical: if options.hold_height {
            VerticalChannel::Hold { height_m: init.h_m }
        } else {
            VerticalChannel::Free
        },
        nominal_interval_ns: nominal,
        ..Config::at_rate(1.0)
    };
    let mut strapdown = Strapdown::new(config, start)?;
    // The first row precedes the start; it seeds the one-sample corrections.
    strapdown.seed_previous(&BodySample::<C::Body>::new(samples[0]).to_frame());
    let mut nav: Navigator<C> = Navigator::new(strapdown);
    let mut out = Replay {
        rows: Vec::with_capacity(samples.len() / 2 + 1),
        bridged_gaps: 0,
        replaced_samples: 0,
        bridged_ns: 0,
    };
    for s in &samples[1..] {
        let step = nav.push(&BodySample::<C::Body>::new(*s));
        if step.flags.is_rejected() || step.flags.state_lost() {
            return Err(Error::StateLost {
                time_ns: s.time_ns,
                flags: step.flags,
            });
        }
        out.bridged_gaps += step.flags.contains(NavFlags::GAP_BRIDGED) as usize;
        out.replaced_samples += step.flags.contains(NavFlags::SAMPLE_REPLACED) as usize;
        out.bridged_ns += step.bridged_ns;
        if step.advanced {
            out.rows.push(TrajectoryRow {
                time_ns: s.time_ns,
                state: *nav.state(),
            });
        }
    }
    Ok(out)
}

/// Writes rows as the trajectory CSV in the convention `frame`.
pub fn write_trajectory<W: Write>(
    mut w: W,
    rows: &[TrajectoryRow],
    frame: Frame,
) -> std::io::Result<()> {
    writeln!(
        w,
        "time,lat_deg,lon_deg,h_m,v1_mps,v2_mps,v3_mps,roll_deg,pitch_deg,heading_deg"
    )?;
    for r in rows {
        let v = match frame {
            Frame::Ned => *r.state.velocity::<NedFrd>().raw(),
            Frame::Enu => r.state.vel_enu_mps,
        };
        let e = r.state.euler();
        // Round to the printed precision before wrapping, so that 359.9999999 prints as 0.
        let mut heading = (e.heading_deg_0_360() * 1e6).round() / 1e6;
        if heading >= 360.0 {
            heading -= 360.0;
        }
        writeln!(
            w,
            "{},{:.10},{:.10},{:.4},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            format_ns_as_seconds(r.time_ns),
            r.state.lat_rad / DEG,
            r.state.lon_rad / DEG,
            r.state.height_m,
            v.x,
            v.y,
            v.z,
            e.roll_rad / DEG,
            e.pitch_rad / DEG,
            heading
        )?;
    }
    Ok(())
}
