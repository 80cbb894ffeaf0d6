//! How far an alignment window is from rest.
//!
//! The window is cut into 1 s pieces; for each piece the mean specific force `f̄_j` and mean
//! angular rate `ω̄_j` (body axes) are formed. At rest (even with engine vibration and sway) `f̄_j`
//! stays at gravity seen in the body and `ω̄_j` at the Earth rate, so both scatter little from
//! piece to piece; a vehicle that drives, turns or is lifted shows accelerations of tenths of
//! m/s² and turn rates of degrees per second. The statistics are the vector standard deviations
//! over the pieces:
//!
//! * `specific_force_std_mps2 = √(Σ_axes var_j f̄_j)`;
//! * `rate_std_rad_s = √(Σ_axes var_j ω̄_j)`.
//!
//! Both are independent of the sensor biases (a constant offset does not scatter). A vehicle
//! cruising straight at constant speed looks like rest to any IMU statistic; it is not detected.

use nalgebra::Vector3;
use serde::Serialize;
use sins_model::math;

use crate::error::{Error, Result};

/// The scatter of 1 s means over an alignment window (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MotionStatistics {
    /// Root of the summed per-axis variances of the 1 s mean specific force \[m/s²\].
    pub specific_force_std_mps2: f64,
    /// Root of the summed per-axis variances of the 1 s mean angular rate \[rad/s\].
    pub rate_std_rad_s: f64,
    /// Number of complete 1 s pieces.
    pub pieces: usize,
}

/// The largest motion statistics an aligner accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionLimits {
    /// Largest accepted [`MotionStatistics::specific_force_std_mps2`] \[m/s²\].
    pub max_specific_force_std_mps2: f64,
    /// Largest accepted [`MotionStatistics::rate_std_rad_s`] \[rad/s\].
    pub max_rate_std_rad_s: f64,
}

impl Default for MotionLimits {
    /// 0.05 m/s² (5 mg) and 0.5 °/s: several times what a parked vehicle with its engine
    /// running shows (300 s windows of the bundled RLG log: at most 0.017 m/s² and 0.032 °/s),
    /// a fraction of what driving shows (0.5 m/s² accelerations, 3 °/s turns).
    fn default() -> Self {
        Self {
            max_specific_force_std_mps2: 0.05,
            max_rate_std_rad_s: 0.5 * sins_model::units::DEG,
        }
    }
}

impl MotionLimits {
    /// No limit (the statistics are still reported).
    pub fn none() -> Self {
        Self {
            max_specific_force_std_mps2: f64::INFINITY,
            max_rate_std_rad_s: f64::INFINITY,
        }
    }

    /// Refuses statistics beyond the limits.
    pub fn check(&self, m: &MotionStatistics) -> Result<()> {
        if !(m.specific_force_std_mps2 <= self.max_specific_force_std_mps2) {
            return Err(Error::MotionDetected {
                statistic: "std of the 1 s mean specific force [m/s²]",
                value: m.specific_force_std_mps2,
                limit: self.max_specific_force_std_mps2,
            });
        }
        if !(m.rate_std_rad_s <= self.max_rate_std_rad_s) {
            return Err(Error::MotionDetected {
                statistic: "std of the 1 s mean angular rate [rad/s]",
                value: m.rate_std_rad_s,
                limit: self.max_rate_std_rad_s,
            });
        }
        Ok(())
    }
}

/// Streaming accumulation of the 1 s means.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct MotionMonitor {
    piece_ns: i64,
    dth: Vector3<f64>,
    dv: Vector3<f64>,
    pieces: usize,
    f_sum: Vector3<f64>,
    f_sum2: Vector3<f64>,
    w_sum: Vector3<f64>,
    w_sum2: Vector3<f64>,
}

const PIECE_NS: i64 = 1_000_000_000;

impl MotionMonitor {
    /// Adds one sample's increments over `interval_ns`.
    #[inline]
    pub(crate) fn push(&mut self, dtheta: &Vector3<f64>, dv: &Vector3<f64>, interval_ns: i64) {
        self.dth += dtheta;
        self.dv += dv;
        self.piece_ns += interval_ns;
        if self.piece_ns >= PIECE_NS {
            let t = self.piece_ns as f64 * 1e-9;
            let f = self.dv / t;
            let w = self.dth / t;
            self.f_sum += f;
            self.f_sum2 += f.component_mul(&f);
            self.w_sum += w;
            self.w_sum2 += w.component_mul(&w);
            self.pieces += 1;
            self.piece_ns = 0;
            self.dth = Vector3::zeros();
            self.dv = Vector3::zeros();
        }
    }

    /// The statistics so far (zero scatter with fewer than two pieces).
    pub(crate) fn statistics(&self) -> MotionStatistics {
        let n = self.pieces as f64;
        let var = |s: f64, s2: f64| {
            if self.pieces < 2 {
                0.0
            } else {
                ((s2 - s * s / n) / (n - 1.0)).max(0.0)
            }
        };
        let f_var: f64 = (0..3).map(|i| var(self.f_sum[i], self.f_sum2[i])).sum();
        let w_var: f64 = (0..3).map(|i| var(self.w_sum[i], self.w_sum2[i])).sum();
        MotionStatistics {
            specific_force_std_mps2: math::sqrt(f_var),
            rate_std_rad_s: math::sqrt(w_var),
            pieces: self.pieces,
        }
    }
}
