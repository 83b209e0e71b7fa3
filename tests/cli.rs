//! The commands end to end on small scenarios: exit codes, messages, files, the report's JSON
//! against the run, `--help` of every command.

use std::path::{Path, PathBuf};

mod common;

use common::{suspviz, write};

const SMALL: &str = concat!(
    r#"
name = "small"
description = "small test scenario"

"#,
    common::vehicle_toml!(),
    r#"
[limits]
travel_mm = 150.0

[road]
kind = "random"
grade = "C"
duration_s = 8.0

[run]
speeds_kmh = [20.0, 40.0]
seeds = [1, 2]

[matching]
stiffness_coefficients = { from = 0.5, to = 1.5, step = 0.25 }
damping_coefficients = [0.75, 1.0, 1.25]
ratios = [1.0, 1.5, 2.0]
"#
);

fn run_small(dir: &Path) -> PathBuf {
    let scen = write(dir, "small.toml", SMALL);
    let out = dir.join("out");
    let o = suspviz()
        .args([
            "run",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("outputs in") && stdout.contains("design"),
        "{stdout}"
    );
    out.join("small")
}

#[test]
fn every_command_has_help_with_an_example() {
    for cmd in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["report", "--help"],
        vec!["replay", "--help"],
        vec!["check", "--help"],
        vec!["schema", "--help"],
    ] {
        let o = suspviz().args(&cmd).output().unwrap();
        assert!(o.status.success(), "{cmd:?}");
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains("Example: suspviz"),
            "{cmd:?} help has no example:\n{text}"
        );
    }
}

#[test]
fn run_writes_the_tables_and_report_agrees_with_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let folder = run_small(tmp.path());
    for f in [
        "indexes.parquet",
        "frequency.parquet",
        "timeseries.parquet",
        "scenario.toml",
    ] {
        assert!(folder.join(f).is_file(), "{f} missing");
    }
    let o = suspviz()
        .args(["report", folder.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((j["initial"]["stiffness_n_per_mm"].as_f64().unwrap() - 537.2).abs() < 0.05);
    assert!((j["initial"]["damping_ns_per_mm"].as_f64().unwrap() - 39.3).abs() < 0.05);
    let stages = j["stages"].as_array().unwrap();
    assert_eq!(
        stages
            .iter()
            .map(|s| s["stage"].as_str().unwrap())
            .collect::<Vec<_>>(),
        ["stiffness", "damping", "ratio"]
    );
    assert_eq!(stages[0]["unit"], "N/mm");
    assert_eq!(stages[0]["grid"].as_array().unwrap().len(), 5);
    for s in stages {
        assert!(s["feasible_ranges"].is_array() && s["chosen"].is_number());
        assert_eq!(s["feasible_ranges_per_seed"].as_object().unwrap().len(), 2);
        assert_eq!(s["chosen_indexes"].as_array().unwrap().len(), 4); // 2 speeds × 2 seeds
    }
    // The design is the ratio stage's choice, with the geometric-mean split.
    let d = &j["design"];
    let (t, c, r) = (
        d["tension_damping_ns_per_mm"].as_f64().unwrap(),
        d["compression_damping_ns_per_mm"].as_f64().unwrap(),
        d["ratio"].as_f64().unwrap(),
    );
    assert!((t / c - r).abs() < 1e-9);
    assert!((r - stages[2]["chosen"].as_f64().unwrap()).abs() < 1e-12);
    assert!(((t * c).sqrt() - stages[1]["chosen"].as_f64().unwrap()).abs() < 1e-9);
    assert!(
        (d["stiffness_n_per_mm"].as_f64().unwrap() - stages[0]["chosen"].as_f64().unwrap()).abs()
            < 1e-9
    );

    // Table and markdown forms name the stages and the design.
    for fmt in ["table", "markdown"] {
        let o = suspviz()
            .args(["report", folder.to_str().unwrap(), "--format", fmt])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success() && text.contains("Stage stiffness") && text.contains("Design"),
            "{text}"
        );
    }
    // The report works on a copied folder (it reads only the tables).
    let copy = tmp.path().join("copied");
    std::fs::create_dir(&copy).unwrap();
    for f in ["indexes.parquet", "frequency.parquet"] {
        std::fs::copy(folder.join(f), copy.join(f)).unwrap();
    }
    let o2 = suspviz()
        .args(["report", copy.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        serde_json::from_slice::<serde_json::Value>(&o2.stdout).unwrap(),
        j
    );

    // Re-simulating from the stored scenario reproduces every index bit for bit.
    let v = suspviz()
        .args(["replay", "--verify", folder.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    assert!(String::from_utf8_lossy(&v.stdout).contains("verified"));
}

/// `replay --verify` fails on a folder whose indexes are not what the stored scenario gives,
/// and says which suspviz wrote it when that is another version.
#[test]
fn replay_verify_fails_on_a_changed_index_and_names_the_writer() {
    use std::sync::Arc;

    use arrow::array::{Array, AsArray, Float64Array, RecordBatch};
    use arrow::datatypes::Float64Type;

    let tmp = tempfile::tempdir().unwrap();
    let folder = run_small(tmp.path());
    // index1 of the first row moved by 0.01, and the table said to be another version's.
    rewrite_indexes(
        &folder.join("indexes.parquet"),
        Some("0.0.1"),
        &|b: RecordBatch| {
            let col = b.schema().index_of("index1").unwrap();
            let old = b.column(col).as_primitive::<Float64Type>();
            let changed: Float64Array = (0..old.len())
                .map(|i| {
                    old.is_valid(i)
                        .then(|| old.value(i) + if i == 0 { 0.01 } else { 0.0 })
                })
                .collect();
            let mut cols = b.columns().to_vec();
            cols[col] = Arc::new(changed);
            RecordBatch::try_new(b.schema(), cols).unwrap()
        },
    );

    let v = suspviz()
        .args(["replay", "--verify", folder.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&v.stderr);
    assert_eq!(v.status.code(), Some(1), "{err}");
    assert!(
        err.contains("1 of ") && err.contains("rows differ"),
        "{err}"
    );
    // The row is named with its first differing column and both values.
    assert!(
        err.contains("differs: stage ")
            && err.contains(": index1 stored ")
            && err.contains(", re-simulated "),
        "{err}"
    );
    assert!(err.contains("written by suspviz 0.0.1"), "{err}");
}

/// `indexes.parquet` rewritten through `edit`, its metadata (the stored scenario) kept.
fn rewrite_indexes(
    path: &Path,
    version: Option<&str>,
    edit: &dyn Fn(arrow::array::RecordBatch) -> arrow::array::RecordBatch,
) {
    use parquet::arrow::ArrowWriter;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    let builder =
        ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(path).unwrap()).unwrap();
    // With `version`, the table says another suspviz version wrote it.
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| match version {
                    Some(v) if k.key == "suspviz.version" => {
                        KeyValue::new(k.key.clone(), v.to_string())
                    }
                    _ => k.clone(),
                })
                .collect::<Vec<_>>()
        });
    let batches: Vec<_> = builder.build().unwrap().collect::<Result<_, _>>().unwrap();
    let all = arrow::compute::concat_batches(&batches[0].schema(), &batches).unwrap();
    let edited = edit(all);
    let props = WriterProperties::builder()
        .set_key_value_metadata(kv)
        .build();
    let mut w = ArrowWriter::try_new(
        std::fs::File::create(path).unwrap(),
        edited.schema(),
        Some(props),
    )
    .unwrap();
    w.write(&edited).unwrap();
    w.close().unwrap();
}

/// `report` and `replay --verify` refuse an edited `indexes.parquet` by name (exit 2) instead
/// of judging the points on what is left: a column every version writes dropped (it read as
/// nulls, and the report chose another design), a stage's rows cut, a point's rows doubled.
#[test]
fn an_edited_index_table_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let folder = run_small(tmp.path());
    let path = folder.join("indexes.parquet");
    let original = std::fs::read(&path).unwrap();
    let drop_index5 = |mut b: arrow::array::RecordBatch| {
        b.remove_column(b.schema().index_of("index5").unwrap());
        b
    };
    // The stiffness stage's 5 points × 4 cells, then 2 of the damping stage's 3 points.
    let stiffness_only = |b: arrow::array::RecordBatch| b.slice(0, 20);
    let damping_cut = |b: arrow::array::RecordBatch| b.slice(0, 28);
    let doubled = |b: arrow::array::RecordBatch| {
        arrow::compute::concat_batches(&b.schema(), &[b.clone(), b.slice(0, 1)]).unwrap()
    };
    let cases: [(
        &dyn Fn(arrow::array::RecordBatch) -> arrow::array::RecordBatch,
        &str,
    ); 4] = [
        (&drop_index5, "no column index5"),
        (&stiffness_only, "no rows of stage damping"),
        (&damping_cut, "stage damping has 2 points, the scenario's 3"),
        (&doubled, "stage stiffness point 0 has 5 rows, expected 4"),
    ];
    for (edit, said) in cases {
        std::fs::write(&path, &original).unwrap();
        rewrite_indexes(&path, None, edit);
        for args in [
            vec!["report"],
            vec!["report", "--format", "json"],
            vec!["replay", "--verify"],
        ] {
            let o = suspviz().args(&args).arg(&folder).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?} ({said}): {err}");
            assert!(
                err.contains(said) && err.contains("indexes.parquet"),
                "{args:?}: {err}"
            );
            assert!(
                o.stdout.is_empty(),
                "{args:?}: a refused report prints nothing"
            );
        }
    }
}

#[test]
fn replay_without_a_viewer_says_how_to_get_one() {
    let tmp = tempfile::tempdir().unwrap();
    let rrd = tmp.path().join("x.rrd");
    std::fs::write(&rrd, b"").unwrap();
    let o = suspviz()
        .args(["replay", rrd.to_str().unwrap()])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("pip install rerun-sdk==0.36.3"));
}

#[test]
fn check_prints_the_plan_and_rejects_bad_files() {
    let tmp = tempfile::tempdir().unwrap();
    let good = write(tmp.path(), "small.toml", SMALL);
    let o = suspviz()
        .args(["check", good.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    // 5 + 3 + 3 points × 2 speeds × 2 seeds × 2 loads = 88 runs, 8000 steps each.
    assert!(
        text.contains("88 runs") && text.contains("7.040e5 run-steps") && text.contains("about"),
        "{text}"
    );
    // A two-axle scenario gives its size and time too, at the two-axle kernel's rate.
    let truck =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/truck_two_axle.toml");
    let o = suspviz()
        .args(["check", truck.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    let total = text
        .lines()
        .find(|l| l.trim_start().starts_with("total "))
        .unwrap_or_else(|| panic!("no total line: {text}"));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let steps: f64 = total.split_whitespace().nth(3).unwrap().parse().unwrap();
    let want = steps / (suspviz::app::ESTIMATED_VEHICLE_STEPS_PER_S_PER_CORE * cores);
    let about: f64 = total
        .split("about ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no estimate: {total}"));
    assert!(
        total.contains("2376 runs")
            && (about - want).abs() <= 0.051
            && total.ends_with(&format!("s on {cores} cores")),
        "{total}: expected about {want:.2} s"
    );
    let bad = write(
        tmp.path(),
        "bad.toml",
        &SMALL.replace(
            "sprung_mass_full_kg = 4200.0",
            "sprung_mass_full_kg = -4200.0",
        ),
    );
    let o = suspviz()
        .args(["check", good.to_str().unwrap(), bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.toml:7:23:")
            && err.contains("vehicle.sprung_mass_full_kg")
            && err.contains("-4200"),
        "{err}"
    );
}

/// `--jobs` outside 1–1024 is refused before any work (100000 once hung the run while it
/// made the threads), naming the option and the value, with exit code 2.
#[test]
fn jobs_out_of_range_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let good = write(tmp.path(), "small.toml", SMALL);
    let out = tmp.path().join("out");
    for (cmd, jobs) in [("run", "0"), ("run", "100000"), ("merge", "2000")] {
        let target = if cmd == "run" { &good } else { &out };
        let mut args = vec![cmd, target.to_str().unwrap(), "--jobs", jobs];
        if cmd == "run" {
            args.extend(["--out", out.to_str().unwrap()]);
        }
        let o = suspviz()
            .args(&args)
            .timeout(std::time::Duration::from_secs(60))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd} --jobs {jobs}: {err}");
        assert!(
            err.contains("--jobs") && err.contains(jobs) && err.contains("1..=1024"),
            "{cmd} --jobs {jobs}: {err}"
        );
        assert!(!out.exists(), "{cmd} --jobs {jobs} wrote {}", out.display());
    }
}

/// A `--decimate` beyond the shortest run's steps would keep no sample: refused with exit
/// code 2, naming the value and the most it can be; without time series it does not matter.
#[test]
fn a_decimation_that_keeps_no_sample_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let good = write(tmp.path(), "small.toml", SMALL);
    let out = tmp.path().join("out");
    let run = |extra: &[&str]| {
        suspviz()
            .args([
                "run",
                good.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "-q",
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    // SMALL's runs have 8000 steps.
    let o = run(&["--decimate", "8001"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--decimate 8001") && err.contains("at most 8000"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run wrote {}", out.display());
    let o = run(&["--decimate", "8001", "--timeseries", "none"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn schema_is_json_schema_naming_every_section() {
    let o = suspviz().arg("schema").output().unwrap();
    assert!(o.status.success());
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Either layout: the quarter car's scenario or the two-axle vehicle's.
    assert_eq!(j["anyOf"].as_array().unwrap().len(), 2);
    let props = j["$defs"]["RawScenario"]["properties"].as_object().unwrap();
    for k in [
        "name", "vehicle", "limits", "initial", "road", "run", "matching", "design",
    ] {
        assert!(props.contains_key(k), "schema lacks {k}");
    }
    assert!(j.to_string().contains("tire_stiffness_n_per_mm"));
    let two_axle = j["$defs"]["RawVehicleScenario"]["properties"]
        .as_object()
        .unwrap();
    for k in ["vehicle", "axle", "seat", "design", "matching", "map"] {
        assert!(two_axle.contains_key(k), "the two-axle schema lacks {k}");
    }
}

#[test]
fn grid_steps_do_not_drift() {
    let s = suspviz::parse(
        Path::new("g.toml"),
        &SMALL.replace("step = 0.25", "step = 0.05"),
    )
    .unwrap();
    let suspviz::Plan::Matching {
        stiffness_coefficients: a,
        ..
    } = &s.plan
    else {
        panic!("matching")
    };
    assert_eq!(a.len(), 21);
    assert_eq!(*a.last().unwrap(), 1.5);
    assert_eq!(a[10], 1.0);
}

#[test]
fn a_design_scenario_evaluates_one_design() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SMALL.split("[matching]").next().unwrap().to_string()
        + "[design]\nstiffness_n_per_mm = 400.0\ntension_damping_ns_per_mm = 33.07\ncompression_damping_ns_per_mm = 22.05\n";
    let scen = write(tmp.path(), "d.toml", &text);
    let out = tmp.path().join("out");
    let o = suspviz()
        .args([
            "run",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = suspviz()
        .args([
            "report",
            out.join("small").to_str().unwrap(),
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["stages"][0]["stage"], "design");
    assert!((j["design"]["ratio"].as_f64().unwrap() - 33.07 / 22.05).abs() < 1e-9);
}

/// Every shipped scenario runs as it is and yields a report with a design.
#[test]
fn every_shipped_scenario_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let mut names = Vec::new();
    for e in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let out = tmp.path().join("out");
        let o = suspviz()
            .args([
                "run",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let folder = out.join(&name);
        let text = std::fs::read_to_string(&path).unwrap();
        if text.contains("layout = \"two_axle\"") {
            // A two-axle vehicle: its tables, its recordings, its report in four formats and
            // its design.
            for f in [
                "indexes.parquet",
                "frequency.parquet",
                "timeseries.parquet",
                "indexes.rrd",
                "timeseries.rrd",
                "report.txt",
                "report.md",
                "report.json",
                "report.html",
                "scenario.toml",
            ] {
                assert!(folder.join(f).is_file(), "{name}: {f} missing");
            }
            let o = suspviz()
                .args(["report", folder.to_str().unwrap(), "--format", "json"])
                .output()
                .unwrap();
            let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            for axle in ["front", "rear"] {
                assert!(j["design"][axle][0].as_f64().unwrap() > 0.0, "{name}");
            }
            // Stages or a map: their recording, and the report's six sweeps or its map.
            if text.contains("[matching]") || text.contains("[map]") {
                assert!(
                    folder.join("sweeps.rrd").is_file(),
                    "{name}: sweeps.rrd missing"
                );
                for axle in ["front", "rear"] {
                    assert!(j["initial"][axle]["stiffness_n_per_mm"].as_f64().unwrap() > 0.0);
                }
            }
            if text.contains("[matching]") {
                assert_eq!(j["stages"].as_array().unwrap().len(), 6, "{name}");
            }
            if text.contains("[map]") {
                assert!(j["map"]["x_values"].as_array().is_some(), "{name}");
            }
            assert_eq!(j["loads"].as_array().unwrap().len(), 2, "{name}");
            names.push(name);
            continue;
        }
        for f in [
            "indexes.parquet",
            "frequency.parquet",
            "timeseries.parquet",
            "sweeps.rrd",
            "timeseries.rrd",
        ] {
            assert!(folder.join(f).is_file(), "{name}: {f} missing");
        }
        let o = suspviz()
            .args(["report", folder.to_str().unwrap(), "--format", "json"])
            .output()
            .unwrap();
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(
            j["design"]["stiffness_n_per_mm"].as_f64().unwrap() > 0.0,
            "{name}"
        );
        // A matching scenario walks the three stages; a [design] scenario (pothole) has one.
        // A map alone (map_study) has none.
        let stages = if text.contains("\n[design]") {
            1
        } else if text.contains("\n[matching]") {
            3
        } else {
            0
        };
        assert_eq!(j["stages"].as_array().unwrap().len(), stages, "{name}");
        names.push(name);
    }
    names.sort();
    assert_eq!(
        names,
        [
            "air_spring",
            "c_grade",
            "dyno_damper",
            "haul_road",
            "hybrid_ad",
            "hybrid_ad_map",
            "hybrid_ad_seeds",
            "map_study",
            "pave",
            "pothole",
            "pulse_train",
            "random_pulse",
            "sine",
            "single_pulse",
            "truck_front_quarter",
            "truck_limits",
            "truck_rear_quarter",
            "truck_two_axle",
            "truck_two_axle_design",
            "truck_two_axle_map"
        ]
    );
}

/// `--spawn` without a viewer on PATH still writes everything and says how to get one.
#[test]
fn spawn_without_a_viewer_still_writes_the_recording() {
    let tmp = tempfile::tempdir().unwrap();
    let scen = write(tmp.path(), "small.toml", SMALL);
    let out = tmp.path().join("out");
    let o = suspviz()
        .args([
            "run",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--spawn",
            "--quiet",
        ])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("pip install rerun-sdk==0.36.3"));
    for f in ["indexes.parquet", "sweeps.rrd", "timeseries.rrd"] {
        assert!(out.join("small").join(f).is_file(), "{f}");
    }
}

/// `report --format html -o FILE`: one page with an inline SVG per figure, scenario text
/// escaped, no URL at all; an unwritable destination is exit 1 naming it, with nothing left.
#[test]
fn report_html_writes_one_self_contained_page() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SMALL.replace(
        r#"description = "small test scenario""#,
        r#"description = "a <b>bold</b> & \"quoted\" claim""#,
    );
    let scen = write(tmp.path(), "small.toml", &text);
    let out = tmp.path().join("out");
    let o = suspviz()
        .args([
            "run",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let folder = out.join("small");
    let o = suspviz()
        .args(["report", folder.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let stages = j["stages"].as_array().unwrap().len();

    let page = tmp.path().join("report.html");
    let o = suspviz()
        .args([
            "report",
            folder.to_str().unwrap(),
            "--format",
            "html",
            "-o",
            page.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty(), "with -o nothing goes to stdout");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    // Index1-7 and the frequencies per stage, the transmissibility once.
    assert_eq!(html.matches("<svg").count(), 2 * stages + 1);
    assert_eq!(html.matches("</svg>").count(), 2 * stages + 1);
    assert_eq!(html.matches("<section class=\"stage\"").count(), stages);
    assert!(!html.contains("http"), "the page must refer to no network");
    assert!(
        html.contains("a &lt;b&gt;bold&lt;/b&gt; &amp; &quot;quoted&quot; claim"),
        "description not escaped"
    );
    assert!(!html.contains("<b>bold</b>"));
    // The same page on stdout without -o.
    let o = suspviz()
        .args(["report", folder.to_str().unwrap(), "--format", "html"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(String::from_utf8(o.stdout).unwrap(), html);

    // Unwritable destinations: a missing folder, a folder itself.
    let before: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    for bad in [tmp.path().join("no/such/dir/report.html"), out.clone()] {
        let o = suspviz()
            .args([
                "report",
                folder.to_str().unwrap(),
                "--format",
                "html",
                "-o",
                bad.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        // A folder that is not there, or a folder given as the file: bad input.
        assert_eq!(o.status.code(), Some(2), "{}", bad.display());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(bad.to_str().unwrap()),
            "the error names the path: {err}"
        );
    }
    let after: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(before, after, "a failed write leaves nothing behind");
    assert!(!tmp.path().join("no").exists());
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        1,
        "nothing left beside the recording folder"
    );
}

/// Piped into a reader that stops early (`| head`), a command stops quietly: no panic.
#[test]
fn a_closed_pipe_ends_the_report_quietly() {
    use std::io::Read;
    use std::process::Stdio;
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_small(tmp.path());
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("suspviz"))
        .args(["report", dir.to_str().unwrap(), "--format", "html"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 64];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The page is far larger than a pipe's buffer: the rest of it meets a closed pipe.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(first.starts_with(b"<!DOCTYPE html>"));
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.status.success(), "a report cut short is not a success");
}

/// `--shard` splits a map alone: a two-axle design is refused, by name, with exit code 2 and
/// nothing written (tests/shard.rs shards a two-axle map).
#[test]
fn shard_is_refused_for_a_two_axle_design() {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/bad_scenarios/valid/two_axle.toml"),
    )
    .unwrap();
    let scen = write(tmp.path(), "design.toml", &base);
    let out = tmp.path().join("out");
    let o = suspviz()
        .args([
            "run",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(["--shard", "0/2"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("design.toml") && err.contains("[design] is one point"),
        "{err}"
    );
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
}

/// Bad input given on the command line, or a file that is not what it should be: exit code 2
/// and a message naming the path or the option and the value, never exit 1.
#[test]
fn bad_paths_and_values_on_the_command_line_are_refused_with_code_2() {
    let tmp = tempfile::tempdir().unwrap();
    let refused = |args: &[&str], words: &[&str]| {
        let o = suspviz().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for w in words {
            assert!(err.contains(w), "{args:?}: {w:?} is not in: {err}");
        }
    };
    let missing = tmp.path().join("does_not_exist");
    refused(
        &["replay", missing.to_str().unwrap()],
        &["does_not_exist", "cannot read"],
    );
    let scen = write(tmp.path(), "small.toml", SMALL);
    refused(
        &["replay", scen.to_str().unwrap()],
        &["small.toml", "not a recording"],
    );
    refused(
        &["road", scen.to_str().unwrap(), "--speed-kmh", "1e308"],
        &["--speed-kmh 1e308", "500"],
    );

    // A recording whose table was cut short (a copy interrupted, a full disk elsewhere).
    let rec = run_small(tmp.path());
    let table = rec.join("indexes.parquet");
    let bytes = std::fs::read(&table).unwrap();
    std::fs::write(&table, &bytes[..bytes.len() / 2]).unwrap();
    refused(
        &["report", rec.to_str().unwrap()],
        &["indexes.parquet", "not a readable Parquet file"],
    );
    std::fs::write(&table, b"").unwrap();
    refused(
        &["report", rec.to_str().unwrap()],
        &["indexes.parquet", "not a readable Parquet file"],
    );
}

/// `report -o` writes through a link to the file it names (the link stays), and never over a
/// table or a recording: that is refused with code 2 and the file is left as it was.
#[test]
fn report_o_keeps_a_link_and_refuses_a_table() {
    let tmp = tempfile::tempdir().unwrap();
    let rec = run_small(tmp.path());
    let table = rec.join("indexes.parquet");
    let before = std::fs::read(&table).unwrap();
    let o = suspviz()
        .args([
            "report",
            rec.to_str().unwrap(),
            "-o",
            table.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("indexes.parquet") && err.contains("not a report"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&table).unwrap(),
        before,
        "the table is untouched"
    );

    let real = tmp.path().join("real.md");
    let link = tmp.path().join("link.md");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    std::fs::write(&real, "old").unwrap();
    let o = suspviz()
        .args([
            "report",
            rec.to_str().unwrap(),
            "--format",
            "markdown",
            "-o",
        ])
        .arg(&link)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(link.is_symlink(), "the link stays a link");
    let text = std::fs::read_to_string(&real).unwrap();
    assert!(text.starts_with('#') && text.len() > 100, "{text}");
}
