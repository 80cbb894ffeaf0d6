//! Seeded, realistic benchmark inputs.

/// A structure-of-arrays workload of raw increments at 100 Hz from a warming IMU.
#[derive(Clone, Debug)]
pub struct Workload {
    /// Angle increments x, y, z \[rad\].
    pub gyro: [Vec<f64>; 3],
    /// Velocity increments x, y, z \[m/s\].
    pub accel: [Vec<f64>; 3],
    /// IMU temperature \[°C\]: `20 + 12 (1 − e^{−t/1200 s})` plus 0.05 °C of sensor noise.
    pub temperature_c: Vec<f64>,
    /// The interval \[s\].
    pub dt_s: f64,
}

impl Workload {
    /// `n` samples, reproducible from `seed`, starting `start_s` seconds after power-on.
    pub fn new(n: usize, seed: u64, start_s: f64) -> Self {
        let mut state = seed | 1;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let dt = 0.01;
        let mut w = Self {
            gyro: Default::default(),
            accel: Default::default(),
            temperature_c: Vec::with_capacity(n),
            dt_s: dt,
        };
        for k in 0..n {
            let t = start_s + k as f64 * dt;
            w.temperature_c
                .push(20.0 + 12.0 * (1.0 - (-t / 1200.0).exp()) + 0.05 * next());
            for i in 0..3 {
                w.gyro[i].push(1e-3 * next());
                w.accel[i].push(0.01 * next() + if i == 2 { 0.098 } else { 0.0 });
            }
        }
        w
    }

    /// The same workload rounded to `f32`.
    pub fn to_f32(&self) -> ([Vec<f32>; 3], [Vec<f32>; 3], Vec<f32>) {
        let f = |v: &Vec<f64>| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        (
            self.gyro.each_ref().map(f),
            self.accel.each_ref().map(f),
            f(&self.temperature_c),
        )
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.temperature_c.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.temperature_c.is_empty()
    }
}
