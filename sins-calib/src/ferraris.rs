//! A hand-held calibration session in the Ferraris layout (as recorded with the imucal package):
//! six static faces and one full turn about each axis, with sample-index sections.
//!
//! This is the counterpart, by hand, of a turntable six-position test plus a rotation test
//! (Ferraris et al., 1995). The accelerometers are calibrated from the six faces (known specific
//! force `±g` along one axis); the gyros from the faces (zero input: the Earth rate is below a
//! MEMS gyro's resolution and the heading is unknown, so it is neglected) and from the three turns,
//! whose mean input is known from their total angle, `±2π/T` about the turn axis
//! ([`KnownAngleRun`]); the sense of each turn is read from the sign of the integrated raw rate.
//!
//! Files: a CSV `n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z` (gyro deg/s, accelerometer m/s²,
//! sensor axes; time `n/f_s`), and a JSON object of sections `{start, end}` (end exclusive) named
//! `x_p, x_a, y_p, y_a, z_p, z_a` (axis up `p`, down `a`) and `x_rot, y_rot, z_rot`.

use std::collections::HashMap;

use nalgebra::Vector3;
use serde::Deserialize;
use sins_model::ImuModel;
use sins_model::rotation::quat_from_rotation_vector;
use sins_model::units::DEG;

use crate::error::{Error, Result};
use crate::observation::{Observation, TriadObservation};
use crate::run::KnownAngleRun;
use crate::solver::{ImuCalibration, SolveOptions, calibrate};

/// A sample-index section `[start, end)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub struct Section {
    /// First sample.
    pub start: usize,
    /// One past the last sample.
    pub end: usize,
}

/// The six static faces in the order +x, −x, +y, −y, +z, −z.
pub const FACES: [&str; 6] = ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a"];
/// The three turns about x, y, z.
pub const TURNS: [&str; 3] = ["x_rot", "y_rot", "z_rot"];

/// A decoded session.
#[derive(Clone, Debug, PartialEq)]
pub struct FerrarisSession {
    /// Sample rate \[Hz\].
    pub sample_rate_hz: f64,
    /// Gyro rates \[rad/s\], sensor axes.
    pub gyro_rad_s: Vec<Vector3<f64>>,
    /// Specific forces \[m/s²\], sensor axes.
    pub accel_mps2: Vec<Vector3<f64>>,
    /// The nine sections by name.
    pub sections: HashMap<String, Section>,
}

/// Self-consistency figures of a model on the session.
///
/// The turn angles after a calibration are 360° by construction (each turn determines one column
/// of `K_g`), so they check the pipeline. The independent check is the **transitions**: the
/// compensated gyros, integrated from the end of one static face to the start of the next, must
/// rotate the first face's compensated gravity direction onto the second's.
#[derive(Clone, Debug, PartialEq)]
pub struct Consistency {
    /// |mean compensated specific force| of each face (+x, −x, +y, −y, +z, −z) \[m/s²\].
    pub face_force_norm_mps2: [f64; 6],
    /// Integrated compensated angle of each turn (rows x, y, z turn; columns about x, y, z) \[deg\].
    pub turn_angles_deg: [[f64; 3]; 3],
    /// For each pair of consecutive static faces (in time order): the names and the angle
    /// between the gravity direction predicted by the gyros and the one measured \[deg\].
    pub transition_errors_deg: Vec<(String, f64)>,
}

impl FerrarisSession {
    /// A session from its samples (rates \[rad/s\] and specific forces \[m/s²\] in sensor axes,
    /// one per sample at `sample_rate_hz`) and its nine sections by name ([`FACES`],
    /// [`TURNS`]): every section present and inside the samples, the static faces not
    /// overlapping, the rate finite and positive. (`sins_io::read_ferraris_session` reads the
    /// imucal files.)
    pub fn new(
        sample_rate_hz: f64,
        gyro: Vec<Vector3<f64>>,
        accel: Vec<Vector3<f64>>,
        sections: HashMap<String, Section>,
    ) -> Result<Self> {
        if gyro.len() != accel.len() {
            return Err(Error::InvalidRun {
                label: "session".into(),
                reason: format!(
                    "{} gyro samples but {} accelerometer samples",
                    gyro.len(),
                    accel.len()
                ),
            });
        }
        for name in FACES.iter().chain(&TURNS) {
            let s = sections.get(*name).ok_or_else(|| Error::InvalidRun {
                label: (*name).into(),
                reason: "section missing".into(),
            })?;
            if !(s.start < s.end && s.end <= gyro.len()) {
                return Err(Error::InvalidRun {
                    label: (*name).into(),
                    reason: format!(
                        "section {}..{} outside the {} samples",
                        s.start,
                        s.end,
                        gyro.len()
                    ),
                });
            }
        }
        // The static faces must not overlap: the hand movements between them are integrated.
        let mut faces: Vec<(&str, Section)> = FACES.iter().map(|n| (*n, sections[*n])).collect();
        faces.sort_by_key(|(_, s)| s.start);
        for pair in faces.windows(2) {
            let ((a, sa), (b, sb)) = (pair[0], pair[1]);
            if sb.start < sa.end {
                return Err(Error::InvalidRun {
                    label: format!("{a}, {b}"),
                    reason: format!(
                        "static sections overlap: {}..{} and {}..{}",
                        sa.start, sa.end, sb.start, sb.end
                    ),
                });
            }
        }
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(Error::InvalidRun {
                label: "session".into(),
                reason: format!("sample rate {sample_rate_hz} Hz must be finite and positive"),
            });
        }
        Ok(Self {
            sample_rate_hz,
            gyro_rad_s: gyro,
            accel_mps2: accel,
            sections,
        })
    }

    fn section(&self, name: &str) -> Section {
        self.sections[name]
    }

    fn mean(values: &[Vector3<f64>], s: Section) -> Vector3<f64> {
        values[s.start..s.end].iter().sum::<Vector3<f64>>() / (s.end - s.start) as f64
    }

    fn duration_s(&self, s: Section) -> f64 {
        (s.end - s.start) as f64 / self.sample_rate_hz
    }

    /// The observations: six faces (both triads; known inputs `±g e_i` and zero rate) and three
    /// turns (gyros; known total angle).
    pub fn observations(&self, gravity_mps2: f64) -> Result<Vec<Observation>> {
        let mut obs = Vec::with_capacity(9);
        for (k, name) in FACES.iter().enumerate() {
            let s = self.section(name);
            let axis = k / 2;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let mut f = Vector3::zeros();
            f[axis] = sign * gravity_mps2;
            obs.push(Observation {
                label: (*name).into(),
                duration_s: self.duration_s(s),
                gyro: Some(TriadObservation::common(
                    Vector3::zeros(),
                    Self::mean(&self.gyro_rad_s, s),
                )),
                accel: Some(TriadObservation::common(f, Self::mean(&self.accel_mps2, s))),
            });
        }
        for (axis, name) in TURNS.iter().enumerate() {
            let s = self.section(name);
            let raw_angle: f64 = self.gyro_rad_s[s.start..s.end]
                .iter()
                .map(|w| w[axis])
                .sum::<f64>()
                / self.sample_rate_hz;
            let sign = if raw_angle >= 0.0 { 1.0 } else { -1.0 };
            let turn = KnownAngleRun::full_turn(axis, sign, self.duration_s(s))?;
            obs.push(Observation::known_angle(
                *name,
                &turn,
                Self::mean(&self.gyro_rad_s, s),
            ));
        }
        Ok(obs)
    }

    /// Calibrates both triads by the least squares over the nine observations.
    pub fn calibrate(&self, gravity_mps2: f64) -> Result<ImuCalibration> {
        let mut cal = calibrate(&self.observations(gravity_mps2)?, &SolveOptions::default())?;
        cal.method = crate::CalibrationMethod::Ferraris;
        Ok(cal)
    }

    /// The self-consistency figures of `model` (use [`ImuModel::ideal`] for the raw data).
    pub fn consistency(&self, model: &ImuModel) -> Consistency {
        let mut face_force_norm_mps2 = [0.0; 6];
        for (k, name) in FACES.iter().enumerate() {
            let s = self.section(name);
            face_force_norm_mps2[k] = model
                .accel
                .compensate_rate(&Self::mean(&self.accel_mps2, s))
                .norm();
        }
        let mut turn_angles_deg = [[0.0; 3]; 3];
        for (axis, name) in TURNS.iter().enumerate() {
            let s = self.section(name);
            let angle: Vector3<f64> = self.gyro_rad_s[s.start..s.end]
                .iter()
                .map(|w| model.gyro.compensate_rate(w))
                .sum::<Vector3<f64>>()
                / self.sample_rate_hz;
            turn_angles_deg[axis] = (angle / DEG).into();
        }
        Consistency {
            face_force_norm_mps2,
            turn_angles_deg,
            transition_errors_deg: self.transitions(model),
        }
    }

    /// Gravity-direction errors over the hand movements between consecutive faces.
    fn transitions(&self, model: &ImuModel) -> Vec<(String, f64)> {
        let mut faces: Vec<(&str, Section)> = FACES.iter().map(|n| (*n, self.section(n))).collect();
        faces.sort_by_key(|(_, s)| s.start);
        let dt = 1.0 / self.sample_rate_hz;
        faces
            .windows(2)
            .map(|pair| {
                let ((a, sa), (b, sb)) = (pair[0], pair[1]);
                let fa = model
                    .accel
                    .compensate_rate(&Self::mean(&self.accel_mps2, sa));
                let fb = model
                    .accel
                    .compensate_rate(&Self::mean(&self.accel_mps2, sb));
                // q = q_{b(t)}^{b(end of a)}, integrated sample by sample.
                let mut q = nalgebra::UnitQuaternion::identity();
                for w in &self.gyro_rad_s[sa.end..sb.start] {
                    q *= quat_from_rotation_vector(&(model.gyro.compensate_rate(w) * dt));
                }
                let predicted = q.inverse_transform_vector(&fa);
                let angle = predicted
                    .normalize()
                    .dot(&fb.normalize())
                    .clamp(-1.0, 1.0)
                    .acos();
                (format!("{a} -> {b}"), angle / DEG)
            })
            .collect()
    }
}
