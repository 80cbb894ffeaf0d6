//! GNSS fixes that arrive before the filter has reached their time (docs/filter.md §8.18).
//!
//! A receiver's solution can be ready before the IMU samples up to its time of validity have
//! been pushed (a fix at an odd sample of the two-sample algorithm, or a fast receiver). Such a
//! fix is validated and held, in time order, in a fixed queue of [`HELD_FIXES`]; the filter applies
//! it in the `push` that reaches its time, and keeps the report for
//! [`super::GnssIns::take_held_report`] (the last [`HELD_REPORTS`]; older ones are counted in the
//! statistics and dropped).

use super::measurement::{GnssEpoch, MeasurementReport};

/// The most fixes held at once.
pub const HELD_FIXES: usize = 16;
/// The most reports of held fixes kept until taken.
pub const HELD_REPORTS: usize = 16;

/// The held fixes, earliest first.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct HeldFixes {
    fixes: [Option<GnssEpoch>; HELD_FIXES],
    len: usize,
    /// Reports not yet taken are not part of a snapshot.
    #[cfg_attr(feature = "serde", serde(skip))]
    reports: [Option<MeasurementReport>; HELD_REPORTS],
    /// Index of the oldest report and the number kept.
    #[cfg_attr(feature = "serde", serde(skip))]
    report_head: usize,
    #[cfg_attr(feature = "serde", serde(skip))]
    report_len: usize,
}

impl Default for HeldFixes {
    fn default() -> Self {
        Self {
            fixes: [None; HELD_FIXES],
            len: 0,
            reports: [None; HELD_REPORTS],
            report_head: 0,
            report_len: 0,
        }
    }
}

impl HeldFixes {
    /// Holds `fix` in time order; false when the queue is full.
    pub fn hold(&mut self, fix: GnssEpoch) -> bool {
        if self.len == HELD_FIXES {
            return false;
        }
        let mut i = self.len;
        while i > 0 && self.fixes[i - 1].is_some_and(|f| f.time_ns > fix.time_ns) {
            self.fixes[i] = self.fixes[i - 1];
            i -= 1;
        }
        self.fixes[i] = Some(fix);
        self.len += 1;
        true
    }

    /// True when the count matches the fixes, in time order (a deserialized queue may not).
    pub fn is_consistent(&self) -> bool {
        self.len <= HELD_FIXES
            && self.fixes[..self.len].iter().all(Option::is_some)
            && self.fixes[self.len..].iter().all(Option::is_none)
            && self.fixes[..self.len]
                .windows(2)
                .all(|w| w[0].map(|f| f.time_ns) <= w[1].map(|f| f.time_ns))
    }

    /// Number of fixes held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// The earliest fix held when its time is at or before `now_ns`, removed.
    pub fn pop_due(&mut self, now_ns: i64) -> Option<GnssEpoch> {
        let first = self.fixes[0]?;
        if first.time_ns > now_ns {
            return None;
        }
        self.fixes.copy_within(1..self.len, 0);
        self.len -= 1;
        self.fixes[self.len] = None;
        Some(first)
    }

    /// Keeps a report; the oldest is dropped when full (returns true then).
    pub fn keep_report(&mut self, report: MeasurementReport) -> bool {
        let full = self.report_len == HELD_REPORTS;
        if full {
            self.report_head = (self.report_head + 1) % HELD_REPORTS;
            self.report_len -= 1;
        }
        let i = (self.report_head + self.report_len) % HELD_REPORTS;
        self.reports[i] = Some(report);
        self.report_len += 1;
        full
    }

    /// The oldest report kept, removed.
    pub fn take_report(&mut self) -> Option<MeasurementReport> {
        if self.report_len == 0 {
            return None;
        }
        let r = self.reports[self.report_head].take();
        self.report_head = (self.report_head + 1) % HELD_REPORTS;
        self.report_len -= 1;
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fix(t: i64) -> GnssEpoch {
        GnssEpoch {
            time_ns: t,
            lat_rad: 0.5,
            lon_rad: 0.1,
            height_m: 0.0,
            sigma_enu_m: [1.0; 3],
            cross_covariance_m2: [0.0; 3],
            velocity: None,
        }
    }

    #[test]
    fn fixes_come_out_in_time_order_when_due_and_the_queue_has_a_bound() {
        let mut h = HeldFixes::default();
        for t in [30, 10, 20] {
            assert!(h.hold(fix(t)));
        }
        assert_eq!(h.pop_due(5), None);
        assert_eq!(h.pop_due(25).map(|f| f.time_ns), Some(10));
        assert_eq!(h.pop_due(25).map(|f| f.time_ns), Some(20));
        assert_eq!(h.pop_due(25), None);
        assert_eq!(h.len(), 1);
        for t in 0..(HELD_FIXES as i64 - 1) {
            assert!(h.hold(fix(100 + t)));
        }
        assert!(!h.hold(fix(1000)), "a full queue refuses");
        assert_eq!(h.len(), HELD_FIXES);
    }

    #[test]
    fn reports_come_out_oldest_first_and_the_oldest_is_dropped_when_full() {
        let mut h = HeldFixes::default();
        let report = |t: i64| MeasurementReport {
            kind: crate::filter::MeasurementKind::GnssPosition,
            time_ns: t,
            applied_at_ns: t,
            dimension: 3,
            innovation: [0.0; 6],
            innovation_sigma: [0.0; 6],
            nis: 1.0,
            nis_parts: [1.0, f64::NAN],
            noise_scale: [1.0; 2],
            gate: 30.0,
            accepted: true,
            weights: [1.0; 6],
            deferred: false,
            held: false,
            reset: None,
        };
        assert_eq!(h.take_report(), None);
        for t in 0..HELD_REPORTS as i64 {
            assert!(!h.keep_report(report(t)));
        }
        assert!(h.keep_report(report(99)), "the oldest is dropped");
        assert_eq!(h.take_report().map(|r| r.time_ns), Some(1));
        let mut last = 0;
        while let Some(r) = h.take_report() {
            last = r.time_ns;
        }
        assert_eq!(last, 99);
    }
}
