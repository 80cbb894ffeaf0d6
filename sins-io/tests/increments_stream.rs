//! The increments CSV read in passes gives what the in-memory reader gives: the same samples
//! and intervals, the same irregularities, the same errors on the same lines.

use std::path::PathBuf;

use sins_io::IncrementCsvStream;
use sins_io::{CsvGaps, read_increments_csv_with};

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sins-csv-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn shipped() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sins-nav/examples/data/drive_raw.csv"
    ))
}

fn same(path: &PathBuf, gaps: CsvGaps) {
    let batch = read_increments_csv_with(path, gaps);
    let stream = IncrementCsvStream::open(path, gaps);
    match (batch, stream) {
        (Ok(b), Ok(s)) => {
            assert_eq!(s.nominal_interval_ns(), b.nominal_interval_ns);
            assert_eq!(s.irregularities(), &b.irregularities[..]);
            assert_eq!(s.len(), b.samples.len());
            for pass in 0..2 {
                let rows: Vec<_> = s.samples().unwrap().collect::<Result<_, _>>().unwrap();
                assert_eq!(rows, b.samples, "pass {pass}");
            }
            assert_eq!(
                s.span_ns(),
                (b.samples[0].time_ns, b.samples.last().unwrap().time_ns)
            );
        }
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
        (Err(a), Ok(s)) => {
            // A malformed value is found by the samples pass.
            let e = s
                .samples()
                .unwrap()
                .find_map(|r| r.err())
                .expect("the stream must fail too");
            assert_eq!(a.to_string(), e.to_string());
        }
        (Ok(_), Err(e)) => panic!("the stream refused what the reader accepts: {e}"),
    }
}

#[test]
fn the_stream_reads_what_the_reader_reads() {
    same(&shipped(), CsvGaps::Refuse);
    let text = std::fs::read_to_string(shipped()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let edit = |f: &dyn Fn(&mut Vec<String>)| {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        f(&mut l);
        l.join("\n") + "\n"
    };
    let dropped = edit(&|l| {
        l.remove(500);
        l.remove(900);
        l.remove(900);
    });
    for gaps in [CsvGaps::Refuse, CsvGaps::Accept] {
        same(&scratch("dropped.csv", &dropped), gaps);
    }
    same(
        &scratch("bom.csv", &format!("\u{feff}{text}")),
        CsvGaps::Refuse,
    );
    same(
        &scratch(
            "nan.csv",
            &edit(&|l| l[700] = l[700].replacen(',', ",NaN,", 1)),
        ),
        CsvGaps::Refuse,
    );
    same(
        &scratch("back.csv", &edit(&|l| l.swap(300, 301))),
        CsvGaps::Refuse,
    );
    same(
        &scratch("fields.csv", &edit(&|l| l[40] = format!("{},1", l[40]))),
        CsvGaps::Refuse,
    );
    same(
        &scratch("blank.csv", &edit(&|l| l.insert(10, String::new()))),
        CsvGaps::Refuse,
    );
    same(
        &scratch(
            "short.csv",
            &(lines[0].to_string() + "\n" + lines[1] + "\n"),
        ),
        CsvGaps::Refuse,
    );
    assert!(IncrementCsvStream::open("/nonexistent/x.csv", CsvGaps::Refuse).is_err());
}
