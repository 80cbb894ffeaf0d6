//! The time-step policy of the IMU logs, one for the in-memory reader

use crate::error::{Error, Result};
use crate::numbers::format_ns_as_seconds;
use crate::text::parse_error;

/// A time step more than this fraction away from the nominal interval is not jitter.
pub const INTERVAL_TOLERANCE: f64 = 0.25;

/// What the reader does with gaps and irregular time steps.
///
/// The time-step policy of the IMU logs, one for the in-memory reader
/// ([`crate::read_increments_csv`]) and the streamed one ([`crate::IncrementCsvStream`]).
///
/// The IMU samples at a fixed rate: the nominal interval is the median of the time steps (of
/// the current stretch: a lasting change of the rate starts a new stretch, see
/// [`IrregularityKind::RateChange`]). Each row's interval is that nominal interval; a time step
/// that departs from it is either a **gap** (about twice the nominal or more: rows are missing
/// before this one) or **irregular** (any other departure of more than 25%). By default
/// ([`CsvGaps::Refuse`]) both are errors naming the line; with [`CsvGaps::Accept`] they are
/// reported, one [`Irregularity`] per row. Time stamps that do not increase are always refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CsvGaps {
    /// An error naming the line (the default).
    #[default]
    Refuse,
    /// Accepted, and reported in [`crate::IncrementCsv::irregularities`].
    Accept,
}

/// One row whose time step is not the nominal interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Irregularity {
    /// 1-based line of the row.
    pub line: usize,
    /// The row's time \[ns\].
    pub time_ns: i64,
    /// The time step to the previous row \[ns\].
    pub step_ns: i64,
    /// What it is.
    pub kind: IrregularityKind,
}

/// A gap or an irregular step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IrregularityKind {
    /// About `missing_rows` rows are missing before this row (the row keeps the nominal
    /// interval).
    Gap {
        /// The missing time \[ns\] (step minus the nominal interval).
        missing_ns: i64,
        /// The nearest whole number of missing rows.
        missing_rows: i64,
    },
    /// A step neither nominal nor a gap (the row keeps its own step as interval).
    Irregular,
    /// The IMU's rate changes here and stays changed: this row and the next
    /// [`RATE_CHANGE_STEPS`] − 1 share a new step (within 10%), so each keeps its own step as
    /// interval and later gaps are judged against the new one (never thousands of one-row
    /// "gaps" bridged with held rates).
    RateChange {
        /// The interval before \[ns\].
        from_ns: i64,
        /// The interval from this row on \[ns\].
        to_ns: i64,
    },
}

/// A rate change is this many consecutive steps within 10% of their median and more than the
/// jitter tolerance away from the current interval.
pub const RATE_CHANGE_STEPS: usize = 20;

/// The time stamps of a log, checked as they come: each must be later than the one before, and
/// the step to it must fit `i64` nanoseconds.
#[derive(Debug, Default)]
pub(crate) struct TimeSteps {
    steps: Vec<i64>,
    first_ns: Option<i64>,
    last_ns: i64,
}

impl TimeSteps {
    /// Adds the time stamp of the next row; `line` gives its line (called only for an error:
    /// the in-memory reader recomputes it).
    pub(crate) fn push(
        &mut self,
        time_ns: i64,
        line: impl FnOnce() -> usize,
        source_name: &str,
    ) -> Result<()> {
        if self.first_ns.is_some() {
            if time_ns <= self.last_ns {
                return Err(Error::NonIncreasingTime {
                    source_name: source_name.to_string(),
                    line: line(),
                    previous_ns: self.last_ns,
                    time_ns,
                });
            }
            let step = time_ns.checked_sub(self.last_ns).ok_or_else(|| {
                parse_error(source_name, line(), "time step overflows i64 nanoseconds")
            })?;
            self.steps.push(step);
        } else {
            self.first_ns = Some(time_ns);
        }
        self.last_ns = time_ns;
        Ok(())
    }

    /// The rows' nominal intervals and rate changes; at least two rows are needed.
    pub(crate) fn plan(self) -> Result<StepPlan> {
        let rows = self.steps.len() + usize::from(self.first_ns.is_some());
        if rows < 2 {
            return Err(Error::TooShort {
                what: "increments CSV rows",
                needed: 2,
                found: rows,
            });
        }
        let nominal_ns = {
            let mut sorted = self.steps.clone();
            let mid = sorted.len() / 2;
            *sorted.select_nth_unstable(mid).1
        };
        let segments = rate_segments(&self.steps, nominal_ns);
        Ok(StepPlan {
            steps: self.steps,
            nominal_ns,
            segments,
            first_ns: self.first_ns.unwrap_or(0),
            last_ns: self.last_ns,
        })
    }
}

/// What the policy makes of a log's time steps (from [`TimeSteps::plan`]).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct StepPlan {
    /// Step `k` is from row `k` to row `k + 1` \[ns\].
    pub(crate) steps: Vec<i64>,
    /// The median step \[ns\].
    pub(crate) nominal_ns: i64,
    /// The rate segments.
    pub(crate) segments: RateSegments,
    /// The first and last rows' times \[ns\].
    pub(crate) first_ns: i64,
    /// See [`Self::first_ns`].
    pub(crate) last_ns: i64,
}

impl StepPlan {
    /// The number of rows.
    pub(crate) fn rows(&self) -> usize {
        self.steps.len() + 1
    }

    /// True when some step is a gap, irregular or a rate change.
    pub(crate) fn any_irregular(&self) -> bool {
        let mut cursor = SegmentCursor::default();
        self.steps
            .iter()
            .enumerate()
            .any(|(k, &step)| cursor.classify(&self.segments, k, step).0.is_some())
    }
}

/// The nominal interval of each stretch of a log between rate changes: `(first step index,
/// interval)`, never empty once planned.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct RateSegments(Vec<(usize, i64)>);

impl RateSegments {
    /// The interval given to the first row (which has no step of its own) \[ns\].
    pub(crate) fn first_interval_ns(&self) -> i64 {
        self.0.first().map_or(0, |s| s.1)
    }
}

/// A walk over a log's steps in order, from the first: the stretch the next step is in.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct SegmentCursor {
    segment: usize,
}

impl SegmentCursor {
    /// The kind of step `k` (`None`: nominal), the row's interval and the nominal interval of
    /// its stretch \[ns\]; `k` must not decrease between calls.
    pub(crate) fn classify(
        &mut self,
        segments: &RateSegments,
        k: usize,
        step: i64,
    ) -> (Option<IrregularityKind>, i64, i64) {
        let segments = &segments.0;
        while self.segment + 1 < segments.len() && segments[self.segment + 1].0 <= k {
            self.segment += 1;
        }
        let (kind, interval) = classify_in(step, k, segments, self.segment);
        (kind, interval, segments[self.segment].1)
    }
}

/// Refuses (with [`CsvGaps::Refuse`]) or records the irregular step `kind` of the row on `line`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn admit(
    gaps: CsvGaps,
    kind: IrregularityKind,
    step_ns: i64,
    nominal_ns: i64,
    time_ns: i64,
    line: usize,
    source_name: &str,
    irregularities: &mut Vec<Irregularity>,
) -> Result<()> {
    if gaps == CsvGaps::Refuse {
        return Err(parse_error(
            source_name,
            line,
            describe(step_ns, nominal_ns, &kind),
        ));
    }
    irregularities.push(Irregularity {
        line,
        time_ns,
        step_ns,
        kind,
    });
    Ok(())
}

/// The nominal interval of each stretch of a log between rate changes: `(first step index,
/// interval)`, the first from the median of the first steps (see
/// [`IrregularityKind::RateChange`]).
fn rate_segments(steps: &[i64], median: i64) -> RateSegments {
    let median_of = |w: &[i64]| {
        let mut v = w.to_vec();
        let mid = v.len() / 2;
        *v.select_nth_unstable(mid).1
    };
    let head = &steps[..steps.len().min(2 * RATE_CHANGE_STEPS)];
    let first = if head.is_empty() {
        median
    } else {
        median_of(head)
    };
    // A file that starts irregularly keeps the global median.
    let first = if head
        .iter()
        .filter(|&&s| classify(s, first).is_none())
        .count()
        * 2
        > head.len()
    {
        first
    } else {
        median
    };
    let mut segments = Vec::from([(0, first)]);
    let mut current = first;
    let mut k = 0;
    while k + RATE_CHANGE_STEPS <= steps.len() {
        if classify(steps[k], current).is_some() {
            let window = &steps[k..k + RATE_CHANGE_STEPS];
            let m = median_of(window);
            let tight = window
                .iter()
                .all(|&s| ((s - m) as f64).abs() <= 0.1 * m as f64);
            if tight && classify(m, current).is_some() {
                current = m;
                segments.push((k, m));
            }
        }
        k += 1;
    }
    RateSegments(segments)
}

/// The kind of step `k` (`None`: nominal) and the row's interval, given the rate segments and
/// the index `segment` of the one containing `k`.
fn classify_in(
    step: i64,
    k: usize,
    segments: &[(usize, i64)],
    segment: usize,
) -> (Option<IrregularityKind>, i64) {
    let (start, nominal) = segments[segment];
    if segment > 0 && k == start {
        let from_ns = segments[segment - 1].1;
        return (
            Some(IrregularityKind::RateChange {
                from_ns,
                to_ns: nominal,
            }),
            step,
        );
    }
    match classify(step, nominal) {
        None => (None, step),
        Some(kind @ IrregularityKind::Gap { .. }) => (Some(kind), nominal),
        Some(kind) => (Some(kind), step),
    }
}

/// `None` for a nominal step (within the tolerance), else what it is.
fn classify(step: i64, nominal: i64) -> Option<IrregularityKind> {
    let ratio = step as f64 / nominal as f64;
    if (ratio - 1.0).abs() <= INTERVAL_TOLERANCE {
        return None;
    }
    let rows = ratio.round() as i64;
    if ratio >= 2.0 - INTERVAL_TOLERANCE && (ratio - rows as f64).abs() <= INTERVAL_TOLERANCE {
        Some(IrregularityKind::Gap {
            missing_ns: step - nominal,
            missing_rows: rows - 1,
        })
    } else {
        Some(IrregularityKind::Irregular)
    }
}

fn describe(step: i64, nominal: i64, kind: &IrregularityKind) -> String {
    let (s, n) = (format_ns_as_seconds(step), format_ns_as_seconds(nominal));
    match kind {
        IrregularityKind::Gap { missing_rows, .. } => format!(
            "time step {s} s is {:.2} times the nominal {n} s: about {missing_rows} row(s) missing before this line (a gap: refused; `--accept-gaps` reads it and bridges it)",
            step as f64 / nominal as f64
        ),
        IrregularityKind::Irregular => format!(
            "time step {s} s departs from the nominal {n} s by more than {}% (an irregular interval: refused; `--accept-gaps` reads it)",
            INTERVAL_TOLERANCE * 100.0
        ),
        IrregularityKind::RateChange { from_ns, to_ns } => format!(
            "the time step changes from {} s to {} s at this line and stays (a new IMU rate: refused; `--accept-gaps` reads it as one)",
            format_ns_as_seconds(*from_ns),
            format_ns_as_seconds(*to_ns)
        ),
    }
}
