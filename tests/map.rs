//! Design-space maps and feasibility over a share of the seeds (docs/model.md §9), checked
//! against what the tables hold, recomputed here independently of suspviz's analysis: the
//! share rule, the best point, the Pareto front, the region's intervals, the comparison with
//! the stages; a map point against the same design run alone and against a stage's point.

mod common;

use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;

use arrow::array::{Array, AsArray};
use arrow::datatypes::{DataType, Float64Type, Int32Type, Int64Type};
use common::{suspviz, write};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use serde_json::Value;

const SCENARIO: &str = concat!(
    "name = \"map_test\"\n",
    common::vehicle_toml!(),
    r#"
[limits]
travel_mm = 150.0

[road]
kind = "random"
grade = "D"
duration_s = 4.0

[run]
speeds_kmh = [20.0, 40.0]
seeds = [1, 2, 3, 4]

[matching]
stiffness_coefficients = [0.6, 0.8, 1.0, 1.2, 1.4]
damping_coefficients = [0.6, 0.8, 1.0, 1.2, 1.4]
ratios = [1.0, 1.5, 2.0]
feasible_share = 0.75

[map]
x = "stiffness"
y = "damping"
x_coefficients = { from = 0.5, to = 1.5, step = 0.125 }
y_coefficients = { from = 0.5, to = 1.5, step = 0.125 }
"#
);

/// One row of indexes.parquet, the columns these tests use.
#[derive(Debug, Clone, Default)]
struct Row {
    stage: String,
    point: i32,
    coefficient: f64,
    y_coefficient: Option<f64>,
    stiffness: f64,
    tension: f64,
    compression: f64,
    speed: f64,
    seed: i64,
    index: [f64; 7],
    feasible: bool,
    point_feasible: bool,
    start: bool,
    chosen: bool,
    objective: f64,
    seed_share: f64,
}

/// indexes.parquet read with the parquet crate alone (not suspviz's reader).
fn read_rows(folder: &Path) -> Vec<Row> {
    let file = File::open(folder.join("indexes.parquet")).unwrap();
    let mut out = Vec::new();
    for batch in ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap()
    {
        let b = batch.unwrap();
        let col = |n: &str| {
            b.column_by_name(n)
                .unwrap_or_else(|| panic!("no column {n}"))
                .clone()
        };
        let f64s = |n: &str| col(n).as_primitive::<Float64Type>().values().to_vec();
        let opt = |n: &str| {
            let c = col(n);
            let a = c.as_primitive::<Float64Type>();
            (0..a.len())
                .map(|i| a.is_valid(i).then(|| a.value(i)))
                .collect::<Vec<_>>()
        };
        let bools = |n: &str| col(n).as_boolean().values().iter().collect::<Vec<bool>>();
        let stage = arrow::compute::cast(&col("stage"), &DataType::Utf8).unwrap();
        let stage = stage.as_string::<i32>();
        let point = col("point");
        let point = point.as_primitive::<Int32Type>();
        let seed = col("seed");
        let seed = seed.as_primitive::<Int64Type>();
        let ix: Vec<Vec<f64>> = (1..=7).map(|k| f64s(&format!("index{k}"))).collect();
        let (co, yc, k, t, c, v, ob, sh) = (
            f64s("coefficient"),
            opt("y_coefficient"),
            f64s("stiffness_n_per_mm"),
            f64s("tension_damping_ns_per_mm"),
            f64s("compression_damping_ns_per_mm"),
            f64s("speed_kmh"),
            f64s("objective"),
            f64s("seed_share"),
        );
        let (fe, pf, st, ch) = (
            bools("feasible"),
            bools("point_feasible"),
            bools("start"),
            bools("chosen"),
        );
        for i in 0..b.num_rows() {
            out.push(Row {
                stage: stage.value(i).to_string(),
                point: point.value(i),
                coefficient: co[i],
                y_coefficient: yc[i],
                stiffness: k[i],
                tension: t[i],
                compression: c[i],
                speed: v[i],
                seed: seed.value(i),
                index: std::array::from_fn(|j| ix[j][i]),
                feasible: fe[i],
                point_feasible: pf[i],
                start: st[i],
                chosen: ch[i],
                objective: ob[i],
                seed_share: sh[i],
            });
        }
    }
    out
}

fn run(dir: &Path, name: &str, text: &str) -> (std::path::PathBuf, Value) {
    let scen = write(dir, &format!("{name}.toml"), text);
    let out = dir.join("out");
    let o = suspviz()
        .args([
            "run",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--timeseries",
            "none",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let folder = out.join(text.lines().next().unwrap().split('"').nth(1).unwrap());
    let o = suspviz()
        .args(["report", folder.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (folder, serde_json::from_slice(&o.stdout).unwrap())
}

/// The rows of one stage, grouped by point.
fn points<'a>(rows: &'a [Row], stage: &str) -> BTreeMap<i32, Vec<&'a Row>> {
    let mut m: BTreeMap<i32, Vec<&Row>> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.stage == stage) {
        m.entry(r.point).or_default().push(r);
    }
    m
}

fn shared() -> &'static (tempfile::TempDir, std::path::PathBuf, Value) {
    static RUN: std::sync::OnceLock<(tempfile::TempDir, std::path::PathBuf, Value)> =
        std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let (folder, json) = run(tmp.path(), "map_test", SCENARIO);
        (tmp, folder, json)
    })
}

#[test]
fn the_map_holds_every_pair_of_values() {
    let (_, folder, json) = shared();
    let rows = read_rows(folder);
    let map = points(&rows, "map");
    assert_eq!(map.len(), 9 * 9);
    for (p, rs) in &map {
        assert_eq!(rs.len(), 2 * 4, "point {p}: one row per speed and seed");
        let (i, j) = (*p as usize / 9, *p as usize % 9);
        let (a, b) = (0.5 + 0.125 * i as f64, 0.5 + 0.125 * j as f64);
        assert!(
            (rs[0].coefficient - a).abs() < 1e-12
                && (rs[0].y_coefficient.unwrap() - b).abs() < 1e-12,
            "point {p}"
        );
        // ks = k0·a, cs = c0·b (geometric mean), the ratio the stages chose.
        let k0 = json["initial"]["stiffness_n_per_mm"].as_f64().unwrap();
        let c0 = json["initial"]["damping_ns_per_mm"].as_f64().unwrap();
        assert!((rs[0].stiffness - k0 * a).abs() < 1e-9 * k0, "point {p}");
        assert!(
            ((rs[0].tension * rs[0].compression).sqrt() - c0 * b).abs() < 1e-9 * c0,
            "point {p}"
        );
        assert!(
            (rs[0].tension / rs[0].compression - json["design"]["ratio"].as_f64().unwrap()).abs()
                < 1e-9
        );
    }
    assert!(
        rows.iter()
            .filter(|r| r.stage != "map")
            .all(|r| r.y_coefficient.is_none())
    );
}

/// A point is feasible when at each speed at least ⌈0.75·4⌉ = 3 seeds meet every limit; its
/// share is the lowest per-speed share.
#[test]
fn feasibility_takes_the_share_of_seeds_at_each_speed() {
    let (_, folder, _) = shared();
    let rows = read_rows(folder);
    let mut partly = 0;
    for stage in ["stiffness", "damping", "ratio", "map"] {
        for (p, rs) in points(&rows, stage) {
            let per_speed: Vec<usize> = [20.0, 40.0]
                .iter()
                .map(|&v| rs.iter().filter(|r| r.speed == v && r.feasible).count())
                .collect();
            let want = per_speed.iter().all(|&k| k >= 3);
            assert_eq!(
                rs[0].point_feasible, want,
                "{stage} point {p}: {per_speed:?}"
            );
            let share = per_speed
                .iter()
                .map(|&k| k as f64 / 4.0)
                .fold(1.0, f64::min);
            assert_eq!(rs[0].seed_share, share, "{stage} point {p}");
            if want && per_speed.iter().any(|&k| k < 4) {
                partly += 1;
            }
        }
    }
    assert!(
        partly > 0,
        "no point is feasible on a share of the seeds only: the test does not reach the rule"
    );
}

/// The best point is the feasible one of lowest objective; the objective, comfort and road
/// holding are recomputed from the indexes and the reference point's.
#[test]
fn best_point_pareto_front_and_the_stages_choice() {
    let (_, folder, json) = shared();
    let rows = read_rows(folder);
    let map = points(&rows, "map");
    let reference = map
        .values()
        .find(|rs| rs[0].start)
        .expect("a reference point");
    let order = |r: &Row| (r.speed.to_bits(), r.seed);
    let mut reference: Vec<&Row> = reference.clone();
    reference.sort_by_key(|r| order(r));
    // Normalised Index1, Index2, Index3 averaged over the cells.
    let normalised = |rs: &[&Row]| -> [f64; 3] {
        let mut rs = rs.to_vec();
        rs.sort_by_key(|r| order(r));
        let mut n = [0.0; 3];
        for (r, f) in rs.iter().zip(&reference) {
            for (k, v) in n.iter_mut().enumerate() {
                *v += r.index[k] / f.index[k];
            }
        }
        n.map(|v| v / rs.len() as f64)
    };
    let feasible: Vec<(i32, [f64; 3], f64)> = map
        .iter()
        .filter(|(_, rs)| rs[0].point_feasible)
        .map(|(&p, rs)| (p, normalised(rs), rs[0].objective))
        .collect();
    assert!(!feasible.is_empty());
    for (p, n, objective) in &feasible {
        assert!(
            (objective - (n[0] + n[1] + n[2]) / 3.0).abs() < 1e-12,
            "point {p}: objective {objective}, recomputed {n:?}"
        );
    }
    let best = feasible.iter().min_by(|a, b| a.2.total_cmp(&b.2)).unwrap();
    let jb = &json["map"]["best"];
    assert!((jb["objective"].as_f64().unwrap() - best.2).abs() < 1e-15);
    assert!(
        map[&best.0][0].chosen,
        "the best point is marked chosen in the table"
    );
    // The front: feasible points no other feasible point beats in both comfort and holding.
    let comfort = |n: &[f64; 3]| 0.5 * (n[0] + n[1]);
    let mut front: Vec<(f64, f64)> = feasible
        .iter()
        .filter(|(_, a, _)| {
            !feasible.iter().any(|(_, b, _)| {
                comfort(b) <= comfort(a) && b[2] <= a[2] && (comfort(b) < comfort(a) || b[2] < a[2])
            })
        })
        .map(|(_, n, _)| (comfort(n), n[2]))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let got: Vec<(f64, f64)> = json["map"]["pareto_front"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["ride_comfort"].as_f64().unwrap(),
                p["road_holding"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        got.len(),
        front.len(),
        "front {got:?}, recomputed {front:?}"
    );
    for (g, f) in got.iter().zip(&front) {
        assert!(
            (g.0 - f.0).abs() < 1e-12 && (g.1 - f.1).abs() < 1e-12,
            "{g:?} against {f:?}"
        );
    }
    // The stages' choice on the map's normalisation, and the difference in per cent.
    let ratio = points(&rows, "ratio");
    let choice = ratio.values().find(|rs| rs[0].chosen).unwrap();
    let n = normalised(choice);
    let seq = (n[0] + n[1] + n[2]) / 3.0;
    let js = &json["map"]["sequential"];
    assert!((js["objective"].as_f64().unwrap() - seq).abs() < 1e-12);
    let pct = (best.2 - seq) / seq * 100.0;
    assert!((js["best_vs_sequential_percent"].as_f64().unwrap() - pct).abs() < 1e-9);
    assert!(
        best.2 <= seq + 1e-12 || !choice[0].point_feasible,
        "a feasible sequential choice cannot beat the map's best on its own grid by much"
    );
    // The path: the initial design, then each stage's choice.
    assert_eq!(js["path"].as_array().unwrap().len(), 4);
}

/// For each stiffness, every feasible damping lies inside a reported interval, and each
/// interval's edges lie between the last infeasible and the first feasible grid value.
#[test]
fn the_region_brackets_the_feasible_points() {
    let (_, folder, json) = shared();
    let rows = read_rows(folder);
    let map = points(&rows, "map");
    let columns = json["map"]["columns"].as_array().unwrap();
    assert_eq!(columns.len(), 9);
    let mut interpolated = 0;
    for (i, c) in columns.iter().enumerate() {
        let ys: Vec<(f64, bool)> = (0..9)
            .map(|j| {
                let rs = &map[&((i * 9 + j) as i32)];
                (
                    (rs[0].tension * rs[0].compression).sqrt(),
                    rs[0].point_feasible,
                )
            })
            .collect();
        let iv: Vec<(f64, f64)> = c["intervals"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| (v[0].as_f64().unwrap(), v[1].as_f64().unwrap()))
            .collect();
        for &(y, ok) in &ys {
            let inside = iv.iter().any(|&(a, b)| y >= a - 1e-9 && y <= b + 1e-9);
            assert_eq!(
                inside, ok,
                "column {i}: damping {y} feasible {ok}, intervals {iv:?}"
            );
        }
        for &(a, b) in &iv {
            let first = ys.iter().position(|&(y, ok)| ok && y >= a - 1e-9).unwrap();
            if first > 0 {
                assert!(
                    a >= ys[first - 1].0 - 1e-9 && a <= ys[first].0 + 1e-9,
                    "column {i}: low edge {a}"
                );
                interpolated += (a > ys[first - 1].0 + 1e-9 && a < ys[first].0 - 1e-9) as usize;
            }
            let last = ys.iter().rposition(|&(y, ok)| ok && y <= b + 1e-9).unwrap();
            if last + 1 < ys.len() {
                assert!(
                    b <= ys[last + 1].0 + 1e-9 && b >= ys[last].0 - 1e-9,
                    "column {i}: high edge {b}"
                );
            }
        }
    }
    assert!(
        interpolated > 0,
        "no edge was interpolated between grid values"
    );
}

/// A map point is the design it stands for: run alone as a `[design]`, it gives the same
/// indexes; and the map's point at coefficients (1, 1) and ratio 1 is the stiffness stage's
/// starting point, bit for bit.
#[test]
fn a_map_point_is_its_design_run_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SCENARIO.replace(
        "y_coefficients = { from = 0.5, to = 1.5, step = 0.125 }",
        "y_coefficients = { from = 0.5, to = 1.5, step = 0.125 }\nratio = 1.0",
    );
    let (folder, _) = run(tmp.path(), "map_test", &text);
    let rows = read_rows(&folder);
    let map = points(&rows, "map");
    let stiff = points(&rows, "stiffness");
    let start = stiff.values().find(|rs| rs[0].start).unwrap();
    let unit = map
        .values()
        .find(|rs| rs[0].coefficient == 1.0 && rs[0].y_coefficient == Some(1.0))
        .unwrap();
    for (a, b) in unit.iter().zip(start) {
        assert_eq!((a.speed, a.seed), (b.speed, b.seed));
        assert_eq!(
            a.index.map(f64::to_bits),
            b.index.map(f64::to_bits),
            "{} km/h seed {}",
            a.speed,
            a.seed
        );
    }
    let some = &map[&23];
    let design = SCENARIO[..SCENARIO.find("[matching]").unwrap()].to_string()
        + &format!(
            "[design]\nstiffness_n_per_mm = {}\ntension_damping_ns_per_mm = {}\ncompression_damping_ns_per_mm = {}\n",
            some[0].stiffness, some[0].tension, some[0].compression
        );
    let design = design.replace("name = \"map_test\"", "name = \"alone\"");
    let tmp2 = tempfile::tempdir().unwrap();
    let (folder, _) = run(tmp2.path(), "alone", &design);
    let alone = read_rows(&folder);
    assert_eq!(alone.len(), some.len());
    for (a, b) in alone.iter().zip(some.iter()) {
        assert_eq!((a.speed, a.seed), (b.speed, b.seed));
        for k in 0..7 {
            assert!(
                (a.index[k] - b.index[k]).abs() <= 1e-9 * b.index[k].abs().max(1e-3),
                "Index{} at {} km/h seed {}",
                k + 1,
                a.speed,
                a.seed
            );
        }
    }
}

/// `feasible_share = 1.0` is the default: the same report as without the key.
#[test]
fn a_share_of_one_is_every_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let base = SCENARIO
        .split("[map]")
        .next()
        .unwrap()
        .replace("feasible_share = 0.75\n", "");
    let (_, without) = run(tmp.path(), "map_test", &base);
    let tmp2 = tempfile::tempdir().unwrap();
    let (_, with) = run(
        tmp2.path(),
        "map_test",
        &base.replace(
            "ratios = [1.0, 1.5, 2.0]",
            "ratios = [1.0, 1.5, 2.0]\nfeasible_share = 1.0",
        ),
    );
    assert_eq!(without["stages"], with["stages"]);
    assert_eq!(without["design"], with["design"]);
    // With several seeds each stage reports the spread of its edges over them.
    let spread = &without["stages"][0]["edge_spread"];
    assert!(spread.as_array().is_some_and(|a| !a.is_empty()), "{spread}");
}

/// A map alone: no stages, the design is the map's best point, its share and weights are the
/// map's own; the report, the tables and the recordings are all there.
#[test]
fn a_map_alone_designs_its_best_point() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SCENARIO[..SCENARIO.find("[matching]").unwrap()].to_string()
        + "[map]\nx = \"damping\"\ny = \"ratio\"\nx_coefficients = [0.6, 0.8, 1.0, 1.2]\ny_coefficients = [1.0, 1.5, 2.0]\nstiffness = 1.1\nfeasible_share = 0.5\nweights = { index1 = 1.0, index2 = 0.0, index3 = 0.0 }\n";
    let (folder, json) = run(tmp.path(), "map_test", &text);
    assert_eq!(json["stages"].as_array().unwrap().len(), 0);
    let m = &json["map"];
    assert_eq!(
        (m["x"].as_str(), m["y"].as_str(), m["fixed"].as_str()),
        (Some("damping"), Some("ratio"), Some("stiffness"))
    );
    assert_eq!(m["feasible_share_required"].as_f64(), Some(0.5));
    assert!(m["sequential"].is_null(), "no stages, no sequential choice");
    let k0 = json["initial"]["stiffness_n_per_mm"].as_f64().unwrap();
    assert!((m["fixed_value"].as_f64().unwrap() - 1.1 * k0).abs() < 1e-9 * k0);
    let rows = read_rows(&folder);
    let map = points(&rows, "map");
    assert_eq!(map.len(), 12);
    // Weights 1, 0, 0: the objective is normalised Index1 alone.
    let reference: Vec<&Row> = map.values().find(|rs| rs[0].start).unwrap().clone();
    for rs in map.values() {
        let n: f64 = rs
            .iter()
            .zip(&reference)
            .map(|(r, f)| r.index[0] / f.index[0])
            .sum::<f64>()
            / rs.len() as f64;
        assert!((rs[0].objective - n).abs() < 1e-12);
    }
    let best = map
        .values()
        .filter(|rs| rs[0].point_feasible)
        .min_by(|a, b| a[0].objective.total_cmp(&b[0].objective))
        .expect("a feasible point");
    let d = &json["design"];
    assert_eq!(
        d["tension_damping_ns_per_mm"].as_f64(),
        Some(best[0].tension)
    );
    assert_eq!(d["stiffness_n_per_mm"].as_f64(), Some(best[0].stiffness));
    for f in [
        "indexes.parquet",
        "frequency.parquet",
        "sweeps.rrd",
        "scenario.toml",
    ] {
        assert!(folder.join(f).is_file(), "{f}");
    }
}
