//! Feasibility, interpolated range edges and the choice, on synthetic index tables whose
//! crossings are known exactly; and the no-feasible-point path end to end.

use std::path::Path;

use suspviz as scenario;
use suspviz::physics::Indexes;
use suspviz::physics::RunStats;
use suspviz::physics::Suspension;
use suspviz::{self as matching, Cell, Limit, Point, Stage};

const SCENARIO: &str = r#"
name = "synthetic"
[vehicle]
sprung_mass_empty_kg = 1500.0
sprung_mass_full_kg = 4200.0
unsprung_mass_kg = 450.0
tire_stiffness_n_per_mm = 1800.0
[limits]
travel_mm = 150.0
[road]
kind = "random"
grade = "C"
duration_s = 2.0
[run]
speeds_kmh = [10.0, 40.0]
[matching]
stiffness_coefficients = [0.5, 1.0, 1.5]
damping_coefficients = [1.0]
ratios = [1.0]
"#;

/// A point at stiffness `k` N/mm whose Index4 and Index5 (m) are linear in k, worst at 40 km/h.
fn point(i: usize, k: f64) -> Point {
    let cells = [10.0, 40.0]
        .iter()
        .map(|&v| {
            let worse = if v == 40.0 { 0.01 } else { 0.0 };
            // Index5 = -0.30 + 0.0004·k, Index4 = -0.05 + 0.0001·k, each 10 mm worse at 40 km/h.
            let ix = Indexes {
                index1: 1.0 + k / 1000.0,
                index2: 0.5 + k / 1000.0,
                index3: 0.2 + k / 10000.0,
                index4: -0.05 + 0.0001 * k + worse,
                index5: -0.30 + 0.0004 * k - worse,
                index6: 0.003,
                index7: 0.004,
            };
            let st = RunStats::default();
            Cell::with_indexes(v, 1, st, st, ix, false)
        })
        .collect();
    Point::new(
        Stage::Stiffness,
        i,
        k / 400.0,
        Suspension::symmetric(k * 1e3, 30e3),
        cells,
    )
}

#[test]
fn range_edges_are_interpolated_at_the_binding_limit() {
    let sc = scenario::parse(Path::new("s.toml"), SCENARIO).unwrap();
    // Grid 300, 325, ..., 450 N/mm.
    let pts: Vec<Point> = (0..7).map(|i| point(i, 300.0 + 25.0 * i as f64)).collect();
    // At 40 km/h: Index5 = -0.31 + 0.0004 k > -0.15 ⇔ k > 400; Index4 = -0.04 + 0.0001 k < 0 ⇔ k < 400.
    // The two limits meet at k = 400 exactly: nothing is strictly feasible.
    let st = matching::analyse(&sc, Stage::Stiffness, pts, 2, &[]);
    assert!(!st.any_feasible);
    assert!(st.ranges.is_empty());
    assert!(st.binding.is_some());

    // Widen: Index4 crosses 0 at 40 km/h at k = 440 instead.
    let pts: Vec<Point> = (0..7)
        .map(|i| {
            let mut p = point(i, 300.0 + 25.0 * i as f64);
            for c in &mut p.cells {
                c.indexes.index4 -= 0.004;
            }
            p
        })
        .collect();
    let st = matching::analyse(&sc, Stage::Stiffness, pts, 2, &[]);
    assert!(st.any_feasible);
    assert_eq!(st.ranges.len(), 1);
    let r = st.ranges[0];
    assert!((r.low - 400.0).abs() < 1e-9, "{r:?}");
    assert!((r.high - 440.0).abs() < 1e-9, "{r:?}");
    assert_eq!(r.low_limit, Some(Limit::Index5BumpStop));
    assert_eq!(r.high_limit, Some(Limit::Index4TopOut));
    // Feasible grid points: 425 only (400 sits on the Index5 limit, which must be exceeded).
    let feasible: Vec<f64> = st
        .points
        .iter()
        .filter(|p| p.feasible)
        .map(|p| p.value)
        .collect();
    assert_eq!(feasible, vec![425.0]);
    assert_eq!(st.points[st.chosen].value, 425.0);
}

#[test]
fn the_choice_is_the_feasible_point_with_the_lowest_objective() {
    let sc = scenario::parse(Path::new("s.toml"), SCENARIO).unwrap();
    let pts: Vec<Point> = (0..7)
        .map(|i| {
            let mut p = point(i, 300.0 + 25.0 * i as f64);
            for c in &mut p.cells {
                c.indexes.index4 -= 0.02; // top-out far away
            }
            p
        })
        .collect();
    let st = matching::analyse(&sc, Stage::Stiffness, pts, 3, &[]);
    // Feasible from k > 400 (Index5) to the grid's end; Index1–3 grow with k: choose 425.
    assert_eq!(st.ranges.len(), 1);
    assert_eq!(st.ranges[0].high, 450.0);
    assert_eq!(st.ranges[0].high_limit, None);
    assert_eq!(st.points[st.chosen].value, 425.0);
    // The objective is normalised by the starting point (index 3): 1 there.
    assert!((st.points[3].objective - 1.0).abs() < 1e-12);
}

#[test]
fn nothing_feasible_still_completes_and_names_the_binding_limit() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SCENARIO
        .replace("travel_mm = 150.0", "travel_mm = 20.0")
        .replace("duration_s = 2.0", "duration_s = 4.0");
    let scen = tmp.path().join("tight.toml");
    std::fs::write(&scen, text).unwrap();
    let out = tmp.path().join("out");
    let o = assert_cmd::Command::cargo_bin("suspviz")
        .unwrap()
        .args([
            "run",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--timeseries",
            "none",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("none (binding: Index5 > −travel"),
        "{stdout}"
    );
    let o = assert_cmd::Command::cargo_bin("suspviz")
        .unwrap()
        .args([
            "report",
            out.join("synthetic").to_str().unwrap(),
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["stages"][0]["any_feasible"], false);
    assert_eq!(j["stages"][0]["binding_limit"], "index5_bump_stop");
    // The least-violating stiffness (the stiffest: least sag toward the bump stop) is carried on.
    assert_eq!(j["stages"][0]["chosen_point"], 2);
}

/// A run that blows up is flagged with its parameters; the sweep goes on; the tables hold
/// nulls, not NaN; the report names the point.
#[test]
fn a_diverged_run_is_flagged_and_never_a_silent_number() {
    use suspviz::ParquetSink;
    use suspviz::{Options, Sink, TimeSeries};
    let tmp = tempfile::tempdir().unwrap();
    let text = SCENARIO.replace("duration_s = 2.0", "duration_s = 4.0");
    let mut sc = scenario::parse(Path::new("s.toml"), &text).unwrap();
    let opts = Options {
        timeseries: TimeSeries::None,
        decimate: 1,
        jobs: 1,
    };
    // Validation refuses such steps; force one here that takes the stiffest corner beyond
    // RK4's stability limit (|λ|·dt) while the softest stays stable.
    let dt = (30..120)
        .map(|i| i as f64 * 1e-3)
        .find(|&dt| {
            sc.sim.dt_s = dt;
            let o = matching::run(&sc, &opts, &mut [], &|_| {}).unwrap();
            let n = o.stages[0].diverged().count();
            n > 0 && n < o.stages[0].points.len() * 2
        })
        .expect("some step diverges at the stiff end only");
    sc.sim.dt_s = dt;
    let mut parquet = ParquetSink::create(tmp.path(), &sc, false).unwrap();
    let out = {
        let mut sinks: [&mut dyn Sink; 1] = [&mut parquet];
        matching::run(&sc, &opts, &mut sinks, &|_| {}).unwrap()
    };
    std::fs::write(tmp.path().join("scenario.toml"), &text).unwrap();
    let diverged: Vec<_> = out.stages[0].diverged().collect();
    assert!(!diverged.is_empty(), "the test needs a diverging point");
    assert!(
        diverged.len() < out.stages[0].points.len() * 2,
        "the test needs a stable point too"
    );
    for (p, _) in &diverged {
        assert!(!p.feasible);
    }
    let stored = suspviz::reports::load(tmp.path()).unwrap();
    let (p, c) = diverged[0];
    let row = stored.indexes_by_cell()[&(
        Stage::Stiffness,
        p.index as i32,
        c.speed_kmh.to_bits(),
        c.seed as i64,
    )];
    assert!(row.iter().all(|v| v.is_none()), "{row:?}");
    let json = suspviz::reports::report(tmp.path(), suspviz::reports::Format::Json).unwrap();
    let j: serde_json::Value = serde_json::from_str(&json).unwrap();
    let names = j["stages"][0]["diverged"].as_array().unwrap();
    assert_eq!(names.len(), diverged.len());
    assert!(
        names[0]
            .as_str()
            .unwrap()
            .contains(&format!("point {}", p.index))
    );
    assert!(!json.contains("NaN"));
}

/// The traced path (`--timeseries all`: every run simulated with its time series handed to
/// the sinks) gives the same statistics as the untraced sweep, bit for bit, so tracing never
/// changes a decision.
#[test]
fn traced_runs_give_the_same_statistics_bit_for_bit() {
    use suspviz::{Options, Sink, StageResult, TimeSeries, TraceGroup};
    struct Count(usize);
    impl Sink for Count {
        fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
            self.0 += g.runs.len() * g.block.t_s.len();
            Ok(())
        }
        fn stage(&mut self, _: &StageResult) -> anyhow::Result<()> {
            Ok(())
        }
        fn finish(&mut self, _: &suspviz::Outcome) -> anyhow::Result<()> {
            Ok(())
        }
    }
    // Two seeds, a pulse on a random road, an asymmetric ratio stage: every path of the kernel.
    let text = SCENARIO
        .replace("kind = \"random\"", "kind = \"random_pulse\"\nshape = \"cosine\"\nheight_mm = 40.0\nlength_m = 0.5\nstart_m = 5.0\nspacing_m = 8.0")
        .replace("[run]", "[run]\nseeds = [3, 8]")
        .replace("ratios = [1.0]", "ratios = [0.6, 1.0, 1.8]");
    let sc = scenario::parse(Path::new("s.toml"), &text).unwrap();
    let plain = matching::run(
        &sc,
        &Options {
            timeseries: TimeSeries::None,
            decimate: 1,
            jobs: 2,
        },
        &mut [],
        &|_| {},
    )
    .unwrap();
    let mut count = Count(0);
    let traced = matching::run(
        &sc,
        &Options {
            timeseries: TimeSeries::All,
            decimate: 7,
            jobs: 2,
        },
        &mut [&mut count],
        &|_| {},
    )
    .unwrap();
    assert!(count.0 > 0, "the traced path handed no samples to the sink");
    let mut cells = 0;
    for (a, b) in plain.stages.iter().zip(&traced.stages) {
        for (pa, pb) in a.points.iter().zip(&b.points) {
            for (ca, cb) in pa.cells.iter().zip(&pb.cells) {
                // Debug prints every f64 so that it reads back to the same bits.
                assert_eq!(
                    format!("{:?}", ca.empty),
                    format!("{:?}", cb.empty),
                    "{} point {} empty",
                    a.stage.as_str(),
                    pa.index
                );
                assert_eq!(
                    format!("{:?}", ca.full),
                    format!("{:?}", cb.full),
                    "{} point {} full",
                    a.stage.as_str(),
                    pa.index
                );
                cells += 1;
            }
        }
    }
    assert_eq!(cells, (3 + 1 + 3) * 2 * 2, "every cell compared");
    assert_eq!(
        format!("{plain:?}"),
        format!("{traced:?}"),
        "the whole outcome is the same"
    );
}

/// With selected time series the traces come from the sweeps (a stage's start is traced in
/// its own sweep, its chosen point as the next stage's start): every traced run must be
/// exactly the run of its design simulated on its own, and each stage must hand over its
/// start and its chosen point, in stage order.
#[test]
fn selected_traces_are_the_runs_of_their_designs() {
    use std::collections::BTreeMap;
    use suspviz::physics::{self as sim, RunSpec};
    use suspviz::{Options, Role, Sink, StageResult, TimeSeries, TraceGroup};
    /// (stage, point, load, speed bits, seed)
    type RunKey = (Stage, usize, suspviz::physics::Load, u64, u64);
    /// (suspension, role, samples of w and tire)
    type RunSamples = (suspviz::physics::Suspension, Role, Vec<f64>);
    #[derive(Default)]
    struct Collect {
        runs: BTreeMap<RunKey, RunSamples>,
        order: Vec<Stage>,
    }
    impl Sink for Collect {
        fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
            assert!(
                self.order.last() != Some(&g.runs[0].stage),
                "a stage's traces come before the stage"
            );
            for (r, t) in g.runs.iter().zip(&g.block.runs) {
                let e = self
                    .runs
                    .entry((r.stage, r.point, r.load, g.speed_kmh.to_bits(), g.seed))
                    .or_insert((r.suspension, r.role, vec![]));
                e.2.extend(t.deformation_m.iter().chain(&t.tire_load_coefficient));
            }
            Ok(())
        }
        fn stage(&mut self, st: &StageResult) -> anyhow::Result<()> {
            self.order.push(st.stage);
            Ok(())
        }
        fn finish(&mut self, _: &suspviz::Outcome) -> anyhow::Result<()> {
            Ok(())
        }
    }
    let text = SCENARIO
        .replace(
            "damping_coefficients = [1.0]",
            "damping_coefficients = [0.6, 1.0, 1.4]",
        )
        .replace("ratios = [1.0]", "ratios = [0.7, 1.0, 2.0]");
    let sc = scenario::parse(Path::new("s.toml"), &text).unwrap();
    let mut c = Collect::default();
    let out = matching::run(
        &sc,
        &Options {
            timeseries: TimeSeries::Selected,
            decimate: 3,
            jobs: 2,
        },
        &mut [&mut c],
        &|_| {},
    )
    .unwrap();
    assert_eq!(
        c.order,
        vec![Stage::Stiffness, Stage::Damping, Stage::Ratio]
    );
    for st in &out.stages {
        for p in [st.start, st.chosen] {
            for &v in &sc.speeds_kmh {
                for load in [suspviz::physics::Load::Empty, suspviz::physics::Load::Full] {
                    let (s, role, got) = &c.runs[&(st.stage, p, load, v.to_bits(), 1)];
                    assert_eq!(*role, st.role(p));
                    assert_eq!(*s, st.points[p].suspension);
                    let mut want: Vec<f64> = vec![];
                    let mut w: Vec<Vec<f64>> = vec![];
                    let mut t: Vec<Vec<f64>> = vec![];
                    sim::Sim::new(
                        &sc.vehicle,
                        &[RunSpec {
                            suspension: *s,
                            load,
                        }],
                        &sc.sim,
                    )
                    .road(&sc.road, v / 3.6, 1)
                    .trace(3, |b| {
                        w.push(b.runs[0].deformation_m.clone());
                        t.push(b.runs[0].tire_load_coefficient.clone());
                        Ok(())
                    })
                    .unwrap();
                    for (a, b) in w.iter().zip(&t) {
                        want.extend(a.iter().chain(b));
                    }
                    assert!(!want.is_empty());
                    assert!(
                        got.iter()
                            .zip(&want)
                            .all(|(a, b)| a.to_bits() == b.to_bits())
                            && got.len() == want.len(),
                        "{} point {p} {load:?} at {v} km/h",
                        st.stage.as_str()
                    );
                }
            }
        }
    }
}

/// Whatever the time series, each sink sees all traces of a stage, then the stage, stage
/// after stage.
#[test]
fn sinks_see_each_stage_after_its_traces_in_stage_order() {
    use suspviz::{Options, Sink, StageResult, TimeSeries, TraceGroup};
    struct Order {
        delivered: Vec<Stage>,
        traces: usize,
    }
    const ORDER: [Stage; 3] = [Stage::Stiffness, Stage::Damping, Stage::Ratio];
    impl Sink for Order {
        fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
            let at = ORDER.iter().position(|s| *s == g.runs[0].stage).unwrap();
            assert_eq!(
                self.delivered.len(),
                at,
                "a trace of {:?} after stages {:?}",
                g.runs[0].stage,
                self.delivered
            );
            self.traces += 1;
            Ok(())
        }
        fn stage(&mut self, st: &StageResult) -> anyhow::Result<()> {
            self.delivered.push(st.stage);
            Ok(())
        }
        fn finish(&mut self, _: &suspviz::Outcome) -> anyhow::Result<()> {
            assert_eq!(self.delivered, ORDER);
            Ok(())
        }
    }
    let text = SCENARIO
        .replace(
            "damping_coefficients = [1.0]",
            "damping_coefficients = [0.6, 1.0, 1.4]",
        )
        .replace("ratios = [1.0]", "ratios = [0.7, 1.0, 2.0]");
    let sc = scenario::parse(Path::new("s.toml"), &text).unwrap();
    for ts in [TimeSeries::Selected, TimeSeries::All, TimeSeries::None] {
        let mut o = Order {
            delivered: vec![],
            traces: 0,
        };
        matching::run(
            &sc,
            &Options {
                timeseries: ts,
                decimate: 5,
                jobs: 2,
            },
            &mut [&mut o],
            &|_| {},
        )
        .unwrap();
        assert_eq!(o.delivered, ORDER, "{ts:?}");
        assert_eq!(o.traces > 0, ts != TimeSeries::None, "{ts:?}");
    }
}
