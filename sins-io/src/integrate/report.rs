//! What an integration did, in words for stderr ([`IntegrationSummary::messages`],
//! [`IntegrationSummary::warnings`]) and as JSON ([`IntegrationReport`], the `--report` file;
//! docs/filter.md §8.14).

use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use serde::Serialize;
use sins_model::units::DEG;

use super::{IntegrationSummary, MountingSource};
use sins_nav::filter::{Consistency, ResetReason, StatisticKind};

fn s(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

/// The longest list of rest intervals written out in full on stderr.
const REST_LISTED: usize = 8;

impl IntegrationSummary {
    /// What the run did, one line each (for stderr): the start, every reset and restart, the
    /// rest intervals, the mounting, ignored fixes.
    pub fn messages(&self) -> Vec<String> {
        let mut out = Vec::new();
        let st = &self.start;
        let mut parts: Vec<String> = Vec::new();
        if let Some(line) = st.position_from_fix_line {
            parts.push(format!("position from the GNSS fix of line {line}"));
        }
        if let Some((rest_s, roll, pitch)) = st.levelled {
            parts.push(format!(
                "levelled from {rest_s:.1} s at rest (roll {:.2}°, pitch {:.2}°)",
                roll / DEG,
                pitch / DEG
            ));
        }
        match st.velocity_at_rest {
            Some(true) => parts.push("velocity zero (at rest)".into()),
            Some(false) => parts.push("velocity from the GNSS".into()),
            None => {}
        }
        if st.heading_unknown {
            parts.push("heading unknown (aligned in motion from the GNSS track)".into());
        }
        if !parts.is_empty() {
            out.push(format!(
                "started at {:.3} s: {}",
                s(st.time_ns),
                parts.join(", ")
            ));
        }
        for r in &self.resets {
            let what = match r.reason {
                ResetReason::SustainedRejection {
                    rejected_epochs,
                    rejected_s,
                } => format!(
                    "reset to GNSS after {rejected_epochs} agreeing fixes rejected over {rejected_s:.1} s"
                ),
                ResetReason::AfterGap => "reset to GNSS after an IMU gap too long to bridge".into(),
                ResetReason::AfterOutage { rejected_epochs } => format!(
                    "reset to GNSS after a GNSS outage ({rejected_epochs} agreeing fixes rejected: the INS drifted beyond its sigma)"
                ),
                ResetReason::HeadingAlignment => {
                    "heading aligned in motion from the GNSS track".into()
                }
            };
            out.push(format!(
                "{what} at {:.3} s: position moved {:.3} m, velocity {:.3} m/s, heading turned {:.2}° (sigma now {:.2}°)",
                s(r.time_ns),
                r.position_change_m,
                r.velocity_change_mps,
                r.heading_change_rad / DEG,
                r.heading_sigma_rad / DEG
            ));
        }
        for &t in &self.restarts {
            out.push(format!(
                "IMU gap too long to bridge before {:.3} s: navigation restarted with the initial sigmas",
                s(t)
            ));
        }
        if !self.rest_intervals.is_empty() {
            let total: f64 = self.rest_intervals.iter().map(|&(a, b)| s(b - a)).sum();
            let listed: Vec<String> = self
                .rest_intervals
                .iter()
                .take(REST_LISTED)
                .map(|&(a, b)| format!("{:.2}–{:.2} s", s(a), s(b)))
                .collect();
            let more = self.rest_intervals.len().saturating_sub(REST_LISTED);
            out.push(format!(
                "at rest (zero-velocity and zero-angular-rate updates) {} time(s), {total:.1} s in all: {}{}",
                self.rest_intervals.len(),
                listed.join(", "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            ));
        }
        match self.mounting {
            Some(MountingSource::Given(m)) => out.push(format!(
                "non-holonomic constraint in the vehicle's axes: mounting given (roll {:.2}°, pitch {:.2}°, yaw {:.2}°)",
                m.roll_rad / DEG,
                m.pitch_rad / DEG,
                m.yaw_rad / DEG
            )),
            Some(MountingSource::Estimated(e, t)) => out.push(format!(
                "non-holonomic constraint from {:.3} s: mounting estimated from {:.1} s of straight driving: pitch {:.2}°, yaw {:.2}° (one-second spread {:.2}°, {:.2}°)",
                s(t),
                e.used_s,
                e.mounting.pitch_rad / DEG,
                e.mounting.yaw_rad / DEG,
                e.spread_rad[1] / DEG,
                e.spread_rad[0] / DEG
            )),
            None => {}
        }
        for (name, (now, max)) in ["position", "velocity"].iter().zip(self.noise_scales) {
            if max > 1.0 {
                out.push(format!(
                    "GNSS {name} variances scaled by up to {max:.3} (sigmas × {:.2}; {now:.3} at the end) where the fixes disagreed with the filter beyond their sigmas (the receiver's sigmas optimistic, or the state wrong until a reset)",
                    max.sqrt()
                ));
            }
        }
        let (offset, sigma) = self.gnss_time_offset_s;
        if sigma > 0.0 {
            out.push(format!(
                "GNSS time offset estimated: {offset:.4} s ± {sigma:.4} s (a fix tagged t is valid at IMU time t + offset)"
            ));
        } else if offset != 0.0 {
            out.push(format!("GNSS time offset given: {offset:.4} s"));
        }
        if self.fixes_in_gaps > 0 {
            out.push(format!(
                "{} GNSS fix(es) inside IMU gaps ignored (no navigation state at their time)",
                self.fixes_in_gaps
            ));
        }
        let (before, after) = self.fixes_outside;
        if before + after > 0 {
            out.push(format!(
                "{before} GNSS fix(es) before the IMU's first row and {after} after its last ignored"
            ));
        }
        if let Some(stats) = &self.statistics {
            for kind in StatisticKind::ALL {
                let k = stats.kind(kind);
                if k.applied + k.rejected + k.deferred == 0 {
                    continue;
                }
                out.push(format!(
                    "{}: {} applied ({} down-weighted), {} rejected, {} deferred; mean NIS {:.3} (expected {})",
                    kind.name(),
                    k.applied,
                    k.downweighted,
                    k.rejected,
                    k.deferred,
                    k.mean_nis(),
                    kind.dimension()
                ));
            }
        }
        out
    }

    /// What the user must know about the result (for stderr, after "warning:"): noise settings
    /// the data contradict, drift over outages beyond the filter's sigma, a heading never
    /// aligned, an end the GNSS does not confirm.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(stats) = &self.statistics {
            for kind in StatisticKind::ALL {
                match stats.kind(kind).consistency() {
                    Consistency::NoiseTooSmall { ratio, share } => out.push(format!(
                        "{}: the mean NIS of a {}-epoch window is above its 99% band in {:.0}% of the windows (up to {ratio:.1} times its expected value): the noise settings (the measurement sigmas or the IMU noise) are too small for this data",
                        kind.name(),
                        sins_nav::filter::NIS_WINDOW,
                        share * 100.0
                    )),
                    Consistency::NoiseTooLarge { ratio, share } => out.push(format!(
                        "{}: the mean NIS of a {}-epoch window is below its 99% band in {:.0}% of the windows (down to {ratio:.2} times its expected value): the noise settings are too large for this data",
                        kind.name(),
                        sins_nav::filter::NIS_WINDOW,
                        share * 100.0
                    )),
                    _ => {}
                }
            }
            let o = &stats.outages;
            if o.too_large() {
                out.push(format!(
                    "the drift over {} GNSS outage(s) was {:.1} times the filter's own sigma (chi-square tail {:.1e}): the IMU noise settings are too small for this data",
                    o.fixes,
                    o.drift_to_sigma(),
                    o.tail()
                ));
            }
            let deferred = stats.kind(StatisticKind::GnssPosition).deferred;
            if self.start.heading_unknown
                && !self
                    .resets
                    .iter()
                    .any(|r| r.reason == ResetReason::HeadingAlignment)
            {
                let why = match self.heading_evidence {
                    Some((ratio, pairs)) if ratio > 3.0 => format!(
                        "over {pairs} pairs the INS's velocity changes were no rotation of the GNSS's (residuals {ratio:.1} times the velocity noise): check the IMU's axes and signs"
                    ),
                    _ => "the platform never moved far enough to fix it".into(),
                };
                out.push(format!(
                    "the heading was never aligned ({deferred} fixes deferred): {why}; heading sigmas are those of an unknown heading"
                ));
            }
        }
        if self.end.unconfirmed() {
            let (n, t) = self.end.rejected_run;
            out.push(format!(
                "the end of the solution is not confirmed by the GNSS: the last {n} fix(es) over {t:.1} s were rejected, the last {:.1} m off ({:.1} sigma)",
                self.end.innovation_m,
                self.end.innovation_m / self.end.innovation_sigma_m
            ));
        }
        out
    }

    /// The JSON report of the run.
    pub fn report(&self) -> IntegrationReport {
        let kinds = self
            .statistics
            .as_ref()
            .map(|stats| {
                StatisticKind::ALL
                    .iter()
                    .map(|&kind| {
                        let k = stats.kind(kind);
                        let (verdict, ratio, share) = match k.consistency() {
                            Consistency::TooFewEpochs => ("too_few_epochs", f64::NAN, f64::NAN),
                            Consistency::Consistent => ("consistent", f64::NAN, f64::NAN),
                            Consistency::NoiseTooSmall { ratio, share } => {
                                ("noise_too_small", ratio, share)
                            }
                            Consistency::NoiseTooLarge { ratio, share } => {
                                ("noise_too_large", ratio, share)
                            }
                        };
                        KindReport {
                            kind: kind.name(),
                            dimension: kind.dimension(),
                            applied: k.applied,
                            rejected: k.rejected,
                            downweighted: k.downweighted,
                            deferred: k.deferred,
                            mean_nis: k.mean_nis(),
                            windows: k.windows,
                            windows_high: k.windows_high,
                            windows_low: k.windows_low,
                            window_band: [k.band().0, k.band().1],
                            window_ratio_max: k.window_ratio_max,
                            window_ratio_min: k.window_ratio_min,
                            verdict,
                            verdict_ratio: ratio,
                            verdict_share: share,
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        let outages = self.statistics.as_ref().map(|st| OutageReport {
            fixes: st.outages.fixes,
            drift_to_sigma: st.outages.drift_to_sigma(),
            max_nis: st.outages.nis_max,
            chi_square_tail: st.outages.tail(),
            noise_too_small: st.outages.too_large(),
        });
        IntegrationReport {
            schema_version: 1,
            rows: self.rows,
            start: StartJson {
                time_s: s(self.start.time_ns),
                position_from_fix_line: self.start.position_from_fix_line,
                levelled_rest_s: self.start.levelled.map(|l| l.0),
                levelled_roll_deg: self.start.levelled.map(|l| l.1 / DEG),
                levelled_pitch_deg: self.start.levelled.map(|l| l.2 / DEG),
                velocity: match self.start.velocity_at_rest {
                    Some(true) => "zero_at_rest",
                    Some(false) => "gnss",
                    None => "given",
                },
                heading_unknown: self.start.heading_unknown,
            },
            kinds,
            resets: self
                .resets
                .iter()
                .map(|r| {
                    let (reason, epochs, span) = match r.reason {
                        ResetReason::SustainedRejection {
                            rejected_epochs,
                            rejected_s,
                        } => (
                            "sustained_rejection",
                            Some(rejected_epochs),
                            Some(rejected_s),
                        ),
                        ResetReason::AfterGap => ("after_gap", None, None),
                        ResetReason::AfterOutage { rejected_epochs } => {
                            ("after_outage", Some(rejected_epochs), None)
                        }
                        ResetReason::HeadingAlignment => ("heading_alignment", None, None),
                    };
                    ResetJson {
                        time_s: s(r.time_ns),
                        reason,
                        rejected_epochs: epochs,
                        rejected_s: span,
                        position_change_m: r.position_change_m,
                        velocity_change_mps: r.velocity_change_mps,
                        heading_change_deg: r.heading_change_rad / DEG,
                        heading_sigma_deg: r.heading_sigma_rad / DEG,
                    }
                })
                .collect(),
            restarts_s: self.restarts.iter().map(|&t| s(t)).collect(),
            rest_intervals_s: self
                .rest_intervals
                .iter()
                .map(|&(a, b)| [s(a), s(b)])
                .collect(),
            outages,
            mounting: self.mounting.map(|m| match m {
                MountingSource::Given(v) => MountingJson {
                    source: "given",
                    roll_deg: v.roll_rad / DEG,
                    pitch_deg: v.pitch_rad / DEG,
                    yaw_deg: v.yaw_rad / DEG,
                    from_s: None,
                    used_s: None,
                },
                MountingSource::Estimated(e, t) => MountingJson {
                    source: "estimated",
                    roll_deg: 0.0,
                    pitch_deg: e.mounting.pitch_rad / DEG,
                    yaw_deg: e.mounting.yaw_rad / DEG,
                    from_s: Some(s(t)),
                    used_s: Some(e.used_s),
                },
            }),
            fixes_outside: [self.fixes_outside.0, self.fixes_outside.1],
            fixes_in_gaps: self.fixes_in_gaps,
            bridged_gaps: self.bridged_gaps,
            replaced_samples: self.replaced_samples,
            end: EndJson {
                last_fix_s: s(self.end.last_fix_ns),
                last_rejected: self.end.last_rejected,
                rejected_run_epochs: self.end.rejected_run.0,
                rejected_run_s: self.end.rejected_run.1,
                innovation_m: self.end.innovation_m,
                innovation_sigma_m: self.end.innovation_sigma_m,
                unconfirmed: self.end.unconfirmed(),
            },
            noise_scale_max: [self.noise_scales[0].1, self.noise_scales[1].1],
            gnss_time_offset_s: self.gnss_time_offset_s.0,
            gnss_time_offset_sigma_s: self.gnss_time_offset_s.1,
            messages: self.messages(),
            warnings: self.warnings(),
        }
    }
}

/// The JSON report of an integration (`integrate --report REPORT.json`): field names are a
/// contract (docs/filter.md §8.14). NaN values are written as `null`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IntegrationReport {
    /// 1.
    pub schema_version: u32,
    /// Trajectory rows written.
    pub rows: usize,
    /// How the start was found.
    pub start: StartJson,
    /// Per measurement kind: counts, NIS and the moving-window verdict.
    pub kinds: Vec<KindReport>,
    /// Every reset.
    pub resets: Vec<ResetJson>,
    /// Restarts after IMU gaps too long to bridge \[s\].
    pub restarts_s: Vec<f64>,
    /// Rest detected from the IMU, `[start, end]` \[s\].
    pub rest_intervals_s: Vec<[f64; 2]>,
    /// The fixes that ended outages.
    pub outages: Option<OutageReport>,
    /// The mounting of the non-holonomic constraint.
    pub mounting: Option<MountingJson>,
    /// GNSS fixes ignored before the IMU's first row and after its last.
    pub fixes_outside: [usize; 2],
    /// GNSS fixes ignored inside IMU gaps.
    pub fixes_in_gaps: usize,
    /// Samples after a bridged gap.
    pub bridged_gaps: usize,
    /// Samples replaced with held rates.
    pub replaced_samples: usize,
    /// The end against the last fix.
    pub end: EndJson,
    /// The largest adaptive scale of the GNSS position and velocity variances.
    pub noise_scale_max: [f64; 2],
    /// The GNSS time offset in use at the end \[s\].
    pub gnss_time_offset_s: f64,
    /// Its sigma \[s\] (0 when given, not estimated).
    pub gnss_time_offset_sigma_s: f64,
    /// The stderr messages.
    pub messages: Vec<String>,
    /// The stderr warnings.
    pub warnings: Vec<String>,
}

/// See [`IntegrationReport::start`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartJson {
    /// \[s\].
    pub time_s: f64,
    /// The GNSS line the position came from.
    pub position_from_fix_line: Option<usize>,
    /// Levelled over this much rest \[s\].
    pub levelled_rest_s: Option<f64>,
    /// The levelled roll \[°\].
    pub levelled_roll_deg: Option<f64>,
    /// The levelled pitch \[°\].
    pub levelled_pitch_deg: Option<f64>,
    /// `given`, `zero_at_rest` or `gnss`.
    pub velocity: &'static str,
    /// The heading was unknown at the start.
    pub heading_unknown: bool,
}

/// See [`IntegrationReport::kinds`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KindReport {
    /// `gnss_position`, `gnss_velocity`, `zero_velocity`, `zero_angular_rate`, `non_holonomic`.
    pub kind: &'static str,
    /// Components `m`.
    pub dimension: usize,
    /// Applied.
    pub applied: u64,
    /// Rejected by the gate.
    pub rejected: u64,
    /// Applied with a component down-weighted.
    pub downweighted: u64,
    /// Deferred while the heading was unknown.
    pub deferred: u64,
    /// Mean NIS of the applied ones (expected: `dimension`).
    pub mean_nis: f64,
    /// Epochs whose moving window was judged.
    pub windows: u64,
    /// Of those, above the band.
    pub windows_high: u64,
    /// Of those, below the band.
    pub windows_low: u64,
    /// The 99% band of the window's mean NIS.
    pub window_band: [f64; 2],
    /// The largest window mean NIS over `m`.
    pub window_ratio_max: f64,
    /// The smallest window mean NIS over `m`.
    pub window_ratio_min: f64,
    /// `consistent`, `noise_too_small`, `noise_too_large`, `too_few_epochs`.
    pub verdict: &'static str,
    /// The ratio behind a `noise_too_*` verdict.
    pub verdict_ratio: f64,
    /// The share of windows behind it.
    pub verdict_share: f64,
}

/// See [`IntegrationReport::resets`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResetJson {
    /// \[s\].
    pub time_s: f64,
    /// `sustained_rejection`, `after_gap`, `after_outage`, `heading_alignment`.
    pub reason: &'static str,
    /// Fixes rejected in a row before a sustained-rejection reset.
    pub rejected_epochs: Option<u32>,
    /// Over this long \[s\].
    pub rejected_s: Option<f64>,
    /// \[m\].
    pub position_change_m: f64,
    /// \[m/s\].
    pub velocity_change_mps: f64,
    /// \[°\].
    pub heading_change_deg: f64,
    /// \[°\].
    pub heading_sigma_deg: f64,
}

/// See [`IntegrationReport::outages`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutageReport {
    /// Fixes that ended an outage of at least 5 s.
    pub fixes: u64,
    /// `√(mean NIS / 3)` of those fixes (1 for a consistent filter).
    pub drift_to_sigma: f64,
    /// The largest of their NIS.
    pub max_nis: f64,
    /// `P(χ²_{3n} > Σ NIS)` over those fixes.
    pub chi_square_tail: f64,
    /// The tail is below 1%: the IMU noise settings are too small for the data.
    pub noise_too_small: bool,
}

/// See [`IntegrationReport::mounting`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MountingJson {
    /// `given` or `estimated`.
    pub source: &'static str,
    /// \[°\].
    pub roll_deg: f64,
    /// \[°\].
    pub pitch_deg: f64,
    /// \[°\].
    pub yaw_deg: f64,
    /// When the estimate was first available \[s\].
    pub from_s: Option<f64>,
    /// Straight driving it used \[s\].
    pub used_s: Option<f64>,
}

/// See [`IntegrationReport::end`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EndJson {
    /// \[s\].
    pub last_fix_s: f64,
    /// The last fix was rejected.
    pub last_rejected: bool,
    /// Fixes rejected in a row at the end.
    pub rejected_run_epochs: u32,
    /// Over this long \[s\].
    pub rejected_run_s: f64,
    /// The last fix's horizontal innovation \[m\].
    pub innovation_m: f64,
    /// Its sigma \[m\].
    pub innovation_sigma_m: f64,
    /// The end is not confirmed by the GNSS (see [`super::EndCheck::unconfirmed`]).
    pub unconfirmed: bool,
}

impl IntegrationReport {
    /// The report as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| e.to_string())
    }
}
