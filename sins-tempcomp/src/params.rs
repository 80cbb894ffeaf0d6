//! Which parameters depend on temperature, and in which order a model evaluates them.
//!
//! Parameters are indexed as in [`sins_model::ImuModel::params`]: gyro `S` 0–2, `E` 3–8, `b`
//! 9–11; accelerometer `S` 12–14, `M` 15–20, `b` 21–23.

/// The 24 parameters' names, gyro then accelerometer.
pub const PARAM_NAMES: [&str; 24] = [
    "gyro S_x",
    "gyro S_y",
    "gyro S_z",
    "gyro E_xy",
    "gyro E_xz",
    "gyro E_yx",
    "gyro E_yz",
    "gyro E_zx",
    "gyro E_zy",
    "gyro b_x",
    "gyro b_y",
    "gyro b_z",
    "accel S_x",
    "accel S_y",
    "accel S_z",
    "accel M_xy",
    "accel M_xz",
    "accel M_yx",
    "accel M_yz",
    "accel M_zx",
    "accel M_zy",
    "accel b_x",
    "accel b_y",
    "accel b_z",
];

/// The sensor (gyro x, y, z = 0, 1, 2; accelerometer x, y, z = 3, 4, 5) each parameter belongs
/// to: scale and bias of axis `i`, and misalignment row `i`.
pub const PARAM_SENSOR: [u8; 24] = [
    0, 1, 2, 0, 0, 1, 1, 2, 2, 0, 1, 2, 3, 4, 5, 3, 3, 4, 4, 5, 5, 3, 4, 5,
];

/// The paper's layout (docs/temperature.md §3.1): gyro bias x, y, z; accelerometer bias x, y, z; accelerometer
/// scale factor x, y, z. The compensator has a fast path for exactly this layout.
pub const PAPER_LAYOUT: [usize; 9] = [9, 10, 11, 21, 22, 23, 12, 13, 14];

/// Every parameter, in `ImuModel::params` order (tabulate anything; slower general path).
pub const FULL_LAYOUT: [usize; 24] = [
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
];

/// The set of parameters that vary with temperature; the others are held at their mean over
/// the nodes (docs/temperature.md §3.1 \[D\]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ParameterSet(u32);

impl ParameterSet {
    /// The paper's choice (docs/temperature.md §3.1): gyro bias, accelerometer bias, accelerometer scale factor.
    pub const PAPER: Self = Self((0b111 << 9) | (0b111 << 12) | (0b111 << 21));
    /// Nothing varies (a constant model at the node means).
    pub const NONE: Self = Self(0);
    /// Everything varies.
    pub const ALL: Self = Self((1 << 24) - 1);

    /// The set plus parameter `index` (0–23).
    pub const fn with(self, index: usize) -> Self {
        Self(self.0 | (1 << index))
    }
    /// True when parameter `index` varies.
    pub const fn contains(self, index: usize) -> bool {
        index < 24 && self.0 & (1 << index) != 0
    }
}

impl Default for ParameterSet {
    fn default() -> Self {
        Self::PAPER
    }
}
