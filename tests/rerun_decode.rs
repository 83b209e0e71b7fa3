//! Runs a small matching into the Rerun sink, decodes the `.rrd` files back and checks what a
//! user would see: the entity paths, one sweep row per grid point, the Index values against
//! the `Outcome`, the recording properties, one time-series row per sample, the replay frames
//! and the blueprints.
//!
//! `SUSPVIZ_KEEP_RRD=/some/dir` keeps the recordings there (to open them in a viewer).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::{ComponentIdentifier, Scalars, SeriesLines, TimelineName};
use suspviz::RerunSink;
use suspviz::VERSION;
use suspviz::physics::engineering_units;
use suspviz::rerun_sink::{FRAME_DT_S, SWEEPS_APP, TIMESERIES_APP};
use suspviz::{self as matching, Options, Outcome, Stage, TimeSeries};
use suspviz::{self as scenario, Scenario};

mod common;

const TEXT: &str = concat!(
    r#"
name = "decode_check"
description = "small matching for the Rerun decoding test"

"#,
    common::vehicle_toml!(),
    r#"
[limits]
travel_mm = 150.0

[road]
kind = "random"
grade = "C"
duration_s = 5.0

[run]
speeds_kmh = [20.0, 40.0]
dt_s = 0.001
seeds = [7]

[matching]
stiffness_coefficients = [0.7, 1.0, 1.3]
damping_coefficients = [0.8, 1.2]
ratios = [1.0, 2.0]
"#
);

/// Everything decoded from one `.rrd` file.
#[derive(Default)]
struct Decoded {
    /// Chunks of the recording store (not the blueprint).
    chunks: Vec<Chunk>,
    /// Application id of the recording store(s).
    apps: Vec<String>,
    /// Entity paths logged into a blueprint store.
    blueprint_paths: Vec<String>,
    activations: usize,
}

impl Decoded {
    fn read(p: &Path) -> Decoded {
        let mut d = Decoded::default();
        let file = File::open(p).unwrap_or_else(|e| panic!("cannot open {}: {e}", p.display()));
        for msg in DecoderApp::decode_eager(BufReader::new(file)).expect("an rrd stream") {
            match msg.expect("a message") {
                LogMsg::SetStoreInfo(info) => {
                    if info.info.store_id.is_recording() {
                        d.apps.push(info.info.store_id.application_id().to_string());
                    }
                }
                LogMsg::ArrowMsg(store, m) => {
                    let chunk = Chunk::from_arrow_msg(&m).expect("a chunk");
                    if store.is_recording() {
                        d.chunks.push(chunk);
                    } else {
                        d.blueprint_paths.push(chunk.entity_path().to_string());
                    }
                }
                LogMsg::BlueprintActivationCommand(_) => d.activations += 1,
            }
        }
        d
    }

    fn of<'a>(&'a self, entity: &'a str) -> impl Iterator<Item = &'a Chunk> + 'a {
        self.chunks
            .iter()
            .filter(move |c| c.entity_path().to_string() == entity)
    }

    fn has(&self, entity: &str) -> bool {
        self.of(entity).next().is_some()
    }

    /// Rows of an entity's temporal data.
    fn rows(&self, entity: &str) -> usize {
        self.of(entity)
            .filter(|c| !c.is_static())
            .map(|c| c.num_rows())
            .sum()
    }

    /// (time on `timeline`, scalars of the row) for every temporal row.
    fn scalars(&self, entity: &str, timeline: &'static str) -> Vec<(i64, Vec<f64>)> {
        let mut out = Vec::new();
        let name = TimelineName::from(timeline);
        for c in self.of(entity).filter(|c| !c.is_static()) {
            let times = c
                .timelines()
                .get(&name)
                .unwrap_or_else(|| panic!("{entity} has no timeline {timeline}"))
                .times_raw()
                .to_vec();
            let rows: Vec<Vec<f64>> = c
                .iter_slices::<f64>(Scalars::descriptor_scalars().component)
                .map(|s| s.to_vec())
                .collect();
            assert_eq!(times.len(), rows.len(), "{entity}: one time per row");
            out.extend(times.into_iter().zip(rows));
        }
        out.sort_by_key(|r| r.0);
        out
    }

    /// The strings of a static component (e.g. series names or a property).
    fn static_strings(&self, entity: &str, component: ComponentIdentifier) -> Vec<String> {
        self.of(entity)
            .filter(|c| c.is_static())
            .flat_map(|c| {
                c.iter_slices::<String>(component)
                    .flatten()
                    .map(|s| s.as_str().to_string())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn static_f64(&self, entity: &str, component: ComponentIdentifier) -> Vec<f64> {
        self.of(entity)
            .filter(|c| c.is_static())
            .flat_map(|c| {
                c.iter_slices::<f64>(component)
                    .flat_map(|s| s.to_vec())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn entity_paths(&self) -> BTreeMap<String, usize> {
        let mut m = BTreeMap::new();
        for c in &self.chunks {
            *m.entry(c.entity_path().to_string()).or_default() += c.num_rows();
        }
        m
    }
}

fn run(dir: &Path, text: &str) -> (Scenario, Outcome) {
    let scenario = scenario::parse(Path::new("t.toml"), text).expect("the test scenario is valid");
    let mut sink = RerunSink::create(dir, &scenario, true).expect("sink");
    let opts = Options {
        timeseries: TimeSeries::Selected,
        decimate: 1,
        jobs: 2,
    };
    let outcome =
        matching::run(&scenario, &opts, &mut [&mut sink], &|_| {}).expect("the matching runs");
    (scenario, outcome)
}

fn out_dir() -> (Option<tempfile::TempDir>, PathBuf) {
    match std::env::var_os("SUSPVIZ_KEEP_RRD") {
        Some(d) => {
            let p = PathBuf::from(d);
            std::fs::create_dir_all(&p).expect("keep dir");
            (None, p)
        }
        None => {
            let t = tempfile::tempdir().expect("tempdir");
            let p = t.path().to_path_buf();
            (Some(t), p)
        }
    }
}

#[test]
fn recordings_decode_to_what_was_computed() {
    let (_guard, dir) = out_dir();
    let (scenario, outcome) = run(&dir, TEXT);
    let files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for f in &files {
        assert!(
            f == "sweeps.rrd" || f == "timeseries.rrd",
            "unexpected file {f} in the output folder"
        );
    }

    // ----- sweeps.rrd
    let sw = Decoded::read(&dir.join("sweeps.rrd"));
    assert_eq!(
        sw.apps,
        vec![SWEEPS_APP.to_string()],
        "one recording, application {SWEEPS_APP}"
    );
    let sizes = [
        (Stage::Stiffness, 3usize),
        (Stage::Damping, 2),
        (Stage::Ratio, 2),
    ];
    assert_eq!(outcome.stages.len(), 3);
    for (st, (stage, n)) in outcome.stages.iter().zip(sizes) {
        assert_eq!(st.stage, stage);
        assert_eq!(st.points.len(), n);
        let s = stage.as_str();
        for j in 1..=7 {
            let e = format!("/{s}/index{j}/speeds");
            assert_eq!(sw.rows(&e), n, "{e}: one row per grid point");
            assert!(
                sw.has(&format!("/{s}/index{j}/chosen")),
                "{s}: chosen marker of index{j}"
            );
        }
        for e in ["frequency/modes", "wheel_hop/modes", "damping_ratio/modes"] {
            assert_eq!(
                sw.rows(&format!("/{s}/{e}")),
                n,
                "/{s}/{e}: one row per grid point"
            );
        }
        assert!(
            sw.has(&format!("/{s}/index4/limit")) && sw.has(&format!("/{s}/index5/limit")),
            "{s}: limit lines"
        );
        if !st.ranges.is_empty() {
            assert!(
                sw.has(&format!("/{s}/index1/feasible")),
                "{s}: feasible bar"
            );
        }
        assert!(sw.has(&format!("/{s}/about")), "{s}: header text");
    }

    // Index values: every point and speed of the stiffness stage, on its own timeline.
    let st = &outcome.stages[0];
    for j in 0..7 {
        let rows = sw.scalars(
            &format!("/stiffness/index{}/speeds", j + 1),
            "stiffness_N_per_mm",
        );
        assert_eq!(rows.len(), st.points.len());
        for p in &st.points {
            let x = p.value.round() as i64;
            let row = &rows
                .iter()
                .find(|r| r.0 == x)
                .unwrap_or_else(|| panic!("no row at {x} N/mm"))
                .1;
            assert_eq!(row.len(), scenario.speeds_kmh.len(), "one series per speed");
            for (si, cell) in p.cells.iter().enumerate() {
                let want = engineering_units(&cell.indexes)[j];
                assert_eq!(
                    row[si],
                    want,
                    "index{} at {x} N/mm, {} km/h",
                    j + 1,
                    cell.speed_kmh
                );
            }
        }
    }
    // The same rows sit on the shared timeline; the chosen marker sits on the chosen point.
    let shared = sw.scalars("/damping/index2/speeds", "sweep");
    let own = sw.scalars("/damping/index2/speeds", "damping_N_s_per_m");
    assert_eq!(
        shared, own,
        "the sweep timeline carries the stage's own numbers"
    );
    let d = &outcome.stages[1];
    let chosen = sw.scalars("/damping/index2/chosen", "damping_N_s_per_m");
    let x = (d.points[d.chosen].value * 1e3).round() as i64;
    let marker = chosen
        .iter()
        .find(|r| r.0 == x)
        .expect("a marker at the chosen damping");
    assert_eq!(
        marker.1[1],
        engineering_units(&d.points[d.chosen].cells[1].indexes)[1]
    );
    // Frequencies of a point against the linear model.
    let modes = sw.scalars("/stiffness/frequency/modes", "stiffness_N_per_mm");
    let p0 = &st.points[0];
    let lin = suspviz::physics::LinearCorner::new(
        &scenario.vehicle,
        &p0.suspension,
        suspviz::physics::Load::Full,
    )
    .summary();
    assert_eq!(
        modes[0].1[1], lin.partial_frequency_hz,
        "partial frequency, full load, first point"
    );
    assert_eq!(
        sw.rows("/chosen/transmissibility/body_acceleration"),
        suspviz::rerun_sink::TRANSMISSIBILITY_POINTS + 1
    );

    // Properties and the recording name.
    let props = |d: &Decoded| {
        assert_eq!(
            d.static_strings("/__properties/scenario", "toml".into()),
            vec![scenario.source_text.clone()]
        );
        assert_eq!(
            d.static_strings("/__properties/scenario", "name".into()),
            vec![scenario.name.clone()]
        );
        assert_eq!(
            d.static_strings("/__properties/suspviz", "version".into()),
            vec![VERSION.to_string()]
        );
        let seeds: Vec<u64> = d
            .of("/__properties/scenario")
            .flat_map(|c| {
                c.iter_slices::<u64>("seeds".into())
                    .flat_map(|s| s.to_vec())
                    .collect::<Vec<_>>()
            })
            .collect();
        assert_eq!(seeds, scenario.seeds);
        let k = d.static_f64("/__properties/design", "stiffness_n_per_mm".into());
        assert_eq!(k, vec![outcome.design.stiffness_n_per_m / 1e3]);
        let ct = d.static_f64("/__properties/design", "tension_damping_ns_per_mm".into());
        assert_eq!(ct, vec![outcome.design.tension_damping_ns_per_m / 1e3]);
        let cc = d.static_f64(
            "/__properties/design",
            "compression_damping_ns_per_mm".into(),
        );
        assert_eq!(cc, vec![outcome.design.compression_damping_ns_per_m / 1e3]);
        let names = d.static_strings(
            "/__properties",
            rerun::RecordingInfo::descriptor_name().component,
        );
        assert_eq!(names, vec![scenario.name.clone()], "recording name");
    };
    props(&sw);
    assert_eq!(sw.activations, 1, "one blueprint, activated");
    assert!(
        sw.blueprint_paths.iter().any(|p| p == "/viewport"),
        "the blueprint has a viewport"
    );
    assert!(
        sw.blueprint_paths.iter().any(|p| p == "/time_panel"),
        "the blueprint sets the time panel"
    );

    // How each file is encoded: the stream header's options (after the four-byte magic and
    // the four-byte version) start with the compression, 1 for LZ4 and 0 for none. Both files
    // go through suspviz's writer: the sweeps with LZ4, the time series uncompressed.
    let compression = |f: &str| {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        assert_eq!(&bytes[..4], b"RRF2", "{f}: an .rrd stream");
        bytes[8]
    };
    assert_eq!(compression("sweeps.rrd"), 1, "sweeps.rrd: LZ4");
    assert_eq!(
        compression("timeseries.rrd"),
        0,
        "timeseries.rrd: uncompressed"
    );

    // ----- timeseries.rrd
    let ts = Decoded::read(&dir.join("timeseries.rrd"));
    assert_eq!(ts.apps, vec![TIMESERIES_APP.to_string()]);
    props(&ts);
    assert_eq!(ts.activations, 1);
    let samples = scenario.sim.steps() as usize; // decimate 1
    let frames = 1 + (scenario.sim.duration_s / FRAME_DT_S + 1e-6).floor() as usize;
    for st in &outcome.stages {
        let s = st.stage.as_str();
        let traced = if st.start == st.chosen { 1 } else { 2 };
        for speed in &scenario.speeds_kmh {
            for load in ["empty", "full"] {
                for (signal, per_run) in [
                    ("displacement", 2),
                    ("acceleration", 1),
                    ("deformation", 1),
                    ("tire_load", 1),
                ] {
                    let e = format!("/timeseries/{s}/{speed}kmh/{load}/{signal}");
                    assert_eq!(ts.rows(&e), samples, "{e}: one row per sample");
                    let first = &ts.scalars(&e, "time")[0].1;
                    assert_eq!(
                        first.len(),
                        traced * per_run,
                        "{e}: one series per traced run"
                    );
                }
            }
            for e in ["parts", "wheels", "road"] {
                let e = format!("/replay/{s}/{speed}kmh/{e}");
                assert_eq!(ts.rows(&e), frames, "{e}: one row per frame");
            }
            assert!(ts.has(&format!("/replay_info/{s}/{speed}kmh")));
        }
    }
    // The paper's model: no stop entities, and the wheels keep their static radius and colour.
    for (p, _) in ts.entity_paths() {
        if let Some(rest) = p.strip_prefix("/replay/") {
            let leaf = rest.rsplit('/').next().unwrap();
            assert!(
                ["parts", "wheels", "road", "labels"].contains(&leaf) || leaf.starts_with("spring"),
                "{p}: not a part of the paper's replay"
            );
        }
    }
    for c in ts
        .chunks
        .iter()
        .filter(|c| c.entity_path().to_string().ends_with("/wheels") && !c.is_static())
    {
        assert_eq!(
            c.iter_slices::<u32>(rerun::Points2D::descriptor_colors().component)
                .count(),
            0,
            "paper's wheels: no colour per frame"
        );
    }
    for speed in &scenario.speeds_kmh {
        assert_eq!(
            ts.rows(&format!("/timeseries/road/{speed}kmh")),
            samples,
            "the road once per speed"
        );
    }
    // Index4 is the largest deformation of the empty run: the chosen run's series must reach it.
    let st = &outcome.stages[0];
    let e = "/timeseries/stiffness/40kmh/empty/deformation";
    let names = ts.static_strings(e, SeriesLines::descriptor_names().component);
    let k = names
        .iter()
        .position(|n| n.starts_with("chosen") || n.starts_with("start = chosen"))
        .expect("a chosen series");
    let max = ts
        .scalars(e, "time")
        .iter()
        .map(|r| r.1[k])
        .fold(f64::NEG_INFINITY, f64::max);
    let want = engineering_units(&st.points[st.chosen].cells[1].indexes)[3];
    assert!(
        (max - want).abs() <= 1.0 / 256.0,
        "max deformation {max} mm vs Index4 {want} mm"
    );

    if _guard.is_none() {
        eprintln!("kept in {}:", dir.display());
        for (p, n) in sw.entity_paths() {
            eprintln!("  sweeps {p}: {n} rows");
        }
    }
}

#[test]
fn several_seeds_give_one_series_per_speed_and_seed() {
    let text = TEXT
        .replace("seeds = [7]", "seeds = [7, 8]")
        .replace("duration_s = 5.0", "duration_s = 2.0");
    let dir = tempfile::tempdir().expect("tempdir");
    let (scenario, outcome) = run(dir.path(), &text);
    let sw = Decoded::read(&dir.path().join("sweeps.rrd"));
    for st in &outcome.stages {
        let s = st.stage.as_str();
        let names = sw.static_strings(
            &format!("/{s}/index1/speeds"),
            SeriesLines::descriptor_names().component,
        );
        assert_eq!(
            names,
            vec![
                "20 km/h · seed 7",
                "20 km/h · seed 8",
                "40 km/h · seed 7",
                "40 km/h · seed 8"
            ]
        );
        let timeline = match st.stage {
            Stage::Stiffness => "stiffness_N_per_mm",
            Stage::Damping => "damping_N_s_per_m",
            _ => "ratio_x100",
        };
        let rows = sw.scalars(&format!("/{s}/index5/speeds"), timeline);
        assert_eq!(rows.len(), st.points.len());
        for (row, p) in rows.iter().zip(&st.points) {
            // Cells are speed-major, then seed: the series order.
            let want: Vec<f64> = p
                .cells
                .iter()
                .map(|c| engineering_units(&c.indexes)[4])
                .collect();
            assert_eq!(row.1, want, "{s}: Index5 per speed and seed");
        }
    }
    // Time series: one entity per speed and seed.
    let ts = Decoded::read(&dir.path().join("timeseries.rrd"));
    for seed in &scenario.seeds {
        let e = format!("/timeseries/ratio/40kmh_seed{seed}/full/deformation");
        assert_eq!(ts.rows(&e), scenario.sim.steps() as usize, "{e}");
    }
}

/// Keeps every traced block (the values `timeseries.parquet` is written from).
#[derive(Default)]
struct Traces {
    groups: Vec<(
        Vec<matching::TraceRun>,
        std::sync::Arc<suspviz::physics::TraceBlock>,
    )>,
}

impl matching::Sink for Traces {
    fn trace(&mut self, g: &matching::TraceGroup) -> anyhow::Result<()> {
        self.groups
            .push((g.runs.to_vec(), std::sync::Arc::clone(g.block)));
        Ok(())
    }
    fn stage(&mut self, _: &matching::StageResult) -> anyhow::Result<()> {
        Ok(())
    }
    fn finish(&mut self, _: &Outcome) -> anyhow::Result<()> {
        Ok(())
    }
}

/// truck_limits on a short C-D road at 40 km/h, with coarse grids: the bump stop is touched at
/// full load and the wheel leaves the ground empty. (No road of truck_limits tops the suspension
/// out onto the rebound stop: its frames are checked grey, as its force says.)
fn truck_limits_short() -> String {
    let text = include_str!("../scenarios/truck_limits.toml");
    let a = text.find("segments = [").unwrap();
    let b = a + text[a..].find("]\n").unwrap() + 2;
    let text = format!(
        "{}segments = [{{ grade = \"C\", duration_s = 3.0 }}, {{ grade = \"D\", duration_s = 5.0 }}]\n{}",
        &text[..a],
        &text[b..]
    );
    text.replace(
        "speeds_kmh = [10.0, 20.0, 30.0, 40.0]",
        "speeds_kmh = [40.0]",
    )
    .replace(
        "stiffness_coefficients = { from = 0.65, to = 1.5, step = 0.05 }",
        "stiffness_coefficients = [0.65, 1.0, 1.4]",
    )
    .replace(
        "damping_coefficients = { from = 0.5, to = 1.5, step = 0.05 }",
        "damping_coefficients = [0.5, 1.0]",
    )
    .replace(
        "ratios = [1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0]",
        "ratios = [1.0, 2.0]",
    )
}

const STOP_FREE: u32 = 0x82828aff;
const STOP_CONTACT: u32 = 0xe62828ff;
const WHEEL: u32 = 0x46464eff;
const WHEEL_AIRBORNE: u32 = 0xffe100ff;

#[test]
fn replay_shows_the_stops_and_the_lift_off_where_the_forces_say() {
    let text = truck_limits_short();
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario =
        scenario::parse(Path::new("t.toml"), &text).expect("the shortened truck_limits is valid");
    assert!(
        scenario.vehicle.corner.bump_stop.is_some()
            && scenario.vehicle.corner.rebound_stop.is_some()
            && scenario.vehicle.corner.lift_off
    );
    let mut sink = RerunSink::create(dir.path(), &scenario, true).expect("sink");
    let mut traces = Traces::default();
    let opts = Options {
        timeseries: TimeSeries::Selected,
        decimate: 1,
        jobs: 2,
    };
    let outcome = matching::run(&scenario, &opts, &mut [&mut sink, &mut traces], &|_| {})
        .expect("the matching runs");
    drop(sink);
    let ts = Decoded::read(&dir.path().join("timeseries.rrd"));
    let frames = 1 + (scenario.sim.duration_s / FRAME_DT_S + 1e-6).floor() as usize;
    let (mut red, mut grey, mut airborne) = (0, 0, 0);
    for st in &outcome.stages {
        let s = st.stage.as_str();
        // The stage's traced runs and their samples: (t, [bump, rebound, tire] force).
        type Forces = Vec<(f64, [f64; 3])>;
        let mut runs: Vec<(matching::TraceRun, Forces)> = Vec::new();
        for (rs, b) in traces.groups.iter().filter(|g| g.0[0].stage == st.stage) {
            for (r, tr) in rs.iter().zip(&b.runs) {
                let k = match runs
                    .iter()
                    .position(|x| x.0.point == r.point && x.0.load == r.load)
                {
                    Some(k) => k,
                    None => {
                        runs.push((*r, Vec::new()));
                        runs.len() - 1
                    }
                };
                for j in 0..b.t_s.len() {
                    runs[k].1.push((
                        b.t_s[j],
                        [
                            tr.bump_stop_force_n[j],
                            tr.rebound_stop_force_n[j],
                            tr.tire_force_n[j],
                        ],
                    ));
                }
            }
        }
        // The cars in the order the replay draws them: start then chosen, empty then full.
        let mut cars: Vec<(usize, usize)> = Vec::new();
        for (k, (r, _)) in runs.iter().enumerate() {
            let slots: &[usize] = match r.role {
                matching::Role::Start => &[0],
                matching::Role::Chosen => &[1],
                matching::Role::StartChosen => &[0, 1],
                matching::Role::Other => &[],
            };
            for &slot in slots {
                cars.push((
                    k,
                    2 * (r.load == suspviz::physics::Load::Full) as usize + slot,
                ));
            }
        }
        cars.sort_by_key(|c| c.1);
        assert_eq!(cars.len(), 4, "{s}: four cars");
        // The force at a frame's time (the initial rest at 0: stops free, tire loaded).
        let force = |k: usize, t_ns: i64, which: usize| -> f64 {
            if t_ns == 0 {
                return if which == 2 { 1.0 } else { 0.0 };
            }
            let samples = &runs[k].1;
            let j = samples.partition_point(|x| ((x.0 * 1e9).round() as i64) < t_ns);
            assert!(
                j < samples.len() && ((samples[j].0 * 1e9).round() as i64 - t_ns).abs() <= 1,
                "{s}: a frame at a sample"
            );
            samples[j].1[which]
        };
        let colors = |leaf: &str, component: ComponentIdentifier| -> Vec<(i64, Vec<u32>)> {
            let e = format!("/replay/{s}/40kmh/{leaf}");
            let mut rows = Vec::new();
            for c in ts.of(&e).filter(|c| !c.is_static()) {
                let times = c
                    .timelines()
                    .get(&TimelineName::from("time"))
                    .expect("time")
                    .times_raw()
                    .to_vec();
                let cols: Vec<Vec<u32>> = c
                    .iter_slices::<u32>(component)
                    .map(|x| x.to_vec())
                    .collect();
                if cols.is_empty() {
                    continue;
                }
                rows.extend(times.into_iter().zip(cols));
            }
            rows.sort_by_key(|r| r.0);
            assert_eq!(rows.len(), frames, "{e}: a colour row per frame");
            rows
        };
        for (leaf, which, component) in [
            (
                "bump_stops",
                0,
                rerun::Boxes2D::descriptor_colors().component,
            ),
            (
                "rebound_stops",
                1,
                rerun::LineStrips2D::descriptor_colors().component,
            ),
        ] {
            for (t, row) in colors(leaf, component) {
                assert_eq!(row.len(), cars.len(), "{s} {leaf}: one per car");
                for (c, &(k, _)) in row.iter().zip(&cars) {
                    let on = force(k, t, which) > 0.0;
                    assert_eq!(
                        *c,
                        if on { STOP_CONTACT } else { STOP_FREE },
                        "{s} {leaf} at {t} ns: force {}",
                        force(k, t, which)
                    );
                    if which == 0 {
                        if on { red += 1 } else { grey += 1 }
                    }
                }
            }
        }
        for (t, row) in colors("wheels", rerun::Points2D::descriptor_colors().component) {
            for (c, &(k, _)) in row.iter().zip(&cars) {
                let off = force(k, t, 2) <= 0.0;
                assert_eq!(
                    *c,
                    if off { WHEEL_AIRBORNE } else { WHEEL },
                    "{s} wheel at {t} ns"
                );
                airborne += off as usize;
            }
        }
    }
    assert!(
        red > 0 && grey > 0,
        "the test road must touch the bump stop in some frames, not all ({red} red, {grey} grey)"
    );
    assert!(
        airborne > 0,
        "the test road must lift the wheel off in some frame"
    );
}
