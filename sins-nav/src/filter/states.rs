//! The error state of the integration filter (docs/filter.md §8.1).

use nalgebra::{SMatrix, SVector};

/// The number of error states.
pub const STATES: usize = 25;

/// An error-state vector.
pub type StateVector = SVector<f64, STATES>;
/// An error-state covariance or transition matrix.
pub type StateMatrix = SMatrix<f64, STATES, STATES>;

/// The blocks of states, in order: three states each, but the last, the
/// GNSS time offset, is one.
///
/// The error state of the integration filter (docs/filter.md §8.1).
///
/// Twenty-five states, always in this order; the ones a configuration does not estimate are
/// *frozen*: decoupled, with unit variance, no dynamics, no process noise, and no column in any
/// measurement matrix, so that they never move and never influence the others.
///
/// | index | block | meaning | unit | axes |
/// |---|---|---|---|---|
/// | 0..3 | `δr` | position error (computed − true) | m | E, N, U |
/// | 3..6 | `δv` | velocity error | m/s | E, N, U |
/// | 6..9 | `φ` | attitude error, `C_b^{n̂} = (I − [φ×]) C_b^n` | rad | E, N, U |
/// | 9..12 | `b_g` | gyro bias left in the corrected rates | rad/s | R, F, U (body) |
/// | 12..15 | `b_a` | accelerometer bias left | m/s² | body |
/// | 15..18 | `s_g` | gyro scale-factor error left | 1 | body |
/// | 18..21 | `s_a` | accelerometer scale-factor error left | 1 | body |
/// | 21..24 | `δl` | GNSS lever-arm error (estimated − true) | m | body |
/// | 24 | `δτ` | GNSS time-offset error (estimated − true, docs/filter.md §8.21) | s | — |
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum StateBlock {
    /// Position error δr \[m\], navigation axes.
    Position,
    /// Velocity error δv \[m/s\], navigation axes.
    Velocity,
    /// Attitude error φ \[rad\], navigation axes.
    Attitude,
    /// Residual gyro bias \[rad/s\], body axes.
    GyroBias,
    /// Residual accelerometer bias \[m/s²\], body axes.
    AccelBias,
    /// Residual gyro scale-factor error \[1\], body axes.
    GyroScale,
    /// Residual accelerometer scale-factor error \[1\], body axes.
    AccelScale,
    /// Lever-arm error \[m\], body axes.
    LeverArm,
    /// GNSS time-offset error \[s\] (one state).
    TimeOffset,
}

impl StateBlock {
    /// Every block, in state order.
    pub const ALL: [StateBlock; 9] = [
        StateBlock::Position,
        StateBlock::Velocity,
        StateBlock::Attitude,
        StateBlock::GyroBias,
        StateBlock::AccelBias,
        StateBlock::GyroScale,
        StateBlock::AccelScale,
        StateBlock::LeverArm,
        StateBlock::TimeOffset,
    ];

    /// Index of the block's first state.
    #[inline]
    pub const fn offset(self) -> usize {
        3 * self as usize
    }

    /// The number of states in the block (3, or 1 for the time offset).
    #[inline]
    pub const fn dimension(self) -> usize {
        match self {
            StateBlock::TimeOffset => 1,
            _ => 3,
        }
    }

    /// True for the blocks resolved in navigation axes (the others are in body axes).
    #[inline]
    pub const fn is_navigation(self) -> bool {
        matches!(
            self,
            StateBlock::Position | StateBlock::Velocity | StateBlock::Attitude
        )
    }

    /// True for the per-axis scale-factor blocks (which change axes without a sign).
    #[inline]
    pub const fn is_scale(self) -> bool {
        matches!(self, StateBlock::GyroScale | StateBlock::AccelScale)
    }
}

/// Which blocks a filter estimates (the others are frozen; see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ActiveStates {
    mask: [bool; 9],
}

impl ActiveStates {
    /// The 15 core states: position, velocity, attitude, both biases.
    pub const fn core() -> Self {
        Self {
            mask: [true, true, true, true, true, false, false, false, false],
        }
    }

    /// The same set with the block switched on or off (position, velocity and attitude are
    /// always on).
    pub const fn with(mut self, block: StateBlock, on: bool) -> Self {
        let i = block as usize;
        self.mask[i] = on || i < 3;
        self
    }

    /// True when the block is estimated.
    #[inline]
    pub const fn contains(&self, block: StateBlock) -> bool {
        self.mask[block as usize]
    }

    /// True when state `index` is estimated.
    #[inline]
    pub const fn contains_state(&self, index: usize) -> bool {
        self.mask[index / 3]
    }

    /// The number of estimated states (15 to 25).
    pub fn count(&self) -> usize {
        StateBlock::ALL
            .iter()
            .filter(|b| self.contains(**b))
            .map(|b| b.dimension())
            .sum()
    }
}

impl Default for ActiveStates {
    /// The 15 core states.
    fn default() -> Self {
        Self::core()
    }
}
