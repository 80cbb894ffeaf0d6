//! Pulse quantization of increments, with the fractional remainder carried to the next sample.
//!
//! A pulse-output sensor (RLG, I/F converter) emits whole pulses. If the remainder below one pulse
//! is carried, the cumulative pulse count never drifts from the cumulative input: after any
//! number of samples `|Σ input - Σ output| ≤ q/2` per axis, so the cumulative-sum mean of docs/calibration.md
//! §2.9.2 is exact to one pulse per window.
//!
//! ```
//! use nalgebra::Vector3;
//! use sins_model::PulseQuantizer;
//! let q = 1.0e-6; // rad per pulse
//! let mut quant = PulseQuantizer::new(Vector3::repeat(q))?;
//! let (counts, out) = quant.quantize(&Vector3::new(2.6e-6, -0.4e-6, 0.0));
//! assert_eq!(counts, [3, 0, 0]);
//! assert_eq!(out.x, 3.0 * q);
//! # Ok::<(), sins_model::Error>(())
//! ```

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::math;

/// Quantizes increments to whole pulses of weight `quantum` per axis, carrying the remainder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulseQuantizer {
    quantum: Vector3<f64>,
    /// The not-yet-emitted part of the input, in pulses, in `[-0.5, 0.5)`.
    remainder_pulses: Vector3<f64>,
}

impl PulseQuantizer {
    /// A quantizer with pulse weights `quantum` (output units per pulse, each finite and > 0).
    pub fn new(quantum: Vector3<f64>) -> Result<Self> {
        for &q in quantum.iter() {
            if !(q.is_finite() && q > 0.0) {
                return Err(Error::InvalidParameter {
                    name: "pulse weight",
                    value: q,
                    reason: "must be finite and positive",
                });
            }
        }
        Ok(Self {
            quantum,
            remainder_pulses: Vector3::zeros(),
        })
    }

    /// The pulse weights.
    pub fn quantum(&self) -> &Vector3<f64> {
        &self.quantum
    }

    /// The carried remainder in pulses, each in `[-0.5, 0.5]`.
    pub fn remainder_pulses(&self) -> &Vector3<f64> {
        &self.remainder_pulses
    }

    /// Quantizes one increment: returns the whole pulse counts and the quantized increment
    /// `counts * quantum`. A non-finite input yields a count of 0 for that axis and resets its
    /// remainder; the caller is expected to flag such samples before quantizing.
    pub fn quantize(&mut self, increment: &Vector3<f64>) -> ([i64; 3], Vector3<f64>) {
        let mut counts = [0i64; 3];
        let mut out = Vector3::zeros();
        for axis in 0..3 {
            let pulses = self.remainder_pulses[axis] + increment[axis] / self.quantum[axis];
            if !pulses.is_finite() {
                self.remainder_pulses[axis] = 0.0;
                continue;
            }
            let whole = math::floor(pulses + 0.5);
            self.remainder_pulses[axis] = pulses - whole;
            counts[axis] = whole as i64;
            out[axis] = whole * self.quantum[axis];
        }
        (counts, out)
    }
}
