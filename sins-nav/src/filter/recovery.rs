//! Recovery from a wrong navigation state: no lock-out, the in-motion heading alignment, gaps

use nalgebra::Vector3;
use sins_model::units::DEG;

use crate::state::NavState;

/// Settings of the recovery.
///
/// Recovery from a wrong navigation state: no lock-out, the in-motion heading alignment, gaps
/// (docs/filter.md §8.12, §8.13).
///
/// **Lock-out.** A filter whose state is wrong while its covariance says it is right rejects
/// every later fix at the gate and never recovers on its own. The filter therefore watches its
/// rejections: when GNSS fixes have been rejected for at least [`RecoveryConfig::reset_after_s`]
/// and [`RecoveryConfig::reset_after_epochs`] in a row, and those fixes **agree with each other**
/// (each one's second difference with the two before it matches the INS's own second difference
/// over the same times, which no velocity or position offset of the INS changes and a rotation of
/// it changes only in direction: `| |Δ²p_gnss| − |Δ²p_ins| | ≤ 4σ + 0.5 m + 0.2 |Δ²p_ins|`), the
/// filter decides that it is the one that is wrong and **resets**: position to the fix (through
/// the lever arm), velocity to the GNSS velocity (or to the fixes' own differences corrected by the
/// INS's velocity change), the heading turned by the angle between the fixes' track and the INS's
/// track over the rejected span when they differ by more than their uncertainty, covariances of
/// those states restarted, the sensor states kept. Lone outliers, and fixes that jump about,
/// never satisfy the agreement and stay rejected. After a GNSS outage (no fix for
/// [`super::OUTAGE_S`]) three agreeing rejected fixes suffice: the INS has coasted,
/// and fixes that agree with each other but not with it show that it drifted beyond its sigma.
///
/// **Unknown heading.** A heading that is not given (or given with a sigma above
/// [`RecoveryConfig::max_linear_heading_sigma_rad`]) is never linearised: the heading state is
/// held decoupled, fixes at rest are applied with the lever arm's unknown direction in their
/// noise, and fixes in motion are deferred until the platform has moved far enough for the
/// track to fix the heading to [`RecoveryConfig::alignment_sigma_rad`] (or, above
/// [`RecoveryConfig::alignment_speed_mps`], to the linear filter's reach): the angle
/// between the GNSS track and the INS track since the last fix at rest is the heading error
/// (a rotation of the whole inertial solution about the vertical changes the INS track by exactly
/// that rotation), with the sigma of the two tracks' perpendicular disagreement over their length.
/// When the fixes carry a velocity, the INS is instead held on each deferred fix (position and
/// velocity set to the GNSS's, so it never drifts away), and the heading error is the
/// least-squares rotation between the INS's velocity change since the previous fix and the
/// GNSS's (`atan2(Σ Δv_ins × Δv_gnss, Σ Δv_ins · Δv_gnss)`, a two-dimensional Wahba problem),
/// taken once its sigma (the residual variance over `Σ |Δv_ins|²`) is small enough and the
/// residuals are those of the velocity noise: an INS whose changes are no rotation of the
/// GNSS's (a wrong gyro sign, a wrong axis) is never aligned, and says so. No assumption that
/// the platform moves along one of its axes is made.
///
/// **Gaps.** A bridged gap (held rates) adds the motion the IMU did not see to the covariance, as
/// a random jerk and angular acceleration over the gap; after a gap too long to bridge the next
/// rejected fix resets at once.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RecoveryConfig {
    /// Reset after GNSS fixes have been rejected for at least this long \[s\]; `None`: never.
    pub reset_after_s: Option<f64>,
    /// ... and at least this many fixes in a row.
    pub reset_after_epochs: u32,
    /// The heading is aligned in motion once the GNSS track fixes it to
    /// [`Self::alignment_sigma_rad`], or once the GNSS speed exceeds this \[m/s\] with a sigma
    /// under [`Self::max_linear_heading_sigma_rad`].
    pub alignment_speed_mps: f64,
    /// See [`Self::alignment_speed_mps`] \[rad\].
    pub alignment_sigma_rad: f64,
    /// A given heading whose sigma exceeds this is treated as unknown \[rad\].
    pub max_linear_heading_sigma_rad: f64,
    /// The unseen motion of a bridged gap: random jerk \[m/s³\].
    pub gap_jerk_mps3: f64,
    /// ... and random angular acceleration \[rad/s²\].
    pub gap_angular_acceleration_rad_s2: f64,
}

impl Default for RecoveryConfig {
    /// Reset after 10 s and 5 fixes rejected in a row; heading alignment once the track fixes it
    /// to 3°, or above 1 m/s to 10°; headings
    /// with a sigma above 10° treated as unknown; a bridged gap's motion as a 3 m/s³ jerk and a
    /// 5 °/s² angular acceleration.
    fn default() -> Self {
        Self {
            reset_after_s: Some(10.0),
            reset_after_epochs: 5,
            alignment_speed_mps: 1.0,
            alignment_sigma_rad: 3.0 * DEG,
            max_linear_heading_sigma_rad: 10.0 * DEG,
            gap_jerk_mps3: 3.0,
            gap_angular_acceleration_rad_s2: 5.0 * DEG,
        }
    }
}

impl RecoveryConfig {
    pub(crate) fn validate(&self) -> Result<(), (&'static str, f64, &'static str)> {
        if let Some(t) = self.reset_after_s
            && !(t.is_finite() && t >= 0.0)
        {
            return Err(("reset-after time", t, "must be finite and >= 0"));
        }
        for (what, v) in [
            ("alignment speed", self.alignment_speed_mps),
            ("alignment sigma", self.alignment_sigma_rad),
            (
                "largest linear heading sigma",
                self.max_linear_heading_sigma_rad,
            ),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err((what, v, "must be finite and > 0"));
            }
        }
        for (what, v) in [
            ("gap jerk", self.gap_jerk_mps3),
            (
                "gap angular acceleration",
                self.gap_angular_acceleration_rad_s2,
            ),
        ] {
            if !(v.is_finite() && (0.0..=1e6).contains(&v)) {
                return Err((what, v, "must be finite, >= 0 and <= 1e6"));
            }
        }
        Ok(())
    }
}

/// Why the navigation state was reset.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ResetReason {
    /// GNSS fixes that agree with each other were rejected for a sustained time.
    SustainedRejection {
        /// Fixes rejected in a row.
        rejected_epochs: u32,
        /// Over this time \[s\].
        rejected_s: f64,
    },
    /// The first rejected fix after a gap too long to bridge.
    AfterGap,
    /// Three agreeing fixes rejected after a GNSS outage (the INS drifted beyond its sigma).
    AfterOutage {
        /// Fixes rejected in a row.
        rejected_epochs: u32,
    },
    /// The in-motion heading alignment (the heading was unknown).
    HeadingAlignment,
}

/// What a reset did (returned with the fix that caused it).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ResetReport {
    /// The filter's time \[ns\].
    pub time_ns: i64,
    /// Why.
    pub reason: ResetReason,
    /// The position change \[m\] (horizontal and vertical together).
    pub position_change_m: f64,
    /// The velocity change \[m/s\].
    pub velocity_change_mps: f64,
    /// The heading rotation applied \[rad\] (0 when the heading was kept).
    pub heading_change_rad: f64,
    /// The heading sigma after the reset \[rad\].
    pub heading_sigma_rad: f64,
}

/// A GNSS fix and the INS's antenna at its time, both geodetic (for differences later).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct FixPair {
    pub time_ns: i64,
    /// The fix: latitude, longitude \[rad\], height \[m\].
    pub gnss: [f64; 3],
    /// The INS's antenna at the fix's time.
    pub ins: [f64; 3],
    /// The INS's velocity then (ENU) \[m/s\].
    pub ins_velocity: Vector3<f64>,
    /// Horizontal and vertical sigma of the fix \[m\].
    pub sigma_h_m: f64,
    pub sigma_v_m: f64,
}

/// Local metres (east, north, up) of `p` from `origin`, both `[lat, lon, h]`, with the radii
/// `rm = R_M + h`, `rn_cos = (R_N + h) cos L` of the origin; longitude differences wrapped.
pub(crate) fn local_m(p: &[f64; 3], origin: &[f64; 3], rm: f64, rn_cos: f64) -> Vector3<f64> {
    Vector3::new(
        wrap_pi(p[1] - origin[1]) * rn_cos,
        (p[0] - origin[0]) * rm,
        p[2] - origin[2],
    )
}

/// The inverse of [`local_m`]: `[lat, lon, h]` of the point `d` local metres (east, north, up)
/// from `origin`, the longitude wrapped.
pub(crate) fn offset_by_m(origin: &[f64; 3], d: &Vector3<f64>, rm: f64, rn_cos: f64) -> [f64; 3] {
    [
        origin[0] + d.y / rm,
        wrap_pi(origin[1] + d.x / rn_cos),
        origin[2] + d.z,
    ]
}

pub(crate) use crate::state::wrap_longitude as wrap_pi;

/// The longest run of rejected fixes kept for the agreement test.
const TRACKED: usize = 8;

/// The run of rejected fixes since the last applied one (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct RejectionTracker {
    ring: [Option<FixPair>; TRACKED],
    /// Fixes in the current agreeing run.
    count: u32,
    /// The first fix of the run (kept beyond the ring for the heading's baseline).
    first: Option<FixPair>,
}

impl RejectionTracker {
    pub fn new() -> Self {
        Self {
            ring: [None; TRACKED],
            count: 0,
            first: None,
        }
    }

    pub fn clear(&mut self) {
        *self = Self::new();
    }

    fn get(&self, back: usize) -> Option<&FixPair> {
        if back as u32 >= self.count.min(TRACKED as u32) {
            return None;
        }
        let i = (self.count as usize - 1 - back) % TRACKED;
        self.ring[i].as_ref()
    }

    /// The newest and the first fix of the run.
    pub fn ends(&self) -> Option<(&FixPair, &FixPair)> {
        Some((self.get(0)?, self.first.as_ref()?))
    }

    /// The newest fix but one.
    pub fn previous(&self) -> Option<&FixPair> {
        self.get(1)
    }

    /// Adds a rejected fix; a fix that disagrees with the two before it starts a new run with
    /// the last two.
    pub fn push(&mut self, pair: FixPair, rm: f64, rn_cos: f64) {
        if let (Some(a), Some(b)) = (self.get(1).copied(), self.get(0).copied())
            && !agree(&a, &b, &pair, rm, rn_cos)
        {
            self.clear();
            self.push_unchecked(b);
        }
        self.push_unchecked(pair);
    }

    fn push_unchecked(&mut self, pair: FixPair) {
        if self.count == 0 {
            self.first = Some(pair);
        }
        let i = self.count as usize % TRACKED;
        self.ring[i] = Some(pair);
        self.count += 1;
    }

    /// Fixes in the agreeing run and its duration \[s\].
    pub fn run(&self) -> (u32, f64) {
        match self.ends() {
            Some((last, first)) => (self.count, (last.time_ns - first.time_ns) as f64 * 1e-9),
            None => (0, 0.0),
        }
    }
}

/// True when fix `c`'s second difference with `a` and `b` matches the INS's (see the module
/// docs).
fn agree(a: &FixPair, b: &FixPair, c: &FixPair, rm: f64, rn_cos: f64) -> bool {
    let (tab, tbc) = (
        (b.time_ns - a.time_ns) as f64,
        (c.time_ns - b.time_ns) as f64,
    );
    if !(tab > 0.0 && tbc > 0.0) {
        return false;
    }
    let r = tbc / tab;
    let second = |pa: &[f64; 3], pb: &[f64; 3], pc: &[f64; 3]| {
        let ab = local_m(pb, pa, rm, rn_cos);
        let bc = local_m(pc, pb, rm, rn_cos);
        bc - ab * r
    };
    let dg = second(&a.gnss, &b.gnss, &c.gnss).norm();
    let di = second(&a.ins, &b.ins, &c.ins).norm();
    let var = |s: f64, t: f64| s * s + t * t;
    let sigma = sins_model::math::sqrt(
        var(c.sigma_h_m, c.sigma_v_m)
            + var(b.sigma_h_m, b.sigma_v_m) * (1.0 + r) * (1.0 + r)
            + var(a.sigma_h_m, a.sigma_v_m) * r * r,
    );
    (dg - di).abs() <= 4.0 * sigma + 0.5 + 0.2 * di
}

/// The heading rotation (about the local vertical, counter-clockwise seen from above) that turns
/// the INS's horizontal track `ins` into the GNSS track `gnss`, with its sigma from the
/// perpendicular disagreement `sigma_m` of the tracks; `None` when the tracks are too short or
/// too different in length for the angle to mean a rotation.
pub(crate) fn track_rotation(
    ins: &Vector3<f64>,
    gnss: &Vector3<f64>,
    sigma_m: f64,
) -> Option<(f64, f64)> {
    let (li, lg) = (
        sins_model::math::hypot(ins.x, ins.y),
        sins_model::math::hypot(gnss.x, gnss.y),
    );
    if !(lg > 10.0 * sigma_m && li > 0.0 && (0.7..=1.3).contains(&(li / lg))) {
        return None;
    }
    let cross = ins.x * gnss.y - ins.y * gnss.x;
    let dot = ins.x * gnss.x + ins.y * gnss.y;
    Some((sins_model::math::atan2(cross, dot), sigma_m / lg))
}

/// The least-squares rotation between the INS's and the GNSS's velocity changes while the
/// heading is unknown (see the module docs): sums over pairs of horizontal changes
/// `(Δv_ins, Δv_gnss)` of `Δv_ins × Δv_gnss`, `Δv_ins · Δv_gnss`, `|Δv_ins|²`, `|Δv_gnss|²`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct VelocityChangeFit {
    cross: f64,
    dot: f64,
    ins2: f64,
    gnss2: f64,
    /// Sum of the expected variance of a change's residual (per axis).
    noise2: f64,
    pairs: u32,
}

/// What a [`VelocityChangeFit`] says.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct FitResult {
    pub angle: f64,
    pub sigma: f64,
    /// The residual's RMS per axis over its expected value.
    pub residual_ratio: f64,
    pub pairs: u32,
}

impl VelocityChangeFit {
    /// Adds a pair of horizontal velocity changes with the expected residual variance per axis.
    pub fn push(&mut self, ins: &Vector3<f64>, gnss: &Vector3<f64>, noise_var: f64) {
        self.cross += ins.x * gnss.y - ins.y * gnss.x;
        self.dot += ins.x * gnss.x + ins.y * gnss.y;
        self.ins2 += ins.x * ins.x + ins.y * ins.y;
        self.gnss2 += gnss.x * gnss.x + gnss.y * gnss.y;
        self.noise2 += noise_var;
        self.pairs += 1;
    }

    /// The rotation turning the INS's changes into the GNSS's, its sigma (the residual variance
    /// over the INS changes' energy) and the residual's size against its expectation.
    pub fn result(&self) -> Option<FitResult> {
        if self.pairs < 4 || !(self.ins2 > 0.0) {
            return None;
        }
        let angle = sins_model::math::atan2(self.cross, self.dot);
        let (s, c) = sins_model::math::sin_cos(angle);
        let residual2 = (self.gnss2 + self.ins2 - 2.0 * (c * self.dot + s * self.cross)).max(0.0);
        let per_axis = residual2 / (2.0 * self.pairs as f64);
        let expected = self.noise2 / self.pairs as f64;
        let var = per_axis.max(expected);
        Some(FitResult {
            angle,
            sigma: sins_model::math::sqrt(var / self.ins2),
            residual_ratio: sins_model::math::sqrt(per_axis / expected),
            pairs: self.pairs,
        })
    }
}

/// The heading's status.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) enum HeadingStatus {
    /// Known within the linear filter's reach.
    Known,
    /// Unknown: held decoupled until the in-motion alignment. `anchor`: the last fix applied at
    /// rest (or the first deferred one), the start of the track that will fix the heading, with
    /// the horizontal position variance of the filter then.
    Unknown { anchor: Option<(FixPair, f64)> },
}

/// The unknown heading's evidence from GNSS velocities: the fit, and the last fix's GNSS
/// velocity (ENU) to which the INS was set.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct VelocityEvidence {
    pub fit: VelocityChangeFit,
    /// The time \[ns\] and GNSS velocity of the last hold (or fix at rest).
    pub last: Option<(i64, Vector3<f64>)>,
    /// The INS was held on a fix since the anchor (the track since the anchor is then void).
    pub held: bool,
}

/// The recovery's state inside the filter.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Recovery {
    pub rejections: RejectionTracker,
    pub heading: HeadingStatus,
    /// After a gap too long to bridge, until the next applied fix.
    pub after_gap: bool,
    /// After a GNSS outage (no fix for [`super::OUTAGE_S`]), until the next applied
    /// fix.
    pub after_outage: bool,
    /// The time of the last applied GNSS fix \[ns\].
    pub last_applied_ns: Option<i64>,
    /// The last fix seen (applied or not).
    pub last_fix: Option<FixPair>,
    /// The unknown heading's evidence from GNSS velocities.
    pub velocity_evidence: VelocityEvidence,
}

impl Recovery {
    pub fn new(heading_known: bool) -> Self {
        Self {
            rejections: RejectionTracker::new(),
            heading: if heading_known {
                HeadingStatus::Known
            } else {
                HeadingStatus::Unknown { anchor: None }
            },
            after_gap: false,
            after_outage: false,
            last_applied_ns: None,
            last_fix: None,
            velocity_evidence: VelocityEvidence::default(),
        }
    }

    pub fn heading_known(&self) -> bool {
        self.heading == HeadingStatus::Known
    }

    /// True when the rejections so far call for a reset.
    pub fn reset_due(&self, config: &RecoveryConfig) -> Option<ResetReason> {
        let (count, span_s) = self.rejections.run();
        if count == 0 {
            return None;
        }
        if self.after_gap {
            return Some(ResetReason::AfterGap);
        }
        let after = config.reset_after_s?;
        if self.after_outage && count >= 3 {
            // The INS coasted through an outage: fixes after it that agree with each other
            // but not with the INS show a drift beyond its sigma.
            return Some(ResetReason::AfterOutage {
                rejected_epochs: count,
            });
        }
        (count >= config.reset_after_epochs.max(3) && span_s >= after).then_some(
            ResetReason::SustainedRejection {
                rejected_epochs: count,
                rejected_s: span_s,
            },
        )
    }
}

/// A state turned about the local vertical by `angle` (counter-clockwise seen from above):
/// velocity and attitude; the position is left to the caller.
pub(crate) fn rotate_about_vertical(state: &mut NavState, angle: f64) {
    let rotation = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
    state.vel_enu_mps = rotation * state.vel_enu_mps;
    state.q_b_n = rotation * state.q_b_n;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(t_s: f64, gnss_e: f64, ins_e: f64) -> FixPair {
        let rm = 6.4e6;
        FixPair {
            time_ns: (t_s * 1e9) as i64,
            gnss: [0.0, gnss_e / rm, 0.0],
            ins: [0.0, ins_e / rm, 0.0],
            ins_velocity: Vector3::zeros(),
            sigma_h_m: 0.02,
            sigma_v_m: 0.04,
        }
    }

    #[test]
    fn an_offset_track_agrees_and_jumping_fixes_do_not() {
        let (rm, rn_cos) = (6.4e6, 6.4e6);
        let mut t = RejectionTracker::new();
        // Fixes 1 km from the INS, both moving at 10 m/s: one agreeing run.
        for k in 0..12 {
            t.push(
                pair(k as f64, 1000.0 + 10.0 * k as f64, 10.0 * k as f64),
                rm,
                rn_cos,
            );
        }
        assert_eq!(t.run(), (12, 11.0));
        // A fix that jumps by 5 m restarts the run with the two last ones.
        t.push(pair(12.0, 1125.0, 120.0), rm, rn_cos);
        assert_eq!(t.run().0, 2);
        let config = RecoveryConfig::default();
        let mut r = Recovery::new(true);
        r.rejections = t;
        assert!(r.reset_due(&config).is_none());
        // An INS velocity offset (1 m/s) does not change second differences.
        let mut u = RejectionTracker::new();
        for k in 0..12 {
            u.push(pair(k as f64, 10.0 * k as f64, 11.0 * k as f64), rm, rn_cos);
        }
        assert_eq!(u.run().0, 12);
        r.rejections = u;
        assert!(matches!(
            r.reset_due(&config),
            Some(ResetReason::SustainedRejection {
                rejected_epochs: 12,
                ..
            })
        ));
    }

    #[test]
    fn the_velocity_change_fit_finds_a_rotation_and_refuses_a_reflection() {
        let angle = -0.8_f64;
        let rot = |v: &Vector3<f64>, a: f64| {
            Vector3::new(
                v.x * a.cos() - v.y * a.sin(),
                v.x * a.sin() + v.y * a.cos(),
                0.0,
            )
        };
        let mut fit = VelocityChangeFit::default();
        let mut mirror = VelocityChangeFit::default();
        for k in 0..20 {
            let g = Vector3::new((k as f64 * 0.7).sin(), (k as f64 * 1.3).cos(), 0.0) * 0.5;
            // The INS sees the GNSS's change turned by −angle.
            let i = rot(&g, -angle);
            fit.push(&i, &g, 1e-4);
            mirror.push(&Vector3::new(i.x, -i.y, 0.0), &g, 1e-4);
        }
        let r = fit.result().unwrap();
        assert!(
            (r.angle - angle).abs() < 1e-12 && r.residual_ratio < 1e-6,
            "{r:?}"
        );
        let m = mirror.result().unwrap();
        assert!(m.residual_ratio > 10.0, "{m:?}");
    }

    #[test]
    fn the_track_rotation_is_the_heading_error() {
        let angle = 0.6_f64;
        let gnss = Vector3::new(30.0, 40.0, 1.0);
        let ins = Vector3::new(
            gnss.x * angle.cos() + gnss.y * angle.sin(),
            -gnss.x * angle.sin() + gnss.y * angle.cos(),
            1.0,
        );
        let (rot, sigma) = track_rotation(&ins, &gnss, 0.5).unwrap();
        assert!((rot - angle).abs() < 1e-12 && (sigma - 0.01).abs() < 1e-12);
        // Too short, or lengths too different for a rotation.
        assert!(track_rotation(&ins, &gnss, 10.0).is_none());
        assert!(track_rotation(&(ins * 2.0), &gnss, 0.5).is_none());
        assert!((wrap_pi(3.0 * core::f64::consts::PI) + core::f64::consts::PI).abs() < 1e-15);
        assert_eq!(wrap_pi(0.5), 0.5);
    }
}
