//! Time-loop throughput, per instruction-set path side by side in one run: nanoseconds per
//! run-step of the batched kernel (16 runs in lockstep) on a recorded road (the kernel alone)
//! and on the generated road, the paper's model and the corner with every element on, the
//! paper's model counting both forces' rainflow cycles ([damage]); the paper's corner with the
//! measured damper and spring of scenarios/parts in place of its coefficients; the two-axle
//! vehicle with its seat (ns per vehicle-step); the road alone; the whole method of the
//! paper's case on one and on two threads; and the shipped truck's two-axle sweeps and its
//! whole `suspviz run` against its kernel on its own roads ([`truck_matching`]).
//! Run: `cargo bench --bench step` (add `-- --quick` for fewer repetitions, `-- --truck` for
//! the truck's rows alone).
//!
//! Each figure is the median over rounds that visit every path in turn, so a change in the
//! machine's speed falls on all of them alike; the best is printed beside it. A path is
//! chosen with `suspviz::physics::isa::select`, as `SUSPVIZ_ISA` does for the command.

use std::sync::Arc;
use std::time::Instant;

use suspviz::physics::{self as sim, Isa, LANES, RoadTape, RunSpec, SimConfig};
use suspviz::physics::{Grade, RoadKind};
use suspviz::physics::{Load, Suspension, Vehicle};

/// Nanoseconds per run-step of each repetition of `f`.
fn time(f: &dyn Fn() -> f64, run_steps: f64, reps: usize) -> Vec<f64> {
    (0..reps)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(f());
            start.elapsed().as_secs_f64() / run_steps * 1e9
        })
        .collect()
}

/// (best, median).
fn summary(mut t: Vec<f64>) -> (f64, f64) {
    t.sort_by(f64::total_cmp);
    (t[0], t[t.len() / 2])
}

/// The two-axle truck of scenarios/truck_two_axle.toml with its seat, and 16 of its vehicles
/// (its design, empty and full in turn) for a batch in lockstep.
fn shipped_truck() -> (suspviz::VehicleScenario, Vec<suspviz::two_axle::VehicleRun>) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/truck_two_axle.toml");
    let truck = match suspviz::load_any(&path).expect("truck_two_axle.toml validates") {
        suspviz::AnyScenario::TwoAxle(s) => s,
        suspviz::AnyScenario::Quarter(_) => panic!("truck_two_axle.toml is a two-axle vehicle"),
    };
    let runs = (0..LANES)
        .map(|i| suspviz::two_axle::VehicleRun {
            designs: truck.designs,
            load: if i % 2 == 0 { Load::Empty } else { Load::Full },
        })
        .collect();
    (*truck, runs)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let paths = Isa::available();
    if std::env::args().any(|a| a == "--truck") {
        truck_matching(&paths, quick);
        return;
    }
    let (rounds, reps) = if quick { (3, 5) } else { (7, 9) };
    let v = Vehicle {
        sprung_mass_empty_kg: 1500.0,
        sprung_mass_full_kg: 4200.0,
        unsprung_mass_kg: 450.0,
        tire_stiffness_n_per_m: 1.8e6,
        tire_damping_ns_per_m: 2.0e3,
        corner: Default::default(),
    };
    let road = RoadKind::Random { grade: Grade::C };
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 30.0,
        warmup_s: 0.0,
    };
    let runs: Vec<RunSpec> = (0..LANES)
        .map(|i| RunSpec {
            suspension: Suspension::with_ratio(300e3 + 20e3 * i as f64, 30e3, 1.5),
            load: if i % 2 == 0 { Load::Empty } else { Load::Full },
        })
        .collect();
    // Every element of docs/model.md §8 on: both stops, lift-off, blow-off damper, levelled
    // spring, on a D road at 40 km/h where they act.
    let corner = suspviz::physics::Corner {
        lift_off: true,
        bump_stop: Some(suspviz::physics::Stop::new(
            0.12,
            &[[0.0, 0.0], [0.01, 4000.0], [0.02, 15000.0], [0.03, 45000.0]],
        )),
        rebound_stop: Some(suspviz::physics::Stop::new(
            0.01,
            &[[0.0, 0.0], [0.005, 5000.0], [0.01, 30000.0]],
        )),
        damper: Some(suspviz::physics::BlowOff {
            tension_knee_m_s: 0.15,
            compression_knee_m_s: 0.15,
            slope_after_knee: 0.35,
        }),
        spring: suspviz::physics::SpringKind::Levelled,
        damper_table: None,
        spring_table: None,
    };
    let vc = Vehicle { corner, ..v };
    let road_d = RoadKind::Random { grade: Grade::D };
    let stiff: Vec<RunSpec> = runs
        .iter()
        .map(|r| RunSpec {
            suspension: Suspension {
                stiffness_n_per_m: r.suspension.stiffness_n_per_m + 100e3,
                ..r.suspension
            },
            ..*r
        })
        .collect();
    let run_steps = cfg.steps() as f64 * LANES as f64;
    let tape_c = Arc::new(RoadTape::record(&road, 30.0 / 3.6, 1, &cfg));
    let tape_d = Arc::new(RoadTape::record(&road_d, 40.0 / 3.6, 1, &cfg));

    let names = [
        "paper, recorded road",
        "corner, recorded road",
        "paper, generated road",
        "two-axle+seat, gen. road",
        "paper + [damage], rec.",
        "measured parts, rec.",
        "two-axle + [damage]",
    ];
    // The paper's corner with the measured damper and spring of scenarios/parts in place of
    // its coefficients (docs/model.md §8.7), the same designs on the same road.
    let parts = |name: &str, x_scale: f64| -> Vec<[f64; 2]> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios/parts")
            .join(name);
        std::fs::read_to_string(&p)
            .expect("the shipped parts")
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| {
                let mut f = l
                    .split(',')
                    .map(|x| x.trim().parse::<f64>().expect("a number"));
                [f.next().unwrap() * x_scale, f.next().unwrap()]
            })
            .collect()
    };
    let vm = Vehicle {
        corner: suspviz::physics::Corner {
            damper_table: Some(suspviz::physics::DamperTable {
                curve: suspviz::physics::Curve::new(&parts("truck_damper.csv", 1.0)),
                rating_velocity_m_s: 0.52,
            }),
            spring_table: Some(suspviz::physics::SpringTable::new(
                suspviz::physics::Curve::new(&parts("truck_spring.csv", 1e-3)),
                v.sprung_mass_full_kg,
            )),
            ..Default::default()
        },
        ..v
    };
    // The two-axle truck of scenarios/truck_two_axle.toml with its seat, 16 vehicles in
    // lockstep (empty and full), on the same generated road: ns per vehicle-step.
    let (truck, truck_runs) = shipped_truck();
    // [path][figure] -> every repetition of every round.
    let mut t = vec![vec![Vec::new(); names.len()]; paths.len()];
    for _ in 0..rounds {
        for (pi, &isa) in paths.iter().enumerate() {
            suspviz::physics::isa::select(isa).expect("an available path");
            let paper = || {
                sim::Sim::new(&v, &runs, &cfg).tape(&tape_c).stats()[0].rms_sprung_acceleration_m_s2
            };
            let corner = || {
                sim::Sim::new(&vc, &stiff, &cfg).tape(&tape_d).stats()[0]
                    .rms_sprung_acceleration_m_s2
            };
            let generated = || {
                sim::Sim::new(&v, &runs, &cfg)
                    .road(&road, 30.0 / 3.6, 1)
                    .stats()[0]
                    .rms_sprung_acceleration_m_s2
            };
            let two_axle = || {
                suspviz::two_axle::VehicleSim::new(&truck.vehicle, &truck_runs, &cfg)
                    .road(&road, 30.0 / 3.6, 1)
                    .stats()[0]
                    .rms_pitch_acceleration_rad_s2
            };
            // Both forces' rainflow cycles counted on every step (docs/model.md §11).
            let damaged = || {
                sim::Sim::new(&v, &runs, &cfg)
                    .count_damage(Some(sim::DamageCount {
                        exponent: 5.0,
                        suspension_force: true,
                        tire_force: true,
                        speed_m_s: 30.0 / 3.6,
                    }))
                    .tape(&tape_c)
                    .stats()[0]
                    .rms_sprung_acceleration_m_s2
            };
            let measured = || {
                sim::Sim::new(&vm, &runs, &cfg).tape(&tape_c).stats()[0]
                    .rms_sprung_acceleration_m_s2
            };
            // Each axle's corner counting both forces (docs/model.md §11.5).
            let two_axle_damaged = || {
                suspviz::two_axle::VehicleSim::new(&truck.vehicle, &truck_runs, &cfg)
                    .road(&road, 30.0 / 3.6, 1)
                    .count_damage(Some(sim::DamageCount {
                        exponent: 5.0,
                        suspension_force: true,
                        tire_force: true,
                        speed_m_s: 30.0 / 3.6,
                    }))
                    .stats()[0]
                    .rms_pitch_acceleration_rad_s2
            };
            let figures: [&dyn Fn() -> f64; 7] = [
                &paper,
                &corner,
                &generated,
                &two_axle,
                &damaged,
                &measured,
                &two_axle_damaged,
            ];
            for (fi, f) in figures.iter().enumerate() {
                t[pi][fi].extend(time(f, run_steps, reps));
            }
        }
    }
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    println!("{cpu}; paths: {paths:?}; {rounds} rounds of {reps} repetitions each");
    println!("ns per run-step, one core, {LANES} runs in lockstep: median (best)");
    print!("{:<24}", "");
    for p in &paths {
        print!(
            "{:>22}",
            format!("{p} ({}/{} lanes)", p.lanes(), p.corner_lanes())
        );
    }
    println!();
    // [path][figure] -> (best, median).
    let summaries: Vec<Vec<(f64, f64)>> = t
        .into_iter()
        .map(|per| per.into_iter().map(summary).collect())
        .collect();
    for (fi, name) in names.iter().enumerate() {
        print!("{name:<24}");
        for per in &summaries {
            let (best, median) = per[fi];
            print!("{:>22}", format!("{median:.2} ({best:.2})"));
        }
        println!();
    }
    print!("{:<24}", "corner / paper");
    for m in &summaries {
        print!("{:>22}", format!("{:.2}", m[1].1 / m[0].1));
    }
    println!();
    print!("{:<24}", "[damage] / paper");
    for m in &summaries {
        print!("{:>22}", format!("{:.2}", m[4].1 / m[0].1));
    }
    println!();
    print!("{:<24}", "measured / paper");
    for m in &summaries {
        print!("{:>22}", format!("{:.2}", m[5].1 / m[0].1));
    }
    println!();
    print!("{:<24}", "two-axle [damage] / w/o");
    for m in &summaries {
        print!("{:>22}", format!("{:.2}", m[6].1 / m[3].1));
    }
    println!();
    print!("{:<24}", "two-axle / paper (gen.)");
    for m in &summaries {
        print!("{:>22}", format!("{:.2}", m[3].1 / m[2].1));
    }
    println!();
    if paths.len() > 1 {
        println!(
            "{} / {} (paper, recorded road): {:.2}",
            paths[1],
            paths[0],
            summaries[1][0].1 / summaries[0][0].1
        );
    }

    let road_only = summary(time(
        &|| {
            let mut g = suspviz::physics::RoadGen::new(road.clone(), 30.0 / 3.6, cfg.dt_s, 1);
            let mut buf = vec![suspviz::physics::RoadStep::default(); 256];
            let mut acc = 0.0;
            for _ in 0..(cfg.steps() / 256) {
                g.fill(&mut buf);
                acc += buf[0].z_end;
            }
            acc
        },
        cfg.steps() as f64,
        reps * rounds,
    ));
    println!(
        "road alone: {:.2} ns per step, shared by a batch (median; best {:.2})",
        road_only.1, road_only.0
    );

    // The whole method on the paper's case (three stages, 47 M run-steps), no outputs: the
    // simulation's share of `suspviz run scenarios/hybrid_ad.toml`, on one and two threads.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/hybrid_ad.toml");
    let sc = suspviz::load(&path).expect("hybrid_ad.toml validates");
    let whole = |jobs: usize| {
        let opts = suspviz::Options {
            timeseries: suspviz::TimeSeries::None,
            decimate: 1,
            jobs,
        };
        // A pool of `jobs` threads, as `suspviz run --jobs` makes.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .expect("a thread pool");
        let t = Instant::now();
        std::hint::black_box(
            pool.install(|| suspviz::run(&sc, &opts, &mut [], &|_| {}))
                .expect("runs"),
        );
        t.elapsed().as_secs_f64()
    };
    let n = if quick { 3 } else { 7 };
    // The scalar path (software FMA) is a fallback, not a speed: its whole method takes 10 s.
    for &isa in paths.iter().filter(|&&i| i != Isa::Scalar) {
        suspviz::physics::isa::select(isa).expect("an available path");
        let (mut one, mut two) = (Vec::new(), Vec::new());
        for _ in 0..n {
            one.push(whole(1));
            two.push(whole(2));
        }
        let (one, two) = (summary(one).1, summary(two).1);
        println!(
            "hybrid_ad, whole method, no outputs, {isa}: {one:.3} s on 1 thread, {two:.3} s on 2 ({:.0} M run-steps/s); 2 threads / 1: {:.2} (medians of {n})",
            sc.total_run_steps() as f64 / two / 1e6,
            two / one
        );
    }

    truck_matching(&paths, quick);
}

/// The shipped truck's two-axle matching (issue 20): its six sweeps, and the whole command,
/// on one thread and on two, against its kernel on as many threads, each thread stepping 16
/// of its first sweep's vehicles over the same roads (every speed of
/// scenarios/truck_two_axle.toml, its step and its hybrid road), each timed for seconds as
/// the command runs. What the stages cost beyond their vehicle-steps (lanes left empty, the
/// roads, the analysis, threads waiting) is the gap between the two rates. The kernel is
/// timed just before and just after each run of the sweeps, and each run's ratio is against
/// the mean of the two, so that a change of the machine's speed over the minutes falls on
/// both. Alone with `-- --truck`.
fn truck_matching(paths: &[Isa], quick: bool) {
    let (truck, nominal) = shipped_truck();
    // The lanes of a sweep hold different designs, and each lane's bump stop and blow-off are
    // evaluated where any lane of the slice needs them, so the kernel runs the first sweep's
    // spread of designs: eight of its stiffness coefficients on its first axle, empty and
    // full.
    let truck_runs: Vec<suspviz::two_axle::VehicleRun> = match &truck.plan {
        suspviz::two_axle::VehiclePlan::Matching(m) => {
            let c = &m.stiffness_coefficients;
            (0..LANES)
                .map(|i| {
                    let mut designs = truck.designs;
                    let k = c[(i / 2) * (c.len() - 1) / (LANES / 2 - 1)];
                    match m.axles[0] {
                        suspviz::two_axle::Axle::Front => designs.front.stiffness_n_per_m *= k,
                        suspviz::two_axle::Axle::Rear => designs.rear.stiffness_n_per_m *= k,
                    }
                    suspviz::two_axle::VehicleRun {
                        designs,
                        ..nominal[i]
                    }
                })
                .collect()
        }
        _ => panic!("truck_two_axle.toml runs the matching"),
    };
    let per_speed: Vec<u64> = (0..truck.speeds_kmh.len())
        .map(|i| truck.sim_at(i).steps())
        .collect();
    let kernel_on_roads = || {
        let mut acc = 0.0;
        for (i, &v) in truck.speeds_kmh.iter().enumerate() {
            acc +=
                suspviz::two_axle::VehicleSim::new(&truck.vehicle, &truck_runs, &truck.sim_at(i))
                    .road(&truck.road, v / 3.6, truck.seeds[0])
                    .stats()[0]
                    .rms_pitch_acceleration_rad_s2;
        }
        acc
    };
    let kernel_steps = per_speed.iter().sum::<u64>() as f64 * LANES as f64;
    let n = if quick { 1 } else { 5 };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for (isa, threads) in paths
        .iter()
        .filter(|&&i| i != Isa::Scalar)
        .flat_map(|&isa| [1, 2].map(|t| (isa, t)))
        .filter(|&(_, t)| t <= cores)
    {
        suspviz::physics::isa::select(isa).expect("an available path");
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        // Four passes of the 16 vehicles on each thread, timed as one: before and after,
        // about a fifth of the stages' vehicle-steps. ns per vehicle-step of wall time.
        let kernel = || {
            use rayon::prelude::*;
            time(
                &|| {
                    pool.install(|| {
                        (0..4 * threads)
                            .into_par_iter()
                            .map(|_| kernel_on_roads())
                            .sum::<f64>()
                    })
                },
                (4 * threads) as f64 * kernel_steps,
                1,
            )[0]
        };
        // Per run: (the kernel's ns per vehicle-step around it, the sweeps').
        let mut timed = Vec::new();
        let mut runs = 0;
        for _ in 0..n {
            let before = kernel();
            let done = std::sync::atomic::AtomicU64::new(0);
            let t = Instant::now();
            std::hint::black_box(
                pool.install(|| suspviz::two_axle::VehicleStudy::run(&truck, &|_| {}, &done)),
            );
            let s = t.elapsed().as_secs_f64();
            let after = kernel();
            // Every road carries the same runs: the runs per road times the road's steps.
            runs = done.load(std::sync::atomic::Ordering::Relaxed);
            let per_road = runs / (truck.speeds_kmh.len() * truck.seeds.len()) as u64;
            let steps = per_road * truck.seeds.len() as u64 * per_speed.iter().sum::<u64>();
            timed.push((0.5 * (before + after), s / steps as f64 * 1e9));
        }
        let ratio = summary(timed.iter().map(|(k, m)| k / m).collect()).1;
        let (k, m) = (
            summary(timed.iter().map(|t| t.0).collect()).1,
            summary(timed.iter().map(|t| t.1).collect()).1,
        );
        println!(
            "truck_two_axle, {isa}, {threads} thread(s): its six sweeps {m:.2} ns per vehicle-step ({runs} runs), its kernel on the same roads {k:.2}: the sweeps run at {ratio:.2} of the kernel's rate (median of {n} runs, each against the kernel timed around it)"
        );
        // The whole command as issue 20 times it, between two timings of the kernel: the
        // sweeps' runs, process start, analysis and outputs included. Its vehicle-steps are
        // the sweeps': without time series the chosen design's cells are the last sweep's,
        // not simulated again.
        let roads = (truck.speeds_kmh.len() * truck.seeds.len()) as u64;
        let steps = runs / roads * truck.seeds.len() as u64 * per_speed.iter().sum::<u64>();
        let out = std::env::temp_dir().join(format!("suspviz-bench-{}", std::process::id()));
        let mut command = Vec::new();
        for _ in 0..n {
            let before = kernel();
            let t = Instant::now();
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_suspviz"))
                .args([
                    "run",
                    "scenarios/truck_two_axle.toml",
                    "--timeseries",
                    "none",
                ])
                .args([
                    "--jobs",
                    &threads.to_string(),
                    "--quiet",
                    "--force",
                    "--out",
                ])
                .arg(&out)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .env("SUSPVIZ_ISA", isa.to_string())
                .status()
                .expect("suspviz runs");
            let s = t.elapsed().as_secs_f64();
            let after = kernel();
            assert!(status.success(), "suspviz run truck_two_axle.toml failed");
            command.push((0.5 * (before + after), s / steps as f64 * 1e9));
        }
        let _ = std::fs::remove_dir_all(&out);
        let ratio = summary(command.iter().map(|(k, m)| k / m).collect()).1;
        let m = summary(command.iter().map(|t| t.1).collect()).1;
        println!(
            "truck_two_axle, {isa}, `suspviz run --timeseries none --jobs {threads}`: {m:.2} ns per vehicle-step, {ratio:.2} of the kernel's rate on as many threads (median of {n} runs, each against the kernel timed around it)"
        );
    }
}
