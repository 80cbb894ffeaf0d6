//! Naive baselines: what a straightforward implementation does, for the benchmarks' ratios.

use nalgebra::{Matrix3, Vector3};
use sins_tempcomp::{NodeTable, PAPER_LAYOUT};

/// Temperature compensation written straight from the equations, as a first implementation
/// would: on every sample a binary search for the segment, interpolation of the nine
/// parameters, then both `K = S(I+E)` matrices built with nalgebra and inverted (nothing
/// precomputed but the node table itself).
#[derive(Clone, Debug)]
pub struct NaiveCompensator {
    temps: Vec<f64>,
    values: Vec<[f64; 9]>,
    gyro_scale: Vector3<f64>,
    gyro_misalignment: Matrix3<f64>,
    misalignment: Matrix3<f64>,
}

impl NaiveCompensator {
    /// From a node table (the paper's layout).
    pub fn new(table: &NodeTable) -> Self {
        let temps = table.temperatures_c().to_vec();
        let values = (0..table.len())
            .map(|k| core::array::from_fn(|j| table.params(k).unwrap()[PAPER_LAYOUT[j]]))
            .collect();
        let m = table
            .node_model(0)
            .expect("a node table holds valid models");
        Self {
            temps,
            values,
            gyro_scale: *m.gyro.scale(),
            gyro_misalignment: *m.gyro.misalignment(),
            misalignment: *m.accel.misalignment(),
        }
    }

    /// Compensates one sample of increments over `dt_s` at `temperature_c` (clamped to the table).
    pub fn compensate(
        &self,
        gyro: &Vector3<f64>,
        accel: &Vector3<f64>,
        temperature_c: f64,
        dt_s: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let t = temperature_c.clamp(self.temps[0], self.temps[self.temps.len() - 1]);
        let k = match self.temps.binary_search_by(|x| x.total_cmp(&t)) {
            Ok(k) => k.min(self.temps.len() - 2),
            Err(k) => k.saturating_sub(1).min(self.temps.len() - 2),
        };
        let f = (t - self.temps[k]) / (self.temps[k + 1] - self.temps[k]);
        let p: [f64; 9] = core::array::from_fn(|j| {
            self.values[k][j] + f * (self.values[k + 1][j] - self.values[k][j])
        });
        let bg = Vector3::new(p[0], p[1], p[2]);
        let ba = Vector3::new(p[3], p[4], p[5]);
        let kg = Matrix3::from_diagonal(&self.gyro_scale)
            * (Matrix3::identity() + self.gyro_misalignment);
        let ka = Matrix3::from_diagonal(&Vector3::new(p[6], p[7], p[8]))
            * (Matrix3::identity() + self.misalignment);
        let kg_inv = kg
            .try_inverse()
            .unwrap_or_else(|| Matrix3::from_element(f64::NAN));
        let ka_inv = ka
            .try_inverse()
            .unwrap_or_else(|| Matrix3::from_element(f64::NAN));
        (kg_inv * (gyro - bg * dt_s), ka_inv * (accel - ba * dt_s))
    }
}

/// A strapdown update written plainly, for the mechanization benchmark: direction-cosine
/// attitude through nalgebra's `Rotation3` (Rodrigues with its own trigonometry, and a
/// re-orthonormalisation every step), no coning or sculling corrections, the Earth quantities
/// recomputed from scratch with separate `sin`/`cos` calls, ENU.
#[derive(Clone, Debug)]
pub struct NaiveStrapdown {
    /// Latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\].
    pub lon: f64,
    /// Height \[m\].
    pub h: f64,
    /// Velocity ENU \[m/s\].
    pub v: Vector3<f64>,
    /// `C_b^n`.
    pub c: nalgebra::Rotation3<f64>,
}

impl NaiveStrapdown {
    /// One update over `dt` with increments `dtheta`, `dv` (RFU body axes).
    pub fn update(&mut self, dtheta: &Vector3<f64>, dv: &Vector3<f64>, dt: f64) {
        use sins_model::earth::{
            EARTH_RATE, GravityModel, meridian_radius, normal_gravity, prime_vertical_radius,
        };
        let rm = meridian_radius(self.lat) + self.h;
        let rn = prime_vertical_radius(self.lat) + self.h;
        let w_ie = Vector3::new(
            0.0,
            EARTH_RATE * self.lat.cos(),
            EARTH_RATE * self.lat.sin(),
        );
        let w_en = Vector3::new(
            -self.v.y / rm,
            self.v.x / rn,
            self.v.x * self.lat.tan() / rn,
        );
        let g = Vector3::new(
            0.0,
            0.0,
            -normal_gravity(GravityModel::Somigliana, self.lat, self.h),
        );
        let w_in = w_ie + w_en;
        let f_n = self.c * dv;
        let v_new = self.v + f_n + (g - (w_ie * 2.0 + w_en).cross(&self.v)) * dt;
        let v_bar = (self.v + v_new) * 0.5;
        self.lat += dt * v_bar.y / rm;
        self.lon += dt * v_bar.x / (rn * self.lat.cos());
        self.h += dt * v_bar.z;
        self.v = v_new;
        let body = nalgebra::Rotation3::new(*dtheta);
        let nav = nalgebra::Rotation3::new(-w_in * dt);
        self.c = nalgebra::Rotation3::from_matrix(&(nav * self.c * body).into_inner());
    }
}
