//! The recent navigation states and sigmas, for measurements that refer to a time before the
//! filter's and for the state at any recent time (docs/filter.md §8.4.1, §8.18).
//!
//! A ring of states sized once, when the filter is built, from
//! [`super::FilterConfig::history_s`] (no allocation per sample). Between two of them the state
//! at `t` is interpolated: position by the cubic Hermite polynomial through both
//! positions and velocities, velocity linearly, attitude by normalised linear interpolation of
//! the quaternions. With `h` the time between the two states, the interpolation errors are
//! bounded by `h⁴/384 · max|r⁗|` (position), `h²/8 · max|a'|` (velocity) and
//! `(ω h)³/240` (attitude at a constant rate `ω`): at 100 updates per second in a 20 °/s turn at
//! 10 m/s that is 1.1e-11 m, 1.5e-5 m/s and 1.8e-10 rad (docs/filter.md §8.18, tested in
//! tests/filter_api.rs).
//!
//! The sigmas are kept beside the states at every covariance propagation and update, and
//! interpolated linearly in time.

use alloc::vec::Vec;

use nalgebra::{UnitQuaternion, Vector3};

use super::outputs::NavSigmas;
use super::recovery::{local_m, offset_by_m};
use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::state::NavState;

/// A navigation state at `time`, interpolated, with its position as metres east, north and up
/// of a reference state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Interpolated {
    pub position_m: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub q_b_n: UnitQuaternion<f64>,
    /// The mean acceleration between the two states around the time \[m/s²\], ENU (zero when
    /// only one state is kept).
    pub acceleration: Vector3<f64>,
}

/// A ring buffer of fixed capacity, newest last.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Ring<T> {
    entries: Vec<T>,
    /// Index of the newest entry.
    head: usize,
    len: usize,
}

impl<T: Copy> Ring<T> {
    /// A ring of `capacity` (at least 2) holding `first`; fails without the memory.
    fn new(first: T, capacity: usize) -> Result<Self> {
        let capacity = capacity.max(2);
        let mut entries = Vec::new();
        entries
            .try_reserve_exact(capacity)
            .map_err(|_| Error::InvalidParameter {
                what: "filter history",
                value: capacity as f64,
                reason: "the memory for the recent states cannot be reserved",
            })?;
        entries.resize(capacity, first);
        Ok(Self {
            entries,
            head: 0,
            len: 1,
        })
    }

    fn capacity(&self) -> usize {
        self.entries.len()
    }

    /// The indices within the entries (a deserialized ring may not be).
    fn is_consistent(&self) -> bool {
        self.capacity() >= 2
            && self.head < self.capacity()
            && (1..=self.capacity()).contains(&self.len)
    }

    fn push(&mut self, value: T) {
        let n = self.capacity();
        self.head = (self.head + 1) % n;
        self.entries[self.head] = value;
        self.len = (self.len + 1).min(n);
    }

    fn clear_to(&mut self, value: T) {
        self.head = 0;
        self.len = 1;
        self.entries[0] = value;
    }

    /// The `k`-th newest entry (0 = newest, `k < len`).
    fn get(&self, k: usize) -> &T {
        let n = self.capacity();
        &self.entries[(self.head + n - k) % n]
    }

    fn get_mut(&mut self, k: usize) -> &mut T {
        let n = self.capacity();
        &mut self.entries[(self.head + n - k) % n]
    }
}

/// The recent navigation states and their sigmas (see the module docs).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct History {
    states: Ring<NavState>,
    sigmas: Ring<(i64, NavSigmas)>,
}

impl History {
    /// Room for `states` navigation states and `sigmas` sigma records.
    pub fn new(first: NavState, sigma: NavSigmas, states: usize, sigmas: usize) -> Result<Self> {
        Ok(Self {
            states: Ring::new(first, states)?,
            sigmas: Ring::new((first.time_ns, sigma), sigmas)?,
        })
    }

    /// True when both rings' indices are within their entries and the states are valid, in
    /// time order.
    pub fn is_consistent(&self) -> bool {
        if !(self.states.is_consistent() && self.sigmas.is_consistent()) {
            return false;
        }
        (0..self.states.len).all(|k| self.states.get(k).validate().is_ok())
            && (1..self.states.len)
                .all(|k| self.states.get(k).time_ns <= self.states.get(k - 1).time_ns)
    }

    /// Adds the newest state.
    pub fn push(&mut self, state: NavState) {
        self.states.push(state);
    }

    /// Adds the sigmas at `time_ns` (one at the time of the newest replaces it).
    pub fn push_sigmas(&mut self, time_ns: i64, sigmas: NavSigmas) {
        let newest = self.sigmas.get_mut(0);
        if newest.0 == time_ns {
            newest.1 = sigmas;
        } else if time_ns > newest.0 {
            self.sigmas.push((time_ns, sigmas));
        }
    }

    /// Keeps only `state` (after a restart of the time base or a reset).
    pub fn restart(&mut self, state: NavState, sigmas: NavSigmas) {
        self.states.clear_to(state);
        self.sigmas.clear_to((state.time_ns, sigmas));
    }

    /// The newest time kept \[ns\].
    pub fn newest_ns(&self) -> i64 {
        self.states.get(0).time_ns
    }

    /// The oldest time kept \[ns\].
    pub fn oldest_ns(&self) -> i64 {
        self.states.get(self.states.len - 1).time_ns
    }

    /// Applies a correction to every entry (after a filter feedback, so that interpolation
    /// across the feedback sees one consistent trajectory).
    pub fn correct_all(&mut self, mut f: impl FnMut(&mut NavState)) {
        for k in 0..self.states.len {
            f(self.states.get_mut(k));
        }
    }

    /// The two states around `time_ns`, earlier first: two different states whenever more
    /// than one is kept (so that the rate between them is defined at the newest time too).
    pub fn bracket(&self, time_ns: i64) -> Option<(&NavState, &NavState)> {
        if self.states.len == 1 {
            let only = self.states.get(0);
            return (only.time_ns == time_ns).then_some((only, only));
        }
        (1..self.states.len)
            .map(|k| (self.states.get(k), self.states.get(k - 1)))
            .find(|(a, b)| a.time_ns <= time_ns && time_ns <= b.time_ns)
    }

    /// The state at `time_ns` (between the oldest and the newest entry), with its position in
    /// metres from `reference` (`rm`, `rn_cos`: the reference's `R_M + h`, `(R_N + h) cos L`).
    pub fn at(
        &self,
        time_ns: i64,
        reference: &NavState,
        rm: f64,
        rn_cos: f64,
    ) -> Option<Interpolated> {
        let newest = self.states.get(0);
        let bracket = self.bracket(time_ns);
        let (a, b) = if time_ns == newest.time_ns {
            // The newest state itself, not interpolated.
            (newest, newest)
        } else {
            bracket?
        };
        let mut at = interpolate(a, b, time_ns, reference, rm, rn_cos);
        if let Some((a, b)) = bracket
            && b.time_ns > a.time_ns
        {
            at.acceleration =
                (b.vel_enu_mps - a.vel_enu_mps) / ((b.time_ns - a.time_ns) as f64 * 1e-9);
        }
        Some(at)
    }

    /// The state at `time_ns` as a [`NavState`] (see the module docs).
    pub fn state_at(&self, time_ns: i64, earth: &Earth) -> Option<NavState> {
        let (a, b) = self.bracket(time_ns)?;
        Some(interpolate_state(a, b, time_ns, earth))
    }

    /// The sigmas at `time_ns`, linear between the records around it (the oldest before them,
    /// the newest after).
    pub fn sigmas_at(&self, time_ns: i64) -> NavSigmas {
        let r = &self.sigmas;
        let newest = r.get(0);
        if time_ns >= newest.0 {
            return newest.1;
        }
        for k in 1..r.len {
            let (a, b) = (r.get(k), r.get(k - 1));
            if a.0 <= time_ns {
                let s = (time_ns - a.0) as f64 / (b.0 - a.0) as f64;
                return NavSigmas::lerp(&a.1, &b.1, s);
            }
        }
        r.get(r.len - 1).1
    }
}

/// The state at `time_ns` between `a` and `b` (see the module docs), position in metres from
/// `reference`.
pub(crate) fn interpolate(
    a: &NavState,
    b: &NavState,
    time_ns: i64,
    reference: &NavState,
    rm: f64,
    rn_cos: f64,
) -> Interpolated {
    let origin = [reference.lat_rad, reference.lon_rad, reference.height_m];
    let local = |s: &NavState| local_m(&[s.lat_rad, s.lon_rad, s.height_m], &origin, rm, rn_cos);
    if b.time_ns <= a.time_ns {
        return Interpolated {
            position_m: local(b),
            velocity: b.vel_enu_mps,
            q_b_n: b.q_b_n,
            acceleration: Vector3::zeros(),
        };
    }
    let tau = (b.time_ns - a.time_ns) as f64 * 1e-9;
    let s = (time_ns - a.time_ns) as f64 / (b.time_ns - a.time_ns) as f64;
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    let position_m =
        local(a) * h00 + a.vel_enu_mps * (h10 * tau) + local(b) * h01 + b.vel_enu_mps * (h11 * tau);
    let velocity = a.vel_enu_mps * (1.0 - s) + b.vel_enu_mps * s;
    let (qa, mut qb) = (a.q_b_n.into_inner(), b.q_b_n.into_inner());
    if qa.dot(&qb) < 0.0 {
        qb = -qb;
    }
    let q_b_n = UnitQuaternion::new_normalize(qa * (1.0 - s) + qb * s);
    Interpolated {
        position_m,
        velocity,
        q_b_n,
        acceleration: (b.vel_enu_mps - a.vel_enu_mps) / tau,
    }
}

/// [`interpolate`] as a [`NavState`]: the local metres are taken about `b`.
pub(crate) fn interpolate_state(
    a: &NavState,
    b: &NavState,
    time_ns: i64,
    earth: &Earth,
) -> NavState {
    let (rm, rn_cos) = radii(b, earth);
    let i = interpolate(a, b, time_ns, b, rm, rn_cos);
    let [lat_rad, lon_rad, height_m] = offset_by_m(
        &[b.lat_rad, b.lon_rad, b.height_m],
        &i.position_m,
        rm,
        rn_cos,
    );
    NavState {
        time_ns,
        lat_rad,
        lon_rad,
        height_m,
        vel_enu_mps: i.velocity,
        q_b_n: i.q_b_n,
    }
}

/// `R_M + h` and `(R_N + h) cos L` at `s`.
pub(crate) fn radii(s: &NavState, earth: &Earth) -> (f64, f64) {
    let eq = earth.quantities(s.lat_rad, s.height_m, &s.vel_enu_mps);
    (
        eq.r_m + s.height_m,
        (eq.r_n + s.height_m) * sins_model::math::cos(s.lat_rad),
    )
}
