//! The last navigation states, for measurements that refer to a time before the filter's
//! (docs/filter.md §8.4.1).
//!
//! A fixed ring of [`HISTORY_LEN`] states (no allocation). A measurement at `t` between two of
//! them sees the navigation state interpolated there: position by the cubic Hermite polynomial
//! through both positions and velocities (error `O(Δt⁴)`: micrometres at 100 Hz and 2 m/s²),
//! velocity linearly, attitude by normalised linear interpolation of the quaternions.

use nalgebra::{UnitQuaternion, Vector3};

use super::recovery::local_m;
use crate::state::NavState;

/// How many past navigation states are kept (0.64 s of two-sample updates at 200 Hz).
pub const HISTORY_LEN: usize = 64;

/// A navigation state at `time`, interpolated, with its position as metres east, north and up
/// of a reference state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Interpolated {
    pub position_m: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub q_b_n: UnitQuaternion<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct History {
    entries: [NavState; HISTORY_LEN],
    /// Index of the newest entry.
    head: usize,
    len: usize,
}

impl History {
    pub fn new(first: NavState) -> Self {
        Self {
            entries: [first; HISTORY_LEN],
            head: 0,
            len: 1,
        }
    }

    /// Adds the newest state.
    pub fn push(&mut self, state: NavState) {
        self.head = (self.head + 1) % HISTORY_LEN;
        self.entries[self.head] = state;
        self.len = (self.len + 1).min(HISTORY_LEN);
    }

    /// Keeps only `state` (after a restart of the time base).
    pub fn restart(&mut self, state: NavState) {
        *self = Self::new(state);
    }

    /// The `k`-th newest entry (0 = newest).
    fn get(&self, k: usize) -> &NavState {
        &self.entries[(self.head + HISTORY_LEN - k) % HISTORY_LEN]
    }

    /// The oldest time kept \[ns\].
    pub fn oldest_ns(&self) -> i64 {
        self.get(self.len - 1).time_ns
    }

    /// Applies a correction to every entry (after a filter feedback, so that interpolation
    /// across the feedback sees one consistent trajectory).
    pub fn correct_all(&mut self, mut f: impl FnMut(&mut NavState)) {
        for k in 0..self.len {
            let i = (self.head + HISTORY_LEN - k) % HISTORY_LEN;
            f(&mut self.entries[i]);
        }
    }

    /// The state at `time_ns` (between the oldest and the newest entry), with its position in
    /// metres from `reference` (`rm`, `rn`: the reference's `R_M + h`, `R_N + h`).
    pub fn at(
        &self,
        time_ns: i64,
        reference: &NavState,
        rm: f64,
        rn_cos: f64,
    ) -> Option<Interpolated> {
        let origin = [reference.lat_rad, reference.lon_rad, reference.height_m];
        let local =
            |s: &NavState| local_m(&[s.lat_rad, s.lon_rad, s.height_m], &origin, rm, rn_cos);
        let newest = self.get(0);
        if time_ns == newest.time_ns {
            return Some(Interpolated {
                position_m: local(newest),
                velocity: newest.vel_enu_mps,
                q_b_n: newest.q_b_n,
            });
        }
        for k in 1..self.len {
            let (a, b) = (self.get(k), self.get(k - 1));
            if a.time_ns <= time_ns && time_ns <= b.time_ns {
                let tau = (b.time_ns - a.time_ns) as f64 * 1e-9;
                let s = (time_ns - a.time_ns) as f64 / (b.time_ns - a.time_ns) as f64;
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                let position_m = local(a) * h00
                    + a.vel_enu_mps * (h10 * tau)
                    + local(b) * h01
                    + b.vel_enu_mps * (h11 * tau);
                let velocity = a.vel_enu_mps * (1.0 - s) + b.vel_enu_mps * s;
                let (qa, mut qb) = (a.q_b_n.into_inner(), b.q_b_n.into_inner());
                if qa.dot(&qb) < 0.0 {
                    qb = -qb;
                }
                let q_b_n = UnitQuaternion::new_normalize(qa * (1.0 - s) + qb * s);
                return Some(Interpolated {
                    position_m,
                    velocity,
                    q_b_n,
                });
            }
        }
        None
    }
}
