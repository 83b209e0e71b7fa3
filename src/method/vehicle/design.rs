//! A two-axle design evaluated (docs/model.md §10.5): the design of both axles run at every
//! speed, seed and load, each run's axles judged by the quarter car's limits with that axle's
//! travel, the seat by its cap, and the frequency domain of each load (modes, Olley's figures,
//! stationary RMS by quadrature). The one place a two-axle cell is built and judged.

use rayon::prelude::*;

use super::VehicleLimit;
use crate::method::indexes::Indexes;
use crate::method::outcome::Cell;
use crate::method::plan::SELECTED_TRACES_MAX_SEEDS;
use crate::scenario::two_axle::VehicleScenario;
use crate::sim::comfort::wk_magnitude_analog;
use crate::sim::two_axle::{
    VehicleRun, VehicleSim, VehicleStats, VehicleTraceBlock, check_vehicle,
};
use crate::units::Speed;
use crate::vehicle::two_axle::{
    AxleDesigns, Body, PitchPlane, StationaryVehicle, VehicleMode, stationary_vehicle_at,
};
use crate::vehicle::{Axle, Load, PerLoad, partial_damping_ratio, partial_frequency_hz};

/// The design at one speed and seed: both loads' runs, each axle as a quarter car's cell.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleCell {
    pub speed_kmh: f64,
    pub seed: u64,
    pub stats: PerLoad<VehicleStats>,
    /// Front, rear: each axle's indexes from its corner's statistics.
    pub axles: [Cell; 2],
    pub diverged: bool,
    /// Per limit of [`VehicleLimit::of`], in that order.
    pub margins: Vec<f64>,
    pub feasible: bool,
}

impl VehicleCell {
    pub fn axle(&self, a: Axle) -> &Cell {
        &self.axles[a as usize]
    }
}

/// The linear vehicle at one load.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LoadFigures {
    pub load: Load,
    /// Each axle's load as weighed (both sides, unsprung masses included), front and rear, kg.
    pub axle_loads_kg: [f64; 2],
    pub body: Body,
    /// Olley's dynamic index `r²/(a·b)`.
    pub dynamic_index: f64,
    /// Each axle's partial (wheel fixed) frequency per corner and damping ratio, front, rear.
    pub partial_frequency_hz: [f64; 2],
    pub partial_damping_ratio: [f64; 2],
    /// Rear over front partial frequency (Olley: slightly above 1).
    pub frequency_ratio: f64,
    pub modes: Vec<VehicleMode>,
    /// Per speed of the scenario: the stationary RMS on the road's random part (`None` on
    /// deterministic roads).
    pub stationary: Vec<Option<StationaryVehicle>>,
}

/// The two-axle design's result.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleOutcome {
    pub limits: Vec<VehicleLimit>,
    /// Speed-major, then seed.
    pub cells: Vec<VehicleCell>,
    /// Every cell meets every limit.
    pub feasible: bool,
    /// The limit with the least margin over every cell, with that cell's speed, seed and
    /// margin (`None` without limits).
    pub binding: Option<(VehicleLimit, f64, u64, f64)>,
    pub loads: [LoadFigures; 2],
}

/// [`figures`] at both loads, empty first, side by side.
pub fn figures_both(s: &VehicleScenario) -> [LoadFigures; 2] {
    let (e, f) = rayon::join(|| figures(s, Load::Empty), || figures(s, Load::Full));
    [e, f]
}

/// The linear figures of the scenario's design at `load`, the stationary RMS at each speed
/// included.
pub fn figures(s: &VehicleScenario, load: Load) -> LoadFigures {
    figures_of(s, &s.designs, load, true)
}

/// The linear figures of `designs` at `load`; the stationary RMS by quadrature (the costly
/// part) only with `stationary`.
pub fn figures_of(
    s: &VehicleScenario,
    designs: &AxleDesigns,
    load: Load,
    stationary: bool,
) -> LoadFigures {
    let plane = PitchPlane::new(&s.vehicle, designs, load);
    let body = s.vehicle.body(load);
    let partial = Axle::ALL.map(|a| {
        let cv = s.vehicle.corner_vehicle(a);
        let ms = cv.sprung_mass_kg(load);
        let d = designs.get(a);
        let k = cv.stiffness_at(d.stiffness_n_per_m, load);
        (
            partial_frequency_hz(k, ms),
            partial_damping_ratio(cv.linear_damping_ns_per_m(d), k, ms),
        )
    });
    let weighed = s.vehicle.loads[load];
    LoadFigures {
        load,
        axle_loads_kg: [weighed.front_axle_load_kg, weighed.rear_axle_load_kg],
        body,
        dynamic_index: body.dynamic_index(s.vehicle.wheelbase_m),
        partial_frequency_hz: partial.map(|p| p.0),
        partial_damping_ratio: partial.map(|p| p.1),
        frequency_ratio: partial[1].0 / partial[0].0,
        modes: plane.modes(),
        // The speeds' quadratures together, where they share each node's factored D(s), in
        // as many tasks as half the pool's threads: figures_both runs the loads side by side.
        // Each speed's values are the same whatever the split.
        stationary: if stationary {
            let speeds: Vec<(f64, f64)> = s
                .speeds_kmh
                .iter()
                .map(|&v| {
                    let v = Speed::from_kmh(v).m_s();
                    (s.vehicle.delay_s(v), v)
                })
                .collect();
            let tasks = rayon::current_num_threads().div_ceil(2);
            let per_task = speeds.len().div_ceil(tasks).max(1);
            speeds
                .par_chunks(per_task)
                .map(|c| stationary_vehicle_at(&s.road, &plane, c, &wk_magnitude_analog))
                .collect::<Vec<_>>()
                .concat()
        } else {
            vec![]
        },
    }
}

impl LoadFigures {
    /// The bounce and pitch modes' frequencies, Hz, as the modes' table gives them (an
    /// overdamped mode's is its oscillator's `ω = sqrt(r₁·r₂)`, docs/model.md §10.3), and
    /// whether each is overdamped; `None` where the mode is absent.
    pub fn bounce_pitch_hz(&self) -> [Option<(f64, bool)>; 2] {
        use crate::vehicle::two_axle::ModeLabel;
        [ModeLabel::Bounce, ModeLabel::Pitch].map(|l| {
            self.modes
                .iter()
                .find(|m| m.label == l)
                .map(|m| (m.frequency_hz, m.overdamped))
        })
    }
}

/// Checks every run the scenario makes (the vehicle, the step against its fastest mode).
pub fn check(s: &VehicleScenario) -> Result<(), crate::sim::SimError> {
    let runs = Load::BOTH.map(|load| VehicleRun {
        designs: s.designs,
        load,
    });
    for (i, &v) in s.speeds_kmh.iter().enumerate() {
        check_vehicle(&s.vehicle, &runs, Speed::from_kmh(v).m_s(), &s.sim_at(i))?;
    }
    Ok(())
}

/// The time series of one cell's runs (empty, then full), every sample in one block.
pub struct CellTraces {
    pub speed_kmh: f64,
    pub seed: u64,
    pub trace: VehicleTraceBlock,
}

/// The load spectra of one design's runs on one road kept: per load (empty, full), per axle
/// (front, rear), each counted force's range histogram.
pub struct DesignSpectra {
    pub speed_kmh: f64,
    pub seed: u64,
    pub runs: [[Vec<crate::sim::ForceSpectrum>; 2]; 2],
}

/// The load spectra of `designs` on every road whose time series `o` keeps (speed-major,
/// then seed), without their time series: what `spectra.parquet` shows of a design that is
/// not traced (the initial selection). Empty without `[damage]`.
pub fn spectra_of(
    s: &VehicleScenario,
    designs: &AxleDesigns,
    o: &TraceOptions,
) -> Vec<DesignSpectra> {
    if s.damage.is_none() {
        return Vec::new();
    }
    let runs = Load::BOTH.map(|load| VehicleRun {
        designs: *designs,
        load,
    });
    let roads: Vec<(usize, usize)> = (0..s.speeds_kmh.len())
        .flat_map(|i| (0..s.seeds.len()).map(move |j| (i, j)))
        .filter(|&(_, j)| keeps_traces(s, o, j))
        .collect();
    roads
        .par_iter()
        .map(|&(i, j)| {
            let mut runs_out: [[Vec<crate::sim::ForceSpectrum>; 2]; 2] = Default::default();
            // No sample is kept (a step count is never a multiple of usize::MAX): the last
            // block carries the spectra.
            sim_of(s, &runs, i, s.seeds[j])
                .traced(usize::MAX, |b| {
                    for (out, run) in runs_out.iter_mut().zip(&b.runs) {
                        for (o, a) in out.iter_mut().zip(&run.axles) {
                            o.extend(a.spectra.iter().cloned());
                        }
                    }
                    Ok(())
                })
                .expect("collecting spectra cannot fail");
            DesignSpectra {
                speed_kmh: s.speeds_kmh[i],
                seed: s.seeds[j],
                runs: runs_out,
            }
        })
        .collect()
}

/// Which cells' runs [`evaluate`] traces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    /// Every `decimate`-th sample.
    pub decimate: usize,
    /// Every seed's runs; else, with more than [`SELECTED_TRACES_MAX_SEEDS`] seeds, those of
    /// the first seed only (as the quarter car's selected time series).
    pub all_seeds: bool,
}

/// Whether the traces of seed number `seed_index` are kept.
pub(super) fn keeps_traces(s: &VehicleScenario, o: &TraceOptions, seed_index: usize) -> bool {
    o.all_seeds || s.seeds.len() <= SELECTED_TRACES_MAX_SEEDS || seed_index == 0
}

/// The simulation of `runs` at speed number `i` on realisation `seed`, counting what
/// `[damage]` asks: the one place a two-axle run is set up.
pub(super) fn sim_of<'a>(
    s: &'a VehicleScenario,
    runs: &'a [VehicleRun],
    i: usize,
    seed: u64,
) -> VehicleSim<'a> {
    VehicleSim::new(&s.vehicle, runs, &s.sim_at(i))
        .road(&s.road, Speed::from_kmh(s.speeds_kmh[i]).m_s(), seed)
        .count_damage(s.damage_at(i))
}

/// A cell from both loads' statistics, not yet judged.
pub fn cell_of(speed_kmh: f64, seed: u64, stats: PerLoad<VehicleStats>) -> VehicleCell {
    let diverged = stats.empty.diverged || stats.full.diverged;
    let axles = Axle::ALL.map(|a| {
        let (e, f) = (*stats.empty.axle(a), *stats.full.axle(a));
        Cell {
            axle: Some(a),
            ..Cell::with_indexes(speed_kmh, seed, e, f, Indexes::new(&e, &f), diverged)
        }
    });
    VehicleCell {
        speed_kmh,
        seed,
        diverged,
        stats,
        axles,
        margins: Vec::new(),
        feasible: false,
    }
}

/// What each axle's relative damage is measured against: per axle (front, rear), the
/// initial selection's compared damage, in the order of its cells (speed-major, then seed).
pub type DamageReference = [Vec<[Option<f64>; 4]>; 2];

/// The [`DamageReference`] of the initial selection's `cells` (empty without `[damage]`).
pub fn damage_reference_of(s: &VehicleScenario, cells: &[VehicleCell]) -> DamageReference {
    use crate::method::outcome::compared_damage_with;
    Axle::ALL.map(|a| {
        if s.damage.is_none() {
            return Vec::new();
        }
        let of_axle: Vec<&Cell> = cells.iter().map(|c| c.axle(a)).collect();
        compared_damage_with(s.damage.as_ref(), s.seeds.len(), &of_axle)
    })
}

/// Each axle's damage of one design's `cells` (speed-major, then seed) against the same
/// axle's `reference`, set on each axle's cell before it is judged (docs/model.md §11.3).
/// Nothing without `[damage]`.
pub fn compare_damage(s: &VehicleScenario, cells: &mut [VehicleCell], reference: &DamageReference) {
    use crate::method::outcome::damage_against;
    let (damage, n_seeds) = (s.damage.as_ref(), s.seeds.len());
    if damage.is_none() {
        return;
    }
    for a in Axle::ALL {
        let of_axle: Vec<&Cell> = cells.iter().map(|c| c.axle(a)).collect();
        let told = damage_against(damage, n_seeds, &of_axle, &reference[a as usize]);
        for (c, d) in cells.iter_mut().zip(&told) {
            d.set(&mut c.axles[a as usize]);
        }
    }
}

/// Judges a cell: its margin to each of `limits` and its verdict, on the vehicle and on each
/// axle's cell.
pub fn judge(s: &VehicleScenario, limits: &[VehicleLimit], c: &mut VehicleCell) {
    c.margins = limits.iter().map(|l| l.margin(s, c)).collect();
    c.feasible = c.margins.iter().all(|m| *m > 0.0);
    for a in 0..2 {
        c.axles[a].margins = c.margins.clone();
        c.axles[a].feasible = c.feasible;
    }
}

/// Simulates each of `designs` at every speed, seed and load on the current rayon pool, in
/// batches of [`crate::sim::LANES`] that may hold the runs of two consecutive roads
/// ([`VehicleSim::stats_packed`]): per design, its cells (speed-major, then seed), not yet
/// judged. `progress` is told the runs done so far, `done` counting them.
pub fn simulate(
    s: &VehicleScenario,
    designs: &[AxleDesigns],
    progress: &(dyn Fn(u64) + Sync),
    done: &std::sync::atomic::AtomicU64,
) -> Vec<Vec<VehicleCell>> {
    let runs: Vec<VehicleRun> = designs
        .iter()
        .flat_map(|&designs| Load::BOTH.map(|load| VehicleRun { designs, load }))
        .collect();
    if runs.is_empty() {
        return Vec::new();
    }
    let n_seeds = s.seeds.len();
    let roads: Vec<(usize, usize)> = (0..s.speeds_kmh.len())
        .flat_map(|i| (0..n_seeds).map(move |j| (i, j)))
        .collect();
    // Every road's runs one road after the other (speed-major, then seed), cut into tasks of
    // whole batches: a sweep's 42 runs a road fill 16 lanes 2.6 times, so batches of one road
    // each leave an eighth of their lanes empty. A task steps its batches in lockstep on the
    // roads its runs are on, each generated once with the rear wheel's delay line, and a road
    // cut between two tasks is generated in both. Eight batches a task (128 runs, about three
    // of the truck's roads: their delay lines and batches stay in the cache), fewer where the
    // pool would have fewer than four tasks a thread, so that a thread the machine slows
    // leaves the others little to wait for at a sweep's end. A task holds roads of the same
    // steps and damage count only (its batches step together).
    let lanes = crate::sim::LANES;
    let threads = rayon::current_num_threads();
    let wanted = if threads == 1 { 1 } else { 4 * threads };
    let per_task = (roads.len() * runs.len())
        .div_ceil(lanes)
        .div_ceil(wanted)
        .clamp(1, 8)
        * lanes;
    let key = |i: usize| (s.sim_at(i), s.damage_at(i));
    // Each task's parts: (speed, seed, the range of `runs`).
    type Part = (usize, usize, std::ops::Range<usize>);
    let mut tasks: Vec<Vec<Part>> = Vec::new();
    let mut filled = per_task;
    for (k, &(i, j)) in roads.iter().enumerate() {
        if k > 0 && key(roads[k - 1].0) != key(i) {
            filled = per_task;
        }
        let mut at = 0;
        while at < runs.len() {
            if filled == per_task {
                tasks.push(Vec::new());
                filled = 0;
            }
            let n = (per_task - filled).min(runs.len() - at);
            tasks
                .last_mut()
                .expect("a task begun")
                .push((i, j, at..at + n));
            (at, filled) = (at + n, filled + n);
        }
    }
    // Every task's statistics in order: every road's runs, one road after the other.
    let stats: Vec<VehicleStats> = tasks
        .par_iter()
        .flat_map_iter(|t| {
            let sims: Vec<VehicleSim> = t
                .iter()
                .map(|(i, j, r)| sim_of(s, &runs[r.clone()], *i, s.seeds[*j]))
                .collect();
            let out = VehicleSim::stats_packed(&sims);
            let n = out.len() as u64;
            progress(done.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n);
            out
        })
        .collect();
    debug_assert_eq!(stats.len(), roads.len() * runs.len());
    let per_road: Vec<&[VehicleStats]> = stats.chunks(runs.len()).collect();
    (0..designs.len())
        .map(|p| {
            roads
                .iter()
                .enumerate()
                .map(|(k, &(i, j))| {
                    let st = per_road[k];
                    cell_of(
                        s.speeds_kmh[i],
                        s.seeds[j],
                        PerLoad::new(st[2 * p], st[2 * p + 1]),
                    )
                })
                .collect()
        })
        .collect()
}

/// Runs the design at every speed, seed and load (on the current rayon pool), and decides
/// the result; with `trace`, the time series of the cells it keeps, speed-major then seed,
/// beside it (the statistics are the same bits). `progress` is told the runs done so far.
pub fn evaluate(
    s: &VehicleScenario,
    progress: &(dyn Fn(u64) + Sync),
    trace: Option<TraceOptions>,
) -> Result<(VehicleOutcome, Vec<CellTraces>), crate::sim::SimError> {
    evaluate_known(
        s,
        progress,
        trace,
        &std::sync::atomic::AtomicU64::new(0),
        None,
        None,
    )
}

/// [`evaluate`], counting its runs on from `done`; without `trace`, the cells `known` (this
/// design's, simulated already, e.g. a sweep's choice: the same bits, whichever batch ran
/// them) are judged instead of run again. With `damage_reference` (the initial selection's
/// cells) each axle's damage is measured against it.
pub fn evaluate_known(
    s: &VehicleScenario,
    progress: &(dyn Fn(u64) + Sync),
    trace: Option<TraceOptions>,
    done: &std::sync::atomic::AtomicU64,
    known: Option<&[VehicleCell]>,
    damage_reference: Option<&[VehicleCell]>,
) -> Result<(VehicleOutcome, Vec<CellTraces>), crate::sim::SimError> {
    check(s)?;
    let known = known.filter(|k| trace.is_none() && k.len() == s.speeds_kmh.len() * s.seeds.len());
    let items: Vec<(usize, usize, u64)> = (0..s.speeds_kmh.len())
        .flat_map(|i| {
            s.seeds
                .iter()
                .enumerate()
                .map(move |(j, &seed)| (i, j, seed))
        })
        .collect();
    let runs = Load::BOTH.map(|load| VehicleRun {
        designs: s.designs,
        load,
    });
    let evaluated: Vec<(VehicleCell, Option<CellTraces>)> = items
        .par_iter()
        .enumerate()
        .map(|(k, &(i, j, seed))| {
            if let Some(cells) = known {
                let n = done.fetch_add(2, std::sync::atomic::Ordering::Relaxed) + 2;
                progress(n);
                return (cells[k].clone(), None);
            }
            let speed_kmh = s.speeds_kmh[i];
            let sim = sim_of(s, &runs, i, seed);
            let (stats, traces) = match trace.filter(|o| keeps_traces(s, o, j)) {
                Some(o) => {
                    let mut trace = VehicleTraceBlock::default();
                    let stats = sim
                        .traced(o.decimate, |b| {
                            trace.append(b);
                            Ok(())
                        })
                        .expect("collecting traces cannot fail");
                    let t = CellTraces {
                        speed_kmh,
                        seed,
                        trace,
                    };
                    (stats, Some(t))
                }
                None => (sim.stats(), None),
            };
            let n = done.fetch_add(2, std::sync::atomic::Ordering::Relaxed) + 2;
            progress(n);
            (
                cell_of(speed_kmh, seed, PerLoad::new(stats[0], stats[1])),
                traces,
            )
        })
        .collect();
    let (cells, traces): (Vec<VehicleCell>, Vec<Option<CellTraces>>) =
        evaluated.into_iter().unzip();
    let outcome = outcome_of(s, cells, damage_reference, figures_both(s));
    Ok((outcome, traces.into_iter().flatten().collect()))
}

/// The design's outcome from its `cells` (speed-major, then seed), not yet judged: each axle's
/// damage against `damage_reference` (the initial selection's cells), every cell judged, the
/// binding limit, with the design's linear figures `loads`.
pub fn outcome_of(
    s: &VehicleScenario,
    mut cells: Vec<VehicleCell>,
    damage_reference: Option<&[VehicleCell]>,
    loads: [LoadFigures; 2],
) -> VehicleOutcome {
    let limits = VehicleLimit::of(s);
    // Without a reference (a design alone) the relative damage stays unknown, and the
    // share-weighted damage is the design's own.
    let reference = damage_reference.map_or_else(Default::default, |r| damage_reference_of(s, r));
    compare_damage(s, &mut cells, &reference);
    let mut binding: Option<(VehicleLimit, f64, u64, f64)> = None;
    for c in &mut cells {
        judge(s, &limits, c);
        for (l, m) in limits.iter().zip(&c.margins) {
            if binding.is_none_or(|b| *m < b.3) {
                binding = Some((*l, c.speed_kmh, c.seed, *m));
            }
        }
    }
    VehicleOutcome {
        feasible: cells.iter().all(|c| c.feasible),
        limits,
        cells,
        binding,
        loads,
    }
}
