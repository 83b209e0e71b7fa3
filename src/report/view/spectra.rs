//! The recorded runs' load spectra as the page draws them: each counted force's cumulative
//! exceedance, for the initial selection and the chosen design (docs/model.md §11.4). Not
//! part of the JSON (the table is `spectra.parquet`).

use super::Which;
use crate::damage::Signal;
use crate::method::outcome::Outcome;
use crate::method::plan::Stage;
use crate::output::table::SpectrumRow;
use crate::vehicle::Load;

/// One curve: `(cycles per km of a range at least ΔF, ΔF in kN)` from the smallest range up.
#[derive(Debug, Clone)]
pub struct ExceedanceCurve {
    pub which: Which,
    pub speed_kmh: f64,
    pub points: Vec<(f64, f64)>,
}

/// One force at one load.
#[derive(Debug, Clone)]
pub struct ExceedancePanel {
    pub signal: Signal,
    pub load: Load,
    pub curves: Vec<ExceedanceCurve>,
}

#[derive(Debug, Clone)]
pub struct SpectraReport {
    /// The road realisation the curves are of (the lowest recorded).
    pub seed: i64,
    /// In numeric order.
    pub speeds_kmh: Vec<f64>,
    pub panels: Vec<ExceedancePanel>,
}

/// The exceedance panels of the initial selection (the first stage's start point) and the
/// chosen design (the designing stage's chosen point), at every recorded speed of the lowest
/// recorded seed; `None` without spectra.
pub fn of(outcome: &Outcome, rows: &[SpectrumRow]) -> Option<SpectraReport> {
    let first = outcome.stages.first()?;
    let design = outcome.design_stage();
    let mut designs = vec![(Which::Chosen, design.stage, design.chosen)];
    if (first.stage, first.start) != (design.stage, design.chosen) {
        designs.insert(0, (Which::Initial, first.stage, first.start));
    }
    of_designs(rows, &designs)
}

/// A two-axle recording's panels, per axle: the design (stage `design`) and the initial
/// selection at `initial` (its stage and point), where recorded.
pub fn per_axle(
    rows: &[SpectrumRow],
    initial: Option<(Stage, usize)>,
) -> Vec<(crate::vehicle::Axle, SpectraReport)> {
    let mut designs = vec![(Which::Chosen, Stage::Design, 0)];
    if let Some((stage, point)) = initial {
        designs.insert(0, (Which::Initial, stage, point));
    }
    crate::vehicle::Axle::ALL
        .into_iter()
        .filter_map(|a| {
            let own: Vec<SpectrumRow> =
                rows.iter().filter(|r| r.axle == Some(a)).cloned().collect();
            Some((a, of_designs(&own, &designs)?))
        })
        .collect()
}

/// The panels of `designs` (each with its stage and point) at every recorded speed of the
/// lowest recorded seed; `None` without spectra.
fn of_designs(rows: &[SpectrumRow], designs: &[(Which, Stage, usize)]) -> Option<SpectraReport> {
    let seed = rows.iter().map(|r| r.seed).min()?;
    let mut speeds_kmh: Vec<f64> = Vec::new();
    for r in rows.iter().filter(|r| r.seed == seed) {
        if !speeds_kmh.contains(&r.speed_kmh) {
            speeds_kmh.push(r.speed_kmh);
        }
    }
    speeds_kmh.sort_by(f64::total_cmp);
    let mut panels = Vec::new();
    for signal in Signal::ALL {
        for load in Load::BOTH {
            let mut curves = Vec::new();
            for &(which, stage, point) in designs {
                for &speed_kmh in &speeds_kmh {
                    let mut points: Vec<(f64, f64)> = rows
                        .iter()
                        .filter(|r| {
                            (r.stage, r.point as usize, r.seed, r.load, r.signal)
                                == (stage, point, seed, load, signal)
                                && r.speed_kmh == speed_kmh
                        })
                        // A log axis: the first bin's lower edge (0) and empty tails are left out.
                        .filter(|r| r.range_low_kn > 0.0 && r.exceedance_per_km > 0.0)
                        .map(|r| (r.exceedance_per_km, r.range_low_kn))
                        .collect();
                    points.sort_by(|a, b| a.1.total_cmp(&b.1));
                    if !points.is_empty() {
                        curves.push(ExceedanceCurve {
                            which,
                            speed_kmh,
                            points,
                        });
                    }
                }
            }
            if !curves.is_empty() {
                panels.push(ExceedancePanel {
                    signal,
                    load,
                    curves,
                });
            }
        }
    }
    (!panels.is_empty()).then_some(SpectraReport {
        seed,
        speeds_kmh,
        panels,
    })
}
