//! Numbers as text: time stamps as exact decimal seconds (read into and written from integer
//! nanoseconds) and floats in their shortest round-trip form.

use crate::decimal::eight_digits;
use sins_model::units::{NANOS_PER_SECOND, s_to_ns};

/// Parses seconds written as a decimal into exact integer nanoseconds (`"0.01"` is exactly
/// 10 000 000 ns). Digits beyond the ninth decimal are rounded half away from zero; exponent
/// notation falls back to `f64` and rounds to the nearest nanosecond. `None` for anything that is
/// not a finite number of seconds representable in `i64` nanoseconds.
pub fn parse_seconds_to_ns(text: &str) -> Option<i64> {
    let bytes = text.as_bytes();
    if let Some(ns) = nine_decimal_seconds(bytes) {
        return Some(ns);
    }
    let (negative, body) = match bytes.first()? {
        b'-' => (true, &bytes[1..]),
        b'+' => (false, &bytes[1..]),
        _ => (false, bytes),
    };
    let dot = body.iter().position(|&b| b == b'.');
    let (int_part, frac_part) = match dot {
        Some(p) => (&body[..p], &body[p + 1..]),
        None => (body, &body[body.len()..]),
    };
    let all_digits = |s: &[u8]| s.iter().all(|b| b.is_ascii_digit());
    if body.is_empty()
        || !all_digits(int_part)
        || !all_digits(frac_part)
        || (int_part.is_empty() && frac_part.is_empty())
        || int_part.len() > 18
    {
        return text.parse::<f64>().ok().and_then(s_to_ns);
    }
    let seconds = int_part
        .iter()
        .fold(0i64, |acc, &b| acc * 10 + (b - b'0') as i64);
    let mut nanos: i64 = 0;
    for k in 0..9 {
        nanos = nanos * 10 + frac_part.get(k).map_or(0, |b| (b - b'0') as i64);
    }
    if frac_part.get(9).is_some_and(|&b| b >= b'5') {
        nanos += 1;
    }
    let total = seconds.checked_mul(NANOS_PER_SECOND)?.checked_add(nanos)?;
    Some(if negative { -total } else { total })
}

/// The shape the project writes, `digits.ddddddddd` (1 to 18 integer digits, exactly nine
/// decimals, no sign), as nanoseconds; `None` for any other text.
#[inline]
fn nine_decimal_seconds(bytes: &[u8]) -> Option<i64> {
    let n = bytes.len();
    if !(11..=28).contains(&n) || bytes[n - 10] != b'.' {
        return None;
    }
    let mut seconds: i64 = 0;
    for &b in &bytes[..n - 10] {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        seconds = seconds * 10 + d as i64;
    }
    let first_eight = eight_digits(bytes, n - 9)? as i64;
    let ninth = bytes[n - 1].wrapping_sub(b'0');
    if ninth > 9 {
        return None;
    }
    seconds
        .checked_mul(NANOS_PER_SECOND)?
        .checked_add(first_eight * 10 + ninth as i64)
}

/// Formats integer nanoseconds as exact decimal seconds, for example `12.340000000`.
pub fn format_ns_as_seconds(ns: i64) -> String {
    let mut out = Vec::with_capacity(24);
    push_ns_as_seconds(&mut out, ns);
    String::from_utf8(out).unwrap_or_default()
}

/// Appends integer nanoseconds as exact decimal seconds (nine decimals) to `out`.
#[inline]
pub fn push_ns_as_seconds(out: &mut Vec<u8>, ns: i64) {
    if ns < 0 {
        out.push(b'-');
    }
    let abs = ns.unsigned_abs();
    let per = NANOS_PER_SECOND as u64;
    let mut int = itoa::Buffer::new();
    out.extend_from_slice(int.format(abs / per).as_bytes());
    out.push(b'.');
    let mut frac = abs % per;
    let mut digits = [b'0'; 9];
    for d in digits.iter_mut().rev() {
        *d = b'0' + (frac % 10) as u8;
        frac /= 10;
    }
    out.extend_from_slice(&digits);
}

/// Appends `x` in the shortest form that reads back to the same `f64` (NaN and infinities as
/// `NaN`, `inf`, `-inf`).
#[inline]
pub fn push_f64(out: &mut Vec<u8>, x: f64, buffer: &mut zmij::Buffer) {
    out.extend_from_slice(buffer.format(x).as_bytes());
}
