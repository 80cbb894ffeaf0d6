//! The real-time chain of a POS as one type: raw sample -> compensation -> navigation.
//!
//! [`CompensatedNavigator`] owns any [`Compensator`] and any [`Mechanization`] seen through a
//! local-level convention `C` ([`Navigator<C, M>`]). Raw samples arrive in the sensor's body frame
//! `S` (the frame the calibration used); they are compensated in that frame, converted exactly to
//! `C`'s body frame, and integrated. Each push returns a [`ChainStep`]: what the compensator
//! flagged, whether a held temperature was used, and the mechanization's [`NavStep`] (advanced,
//! bridged, replaced, rejected).
//!
//! [`CompensatedNavigator::push_block`] does the same for a slice of raw samples, bit for bit,
//! with the compensation staged through the compensator's block path (for a
//! `sins_tempcomp::ThermalCompensator`, its batch): 16% faster on the benchmark
//! (docs/navigation.md §4.10).
//!
//! **Streaming contract**: the raw samples follow [`sins_model::ImuSample`]'s: `interval_ns` the
//! time the increments cover, time stamps increasing, and the first sample pushed the first that
//! ends after the navigator's start (a start at a log row's time has consumed that row; pushed
//! anyway it is rejected with `TIME_NOT_INCREASING` and changes nothing).
//!
//! **Temperature policy** ([`TemperatureFallback`]): a sample whose temperature is missing or not
//! finite is compensated with the last good reading when it is recent enough (60 s by default);
//! temperature changes slowly, so this costs far less than losing the sample. Without a recent
//! reading the compensator's NaN output reaches the mechanization, which replaces the sample by
//! held rates (see [`crate::Strapdown`]): either way the chain keeps navigating and says so.
//!
//! ```
//! use nalgebra::Vector3;
//! use sins_model::frames::{Rfu, Vector};
//! use sins_model::{BodySample, EnuRfu, EulerAngles, ImuModel, IncrementSample};
//! use sins_nav::{CompensatedNavigator, Config, Earth, NavState, Navigator, Strapdown};
//! let lat = 40f64.to_radians();
//! let start = NavState::from_euler::<EnuRfu>(0, lat, 2.0, 0.0, Vector::zeros(), EulerAngles::default())?;
//! let nav = Navigator::<EnuRfu>::new(Strapdown::new(Config::at_rate(100.0), start)?);
//! let mut chain = CompensatedNavigator::new(ImuModel::ideal(), nav);
//! let earth = Earth::wgs84();
//! let (w, f) = (earth.earth_rate_enu(lat) * 0.01, Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, 0.0)) * 0.01);
//! for k in 1..=100 {
//!     let raw = IncrementSample::new(k * 10_000_000, 10_000_000, w, f, Default::default());
//!     let step = chain.push(&BodySample::<Rfu>::new(raw));
//!     assert!(step.is_clean());
//! }
//! assert!(chain.state().ground_speed_mps() < 1e-9);
//! # Ok::<(), sins_nav::Error>(())
//! ```

use core::marker::PhantomData;

use alloc::vec::Vec;

use sins_model::frames::{BodyFrame, Rfu, Rotation, Vector};
use sins_model::{
    BodySample, Compensated, CompensationFlags, Compensator, Corrected, IncrementSample,
    Increments, LocalLevel, Mechanization, NavStep, SensorTemperature,
};

use crate::alignment::{Alignment, Position};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::filter::{
    FilterConfig, GnssEpoch, GnssIns, Measurement, MeasurementReport, SmoothedTrajectory, StateAt,
};
use crate::mechanization::Strapdown;
use crate::navigator::Navigator;
use crate::state::NavState;

/// Raw samples compensated at a time by [`CompensatedNavigator::push_block`].
pub const CHAIN_STAGE: usize = 64;

/// The compensator's flags of a sample whose temperature could not be used.
const UNUSABLE_TEMPERATURE: CompensationFlags = CompensationFlags::from_bits(
    CompensationFlags::MISSING_TEMPERATURE.bits()
        | CompensationFlags::NON_FINITE_TEMPERATURE.bits(),
);

/// What to do with a sample whose temperature reading is missing or not finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TemperatureFallback {
    /// Compensate with the last good reading when it is at most `max_age_ns` old.
    HoldLast {
        /// The oldest reading used \[ns\].
        max_age_ns: i64,
    },
    /// Never substitute: the compensator's (NaN) output goes to the mechanization, which
    /// replaces the sample by held rates.
    Never,
}

impl Default for TemperatureFallback {
    /// Hold the last reading for up to 60 s.
    fn default() -> Self {
        TemperatureFallback::HoldLast {
            max_age_ns: 60_000_000_000,
        }
    }
}

/// Which temperature compensated a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TemperatureUse {
    /// The sample's own reading (or none was needed).
    #[default]
    Measured,
    /// The sample's reading was missing or not finite; the last good one, `age_ns` old, was used.
    Held {
        /// Age of the reading used \[ns\].
        age_ns: i64,
    },
    /// The sample's reading was missing or not finite and no recent one was available: the
    /// output was not usable and the mechanization replaced the sample.
    Missing,
}

/// What the chain did with one raw sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ChainStep {
    /// The compensator's flags for the compensation that was used.
    pub compensation: CompensationFlags,
    /// Which temperature was used.
    pub temperature: TemperatureUse,
    /// What the mechanization did.
    pub nav: NavStep,
}

impl ChainStep {
    /// True when a navigation update completed.
    #[inline]
    pub fn advanced(&self) -> bool {
        self.nav.advanced
    }

    /// True when nothing was flagged, held, bridged, replaced or rejected.
    #[inline]
    pub fn is_clean(&self) -> bool {
        self.compensation.is_empty()
            && self.temperature == TemperatureUse::Measured
            && self.nav.is_clean()
    }
}

/// Raw samples in body frame `S` -> compensator `Comp` -> mechanization `M` through convention
/// `C` (see the module docs).
#[derive(Clone, Debug)]
pub struct CompensatedNavigator<
    Comp,
    C: LocalLevel,
    M: Mechanization = Strapdown,
    S: BodyFrame = <C as LocalLevel>::Body,
> {
    compensator: Comp,
    navigator: Navigator<C, M>,
    fallback: TemperatureFallback,
    last_temperature: Option<(i64, SensorTemperature)>,
    /// With smoothing on a GNSS/INS chain: every compensated sample fed to the filter.
    recorded: Option<Vec<IncrementSample>>,
    sensor_frame: PhantomData<fn() -> S>,
}

impl<Comp: Compensator, C: LocalLevel, M: Mechanization> CompensatedNavigator<Comp, C, M> {
    /// The chain of `compensator` and `navigator` for raw samples in the navigator's body frame,
    /// with the default temperature fallback.
    pub fn new(compensator: Comp, navigator: Navigator<C, M>) -> Self {
        Self::in_sensor_frame(compensator, navigator)
    }
}

impl<Comp: Compensator, C: LocalLevel> CompensatedNavigator<Corrected<Comp>, C> {
    /// The hand-over from an alignment: the navigator starts at rest at `position` with the
    /// alignment's attitude at the end of its window, and the alignment's bias estimates correct
    /// the compensator's output ([`Alignment::bias_correction`], applied by [`Corrected`]).
    pub fn from_alignment(
        compensator: Comp,
        alignment: &Alignment,
        position: &Position,
        config: Config,
    ) -> Result<Self> {
        let start = alignment.initial_state(position)?;
        let navigator = Navigator::new(Strapdown::new(config, start)?);
        Ok(Self::new(
            Corrected::new(compensator, alignment.bias_correction()?),
            navigator,
        ))
    }
}

impl<Comp: Compensator, C: LocalLevel, M: Mechanization, S: BodyFrame>
    CompensatedNavigator<Comp, C, M, S>
{
    /// The chain for raw samples in body frame `S` (the sensor's, in which the calibration was
    /// made), converted exactly to the navigator's body frame after compensation.
    pub fn in_sensor_frame(compensator: Comp, navigator: Navigator<C, M>) -> Self {
        Self {
            compensator,
            navigator,
            fallback: TemperatureFallback::default(),
            last_temperature: None,
            recorded: None,
            sensor_frame: PhantomData,
        }
    }

    /// The same chain with another temperature fallback.
    pub fn with_temperature_fallback(mut self, fallback: TemperatureFallback) -> Self {
        self.fallback = fallback;
        self
    }

    /// Compensates and integrates one raw sample (see the module docs). Never fails, never
    /// allocates.
    #[inline]
    pub fn push(&mut self, raw: &BodySample<S>) -> ChainStep {
        let s = raw.sample();
        let out = self.compensator.compensate(s);
        if out.flags.intersects(UNUSABLE_TEMPERATURE) {
            return self.push_without_temperature(s, &out);
        }
        self.note_temperature(s);
        // What `prepare` does, written out: the compensator's output goes by value into the
        // sample the navigator reads (faster here than through `prepare`'s out parameters, which
        // suit the block path, docs/navigation.md §4.10).
        let compensated = BodySample::<S>::new(out.sample).into_frame::<C::Body>();
        if let Some(recorded) = &mut self.recorded {
            recorded.push(*compensated.to_frame::<Rfu>().sample());
        }
        ChainStep {
            compensation: out.flags,
            temperature: TemperatureUse::Measured,
            nav: self.navigator.push(&compensated),
        }
    }

    /// [`Self::push`] for a sample whose temperature was not usable.
    #[cold]
    #[inline(never)]
    fn push_without_temperature(
        &mut self,
        s: &IncrementSample,
        out: &Compensated<Increments>,
    ) -> ChainStep {
        let mut sample = BodySample::default();
        let mut step = ChainStep::default();
        self.prepare_without_temperature(s, out, &mut sample, &mut step);
        step.nav = self.navigator.inner_mut().push(&sample);
        step
    }

    /// Compensates and integrates a block of raw samples: `steps[i]` is what [`Self::push`]
    /// returns for `raw[i]`, and the state after the block is the state after pushing them one
    /// by one, bit for bit. [`CHAIN_STAGE`] samples at a time are compensated through the
    /// compensator's block path ([`Compensator::compensate_block`]: a `ThermalCompensator`'s
    /// batch), made ready for the mechanization (temperature fallback, frames, recording) and
    /// integrated in order (docs/navigation.md §4.10). The stages take 16 KiB of stack, besides
    /// the compensator's own (7 KiB for a `ThermalCompensator`). Fails, with nothing pushed,
    /// when `steps` is not as long as `raw`; otherwise never fails, and never allocates unless
    /// smoothing records.
    pub fn push_block(&mut self, raw: &[BodySample<S>], steps: &mut [ChainStep]) -> Result<()> {
        if steps.len() != raw.len() {
            return Err(Error::LengthMismatch {
                what: "chain steps",
                found: steps.len(),
                expected: raw.len(),
            });
        }
        let mut staged = [Compensated::<Increments>::default(); CHAIN_STAGE];
        let mut ready = [BodySample::<M::Body>::default(); CHAIN_STAGE];
        for (raw, steps) in raw.chunks(CHAIN_STAGE).zip(steps.chunks_mut(CHAIN_STAGE)) {
            let (staged, ready) = (&mut staged[..raw.len()], &mut ready[..raw.len()]);
            self.compensator.compensate_block(raw, staged);
            for (((raw, out), sample), step) in
                raw.iter().zip(&*staged).zip(&mut *ready).zip(&mut *steps)
            {
                self.prepare(raw.sample(), out, sample, step);
            }
            // The mechanization reads samples written a stage ago, not a moment ago.
            for (sample, step) in ready.iter().zip(steps) {
                step.nav = self.navigator.inner_mut().push(sample);
            }
        }
        Ok(())
    }

    /// The chain between the compensator and the mechanization for the raw sample `s`,
    /// compensated as `out`: the temperature fallback, the frames, the recording. Writes the
    /// sample for the mechanization and the step so far (all but its `nav` part). Out
    /// parameters, so that each value is written once where it is read from.
    #[inline(always)]
    fn prepare(
        &mut self,
        s: &IncrementSample,
        out: &Compensated<Increments>,
        sample: &mut BodySample<M::Body>,
        step: &mut ChainStep,
    ) {
        if out.flags.intersects(UNUSABLE_TEMPERATURE) {
            return self.prepare_without_temperature(s, out, sample, step);
        }
        self.note_temperature(s);
        self.ready_for_mechanization(out, sample);
        step.compensation = out.flags;
        step.temperature = TemperatureUse::Measured;
    }

    /// Keeps the reading of a sample whose temperature the compensator found usable (or did
    /// not need), for the fallback.
    #[inline(always)]
    fn note_temperature(&mut self, s: &IncrementSample) {
        if !matches!(s.temperature, SensorTemperature::Unknown) {
            self.last_temperature = Some((s.time_ns, s.temperature));
        }
    }

    /// [`Self::prepare`] for a sample whose temperature was not usable (`out`, its
    /// compensation, is flagged so): compensated again with the last good reading when that is
    /// recent enough, else passed on as it came out (not finite: the mechanization replaces
    /// it).
    #[cold]
    #[inline(never)]
    fn prepare_without_temperature(
        &mut self,
        s: &IncrementSample,
        out: &Compensated<Increments>,
        sample: &mut BodySample<M::Body>,
        step: &mut ChainStep,
    ) {
        if let (TemperatureFallback::HoldLast { max_age_ns }, Some((t_ns, reading))) =
            (self.fallback, self.last_temperature)
        {
            let age_ns = s.time_ns.saturating_sub(t_ns);
            if (0..=max_age_ns).contains(&age_ns) {
                let held = self.compensator.compensate(&s.with_temperature(reading));
                self.ready_for_mechanization(&held, sample);
                step.compensation = held.flags;
                step.temperature = TemperatureUse::Held { age_ns };
                return;
            }
        }
        self.ready_for_mechanization(out, sample);
        step.compensation = out.flags;
        step.temperature = TemperatureUse::Missing;
    }

    /// A compensated sample in the mechanization's body frame (through `C`'s, as
    /// [`Navigator::push`] does), recorded when smoothing.
    #[inline(always)]
    fn ready_for_mechanization(
        &mut self,
        out: &Compensated<Increments>,
        sample: &mut BodySample<M::Body>,
    ) {
        let compensated = BodySample::<S>::new(out.sample).into_frame::<C::Body>();
        if let Some(recorded) = &mut self.recorded {
            recorded.push(*compensated.to_frame::<Rfu>().sample());
        }
        *sample = compensated.into_frame::<M::Body>();
    }

    /// The navigation state.
    #[inline]
    pub fn state(&self) -> &M::State {
        self.navigator.state()
    }

    /// The navigator.
    pub fn navigator(&self) -> &Navigator<C, M> {
        &self.navigator
    }

    /// The navigator, mutably (to reset or correct its state).
    pub fn navigator_mut(&mut self) -> &mut Navigator<C, M> {
        &mut self.navigator
    }

    /// The compensator.
    pub fn compensator(&self) -> &Comp {
        &self.compensator
    }

    /// The compensator, mutably (to refine a correction).
    pub fn compensator_mut(&mut self) -> &mut Comp {
        &mut self.compensator
    }

    /// The two halves.
    pub fn into_parts(self) -> (Comp, Navigator<C, M>) {
        (self.compensator, self.navigator)
    }
}

impl<Comp: Compensator, C: LocalLevel, M: Mechanization<State = NavState>, S: BodyFrame>
    CompensatedNavigator<Comp, C, M, S>
{
    /// The velocity in `C`'s navigation axes.
    pub fn velocity(&self) -> Vector<C::Nav> {
        self.navigator.velocity()
    }

    /// The attitude `C_b^n` in `C`.
    pub fn attitude(&self) -> Rotation<C::Body, C::Nav> {
        self.navigator.attitude()
    }
}

/// The GNSS/INS chain: raw samples -> compensator -> [`GnssIns`] (docs/filter.md §8.18).
///
/// Fixes and any [`Measurement`] go to the chain as they arrive; a fix later than the filter's
/// time is held until the samples reach it. The solution at any recent time comes from
/// [`Self::state_at`]. For post-processing, [`Self::enable_smoothing`] records what the chain
/// feeds the filter, and [`Self::smooth`] runs the smoother over it.
impl<Comp: Compensator, C: LocalLevel, S: BodyFrame> CompensatedNavigator<Comp, C, GnssIns, S> {
    /// The filter.
    pub fn filter(&self) -> &GnssIns {
        self.navigator.inner()
    }

    /// The filter, mutably (zero-velocity and vehicle constraints, covariance).
    pub fn filter_mut(&mut self) -> &mut GnssIns {
        self.navigator.inner_mut()
    }

    /// A GNSS fix ([`GnssIns::push_gnss`]): applied at its own time, or held when later than
    /// the filter's.
    pub fn push_gnss(&mut self, fix: &GnssEpoch) -> Result<MeasurementReport> {
        self.navigator.inner_mut().push_gnss(fix)
    }

    /// Any measurement at or before the filter's time ([`GnssIns::apply`]).
    pub fn apply<const M: usize, T: Measurement<M> + ?Sized>(
        &mut self,
        measurement: &T,
    ) -> Result<MeasurementReport> {
        self.navigator.inner_mut().apply(measurement)
    }

    /// The report of a held fix applied since the last call ([`GnssIns::take_held_report`]).
    pub fn take_held_report(&mut self) -> Option<MeasurementReport> {
        self.navigator.inner_mut().take_held_report()
    }

    /// The solution at `time_ns` within the filter's history ([`GnssIns::state_at`]).
    pub fn state_at(&self, time_ns: i64) -> Result<StateAt> {
        self.navigator.inner().state_at(time_ns)
    }

    /// The solution at a sensor `lever_arm_m` from the IMU in body frame `B`
    /// ([`GnssIns::state_at_sensor`]).
    pub fn state_at_sensor<B: BodyFrame>(
        &self,
        time_ns: i64,
        lever_arm_m: &Vector<B>,
    ) -> Result<StateAt> {
        self.navigator.inner().state_at_sensor(time_ns, lever_arm_m)
    }

    /// Post-processing: records smoother epochs in the filter ([`GnssIns::enable_smoothing`])
    /// and every compensated sample the chain feeds it (room for `expected_samples` reserved;
    /// 120 bytes per sample). Recording allocates as it grows: a real-time chain leaves it
    /// off.
    pub fn enable_smoothing(
        &mut self,
        expected_epochs: usize,
        expected_samples: usize,
    ) -> Result<()> {
        let mut recorded = Vec::new();
        recorded
            .try_reserve_exact(expected_samples)
            .map_err(|_| Error::RecordingMemory {
                what: "samples",
                items: expected_samples,
                bytes: expected_samples.saturating_mul(core::mem::size_of::<IncrementSample>()),
            })?;
        self.navigator
            .inner_mut()
            .enable_smoothing(expected_epochs)?;
        self.recorded = Some(recorded);
        Ok(())
    }

    /// Ends the recording and smooths it: the backward pass and the output pass over exactly
    /// the samples the filter saw, whatever the compensator did in between. Fails when smoothing
    /// was not enabled or the smoother fails.
    pub fn smooth(&mut self) -> Result<SmoothedTrajectory> {
        let not_enabled = Error::Smoother {
            reason: "smoothing was not enabled on this chain",
        };
        // The samples first: a log the filter recorded alone stays in the filter.
        let Some(samples) = self.recorded.take() else {
            return Err(not_enabled);
        };
        let Some(log) = self.navigator.inner_mut().take_smoother_log() else {
            return Err(not_enabled);
        };
        let earth = self.navigator.inner().strapdown().config().earth;
        SmoothedTrajectory::new(log.smooth()?, samples, earth)
    }
}

impl<Comp: Compensator, C: LocalLevel, S: BodyFrame>
    CompensatedNavigator<Corrected<Comp>, C, GnssIns, S>
{
    /// The hand-over from an alignment to the GNSS/INS filter: starts at rest at `position`
    /// with the alignment's attitude at the end of its window, the alignment's bias estimates
    /// correcting the compensator ([`Alignment::bias_correction`]), and the filter settings
    /// `filter` (its initial sigmas are the caller's: the alignment's own accuracy is what they
    /// should say).
    pub fn gnss_ins_from_alignment(
        compensator: Comp,
        alignment: &Alignment,
        position: &Position,
        config: Config,
        filter: FilterConfig,
    ) -> Result<Self> {
        let start = alignment.initial_state(position)?;
        let navigator = Navigator::new(GnssIns::new(config, start, filter)?);
        Ok(Self::in_sensor_frame(
            Corrected::new(compensator, alignment.bias_correction()?),
            navigator,
        ))
    }

    /// Moves the filter's sensor-error estimate into the compensator's correction
    /// ([`GnssIns::take_sensor_correction`], [`Corrected::refine`]): afterwards the compensator
    /// delivers what the filter used to correct, and the filter corrects nothing of it twice.
    /// On an error nothing has changed.
    pub fn feed_back_sensor_correction(&mut self) -> Result<()> {
        let filter = self.navigator.inner_mut();
        let model = filter.sensor_errors().to_imu_model::<S>()?;
        // Refine a copy first: a composition that fails leaves both halves as they were.
        let mut probe = Corrected::new((), *self.compensator.correction());
        probe.refine(&model)?;
        let refined = *probe.correction();
        filter.take_sensor_correction::<S>()?;
        self.compensator.set_correction(refined);
        Ok(())
    }
}
