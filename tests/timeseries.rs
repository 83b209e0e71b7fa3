//! What a default run writes: with more than three seeds the selected time series are the
//! first seed's alone (a default run writes what a person looks at), and `--timeseries all`
//! still traces every seed. Read back with the parquet crate alone, not suspviz's reader.

mod common;

use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow::array::AsArray;
use arrow::datatypes::Int64Type;
use common::suspviz;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The seeds that occur in `timeseries.parquet` of `folder`.
fn traced_seeds(folder: &Path) -> BTreeSet<i64> {
    let file = File::open(folder.join("timeseries.parquet")).unwrap();
    let mut seeds = BTreeSet::new();
    for batch in ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap()
    {
        let b = batch.unwrap();
        let col = b.column_by_name("seed").expect("a seed column");
        seeds.extend(col.as_primitive::<Int64Type>().values().iter().copied());
    }
    seeds
}

/// The size of every file below `dir`, bytes.
fn size(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let m = e.metadata().unwrap();
            if m.is_dir() { size(&e.path()) } else { m.len() }
        })
        .sum()
}

/// `scenario` with its seeds replaced by `seeds` and its roads shortened to `duration_s`
/// per segment, written into `dir`.
fn with_seeds(dir: &Path, seeds: &[u64], duration_s: f64) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/hybrid_ad.toml")).unwrap();
    let seeds: Vec<String> = seeds.iter().map(|s| s.to_string()).collect();
    let text = text
        .replace("seeds = [1]", &format!("seeds = [{}]", seeds.join(", ")))
        .replace("duration_s = 30.0", &format!("duration_s = {duration_s}"));
    assert!(
        text.contains(&format!("seeds = [{}]", seeds.join(", "))) && !text.contains("30.0 }"),
        "the scenario's seeds and durations were replaced"
    );
    common::write(dir, "seeds.toml", &text)
}

fn run(file: &Path, out: &Path, extra: &[&str]) -> PathBuf {
    let o = suspviz()
        .arg("run")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join("hybrid_ad")
}

#[test]
fn more_than_three_seeds_trace_the_first_seed_by_default_and_all_on_request() {
    let tmp = tempfile::tempdir().unwrap();
    let four = with_seeds(tmp.path(), &[7, 1, 3, 2], 2.0);
    let default = run(&four, &tmp.path().join("default"), &[]);
    assert_eq!(
        traced_seeds(&default),
        BTreeSet::from([7]),
        "the first seed in the scenario's order"
    );
    let all = run(&four, &tmp.path().join("all"), &["--timeseries", "all"]);
    assert_eq!(traced_seeds(&all), BTreeSet::from([1, 2, 3, 7]));

    let three = common::write(
        tmp.path(),
        "three.toml",
        &std::fs::read_to_string(&four)
            .unwrap()
            .replace("seeds = [7, 1, 3, 2]", "seeds = [7, 1, 3]"),
    );
    let selected = run(&three, &tmp.path().join("three"), &[]);
    assert_eq!(
        traced_seeds(&selected),
        BTreeSet::from([1, 3, 7]),
        "three seeds are all traced"
    );
}

#[test]
fn the_shipped_ten_seed_study_writes_at_most_120_mb_by_default() {
    let tmp = tempfile::tempdir().unwrap();
    let o = suspviz()
        .arg("run")
        .arg(repo().join("scenarios/hybrid_ad_seeds.toml"))
        .arg("--out")
        .arg(tmp.path())
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let folder = tmp.path().join("hybrid_ad_seeds");
    let bytes = size(&folder);
    assert!(bytes <= 120 << 20, "{} MB written", bytes >> 20);
    assert_eq!(
        traced_seeds(&folder).len(),
        1,
        "the first seed's time series alone"
    );
}
