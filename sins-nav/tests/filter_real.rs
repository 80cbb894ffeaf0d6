//! The integration engine on a real log with faults injected (docs/filter.md §8.17): the walk of
//! `tests/data/walk0827` (a handheld consumer MEMS IMU with u-blox RTK whose float solutions still
//! claim 1 cm), started from nothing (an empty `INIT.json`: position from the first fix, levelled
//! at rest, heading aligned in motion), then with a 30 s and a 60 s outage, a wrong first fix, a
//! wrong initial state, and a broken IMU. The RTK fixes are the reference: held out inside the
//! outage, compared everywhere else. Each run recovers or refuses, and says which.

mod walk;

use sins_io::StartConditions;
use sins_nav::filter::ResetReason;
use walk::*;

#[test]
fn the_walk_from_nothing() {
    let w = Walk::load();
    let (t0, t1) = span_s(&w.gnss);
    let r = run(
        &w,
        &w.gnss,
        &StartConditions::default(),
        &Walk::config(),
        false,
    )
    .unwrap();
    let s = &r.summary;
    for m in s.messages().iter().chain(s.warnings().iter()) {
        eprintln!("  {m}");
    }
    let e = errors(&r, &w.gnss, t0, t1);
    eprintln!(
        "walk from nothing: RMS horizontal against the fixes {:.3} m over {} fixes",
        rms(&e),
        e.len()
    );
    assert!(s.start.position_from_fix_line.is_some() && s.start.levelled.is_some());
    assert!(s.start.heading_unknown);
    let aligned: Vec<_> = s
        .resets
        .iter()
        .filter(|r| r.reason == ResetReason::HeadingAlignment)
        .collect();
    assert_eq!(aligned.len(), 1, "{:?}", s.resets);
    // Aligned within a second of walking off (about 12 s after the first fix).
    assert!((aligned[0].time_ns as f64 * 1e-9 - t0) < 15.0);
    assert!(s.resets.len() == 1, "no lock-out: {:?}", s.resets);
    assert!(rms(&e) < 0.3);
    // The receiver's 1 cm sigmas are optimistic for the float solutions: scaled, and said.
    assert!(s.noise_scales[0].1 > 10.0);
    assert!(
        s.warnings()
            .iter()
            .any(|w| w.contains("gnss_position") && w.contains("too small"))
    );
    assert!(!s.end.unconfirmed());
}

#[test]
fn the_walk_with_faults() {
    let w = Walk::load();
    let (t0, t1) = span_s(&w.gnss);
    let config = Walk::config();
    let empty = StartConditions::default();
    let clean = run(&w, &w.gnss, &empty, &config, false).unwrap();
    let clean_rms = rms(&errors(&clean, &w.gnss, t0 + 20.0, t1));

    // A 30 s and a 60 s outage while walking: coasting, then back on the fixes at once.
    for outage_s in [30.0, 60.0] {
        let (a, b) = (t0 + 40.0, t0 + 40.0 + outage_s);
        let out = run(&w, &without(&w.gnss, a, b), &empty, &config, false).unwrap();
        let inside = errors(&out, &w.gnss, a, b);
        let after = errors(&out, &w.gnss, b + 2.0, t1);
        let (drift, sigma) = *inside.last().unwrap();
        eprintln!(
            "{outage_s} s outage: drift at its end {drift:.1} m (sigma {sigma:.1} m); RMS from 2 s after it {:.3} m over {} fixes (clean {clean_rms:.3} m); resets {:?}",
            rms(&after),
            after.len(),
            out.summary
                .resets
                .iter()
                .map(|r| r.reason)
                .collect::<Vec<_>>()
        );
        assert!(
            out.summary
                .resets
                .iter()
                .any(|r| matches!(r.reason, ResetReason::AfterOutage { .. }))
        );
        assert!(after.len() > 100 && rms(&after) < 3.0 * clean_rms);
        // The drift beyond the filter's sigma is said (the datasheet noise is too small for a
        // hand).
        if drift > 3.0 * sigma {
            assert!(
                out.summary.warnings().iter().any(|w| w.contains("outage")),
                "{:?}",
                out.summary.warnings()
            );
        }
    }

    // The first fix 1.5 m off (with its 1 cm sigma): the start takes it, the later fixes correct it.
    let mut first = w.gnss.clone();
    let q = 6_378_137.0;
    first.epochs[0].lat_rad += 1.5 / q;
    let r = run(&w, &first, &empty, &config, false).unwrap();
    let e = errors(&r, &w.gnss, t0 + 20.0, t1);
    eprintln!(
        "first fix 1.5 m off: RMS from 20 s {:.3} m, resets {:?}",
        rms(&e),
        r.summary
            .resets
            .iter()
            .map(|r| r.reason)
            .collect::<Vec<_>>()
    );
    assert!(rms(&e) < 3.0 * clean_rms);

    // INIT.json 1 km off, at rest, with the 5 cm sigma of the config, and heading 30° off.
    let p0 = w.gnss.epochs[0];
    let given = StartConditions {
        lat_deg: Some(p0.lat_rad.to_degrees() + 700.0 / 111_000.0),
        lon_deg: Some(p0.lon_rad.to_degrees() - 700.0 / 85_000.0),
        h_m: Some(p0.height_m),
        vel_mps: Some([0.0; 3]),
        ..Default::default()
    };
    let far = run(&w, &w.gnss, &given, &config, false).unwrap();
    let e = errors(&far, &w.gnss, t0 + 30.0, t1);
    eprintln!(
        "INIT.json 1 km off: RMS from 30 s {:.3} m, resets {:?}",
        rms(&e),
        far.summary
            .resets
            .iter()
            .map(|r| (r.time_ns as f64 * 1e-9 - t0, r.reason))
            .collect::<Vec<_>>()
    );
    eprintln!("  {:?}", far.summary.messages());
    assert!(!far.summary.resets.is_empty());
    assert!(rms(&e) < 3.0 * clean_rms);
    // A heading given 30° off the truth with the config's 10° sigma: never linearised as small
    // (a 10° sigma is the linear filter's limit); the aligned heading of the clean run is the
    // truth to compare with.
    // The alignment turned the start's heading of 0 by this much, counter-clockwise.
    let truth_heading = -clean.summary.resets[0].heading_change_rad.to_degrees();
    let wrong = StartConditions {
        heading_deg: Some(truth_heading + 30.0),
        ..Default::default()
    };
    let r = run(&w, &w.gnss, &wrong, &config, false).unwrap();
    let e = errors(&r, &w.gnss, t0 + 40.0, t1);
    eprintln!(
        "heading 30° off: RMS from 40 s {:.3} m, resets {:?}",
        rms(&e),
        r.summary
            .resets
            .iter()
            .map(|r| (
                r.time_ns as f64 * 1e-9 - t0,
                r.reason,
                r.heading_change_rad.to_degrees()
            ))
            .collect::<Vec<_>>()
    );
    assert!(rms(&e) < 3.0 * clean_rms);

    // A broken IMU (every gyro sign flipped): the heading is never aligned, and the run says so
    // instead of writing a wrong trajectory with a heading it does not have.
    let mut flipped = Walk::load();
    for s in &mut flipped.samples {
        s.gyro = -s.gyro;
    }
    let r = run(&flipped, &w.gnss, &empty, &config, false).unwrap();
    let warnings = r.summary.warnings();
    eprintln!("gyro signs flipped: {warnings:?}");
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("never aligned") && w.contains("axes")),
        "{warnings:?}"
    );
}

/// The walk's fixes with their tags moved by `dt_s` (time stamps then lag their validity by
/// `-dt_s`).
fn moved(gnss: &sins_io::GnssFile, dt_s: f64) -> sins_io::GnssFile {
    let mut out = gnss.clone();
    for f in &mut out.epochs {
        f.time_ns += (dt_s * 1e9).round() as i64;
    }
    out
}

#[test]
fn the_walk_with_the_time_offset_estimated() {
    let w = Walk::load();
    let (t0, t1) = span_s(&w.gnss);
    let mut estimating = Walk::config();
    estimating.estimate_time_offset = true;
    let start = StartConditions::default();
    let own = run(&w, &w.gnss, &start, &estimating, false).unwrap();
    let (own_offset, own_sigma) = own.summary.gnss_time_offset_s;
    // A fault injected into the real log: every tag 0.1 s early, as a receiver whose time tags
    // lag the IMU's by 0.1 s. The fixes stay the reference, compared at their true times.
    let late = moved(&w.gnss, -0.1);
    let ignored = run(&w, &late, &start, &Walk::config(), false).unwrap();
    let estimated = run(&w, &late, &start, &estimating, false).unwrap();
    let (offset, sigma) = estimated.summary.gnss_time_offset_s;
    let e_own = rms(&errors(&own, &moved(&w.gnss, own_offset), t0, t1));
    let e_ignored = rms(&errors(&ignored, &w.gnss, t0, t1));
    let e_estimated = rms(&errors(&estimated, &w.gnss, t0, t1));
    eprintln!(
        "walk, own tags: offset estimated {own_offset:.4} ± {own_sigma:.4} s, RMS horizontal {e_own:.4} m\n\
         walk, tags 0.1 s late: ignored RMS {e_ignored:.4} m ({} resets); estimated {offset:.4} ± {sigma:.4} s, RMS {e_estimated:.4} m ({} resets)",
        ignored.summary.resets.len(),
        estimated.summary.resets.len()
    );
    for m in estimated
        .summary
        .messages()
        .iter()
        .chain(estimated.summary.warnings().iter())
    {
        eprintln!("  {m}");
    }
    // The walk's own tags need no offset worth a walking step's travel.
    assert!(own_offset.abs() < 0.05 && own_sigma > 0.0 && own_sigma < 0.01);
    // The injected 0.1 s is found, to the walk's own offset within 3σ of both.
    assert!(
        (offset - 0.1 - own_offset).abs() < 3.0 * sigma.hypot(own_sigma),
        "{offset} vs {own_offset}"
    );
    assert!(
        estimated.summary.resets.len() == 1,
        "{:?}",
        estimated.summary.resets
    );
    assert!(e_estimated < e_ignored);
    assert!(e_estimated < 0.3);
}
