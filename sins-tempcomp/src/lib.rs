//! # sins-tempcomp
//!
//! Temperature compensation of gyro bias, accelerometer bias and accelerometer scale factor by
//! **piecewise-linear interpolation** in the table of calibration temperatures (docs/temperature.md §3, the
//! paper's eqs. 9–10), on a real-time path cheap enough for every sample of a POS, with the
//! paper's baselines (linear fit, polynomial least squares, RBF network) and one model beyond it
//! (monotone cubic Hermite, PCHIP), all behind one trait.
//!
//! ## Conventions
//!
//! * **Temperatures** are sensor readings in °C: the node temperatures are the mean sensor
//!   temperatures of each calibration point (docs/temperature.md §3.1), so the uncalibrated sensor's offset
//!   cancels. One IMU temperature, or one per sensor, per sample.
//! * **Parameters** are indexed as in [`sins_model::ImuModel::params`]: gyro `S` 0–2, `E` 3–8,
//!   `b` 9–11, accelerometer `S` 12–14, `M` 15–20, `b` 21–23, in SI output units. The paper's
//!   layout tabulates 9 of them ([`PAPER_LAYOUT`]); the others are held at their node mean.
//! * **Error model** (docs/error-model.md §1): `y = S(I+E)x + b`; compensation of increments
//!   `Δx̂ = K⁻¹(ΔN − b Δt)` (docs/temperature.md §3.5). Body axes are whatever the calibration used (RFU in
//!   the paper); quaternions do not appear here.
//! * **Out of range** ([`OutOfRange`]): `Clamp`, `Extrapolate`, or by default
//!   `ExtrapolateLimited { margin_c: 5.0 }`, always flagged.
//!
//! ## Real-time path
//!
//! [`ThermalCompensator`] implements [`sins_model::Compensator`]: `&mut self` (the cached table
//! segment), no allocation, no panic, no `dyn`; flags for an out-of-range, NaN or missing
//! temperature and for non-finite input, whose output is then NaN. A batch entry point over
//! structure-of-arrays slices runs in `f64` (bit-identical to the per-sample path) and `f32`;
//! [`sins_model::Compensator::compensate_block`] runs a slice of samples as they come through
//! it, bit-identical too (docs/temperature.md §3.5.4).
//!
//! ```
//! use sins_model::reference::ThermalTruth;
//! use sins_model::{Celsius, Compensator, IncrementSample, SensorModel, SensorTemperature, TemperatureNode};
//! use sins_tempcomp::{CloseNodes, NodeTable, OutOfRange, ParameterSet, PiecewiseLinear, ThermalCompensator, PAPER_LAYOUT};
//!
//! // Nodes at the docs/temperature.md §3.1 sensor temperatures, from the docs/experiment.md §6.1 truth sensor.
//! let truth = ThermalTruth::new(2.0);
//! let nodes: Vec<TemperatureNode> = [-13.0, 2.0, 17.0, 32.0, 42.0, 52.0]
//!     .iter()
//!     .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
//!     .collect();
//! let table = NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Merge)?;
//! let pwl = PiecewiseLinear::new(&table, &PAPER_LAYOUT)?;
//! let mut comp = ThermalCompensator::new(pwl, OutOfRange::default())?;
//!
//! let at_node = SensorTemperature::Imu(Celsius(32.0));
//! let ideal = IncrementSample::new(10_000_000, 10_000_000, [0.0, 7.3e-7, 4.7e-7].into(), [0.0, 0.0, 0.098].into(), at_node);
//! let raw = truth.forward(&ideal);
//! let out = comp.compensate(&raw);
//! assert!(out.flags.is_empty());
//! assert!((out.sample.accel - ideal.accel).norm() < 1e-15); // exact at a node
//! # Ok::<(), sins_tempcomp::Error>(())
//! ```
//!
//! ## The parts
//!
//! | part | items | docs |
//! |---|---|---|
//! | the node table | [`NodeTable`], [`CloseNodes`], [`ParameterSet`], [`MAX_NODES`], [`MIN_NODE_SPACING_C`], [`PARAM_NAMES`], [`PARAM_SENSOR`], [`PAPER_LAYOUT`], [`FULL_LAYOUT`] | temperature.md §3.1, §3.2 |
//! | the models | [`PiecewiseLinear`], [`LinearFit`], [`PolynomialFit`], [`RbfNetwork`], [`Pchip`], [`AnyModel`], [`ModelSpec`], [`TemperatureModel`], [`ModelVisitor`], [`ModelBasis`], [`ModelInfo`], [`LocalPolynomial`], [`UpperPiece`], [`MAX_DEGREE`], [`DEFAULT_RIDGE`] | §3.3, §3.4 |
//! | segments and ranges | [`Breakpoints`], [`SegmentCursor`], [`OutOfRange`], [`RangeGuard`] | §3.3 |
//! | the real-time compensator | [`ThermalCompensator`], [`MAX_INTERVAL_S`], [`Real`] (f64 or f32) | §3.5 |
//! | the batch path | [`BatchInput`], [`BatchOutput`], [`BatchScratch`], [`BiasWeight`], [`BatchLoops`], [`ChunkKernel`], [`CHUNK`] | §3.5 |
//! | blocks of samples as they come | [`sins_model::Compensator::compensate_block`] through the batch, [`BLOCK_STAGE`] | §3.5.4 |
//! | the kernel's arithmetic (fused multiply-add where the CPU has it) | [`Arithmetic`], [`FUSED_DIFFERENCE_ULPS`] | §3.5.2 |
//! | the model comparison (`std`) | [`comparison`] | §3.4 |
//! | errors | [`Error`], [`Result`] | — |
//!
//! ## `no_std`
//!
//! Without default features the crate is `no_std` with `alloc`: the table and the models are
//! fixed-capacity ([`MAX_NODES`] = 16 nodes) and never allocate after construction; fitting
//! the polynomial (faer QR) and RBF (faer LU) models allocates once while building them.

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

mod any;
mod arithmetic;
mod batch;
mod block;
#[cfg(feature = "std")]
pub mod comparison;
mod compensator;
mod error;
mod linear;
mod model;
mod params;
mod pchip;
mod poly;
mod pwl;
mod range;
mod rbf;
mod real;
mod segments;
mod table;

pub use any::{AnyModel, ModelSpec};
pub use arithmetic::{Arithmetic, FUSED_DIFFERENCE_ULPS};
pub use batch::{BatchInput, BatchLoops, BatchOutput, BatchScratch, BiasWeight};
pub use block::BLOCK_STAGE;
pub use compensator::{MAX_INTERVAL_S, ThermalCompensator};
pub use error::{Error, Result};
pub use linear::LinearFit;
pub use model::{
    CHUNK, ChunkKernel, LocalPolynomial, MAX_DEGREE, ModelBasis, ModelInfo, ModelVisitor,
    TemperatureModel, UpperPiece, valid_interval,
};
pub use params::{FULL_LAYOUT, PAPER_LAYOUT, PARAM_NAMES, PARAM_SENSOR, ParameterSet};
pub use pchip::Pchip;
pub use poly::PolynomialFit;
pub use pwl::PiecewiseLinear;
pub use range::{OutOfRange, RangeGuard};
pub use rbf::{DEFAULT_RIDGE, RbfNetwork};
pub use real::Real;
pub use segments::{Breakpoints, SegmentCursor};
pub use table::{CloseNodes, MAX_NODES, MIN_NODE_SPACING_C, NodeTable};
