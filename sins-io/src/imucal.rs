//! The imucal session of a MEMS IMU calibrated by hand (the Ferraris method): a CSV of samples
//! (`n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z`, rates in °/s, specific force in m/s², the
//! sample index counting from 0 without a gap) and a JSON object of the nine sections by name
//! (`{"x_p": {"start": s, "end": e}, …}`: the six static faces and the three turns, sample
//! indices `[start, end)`). The session itself, its validation and its calibration are
//! [`sins_calib::FerrarisSession`].

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Vector3;
use sins_calib::{FerrarisSession, Section};
use sins_model::units::DEG;

use crate::error::Result;
use crate::text::read_text;

/// The expected CSV header.
const HEADER: &str = "n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z";

/// Reads a session's CSV and sections JSON (see the module docs); errors name the file and the
/// line.
pub fn read_ferraris_session(
    csv: &Path,
    sections: &Path,
    sample_rate_hz: f64,
) -> Result<FerrarisSession> {
    parse(
        &read_text(csv)?,
        &read_text(sections)?,
        &csv.display().to_string(),
        &sections.display().to_string(),
        sample_rate_hz,
    )
}

/// Parses a session's CSV text and sections JSON text; `source_name` labels errors (the
/// sections' as `source_name (sections)`).
pub fn parse_ferraris_session(
    csv: &str,
    sections_json: &str,
    source_name: &str,
    sample_rate_hz: f64,
) -> Result<FerrarisSession> {
    let sections_name = format!("{source_name} (sections)");
    parse(
        csv,
        sections_json,
        source_name,
        &sections_name,
        sample_rate_hz,
    )
}

/// [`parse_ferraris_session`] with the sections' own name for their errors.
fn parse(
    csv: &str,
    sections_json: &str,
    csv_name: &str,
    sections_name: &str,
    sample_rate_hz: f64,
) -> Result<FerrarisSession> {
    let parse_err =
        |line: usize, message: String| crate::text::parse_error(csv_name, line, message);
    let mut lines = csv.lines().enumerate();
    let header = lines.next().map(|(_, l)| l.trim()).unwrap_or("");
    if header != HEADER {
        let shown: String = header.chars().take(80).collect();
        return Err(parse_err(1, format!("unexpected header {shown:?}")));
    }
    let (mut gyro, mut accel) = (Vec::new(), Vec::new());
    for (index, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let count = line.bytes().filter(|&b| b == b',').count() + 1;
        if count != 7 {
            return Err(parse_err(
                index + 1,
                format!("expected 7 fields, found {count}"),
            ));
        }
        let fields: Vec<&str> = line.split(',').collect();
        let n: usize = fields[0]
            .trim()
            .parse()
            .map_err(|_| parse_err(index + 1, "bad sample index".into()))?;
        if n != gyro.len() {
            return Err(parse_err(
                index + 1,
                format!("sample index {n} out of sequence (expected {})", gyro.len()),
            ));
        }
        let mut v = [0.0; 6];
        for (slot, f) in v.iter_mut().zip(&fields[1..]) {
            *slot = f
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    let shown: String = f.chars().take(40).collect();
                    parse_err(index + 1, format!("{shown:?} is not a finite number"))
                })?;
        }
        gyro.push(Vector3::new(v[0], v[1], v[2]) * DEG);
        accel.push(Vector3::new(v[3], v[4], v[5]));
    }
    let sections: HashMap<String, Section> = crate::text::parse_json(sections_json, sections_name)?;
    Ok(FerrarisSession::new(sample_rate_hz, gyro, accel, sections)?)
}
