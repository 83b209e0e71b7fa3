//! `suspviz check`: scenario files validated and sized (runs, run-steps, an estimate of the
//! time), with the frequency-domain picture of the initial design; no time simulation.

use std::path::PathBuf;

use crate::error::UsageError;
use crate::method::outcome::Frequency;
use crate::method::plan;
use crate::scenario::{self, Scenario};
use crate::vehicle::Load;

/// What `check` is asked to do.
#[derive(Debug, Clone)]
pub struct CheckArgs {
    pub files: Vec<PathBuf>,
}

/// Run-steps per second per core assumed by `check` for its time estimate: the whole method
/// without outputs (`cargo bench --bench step`, 375 M on two threads), rounded down.
pub const ESTIMATED_RUN_STEPS_PER_S_PER_CORE: f64 = 1.8e8;

/// Vehicle-steps per second per core assumed for a two-axle scenario: the two-axle kernel
/// with its seat costs 2.4–2.9 quarter-car run-steps (`cargo bench --bench step`), so the
/// quarter car's figure over 3, rounded down.
pub const ESTIMATED_VEHICLE_STEPS_PER_S_PER_CORE: f64 = 6e7;

/// `suspviz check`.
pub fn check(args: &CheckArgs) -> anyhow::Result<()> {
    let mut failed = Vec::new();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    for f in &args.files {
        match scenario::load_any(f) {
            Ok(scenario::AnyScenario::TwoAxle(s)) => super::vehicle::check(f, &s, cores),
            Ok(scenario::AnyScenario::Quarter(scenario)) => {
                println!(
                    "{}: ok — scenario {:?}, road {}, {} at dt {} s",
                    f.display(),
                    scenario.name,
                    scenario.road.name(),
                    durations_text(&scenario),
                    scenario.sim.dt_s
                );
                print_size(&scenario, cores);
            }
            Err(e) if args.files.len() == 1 => return Err(UsageError(e.to_string()).into()),
            Err(e) => {
                eprintln!("error: {e}");
                failed.push(f.display().to_string());
            }
        }
    }
    if !failed.is_empty() {
        return Err(UsageError(format!(
            "{} of {} scenario files are invalid",
            failed.len(),
            args.files.len()
        ))
        .into());
    }
    Ok(())
}

/// The road, the stages' sizes, the frequency-domain estimate and the whole plan's size and
/// time on `cores` cores.
fn print_size(scenario: &Scenario, cores: f64) {
    if let Some(r) = &scenario.road_summary {
        println!("  road {:.1} m, {}", r.length_m, r.describe());
    }
    for (stage, n) in scenario.stage_sizes() {
        println!(
            "  stage {stage:<9} {n:>4} points × {} speeds × {} seeds × 2 loads = {} runs",
            scenario.speeds_kmh.len(),
            scenario.seeds.len(),
            n * scenario.speeds_kmh.len() * scenario.seeds.len() * 2
        );
    }
    quick_estimate(scenario);
    let steps = scenario.total_run_steps() as f64;
    println!(
        "  total {} runs, {:.3e} run-steps, about {:.1} s on {} cores",
        scenario.total_runs(),
        steps,
        steps / (ESTIMATED_RUN_STEPS_PER_S_PER_CORE * cores),
        cores
    );
}

/// "120 s", or on a profile "18 s at 20 km/h, 9 s at 40 km/h".
fn durations_text(scenario: &Scenario) -> String {
    let round = |d: f64| (d * 1e6).round() / 1e6;
    if scenario
        .durations_s
        .iter()
        .all(|&d| d == scenario.sim.duration_s)
    {
        return format!("{} s", round(scenario.sim.duration_s));
    }
    scenario
        .speeds_kmh
        .iter()
        .zip(&scenario.durations_s)
        .map(|(v, d)| format!("{} s at {v} km/h", round(*d)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The frequency-domain picture of the initial design, no time simulation: partial and modal
/// frequencies, and on random roads the stationary RMS indexes from the Lyapunov equation.
fn quick_estimate(scenario: &Scenario) {
    let d = plan::initial_design(scenario);
    let freq = Frequency::of(scenario, &d);
    let (se, sf) = (freq.load(Load::Empty), freq.load(Load::Full));
    println!(
        "  {} design {:.1} N/mm, {:.2}/{:.2} N·s/mm: partial {:.2}/{:.2} Hz, ζ {:.3}/{:.3}; body {:.2}/{:.2} Hz; wheel hop {:.2}/{:.2} Hz (empty/full)",
        if matches!(scenario.plan, scenario::Plan::Design(_)) {
            "the"
        } else {
            "initial"
        },
        d.stiffness_n_per_m / 1e3,
        d.tension_damping_ns_per_m / 1e3,
        d.compression_damping_ns_per_m / 1e3,
        se.partial_frequency_hz,
        sf.partial_frequency_hz,
        se.partial_damping_ratio,
        sf.partial_damping_ratio,
        se.modes.body.frequency_hz,
        sf.modes.body.frequency_hz,
        se.modes.wheel_hop.frequency_hz,
        sf.modes.wheel_hop.frequency_hz
    );
    for (&v, ly) in scenario.speeds_kmh.iter().zip(&freq.lyapunov) {
        if let [Some(re), Some(rf)] = ly {
            println!(
                "    {v} km/h, stationary (Lyapunov) estimate: Index1 {:.3} m/s², Index2 {:.3} m/s², Index3 {:.3}, Index6 {:.2} mm, Index7 {:.2} mm",
                re.sprung_acceleration_m_s2,
                rf.sprung_acceleration_m_s2,
                re.tire_load_coefficient,
                re.workspace_m * 1e3,
                rf.workspace_m * 1e3
            );
        }
    }
}
