//! Blocks of samples as they come (array of structures) through the batch path: what
//! [`sins_model::Compensator::compensate_block`] does for a [`ThermalCompensator`].
//!
//! A block is staged [`BLOCK_STAGE`] samples at a time: the triads, the IMU temperature and the bias
//! weight `K::bias_weight(Δt)` of each sample are copied into structure-of-arrays buffers on the
//! stack, the batch compensates them ([`ThermalCompensator::compensate_batch`], bit-identical
//! to the per-sample path), and each output is written back with the raw sample's time and
//! temperature. A sample the batch does not take (a missing or per-sensor temperature) goes
//! through the per-sample path in its place; the interval test of the per-sample path is
//! applied to every sample (for rates the batch's bias weight is 1, so the batch alone would
//! not see a bad interval). The result is therefore, sample for sample, what
//! [`sins_model::Compensator::compensate`] gives: the same bits, the same flags (a NaN output is
//! NaN on both paths; Rust leaves a NaN's sign and payload unspecified, docs/temperature.md
//! §3.5.4).

use nalgebra::Vector3;
use sins_model::{
    Celsius, Compensated, CompensationFlags, Compensator, ImuSample, SampleKind, SensorTemperature,
};

use crate::batch::{BatchInput, BatchOutput, BiasWeight};
use crate::compensator::{ThermalCompensator, interval_ok};
use crate::model::ChunkKernel;

/// Samples staged at a time: the buffers take `14 × 8 × BLOCK_STAGE` bytes of stack (7 KiB), and
/// the batch's set-up per call is spread over this many samples.
pub const BLOCK_STAGE: usize = 64;

// A stage's samples are marked in the bits of a `u64`.
const _: () = assert!(BLOCK_STAGE <= 64);

impl<M: ChunkKernel<P, Scalar = f64>, const P: usize> ThermalCompensator<M, P> {
    /// [`sins_model::Compensator::compensate_block`] through the batch path (see the module
    /// docs).
    pub(crate) fn compensate_staged<K: SampleKind, R: AsRef<ImuSample<K>>>(
        &mut self,
        raw: &[R],
        out: &mut [Compensated<K>],
    ) -> usize {
        let n = raw.len().min(out.len());
        for (raw, out) in raw[..n]
            .chunks(BLOCK_STAGE)
            .zip(out[..n].chunks_mut(BLOCK_STAGE))
        {
            self.stage(raw, out);
        }
        n
    }

    /// One stage of at most [`BLOCK_STAGE`] samples, `raw` and `out` the same length.
    fn stage<K: SampleKind, R: AsRef<ImuSample<K>>>(
        &mut self,
        raw: &[R],
        out: &mut [Compensated<K>],
    ) {
        let len = raw.len();
        // gyro x, y, z, accel x, y, z, temperature, bias weight.
        let mut input = [[0.0f64; BLOCK_STAGE]; 8];
        // Samples the batch does not take, and samples with a bad interval, one bit each.
        let (mut own_path, mut bad_interval) = (0u64, 0u64);
        let mut good_temperature = None;
        for (i, raw) in raw.iter().enumerate() {
            let s = raw.as_ref();
            for axis in 0..3 {
                input[axis][i] = s.gyro[axis];
                input[3 + axis][i] = s.accel[axis];
            }
            input[7][i] = K::bias_weight(s.interval_s());
            bad_interval |= u64::from(!interval_ok(s.interval_ns)) << i;
            match s.temperature {
                SensorTemperature::Imu(Celsius(t)) => {
                    input[6][i] = t;
                    good_temperature = good_temperature.or(Some(t));
                }
                _ => own_path |= 1 << i,
            }
        }
        let Some(filler) = good_temperature else {
            return self.stage_by_sample(raw, out);
        };
        // A sample left to the per-sample path gets a temperature of its stage in the batch,
        // so that it does not break a fused run; its batch output is not used.
        for (i, t) in input[6][..len].iter_mut().enumerate() {
            if own_path & (1 << i) != 0 {
                *t = filler;
            }
        }
        let mut output = [[0.0f64; BLOCK_STAGE]; 6];
        let mut flags = [CompensationFlags::empty(); BLOCK_STAGE];
        let [gx, gy, gz, ax, ay, az, t_c, w] = &input;
        let batch_in = BatchInput {
            gyro: [&gx[..len], &gy[..len], &gz[..len]],
            accel: [&ax[..len], &ay[..len], &az[..len]],
            temperature_c: &t_c[..len],
            bias_weight: BiasWeight::PerSample(&w[..len]),
        };
        let [ogx, ogy, ogz, oax, oay, oaz] = &mut output;
        let mut batch_out = BatchOutput {
            gyro: [&mut ogx[..len], &mut ogy[..len], &mut ogz[..len]],
            accel: [&mut oax[..len], &mut oay[..len], &mut oaz[..len]],
            flags: &mut flags[..len],
        };
        if self.compensate_batch(&batch_in, &mut batch_out).is_err() {
            // Not reachable (every slice has the stage's length); never a wrong number anyway.
            return self.stage_by_sample(raw, out);
        }
        for (i, (raw, out)) in raw.iter().zip(out.iter_mut()).enumerate() {
            let s = raw.as_ref();
            if own_path & (1 << i) != 0 {
                *out = self.compensate(s);
                continue;
            }
            let mut f = flags[i];
            f.set_if(
                CompensationFlags::BAD_INTERVAL,
                bad_interval & (1 << i) != 0,
            );
            *out = Compensated {
                sample: s.with_values(
                    Vector3::new(output[0][i], output[1][i], output[2][i]),
                    Vector3::new(output[3][i], output[4][i], output[5][i]),
                ),
                flags: f,
            };
        }
    }

    /// A stage sample by sample.
    fn stage_by_sample<K: SampleKind, R: AsRef<ImuSample<K>>>(
        &mut self,
        raw: &[R],
        out: &mut [Compensated<K>],
    ) {
        for (raw, out) in raw.iter().zip(out.iter_mut()) {
            *out = self.compensate(raw.as_ref());
        }
    }
}
