//! A two-axle design evaluated (docs/model.md §10.5): the design of both axles run at every
//! speed, seed and load, each run's axles judged by the quarter car's limits with that axle's
//! travel, the seat by its cap, and the frequency domain of each load (modes, Olley's figures,
//! stationary RMS by quadrature). The one place the two-axle result is decided.

use rayon::prelude::*;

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
    Body, PitchPlane, StationaryVehicle, VehicleMode, stationary_vehicle_on,
};
use crate::vehicle::{Axle, Load, PerLoad, partial_damping_ratio, partial_frequency_hz};

/// A requirement of the two-axle vehicle: the quarter car's limits per axle, and the seat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "limit", content = "axle")]
pub enum VehicleLimit {
    /// Index4 < 0 on the axle: it must not top out when empty.
    TopOut(Axle),
    /// Index5 > −travel of the axle: it must not reach its bump stop when full.
    BumpStop(Axle),
    /// The axle's Index3 below `limits.tire_load_coefficient`.
    TireLoad(Axle),
    /// The axle's peak bump-stop force, either load, below `limits.bump_stop_force_n`.
    BumpStopForce(Axle),
    /// The axle's time off the ground, either load, below `limits.time_off_ground_s`.
    TimeOffGround(Axle),
    /// The seat's a_w, empty and full, below `limits.seat_weighted_rms_m_s2`.
    SeatComfort,
}

impl VehicleLimit {
    /// In words, naming the axle: `Index5 > -travel (bump stop, rear, full)`.
    pub fn describe(self) -> String {
        match self {
            VehicleLimit::TopOut(a) => format!("Index4 < 0 (tops out, {}, empty)", a.as_str()),
            VehicleLimit::BumpStop(a) => {
                format!("Index5 > -travel (bump stop, {}, full)", a.as_str())
            }
            VehicleLimit::TireLoad(a) => format!("Index3 < tire load cap ({})", a.as_str()),
            VehicleLimit::BumpStopForce(a) => {
                format!("peak bump-stop force < cap ({}, either load)", a.as_str())
            }
            VehicleLimit::TimeOffGround(a) => {
                format!("time off the ground < cap ({}, either load)", a.as_str())
            }
            VehicleLimit::SeatComfort => "seat a_w < cap (either load)".into(),
        }
    }

    /// The limits a scenario checks, in margin order.
    pub fn of(s: &VehicleScenario) -> Vec<VehicleLimit> {
        let mut out = Vec::new();
        for a in Axle::ALL {
            out.push(VehicleLimit::TopOut(a));
            out.push(VehicleLimit::BumpStop(a));
            if s.limits.tire_load_cap.is_some() {
                out.push(VehicleLimit::TireLoad(a));
            }
            if s.limits.bump_stop_force_cap.is_some()
                && s.vehicle.axle(a).corner.bump_stop.is_some()
            {
                out.push(VehicleLimit::BumpStopForce(a));
            }
            if s.limits.time_off_ground_cap.is_some() {
                out.push(VehicleLimit::TimeOffGround(a));
            }
        }
        if s.limits.seat_weighted_rms_m_s2.is_some() {
            out.push(VehicleLimit::SeatComfort);
        }
        out
    }

    /// The normalised margin of a cell (> 0: met).
    fn margin(self, s: &VehicleScenario, c: &VehicleCell) -> f64 {
        if c.diverged {
            return f64::NEG_INFINITY;
        }
        let worst = |a: Axle, f: fn(&crate::sim::RunStats) -> f64| {
            let cell = c.axle(a);
            f(&cell.empty).max(f(&cell.full))
        };
        match self {
            VehicleLimit::TopOut(a) => -c.axle(a).indexes.index4 / s.vehicle.axle(a).travel_m,
            VehicleLimit::BumpStop(a) => {
                let t = s.vehicle.axle(a).travel_m;
                (c.axle(a).indexes.index5 + t) / t
            }
            VehicleLimit::TireLoad(a) => {
                let cap = s.limits.tire_load_cap.unwrap_or(f64::INFINITY);
                (cap - c.axle(a).indexes.index3) / cap
            }
            VehicleLimit::BumpStopForce(a) => {
                let cap = s.limits.bump_stop_force_cap.unwrap_or(f64::INFINITY);
                (cap - worst(a, |r| r.peak_bump_stop_force_n.unwrap_or(0.0))) / cap
            }
            VehicleLimit::TimeOffGround(a) => {
                let cap = s.limits.time_off_ground_cap.unwrap_or(f64::INFINITY);
                (cap - worst(a, |r| r.time_off_ground_s)) / cap
            }
            VehicleLimit::SeatComfort => {
                let cap = s.limits.seat_weighted_rms_m_s2.unwrap_or(f64::INFINITY);
                let aw = Load::BOTH.map(|l| c.stats[l].seat.map_or(0.0, |x| x.weighted_rms_m_s2));
                (cap - aw[0].max(aw[1])) / cap
            }
        }
    }
}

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

/// The linear figures of the design at `load`.
pub fn figures(s: &VehicleScenario, load: Load) -> LoadFigures {
    let plane = PitchPlane::new(&s.vehicle, &s.designs, load);
    let body = s.vehicle.body(load);
    let partial = Axle::ALL.map(|a| {
        let cv = s.vehicle.corner_vehicle(a);
        let ms = cv.sprung_mass_kg(load);
        let d = s.designs.get(a);
        let k = cv.stiffness_at(d.stiffness_n_per_m, load);
        (
            partial_frequency_hz(k, ms),
            partial_damping_ratio(d.equivalent_damping_ns_per_m(), k, ms),
        )
    });
    LoadFigures {
        load,
        body,
        dynamic_index: body.dynamic_index(s.vehicle.wheelbase_m),
        partial_frequency_hz: partial.map(|p| p.0),
        partial_damping_ratio: partial.map(|p| p.1),
        frequency_ratio: partial[1].0 / partial[0].0,
        modes: plane.modes(),
        // Each speed's quadrature on its own thread (the same values in the same order).
        stationary: s
            .speeds_kmh
            .par_iter()
            .map(|&v| {
                let v = Speed::from_kmh(v).m_s();
                stationary_vehicle_on(
                    &s.road,
                    &plane,
                    s.vehicle.delay_s(v),
                    v,
                    &wk_magnitude_analog,
                )
            })
            .collect(),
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
fn keeps_traces(s: &VehicleScenario, o: &TraceOptions, seed_index: usize) -> bool {
    o.all_seeds || s.seeds.len() <= SELECTED_TRACES_MAX_SEEDS || seed_index == 0
}

/// Runs the design at every speed, seed and load (on the current rayon pool), and decides
/// the result; with `trace`, the time series of the cells it keeps, speed-major then seed,
/// beside it (the statistics are the same bits). `progress` is told the runs done so far.
pub fn evaluate(
    s: &VehicleScenario,
    progress: &(dyn Fn(u64) + Sync),
    trace: Option<TraceOptions>,
) -> Result<(VehicleOutcome, Vec<CellTraces>), crate::sim::SimError> {
    check(s)?;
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
    let done = std::sync::atomic::AtomicU64::new(0);
    let limits = VehicleLimit::of(s);
    let evaluated: Vec<(VehicleCell, Option<CellTraces>)> = items
        .par_iter()
        .map(|&(i, j, seed)| {
            let speed_kmh = s.speeds_kmh[i];
            let v = Speed::from_kmh(speed_kmh).m_s();
            let sim = VehicleSim::new(&s.vehicle, &runs, &s.sim_at(i)).road(&s.road, v, seed);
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
            let stats = PerLoad::new(stats[0], stats[1]);
            let axles = Axle::ALL.map(|a| {
                let (e, f) = (*stats.empty.axle(a), *stats.full.axle(a));
                Cell {
                    axle: Some(a),
                    ..Cell::with_indexes(
                        speed_kmh,
                        seed,
                        e,
                        f,
                        Indexes::new(&e, &f),
                        stats.empty.diverged || stats.full.diverged,
                    )
                }
            });
            let cell = VehicleCell {
                speed_kmh,
                seed,
                diverged: stats.empty.diverged || stats.full.diverged,
                stats,
                axles,
                margins: Vec::new(),
                feasible: false,
            };
            (cell, traces)
        })
        .collect();
    let (mut cells, traces): (Vec<VehicleCell>, Vec<Option<CellTraces>>) =
        evaluated.into_iter().unzip();
    let mut binding: Option<(VehicleLimit, f64, u64, f64)> = None;
    for c in &mut cells {
        c.margins = limits.iter().map(|l| l.margin(s, c)).collect();
        c.feasible = c.margins.iter().all(|m| *m > 0.0);
        for a in 0..2 {
            c.axles[a].margins = c.margins.clone();
            c.axles[a].feasible = c.feasible;
        }
        for (l, m) in limits.iter().zip(&c.margins) {
            if binding.is_none_or(|b| *m < b.3) {
                binding = Some((*l, c.speed_kmh, c.seed, *m));
            }
        }
    }
    let outcome = VehicleOutcome {
        feasible: cells.iter().all(|c| c.feasible),
        limits,
        cells,
        binding,
        loads: {
            let (e, f) = rayon::join(|| figures(s, Load::Empty), || figures(s, Load::Full));
            [e, f]
        },
    };
    Ok((outcome, traces.into_iter().flatten().collect()))
}
