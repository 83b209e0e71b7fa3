//! Time-loop throughput: nanoseconds per run-step for the batched kernel (16 runs in
//! lockstep, runtime CPU dispatch) and for one run at a time, asymmetric damper on a random
//! road. Run: `cargo bench --bench step`.

use std::time::Instant;

use suspviz::physics::{self as sim, LANES, RunSpec, SimConfig};
use suspviz::physics::{Grade, RoadKind};
use suspviz::physics::{Load, Suspension, Vehicle};

fn main() {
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
    let steps = cfg.steps() as f64;
    // (best, median) of `reps` timings, ns per run-step. Shared machines drift by tens of
    // per cent over seconds: many short repetitions, the best says what the code can do.
    let time = |f: &dyn Fn() -> f64, run_steps: f64, reps: usize| {
        let mut t: Vec<f64> = (0..reps)
            .map(|_| {
                let start = Instant::now();
                std::hint::black_box(f());
                start.elapsed().as_secs_f64() / run_steps * 1e9
            })
            .collect();
        t.sort_by(f64::total_cmp);
        (t[0], t[reps / 2])
    };
    let batch = time(
        &|| {
            sim::Sim::new(&v, &runs, &cfg)
                .road(&road, 30.0 / 3.6, 1)
                .stats()[0]
                .rms_sprung_acceleration_m_s2
        },
        steps * LANES as f64,
        41,
    );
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
    // ... with the tire following the road enveloped over a 0.25 m contact patch (§3.5), and
    // without. Timed in alternating rounds, so that a change in the machine's load does not
    // fall on one of the two only.
    let road_env = suspviz::physics::Road {
        kind: road_d.clone(),
        contact_length_m: 0.25,
    };
    let (mut all_point, mut all) = ((f64::INFINITY, 0.0), (f64::INFINITY, 0.0));
    for _ in 0..3 {
        let p = time(
            &|| {
                sim::Sim::new(&vc, &stiff, &cfg)
                    .road(&road_d, 40.0 / 3.6, 1)
                    .stats()[0]
                    .rms_sprung_acceleration_m_s2
            },
            steps * LANES as f64,
            14,
        );
        let e = time(
            &|| {
                sim::Sim::new(&vc, &stiff, &cfg)
                    .road(&road_env, 40.0 / 3.6, 1)
                    .stats()[0]
                    .rms_sprung_acceleration_m_s2
            },
            steps * LANES as f64,
            14,
        );
        all_point = (all_point.0.min(p.0), p.1);
        all = (all.0.min(e.0), e.1);
    }
    let one = time(
        &|| {
            sim::Sim::new(&v, &runs[..1], &cfg)
                .road(&road, 30.0 / 3.6, 1)
                .stats()[0]
                .rms_sprung_acceleration_m_s2
        },
        steps,
        15,
    );
    let road_only = time(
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
        steps,
        41,
    );
    // The whole method on the paper's case (three stages, 47 M run-steps), no outputs, on
    // every core: the simulation's share of `suspviz run scenarios/hybrid_ad.toml`.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/hybrid_ad.toml");
    let sc = suspviz::load(&path).expect("hybrid_ad.toml validates");
    let opts = suspviz::Options {
        timeseries: suspviz::TimeSeries::None,
        decimate: 1,
        jobs: 2,
    };
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        std::hint::black_box(suspviz::run(&sc, &opts, &mut [], &|_| {}).expect("runs"));
        best = best.min(t.elapsed().as_secs_f64());
    }
    let threads = rayon::current_num_threads();
    println!(
        "hybrid_ad, whole method, no outputs: {:.3} s, {:.0} M run-steps/s on {threads} threads (best of 5)",
        best,
        sc.total_run_steps() as f64 / best / 1e6
    );
    let road_env_only = time(
        &|| {
            let r = suspviz::physics::Road {
                kind: road.clone(),
                contact_length_m: 0.25,
            };
            let mut g = suspviz::physics::RoadGen::new(r, 30.0 / 3.6, cfg.dt_s, 1);
            let mut buf = vec![suspviz::physics::RoadStep::default(); 256];
            let mut acc = 0.0;
            for _ in 0..(cfg.steps() / 256) {
                g.fill(&mut buf);
                acc += buf[0].z_end;
            }
            acc
        },
        steps,
        41,
    );
    println!(
        "road alone:                        {:.2} ns per step, shared by a batch (best; median {:.2})",
        road_only.0, road_only.1
    );
    println!(
        "road alone, enveloped (0.25 m):    {:.2} ns per step, shared by a batch (best; median {:.2})",
        road_env_only.0, road_env_only.1
    );
    println!(
        "batched ({LANES} runs in lockstep): {:.2} ns per run-step, one core (best of 41; median {:.2})",
        batch.0, batch.1
    );
    println!(
        "batched, every corner element on:  {:.2} ns per run-step, one core (best of 42; median {:.2} of the last 14), point follower",
        all_point.0, all_point.1
    );
    println!(
        "  ... and the tire's envelope:     {:.2} ns per run-step, one core (best of 42; median {:.2} of the last 14)",
        all.0, all.1
    );
    println!(
        "one run per batch:                 {:.2} ns per run-step, one core (best of 15; median {:.2})",
        one.0, one.1
    );
}
