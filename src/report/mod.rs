//! `suspviz report`: feasible ranges and the chosen design, from the Parquet tables alone
//! (the scenario comes from their key-value metadata), never from the simulation.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;

use anyhow::{Context, anyhow};
use arrow::array::{Array, AsArray, RecordBatch};
use arrow::datatypes::{Float64Type, Int32Type, Int64Type};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use serde::Serialize;

use crate::app::UsageError;
use crate::cli::Format;
use crate::comfort::comfort_band;
use crate::indexes::Indexes;
use crate::matching::{self, Cell, Limit, Point, Range, Stage, StageResult};
use crate::scenario::{self, Scenario};
use crate::sim::RunStats;
use crate::vehicle::{FrequencySummary, LinearCorner, Load, Suspension};

mod html;

/// What `indexes.parquet` holds, read back.
pub struct Stored {
    pub scenario_text: String,
    /// The suspviz version that wrote the folder, if recorded.
    pub version: Option<String>,
    pub rows: usize,
    /// (stage, point, speed bits, seed) → Index1–7 in table units (None = null).
    values: BTreeMap<(String, i32, u64, i64), [Option<f64>; 7]>,
    batches: Vec<RecordBatch>,
}

impl Stored {
    pub fn indexes_of(&self, stage: &str, point: usize, speed_kmh: f64, seed: u64) -> Option<[Option<f64>; 7]> {
        self.values.get(&(stage.to_string(), point as i32, speed_kmh.to_bits(), seed as i64)).copied()
    }
}

fn f64_col<'a>(b: &'a RecordBatch, name: &str) -> anyhow::Result<&'a arrow::array::PrimitiveArray<Float64Type>> {
    b.column_by_name(name).and_then(|c| c.as_primitive_opt::<Float64Type>()).ok_or_else(|| anyhow!("indexes.parquet has no Float64 column {name}"))
}

fn str_at(b: &RecordBatch, name: &str, i: usize) -> anyhow::Result<String> {
    let c = b.column_by_name(name).ok_or_else(|| anyhow!("indexes.parquet has no column {name}"))?;
    let d = c.as_dictionary_opt::<Int32Type>().ok_or_else(|| anyhow!("column {name} is not a dictionary"))?;
    let values = d.values().as_string::<i32>();
    Ok(values.value(d.keys().value(i) as usize).to_string())
}

/// Reads `indexes.parquet` of a recording folder.
pub fn load(dir: &Path) -> anyhow::Result<Stored> {
    let path = dir.join("indexes.parquet");
    let file = File::open(&path).map_err(|e| UsageError(format!("{}: cannot open ({e}); is {} a folder written by `suspviz run`?", path.display(), dir.display())))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).with_context(|| format!("{} is not a readable Parquet file", path.display()))?;
    let kv = builder.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default();
    let scenario_text = kv
        .iter()
        .find(|k| k.key == "suspviz.scenario")
        .and_then(|k| k.value.clone())
        .ok_or_else(|| anyhow!("{} has no suspviz.scenario metadata", path.display()))?;
    let version = kv.iter().find(|k| k.key == "suspviz.version").and_then(|k| k.value.clone());
    let batches: Vec<RecordBatch> = builder.build()?.collect::<Result<_, _>>()?;
    let mut values = BTreeMap::new();
    let mut rows = 0;
    for b in &batches {
        let point = b.column_by_name("point").and_then(|c| c.as_primitive_opt::<Int32Type>()).ok_or_else(|| anyhow!("no point column"))?;
        let seed = b.column_by_name("seed").and_then(|c| c.as_primitive_opt::<Int64Type>()).ok_or_else(|| anyhow!("no seed column"))?;
        let speed = f64_col(b, "speed_kmh")?;
        let ix: Vec<_> = (1..=7).map(|i| f64_col(b, &format!("index{i}"))).collect::<Result<_, _>>()?;
        for r in 0..b.num_rows() {
            let v: [Option<f64>; 7] = std::array::from_fn(|i| ix[i].is_valid(r).then(|| ix[i].value(r)));
            values.insert((str_at(b, "stage", r)?, point.value(r), speed.value(r).to_bits(), seed.value(r)), v);
            rows += 1;
        }
    }
    Ok(Stored { scenario_text, version, rows, values, batches })
}

/// Rebuilds every stage from the stored rows and analyses it with the run's own functions.
fn stages(stored: &Stored, sc: &Scenario) -> anyhow::Result<Vec<StageResult>> {
    struct Row {
        coefficient: f64,
        suspension: Suspension,
        cell: Cell,
        start: bool,
    }
    let mut by_stage: BTreeMap<(usize, i32), Vec<Row>> = BTreeMap::new();
    let order = ["stiffness", "damping", "ratio", "design"];
    for b in &stored.batches {
        let point = b.column_by_name("point").and_then(|c| c.as_primitive_opt::<Int32Type>()).ok_or_else(|| anyhow!("no point column"))?;
        let seed = b.column_by_name("seed").and_then(|c| c.as_primitive_opt::<Int64Type>()).ok_or_else(|| anyhow!("no seed column"))?;
        let start = b.column_by_name("start").and_then(|c| c.as_boolean_opt()).ok_or_else(|| anyhow!("no start column"))?;
        let diverged = b.column_by_name("diverged").and_then(|c| c.as_boolean_opt()).ok_or_else(|| anyhow!("no diverged column"))?;
        let (coef, k, ct, cc, speed) = (
            f64_col(b, "coefficient")?,
            f64_col(b, "stiffness_n_per_mm")?,
            f64_col(b, "tension_damping_ns_per_mm")?,
            f64_col(b, "compression_damping_ns_per_mm")?,
            f64_col(b, "speed_kmh")?,
        );
        let ix: Vec<_> = (1..=7).map(|i| f64_col(b, &format!("index{i}"))).collect::<Result<_, _>>()?;
        let extra = |load: &str| -> anyhow::Result<[&arrow::array::PrimitiveArray<Float64Type>; 5]> {
            Ok([
                f64_col(b, &format!("weighted_rms_{load}_m_s2"))?,
                f64_col(b, &format!("vdv_{load}_m_s175"))?,
                f64_col(b, &format!("peak_sprung_acceleration_{load}_m_s2"))?,
                f64_col(b, &format!("peak_tire_load_coefficient_{load}"))?,
                f64_col(b, &format!("time_off_ground_{load}_s"))?,
            ])
        };
        let (xe, xf) = (extra("empty")?, extra("full")?);
        for r in 0..b.num_rows() {
            let stage = str_at(b, "stage", r)?;
            let si = order.iter().position(|s| *s == stage).ok_or_else(|| anyhow!("unknown stage {stage:?} in indexes.parquet"))?;
            let g = |i: usize| if ix[i].is_valid(r) { ix[i].value(r) } else { f64::NAN };
            let d = diverged.value(r);
            let indexes = Indexes {
                index1: g(0),
                index2: g(1),
                index3: g(2),
                index4: g(3) / 1e3,
                index5: g(4) / 1e3,
                index6: g(5) / 1e3,
                index7: g(6) / 1e3,
            };
            let stats = |x: &[&arrow::array::PrimitiveArray<Float64Type>; 5]| {
                let v = |i: usize| if x[i].is_valid(r) { x[i].value(r) } else { 0.0 };
                RunStats {
                    weighted_rms_m_s2: v(0),
                    vdv_m_s175: v(1),
                    peak_sprung_acceleration_m_s2: v(2),
                    peak_tire_load_coefficient: v(3),
                    time_off_ground_s: v(4),
                    diverged: d,
                    ..Default::default()
                }
            };
            by_stage.entry((si, point.value(r))).or_default().push(Row {
                coefficient: coef.value(r),
                suspension: Suspension {
                    stiffness_n_per_m: k.value(r) * 1e3,
                    tension_damping_ns_per_m: ct.value(r) * 1e3,
                    compression_damping_ns_per_m: cc.value(r) * 1e3,
                },
                cell: Cell { speed_kmh: speed.value(r), seed: seed.value(r) as u64, empty: stats(&xe), full: stats(&xf), indexes, diverged: d },
                start: start.value(r),
            });
        }
    }
    let mut out = Vec::new();
    for (si, name) in order.iter().enumerate() {
        let stage = match *name {
            "stiffness" => Stage::Stiffness,
            "damping" => Stage::Damping,
            "ratio" => Stage::Ratio,
            _ => Stage::Design,
        };
        let mut pts = Vec::new();
        let mut start = 0;
        for ((s, p), rows) in by_stage.range((si, i32::MIN)..=(si, i32::MAX)) {
            debug_assert_eq!(*s, si);
            let mut cells: Vec<&Row> = rows.iter().collect();
            // Speed-major, then seed, in the scenario's order (as the run produced them).
            let pos = |c: &Cell| {
                (
                    sc.speeds_kmh.iter().position(|&v| v == c.speed_kmh).unwrap_or(usize::MAX),
                    sc.seeds.iter().position(|&v| v == c.seed).unwrap_or(usize::MAX),
                )
            };
            cells.sort_by_key(|r| pos(&r.cell));
            if cells.len() != sc.speeds_kmh.len() * sc.seeds.len() {
                return Err(anyhow!("indexes.parquet: stage {name} point {p} has {} rows, expected {}", cells.len(), sc.speeds_kmh.len() * sc.seeds.len()));
            }
            if cells[0].start {
                start = pts.len();
            }
            let susp = cells[0].suspension;
            pts.push(Point {
                index: *p as usize,
                coefficient: cells[0].coefficient,
                value: stage.value(&susp),
                suspension: susp,
                cells: cells.iter().map(|r| r.cell).collect(),
                feasible: false,
                feasible_per_seed: vec![],
                margins: vec![],
                objective: 0.0,
            });
        }
        if !pts.is_empty() {
            out.push(matching::analyse(sc, stage, pts, start));
        }
    }
    Ok(out)
}

#[derive(Serialize)]
struct Freq {
    partial_frequency_hz: f64,
    partial_damping_ratio: f64,
    body_frequency_hz: f64,
    body_damping_ratio: f64,
    body_overdamped: bool,
    wheel_hop_frequency_hz: f64,
    wheel_hop_damping_ratio: f64,
    wheel_hop_overdamped: bool,
}

impl From<FrequencySummary> for Freq {
    fn from(f: FrequencySummary) -> Self {
        Self {
            partial_frequency_hz: f.partial_frequency_hz,
            partial_damping_ratio: f.partial_damping_ratio,
            body_frequency_hz: f.modes.body.frequency_hz,
            body_damping_ratio: f.modes.body.damping_ratio,
            body_overdamped: f.modes.body.overdamped,
            wheel_hop_frequency_hz: f.modes.wheel_hop.frequency_hz,
            wheel_hop_damping_ratio: f.modes.wheel_hop.damping_ratio,
            wheel_hop_overdamped: f.modes.wheel_hop.overdamped,
        }
    }
}

#[derive(Serialize)]
struct LoadFreq {
    empty: Freq,
    full: Freq,
}

fn load_freq(sc: &Scenario, s: &Suspension) -> LoadFreq {
    let f = |l| Freq::from(LinearCorner::new(&sc.vehicle, s, l).summary());
    LoadFreq { empty: f(Load::Empty), full: f(Load::Full) }
}

#[derive(Serialize)]
struct Initial {
    stiffness_n_per_mm: f64,
    damping_ns_per_mm: f64,
    full_load_frequency_hz: f64,
    damping_ratio: f64,
    frequency: LoadFreq,
}

#[derive(Serialize)]
struct ChosenCell {
    speed_kmh: f64,
    seed: u64,
    index1: Option<f64>,
    index2: Option<f64>,
    index3: Option<f64>,
    index4: Option<f64>,
    index5: Option<f64>,
    index6: Option<f64>,
    index7: Option<f64>,
    feasible: bool,
    /// ISO 2631-1 Wk-weighted RMS acceleration and its comfort band, empty and full.
    weighted_rms_empty_m_s2: Option<f64>,
    weighted_rms_full_m_s2: Option<f64>,
    comfort_empty: Option<&'static str>,
    comfort_full: Option<&'static str>,
    peak_tire_load_coefficient_empty: Option<f64>,
    time_off_ground_empty_s: Option<f64>,
}

#[derive(Serialize)]
struct StageReport {
    stage: &'static str,
    /// The swept quantity.
    parameter: &'static str,
    unit: &'static str,
    grid: Vec<f64>,
    coefficients: Vec<f64>,
    feasible_ranges: Vec<[f64; 2]>,
    /// Limit binding at each range's low and high edge (null: the grid's end).
    range_limits: Vec<[Option<Limit>; 2]>,
    feasible_ranges_per_seed: BTreeMap<String, Vec<[f64; 2]>>,
    any_feasible: bool,
    /// When nothing is feasible: the limit that binds at the least-violating point.
    binding_limit: Option<Limit>,
    start: f64,
    chosen: f64,
    chosen_point: usize,
    chosen_indexes: Vec<ChosenCell>,
    /// Runs that diverged (NaN or inf): their points count as infeasible.
    diverged: Vec<String>,
}

#[derive(Serialize)]
struct Design {
    stiffness_n_per_mm: f64,
    tension_damping_ns_per_mm: f64,
    compression_damping_ns_per_mm: f64,
    ratio: f64,
    frequency: LoadFreq,
}

#[derive(Serialize)]
struct Report {
    scenario: String,
    description: String,
    travel_limit_mm: f64,
    speeds_kmh: Vec<f64>,
    seeds: Vec<u64>,
    initial: Initial,
    stages: Vec<StageReport>,
    design: Design,
}

fn pairs(r: &[Range]) -> Vec<[f64; 2]> {
    r.iter().map(|r| [r.low, r.high]).collect()
}

fn build(sc: &Scenario, stages: &[StageResult]) -> Report {
    let init = Suspension::symmetric(sc.initial.stiffness_n_per_m, sc.initial.damping_ns_per_m);
    let last = stages.last().expect("a recording has at least one stage");
    let design = last.points[last.chosen].suspension;
    let travel = sc.travel_limit_m * 1e3;
    Report {
        scenario: sc.name.clone(),
        description: sc.description.clone(),
        travel_limit_mm: travel,
        speeds_kmh: sc.speeds_kmh.clone(),
        seeds: sc.seeds.clone(),
        initial: Initial {
            stiffness_n_per_mm: init.stiffness_n_per_m / 1e3,
            damping_ns_per_mm: init.tension_damping_ns_per_m / 1e3,
            full_load_frequency_hz: sc.initial.full_load_frequency_hz,
            damping_ratio: sc.initial.damping_ratio,
            frequency: load_freq(sc, &init),
        },
        stages: stages
            .iter()
            .map(|st| {
                let p = &st.points[st.chosen];
                StageReport {
                    stage: st.stage.as_str(),
                    parameter: match st.stage {
                        Stage::Stiffness | Stage::Design => "stiffness",
                        Stage::Damping => "damping (geometric mean of tension and compression)",
                        Stage::Ratio => "tension/compression ratio",
                    },
                    unit: st.stage.unit(),
                    grid: st.points.iter().map(|p| p.value).collect(),
                    coefficients: st.points.iter().map(|p| p.coefficient).collect(),
                    feasible_ranges: pairs(&st.ranges),
                    range_limits: st.ranges.iter().map(|r| [r.low_limit, r.high_limit]).collect(),
                    feasible_ranges_per_seed: st.ranges_per_seed.iter().map(|(s, r)| (s.to_string(), pairs(r))).collect(),
                    any_feasible: st.any_feasible,
                    binding_limit: st.binding,
                    start: st.points[st.start].value,
                    chosen: p.value,
                    chosen_point: p.index,
                    diverged: st.diverged().map(|(p, c)| matching::describe_diverged(st.stage, p, c)).collect(),
                    chosen_indexes: p
                        .cells
                        .iter()
                        .map(|c| {
                            let v = crate::indexes::engineering_units(&c.indexes).map(|x| (!c.diverged).then_some(x));
                            ChosenCell {
                                speed_kmh: c.speed_kmh,
                                seed: c.seed,
                                index1: v[0],
                                index2: v[1],
                                index3: v[2],
                                index4: v[3],
                                index5: v[4],
                                index6: v[5],
                                index7: v[6],
                                feasible: !c.diverged
                                    && v[3].is_some_and(|x| x < 0.0)
                                    && v[4].is_some_and(|x| x > -travel)
                                    && sc.tire_load_cap.is_none_or(|cap| v[2].is_some_and(|x| x < cap)),
                                weighted_rms_empty_m_s2: (!c.diverged).then_some(c.empty.weighted_rms_m_s2),
                                weighted_rms_full_m_s2: (!c.diverged).then_some(c.full.weighted_rms_m_s2),
                                comfort_empty: (!c.diverged).then(|| comfort_band(c.empty.weighted_rms_m_s2)),
                                comfort_full: (!c.diverged).then(|| comfort_band(c.full.weighted_rms_m_s2)),
                                peak_tire_load_coefficient_empty: (!c.diverged).then_some(c.empty.peak_tire_load_coefficient),
                                time_off_ground_empty_s: (!c.diverged).then_some(c.empty.time_off_ground_s),
                            }
                        })
                        .collect(),
                }
            })
            .collect(),
        design: Design {
            stiffness_n_per_mm: design.stiffness_n_per_m / 1e3,
            tension_damping_ns_per_mm: design.tension_damping_ns_per_m / 1e3,
            compression_damping_ns_per_mm: design.compression_damping_ns_per_m / 1e3,
            ratio: design.ratio(),
            frequency: load_freq(sc, &design),
        },
    }
}

fn limit_name(l: &Option<Limit>) -> &'static str {
    l.map_or("grid end", |l| l.describe())
}

fn render_text(r: &Report, markdown: bool) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let h = |o: &mut String, t: &str| {
        if markdown {
            let _ = writeln!(o, "\n## {t}\n");
        } else {
            let _ = writeln!(o, "\n{t}\n{}", "-".repeat(t.chars().count()));
        }
    };
    if markdown {
        let _ = writeln!(o, "# suspviz report: {}", r.scenario);
    } else {
        let _ = writeln!(o, "suspviz report: {}", r.scenario);
    }
    if !r.description.is_empty() {
        let _ = writeln!(o, "{}", r.description);
    }
    let _ = writeln!(o, "speeds {:?} km/h, seeds {:?}, travel limit {} mm", r.speeds_kmh, r.seeds, r.travel_limit_mm);
    h(&mut o, "Initial selection (frequency domain)");
    let _ = writeln!(
        o,
        "k0 = {:.1} N/mm, c0 = {:.2} N·s/mm (full-load {:.2} Hz, ζ = {:.4})",
        r.initial.stiffness_n_per_mm, r.initial.damping_ns_per_mm, r.initial.full_load_frequency_hz, r.initial.damping_ratio
    );
    freq_table(&mut o, &r.initial.frequency, markdown);
    for s in &r.stages {
        h(&mut o, &format!("Stage {}: {} [{}]", s.stage, s.parameter, s.unit));
        let grid: Vec<String> = s.grid.iter().map(|g| format!("{g:.4}")).collect();
        let _ = writeln!(o, "grid ({} points): {}", s.grid.len(), grid.join(", "));
        if s.feasible_ranges.is_empty() {
            let _ = writeln!(o, "feasible: NONE — binding limit: {}; carried on the least-violating point", limit_name(&s.binding_limit));
        }
        for (rg, lim) in s.feasible_ranges.iter().zip(&s.range_limits) {
            let _ = writeln!(o, "feasible: {:.4} – {:.4} {}  (low edge: {}; high edge: {})", rg[0], rg[1], s.unit, limit_name(&lim[0]), limit_name(&lim[1]));
        }
        if r.seeds.len() > 1 {
            for (seed, rs) in &s.feasible_ranges_per_seed {
                let t: Vec<String> = rs.iter().map(|r| format!("{:.4} – {:.4}", r[0], r[1])).collect();
                let _ = writeln!(o, "  seed {seed}: {}", if t.is_empty() { "none".into() } else { t.join(", ") });
            }
        }
        let _ = writeln!(o, "start {:.4}, chosen {:.4} {} (point {})", s.start, s.chosen, s.unit, s.chosen_point);
        for d in &s.diverged {
            let _ = writeln!(o, "DIVERGED: {d}");
        }
        if let Some(c) = s.chosen_indexes.last() {
            let _ = writeln!(
                o,
                "ride comfort at {} km/h (ISO 2631-1 a_w): empty {}, full {}",
                c.speed_kmh,
                c.comfort_empty.unwrap_or("diverged"),
                c.comfort_full.unwrap_or("diverged")
            );
        }
        let sep = if markdown { "|" } else { " " };
        let head = ["speed km/h", "seed", "Index1 m/s²", "Index2 m/s²", "Index3 –", "Index4 mm", "Index5 mm", "Index6 mm", "Index7 mm", "ok", "a_w E m/s²", "a_w F m/s²"];
        if markdown {
            let _ = writeln!(o, "\n| {} |\n|{}|", head.join(" | "), vec!["---"; head.len()].join("|"));
        } else {
            let _ = writeln!(o, "{}", head.iter().map(|c| format!("{c:>11}")).collect::<Vec<_>>().join(" "));
        }
        for c in &s.chosen_indexes {
            let f = |v: Option<f64>, p: usize| v.map_or("null".to_string(), |x| format!("{x:.p$}"));
            let cells = [
                format!("{}", c.speed_kmh),
                c.seed.to_string(),
                f(c.index1, 4),
                f(c.index2, 4),
                f(c.index3, 4),
                f(c.index4, 2),
                f(c.index5, 2),
                f(c.index6, 2),
                f(c.index7, 2),
                if c.feasible { "yes".into() } else { "NO".into() },
                f(c.weighted_rms_empty_m_s2, 3),
                f(c.weighted_rms_full_m_s2, 3),
            ];
            if markdown {
                let _ = writeln!(o, "| {} |", cells.join(" | "));
            } else {
                let _ = writeln!(o, "{}", cells.iter().map(|c| format!("{c:>11}")).collect::<Vec<_>>().join(sep));
            }
        }
    }
    h(&mut o, "Design");
    let d = &r.design;
    let _ = writeln!(
        o,
        "stiffness {:.1} N/mm, tension damping {:.2} N·s/mm, compression damping {:.2} N·s/mm, ratio {:.3}",
        d.stiffness_n_per_mm, d.tension_damping_ns_per_mm, d.compression_damping_ns_per_mm, d.ratio
    );
    freq_table(&mut o, &d.frequency, markdown);
    o
}

fn freq_table(o: &mut String, f: &LoadFreq, markdown: bool) {
    use std::fmt::Write;
    let rows = [("empty", &f.empty), ("full", &f.full)];
    if markdown {
        let _ = writeln!(o, "\n| load | partial Hz | partial ζ | body Hz | body ζ | wheel-hop Hz | wheel-hop ζ |\n|---|---|---|---|---|---|---|");
    } else {
        let _ = writeln!(o, "{:>6} {:>11} {:>10} {:>8} {:>7} {:>13} {:>12}", "load", "partial Hz", "partial ζ", "body Hz", "body ζ", "wheel-hop Hz", "wheel-hop ζ");
    }
    for (name, x) in rows {
        let od = |b: bool| if b { " (overdamped)" } else { "" };
        let c = [
            name.to_string(),
            format!("{:.3}", x.partial_frequency_hz),
            format!("{:.3}", x.partial_damping_ratio),
            format!("{:.3}", x.body_frequency_hz),
            format!("{:.3}{}", x.body_damping_ratio, od(x.body_overdamped)),
            format!("{:.3}", x.wheel_hop_frequency_hz),
            format!("{:.3}{}", x.wheel_hop_damping_ratio, od(x.wheel_hop_overdamped)),
        ];
        if markdown {
            let _ = writeln!(o, "| {} |", c.join(" | "));
        } else {
            let _ = writeln!(o, "{:>6} {:>11} {:>10} {:>8} {:>7} {:>13} {:>12}", c[0], c[1], c[2], c[3], c[4], c[5], c[6]);
        }
    }
}

/// `suspviz report DIR`.
pub fn report(dir: &Path, format: Format) -> anyhow::Result<String> {
    let stored = load(dir)?;
    let sc = scenario::parse(&dir.join("scenario.toml"), &stored.scenario_text).map_err(|e| anyhow!("the stored scenario no longer validates: {e}"))?;
    let st = stages(&stored, &sc)?;
    if st.is_empty() {
        return Err(anyhow!("{}: indexes.parquet has no rows", dir.display()));
    }
    let r = build(&sc, &st);
    Ok(match format {
        Format::Json => serde_json::to_string_pretty(&r)? + "\n",
        Format::Table => render_text(&r, false),
        Format::Markdown => render_text(&r, true),
        Format::Html => html::render(&sc, &st, &r)?,
    })
}
