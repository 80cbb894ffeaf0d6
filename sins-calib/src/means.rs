//! Mean outputs of a run from increment data (docs/calibration.md §2.9.2).
//!
//! The mean is the cumulative sum of the output increments over the window divided by the window
//! length, `Ḡ = (N(t_b) − N(t_a)) / (t_b − t_a)`, with the window length from integer-nanosecond
//! time stamps and the sum compensated (Neumaier) so that no rounding accumulates over 1e5
//! samples. The window is cut to whole revolutions, found from the table rate (the number of
//! samples nearest `2πn/|Ω|`, residual angle ≤ |Ω|Δt/2) or from the table angle of each sample
//! (an encoder). The residual angle is returned, so that the exact mean input of docs/calibration.md §2.9.3 can be
//! used for the window actually taken.
//!
//! A window shorter than one revolution, a gap or disorder in the time stamps, and a non-finite
//! sample are errors, never a silently wrong mean.

use core::f64::consts::TAU;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use sins_model::IncrementSample;
use sins_model::units::ns_to_s;

use crate::error::{Error, Result};

/// The mean outputs of one run over its window, in output units per second.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMeans {
    /// Mean gyro output \[rad/s in SI output units\].
    pub gyro_mean_rad_s: [f64; 3],
    /// Mean accelerometer output \[m/s²\].
    pub accel_mean_mps2: [f64; 3],
    /// Window length \[s\].
    pub duration_s: f64,
    /// Mean sensor temperature over the window, when the samples carry one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature_c: Option<f64>,
}

impl RunMeans {
    /// Means from values already averaged elsewhere.
    pub fn new(
        gyro_mean_rad_s: Vector3<f64>,
        accel_mean_mps2: Vector3<f64>,
        duration_s: f64,
    ) -> Self {
        Self {
            gyro_mean_rad_s: gyro_mean_rad_s.into(),
            accel_mean_mps2: accel_mean_mps2.into(),
            duration_s,
            temperature_c: None,
        }
    }
    /// The mean gyro output as a vector.
    pub fn gyro(&self) -> Vector3<f64> {
        Vector3::from(self.gyro_mean_rad_s)
    }
    /// The mean accelerometer output as a vector.
    pub fn accel(&self) -> Vector3<f64> {
        Vector3::from(self.accel_mean_mps2)
    }
}

/// Which samples of a run make the window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WindowSelection<'a> {
    /// Every sample (static runs, or data already cut).
    All,
    /// Whole revolutions at a known constant table rate \[rad/s\]: the longest whole number of
    /// revolutions the data cover.
    WholeRevolutions {
        /// The table rate Ω \[rad/s\] (sign irrelevant here).
        table_rate_rad_s: f64,
    },
    /// Whole revolutions from the table angle at the end of each sample (an encoder).
    WholeRevolutionsByAngle {
        /// Table angle at the start of the first sample \[rad\].
        start_angle_rad: f64,
        /// Table angle at the end of each sample \[rad\], one per sample, unwrapped.
        angles_rad: &'a [f64],
    },
}

impl WindowSelection<'static> {
    /// The window a run's kind calls for: every sample of a static run, whole revolutions at the
    /// table rate of a rotating one.
    pub fn for_run(run: &crate::Run) -> Self {
        match run.kind {
            crate::RunKind::Static => WindowSelection::All,
            crate::RunKind::Rotating => WindowSelection::WholeRevolutions {
                table_rate_rad_s: run.table_rate_rad_s,
            },
        }
    }
}

/// The means over the selected window and what the window turned out to be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowedMeans {
    /// The means.
    pub means: RunMeans,
    /// Samples used (from the first).
    pub samples_used: usize,
    /// Whole revolutions aimed at (0 for [`WindowSelection::All`]).
    pub revolutions: u32,
    /// The table angle turned over the window \[rad\], when known: `Ω T` for a rate, the encoder
    /// difference for an encoder.
    pub table_angle_rad: Option<f64>,
    /// Gaps inside the window (only with [`means_from_increments_accepting_gaps`]).
    pub gaps: usize,
    /// Time missing from the window in those gaps \[s\].
    pub missing_s: f64,
}

/// Neumaier-compensated sum of vectors.
#[derive(Clone, Copy, Default)]
struct CompensatedSum {
    sum: Vector3<f64>,
    carry: Vector3<f64>,
}

impl CompensatedSum {
    fn add(&mut self, x: &Vector3<f64>) {
        for i in 0..3 {
            let t = self.sum[i] + x[i];
            self.carry[i] += if self.sum[i].abs() >= x[i].abs() {
                (self.sum[i] - t) + x[i]
            } else {
                (x[i] - t) + self.sum[i]
            };
            self.sum[i] = t;
        }
    }
    fn value(&self) -> Vector3<f64> {
        self.sum + self.carry
    }
}

/// Checks a run's samples: non-empty, finite, contiguous time stamps (each sample starts where the
/// previous ended, with a positive interval).
pub fn validate_samples(label: &str, samples: &[IncrementSample]) -> Result<()> {
    if samples.is_empty() {
        return Err(Error::NoSamples {
            label: label.into(),
        });
    }
    for (index, s) in samples.iter().enumerate() {
        if !s.gyro.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFiniteSample {
                label: label.into(),
                index,
                what: "angle increment",
            });
        }
        if !s.accel.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFiniteSample {
                label: label.into(),
                index,
                what: "velocity increment",
            });
        }
        if s.interval_ns <= 0 {
            return Err(Error::TimeGap {
                label: label.into(),
                index,
                time_ns: s.time_ns,
                expected_ns: s.time_ns,
                interval_ns: s.interval_ns,
            });
        }
        if index > 0 {
            let expected_ns = samples[index - 1].time_ns.saturating_add(s.interval_ns);
            if s.time_ns != expected_ns {
                return Err(Error::TimeGap {
                    label: label.into(),
                    index,
                    time_ns: s.time_ns,
                    expected_ns,
                    interval_ns: s.interval_ns,
                });
            }
        }
    }
    Ok(())
}

/// The mean outputs of a run over the selected window (see the module docs). Gaps in the time
/// stamps are errors.
pub fn means_from_increments(
    label: &str,
    samples: &[IncrementSample],
    selection: WindowSelection<'_>,
) -> Result<WindowedMeans> {
    validate_samples(label, samples)?;
    windowed_means(label, samples, selection)
}

/// [`means_from_increments`] for data with gaps the caller chose to accept (dropped samples,
/// each sample keeping its own interval, as the increments CSV reader gives them with
/// `CsvGaps::Accept`): the means are the sums over the samples present divided by the time they
/// cover, the window is still cut by elapsed time (the table turns during a gap), and the gaps
/// inside the window are counted in [`WindowedMeans::gaps`].
pub fn means_from_increments_accepting_gaps(
    label: &str,
    samples: &[IncrementSample],
    selection: WindowSelection<'_>,
) -> Result<WindowedMeans> {
    validate_samples_with_gaps(label, samples)?;
    windowed_means(label, samples, selection)
}

/// Like [`validate_samples`], but a sample may start after the previous one ended (a gap).
pub fn validate_samples_with_gaps(label: &str, samples: &[IncrementSample]) -> Result<()> {
    if samples.is_empty() {
        return Err(Error::NoSamples {
            label: label.into(),
        });
    }
    for (index, s) in samples.iter().enumerate() {
        if !s.gyro.iter().chain(s.accel.iter()).all(|v| v.is_finite()) {
            return Err(Error::NonFiniteSample {
                label: label.into(),
                index,
                what: "increment",
            });
        }
        let start = s.time_ns.checked_sub(s.interval_ns);
        let ends_before = index > 0 && start.is_none_or(|st| st < samples[index - 1].time_ns);
        if s.interval_ns <= 0 || ends_before {
            return Err(Error::TimeGap {
                label: label.into(),
                index,
                time_ns: s.time_ns,
                expected_ns: if index > 0 {
                    samples[index - 1].time_ns.saturating_add(s.interval_ns)
                } else {
                    s.time_ns
                },
                interval_ns: s.interval_ns,
            });
        }
    }
    Ok(())
}

fn windowed_means(
    label: &str,
    samples: &[IncrementSample],
    selection: WindowSelection<'_>,
) -> Result<WindowedMeans> {
    let t_start_ns = samples[0].time_ns.saturating_sub(samples[0].interval_ns);
    let elapsed_s = |k: usize| ns_to_s(samples[k - 1].time_ns.saturating_sub(t_start_ns));
    let n = samples.len();
    let (used, revolutions, table_angle) = match selection {
        WindowSelection::All => (n, 0, None),
        WindowSelection::WholeRevolutions { table_rate_rad_s } => {
            let rate = table_rate_rad_s.abs();
            if !(rate.is_finite() && rate > 0.0) {
                return Err(Error::InvalidRun {
                    label: label.into(),
                    reason: format!("table rate {table_rate_rad_s} must be finite and non-zero"),
                });
            }
            let covered = rate * elapsed_s(n) / TAU;
            // Allow the last revolution to end within half a sample of the data's end.
            let half_sample = 0.5 * rate * samples[n - 1].interval_s() / TAU;
            let revs = (covered + half_sample).floor();
            if revs < 1.0 {
                return Err(Error::WindowTooShort {
                    label: label.into(),
                    revolutions: covered,
                    needed: 1,
                });
            }
            let target = revs * TAU / rate;
            let k = nearest_index(n, |k| elapsed_s(k) - target);
            (k, revs as u32, Some(table_rate_rad_s * elapsed_s(k)))
        }
        WindowSelection::WholeRevolutionsByAngle {
            start_angle_rad,
            angles_rad,
        } => {
            if angles_rad.len() != n {
                return Err(Error::InvalidRun {
                    label: label.into(),
                    reason: format!("{} table angles for {n} samples", angles_rad.len()),
                });
            }
            if let Some(index) = angles_rad.iter().position(|a| !a.is_finite()) {
                return Err(Error::NonFiniteSample {
                    label: label.into(),
                    index,
                    what: "table angle",
                });
            }
            let turned = |k: usize| (angles_rad[k - 1] - start_angle_rad).abs();
            let covered = turned(n) / TAU;
            let revs = covered.floor();
            if revs < 1.0 {
                return Err(Error::WindowTooShort {
                    label: label.into(),
                    revolutions: covered,
                    needed: 1,
                });
            }
            let k = nearest_index(n, |k| turned(k) - revs * TAU);
            (k, revs as u32, Some(angles_rad[k - 1] - start_angle_rad))
        }
    };
    let mut gyro = CompensatedSum::default();
    let mut accel = CompensatedSum::default();
    let mut temperature_sum = 0.0;
    let mut temperatures = 0usize;
    let mut covered_ns: i64 = 0;
    let mut gaps = 0usize;
    for (index, s) in samples[..used].iter().enumerate() {
        gyro.add(&s.gyro);
        accel.add(&s.accel);
        covered_ns = covered_ns.saturating_add(s.interval_ns);
        if index > 0 && s.time_ns.saturating_sub(s.interval_ns) > samples[index - 1].time_ns {
            gaps += 1;
        }
        if let Some(t) = s.temperature.mean() {
            if !t.is_finite() {
                return Err(Error::NonFiniteSample {
                    label: label.into(),
                    index,
                    what: "temperature",
                });
            }
            temperature_sum += t.0;
            temperatures += 1;
        }
    }
    let elapsed = elapsed_s(used);
    let duration_s = ns_to_s(covered_ns);
    let temperature_c = (temperatures == used).then(|| temperature_sum / used as f64);
    Ok(WindowedMeans {
        means: RunMeans {
            gyro_mean_rad_s: (gyro.value() / duration_s).into(),
            accel_mean_mps2: (accel.value() / duration_s).into(),
            duration_s,
            temperature_c,
        },
        samples_used: used,
        revolutions,
        table_angle_rad: table_angle,
        gaps,
        missing_s: elapsed - duration_s,
    })
}

/// The sample count `k` in `1..=n` whose signed miss `miss(k)` (increasing in `k`) is nearest 0.
fn nearest_index(n: usize, miss: impl Fn(usize) -> f64) -> usize {
    // Binary search for the first k with miss(k) >= 0, then pick the nearer neighbour.
    let (mut lo, mut hi) = (1usize, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if miss(mid) >= 0.0 {
            hi = mid
        } else {
            lo = mid + 1
        }
    }
    if lo > 1 && miss(lo - 1).abs() <= miss(lo).abs() {
        lo - 1
    } else {
        lo
    }
}
