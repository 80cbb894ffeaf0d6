//! Value parsers of the command lines (`sins` and the benches' programs, through clap's
//! `value_parser`): a number that is not one, not finite or out
//! of its range is refused by the argument parser (exit status 2, the flag named, for example
//! `invalid value 'nan' for '--rate-hz <RATE_HZ>': must be a finite number > 0`), never later
//! as a failure of the run.

fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("{s:?} is not a number"))
}

/// A finite number > 0.
pub fn positive_f64(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err("must be a finite number > 0".into())
    }
}

/// A finite number ≥ 0.
pub fn non_negative_f64(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err("must be a finite number >= 0".into())
    }
}

/// A finite factor ≥ 1 (a sigma scale).
pub fn factor_at_least_one(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v >= 1.0 {
        Ok(v)
    } else {
        Err("must be a finite number >= 1".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_checked() {
        assert_eq!(positive_f64("2.5"), Ok(2.5));
        for bad in ["0", "-1", "nan", "inf", "x", ""] {
            assert!(positive_f64(bad).is_err(), "{bad}");
        }
        assert_eq!(non_negative_f64("0"), Ok(0.0));
        assert!(non_negative_f64("-0.1").is_err());
        assert_eq!(factor_at_least_one("1"), Ok(1.0));
        for bad in ["0.99", "nan", "inf"] {
            assert!(factor_at_least_one(bad).is_err(), "{bad}");
        }
    }
}
