//! Shared fixtures of the sins-tempcomp tests: the docs/experiment.md §6.1 truth sensor and its node table.
#![allow(dead_code)]

use sins_model::reference::ThermalTruth;
use sins_model::{Celsius, TemperatureNode};
use sins_tempcomp::{CloseNodes, NodeTable, ParameterSet};

/// The docs/temperature.md §3.1 node temperatures (chamber + 12 °C self-heating).
pub const NODES_C: [f64; 6] = [-13.0, 2.0, 17.0, 32.0, 42.0, 52.0];

/// The node table of the docs/experiment.md §6.1 truth sensor (NL = 2), noise-free nodes.
pub fn truth_table() -> NodeTable {
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<TemperatureNode> = NODES_C
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Merge).unwrap()
}

/// The true paper-layout parameters at `t_c`: gyro bias (rad/s), accel bias (m/s²), accel scale.
pub fn truth_params(t_c: f64) -> [f64; 9] {
    let truth = ThermalTruth::new(2.0);
    let (g, a, s) = (
        truth.gyro_bias(t_c),
        truth.accel_bias(t_c),
        truth.accel_scale(t_c),
    );
    [g.x, g.y, g.z, a.x, a.y, a.z, s.x, s.y, s.z]
}

/// A deterministic pseudo-random sequence in [0, 1) (xorshift), for reproducible walks.
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Runs `compensator.compensate_batch` on triad slices and a temperature slice, writing into
/// `out` (gyro x, y, z, accel x, y, z) and `flags`. Allocates nothing.
pub fn run_batch<M: sins_tempcomp::ChunkKernel<9>>(
    compensator: &mut sins_tempcomp::ThermalCompensator<M, 9>,
    gyro: [&[M::Scalar]; 3],
    accel: [&[M::Scalar]; 3],
    temperature_c: &[M::Scalar],
    bias_weight: sins_tempcomp::BiasWeight<'_, M::Scalar>,
    out: &mut [Vec<M::Scalar>; 6],
    flags: &mut [sins_model::CompensationFlags],
) -> sins_tempcomp::Result<sins_model::CompensationFlags> {
    let input = sins_tempcomp::BatchInput {
        gyro,
        accel,
        temperature_c,
        bias_weight,
    };
    let [o0, o1, o2, o3, o4, o5] = out;
    let mut output = sins_tempcomp::BatchOutput {
        gyro: [o0, o1, o2],
        accel: [o3, o4, o5],
        flags,
    };
    compensator.compensate_batch(&input, &mut output)
}
