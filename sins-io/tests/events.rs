//! The events CSV (docs/filter.md §8.25): times read exactly, extra columns carried, and every
//! hostile file refused with the line and the field.

use sins_io::{Error, parse_event_times, read_event_times};

#[test]
fn times_are_exact_and_extra_columns_carried() {
    let e = parse_event_times(
        b"time,exposure,file\n0.1,1,a.jpg\n\n0.30000001,2,b.jpg\n",
        "e.csv",
    )
    .unwrap();
    assert_eq!(e.times_ns, vec![100_000_000, 300_000_010]);
    assert_eq!(e.extra_columns, "exposure,file");
    assert_eq!(e.extra, vec!["1,a.jpg", "2,b.jpg"]);
    assert_eq!(e.lines, vec![2, 4]);
    let bare = parse_event_times(b"time\r\n5\r\n", "e.csv").unwrap();
    assert_eq!(
        (bare.times_ns, bare.extra_columns.as_str()),
        (vec![5_000_000_000], "")
    );
}

#[test]
fn hostile_event_files_are_refused_with_the_line() {
    for (text, line, says) in [
        ("", 1, "empty file"),
        ("t\n1\n", 1, "expected `time`"),
        ("time\n", 1, "no events"),
        ("time,id\n1,a\n2\n", 3, "1 fields, expected 2"),
        ("time\n1,extra\n", 2, "2 fields, expected 1"),
        ("time\nx\n", 2, "not a time"),
        ("time\nNaN\n", 2, "not a time"),
        ("time\n2\n1\n", 3, "does not increase"),
        ("time\n2\n2\n", 3, "does not increase"),
    ] {
        let e = parse_event_times(text.as_bytes(), "e.csv").unwrap_err();
        let got = match &e {
            Error::Parse { line, .. } | Error::NonIncreasingTime { line, .. } => *line,
            other => panic!("{other:?}"),
        };
        assert_eq!(got, line, "{text:?}: {e}");
        assert!(e.to_string().contains(says), "{text:?}: {e}");
    }
    let e = read_event_times("/nonexistent/e.csv").unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
}
