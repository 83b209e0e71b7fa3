//! Sharded maps (`run --shard`, `merge`): the merged folder against the unsharded run's,
//! value for value, whether the shards come from the flag or from each job array's
//! environment; and the refusals, each naming what it refuses.

mod common;

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow::array::{Array, AsArray, RecordBatch};
use arrow::datatypes::{Float64Type, Int32Type, Int64Type};
use common::{suspviz, write};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

const MAP: &str = concat!(
    "name = \"shard_test\"\n",
    common::vehicle_toml!(),
    r#"
[limits]
travel_mm = 150.0

[road]
kind = "random"
grade = "D"
duration_s = 3.0

[run]
speeds_kmh = [20.0, 40.0]
seeds = [1, 2]

[map]
x = "stiffness"
y = "damping"
x_coefficients = { from = 0.5, to = 1.5, step = 0.25 }
y_coefficients = { from = 0.5, to = 1.5, step = 0.25 }
ratio = 1.5
feasible_share = 0.5
"#
);

/// Every variable a job array may set: cleared around each command, so a test run inside a
/// cluster job sees only what the test sets.
const ARRAY_VARS: [&str; 8] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
    "AWS_BATCH_JOB_ARRAY_SIZE",
    "SUSPVIZ_UNUSED",
];

fn cmd(args: &[&str], env: &[(&str, String)]) -> std::process::Output {
    let mut c = suspviz();
    for v in ARRAY_VARS {
        c.env_remove(v);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    c.args(args).output().unwrap()
}

fn ok(args: &[&str], env: &[(&str, String)]) -> String {
    let o = cmd(args, env);
    assert!(
        o.status.success(),
        "suspviz {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit code 2 and the error message.
fn refused(args: &[&str], env: &[(&str, String)]) -> String {
    let o = cmd(args, env);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(
        o.status.code(),
        Some(2),
        "suspviz {args:?}: expected exit 2, got {:?}: {err}",
        o.status.code()
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A table's record batches, whole.
fn batches(path: &Path) -> Vec<RecordBatch> {
    let r = ParquetRecordBatchReaderBuilder::try_new(
        File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap()
    .build()
    .unwrap();
    r.map(|b| b.unwrap()).collect()
}

/// One batch of all rows.
fn table(path: &Path) -> RecordBatch {
    let b = batches(path);
    arrow::compute::concat_batches(&b[0].schema(), &b).unwrap()
}

/// The two folders' tables hold the same columns with the same values (floats by their
/// bits), the same schema metadata, and the same scenario.toml.
fn assert_same_folder(whole: &Path, merged: &Path, tables: &[&str]) {
    for t in tables {
        let (a, b) = (table(&whole.join(t)), table(&merged.join(t)));
        assert_eq!(a.schema(), b.schema(), "{t}: schema and metadata");
        assert_eq!(a.num_rows(), b.num_rows(), "{t}: rows");
        assert!(a.num_rows() > 0, "{t} is empty");
        for (i, f) in a.schema().fields().iter().enumerate() {
            let (x, y) = (a.column(i), b.column(i));
            if let (Some(x), Some(y)) = (
                x.as_primitive_opt::<Float64Type>(),
                y.as_primitive_opt::<Float64Type>(),
            ) {
                let bits = |c: &arrow::array::Float64Array| -> Vec<Option<u64>> {
                    c.iter().map(|v| v.map(f64::to_bits)).collect()
                };
                assert_eq!(bits(x), bits(y), "{t}: column {} differs", f.name());
            } else {
                assert_eq!(x, y, "{t}: column {} differs", f.name());
            }
        }
    }
    assert_eq!(
        std::fs::read(whole.join("scenario.toml")).unwrap(),
        std::fs::read(merged.join("scenario.toml")).unwrap()
    );
    for f in ["sweeps.rrd", "timeseries.rrd"] {
        assert_eq!(
            whole.join(f).exists(),
            merged.join(f).exists(),
            "{f}: present in one folder only"
        );
    }
}

struct Setup {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
    scenario: PathBuf,
}

fn setup() -> Setup {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_owned();
    let scenario = write(&dir, "shard_test.toml", MAP);
    Setup {
        _tmp: tmp,
        dir,
        scenario,
    }
}

/// The unsharded run's folder with these options.
fn whole(st: &Setup, ts: &str) -> PathBuf {
    let out = st.dir.join(format!("whole-{ts}"));
    ok(
        &[
            "run",
            s(&st.scenario),
            "--out",
            s(&out),
            "--quiet",
            "--timeseries",
            ts,
        ],
        &[],
    );
    out.join("shard_test")
}

#[test]
fn shards_by_flag_merge_into_exactly_the_unsharded_folder() {
    let st = setup();
    let whole = whole(&st, "selected");
    let out = st.dir.join("sharded");
    let mut shard_rows = 0;
    for i in 0..4 {
        let said = ok(
            &[
                "run",
                s(&st.scenario),
                "--out",
                s(&out),
                "--shard",
                &format!("{i}/4"),
            ],
            &[],
        );
        assert!(said.contains(&format!("shard {i}/4")), "{said}");
        let dir = out.join(format!("shard_test/shards/{i}-of-4"));
        for f in ["indexes.parquet", "runs.parquet", "shard.json"] {
            assert!(dir.join(f).is_file(), "{} lacks {f}", dir.display());
        }
        shard_rows += table(&dir.join("indexes.parquet")).num_rows();
    }
    let merged = out.join("shard_test");
    // Before the merge: the shards' rows already cover every cell once, with its indexes.
    let w = table(&whole.join("indexes.parquet"));
    assert_eq!(shard_rows, w.num_rows());
    let key_of = |b: &RecordBatch, r: usize| {
        let col = |n: &str| b.column_by_name(n).unwrap().clone();
        (
            col("point").as_primitive::<Int32Type>().value(r),
            col("speed_kmh")
                .as_primitive::<Float64Type>()
                .value(r)
                .to_bits(),
            col("seed").as_primitive::<Int64Type>().value(r),
        )
    };
    let index1 = |b: &RecordBatch, r: usize| {
        b.column_by_name("index1")
            .unwrap()
            .as_primitive::<Float64Type>()
            .value(r)
            .to_bits()
    };
    let want: BTreeMap<_, _> = (0..w.num_rows())
        .map(|r| (key_of(&w, r), index1(&w, r)))
        .collect();
    for i in 0..4 {
        let b = table(&out.join(format!("shard_test/shards/{i}-of-4/indexes.parquet")));
        for r in 0..b.num_rows() {
            assert_eq!(
                want.get(&key_of(&b, r)),
                Some(&index1(&b, r)),
                "shard {i} row {r}"
            );
        }
    }
    let said = ok(&["merge", s(&merged)], &[]);
    assert!(said.contains("merged 4 shards"), "{said}");
    assert_same_folder(
        &whole,
        &merged,
        &["indexes.parquet", "frequency.parquet", "timeseries.parquet"],
    );
    assert!(
        merged.join("shards/3-of-4/runs.parquet").is_file(),
        "the merge keeps the shards"
    );
    // The report reads the merged folder as it reads the unsharded one.
    let report = |d: &Path| ok(&["report", s(d), "--format", "json"], &[]);
    assert_eq!(report(&whole), report(&merged));
    // A second merge gives the same folder again.
    ok(&["merge", s(&merged), "--quiet"], &[]);
    assert_same_folder(
        &whole,
        &merged,
        &["indexes.parquet", "frequency.parquet", "timeseries.parquet"],
    );
}

#[test]
fn shards_from_each_job_array_environment_merge_into_the_unsharded_folder() {
    let st = setup();
    let whole = whole(&st, "none");
    type Env = Box<dyn Fn(usize) -> Vec<(&'static str, String)>>;
    let families: [(&str, Env, &[&str]); 4] = [
        // An array submitted as --array=3-5: the task ids start at 3.
        (
            "slurm",
            Box::new(|i| {
                vec![
                    ("SLURM_ARRAY_TASK_ID", (3 + i).to_string()),
                    ("SLURM_ARRAY_TASK_MIN", "3".into()),
                    ("SLURM_ARRAY_TASK_COUNT", "3".into()),
                ]
            }),
            &[],
        ),
        // --array=0-4:2: ids 0, 2, 4.
        (
            "slurm-step",
            Box::new(|i| {
                vec![
                    ("SLURM_ARRAY_TASK_ID", (2 * i).to_string()),
                    ("SLURM_ARRAY_TASK_STEP", "2".into()),
                    ("SLURM_ARRAY_TASK_MIN", "0".into()),
                    ("SLURM_ARRAY_TASK_COUNT", "3".into()),
                ]
            }),
            &[],
        ),
        (
            "k8s",
            Box::new(|i| vec![("JOB_COMPLETION_INDEX", i.to_string())]),
            &["--shard-count", "3"],
        ),
        (
            "aws",
            Box::new(|i| {
                vec![
                    ("AWS_BATCH_JOB_ARRAY_INDEX", i.to_string()),
                    ("AWS_BATCH_JOB_ARRAY_SIZE", "3".into()),
                ]
            }),
            &[],
        ),
    ];
    for (name, env, extra) in &families {
        let out = st.dir.join(name);
        for i in 0..3 {
            let mut args = vec![
                "run",
                s(&st.scenario),
                "--out",
                s(&out),
                "--timeseries",
                "none",
            ];
            args.extend_from_slice(extra);
            let said = ok(&args, &env(i));
            assert!(said.contains(&format!("shard {i}/3")), "{name}: {said}");
        }
        ok(&["merge", s(&out.join("shard_test")), "--quiet"], &[]);
        assert_same_folder(
            &whole,
            &out.join("shard_test"),
            &["indexes.parquet", "frequency.parquet"],
        );
        assert!(
            !out.join("shard_test/timeseries.parquet").exists(),
            "{name}: --timeseries none carried to the merge"
        );
    }
}

#[test]
fn bad_shard_flags_and_environments_are_refused_by_name() {
    let st = setup();
    let out = st.dir.join("out");
    let run = |extra: &[&str], env: &[(&str, String)]| {
        let mut args = vec!["run", s(&st.scenario), "--out", s(&out), "--quiet"];
        args.extend_from_slice(extra);
        refused(&args, env)
    };
    let e = run(&["--shard", "4/4"], &[]);
    assert!(e.contains("shard 4 of 4 does not exist"), "{e}");
    let e = run(&["--shard", "one/4"], &[]);
    assert!(e.contains("one/4"), "{e}");
    let e = run(&["--shard", "0/500"], &[]);
    assert!(e.contains("500 shards") && e.contains("work items"), "{e}");
    let e = run(&[], &[("SLURM_ARRAY_TASK_ID", "2".into())]);
    assert!(e.contains("SLURM_ARRAY_TASK_COUNT"), "{e}");
    let e = run(
        &[],
        &[
            ("SLURM_ARRAY_TASK_ID", "7".into()),
            ("SLURM_ARRAY_TASK_COUNT", "4".into()),
        ],
    );
    assert!(
        e.contains("SLURM_ARRAY_TASK_ID=7") && e.contains("--array=0-3"),
        "{e}"
    );
    let e = run(
        &[],
        &[
            ("SLURM_ARRAY_TASK_ID", "x1".into()),
            ("SLURM_ARRAY_TASK_COUNT", "4".into()),
        ],
    );
    assert!(e.contains("SLURM_ARRAY_TASK_ID=\"x1\""), "{e}");
    let e = run(&[], &[("JOB_COMPLETION_INDEX", "1".into())]);
    assert!(
        e.contains("JOB_COMPLETION_INDEX=1") && e.contains("--shard-count"),
        "{e}"
    );
    let e = run(&["--shard-count", "3"], &[]);
    assert!(e.contains("JOB_COMPLETION_INDEX"), "{e}");
    let e = run(
        &["--shard-count", "3"],
        &[("JOB_COMPLETION_INDEX", "3".into())],
    );
    assert!(e.contains("JOB_COMPLETION_INDEX=3"), "{e}");
    let e = run(&[], &[("AWS_BATCH_JOB_ARRAY_INDEX", "0".into())]);
    assert!(e.contains("AWS_BATCH_JOB_ARRAY_SIZE"), "{e}");
    assert!(
        !out.join("shard_test").exists(),
        "a refused run writes nothing"
    );
}

#[test]
fn merge_refuses_a_missing_a_foreign_and_another_versions_shard_naming_it() {
    let st = setup();
    let out = st.dir.join("out");
    let rec = out.join("shard_test");
    for i in 0..3 {
        ok(
            &[
                "run",
                s(&st.scenario),
                "--out",
                s(&out),
                "--quiet",
                "--timeseries",
                "none",
                "--shard",
                &format!("{i}/3"),
            ],
            &[],
        );
    }
    let nothing_merged = || {
        assert!(
            !rec.join("indexes.parquet").exists(),
            "a refused merge writes nothing"
        )
    };
    // Missing.
    let aside = st.dir.join("aside");
    std::fs::rename(rec.join("shards/1-of-3"), &aside).unwrap();
    let e = refused(&["merge", s(&rec)], &[]);
    assert!(
        e.contains("shards/1-of-3") && e.contains("--shard 1/3") && e.contains("missing"),
        "{e}"
    );
    nothing_merged();
    std::fs::rename(&aside, rec.join("shards/1-of-3")).unwrap();
    // Foreign: the same name, another scenario text.
    let other = write(
        &st.dir,
        "other.toml",
        &MAP.replace("duration_s = 3.0", "duration_s = 2.0"),
    );
    ok(
        &[
            "run",
            s(&other),
            "--out",
            s(&out),
            "--quiet",
            "--timeseries",
            "none",
            "--shard",
            "2/3",
            "--force",
        ],
        &[],
    );
    let e = refused(&["merge", s(&rec)], &[]);
    assert!(
        e.contains("shards/2-of-3 comes from another scenario"),
        "{e}"
    );
    nothing_merged();
    ok(
        &[
            "run",
            s(&st.scenario),
            "--out",
            s(&out),
            "--quiet",
            "--timeseries",
            "none",
            "--shard",
            "2/3",
            "--force",
        ],
        &[],
    );
    // Another version.
    let manifest = rec.join("shards/0-of-3/shard.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let version = format!("\"suspviz_version\": \"{}\"", env!("CARGO_PKG_VERSION"));
    assert!(text.contains(&version), "{text}");
    std::fs::write(
        &manifest,
        text.replace(&version, "\"suspviz_version\": \"0.0.1\""),
    )
    .unwrap();
    let e = refused(&["merge", s(&rec)], &[]);
    assert!(
        e.contains("shards/0-of-3 was written by suspviz 0.0.1")
            && e.contains(env!("CARGO_PKG_VERSION")),
        "{e}"
    );
    nothing_merged();
    std::fs::write(&manifest, text).unwrap();
    // Another split beside this one.
    ok(
        &[
            "run",
            s(&st.scenario),
            "--out",
            s(&out),
            "--quiet",
            "--timeseries",
            "none",
            "--shard",
            "0/2",
        ],
        &[],
    );
    let e = refused(&["merge", s(&rec)], &[]);
    assert!(
        e.contains("shards/0-of-2") && e.contains("different splits"),
        "{e}"
    );
    std::fs::remove_dir_all(rec.join("shards/0-of-2")).unwrap();
    // A shard run again without --force is refused; with everything in place the merge works.
    let e = refused(
        &[
            "run",
            s(&st.scenario),
            "--out",
            s(&out),
            "--quiet",
            "--shard",
            "0/3",
        ],
        &[],
    );
    assert!(e.contains("0-of-3 already exists"), "{e}");
    ok(&["merge", s(&rec), "--quiet"], &[]);
    assert!(rec.join("indexes.parquet").is_file());
    let e = refused(&["merge", s(&st.dir.join("nowhere"))], &[]);
    assert!(e.contains("nowhere"), "{e}");
}

/// A shard is not written beside a whole run of another scenario without `--force` (its merge
/// would replace that run's tables); beside a run of the same scenario it is.
#[test]
fn a_shard_beside_a_run_of_another_scenario_is_refused_without_force() {
    let st = setup();
    let out = st.dir.join("out");
    let rec = out.join("shard_test");
    let other = write(
        &st.dir,
        "other.toml",
        &MAP.replace("duration_s = 3.0", "duration_s = 2.0"),
    );
    let quiet = ["--quiet", "--timeseries", "none"];
    ok(
        &[&["run", s(&other), "--out", s(&out)][..], &quiet].concat(),
        &[],
    );
    let before = std::fs::read(rec.join("indexes.parquet")).unwrap();
    let shard = |force: bool| {
        let mut a = vec!["run", s(&st.scenario), "--out", s(&out), "--shard", "0/2"];
        a.extend(quiet);
        if force {
            a.push("--force");
        }
        a
    };
    let e = refused(&shard(false), &[]);
    assert!(
        e.contains("holds a run of another scenario")
            && e.contains("shard_test.toml")
            && e.contains("duration_s = 2.0")
            && e.contains("--force"),
        "{e}"
    );
    assert!(
        !rec.join("shards").exists(),
        "a refused shard writes nothing"
    );
    assert_eq!(before, std::fs::read(rec.join("indexes.parquet")).unwrap());
    ok(&shard(true), &[]);
    assert!(rec.join("shards/0-of-2/runs.parquet").is_file());
    // Beside a run of its own scenario, a shard needs no --force.
    let same = st.dir.join("same");
    ok(
        &[&["run", s(&st.scenario), "--out", s(&same)][..], &quiet].concat(),
        &[],
    );
    ok(
        &[
            &["run", s(&st.scenario), "--out", s(&same), "--shard", "1/2"][..],
            &quiet,
        ]
        .concat(),
        &[],
    );
    assert!(same.join("shard_test/shards/1-of-2/runs.parquet").is_file());
}

#[test]
fn shards_of_the_sequential_stages_are_refused() {
    let st = setup();
    let matching = write(
        &st.dir,
        "stages.toml",
        &MAP.replace("name = \"shard_test\"", "name = \"stages\"").replace("feasible_share = 0.5\n", "").replace(
            "[map]",
            "[matching]\nstiffness_coefficients = [0.8, 1.0]\ndamping_coefficients = [0.8, 1.0]\nratios = [1.0]\n\n[map]",
        ),
    );
    let out = st.dir.join("out");
    let e = refused(
        &["run", s(&matching), "--out", s(&out), "--shard", "0/2"],
        &[],
    );
    assert!(
        e.contains("stages.toml") && e.contains("[matching]") && e.contains("sequential"),
        "{e}"
    );
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "1".to_string()),
        ("SLURM_ARRAY_TASK_COUNT", "2".to_string()),
    ];
    let e = refused(&["run", s(&matching), "--out", s(&out)], &slurm);
    assert!(
        e.contains("SLURM_ARRAY_TASK_ID") && e.contains("--shard off"),
        "{e}"
    );
    assert!(!out.join("stages").exists(), "a refused run writes nothing");
    // Inside an array, --shard off runs the whole scenario.
    ok(
        &[
            "run",
            s(&matching),
            "--out",
            s(&out),
            "--quiet",
            "--timeseries",
            "none",
            "--shard",
            "off",
        ],
        &slurm,
    );
    assert!(out.join("stages/indexes.parquet").is_file());
    assert!(!out.join("stages/shards").exists());
}

/// A shard stopped by SIGTERM halfway leaves no shard folder and no temporary one: the merge
/// then names it as missing.
#[test]
fn a_stopped_shard_leaves_nothing_and_is_named_missing() {
    let st = setup();
    let long = write(
        &st.dir,
        "long.toml",
        &MAP.replace("duration_s = 3.0", "duration_s = 120.0")
            .replace("step = 0.25 }", "step = 0.05 }"),
    );
    let out = st.dir.join("out");
    ok(
        &[
            "run",
            s(&long),
            "--out",
            s(&out),
            "--quiet",
            "--timeseries",
            "none",
            "--shard",
            "0/2",
        ],
        &[],
    );
    stopped_shard(&long, &out, 1);
    let shards: Vec<String> = std::fs::read_dir(out.join("shard_test/shards"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(shards, ["0-of-2"], "a stopped shard left {shards:?}");
    let e = refused(&["merge", s(&out.join("shard_test"))], &[]);
    assert!(e.contains("shards/1-of-2") && e.contains("missing"), "{e}");
    // A shard's folder is a slice of the map's rows: `report` and `replay --verify` refuse it
    // and say to merge, instead of judging its slice as a whole run.
    let one = out.join("shard_test/shards/0-of-2");
    for args in [vec!["report", s(&one)], vec!["replay", s(&one), "--verify"]] {
        let e = refused(&args, &[]);
        assert!(
            e.contains("shard 0/2 of the map shard_test")
                && e.contains(&format!(
                    "suspviz merge {}",
                    out.join("shard_test").display()
                )),
            "{args:?}: {e}"
        );
    }
    // The first shard stopped in a fresh folder leaves no folder behind either: neither the
    // run's `shard_test/shards/` it made nor `--out` itself, so an unsharded run of the same
    // scenario is not refused as already there.
    let fresh = st.dir.join("fresh");
    stopped_shard(&long, &fresh, 0);
    assert!(!fresh.exists(), "a stopped shard left {fresh:?}");
}

/// `run --shard I/2` of `file` into `out`, on one thread, sent SIGTERM once its temporary
/// folder is there (it is writing; the folders it made for it exist): it must exit 143.
fn stopped_shard(file: &Path, out: &Path, i: usize) {
    let mut c = std::process::Command::new(assert_cmd::cargo::cargo_bin("suspviz"));
    for v in ARRAY_VARS {
        c.env_remove(v);
    }
    let shard = format!("{i}/2");
    let child = c
        .args(["run", s(file), "--out", s(out), "--quiet"])
        .args(["--timeseries", "none", "--jobs", "1", "--shard", &shard])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let shards = out.join("shard_test/shards");
    let tmp = format!(".{i}-of-2.tmp-");
    let writing = || {
        std::fs::read_dir(&shards).is_ok_and(|d| {
            d.flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with(&tmp))
        })
    };
    let t = std::time::Instant::now();
    while !writing() {
        assert!(
            t.elapsed().as_secs() < 60,
            "the shard never started writing into {shards:?}"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    // SAFETY: signalling the child this test started.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGTERM);
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(143),
        "shard {shard} was not stopped by the signal: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A short two-axle truck with its seat, mapped front × rear stiffness (3 × 3) around the
/// initial selection.
const VEHICLE_MAP: &str = r#"name = "truck_map"
[vehicle]
layout = "two_axle"
wheelbase_m = 4.5
[vehicle.empty]
front_axle_load_kg = 4300.0
rear_axle_load_kg = 2700.0
pitch_radius_of_gyration_m = 1.7
[vehicle.full]
front_axle_load_kg = 6500.0
rear_axle_load_kg = 11500.0
pitch_radius_of_gyration_m = 1.5
[axle.front]
unsprung_mass_kg = 350.0
tire_stiffness_n_per_mm = 900.0
tire_damping_ns_per_mm = 1.0
travel_mm = 190.0
[axle.rear]
unsprung_mass_kg = 650.0
tire_stiffness_n_per_mm = 1800.0
tire_damping_ns_per_mm = 2.0
travel_mm = 150.0
[seat]
x_from_front_axle_m = -0.4
mass_kg = 100.0
stiffness_n_per_mm = 10.0
damping_ns_per_mm = 0.8
[limits]
seat_weighted_rms_m_s2 = 1.0
[road]
kind = "random"
grade = "C"
duration_s = 4.0
[run]
speeds_kmh = [20.0, 40.0]
warmup_s = 1.0
dt_s = 0.0007
seeds = [1, 2]
[initial]
front_frequency_hz = 1.7
rear_frequency_hz = 1.9
damping_ratio = 0.4
[map]
x = "front_stiffness"
y = "rear_stiffness"
x_coefficients = [0.8, 1.0, 1.2]
y_coefficients = [0.8, 1.0, 1.2]
rear_damping = 1.2
"#;

/// Every (point, axle, speed, seed) of an `indexes.parquet` with its Index1's bits.
fn index1_by_key(b: &RecordBatch) -> BTreeMap<(i32, String, u64, i64), Option<u64>> {
    let col = |n: &str| b.column_by_name(n).unwrap().clone();
    let axle = arrow::compute::cast(&col("axle"), &arrow::datatypes::DataType::Utf8).unwrap();
    let (point, speed, seed, index1) = (col("point"), col("speed_kmh"), col("seed"), col("index1"));
    (0..b.num_rows())
        .map(|r| {
            let i1 = index1.as_primitive::<Float64Type>();
            (
                (
                    point.as_primitive::<Int32Type>().value(r),
                    axle.as_string::<i32>().value(r).to_owned(),
                    speed.as_primitive::<Float64Type>().value(r).to_bits(),
                    seed.as_primitive::<Int64Type>().value(r),
                ),
                (!i1.is_null(r)).then(|| i1.value(r).to_bits()),
            )
        })
        .collect()
}

#[test]
fn a_two_axle_maps_shards_merge_into_exactly_the_unsharded_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "truck_map.toml", VEHICLE_MAP);
    let whole = tmp.path().join("whole");
    ok(&["run", s(&scenario), "--out", s(&whole), "--quiet"], &[]);
    let whole = whole.join("truck_map");
    let out = tmp.path().join("sharded");
    // Shard 0 by the flag, shards 1 and 2 from a Slurm array's environment (9 points: 3, 3, 3).
    let said = ok(
        &["run", s(&scenario), "--out", s(&out), "--shard", "0/3"],
        &[],
    );
    assert!(
        said.contains("shard 0/3") && said.contains("map points 0..3"),
        "{said}"
    );
    for id in [1, 2] {
        let env = [
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", "3".to_string()),
            ("SLURM_ARRAY_TASK_MIN", "0".to_string()),
        ];
        ok(&["run", s(&scenario), "--out", s(&out), "--quiet"], &env);
    }
    // Before the merge: the shards' rows cover every cell's two corners once, with their
    // Index1 as the unsharded run's.
    let want = index1_by_key(&table(&whole.join("indexes.parquet")));
    let mut got = BTreeMap::new();
    for i in 0..3 {
        let dir = out.join(format!("truck_map/shards/{i}-of-3"));
        for f in [
            "indexes.parquet",
            "runs.parquet",
            "vehicle_runs.parquet",
            "shard.json",
        ] {
            assert!(dir.join(f).is_file(), "{} lacks {f}", dir.display());
        }
        for (k, v) in index1_by_key(&table(&dir.join("indexes.parquet"))) {
            assert!(got.insert(k.clone(), v).is_none(), "{k:?} in two shards");
        }
    }
    assert_eq!(
        got.len(),
        9 * 2 * 2 * 2,
        "9 points × 2 speeds × 2 seeds × 2 axles"
    );
    assert_eq!(got, want);
    let merged = out.join("truck_map");
    let said = ok(&["merge", s(&merged)], &[]);
    assert!(said.contains("merged 3 shards"), "{said}");
    assert_same_folder(
        &whole,
        &merged,
        &["indexes.parquet", "frequency.parquet", "timeseries.parquet"],
    );
    for f in ["report.json", "report.md", "report.txt", "report.html"] {
        assert_eq!(
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(merged.join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(merged.join("timeseries.rrd").is_file() && merged.join("sweeps.rrd").is_file());
    // A missing shard is named; a shard of a quarter car's map among them is refused.
    std::fs::remove_dir_all(merged.join("shards/1-of-3")).unwrap();
    let e = refused(&["merge", s(&merged)], &[]);
    assert!(
        e.contains("shards/1-of-3") && e.contains("--shard 1/3"),
        "{e}"
    );
}

#[test]
fn a_two_axle_matching_cannot_be_sharded_and_says_why() {
    let tmp = tempfile::tempdir().unwrap();
    let text = VEHICLE_MAP.replace(
        "[map]",
        "[matching]\nstiffness_coefficients = [0.8, 1.0]\ndamping_coefficients = [1.0]\nratios = [1.0]\n\n[map]",
    );
    let scenario = write(tmp.path(), "truck_stages.toml", &text);
    let out = tmp.path().join("out");
    let e = refused(
        &["run", s(&scenario), "--out", s(&out), "--shard", "0/2"],
        &[],
    );
    assert!(
        e.contains("truck_stages.toml")
            && e.contains("sequential")
            && e.contains("[map] in a scenario of its own"),
        "{e}"
    );
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "0".to_string()),
        ("SLURM_ARRAY_TASK_COUNT", "2".to_string()),
    ];
    let e = refused(&["run", s(&scenario), "--out", s(&out)], &slurm);
    assert!(
        e.contains("SLURM_ARRAY_TASK_ID") && e.contains("--shard off"),
        "{e}"
    );
    // More shards than map points.
    let map = write(tmp.path(), "truck_map.toml", VEHICLE_MAP);
    let e = refused(&["run", s(&map), "--out", s(&out), "--shard", "0/10"], &[]);
    assert!(e.contains("10 shards") && e.contains("9 points"), "{e}");
    assert!(
        !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
        "a refused run writes nothing"
    );
}
