//! `[run]`: speeds, seeds, the step and warm-up, and the cap on the plan's size; then the
//! simulation settings, once the road has given the duration at each speed.

use super::Invalid;
use super::numbers::{MAX_SPEED_KMH, Num, non_negative, positive, within};
use crate::scenario::raw::RawRun;
use crate::sim::SimConfig;
use crate::units::Speed;

/// Most integration steps in one run (`duration_s / dt_s`).
const MAX_STEPS_PER_RUN: u64 = 1_000_000_000;
/// The coarsest step allowed, s.
const MAX_DT_S: f64 = 0.01;

/// The step and warm-up, checked on their own.
pub struct Step {
    pub dt_s: f64,
    pub warmup_s: f64,
}

/// Speeds (each > 0 and > 0 m/s, no duplicates), seeds (no duplicates), the step (at most
/// 0.01 s), the warm-up and `max_runs`.
pub fn run(run: &RawRun) -> Result<Step, Invalid> {
    if run.speeds_kmh.is_empty() {
        return Err(Invalid::new(
            "run.speeds_kmh",
            "the list is empty: give at least one speed",
        ));
    }
    for (i, &speed) in run.speeds_kmh.iter().enumerate() {
        positive(&format!("run.speeds_kmh[{i}]"), speed)?;
        within(
            &format!("run.speeds_kmh[{i}]"),
            speed,
            MAX_SPEED_KMH,
            "km/h",
            "faster than any road vehicle",
        )?;
        if Speed::from_kmh(speed).m_s() == 0.0 {
            return Err(Invalid::new(
                format!("run.speeds_kmh[{i}]"),
                format!("{} km/h is too small: it is 0 m/s", Num(speed)),
            ));
        }
        if let Some(j) = run.speeds_kmh[..i].iter().position(|&o| o == speed) {
            return Err(Invalid::new(
                format!("run.speeds_kmh[{i}]"),
                format!("{speed} km/h appears twice (also at position {j})"),
            ));
        }
    }
    if run.seeds.is_empty() {
        return Err(Invalid::new(
            "run.seeds",
            "the list is empty: give at least one seed",
        ));
    }
    for (i, &seed) in run.seeds.iter().enumerate() {
        if run.seeds[..i].contains(&seed) {
            return Err(Invalid::new(
                format!("run.seeds[{i}]"),
                format!("seed {seed} appears twice"),
            ));
        }
    }
    let dt = positive("run.dt_s", run.dt_s)?;
    if dt > MAX_DT_S {
        return Err(Invalid::new(
            "run.dt_s",
            format!("{dt} s is not allowed: at most {MAX_DT_S} s"),
        ));
    }
    let warmup = non_negative("run.warmup_s", run.warmup_s)?;
    if run.max_runs == 0 {
        return Err(Invalid::new(
            "run.max_runs",
            "0 is not allowed: must be >= 1",
        ));
    }
    Ok(Step {
        dt_s: dt,
        warmup_s: warmup,
    })
}

/// The simulation settings for a road of `durations_s` at the speeds: the warm-up shorter
/// than every duration, at least two steps at each speed and not too many at any. Too many
/// steps are the duration's fault (`duration_key`, where the scenario sets it) when even the
/// coarsest step allowed would make too many, else the step's.
pub fn sim(
    step: &Step,
    durations_s: &[f64],
    duration_key: Option<&str>,
) -> Result<SimConfig, Invalid> {
    let (dt, warmup) = (step.dt_s, step.warmup_s);
    let duration_s = durations_s.iter().copied().fold(0.0, f64::max);
    let shortest = durations_s.iter().copied().fold(f64::INFINITY, f64::min);
    let at = if shortest < duration_s {
        " at the highest speed"
    } else {
        ""
    };
    if warmup >= shortest {
        return Err(Invalid::new(
            "run.warmup_s",
            format!("{warmup} s is not less than the road's duration{at} {shortest} s"),
        ));
    }
    let sim = SimConfig {
        dt_s: dt,
        duration_s,
        warmup_s: warmup,
    };
    if (SimConfig {
        duration_s: shortest,
        ..sim
    })
    .steps()
        < 2
    {
        return Err(Invalid::new(
            "run.dt_s",
            format!("{dt} s leaves fewer than two steps in {shortest} s"),
        ));
    }
    // A warm-up within a step of the end leaves nothing to take the indexes over: every run
    // would come out as diverged (its statistics 0/0), not as what it is.
    let measured = SimConfig {
        duration_s: shortest,
        ..sim
    }
    .measured_steps();
    if measured < 2 {
        return Err(Invalid::new(
            "run.warmup_s",
            format!(
                "{warmup} s leaves {measured} step(s) of {dt} s after it in the road's duration{at} {shortest} s: the indexes need at least two"
            ),
        ));
    }
    if sim.steps() > MAX_STEPS_PER_RUN {
        let steps = duration_s / dt;
        let key = duration_key.filter(|_| duration_s / MAX_DT_S > MAX_STEPS_PER_RUN as f64);
        return Err(match key {
            Some(key) => Invalid::new(
                key,
                format!(
                    "{} s at run.dt_s = {dt} s is {steps:.3e} steps per run: too many (at most {MAX_STEPS_PER_RUN:.0e}, so at most {} s even at the coarsest step, {MAX_DT_S} s)",
                    Num(duration_s),
                    Num(MAX_STEPS_PER_RUN as f64 * MAX_DT_S)
                ),
            ),
            None => Invalid::new(
                "run.dt_s",
                format!(
                    "{dt} s over {} s is {steps:.3e} steps per run: too many (at most {MAX_STEPS_PER_RUN:.0e}, so dt_s >= {} s)",
                    Num(duration_s),
                    Num(duration_s / MAX_STEPS_PER_RUN as f64)
                ),
            ),
        });
    }
    Ok(sim)
}
