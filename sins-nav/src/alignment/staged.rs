//! Coarse then fine alignment over one window, streaming: the usual start of a POS.

use sins_model::BodySample;
use sins_model::frames::Rfu;

use super::fine::{FineAligner, FineAlignmentConfig};
use super::inertial::InertialAligner;
use super::{Alignment, Position};
use crate::earth::Earth;
use crate::error::{Error, Result};

/// The sample rate and the two stages' lengths of a static alignment, named so that the three
/// numbers cannot be swapped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignmentTiming {
    /// The IMU's sample rate \[Hz\].
    pub rate_hz: f64,
    /// Length of the inertial-frame coarse stage \[s\].
    pub coarse_s: f64,
    /// Length of the fine stage that follows it \[s\].
    pub fine_s: f64,
}

/// Settings of a [`StaticAligner`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticAlignerConfig {
    /// The known position.
    pub position: Position,
    /// The Earth model (the navigator's).
    pub earth: Earth,
    /// The sample interval \[ns\].
    pub interval_ns: i64,
    /// Samples of the inertial-frame coarse stage.
    pub coarse_samples: usize,
    /// Samples of the fine stage that follows it.
    pub fine_samples: usize,
    /// The fine filter (and the motion limits of both stages).
    pub fine: FineAlignmentConfig,
}

impl StaticAlignerConfig {
    /// `timing.coarse_s` of inertial-frame coarse alignment followed by `timing.fine_s` of fine
    /// alignment, for an IMU at `timing.rate_hz`, WGS-84, default fine filter.
    pub fn new(position: Position, timing: AlignmentTiming) -> Result<Self> {
        let AlignmentTiming {
            rate_hz,
            coarse_s,
            fine_s,
        } = timing;
        let interval = 1e9 / rate_hz;
        if !(interval.is_finite() && interval >= 1.0) {
            return Err(Error::InvalidParameter {
                what: "sample rate",
                value: rate_hz,
                reason: "must be finite, > 0 and at most 1 GHz",
            });
        }
        for (what, value) in [("coarse duration", coarse_s), ("fine duration", fine_s)] {
            if !(0.0..1e6).contains(&value) {
                return Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite, >= 0 and below 1e6 s",
                });
            }
        }
        Ok(Self {
            position,
            earth: Earth::wgs84(),
            interval_ns: sins_model::math::round(interval) as i64,
            coarse_samples: sins_model::math::round(coarse_s * rate_hz) as usize,
            fine_samples: sins_model::math::round(fine_s * rate_hz) as usize,
            fine: FineAlignmentConfig::default(),
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // one aligner, not a collection: no box (no_std)
enum Stage {
    Coarse(InertialAligner),
    Fine(FineAligner),
    Done(Alignment),
}

/// Inertial-frame coarse alignment, then fine alignment from its result, sample by sample.
///
/// ```
/// use sins_model::frames::Rfu;
/// use sins_model::{BodySample, IncrementSample};
/// use sins_nav::{AlignmentTiming, Earth, Position, StaticAligner, StaticAlignerConfig};
/// let position = Position::from_degrees(40.0, 116.0, 0.0)?;
/// let timing = AlignmentTiming { rate_hz: 100.0, coarse_s: 60.0, fine_s: 60.0 };
/// let config = StaticAlignerConfig::new(position, timing)?;
/// let mut aligner = StaticAligner::new(&config)?;
/// let earth = Earth::wgs84();
/// // A perfect IMU at rest, level, heading North (RFU).
/// let (w, f) = (earth.earth_rate_enu(position.lat_rad) * 0.01,
///               nalgebra::Vector3::new(0.0, 0.0, earth.gravity_magnitude(position.lat_rad, 0.0)) * 0.01);
/// let mut k = 0;
/// while !aligner.is_complete() {
///     k += 1;
///     aligner.push(&BodySample::<Rfu>::new(IncrementSample::new(k * 10_000_000, 10_000_000, w, f, Default::default())))?;
/// }
/// let a = aligner.finish()?;
/// assert!(a.euler.heading_rad.abs() < 1e-6);
/// # Ok::<(), sins_nav::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct StaticAligner {
    config: StaticAlignerConfig,
    stage: Stage,
}

impl StaticAligner {
    /// A new two-stage aligner.
    pub fn new(config: &StaticAlignerConfig) -> Result<Self> {
        let coarse = InertialAligner::new(
            config.coarse_samples,
            &config.position,
            &config.earth,
            config.fine.motion_limits,
        )?;
        Ok(Self {
            config: *config,
            stage: Stage::Coarse(coarse),
        })
    }

    /// True once both stages have their samples.
    pub fn is_complete(&self) -> bool {
        match &self.stage {
            Stage::Done(_) => true,
            Stage::Fine(f) => f.samples() >= self.config.fine_samples,
            Stage::Coarse(_) => false,
        }
    }

    /// Adds one compensated sample (RFU). Errors: a refused sample (non-finite, time not
    /// increasing; the aligner is unchanged), or a coarse stage that cannot align (motion,
    /// unobservable), reported when the coarse stage completes.
    pub fn push(&mut self, sample: &BodySample<Rfu>) -> Result<()> {
        match &mut self.stage {
            Stage::Coarse(coarse) => {
                coarse.push(sample)?;
                if coarse.is_complete() {
                    let result = coarse.finish()?;
                    self.stage = if self.config.fine_samples == 0 {
                        Stage::Done(result)
                    } else {
                        Stage::Fine(FineAligner::new(
                            &result,
                            &self.config.position,
                            &self.config.earth,
                            self.config.interval_ns,
                            &self.config.fine,
                        )?)
                    };
                }
                Ok(())
            }
            Stage::Fine(fine) => {
                if fine.samples() < self.config.fine_samples {
                    fine.push(sample)?;
                }
                Ok(())
            }
            Stage::Done(_) => Ok(()),
        }
    }

    /// The alignment once complete.
    pub fn finish(&self) -> Result<Alignment> {
        match &self.stage {
            Stage::Done(a) => Ok(*a),
            Stage::Fine(f) if f.samples() >= self.config.fine_samples => f.finish(),
            _ => Err(Error::TooFewSamples {
                what: "static alignment",
                needed: self.config.coarse_samples + self.config.fine_samples,
                found: match &self.stage {
                    Stage::Fine(f) => self.config.coarse_samples + f.samples(),
                    _ => 0,
                },
            }),
        }
    }
}
