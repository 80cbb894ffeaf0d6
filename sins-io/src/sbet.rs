//! Applanix SBET trajectories and their `smrmsg` accuracy companion (docs/filter.md §8.24): the
//! binary files LiDAR, photogrammetry and SAR software read a POS trajectory from.
//!
//! Both are headerless sequences of little-endian `f64` records:
//!
//! * **SBET**, 17 values (136 bytes): time \[s\], latitude, longitude \[rad\], ellipsoidal height
//!   \[m\], velocity x, y, z \[m/s\], roll, pitch, platform heading, wander angle \[rad\], body
//!   acceleration x, y, z \[m/s²\], body angular rate x, y, z \[rad/s\]. Written with a wander angle
//!   of 0, so x, y, z are north, east, down and the platform heading is the true heading; the
//!   body axes are forward, right, down. The acceleration and angular rate are **derived from the
//!   trajectory** (backward differences of consecutive records: the velocity's change rotated into
//!   the body, the attitude's change as a rotation vector, so the rate is relative to the
//!   navigation frame, without the Earth's rate and the transport rate); the first record has
//!   zeros there.
//! * **smrmsg**, 10 values (80 bytes): time \[s\], north, east, down position sigma \[m\], north,
//!   east, down velocity sigma \[m/s\], roll, pitch, heading sigma \[arc minutes\].
//!
//! The time is the IMU log's time stamp in seconds: an SBET consumer expects GPS seconds of the
//! week, which is the IMU time base `gps-week` of the RTKLIB reader ([`crate::TimeBase`]).

use std::io::Write;

use sins_model::NedFrd;
use sins_nav::NavState;
use sins_nav::filter::NavSigmas;

/// Values per SBET record.
pub const SBET_VALUES: usize = 17;
/// Values per smrmsg record.
pub const SMRMSG_VALUES: usize = 10;
/// Radians per arc minute.
const ARC_MINUTE: f64 = core::f64::consts::PI / (180.0 * 60.0);

/// Seconds of a nanosecond time stamp: the `f64` nearest the exact decimal (the value the
/// trajectory CSV's text reads back to) below 2⁵³ ns (104 days: every GPS-seconds-of-week time);
/// beyond, within one unit in the last place.
pub fn seconds(time_ns: i64) -> f64 {
    if time_ns.unsigned_abs() < 1 << 53 {
        // Both operands exact: one correctly rounded division.
        time_ns as f64 / 1e9
    } else {
        (time_ns / 1_000_000_000) as f64 + (time_ns % 1_000_000_000) as f64 / 1e9
    }
}

/// One SBET record of `state`, with the body acceleration and angular rate from `previous`
/// (zeros without it, or when the two share a time stamp).
pub fn sbet_record(state: &NavState, previous: Option<&NavState>) -> [f64; SBET_VALUES] {
    let v = *state.velocity::<NedFrd>().raw();
    let e = state.euler();
    let q = *state.attitude::<NedFrd>().quaternion();
    let (mut accel, mut rate) = ([0.0; 3], [0.0; 3]);
    if let Some(p) = previous {
        let dt = (state.time_ns() - p.time_ns()) as f64 * 1e-9;
        if dt > 0.0 {
            let dv = (v - *p.velocity::<NedFrd>().raw()) / dt;
            accel = (q.inverse() * dv).into();
            let dq = p.attitude::<NedFrd>().quaternion().inverse() * q;
            rate = (dq.scaled_axis() / dt).into();
        }
    }
    [
        seconds(state.time_ns()),
        state.lat_rad(),
        state.lon_rad(),
        state.height_m(),
        v.x,
        v.y,
        v.z,
        e.roll_rad,
        e.pitch_rad,
        e.heading_rad,
        0.0,
        accel[0],
        accel[1],
        accel[2],
        rate[0],
        rate[1],
        rate[2],
    ]
}

/// One smrmsg record: the sigmas of `sigmas` at `time_ns`.
pub fn smrmsg_record(time_ns: i64, sigmas: &NavSigmas) -> [f64; SMRMSG_VALUES] {
    let p = sigmas.position::<NedFrd>();
    let v = sigmas.velocity::<NedFrd>();
    let a = sigmas.attitude_rad.map(|x| x / ARC_MINUTE);
    [
        seconds(time_ns),
        p[0],
        p[1],
        p[2],
        v[0],
        v[1],
        v[2],
        a[0],
        a[1],
        a[2],
    ]
}

/// Writes one record as little-endian `f64`s.
pub fn write_record(w: &mut dyn Write, values: &[f64]) -> std::io::Result<()> {
    let mut bytes = [0u8; 8 * SBET_VALUES];
    for (chunk, v) in bytes.chunks_exact_mut(8).zip(values) {
        chunk.copy_from_slice(&v.to_le_bytes());
    }
    w.write_all(&bytes[..8 * values.len()])
}
