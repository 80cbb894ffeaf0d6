//! `CONFIG.json`'s defaults are the library's: an empty file gives `FilterConfig::default()`.

use sins_io::ConfigFile;
use sins_model::frames::{Frd, Rfu};
use sins_nav::filter::FilterConfig;

/// Every number of `a` equals `b`'s within `ulps` units in the last place (the file's units
/// round-trip through degrees, ppm, µg), every other value exactly; `path` names the field.
fn assert_close(a: &serde_json::Value, b: &serde_json::Value, ulps: u64, path: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let distance = (x.to_bits() as i64).abs_diff(y.to_bits() as i64);
            assert!(
                x == y || (x.signum() == y.signum() && distance <= ulps),
                "{path}: {x:e} vs {y:e} ({distance} ulps)"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}");
            for (k, (x, y)) in x.iter().zip(y).enumerate() {
                assert_close(x, y, ulps, &format!("{path}[{k}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{path}"
            );
            for (key, x) in x {
                assert_close(x, &y[key], ulps, &format!("{path}.{key}"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

#[test]
fn an_empty_config_file_is_the_library_default() {
    let library = serde_json::to_value(FilterConfig::default()).unwrap();
    for text in [
        "{}",
        "{\"imu\": {}, \"initial_sigma\": {}, \"recovery\": {}}",
    ] {
        let file = ConfigFile::from_json(text, "CONFIG.json").unwrap();
        assert_eq!(file, ConfigFile::default());
        for config in [
            file.filter_config::<Rfu>().unwrap(),
            file.filter_config::<Frd>().unwrap(),
        ] {
            assert_close(
                &serde_json::to_value(config).unwrap(),
                &library,
                2,
                "config",
            );
        }
    }
}

#[test]
fn a_changed_library_default_would_show() {
    // The comparison above can fail: a value off by more than its tolerance is caught.
    let mut changed = FilterConfig::default();
    changed.initial.attitude_rad[2] *= 1.0 + 1e-12;
    let file = ConfigFile::default().filter_config::<Rfu>().unwrap();
    let result = std::panic::catch_unwind(|| {
        assert_close(
            &serde_json::to_value(file).unwrap(),
            &serde_json::to_value(changed).unwrap(),
            2,
            "config",
        )
    });
    assert!(result.is_err());
}
