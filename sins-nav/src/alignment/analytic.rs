//! Analytic coarse alignment (docs/navigation.md §4.6): the double vector on the window means.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use sins_model::BodySample;
use sins_model::frames::Rfu;
use sins_model::rotation::{quat_from_dcm, rotation_vector_from_quat};
use sins_model::units::ns_to_s;

use super::motion::{MotionLimits, MotionMonitor};
use super::{Alignment, AlignmentMethod, check_sample};
use crate::error::{Error, Result};

/// The analytic (double-vector) attitude from mean angular rate and specific force, RFU->ENU:
/// `u_U = f̄/|f̄|`, `u_E = ω̄ × f̄/|ω̄ × f̄|`, `u_N = u_U × u_E`, `C_b^n = [u_Eᵀ; u_Nᵀ; u_Uᵀ]`.
pub fn double_vector(
    mean_rate: &Vector3<f64>,
    mean_force: &Vector3<f64>,
) -> Result<UnitQuaternion<f64>> {
    let f_norm = mean_force.norm();
    let east = mean_rate.cross(mean_force);
    if !(f_norm > 1.0 && east.norm() > 0.0) {
        return Err(Error::Unobservable {
            reason: "the mean specific force or the Earth rate across it is zero",
        });
    }
    let up = mean_force / f_norm;
    let east = east.normalize();
    let north = up.cross(&east);
    let c = Matrix3::from_rows(&[east.transpose(), north.transpose(), up.transpose()]);
    Ok(quat_from_dcm(&c))
}

/// Number of sub-windows for the batch-means standard deviation.
const BATCHES: usize = 10;

/// Sums of increments over a window and its start.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sums {
    dth: Vector3<f64>,
    dv: Vector3<f64>,
    start_ns: i64,
    end_ns: i64,
}

impl Sums {
    fn means(&self) -> (Vector3<f64>, Vector3<f64>) {
        let t = ns_to_s(self.end_ns.saturating_sub(self.start_ns));
        (self.dth / t, self.dv / t)
    }
}

/// Streaming analytic coarse alignment over a window of a known number of samples (RFU body
/// axes, compensated).
///
/// The standard deviation comes from batch means: the window is cut in 10 sub-windows, each
/// aligned alone; the scatter of their tilt and heading errors, divided by √10, is the standard
/// deviation of the full-window result (it includes base sway, which does not average out).
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyticAligner {
    planned: usize,
    count: usize,
    whole: Sums,
    batches: [Sums; BATCHES],
    last_ns: Option<i64>,
    motion: MotionMonitor,
    limits: MotionLimits,
}

impl AnalyticAligner {
    /// An aligner over `samples` samples (at least 20).
    pub fn new(samples: usize, limits: MotionLimits) -> Result<Self> {
        if samples < 2 * BATCHES {
            return Err(Error::TooFewSamples {
                what: "analytic coarse alignment",
                needed: 2 * BATCHES,
                found: samples,
            });
        }
        Ok(Self {
            planned: samples,
            count: 0,
            whole: Sums::default(),
            batches: [Sums::default(); BATCHES],
            last_ns: None,
            motion: MotionMonitor::default(),
            limits,
        })
    }

    /// True once the planned number of samples has been pushed.
    pub fn is_complete(&self) -> bool {
        self.count >= self.planned
    }

    /// Adds one sample; a non-finite sample or a time that does not increase is refused (the
    /// aligner is unchanged). Samples beyond the window are ignored.
    pub fn push(&mut self, sample: &BodySample<Rfu>) -> Result<()> {
        let s = sample.sample();
        if self.is_complete() {
            return Ok(());
        }
        check_sample(s, self.last_ns)?;
        let start = s.time_ns - s.interval_ns;
        if self.count == 0 {
            self.whole.start_ns = start;
        }
        self.whole.dth += s.gyro;
        self.whole.dv += s.accel;
        self.whole.end_ns = s.time_ns;
        let per = self.planned / BATCHES;
        let b = self.count / per;
        if b < BATCHES {
            let batch = &mut self.batches[b];
            if self.count.is_multiple_of(per) {
                batch.start_ns = start;
            }
            batch.dth += s.gyro;
            batch.dv += s.accel;
            batch.end_ns = s.time_ns;
        }
        self.motion.push(&s.gyro, &s.accel, s.interval_ns);
        self.count += 1;
        self.last_ns = Some(s.time_ns);
        Ok(())
    }

    /// The alignment over the whole window.
    pub fn finish(&self) -> Result<Alignment> {
        if !self.is_complete() {
            return Err(Error::TooFewSamples {
                what: "analytic coarse alignment",
                needed: self.planned,
                found: self.count,
            });
        }
        let motion = self.motion.statistics();
        self.limits.check(&motion)?;
        let (w, f) = self.whole.means();
        let q = double_vector(&w, &f)?;
        let mut scatter = Matrix3::zeros();
        for batch in &self.batches {
            let (wb, fb) = batch.means();
            let qb = double_vector(&wb, &fb)?;
            let phi = -rotation_vector_from_quat(&(qb * q.inverse()));
            scatter += phi * phi.transpose();
        }
        let cov = scatter / ((BATCHES - 1) as f64 * BATCHES as f64);
        Ok(Alignment::new(
            AlignmentMethod::Analytic,
            self.whole.end_ns,
            q,
            &cov,
            motion,
        ))
    }
}

/// Analytic coarse alignment (docs/navigation.md §4.6) over the window of `samples` (RFU body axes), with the
/// default motion limits.
pub fn coarse_analytic(samples: &[sins_model::IncrementSample]) -> Result<Alignment> {
    let mut aligner = AnalyticAligner::new(samples.len(), MotionLimits::default())?;
    for s in samples {
        aligner.push(&BodySample::new(*s))?;
    }
    aligner.finish()
}
