//! The covariance's health, checked after every propagation, update and reset (docs/filter.md

use super::states::{STATES, StateMatrix};

/// Where a covariance failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CovarianceStage {
    /// After a time propagation.
    Propagation,
    /// After a measurement update.
    Update,
    /// After a reset or the addition of a gap's uncertainty.
    Reset,
    /// In the smoother's backward pass.
    Smoothing,
}

impl CovarianceStage {
    /// A word for messages.
    pub const fn name(self) -> &'static str {
        match self {
            CovarianceStage::Propagation => "propagation",
            CovarianceStage::Update => "update",
            CovarianceStage::Reset => "reset",
            CovarianceStage::Smoothing => "smoothing",
        }
    }
}

/// The first failure of a filter's covariance.
///
/// The covariance's health, checked after every propagation, update and reset (docs/filter.md
/// §8.15).
///
/// A covariance is accepted when every entry is finite, every diagonal entry is positive, and
/// every off-diagonal entry satisfies `|P_ij| ≤ (1 + 1e-6) √(P_ii P_jj)` (a necessary condition
/// of positive semi-definiteness that costs one pass). A covariance that fails is never turned
/// into sigmas: the filter stops estimating, says when, and every later measurement is refused
/// with [`crate::Error::CovarianceInvalid`] (a `0.0` sigma must never stand for a broken `P`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CovarianceFailure {
    /// The filter's time \[ns\].
    pub time_ns: i64,
    /// What had just been done.
    pub stage: CovarianceStage,
    /// The first offending state index.
    pub state: usize,
}

/// The first state whose row breaks the rules of the module docs, if any.
pub(crate) fn first_invalid_state(p: &StateMatrix) -> Option<usize> {
    for i in 0..STATES {
        let d = p[(i, i)];
        if !(d.is_finite() && d > 0.0) {
            return Some(i);
        }
    }
    for i in 0..STATES {
        for j in 0..i {
            let v = p[(i, j)];
            let bound = sins_model::math::sqrt(p[(i, i)] * p[(j, j)]) * (1.0 + 1e-6);
            if !(v.is_finite() && v.abs() <= bound) {
                return Some(i);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn broken_covariances_are_found() {
        let mut p = StateMatrix::identity();
        assert_eq!(first_invalid_state(&p), None);
        p[(4, 4)] = 0.0;
        assert_eq!(first_invalid_state(&p), Some(4));
        p[(4, 4)] = 1.0;
        p[(7, 2)] = f64::NAN;
        assert_eq!(first_invalid_state(&p), Some(7));
        p[(7, 2)] = 1.5;
        assert_eq!(first_invalid_state(&p), Some(7));
        p[(7, 2)] = 0.9;
        p[(3, 3)] = f64::INFINITY;
        assert_eq!(first_invalid_state(&p), Some(3));
    }
}
