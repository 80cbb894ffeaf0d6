//! The smoothed trajectory of a post-processing run, with the solution at any time
//! (docs/filter.md §8.8, §8.18).

use alloc::vec::Vec;

use sins_model::frames::{BodyFrame, Rfu, Vector};
use sins_model::{BodySample, IncrementSample};

use super::outputs::NavSigmas;
use super::pose::StateAt;
use super::smoother::{SmoothedEpoch, SmoothedRow, SmoothedRun};
use crate::earth::Earth;
use crate::error::{Error, Result};

/// The smoothed solution at every navigation update of a run, from
/// [`crate::CompensatedNavigator::smooth`] (or [`Self::new`] over a [`SmoothedRun`] and the
/// samples its forward pass saw).
#[derive(Clone, Debug)]
pub struct SmoothedTrajectory {
    run: SmoothedRun,
    rows: Vec<SmoothedRow>,
    earth: Earth,
}

impl SmoothedTrajectory {
    /// Replays `samples` (RFU, exactly those of the forward pass) through the smoothed run and
    /// keeps every row. Fails on samples that are not the forward pass's or without the memory.
    pub fn new(run: SmoothedRun, samples: Vec<IncrementSample>, earth: Earth) -> Result<Self> {
        let mut rows = Vec::new();
        let expected = samples.len() / 2 + 2;
        rows.try_reserve_exact(expected)
            .map_err(|_| Error::RecordingMemory {
                what: "smoothed rows",
                items: expected,
                bytes: expected.saturating_mul(core::mem::size_of::<SmoothedRow>()),
            })?;
        run.replay(samples.into_iter().map(BodySample::<Rfu>::new), |row| {
            rows.push(*row)
        })?;
        Ok(Self { run, rows, earth })
    }

    /// The smoothed rows, one per navigation update, in time order.
    pub fn rows(&self) -> &[SmoothedRow] {
        &self.rows
    }

    /// The smoothed epochs (measurements and the smoother interval), with the sensor errors.
    pub fn epochs(&self) -> &[SmoothedEpoch] {
        self.run.epochs()
    }

    /// The smoothed solution at `time_ns` between the first and the last row, interpolated
    /// between navigation updates (see [`super::StateAt`]).
    pub fn state_at(&self, time_ns: i64) -> Result<StateAt> {
        let (Some(first), Some(last)) = (self.rows.first(), self.rows.last()) else {
            return Err(Error::TooFewSamples {
                what: "a smoothed state",
                needed: 1,
                found: 0,
            });
        };
        if time_ns < first.state.time_ns || time_ns > last.state.time_ns {
            return Err(Error::TimeOutsideHistory {
                time_ns,
                oldest_ns: first.state.time_ns,
                newest_ns: last.state.time_ns,
            });
        }
        // The pair around the time: two different rows whenever there are two (the rate
        // between them is defined at the first row too).
        let k = self
            .rows
            .partition_point(|r| r.state.time_ns < time_ns)
            .clamp(1, self.rows.len().max(2) - 1);
        let b = &self.rows[k.min(self.rows.len() - 1)];
        let a = &self.rows[k - 1];
        let s = if b.state.time_ns > a.state.time_ns {
            (time_ns - a.state.time_ns) as f64 / (b.state.time_ns - a.state.time_ns) as f64
        } else {
            1.0
        };
        let sigmas = NavSigmas::lerp(&a.sigmas, &b.sigmas, s);
        Ok(StateAt::between(
            &a.state,
            &b.state,
            time_ns,
            sigmas,
            &self.earth,
        ))
    }

    /// [`Self::state_at`] of a sensor `lever_arm_m` from the IMU, in body frame `B`'s axes.
    pub fn state_at_sensor<B: BodyFrame>(
        &self,
        time_ns: i64,
        lever_arm_m: &Vector<B>,
    ) -> Result<StateAt> {
        Ok(self
            .state_at(time_ns)?
            .at_lever_arm(lever_arm_m, &self.earth))
    }
}
