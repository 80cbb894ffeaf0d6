//! A stationary detector on the IMU's own data, for zero-velocity and zero-angular-rate updates
//! (docs/filter.md §8.16).
//!
//! Over a sliding window of the last `W` samples (`window_s` long) the platform is taken **at
//! rest** when
//!
//! * the specific force hardly varies: `√(mean ‖f_k − f̄‖²) ≤ accel_std_mps2`,
//! * the angular rate hardly varies: `√(mean ‖ω_k − ω̄‖²) ≤ gyro_std_rad_s`,
//! * the mean angular rate is small: `‖ω̄‖ ≤ max_mean_rate_rad_s` (a steady turn is not rest;
//!   the bound leaves room for a consumer gyro's bias of a few hundred °/h),
//! * the mean specific force is gravity's: `| ‖f̄‖ − g | ≤ max_gravity_error_mps2`.
//!
//! This is the variance form of the stance-hypothesis detectors of Skog et al. (2010), with the
//! gyro judged by its variation about the window mean instead of its magnitude, so that a large
//! uncompensated bias does not hide rest. A vehicle cruising on a perfectly smooth road is
//! indistinguishable from rest by an IMU alone: the integration applies the updates only when
//! its own speed is also near zero.
//!
//! Nothing is allocated: the window is a fixed ring of at most [`MAX_WINDOW`] samples, its sums
//! kept running and recomputed exactly once per window length.

use nalgebra::Vector3;
use sins_model::units::DEG;
use sins_model::{IncrementSample, math};

/// The longest window in samples.
pub const MAX_WINDOW: usize = 1024;

/// The detector's thresholds (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationaryConfig {
    /// The window's length \[s\].
    pub window_s: f64,
    /// Largest variation of the specific force \[m/s²\].
    pub accel_std_mps2: f64,
    /// Largest variation of the angular rate \[rad/s\].
    pub gyro_std_rad_s: f64,
    /// Largest mean angular rate \[rad/s\].
    pub max_mean_rate_rad_s: f64,
    /// Largest difference of the mean specific force's magnitude from gravity \[m/s²\].
    pub max_gravity_error_mps2: f64,
}

impl Default for StationaryConfig {
    /// A 0.5 s window, 0.1 m/s², 0.3 °/s, a mean rate up to 2 °/s, gravity within 0.5 m/s²
    /// (a consumer IMU held still on the ground shows 0.01–0.06 m/s² and 0.03–0.17 °/s; walking
    /// 0.8 m/s² and 10 °/s).
    fn default() -> Self {
        Self {
            window_s: 0.5,
            accel_std_mps2: 0.1,
            gyro_std_rad_s: 0.3 * DEG,
            max_mean_rate_rad_s: 2.0 * DEG,
            max_gravity_error_mps2: 0.5,
        }
    }
}

/// The window's statistics when it is full.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowStatistics {
    /// The first and the last sample's time \[ns\].
    pub start_ns: i64,
    /// See [`Self::start_ns`].
    pub end_ns: i64,
    /// Mean specific force \[m/s²\] and angular rate \[rad/s\], body axes of the samples.
    pub mean_force: Vector3<f64>,
    /// See [`Self::mean_force`].
    pub mean_rate: Vector3<f64>,
    /// `√(mean ‖f_k − f̄‖²)` \[m/s²\].
    pub force_std: f64,
    /// `√(mean ‖ω_k − ω̄‖²)` \[rad/s\].
    pub rate_std: f64,
    /// True when every threshold holds.
    pub at_rest: bool,
}

/// The stationary detector (see the module docs).
#[derive(Clone, Debug)]
pub struct StationaryDetector {
    config: StationaryConfig,
    gravity_mps2: f64,
    window: usize,
    ring: [(i64, Vector3<f64>, Vector3<f64>); MAX_WINDOW],
    len: usize,
    head: usize,
    sums: [Vector3<f64>; 2],
    squares: [f64; 2],
    since_exact: usize,
}

impl StationaryDetector {
    /// A detector for samples `nominal_interval_ns` apart, with local gravity `gravity_mps2`.
    /// The window holds `window_s / interval` samples, at least 2 and at most [`MAX_WINDOW`].
    pub fn new(config: StationaryConfig, nominal_interval_ns: i64, gravity_mps2: f64) -> Self {
        let samples = config.window_s / (nominal_interval_ns.max(1) as f64 * 1e-9);
        let window = if samples.is_finite() {
            (math::round(samples) as usize).clamp(2, MAX_WINDOW)
        } else {
            MAX_WINDOW
        };
        Self {
            config,
            gravity_mps2,
            window,
            ring: [(0, Vector3::zeros(), Vector3::zeros()); MAX_WINDOW],
            len: 0,
            head: 0,
            sums: [Vector3::zeros(); 2],
            squares: [0.0; 2],
            since_exact: 0,
        }
    }

    /// The window's length in samples.
    pub fn window(&self) -> usize {
        self.window
    }

    /// Forgets the window (after a gap).
    pub fn reset(&mut self) {
        self.len = 0;
        self.head = 0;
        self.sums = [Vector3::zeros(); 2];
        self.squares = [0.0; 2];
        self.since_exact = 0;
    }

    /// Adds a sample; the window's statistics once it is full. A sample with a non-finite
    /// value or a non-positive interval empties the window.
    pub fn push(&mut self, sample: &IncrementSample) -> Option<WindowStatistics> {
        let dt = sample.interval_s();
        if !(dt > 0.0) || !sample.is_finite() {
            self.reset();
            return None;
        }
        let (f, w) = (sample.accel / dt, sample.gyro / dt);
        if self.len == self.window {
            let (_, of, ow) = self.ring[self.head];
            self.sums[0] -= of;
            self.sums[1] -= ow;
            self.squares[0] -= of.norm_squared();
            self.squares[1] -= ow.norm_squared();
        } else {
            self.len += 1;
        }
        self.ring[self.head] = (sample.time_ns, f, w);
        self.head = (self.head + 1) % self.window;
        self.sums[0] += f;
        self.sums[1] += w;
        self.squares[0] += f.norm_squared();
        self.squares[1] += w.norm_squared();
        self.since_exact += 1;
        if self.since_exact >= self.window {
            self.resum();
        }
        (self.len == self.window).then(|| self.statistics())
    }

    /// The sums recomputed from the ring (no drift from the running updates).
    fn resum(&mut self) {
        self.sums = [Vector3::zeros(); 2];
        self.squares = [0.0; 2];
        for &(_, f, w) in &self.ring[..self.len] {
            self.sums[0] += f;
            self.sums[1] += w;
            self.squares[0] += f.norm_squared();
            self.squares[1] += w.norm_squared();
        }
        self.since_exact = 0;
    }

    fn statistics(&self) -> WindowStatistics {
        let n = self.len as f64;
        let mf = self.sums[0] / n;
        let mw = self.sums[1] / n;
        let force_std = math::sqrt((self.squares[0] / n - mf.norm_squared()).max(0.0));
        let rate_std = math::sqrt((self.squares[1] / n - mw.norm_squared()).max(0.0));
        let c = &self.config;
        let at_rest = force_std <= c.accel_std_mps2
            && rate_std <= c.gyro_std_rad_s
            && mw.norm() <= c.max_mean_rate_rad_s
            && (mf.norm() - self.gravity_mps2).abs() <= c.max_gravity_error_mps2;
        // The oldest sample is at `head` once the ring is full.
        let start_ns = self.ring[self.head % self.window].0;
        let newest = (self.head + self.window - 1) % self.window;
        WindowStatistics {
            start_ns,
            end_ns: self.ring[newest].0,
            mean_force: mf,
            mean_rate: mw,
            force_std,
            rate_std,
            at_rest,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: i64, f: Vector3<f64>, w: Vector3<f64>) -> IncrementSample {
        let dt = 0.01;
        IncrementSample::new(
            k * 10_000_000,
            10_000_000,
            w * dt,
            f * dt,
            Default::default(),
        )
    }

    #[test]
    fn rest_and_motion_are_told_apart() {
        let config = StationaryConfig::default();
        let mut d = StationaryDetector::new(config, 10_000_000, 9.8);
        assert_eq!(d.window(), 50);
        let mut last = None;
        for k in 0..60 {
            // At rest with a 0.25 °/s gyro bias and a little noise.
            let wobble = if k % 2 == 0 { 0.01 } else { -0.01 };
            let f = Vector3::new(wobble, 0.0, 9.8);
            let w = Vector3::new(0.25_f64.to_radians(), 0.0, 0.0);
            last = d.push(&sample(k, f, w));
        }
        let s = last.unwrap();
        assert!(s.at_rest, "{s:?}");
        assert!((s.force_std - 0.01).abs() < 1e-9);
        assert_eq!((s.start_ns, s.end_ns), (10 * 10_000_000, 59 * 10_000_000));
        // A steady turn is not rest; nor is a shaking platform.
        let mut turn = StationaryDetector::new(config, 10_000_000, 9.8);
        let mut shake = StationaryDetector::new(config, 10_000_000, 9.8);
        let (mut a, mut b) = (None, None);
        for k in 0..60 {
            a = turn.push(&sample(
                k,
                Vector3::new(0.0, 0.0, 9.8),
                Vector3::new(0.0, 0.0, 0.1),
            ));
            let f = Vector3::new(if k % 2 == 0 { 0.5 } else { -0.5 }, 0.0, 9.8);
            b = shake.push(&sample(k, f, Vector3::zeros()));
        }
        assert!(!a.unwrap().at_rest && !b.unwrap().at_rest);
        // A NaN empties the window.
        let bad = IncrementSample::new(
            61 * 10_000_000,
            10_000_000,
            Vector3::repeat(f64::NAN),
            Vector3::zeros(),
            Default::default(),
        );
        assert!(d.push(&bad).is_none());
        assert!(
            d.push(&sample(62, Vector3::new(0.0, 0.0, 9.8), Vector3::zeros()))
                .is_none()
        );
    }
}
