//! What the filter did, per measurement kind, and whether its noise settings fit the data

use super::chi_square::chi_square_quantile;
use super::measurement::MeasurementKind;

/// Length of the moving NIS window (epochs).
pub const NIS_WINDOW: usize = 50;

/// A GNSS fix that comes at least this long after the previous applied one ends an outage \[s\].
pub const OUTAGE_S: f64 = 5.0;

/// The statistic groups: GNSS position, GNSS velocity, zero velocity, zero angular rate, the
/// non-holonomic constraint.
pub const KINDS: usize = 6;

/// One statistic group (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum StatisticKind {
    /// The position part of a GNSS fix (3 components).
    GnssPosition,
    /// The velocity part of a GNSS fix (3 components).
    GnssVelocity,
    /// Zero-velocity updates (3).
    ZeroVelocity,
    /// Zero-angular-rate updates (3).
    ZeroAngularRate,
    /// The non-holonomic constraint (2).
    NonHolonomic,
    /// Measurements defined by the user ([`super::Measurement`]); the NIS window is judged
    /// against the dimension of the first one, and user measurements of another dimension are
    /// counted without their NIS.
    User,
}

impl StatisticKind {
    /// Every group, in the order of [`FilterStatistics::kinds`].
    pub const ALL: [StatisticKind; KINDS] = [
        StatisticKind::GnssPosition,
        StatisticKind::GnssVelocity,
        StatisticKind::ZeroVelocity,
        StatisticKind::ZeroAngularRate,
        StatisticKind::NonHolonomic,
        StatisticKind::User,
    ];

    /// The measurement dimension `m`.
    pub const fn dimension(self) -> usize {
        match self {
            StatisticKind::NonHolonomic => 2,
            _ => 3,
        }
    }

    /// A short name for reports (`gnss_position`, …).
    pub const fn name(self) -> &'static str {
        match self {
            StatisticKind::GnssPosition => "gnss_position",
            StatisticKind::GnssVelocity => "gnss_velocity",
            StatisticKind::ZeroVelocity => "zero_velocity",
            StatisticKind::ZeroAngularRate => "zero_angular_rate",
            StatisticKind::NonHolonomic => "non_holonomic",
            StatisticKind::User => "user",
        }
    }

    /// The index in [`FilterStatistics::kinds`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The group of a measurement kind's first (or only) part.
    pub const fn of(kind: MeasurementKind) -> Self {
        match kind {
            MeasurementKind::GnssPosition | MeasurementKind::GnssPositionVelocity => {
                StatisticKind::GnssPosition
            }
            MeasurementKind::ZeroVelocity => StatisticKind::ZeroVelocity,
            MeasurementKind::ZeroAngularRate => StatisticKind::ZeroAngularRate,
            MeasurementKind::NonHolonomic => StatisticKind::NonHolonomic,
            MeasurementKind::User { .. } => StatisticKind::User,
        }
    }
}

/// The counts and NIS of one statistic group.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KindStatistics {
    /// Measurements applied.
    pub applied: u64,
    /// Rejected by the gate (or with an innovation covariance that is not positive definite).
    pub rejected: u64,
    /// Applied with at least one component down-weighted by the robust weighting.
    pub downweighted: u64,
    /// Not applied because the heading was not yet known (GNSS while aligning in motion).
    pub deferred: u64,
    /// Sum of the NIS of the applied measurements (against the nominal noise).
    pub nis_sum: f64,
    /// Epochs whose moving window was judged against the band.
    pub windows: u64,
    /// Of those, windows above the band (noise settings too small for the data).
    pub windows_high: u64,
    /// Of those, windows below the band (noise settings too large).
    pub windows_low: u64,
    /// The largest and smallest window mean NIS divided by `m` (NaN before the first window).
    #[cfg_attr(feature = "serde", serde(with = "super::serde_support::float"))]
    pub window_ratio_max: f64,
    /// See [`Self::window_ratio_max`].
    #[cfg_attr(feature = "serde", serde(with = "super::serde_support::float"))]
    pub window_ratio_min: f64,
    #[cfg_attr(feature = "serde", serde(with = "super::serde_support::float_array"))]
    ring: [f64; NIS_WINDOW],
    filled: usize,
    head: usize,
    band: (f64, f64),
    dimension: usize,
    /// Applied measurements with a finite NIS (those in `nis_sum`).
    nis_count: u64,
}

impl KindStatistics {
    pub(crate) fn new(dimension: usize) -> Self {
        let dof = (NIS_WINDOW * dimension) as f64;
        let w = NIS_WINDOW as f64;
        Self {
            applied: 0,
            rejected: 0,
            downweighted: 0,
            deferred: 0,
            nis_sum: 0.0,
            windows: 0,
            windows_high: 0,
            windows_low: 0,
            window_ratio_max: f64::NAN,
            window_ratio_min: f64::NAN,
            ring: [0.0; NIS_WINDOW],
            filled: 0,
            head: 0,
            band: (
                chi_square_quantile(dof, 0.005) / w,
                chi_square_quantile(dof, 0.995) / w,
            ),
            dimension,
            nis_count: 0,
        }
    }

    /// The mean NIS of the applied measurements (NaN when none).
    pub fn mean_nis(&self) -> f64 {
        if self.nis_count == 0 {
            f64::NAN
        } else {
            self.nis_sum / self.nis_count as f64
        }
    }

    /// True when the window's indices are within it (a deserialized one may not be).
    pub(crate) fn is_consistent(&self) -> bool {
        self.head < NIS_WINDOW && self.filled <= NIS_WINDOW && (1..=6).contains(&self.dimension)
    }

    /// The measurement dimension the window is judged with.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// The 99% band of the window's mean NIS for a consistent filter.
    pub fn band(&self) -> (f64, f64) {
        self.band
    }

    /// Records an applied measurement's NIS (against the nominal noise) and judges the window.
    pub(crate) fn record_applied(&mut self, nis: f64) {
        self.applied += 1;
        if !nis.is_finite() {
            return;
        }
        self.nis_sum += nis;
        self.nis_count += 1;
        self.ring[self.head] = nis;
        self.head = (self.head + 1) % NIS_WINDOW;
        self.filled = (self.filled + 1).min(NIS_WINDOW);
        if self.filled == NIS_WINDOW {
            let mean = self.ring.iter().sum::<f64>() / NIS_WINDOW as f64;
            self.windows += 1;
            self.windows_high += (mean > self.band.1) as u64;
            self.windows_low += (mean < self.band.0) as u64;
            let ratio = mean / self.dimension as f64;
            self.window_ratio_max = if self.window_ratio_max.is_nan() {
                ratio
            } else {
                self.window_ratio_max.max(ratio)
            };
            self.window_ratio_min = if self.window_ratio_min.is_nan() {
                ratio
            } else {
                self.window_ratio_min.min(ratio)
            };
        }
    }

    /// What the windows say about the noise settings of this kind (see [`Consistency`]).
    pub fn consistency(&self) -> Consistency {
        if self.windows < NIS_WINDOW as u64 / 2 {
            return Consistency::TooFewEpochs;
        }
        let share = |n: u64| n as f64 / self.windows as f64;
        if share(self.windows_high) > 0.25 {
            Consistency::NoiseTooSmall {
                ratio: self.window_ratio_max,
                share: share(self.windows_high),
            }
        } else if share(self.windows_low) > 0.25 {
            Consistency::NoiseTooLarge {
                ratio: self.window_ratio_min,
                share: share(self.windows_low),
            }
        } else {
            Consistency::Consistent
        }
    }
}

/// The verdict of a moving-window NIS test over a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Consistency {
    /// Fewer than half a window of windows: no verdict.
    TooFewEpochs,
    /// At most a quarter of the windows outside the band.
    Consistent,
    /// More than a quarter of the windows above the band: the noise settings (measurement
    /// sigmas, or the process noise they are added to) are too small for the data.
    NoiseTooSmall {
        /// The largest window mean NIS over `m`.
        ratio: f64,
        /// The share of windows above the band.
        share: f64,
    },
    /// More than a quarter of the windows below the band: the settings are too large.
    NoiseTooLarge {
        /// The smallest window mean NIS over `m`.
        ratio: f64,
        /// The share of windows below the band.
        share: f64,
    },
}

/// The NIS of the GNSS fixes that end outages (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OutageStatistics {
    /// Fixes that ended an outage (applied or rejected).
    pub fixes: u64,
    /// Sum of their position NIS (against the nominal noise).
    pub nis_sum: f64,
    /// The largest of their position NIS.
    pub nis_max: f64,
}

impl OutageStatistics {
    /// `P(χ²_{3n} > Σ NIS)` for the `n` fixes: the probability that a consistent filter drifts
    /// this much (1 without outages).
    pub fn tail(&self) -> f64 {
        if self.fixes == 0 || !self.nis_sum.is_finite() {
            return 1.0;
        }
        super::chi_square::chi_square_tail(3.0 * self.fixes as f64, self.nis_sum)
    }

    /// True when the drift is beyond the filter's sigma with a tail below 1%: the process noise
    /// is too small for the data.
    pub fn too_large(&self) -> bool {
        self.tail() < 0.01
    }

    /// `√(mean NIS / 3)`: the drift over the outages in units of the filter's own sigma (1 for
    /// a consistent filter; NaN without outages).
    pub fn drift_to_sigma(&self) -> f64 {
        if self.fixes == 0 {
            f64::NAN
        } else {
            sins_model::math::sqrt(self.nis_sum / self.fixes as f64 / 3.0)
        }
    }
}

/// Counts of what the filter did.
///
/// What the filter did, per measurement kind, and whether its noise settings fit the data
/// (docs/filter.md §8.14).
///
/// Every measurement kind keeps its own counts (applied, rejected by the gate, down-weighted by
/// the robust weighting, deferred while the heading is unknown) and its own normalised
/// innovation squared: the mean over the run and a **moving window** of the last
/// [`NIS_WINDOW`] values. For a consistent filter the window's mean NIS lies inside the band
/// `[χ²_{Wm}(0.005)/W, χ²_{Wm}(0.995)/W]` with 99% probability (Bar-Shalom et al. 2001, §5.4),
/// `m` the measurement's dimension; the share of epochs whose window lies above (below) the
/// band says the noise settings are too small (too large) for the data. The GNSS fixes that end
/// an outage (the first after at least [`OUTAGE_S`] without an applied fix) are kept apart: their
/// NIS measures the drift over the outage against the filter's own sigma, i.e. the process
/// noise, while the others mostly measure the receiver's sigmas.
///
/// Nothing here allocates: the windows are fixed rings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FilterStatistics {
    /// IMU samples pushed.
    pub imu_samples: u64,
    /// Covariance propagations.
    pub covariance_epochs: u64,
    /// Measurements applied (every kind).
    pub applied: u64,
    /// Measurements rejected by the gate (every kind).
    pub rejected: u64,
    /// Restarts after gaps too long to bridge (the navigation error was reinitialised).
    pub restarts: u64,
    /// Resets of the navigation state to GNSS after a sustained rejection, a gap or the in-motion
    /// heading alignment ([`super::ResetReport`]).
    pub resets: u64,
    /// Bridged IMU gaps whose unseen motion was added to the covariance.
    pub bridged_gaps: u64,
    /// Fixes held for a later time ([`super::GnssIns::push_gnss`]) that could not be applied
    /// when the filter reached them (older than the history after a restart, or the covariance
    /// failed).
    pub held_dropped: u64,
    /// Reports of applied held fixes dropped before they were taken
    /// ([`super::GnssIns::take_held_report`] keeps the last [`super::held::HELD_REPORTS`]).
    pub held_reports_dropped: u64,
    /// Per statistic group, in [`StatisticKind::ALL`] order.
    pub kinds: [KindStatistics; KINDS],
    /// The fixes that ended outages.
    pub outages: OutageStatistics,
}

impl Default for FilterStatistics {
    fn default() -> Self {
        Self {
            imu_samples: 0,
            covariance_epochs: 0,
            applied: 0,
            rejected: 0,
            restarts: 0,
            resets: 0,
            bridged_gaps: 0,
            held_dropped: 0,
            held_reports_dropped: 0,
            kinds: StatisticKind::ALL.map(|k| KindStatistics::new(k.dimension())),
            outages: OutageStatistics::default(),
        }
    }
}

impl FilterStatistics {
    /// The statistics of one group.
    pub fn kind(&self, kind: StatisticKind) -> &KindStatistics {
        &self.kinds[kind.index()]
    }

    pub(crate) fn kind_mut(&mut self, kind: StatisticKind) -> &mut KindStatistics {
        &mut self.kinds[kind.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_judges_consistent_and_inflated_nis() {
        let mut k = KindStatistics::new(3);
        // A constant NIS equal to the dimension is the consistent mean.
        for _ in 0..200 {
            k.record_applied(3.0);
        }
        assert_eq!(k.consistency(), Consistency::Consistent);
        assert!((k.mean_nis() - 3.0).abs() < 1e-12);
        let mut high = KindStatistics::new(3);
        for _ in 0..200 {
            high.record_applied(30.0);
        }
        match high.consistency() {
            Consistency::NoiseTooSmall { ratio, share } => {
                assert!((ratio - 10.0).abs() < 1e-12 && share == 1.0)
            }
            other => panic!("{other:?}"),
        }
        let mut low = KindStatistics::new(3);
        for _ in 0..200 {
            low.record_applied(0.3);
        }
        assert!(matches!(
            low.consistency(),
            Consistency::NoiseTooLarge { .. }
        ));
        let few = KindStatistics::new(3);
        assert_eq!(few.consistency(), Consistency::TooFewEpochs);
    }
}
