//! Turntable runs and their known mean inputs (docs/calibration.md §2.3, §2.4, §2.9.3, §5).

use core::f64::consts::TAU;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use sins_model::units::DEG;

use crate::error::{Error, Result};
use crate::orientation::{Orientation, UpAxis};
use crate::site::Site;
use crate::turntable::{BodyInputs, LeverArms, RotorIntegrals, TableGeometry};

/// How the mean inputs of a run are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputModel {
    /// The exact mean over the actual window, whole revolutions or not (docs/calibration.md §2.9.3), with the
    /// base tilt and lever arms that are known. The default.
    #[default]
    Exact,
    /// The whole-revolution idealisation `ω̄ = (Ω + Ω_U) u`, `f̄ = g u` of docs/calibration.md §2.4 (the "naive
    /// mean"); wrong for a non-integer window and for static runs.
    WholeRevolutions,
}

/// Whether the table turns during a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// The table stands still at a table angle (Ω = 0).
    Static,
    /// The table turns at a constant non-zero rate.
    Rotating,
}

impl RunKind {
    /// The kind of a run at table rate `rate_rad_s`: static exactly when the rate is zero.
    pub fn of_rate(rate_rad_s: f64) -> Self {
        if rate_rad_s == 0.0 {
            RunKind::Static
        } else {
            RunKind::Rotating
        }
    }
}

/// One turntable run: a fixture orientation, a signed table rate, a start angle and a window.
///
/// A static position is a run with zero rate at a table angle. The table angle θ is measured
/// right-handed about Up from East to `X_t` (docs/calibration.md §2.1); the heading of `Y_t` is −θ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Run {
    /// The nominal fixture orientation `C_b^t`.
    pub orientation: Orientation,
    /// Table rate Ω \[rad/s\], positive counter-clockwise seen from above.
    pub table_rate_rad_s: f64,
    /// Table angle θ_s at the start of the window \[rad\].
    pub start_angle_rad: f64,
    /// Window length T \[s\].
    pub duration_s: f64,
    /// Static or rotating (set from the rate at construction).
    pub kind: RunKind,
}

impl Run {
    /// A run at `table_rate_rad_s` over `revolutions` (whole or not) from table angle 0.
    pub fn rotating(up: UpAxis, table_rate_rad_s: f64, revolutions: f64) -> Result<Self> {
        if !(table_rate_rad_s.is_finite() && table_rate_rad_s != 0.0) {
            return Err(Error::InvalidRun {
                label: up.label().into(),
                reason: format!(
                    "a rotating run needs a finite non-zero rate, got {table_rate_rad_s}"
                ),
            });
        }
        Self::new(
            Orientation::face(up),
            table_rate_rad_s,
            0.0,
            revolutions * TAU / table_rate_rad_s.abs(),
        )
    }

    /// A static position (Ω = 0) at table angle `angle_rad` for `duration_s`.
    pub fn static_at(up: UpAxis, angle_rad: f64, duration_s: f64) -> Result<Self> {
        Self::new(Orientation::face(up), 0.0, angle_rad, duration_s)
    }

    /// A run from all its parts, validated: finite rate and angle, positive finite duration.
    pub fn new(
        orientation: Orientation,
        table_rate_rad_s: f64,
        start_angle_rad: f64,
        duration_s: f64,
    ) -> Result<Self> {
        let label = orientation.up_axis().map_or("custom", UpAxis::label);
        if !(table_rate_rad_s.is_finite() && start_angle_rad.is_finite()) {
            return Err(Error::InvalidRun {
                label: label.into(),
                reason: "rate and start angle must be finite".into(),
            });
        }
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(Error::InvalidRun {
                label: label.into(),
                reason: format!("duration must be positive, got {duration_s}"),
            });
        }
        Ok(Self {
            orientation,
            table_rate_rad_s,
            start_angle_rad,
            duration_s,
            kind: RunKind::of_rate(table_rate_rad_s),
        })
    }

    /// The same run starting at another table angle.
    pub fn with_start_angle(self, start_angle_rad: f64) -> Self {
        Self {
            start_angle_rad,
            ..self
        }
    }

    /// The same run over another window length.
    pub fn with_duration(self, duration_s: f64) -> Result<Self> {
        Self::new(
            self.orientation,
            self.table_rate_rad_s,
            self.start_angle_rad,
            duration_s,
        )
    }

    /// A short label, the face (`"+x"`) or `"custom"`, with `"@rate"` for rotating runs.
    pub fn label(&self) -> String {
        let face = self.orientation.up_axis().map_or("custom", UpAxis::label);
        match self.kind {
            RunKind::Static => format!("{face} static @{:.1}°", self.start_angle_rad / DEG),
            RunKind::Rotating => format!("{face} @{:+.3}°/s", self.table_rate_rad_s / DEG),
        }
    }

    /// Revolutions turned over the window, |Ω| T / 2π.
    pub fn revolutions(&self) -> f64 {
        (self.table_rate_rad_s * self.duration_s).abs() / TAU
    }

    /// The table angle at the end of the window.
    pub fn end_angle_rad(&self) -> f64 {
        self.start_angle_rad + self.table_rate_rad_s * self.duration_s
    }

    /// The rotor integrals over the window.
    pub fn rotor_integrals(&self) -> RotorIntegrals {
        RotorIntegrals::new(self.start_angle_rad, self.table_rate_rad_s, self.duration_s)
    }

    /// The known mean inputs over the window, by `model`:
    /// * [`InputModel::Exact`]: `ω̄^b = C_t^b (1/T) ∫(R_z(θ)ᵀ C_n^p ω_ie^n + Ω Z_t) dt`,
    ///   `f̄^b = C_t^b (1/T) ∫ R_z(θ)ᵀ C_n^p [0,0,g] dt`, plus the mean centripetal term of each
    ///   accelerometer's lever arm; exact for any window (docs/calibration.md §2.9.3), static runs included (§5);
    /// * [`InputModel::WholeRevolutions`]: `ω̄^b = (Ω + Ω_U) u`, `f̄^b = g u` (docs/calibration.md §2.4).
    pub fn mean_inputs(
        &self,
        site: &Site,
        table: &TableGeometry,
        lever_arms: &LeverArms,
        model: InputModel,
    ) -> BodyInputs {
        match model {
            InputModel::Exact => {
                let rotor = self.rotor_integrals();
                BodyInputs::integrate(&rotor, &self.orientation.c_t_b(), site, table, lever_arms)
                    .scaled(1.0 / self.duration_s)
            }
            InputModel::WholeRevolutions => {
                let u = self.orientation.up_in_body();
                let f = u * site.gravity_mps2;
                BodyInputs {
                    angular: u * (self.table_rate_rad_s + site.earth_rate_up()),
                    specific_force: f,
                    specific_force_per_sensor: [f; 3],
                }
            }
        }
    }

    /// The instantaneous inputs `(ω_ib^b, f^b)` at `t_s` seconds after the window start (docs/calibration.md
    /// §2.3, T4), at the IMU reference point.
    pub fn inputs_at(
        &self,
        t_s: f64,
        site: &Site,
        table: &TableGeometry,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let theta = self.start_angle_rad + self.table_rate_rad_s * t_s;
        let (w_p, f_p) = table.base_inputs(site);
        let (s, c) = theta.sin_cos();
        let rot_t = |v: &Vector3<f64>| Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z);
        let mut w_t = rot_t(&w_p);
        w_t.z += self.table_rate_rad_s;
        let c_t_b = self.orientation.c_t_b();
        (c_t_b * w_t, c_t_b * rot_t(&f_p))
    }
}

/// A run whose gyro input is known from its total angle instead of a constant rate: a turn by
/// hand, or a table with an angle encoder. The mean input is the total angle vector over the
/// window divided by its length, plus the Earth rate in body axes where it is known:
/// `ω̄^b = φ^b / T + ω_ie^b` (the turn is about an axis fixed in the body, so `∫ω dt = φ`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnownAngleRun {
    /// Total rotation vector over the window, body axes \[rad\] (2π about the axis for a full turn).
    pub angle_body_rad: [f64; 3],
    /// Window length T \[s\].
    pub duration_s: f64,
    /// Mean Earth rate in body axes over the window \[rad/s\]; zero when unknown (a MEMS gyro
    /// cannot resolve it anyway).
    pub earth_rate_body_rad_s: [f64; 3],
}

impl KnownAngleRun {
    /// A full turn (2π) about body axis `axis` (0, 1, 2) in the sense `sign` (±1).
    pub fn full_turn(axis: usize, sign: f64, duration_s: f64) -> Result<Self> {
        if axis > 2 || !(duration_s.is_finite() && duration_s > 0.0) || sign.abs() != 1.0 {
            return Err(Error::InvalidRun {
                label: format!("turn about axis {axis}"),
                reason: format!(
                    "axis must be 0..=2, sign ±1 and duration positive; got sign {sign}, duration {duration_s}"
                ),
            });
        }
        let mut angle = [0.0; 3];
        angle[axis] = sign * TAU;
        Ok(Self {
            angle_body_rad: angle,
            duration_s,
            earth_rate_body_rad_s: [0.0; 3],
        })
    }

    /// The mean gyro input `φ/T + ω_ie^b` \[rad/s\].
    pub fn mean_rate(&self) -> Vector3<f64> {
        Vector3::from(self.angle_body_rad) / self.duration_s
            + Vector3::from(self.earth_rate_body_rad_s)
    }
}
