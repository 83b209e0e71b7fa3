//! The plan as a whole: its size within `run.max_runs`, and its most extreme designs within
//! what the corner and the step can resolve (docs/model.md §1.5).

use super::Invalid;
use super::numbers::Num;
use crate::scenario::{Initial, MapSpec, Plan, Scenario};
use crate::sim::{RunSpec, SimError};
use crate::units;
use crate::vehicle::Param;
use crate::vehicle::{LinearCorner, Load, Suspension, Vehicle};

/// Largest rate `k/m` (1/s²) or `c/m` (1/s) in the corner's state matrix. Far beyond any
/// step the simulation could take (it would need dt < 1e-15 s), and far from overflow, so
/// the eigenvalue iteration of the step-size check always has finite input to converge on.
const MAX_RATE: f64 = 1e30;

/// The plan fits the cap on runs; its most extreme designs are valid, their corners' rates in
/// range, and the step resolves their fastest mode.
pub fn plan_fits(scenario: &Scenario) -> Result<(), Invalid> {
    let runs = scenario.total_runs();
    if runs > scenario.max_runs {
        return Err(Invalid::new(
            "run.max_runs",
            format!(
                "the plan has {runs} runs ({} run-steps), over the cap of {}: shrink the grids, speeds or seeds, or raise run.max_runs",
                scenario.total_run_steps(),
                scenario.max_runs
            ),
        ));
    }
    // The step must resolve the fastest mode of the stiffest, most damped corner of the plan.
    let extremes = extreme_designs(scenario);
    let plan_key = match scenario.plan {
        Plan::Design(_) => "design",
        Plan::Matching { .. } => "matching",
        Plan::MapOnly { .. } => "map",
    };
    for run in &extremes {
        let suspension = &run.suspension;
        if let Err(e) = suspension.validate() {
            let key = match &scenario.plan {
                Plan::Design(_) => plan_key.to_owned(),
                _ if !suspension.stiffness_n_per_m.is_finite() => format!(
                    "{plan_key}.{}",
                    if plan_key == "map" {
                        "x_coefficients"
                    } else {
                        "stiffness_coefficients"
                    }
                ),
                _ => format!(
                    "{plan_key}.{}",
                    if plan_key == "map" {
                        "y_coefficients"
                    } else {
                        "damping_coefficients"
                    }
                ),
            };
            return Err(Invalid::new(
                key,
                format!("the most extreme design of the plan is out of range: {e}"),
            ));
        }
    }
    corner_rates_in_range(&scenario.vehicle, &extremes, &scenario.plan)?;
    let max_speed = units::max_m_s(&scenario.speeds_kmh);
    crate::sim::check(&scenario.vehicle, &extremes, max_speed, &scenario.sim).map_err(
        |e| match e {
            SimError::StepTooCoarse { .. } => Invalid::new(
                "run.dt_s",
                format!(
                    "{e}{}",
                    from_the_plan(matches!(scenario.plan, Plan::Design(_)))
                ),
            ),
            SimError::Param(p) => Invalid::new(plan_key, format!("the plan is out of range: {p}")),
        },
    )?;
    Ok(())
}

/// What a step refusal adds where the design refused is one the plan's grids make, not one
/// given: that it is the plan's most extreme, and the other way out.
pub(super) fn from_the_plan(design: bool) -> &'static str {
    if design {
        ""
    } else {
        "; this design is the plan's most extreme (its grids' largest coefficients times the start design): a narrower grid also avoids it"
    }
}

/// Every entry of the state matrix of every extreme corner of the plan (each damper branch, as
/// `sim::check` builds them) is finite and at most [`MAX_RATE`]: a sprung mass of 5e-324 kg
/// made `k/m` infinite and the eigenvalue iteration of `sim::check` loop for ever. The key
/// blamed is the mass when a 1 kg mass would have been fine, else the stiffness or damping.
fn corner_rates_in_range(
    vehicle: &Vehicle,
    extremes: &[RunSpec],
    plan: &Plan,
) -> Result<(), Invalid> {
    let design = matches!(plan, Plan::Design(_));
    for run in extremes {
        let suspension = &run.suspension;
        for (branch, c) in [
            ("tension", suspension.tension_damping_ns_per_m),
            ("compression", suspension.compression_damping_ns_per_m),
        ] {
            let corner = LinearCorner::new(
                vehicle,
                &Suspension::symmetric(suspension.stiffness_n_per_m, c),
                run.load,
            );
            let a = corner.state_matrix();
            // Column-major: entry i is in row i % 4 and column i / 4. Row 1 is over the sprung
            // mass, row 3 over the unsprung mass; even columns are stiffnesses, odd ones dampings.
            let Some((i, x)) = a.iter().enumerate().find(|(_, x)| !(x.abs() <= MAX_RATE)) else {
                continue;
            };
            let (row, column) = (i % 4, i / 4);
            let (mass_key, mass) = match (row, run.load) {
                (1, Load::Empty) => ("vehicle.sprung_mass_empty_kg", corner.ms),
                (1, Load::Full) => ("vehicle.sprung_mass_full_kg", corner.ms),
                _ => ("vehicle.unsprung_mass_kg", corner.mu),
            };
            let tire = row == 3 && column >= 2;
            let (numerator, source) = match (column % 2, tire) {
                (0, true) if corner.kt > corner.ks => {
                    (corner.ks + corner.kt, "vehicle.tire_stiffness_n_per_mm")
                }
                (1, true) if corner.ct > corner.cs => {
                    (corner.cs + corner.ct, "vehicle.tire_damping_ns_per_mm")
                }
                (0, _) => (
                    corner.ks + if tire { corner.kt } else { 0.0 },
                    match plan {
                        Plan::Design(_) => "design.stiffness_n_per_mm",
                        Plan::Matching { .. } => "matching.stiffness_coefficients",
                        Plan::MapOnly { .. } => "map",
                    },
                ),
                _ => (
                    corner.cs + if tire { corner.ct } else { 0.0 },
                    match (design, branch) {
                        (true, "tension") => "design.tension_damping_ns_per_mm",
                        (true, _) => "design.compression_damping_ns_per_mm",
                        (false, _) if matches!(plan, Plan::MapOnly { .. }) => "map",
                        (false, _) => "matching.damping_coefficients",
                    },
                ),
            };
            let key = if numerator.abs() <= MAX_RATE {
                mass_key
            } else {
                source
            };
            return Err(Invalid::new(
                key,
                format!(
                    "out of range: a rate k/m or c/m of the corner reaches {x:e} (at most {MAX_RATE:e}) at {} load, {branch} branch, with a mass of {} kg, stiffness {} N/m, damping {} N·s/m, tire {} N/m",
                    run.load.as_str(),
                    Num(mass),
                    Num(corner.ks),
                    Num(corner.cs),
                    Num(corner.kt)
                ),
            ));
        }
    }
    Ok(())
}

/// The span of each parameter over the whole plan (the stages and the map): stiffness in N/m,
/// damping (the geometric mean of tension and compression) in N·s/m, ratio; (min, max) each.
pub struct Span {
    pub stiffness: (f64, f64),
    pub damping: (f64, f64),
    pub ratio: (f64, f64),
}

/// What a map does with one parameter.
pub enum MapAxis<'a> {
    /// It spans these coefficients (of `k0`, `c0`, or ratio values).
    Spans(&'a [f64]),
    /// It is held at this coefficient.
    Fixed(f64),
    /// It is held at the stages' choice (the initial value without stages).
    Stages,
}

impl Span {
    pub fn of(plan: &Plan, map: Option<&MapSpec>, initial: &Initial) -> Span {
        let stages = Span::of_stages(plan, initial);
        let Some(m) = map else { return stages };
        let axis = |p: Param| {
            if p == m.x {
                MapAxis::Spans(&m.x_coefficients)
            } else if p == m.y {
                MapAxis::Spans(&m.y_coefficients)
            } else if let Some(v) = m.fixed {
                MapAxis::Fixed(v)
            } else {
                MapAxis::Stages
            }
        };
        stages.with_map(matches!(plan, Plan::MapOnly { .. }), axis, initial)
    }

    /// The span of the stages alone.
    pub fn of_stages(plan: &Plan, initial: &Initial) -> Span {
        let (k0, c0) = (initial.stiffness_n_per_m, initial.damping_ns_per_m);
        match plan {
            Plan::Design(d) => Span {
                stiffness: point(d.stiffness_n_per_m),
                damping: point(d.equivalent_damping_ns_per_m()),
                ratio: point(d.ratio()),
            },
            // Stage 1 runs at c0 (and ratio 1), stage 2 at ratio 1.
            Plan::Matching {
                stiffness_coefficients,
                damping_coefficients,
                ratios,
                ..
            } => Span {
                stiffness: hull(stiffness_coefficients, k0),
                damping: join(hull(damping_coefficients, c0), point(c0)),
                ratio: join(hull(ratios, 1.0), point(1.0)),
            },
            Plan::MapOnly { .. } => Span {
                stiffness: point(k0),
                damping: point(c0),
                ratio: point(1.0),
            },
        }
    }

    /// This span of the stages with a map's, each parameter as `axis` says (a map alone:
    /// the map's span only).
    pub fn with_map<'a>(
        self,
        map_only: bool,
        axis: impl Fn(Param) -> MapAxis<'a>,
        initial: &Initial,
    ) -> Span {
        let (k0, c0) = (initial.stiffness_n_per_m, initial.damping_ns_per_m);
        let on = |p: Param, scale: f64, stage_span: (f64, f64)| -> (f64, f64) {
            match axis(p) {
                MapAxis::Spans(c) => hull(c, scale),
                MapAxis::Fixed(v) => point(v * scale),
                // The stages' choice lies within their span (the initial values without stages).
                MapAxis::Stages => stage_span,
            }
        };
        let on_map = Span {
            stiffness: on(Param::Stiffness, k0, self.stiffness),
            damping: on(Param::Damping, c0, self.damping),
            ratio: on(Param::Ratio, 1.0, self.ratio),
        };
        if map_only {
            on_map
        } else {
            Span {
                stiffness: join(self.stiffness, on_map.stiffness),
                damping: join(self.damping, on_map.damping),
                ratio: join(self.ratio, on_map.ratio),
            }
        }
    }

    /// The plan's two most extreme designs: stiffest and most damped, at each end of the
    /// ratio's span.
    pub fn extremes(&self) -> [Suspension; 2] {
        let (kmax, cmax) = (self.stiffness.1, self.damping.1);
        [
            Suspension::with_ratio(kmax, cmax, self.ratio.1),
            Suspension::with_ratio(kmax, cmax, self.ratio.0),
        ]
    }
}

fn hull(v: &[f64], scale: f64) -> (f64, f64) {
    (
        scale * v.iter().copied().fold(f64::INFINITY, f64::min),
        scale * v.iter().copied().fold(0.0, f64::max),
    )
}

fn join(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0.min(b.0), a.1.max(b.1))
}

fn point(v: f64) -> (f64, f64) {
    (v, v)
}

/// The corners of the plan's parameter space (for the step-size check).
fn extreme_designs(scenario: &Scenario) -> Vec<RunSpec> {
    let designs = match &scenario.plan {
        Plan::Design(d) if scenario.map.is_none() => vec![*d],
        plan => Span::of(plan, scenario.map.as_ref(), &scenario.initial)
            .extremes()
            .to_vec(),
    };
    designs
        .iter()
        .flat_map(|&d| {
            Load::BOTH.map(|load| RunSpec {
                suspension: d,
                load,
            })
        })
        .collect()
}
