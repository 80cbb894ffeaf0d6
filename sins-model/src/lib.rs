//! # sins-model
//!
//! The vocabulary every `sins` crate speaks: conventions, units, IMU samples, rotations, the
//! scale-factor / misalignment / bias error model of a sensor triad, and the two traits through
//! which calibration, temperature compensation and navigation are composed.
//!
//! ## Conventions
//!
//! **Local-level frames.** Two conventions are supported everywhere at the API; internally the
//! workspace works in ENU/RFU (docs/navigation.md §4.1):
//!
//! | convention | navigation axes `n` | body axes `b` | gravity `g^n` |
//! |---|---|---|---|
//! | [`EnuRfu`] (default) | x East, y North, z Up | x Right, y Forward, z Up | `[0, 0, -γ]` |
//! | [`NedFrd`] | x North, y East, z Down | x Forward, y Right, z Down | `[0, 0, +γ]` |
//!
//! They convert with the involutory `P = [[0,1,0],[1,0,0],[0,0,-1]]`: `v^NED = P v^ENU`,
//! `v^FRD = P v^RFU`, `C_FRD^NED = P C_RFU^ENU P` (module [`convention`]; exact in floating
//! point).
//!
//! **Direction cosines.** `C_a^b` maps coordinates in frame `a` to frame `b`: `v^b = C_a^b v^a`.
//! The attitude is `C_b^n`. `[v×]` is the skew matrix with `[v×] u = v × u`.
//!
//! **Euler angles** ([`EulerAngles`]): heading ψ clockwise from North, pitch ϑ nose-up, roll γ
//! right-side-down; the same three numbers in both conventions:
//! * ENU/RFU: `C_b^n = R_z(-ψ) R_x(ϑ) R_y(γ)`;
//! * NED/FRD: `C_b^n = R_z(ψ) R_y(ϑ) R_x(γ)`;
//!
//! with `R_x`, `R_y`, `R_z` the right-handed elementary rotations. PSINS' yaw is `-ψ`.
//!
//! **Quaternions** are Hamilton, scalar first, `q = q_b^n = [w, x, y, z]` with
//! `v^n = q ⊗ v^b ⊗ q*`; `q(φ) = [cos(|φ|/2), sin(|φ|/2) φ/|φ|]` for a rotation vector φ, with
//! the Taylor series at small angles (module [`rotation`]). They are stored in nalgebra's
//! [`UnitQuaternion`](nalgebra::UnitQuaternion), whose `new(w, i, j, k)` is scalar first.
//!
//! **Units.** SI inside: rad, rad/s, m/s, m/s², s, m. Customary units appear only at the API edge
//! and in reports, with the unit in the name (`bias_deg_per_h`, `lat_deg`); see [`units`]
//! (1 deg/h = π/180/3600 rad/s, 1 µg = 9.80665e-6 m/s² with standard gravity, 1 ppm = 1e-6,
//! 1″ = π/648000 rad, 1 nmi = 1852 m).
//!
//! **Time** is integer nanoseconds (`i64`): a sample's `time_ns` is the end of its interval and
//! `interval_ns` its length, so `dt` comes from a difference of integers, never from a running
//! `f64` sum. **Temperatures** are [`Celsius`] (absolute) and [`TemperatureDelta`] (differences).
//!
//! **Earth.** WGS-84 constants and normal gravity (Somigliana with height terms by default, or
//! the GRS80 series) are in [`earth`].
//!
//! ## The error model (docs/error-model.md §1)
//!
//! Each triad is `y = S (I + E) x + b = K x + b` ([`TriadModel`]); an [`ImuModel`] is a gyro
//! triad plus an accelerometer triad, 24 parameters. For increments the bias integrates,
//! `ΔN = K Δθ + b Δt`, and compensation is `Δθ̂ = K⁻¹ (ΔN - b Δt)`.
//!
//! ```
//! use nalgebra::Vector3;
//! use sins_model::{ImuModel, IncrementSample, SensorModel, SensorTemperature, TriadModel};
//! use sins_model::units::{DEG_PER_H, MICRO_G};
//! let gyro = TriadModel::ideal().with_bias(Vector3::new(0.01, -0.008, 0.012) * DEG_PER_H)?;
//! let accel = TriadModel::ideal().with_bias(Vector3::new(50.0, -40.0, 60.0) * MICRO_G)?;
//! let imu = ImuModel::new(gyro, accel);
//! let truth = IncrementSample::new(
//!     10_000_000, 10_000_000,                 // ends at 10 ms, lasts 10 ms
//!     Vector3::new(0.0, 7.3e-7, 4.7e-7),      // Δθ \[rad\]
//!     Vector3::new(0.0, 0.0, 0.098),          // Δv [m/s]
//!     SensorTemperature::Unknown,
//! );
//! let raw = imu.forward(&truth);
//! let back = imu.inverse(&raw);
//! assert!((back.accel - truth.accel).norm() < 1e-17);
//! # Ok::<(), sins_model::Error>(())
//! ```
//!
//! ## Traits
//!
//! * [`SensorModel`]: forward (truth -> measured) and inverse (measured -> truth).
//! * [`Compensator`]: the real-time step, raw sample + temperature -> compensated sample +
//!   [`CompensationFlags`]; no allocation, no panic, no `dyn`. [`Corrected`] follows one with a
//!   residual-error correction (an alignment's or a filter's bias estimates).
//! * [`Mechanization`]: compensated increments in a typed body frame ([`BodySample`]) ->
//!   navigation state, with a [`NavStep`] and [`NavFlags`] saying what happened to each sample.
//!
//! ## The parts
//!
//! | part | items |
//! |---|---|
//! | samples and their streaming contract | [`ImuSample`], [`IncrementSample`], [`RateSample`], [`SensorTemperature`], [`BodySample`], [`Increments`], [`Rates`], [`SampleKind`] |
//! | frames and conventions | [`frames`] (typed vectors and rotations), [`convention`] ([`EnuRfu`], [`NedFrd`], [`LocalLevel`], the exact permutations), [`rotation`], [`EulerAngles`] |
//! | the error model | [`TriadModel`], [`ImuModel`], [`TriadRepr`], [`Corrected`], [`Inverse`], [`PulseQuantizer`], [`TemperatureNode`], [`Celsius`], [`TemperatureDelta`] |
//! | traits of the real-time path | [`SensorModel`], [`Compensator`], [`Compensated`], [`CompensationFlags`], [`Mechanization`], [`NavStep`], [`NavFlags`] |
//! | the Earth and units | [`earth`], [`units`], [`math`], [`mod@reference`] (the reference models of the worked example, docs/calibration.md §2.10) |
//! | simulation and tests | `noise` (`sim`), `proptest_support` (`proptest-support`), [`display`] |
//! | errors | [`Error`], [`Result`] |
//!
//! ## Features
//!
//! | feature | default | what it adds |
//! |---|---|---|
//! | `std` | yes | `std::error::Error` (the file formats are in the `sins-io` crate) |
//! | `sim` | no | seeded noise ([`noise`]: ARW, VRW, Gauss-Markov, random walks) |
//! | `proptest-support` | no | strategies bounded to physical magnitudes and conformance suites |
//!
//! Without default features the crate is `no_std` (math through `libm`).

#![cfg_attr(not(feature = "std"), no_std)]

mod body_sample;
pub mod convention;
mod correction;
pub mod display;
pub mod earth;
mod error;
mod euler;
mod flags;
pub mod frames;
mod imu_model;
mod local_level;
pub mod math;
mod node;
#[cfg(feature = "sim")]
pub mod noise;
#[cfg(feature = "proptest-support")]
pub mod proptest_support;
mod quantizer;
pub mod reference;
pub mod rotation;
mod sample;
mod temperature;
mod traits;
mod triad;
pub mod units;

pub use body_sample::BodySample;
pub use correction::{Corrected, Inverse};
pub use error::{Error, Result};
pub use euler::EulerAngles;
pub use flags::{CompensationFlags, NavFlags};
pub use imu_model::{ImuModel, TriadRepr};
pub use local_level::{EnuRfu, LocalLevel, NedFrd};
pub use node::{NODE_TABLE_SCHEMA_VERSION, TemperatureNode};
pub use quantizer::PulseQuantizer;
pub use sample::{
    ImuSample, IncrementSample, Increments, RateSample, Rates, SampleKind, SensorTemperature,
};
pub use temperature::{Celsius, TemperatureDelta};
pub use traits::{Compensated, Compensator, Mechanization, NavStep, SensorModel};
pub use triad::{OFF_DIAGONAL, TRIAD_PARAM_NAMES, TriadModel};
