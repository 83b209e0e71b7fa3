//! `suspviz report` in every format puts the numbers a person reads in numeric order: seeds
//! 1, 2, 10 (not 1, 10, 2 as strings sort, nor the scenario's own order), speeds low to high.

use std::path::{Path, PathBuf};

mod common;

use common::{suspviz, write};

/// Seeds and speeds listed out of order on purpose: as strings the seeds would sort 1, 10, 2.
const SEEDS: &str = concat!(
    r#"
name = "seeds"
description = "three seeds listed out of order"

"#,
    common::vehicle_toml!(),
    r#"
[limits]
travel_mm = 150.0

[road]
kind = "random"
grade = "C"
duration_s = 2.0

[run]
speeds_kmh = [30.0, 15.0]
seeds = [2, 10, 1]

[matching]
stiffness_coefficients = [0.9, 1.1]
damping_coefficients = [0.9, 1.1]
ratios = [1.0, 1.5]
"#
);

const SEEDS_IN_ORDER: [u64; 3] = [1, 2, 10];
const SPEEDS_IN_ORDER: [f64; 2] = [15.0, 30.0];

/// The (speed, seed) of every cell of a chosen point, speed-major, as the report must list them.
fn cells_in_order() -> Vec<(f64, u64)> {
    SPEEDS_IN_ORDER
        .iter()
        .flat_map(|&v| SEEDS_IN_ORDER.iter().map(move |&s| (v, s)))
        .collect()
}

fn run(dir: &Path) -> PathBuf {
    let scenario = write(dir, "seeds.toml", SEEDS);
    let out = dir.join("out");
    let o = suspviz()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--timeseries",
            "none",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join("seeds")
}

fn report(folder: &Path, format: &str) -> String {
    let o = suspviz()
        .args(["report", folder.to_str().unwrap(), "--format", format])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// Whether `needles` are all found in `text`, each after the one before.
fn in_order(text: &str, needles: &[String]) -> bool {
    let mut from = 0;
    for n in needles {
        match text[from..].find(n.as_str()) {
            Some(i) => from += i + n.len(),
            None => return false,
        }
    }
    true
}

/// The text of each stage, from its heading to the next.
fn stage_blocks<'a>(text: &'a str, heading: &str) -> Vec<&'a str> {
    let blocks: Vec<&str> = text.split(heading).skip(1).collect();
    assert_eq!(blocks.len(), 3, "three stages:\n{text}");
    blocks
}

/// The (speed, seed) of each table row whose first two cells are a speed and a seed.
fn rows(cells: impl Iterator<Item = Vec<String>>) -> Vec<(f64, u64)> {
    cells
        .filter_map(|c| Some((c.first()?.parse().ok()?, c.get(1)?.parse().ok()?)))
        .collect()
}

#[test]
fn seeds_and_speeds_are_in_numeric_order_in_every_format() {
    let tmp = tempfile::tempdir().unwrap();
    let folder = run(tmp.path());
    let per_seed = |prefix: &str| -> Vec<String> {
        SEEDS_IN_ORDER
            .iter()
            .map(|s| format!("{prefix}seed {s}: "))
            .collect()
    };

    for format in ["table", "markdown"] {
        let text = report(&folder, format);
        assert!(
            text.contains("speeds [15.0, 30.0] km/h, seeds [1, 2, 10],"),
            "{format}:\n{text}"
        );
        for block in stage_blocks(&text, "Stage ") {
            assert!(in_order(block, &per_seed("  ")), "{format}:\n{block}");
            let table = if format == "table" {
                rows(
                    block
                        .lines()
                        .map(|l| l.split_whitespace().map(String::from).collect::<Vec<_>>()),
                )
            } else {
                rows(block.lines().filter(|l| l.starts_with('|')).map(|l| {
                    l.trim_matches('|')
                        .split('|')
                        .map(|c| c.trim().to_string())
                        .collect()
                }))
            };
            assert_eq!(table, cells_in_order(), "{format}:\n{block}");
        }
    }

    let html = report(&folder, "html");
    assert!(html.contains("<tr><th>speeds</th><td>15, 30 km/h</td></tr>"));
    assert!(html.contains("<tr><th>seeds (road realisations)</th><td>1, 2, 10</td></tr>"));
    for block in stage_blocks(&html, "<section class=\"stage\"") {
        assert!(in_order(block, &per_seed("<li>")), "{block}");
        // The index figure's legend: one marker per seed, each label a line of the SVG.
        let legend: Vec<String> = SEEDS_IN_ORDER
            .iter()
            .map(|s| format!("\nseed {s}\n</text>"))
            .collect();
        assert!(
            in_order(block, &legend),
            "the legend's seeds are out of order"
        );
        let table = rows(block.lines().filter(|l| l.starts_with("<tr")).map(|l| {
            l.split("<td class=\"n\">")
                .skip(1)
                .map(|c| c.split('<').next().unwrap_or("").to_string())
                .collect()
        }));
        assert_eq!(table, cells_in_order(), "{block}");
    }

    let json = report(&folder, "json");
    let j: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(j["seeds"], serde_json::json!(SEEDS_IN_ORDER));
    assert_eq!(j["speeds_kmh"], serde_json::json!(SPEEDS_IN_ORDER));
    for s in j["stages"].as_array().unwrap() {
        let cells: Vec<(f64, u64)> = s["chosen_indexes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c["speed_kmh"].as_f64().unwrap(),
                    c["seed"].as_u64().unwrap(),
                )
            })
            .collect();
        assert_eq!(cells, cells_in_order());
        assert_eq!(s["feasible_ranges_per_seed"].as_object().unwrap().len(), 3);
    }
    // The per-seed object's keys as written, in every stage.
    let keys: Vec<String> = SEEDS_IN_ORDER
        .iter()
        .map(|s| format!("\"{s}\": "))
        .collect();
    let objects: Vec<&str> = json
        .split("\"feasible_ranges_per_seed\": {")
        .skip(1)
        .collect();
    assert_eq!(objects.len(), 3);
    for o in objects {
        let o = &o[..o.find('}').unwrap()];
        assert!(in_order(o, &keys), "{o}");
    }
}
