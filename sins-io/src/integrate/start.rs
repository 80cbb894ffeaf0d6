//! The start of an integration: `INIT.json` with optional keys and self-initialisation

use nalgebra::Vector3;
use serde::Deserialize;
use sins_model::math;
use sins_model::units::{DEG, s_to_ns};

use crate::error::{Error, Result};
use crate::replay::InitialConditions;
use sins_nav::Error as NavError;
use sins_nav::MAX_LATITUDE_RAD;

/// The levelling window at the start \[s\].
pub const LEVEL_S: f64 = 1.0;

/// `INIT.json` with every key optional (see the module docs).
///
/// The start of an integration: `INIT.json` with optional keys and self-initialisation
/// (docs/filter.md §8.13).
///
/// `INIT.json` of `integrate` takes `navigate`'s keys, each optional:
///
/// | keys | absent |
/// |---|---|
/// | `time_s` | the first IMU row's time |
/// | `lat_deg`, `lon_deg`, `h_m` (all or none) | the first GNSS fix, through the lever arm |
/// | `vel_mps` | zero when the IMU is at rest at the start; else the first fix's GNSS velocity |
/// | `roll_deg`, `pitch_deg` (both or none) | levelled from the mean specific force over the first [`LEVEL_S`] at rest |
/// | `heading_deg` | unknown: aligned in motion from the GNSS track ([`sins_nav::filter::RecoveryConfig`]) |
///
/// Levelling: at rest the accelerometers measure `f^b = C_n^b [0, 0, g]`, so in RFU axes
/// `θ = atan2(f_F, √(f_R² + f_U²))`, `φ = atan2(−f_R, f_U)`; its error is the horizontal
/// accelerometer bias over `g` (the filter starts with that sigma at least).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct StartConditions {
    /// Time of the first row \[s\].
    pub time_s: Option<f64>,
    /// Latitude \[deg\].
    pub lat_deg: Option<f64>,
    /// Longitude \[deg\], in `[-180, 360)`.
    pub lon_deg: Option<f64>,
    /// Height \[m\].
    pub h_m: Option<f64>,
    /// Velocity in the navigation axes of the convention \[m/s\].
    pub vel_mps: Option<[f64; 3]>,
    /// Roll \[deg\].
    pub roll_deg: Option<f64>,
    /// Pitch \[deg\].
    pub pitch_deg: Option<f64>,
    /// Heading, clockwise from North \[deg\].
    pub heading_deg: Option<f64>,
}

impl From<InitialConditions> for StartConditions {
    fn from(i: InitialConditions) -> Self {
        Self {
            time_s: Some(i.time_s),
            lat_deg: Some(i.lat_deg),
            lon_deg: Some(i.lon_deg),
            h_m: Some(i.h_m),
            vel_mps: Some(i.vel_mps),
            roll_deg: Some(i.roll_deg),
            pitch_deg: Some(i.pitch_deg),
            heading_deg: Some(i.heading_deg),
        }
    }
}

fn invalid(what: &'static str, value: f64, reason: &'static str) -> Error {
    Error::from(NavError::InvalidParameter {
        what,
        value,
        reason,
    })
}

impl StartConditions {
    /// Parses `INIT.json` text; errors name `source_name`, the line and the key.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self> {
        let s: Self = crate::text::parse_json(text, source_name)?;
        s.validate()?;
        Ok(s)
    }

    /// Reads an `INIT.json` file.
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let s: Self = crate::text::read_json(path.as_ref())?;
        s.validate()?;
        Ok(s)
    }

    /// Checks the values and that position and roll/pitch come whole.
    pub fn validate(&self) -> Result<()> {
        let present = [self.lat_deg, self.lon_deg, self.h_m]
            .iter()
            .filter(|v| v.is_some())
            .count();
        if present != 0 && present != 3 {
            return Err(invalid(
                "INIT.json position",
                present as f64,
                "give all of lat_deg, lon_deg and h_m, or none (taken from the first GNSS fix)",
            ));
        }
        if self.roll_deg.is_some() != self.pitch_deg.is_some() {
            return Err(invalid(
                "INIT.json attitude",
                f64::NAN,
                "give both roll_deg and pitch_deg, or neither (levelled from the accelerometers)",
            ));
        }
        for (what, v) in [
            ("INIT.json time_s", self.time_s),
            ("INIT.json lat_deg", self.lat_deg),
            ("INIT.json lon_deg", self.lon_deg),
            ("INIT.json h_m", self.h_m),
            ("INIT.json roll_deg", self.roll_deg),
            ("INIT.json pitch_deg", self.pitch_deg),
            ("INIT.json heading_deg", self.heading_deg),
        ] {
            if let Some(x) = v
                && !x.is_finite()
            {
                return Err(invalid(what, x, "must be finite"));
            }
        }
        if let Some(v) = self.vel_mps {
            for x in v {
                if !(x.is_finite() && x.abs() <= 1e4) {
                    return Err(invalid(
                        "INIT.json vel_mps",
                        x,
                        "must be finite and within 1e4 m/s",
                    ));
                }
            }
        }
        if let Some(lat) = self.lat_deg
            && lat.abs() > MAX_LATITUDE_RAD / DEG
        {
            return Err(invalid("INIT.json lat_deg", lat, "must be within ±89.5°"));
        }
        if let Some(lon) = self.lon_deg
            && !(-180.0..360.0).contains(&lon)
        {
            return Err(invalid(
                "INIT.json lon_deg",
                lon,
                "must be within [-180, 360)",
            ));
        }
        Ok(())
    }

    /// The position `[lat, lon, h]` \[rad, rad, m\] when given.
    pub fn position(&self) -> Option<[f64; 3]> {
        Some([self.lat_deg? * DEG, self.lon_deg? * DEG, self.h_m?])
    }

    /// Roll and pitch \[rad\] when given.
    pub fn level(&self) -> Option<(f64, f64)> {
        Some((self.roll_deg? * DEG, self.pitch_deg? * DEG))
    }

    /// Refuses a start time that is not the first row's `first_ns` (within 1 µs).
    pub(crate) fn check_time(&self, first_ns: i64) -> Result<()> {
        let Some(t) = self.time_s else {
            return Ok(());
        };
        let t0 = s_to_ns(t).ok_or(invalid("initial time", t, "must be finite"))?;
        if t0.checked_sub(first_ns).is_none_or(|d| d.abs() > 1_000) {
            return Err(invalid(
                "initial time",
                t,
                "must be the first row's time (within 1 µs)",
            ));
        }
        Ok(())
    }

    /// True when every key is given (the start is the first row, as for `navigate`).
    pub fn is_complete(&self) -> bool {
        self.position().is_some()
            && self.vel_mps.is_some()
            && self.level().is_some()
            && self.heading_deg.is_some()
    }
}

/// Roll and pitch \[rad\] from the mean specific force at rest in RFU axes (see the module
/// docs).
pub fn level_from_specific_force(f_rfu: &Vector3<f64>) -> (f64, f64) {
    let pitch = math::atan2(f_rfu.y, math::hypot(f_rfu.x, f_rfu.z));
    let roll = math::atan2(-f_rfu.x, f_rfu.z);
    (roll, pitch)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sins_model::{EnuRfu, EulerAngles, LocalLevel};

    #[test]
    fn levelling_inverts_the_attitude_of_gravity() {
        for (r, p, h) in [(3.0, -7.0, 130.0), (-20.0, 10.0, 0.0), (0.5, 0.2, -45.0)] {
            let e = EulerAngles::from_degrees(r, p, h);
            let c = EnuRfu::attitude_from_euler(&e).dcm();
            let f = c.transpose() * Vector3::new(0.0, 0.0, 9.8);
            let (roll, pitch) = level_from_specific_force(&f);
            assert!((roll - e.roll_rad).abs() < 1e-12, "{r} {p}");
            assert!((pitch - e.pitch_rad).abs() < 1e-12, "{r} {p}");
        }
    }

    #[test]
    fn partial_positions_and_levels_are_refused() {
        let s = StartConditions::from_json("{\"lat_deg\": 40}", "INIT.json").unwrap_err();
        assert!(s.to_string().contains("lat_deg, lon_deg and h_m"), "{s}");
        let s = StartConditions::from_json("{\"roll_deg\": 1}", "INIT.json").unwrap_err();
        assert!(s.to_string().contains("roll_deg and pitch_deg"), "{s}");
        let s = StartConditions::from_json(
            "{\"lat_deg\": 40, \"lon_deg\": 360, \"h_m\": 0}",
            "INIT.json",
        )
        .unwrap_err();
        assert!(s.to_string().contains("[-180, 360)"), "{s}");
        let ok = StartConditions::from_json("{\"heading_deg\": 30}", "INIT.json").unwrap();
        assert!(!ok.is_complete() && ok.position().is_none());
    }
}
