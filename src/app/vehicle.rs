//! `run` and `check` of a two-axle scenario (docs/model.md §10): its design at every speed,
//! seed and load into one recording folder `OUT/NAME/` (the tables, the report as text,
//! Markdown, JSON and HTML, the scenario), and its frequency-domain picture; the same report
//! of a folder read back (`suspviz report`).

use std::path::Path;
use std::time::Instant;

use anyhow::Context;

use super::output_dir::Guard;
use super::run::{RunArgs, beside_whole_run, progress_bar, start_fresh};
use crate::error::UsageError;
use crate::method::plan::{Options, TimeSeries};
use crate::method::shard::{self, Shard};
use crate::method::vehicle::{self, TraceOptions, VehicleOutcome, VehicleStudy};
use crate::output::shard::vehicle::GatheredMap;
use crate::output::stored::vehicle::Rebuilt;
use crate::report::vehicle as report;
use crate::scenario::two_axle::{VehiclePlan, VehicleScenario};
use crate::vehicle::Load;
use crate::vehicle::two_axle::AxleDesigns;

/// `suspviz run` of a two-axle scenario (with a shard: its slice of a map alone).
pub(super) fn run(
    args: &RunArgs,
    scenario: &VehicleScenario,
    jobs: usize,
    guard: &Guard,
) -> anyhow::Result<()> {
    if let Some(sh) = shard::resolve_vehicle(args.shard, args.shard_count, scenario, &args.file)? {
        return run_shard(args, scenario, sh, jobs, guard);
    }
    let dest = args.out.join(&scenario.name);
    let staging = start_fresh(
        guard,
        &dest,
        args.force,
        ", or --out DIR to write elsewhere",
    )?;
    let tmp = staging.tmp.clone();
    let result = (|| -> anyhow::Result<(VehicleOutcome, f64, String)> {
        let bar = progress_bar(args.quiet, scenario.total_runs());
        let start = Instant::now();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
        let progress = |done: u64| {
            if let Some(b) = &bar {
                b.set_position(done);
            }
        };
        let done = std::sync::atomic::AtomicU64::new(0);
        // The stages first (with [matching]), then the map around their choice.
        let study = pool.install(|| VehicleStudy::run(scenario, &progress, &done));
        let opts = Options {
            timeseries: args.timeseries,
            decimate: args.decimate as usize,
            jobs,
        };
        let (outcome, report_txt) =
            write_study(&tmp, scenario, &study, &opts, &pool, &progress, &done)?;
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        Ok((outcome, start.elapsed().as_secs_f64(), report_txt))
    })();
    let (outcome, elapsed, report_txt) = guard.finish(&staging, result)?;
    if args.spawn {
        // The recordings are written whole, then opened: a two-axle run is short, and its
        // side view's layout needs every traced cell.
        if let Err(e) = super::viewer::open(&dest) {
            eprintln!("warning: --spawn: {e:#}; the files are written");
        }
    }
    if !args.quiet {
        println!(
            "{}: {} runs of a two-axle vehicle, {:.3e} vehicle-steps, simulated and written in {:.2} s",
            scenario.name,
            scenario.total_runs(),
            scenario.total_steps() as f64,
            elapsed
        );
    }
    finish_outcome(&outcome, &dest, &report_txt, args.quiet);
    Ok(())
}

/// The warnings of a diverged design and, unless `quiet`, where the outputs are and the
/// report.
pub(super) fn finish_outcome(outcome: &VehicleOutcome, dest: &Path, report_txt: &str, quiet: bool) {
    for c in outcome.cells.iter().filter(|c| c.diverged) {
        eprintln!(
            "warning: the design diverged at {} km/h, seed {}: its indexes are null",
            c.speed_kmh, c.seed
        );
    }
    if !quiet {
        println!("outputs in {}/", dest.display());
        print!("{report_txt}");
    }
}

/// What a study decided, written into `tmp`: the design it ends with evaluated whole (traced,
/// with its frequency domain), the tables, the reports and the recordings. Returns the
/// design's outcome and the text report.
fn write_study(
    tmp: &Path,
    scenario: &VehicleScenario,
    study: &VehicleStudy,
    opts: &Options,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn(u64) + Sync),
    done: &std::sync::atomic::AtomicU64,
) -> anyhow::Result<(VehicleOutcome, String)> {
    let in_tmp = || {
        format!(
            "cannot write the results into {} (nothing was kept)",
            tmp.display()
        )
    };
    // The road file as it was read, as the quarter car's recording keeps it.
    super::road_copy::keep(scenario.road_summary.as_ref(), tmp)?;
    let trace = (opts.timeseries != TimeSeries::None).then_some(TraceOptions {
        decimate: opts.decimate,
        all_seeds: opts.timeseries == TimeSeries::All,
    });
    // `sweeps.rrd`'s sweeps on a thread of their own (Rerun encodes them on its own too) while
    // the design is evaluated and the tables and reports are written: they wait for nothing of
    // it, and were most of the run's end on one thread.
    std::thread::scope(|threads| {
        // Its panic is caught and raised where it is joined: an error returned before then
        // must not meet a thread that panicked, which would lose the error.
        let sweeps = threads.spawn(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                crate::output::rerun::vehicle::begin_sweeps(tmp, scenario, study)
            }))
        });
        let (evaluated, outcome, traces) =
            pool.install(|| evaluate_design(scenario, study, trace, progress, done))?;
        let original = scenario;
        let scenario = &evaluated;
        // The design's transmissibility, for its table and the page's figure.
        let transmissibility = transmissibility_of(scenario);
        let rows = crate::output::vehicle::index_rows(scenario, &outcome, study);
        crate::output::vehicle::write(tmp, scenario, &rows, &outcome, &transmissibility)
            .with_context(in_tmp)?;
        let mut spectra = Vec::new();
        if let Some(o) = trace {
            // With `all`, each sweep's start and chosen point too (every speed and seed): the
            // shipped truck's would make `selected` write some 650 MB.
            let traced = study.matched.as_ref().filter(|_| o.all_seeds).map(|m| {
                (
                    m,
                    pool.install(|| vehicle::matching::trace_sweeps(scenario, m, o)),
                )
            });
            crate::output::vehicle::write_timeseries(
                tmp,
                scenario,
                &traces,
                traced.as_ref().map(|(m, t)| (*m, t)),
            )
            .with_context(in_tmp)?;
            if scenario.damage.is_some() {
                // The initial selection's spectra beside the design's, for the exceedance
                // diagram (the design's own come with its traces).
                let initial = initial_apart(study, scenario).map(|(stage, point, designs)| {
                    let roads = pool.install(|| vehicle::spectra_of(scenario, &designs, &o));
                    (stage, point, roads)
                });
                let rows = crate::output::vehicle::spectrum_rows(
                    &traces,
                    initial.as_ref().map(|(st, p, r)| (*st, *p, r.as_slice())),
                );
                spectra = crate::report::view::spectra::per_axle(
                    &rows,
                    initial.as_ref().map(|(st, p, _)| (*st, *p)),
                );
                crate::output::vehicle::write_spectra(tmp, scenario, rows).with_context(in_tmp)?;
            }
        }
        // The report is the one `suspviz report` rebuilds from the table just written: each cell
        // from its rows (its indexes in the table's units), each sweep decided again, which must
        // decide as the run did.
        let rebuilt = pool
            .install(|| crate::output::stored::vehicle::rebuild(&rows, original))
            .map_err(|e| {
                anyhow::anyhow!(
                    "{}: internal error, please report it: the rows this run wrote do not read back ({e})",
                    original.name
                )
            })?;
        if let Some(stage) = first_decided_otherwise(study, &rebuilt.study) {
            anyhow::bail!(
                "{}: internal error, please report it: the rows this run wrote decide {stage} otherwise when read back",
                original.name
            );
        }
        let view = rebuilt_view(
            scenario,
            &rebuilt,
            outcome.loads.clone(),
            transmissibility,
            spectra,
        );
        use crate::report::Format;
        let report_txt = render(&view, scenario, Format::Table)?;
        std::fs::write(tmp.join("report.txt"), &report_txt).with_context(in_tmp)?;
        let report_md = render(&view, scenario, Format::Markdown)?;
        std::fs::write(tmp.join("report.md"), &report_md).with_context(in_tmp)?;
        let json = render(&view, scenario, Format::Json)?;
        std::fs::write(tmp.join("report.json"), json).with_context(in_tmp)?;
        let html = render(&view, scenario, Format::Html)?;
        std::fs::write(tmp.join("report.html"), html).with_context(in_tmp)?;
        std::fs::write(tmp.join("scenario.toml"), &scenario.source_text).with_context(in_tmp)?;
        crate::output::rerun::vehicle::write(
            tmp,
            scenario,
            &outcome,
            sweeps
                .join()
                .expect("its panic is caught")
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
                .with_context(in_tmp)?,
            &traces,
            &view.spectra,
            &report_md,
        )
        .with_context(in_tmp)?;
        Ok((outcome, report_txt))
    })
}

/// A two-axle report in `format`, of the design `scenario` ends with.
fn render(
    view: &report::VehicleReport,
    scenario: &VehicleScenario,
    format: crate::report::Format,
) -> anyhow::Result<String> {
    use crate::report::Format;
    Ok(match format {
        Format::Table => report::render_text(view, false),
        Format::Markdown => report::render_text(view, true),
        Format::Json => report::render_json(view)?,
        Format::Html => {
            let travel_mm =
                crate::vehicle::Axle::ALL.map(|a| scenario.vehicle.axle(a).travel_m * 1e3);
            report::render_html(view, travel_mm, scenario.limits.seat_weighted_rms_m_s2)?
        }
    })
}

/// The first sweep (or the map) whose start or choice `b` decides otherwise than `a`, named.
fn first_decided_otherwise(a: &VehicleStudy, b: &VehicleStudy) -> Option<String> {
    let decided = |s: &VehicleStudy| -> Vec<(String, usize, usize)> {
        let stages = s.matched.iter().flat_map(|m| &m.stages);
        stages
            .chain(s.map.as_ref().map(|(st, _)| st))
            .map(|st| (st.title(), st.start, st.chosen))
            .collect()
    };
    let (a, b) = (decided(a), decided(b));
    if a.len() != b.len() {
        return Some("the number of sweeps".to_owned());
    }
    a.into_iter().zip(b).find(|(x, y)| x != y).map(|(x, _)| x.0)
}

/// The design's transmissibility at every load and speed, on the report's frequencies.
fn transmissibility_of(s: &VehicleScenario) -> Vec<crate::vehicle::two_axle::SpeedResponse> {
    crate::vehicle::two_axle::transmissibility(
        &s.vehicle,
        &s.designs,
        &s.speeds_kmh,
        &crate::look::transmissibility_frequencies_hz(),
    )
}

/// The initial selection's point where it is not the design `s` ends with: its load spectra
/// go beside the design's.
fn initial_apart(
    study: &VehicleStudy,
    s: &VehicleScenario,
) -> Option<(crate::method::plan::Stage, usize, AxleDesigns)> {
    study.initial_point().filter(|p| p.2 != s.designs)
}

/// The report's view of a study rebuilt from its table's rows: the design it ends with
/// (`evaluated`'s) judged from its cells, nothing simulated, with its linear figures `loads`,
/// its transmissibility and its load spectra.
fn rebuilt_view(
    evaluated: &VehicleScenario,
    rebuilt: &Rebuilt,
    loads: [vehicle::LoadFigures; 2],
    transmissibility: Vec<crate::vehicle::two_axle::SpeedResponse>,
    spectra: Vec<(
        crate::vehicle::Axle,
        crate::report::view::spectra::SpectraReport,
    )>,
) -> report::VehicleReport {
    let outcome = vehicle::outcome_of(
        evaluated,
        rebuilt.design_cells.clone(),
        rebuilt.study.damage_reference(),
        loads,
    );
    report::VehicleReport {
        spectra,
        transmissibility,
        ..report::build(evaluated, &outcome, &rebuilt.study)
    }
}

/// `suspviz report` of a two-axle folder: the study rebuilt from its table (`rebuilt`), with
/// the design's figures and transmissibility from the stored `scenario` and the load spectra
/// the folder keeps (`spectra.parquet`), rendered as `run` renders it.
pub(super) fn report_of(
    scenario: &VehicleScenario,
    rebuilt: &Rebuilt,
    spectra: &[crate::output::table::SpectrumRow],
    format: crate::report::Format,
) -> anyhow::Result<String> {
    let study = &rebuilt.study;
    let evaluated = study.evaluated(scenario);
    let transmissibility = transmissibility_of(&evaluated);
    // As the run draws them: the initial selection's spectra where it is not the design.
    let spectra = if evaluated.damage.is_some() && !spectra.is_empty() {
        let initial = initial_apart(study, &evaluated).map(|(stage, point, _)| (stage, point));
        crate::report::view::spectra::per_axle(spectra, initial)
    } else {
        Vec::new()
    };
    let loads = vehicle::figures_both(&evaluated);
    let view = rebuilt_view(&evaluated, rebuilt, loads, transmissibility, spectra);
    render(&view, &evaluated, format)
}

/// The design a study ends with, evaluated whole at every speed, seed and load (traced as
/// `trace` says, the cells the study simulated reused): the scenario with that design, its
/// outcome and its traces.
fn evaluate_design(
    scenario: &VehicleScenario,
    study: &VehicleStudy,
    trace: Option<TraceOptions>,
    progress: &(dyn Fn(u64) + Sync),
    done: &std::sync::atomic::AtomicU64,
) -> anyhow::Result<(VehicleScenario, VehicleOutcome, Vec<vehicle::CellTraces>)> {
    let evaluated = study.evaluated(scenario);
    let (outcome, traces) = vehicle::evaluate_known(
        &evaluated,
        progress,
        trace,
        done,
        study.design_cells(),
        study.damage_reference(),
    )
    .map_err(|e| UsageError(format!("{}: {e}", scenario.name)))?;
    Ok((evaluated, outcome, traces))
}

/// The rows of `indexes.parquet` a run of `scenario` writes, simulated again on one thread
/// without time series (`replay --verify`).
pub(super) fn fresh_index_rows(
    scenario: &VehicleScenario,
) -> anyhow::Result<Vec<crate::output::table::IndexRow>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let done = std::sync::atomic::AtomicU64::new(0);
    let none = |_: u64| {};
    pool.install(|| {
        let study = VehicleStudy::run(scenario, &none, &done);
        let (evaluated, outcome, _) = evaluate_design(scenario, &study, None, &none, &done)?;
        Ok(crate::output::vehicle::index_rows(
            &evaluated, &outcome, &study,
        ))
    })
}

/// `run --shard` of a two-axle map alone: simulates the shard's slice of the map's points at
/// every speed, seed and load and writes `OUT/NAME/shards/I-of-N/` (through a temporary
/// folder beside it).
fn run_shard(
    args: &RunArgs,
    s: &VehicleScenario,
    sh: Shard,
    jobs: usize,
    guard: &Guard,
) -> anyhow::Result<()> {
    let (designs, start) = vehicle::map::designs_of(s, None).expect("resolve admits a map alone");
    if args.spawn {
        eprintln!(
            "warning: --spawn: a shard records no time series and no sweeps (the merge does); open the merged folder with `suspviz replay`"
        );
    }
    let range = shard::slice_of(designs.len(), "points", sh, &args.file)?;
    let recording = args.out.join(&s.name);
    beside_whole_run(&recording, &s.source_text, &args.file, args.force)?;
    let dest = shard::dir_of(&recording, sh);
    let staging = start_fresh(guard, &dest, args.force, "")?;
    let begin = Instant::now();
    let only: Vec<AxleDesigns> = designs[range.clone()].iter().map(|d| d.2).collect();
    let n_runs = (only.len() * s.speeds_kmh.len() * s.seeds.len() * 2) as u64;
    let result = (|| -> anyhow::Result<()> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
        let bar = progress_bar(args.quiet, n_runs);
        let progress = |done: u64| {
            if let Some(b) = &bar {
                b.set_position(done);
            }
        };
        let done = std::sync::atomic::AtomicU64::new(0);
        let cells = pool.install(|| vehicle::simulate(s, &only, &progress, &done));
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        let opts = Options {
            timeseries: args.timeseries,
            decimate: args.decimate as usize,
            jobs,
        };
        crate::output::shard::vehicle::write(
            &staging.tmp,
            s,
            sh,
            range.clone(),
            &designs,
            start,
            &cells,
            &opts,
        )
        .with_context(|| {
            format!(
                "cannot write the shard into {} (nothing was kept)",
                staging.tmp.display()
            )
        })
    })();
    guard.finish(&staging, result)?;
    if !args.quiet {
        println!(
            "{}: shard {}/{}: {n_runs} of {} runs (map points {}..{}) simulated and written in {:.2} s",
            s.name,
            sh.index,
            sh.count,
            s.total_runs(),
            range.start,
            range.end,
            begin.elapsed().as_secs_f64()
        );
        println!(
            "outputs in {}/; once every shard is done: suspviz merge {}",
            dest.display(),
            recording.display()
        );
    }
    Ok(())
}

/// `suspviz merge` of a two-axle map's shards into `dir` (the staging folder `tmp`): the map
/// analysed from the gathered cells as `run` analyses its own, its best point evaluated and
/// everything written as `run` writes it. Returns the outcome and the text report.
pub(super) fn merge_into(
    g: GatheredMap,
    opts: &Options,
    tmp: &Path,
) -> anyhow::Result<(VehicleOutcome, String)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs)
        .build()?;
    let GatheredMap {
        scenario,
        designs,
        start,
        cells,
    } = g;
    let map = pool.install(|| vehicle::map::analysed(&scenario, None, &designs, start, cells));
    let study = VehicleStudy {
        matched: None,
        map: Some(map),
    };
    let done = std::sync::atomic::AtomicU64::new(0);
    write_study(tmp, &scenario, &study, opts, &pool, &|_| {}, &done)
}

/// `suspviz check` of a two-axle scenario: its size, the vehicle at each load, its modes and
/// the frequency domain's quick estimate at each speed, and the time it takes on `cores`.
pub(super) fn check(file: &Path, s: &VehicleScenario, cores: f64) {
    println!(
        "{}: ok — two-axle scenario {:?}, road {}, {} s at dt {} s",
        file.display(),
        s.name,
        s.road.name(),
        s.sim.duration_s,
        s.sim.dt_s
    );
    println!(
        "  plan: {} designs ({}) × {} speeds × {} seeds × 2 loads = {} runs, {:.3e} vehicle-steps",
        s.total_points(),
        match (&s.plan, &s.map) {
            (VehiclePlan::Design, _) => "the design given",
            (VehiclePlan::Matching(_), None) => "six sweeps and the design they end with",
            (VehiclePlan::Matching(_), Some(_)) => "six sweeps, the map and the design",
            (VehiclePlan::MapOnly, _) => "the map and its best point",
        },
        s.speeds_kmh.len(),
        s.seeds.len(),
        s.total_runs(),
        s.total_steps() as f64
    );
    if let Some(i) = &s.initial {
        println!(
            "  initial selection per corner: front k0 {:.1} N/mm, c0 {:.2} N·s/mm; rear k0 {:.1} N/mm, c0 {:.2} N·s/mm",
            i.front.stiffness_n_per_m / 1e3,
            i.front.damping_ns_per_m / 1e3,
            i.rear.stiffness_n_per_m / 1e3,
            i.rear.damping_ns_per_m / 1e3
        );
    }
    for load in Load::BOTH {
        let f = vehicle::figures(s, load);
        println!(
            "  {}: sprung {:.0} kg, CG {:.3} m behind the front axle, I {:.0} kg·m², DI {:.3}; partial {:.2} Hz front, {:.2} Hz rear (ratio {:.3})",
            load.as_str(),
            f.body.sprung_mass_kg,
            f.body.cg_from_front_axle_m,
            f.body.pitch_inertia_kg_m2,
            f.dynamic_index,
            f.partial_frequency_hz[0],
            f.partial_frequency_hz[1],
            f.frequency_ratio
        );
        let modes: Vec<String> = f
            .modes
            .iter()
            .map(|m| {
                format!(
                    "{} {:.2} Hz ζ {:.2}{}",
                    m.label.as_str(),
                    m.frequency_hz,
                    m.damping_ratio,
                    m.node_from_front_axle_m
                        .map_or(String::new(), |x| format!(" (node {x:.2} m)"))
                )
            })
            .collect();
        println!("    modes: {}", modes.join(", "));
        for (&v, st) in s.speeds_kmh.iter().zip(&f.stationary) {
            if let Some(st) = st {
                println!(
                    "    {v} km/h, stationary estimate (quadrature, error {:.1e}): seat a_w {:.3} m/s², body above front {:.3}, above rear {:.3} m/s², pitch {:.3} rad/s², tire load front {:.3}, rear {:.3}",
                    st.quadrature_relative_error,
                    st.seat_weighted_m_s2,
                    st.front_body_acceleration_m_s2,
                    st.rear_body_acceleration_m_s2,
                    st.pitch_acceleration_rad_s2,
                    st.front_tire_load_coefficient,
                    st.rear_tire_load_coefficient
                );
            }
        }
    }
    let steps = s.total_steps() as f64;
    println!(
        "  total {} runs, {steps:.3e} vehicle-steps, about {:.1} s on {cores} cores",
        s.total_runs(),
        steps / (super::check::ESTIMATED_VEHICLE_STEPS_PER_S_PER_CORE * cores)
    );
}
