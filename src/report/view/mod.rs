//! The report's view: what `report` says in every format, built once from the scenario and
//! the result model ([`crate::method::outcome`]) by [`build`], in the units it is shown in.
//! Every renderer (text, markdown, json, html) reads only this. Its serde form is the
//! `report --format json` contract; what only the page's figures draw is `#[serde(skip)]`.
//!
//! Numbers a person reads go in numeric order: speeds, seeds, and the cells of a point by
//! speed, then seed, whatever order the scenario lists them in.

pub mod cell;
pub mod corner;
pub mod figures;
pub mod map;
pub mod road;
pub mod spectra;

pub use cell::ChosenCell;
pub use corner::{CornerReport, VehicleReport};
pub use figures::{CellIndexes, SweepPoint, TransmissibilityReport, Which};
pub use map::{MapPoint, MapReport, map_report};
pub use road::RoadReport;

use serde::Serialize;

use crate::damage::Signal;
use crate::method::outcome::{
    Cell, EdgeSpread, Frequency, Limit, Outcome, Range, StageResult, describe_diverged,
};
use crate::method::plan::Stage;
use crate::scenario::Scenario;
use crate::vehicle::{FrequencySummary, PerLoad};

#[derive(Debug, Clone, Serialize)]
pub struct Freq {
    pub partial_frequency_hz: f64,
    pub partial_damping_ratio: f64,
    pub body_frequency_hz: f64,
    pub body_damping_ratio: f64,
    pub body_overdamped: bool,
    pub wheel_hop_frequency_hz: f64,
    pub wheel_hop_damping_ratio: f64,
    pub wheel_hop_overdamped: bool,
}

impl From<&FrequencySummary> for Freq {
    fn from(f: &FrequencySummary) -> Self {
        Self {
            partial_frequency_hz: f.partial_frequency_hz,
            partial_damping_ratio: f.partial_damping_ratio,
            body_frequency_hz: f.modes.body.frequency_hz,
            body_damping_ratio: f.modes.body.damping_ratio,
            body_overdamped: f.modes.body.overdamped,
            wheel_hop_frequency_hz: f.modes.wheel_hop.frequency_hz,
            wheel_hop_damping_ratio: f.modes.wheel_hop.damping_ratio,
            wheel_hop_overdamped: f.modes.wheel_hop.overdamped,
        }
    }
}

/// A design's frequency-domain summary per load (JSON: `{"empty": …, "full": …}`).
pub type LoadFreq = PerLoad<Freq>;

fn load_freq(f: &Frequency) -> LoadFreq {
    PerLoad::from_fn(|l| Freq::from(f.load(l)))
}

#[derive(Debug, Clone, Serialize)]
pub struct Initial {
    pub stiffness_n_per_mm: f64,
    pub damping_ns_per_mm: f64,
    pub full_load_frequency_hz: f64,
    pub damping_ratio: f64,
    pub frequency: LoadFreq,
    /// With a measured part: the ratio the stages start at (the damper's own, else 1) and
    /// which of `k0`, `c0` are the parts as given rather than the formulas.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured: Option<InitialMeasured>,
}

impl Initial {
    /// The `[initial]` targets the initial selection comes from, in words: a measured part
    /// is taken as given, so its target is left out (the frequency table gives what it has).
    /// The frequency goes only with both parts measured: with the spring alone, `c0` is still
    /// the formula's, from the target frequency's `k0` (as the two-axle report says).
    fn targets(&self) -> Vec<String> {
        let (spring, damper) = self
            .measured
            .as_ref()
            .map_or((false, false), |m| (m.spring, m.damper));
        let mut t = Vec::new();
        if !(spring && damper) {
            t.push(format!("full-load {:.2} Hz", self.full_load_frequency_hz));
        }
        if !damper {
            t.push(format!("ζ = {:.4}", self.damping_ratio));
        }
        t
    }

    /// [`Initial::targets`] joined by `sep` between `before` and `after`; nothing without
    /// a target.
    pub fn targets_phrase(&self, before: &str, sep: &str, after: &str) -> String {
        match self.targets().as_slice() {
            [] => String::new(),
            t => format!("{before}{}{after}", t.join(sep)),
        }
    }
}

/// Which of the initial selection is the measured parts as given (scale 1).
#[derive(Debug, Clone, Serialize)]
pub struct InitialMeasured {
    pub spring: bool,
    pub damper: bool,
    pub ratio: f64,
}

impl InitialMeasured {
    pub fn line(&self) -> String {
        let mut l = Vec::new();
        if self.spring {
            l.push("k0 is the measured spring's nominal rate".to_owned());
        }
        if self.spring && !self.damper {
            l.push("c0 is still the formula's, from the target frequency's k0".to_owned());
        }
        if self.damper {
            l.push(format!(
                "c0 is the measured damper's geometric-mean coefficient at its rating velocity, and the stages start at its ratio {:.3}",
                self.ratio
            ));
        }
        format!("{} (the parts as given, scale 1)", l.join("; "))
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct StageReport {
    pub stage: Stage,
    /// The swept quantity.
    pub parameter: &'static str,
    pub unit: &'static str,
    pub grid: Vec<f64>,
    pub coefficients: Vec<f64>,
    pub feasible_ranges: Vec<[f64; 2]>,
    /// Limit binding at each range's low and high edge (null: the grid's end).
    pub range_limits: Vec<[Option<Limit>; 2]>,
    /// Per seed, in numeric order (JSON: an object keyed by the seed).
    #[serde(serialize_with = "super::json::per_seed")]
    pub feasible_ranges_per_seed: Vec<(u64, Vec<[f64; 2]>)>,
    pub any_feasible: bool,
    /// When nothing is feasible: the limit that binds at the least-violating point.
    pub binding_limit: Option<Limit>,
    pub start: f64,
    pub chosen: f64,
    pub chosen_point: usize,
    pub chosen_indexes: Vec<ChosenCell>,
    /// With `[damage]`, per grid point: its worst pseudo-damage ratio to the initial
    /// selection's over speeds, seeds, loads and forces (what `limits.relative_damage` caps).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub relative_damage: Vec<Option<f64>>,
    /// Runs that diverged (NaN or inf): their points count as infeasible.
    pub diverged: Vec<String>,
    /// With several seeds: per feasible range, each edge's min, median and max over the
    /// seeds' own ranges.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub edge_spread: Vec<EdgeSpread>,
    /// Per point: the share of seeds meeting every limit (at its worst speed); only when a
    /// share below 1 is accepted or there are several seeds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed_share: Option<Vec<f64>>,
    /// What the stage holds while it sweeps, in words (from its first point's design).
    #[serde(skip)]
    pub held: String,
    /// Every point, as the figures draw it.
    #[serde(skip)]
    pub points: Vec<SweepPoint>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Design {
    pub stiffness_n_per_mm: f64,
    pub tension_damping_ns_per_mm: f64,
    pub compression_damping_ns_per_mm: f64,
    pub ratio: f64,
    pub frequency: LoadFreq,
    /// With a measured part: the design as the engineer orders it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub as_ordered: Option<corner::AsOrdered>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub scenario: String,
    pub description: String,
    pub travel_limit_mm: f64,
    /// In numeric order.
    pub speeds_kmh: Vec<f64>,
    /// In numeric order.
    pub seeds: Vec<u64>,
    /// The tire's contact length when the road is enveloped over it (docs/model.md §3.5),
    /// present only then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire_contact_length_m: Option<f64>,
    pub initial: Initial,
    pub stages: Vec<StageReport>,
    /// Present only with a `[map]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapReport>,
    pub design: Design,
    /// Present only when the scenario has elements beyond the paper's model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub corner: Option<CornerReport>,
    /// Present only on a measured (profile) road: what the road is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub road: Option<RoadReport>,
    /// Present only with `[damage]`: what is counted, and the cap on it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damage: Option<DamageReport>,
    /// The stages start from the initial selection (not from one given design).
    #[serde(skip)]
    pub from_initial: bool,
    #[serde(skip)]
    pub vehicle: VehicleReport,
    /// The cap on Index3, when set.
    #[serde(skip)]
    pub tire_load_cap: Option<f64>,
    /// The recorded runs' load spectra, when the folder has them (the page's exceedance
    /// diagrams).
    #[serde(skip)]
    pub spectra: Option<spectra::SpectraReport>,
    /// Per index (Index1–7): the bound a limit sets on it, in table units, as drawn.
    #[serde(skip)]
    pub index_bounds: [Option<f64>; 7],
    /// The chosen (and the initial) design's transmissibility.
    #[serde(skip)]
    pub transmissibility: TransmissibilityReport,
}

/// What pseudo-damage is not, in every report that gives it (docs/model.md §11).
pub const NOT_A_LIFE: &str = "Pseudo-damage compares designs; it is not a life, which needs the part's own S–N curve and its stress per force";

/// `[damage]` as the report states it (docs/model.md §11).
#[derive(Debug, Clone, Serialize)]
pub struct DamageReport {
    /// The S–N slope `m`.
    pub exponent: f64,
    /// The forces counted: `suspension_force`, `tire_force`.
    pub signals: Vec<&'static str>,
    /// `limits.relative_damage`, when set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_damage_cap: Option<f64>,
    /// `damage.speed_shares`, when set: per speed of the run, in the scenario's order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_shares: Option<Vec<[f64; 2]>>,
}

impl DamageReport {
    fn of(scenario: &Scenario) -> Option<Self> {
        Self::from(
            scenario.damage.as_ref()?,
            scenario.relative_damage_cap,
            &scenario.speeds_kmh,
        )
    }

    /// `[damage]` with its cap, at the run's speeds: of either layout.
    pub fn from(
        d: &crate::scenario::Damage,
        relative_damage_cap: Option<f64>,
        speeds_kmh: &[f64],
    ) -> Option<Self> {
        let counted = [
            (d.suspension_force, Signal::SuspensionForce),
            (d.tire_force, Signal::TireForce),
        ];
        Some(Self {
            exponent: d.exponent,
            signals: counted
                .iter()
                .filter(|s| s.0)
                .map(|s| s.1.as_str())
                .collect(),
            relative_damage_cap,
            speed_shares: d
                .speed_shares
                .as_ref()
                .map(|w| speeds_kmh.iter().zip(w).map(|(&v, &w)| [v, w]).collect()),
        })
    }

    /// The line every renderer shows.
    pub fn line(&self) -> String {
        let shares = self.speed_shares.as_ref().map_or(String::new(), |w| {
            let w: Vec<String> = w.iter().map(|[v, w]| format!("{w} at {v} km/h")).collect();
            format!("; distance shares {}", w.join(", "))
        });
        let compared = if self.speed_shares.is_some() {
            "share-weighted pseudo-damage per km"
        } else {
            "pseudo-damage per km"
        };
        let cap = self.relative_damage_cap.map_or(String::new(), |c| {
            format!("; limit: {compared} < {c} × the initial selection's, either load, each force")
        });
        format!(
            "rainflow cycles of {} counted on every step, pseudo-damage Σ n·(ΔF/1 kN)^m with m = {}{shares}{cap}",
            self.signals.join(" and ").replace('_', " "),
            self.exponent
        )
    }
}

fn pairs(r: &[Range]) -> Vec<[f64; 2]> {
    r.iter().map(|r| [r.low, r.high]).collect()
}

/// Speeds in numeric order.
fn numeric_speeds(scenario: &Scenario) -> Vec<f64> {
    let mut v = scenario.speeds_kmh.clone();
    v.sort_by(f64::total_cmp);
    v
}

/// Seeds in numeric order.
fn numeric_seeds(scenario: &Scenario) -> Vec<u64> {
    let mut v = scenario.seeds.clone();
    v.sort_unstable();
    v
}

/// A point's cells by speed, then seed, in numeric order.
fn numeric_cells(cells: &[Cell]) -> Vec<&Cell> {
    let mut v: Vec<&Cell> = cells.iter().collect();
    v.sort_by(|a, b| {
        a.speed_kmh
            .total_cmp(&b.speed_kmh)
            .then(a.seed.cmp(&b.seed))
    });
    v
}

/// The report of an outcome: what every renderer draws.
pub fn build(scenario: &Scenario, outcome: &Outcome) -> Report {
    let stages = &outcome.stages;
    let init = scenario.initial.design();
    let design = outcome.design;
    let from_initial = stages.first().is_some_and(|st| st.stage != Stage::Design);
    Report {
        scenario: scenario.name.clone(),
        description: scenario.description.clone(),
        travel_limit_mm: scenario.travel_limit_m * 1e3,
        speeds_kmh: numeric_speeds(scenario),
        seeds: numeric_seeds(scenario),
        // A profile names its contact length with the road (its moving average, not the envelope).
        tire_contact_length_m: (scenario.road.contact_length_m > 0.0
            && !matches!(scenario.road.kind, crate::road::RoadKind::Profile(_)))
        .then_some(scenario.road.contact_length_m),
        initial: Initial {
            stiffness_n_per_mm: init.stiffness_n_per_m / 1e3,
            damping_ns_per_mm: scenario.initial.damping_ns_per_m / 1e3,
            full_load_frequency_hz: scenario.initial.full_load_frequency_hz,
            damping_ratio: scenario.initial.damping_ratio,
            frequency: load_freq(&Frequency::of(scenario, &init)),
            measured: (scenario.initial.spring_measured || scenario.initial.damper_measured)
                .then_some(InitialMeasured {
                    spring: scenario.initial.spring_measured,
                    damper: scenario.initial.damper_measured,
                    ratio: scenario.initial.ratio,
                }),
        },
        map: stages
            .iter()
            .find(|st| st.stage == Stage::Map)
            .map(|st| map_report(scenario, st)),
        stages: stages
            .iter()
            .filter(|st| st.stage != Stage::Map)
            .map(|st| stage_report(scenario, st))
            .collect(),
        design: Design {
            stiffness_n_per_mm: design.stiffness_n_per_m / 1e3,
            tension_damping_ns_per_mm: design.tension_damping_ns_per_m / 1e3,
            compression_damping_ns_per_mm: design.compression_damping_ns_per_m / 1e3,
            ratio: design.ratio(),
            frequency: load_freq(outcome.design_stage().chosen_point().frequency()),
            as_ordered: corner::AsOrdered::of(&scenario.vehicle, &design),
        },
        corner: corner::corner_report(scenario),
        road: road::road_report(scenario),
        damage: DamageReport::of(scenario),
        from_initial,
        vehicle: VehicleReport::of(&scenario.vehicle),
        tire_load_cap: scenario.tire_load_cap,
        spectra: None,
        index_bounds: figures::index_bounds(scenario),
        transmissibility: figures::transmissibility(
            scenario,
            &design,
            from_initial.then_some(&init),
        ),
    }
}

fn stage_report(scenario: &Scenario, st: &StageResult) -> StageReport {
    let p = st.chosen_point();
    let paper = scenario.vehicle.corner.is_paper();
    let mut per_seed: Vec<(u64, Vec<[f64; 2]>)> = st
        .ranges_per_seed
        .iter()
        .map(|(s, r)| (*s, pairs(r)))
        .collect();
    per_seed.sort_by_key(|(s, _)| *s);
    let mut diverged: Vec<_> = st.diverged().collect();
    diverged.sort_by(|(p, a), (q, b)| {
        (p.index.cmp(&q.index))
            .then(a.speed_kmh.total_cmp(&b.speed_kmh))
            .then(a.seed.cmp(&b.seed))
    });
    StageReport {
        stage: st.stage,
        parameter: st.stage.parameter(),
        unit: st.stage.unit(),
        grid: st.points.iter().map(|p| p.value).collect(),
        coefficients: st.points.iter().map(|p| p.coefficient).collect(),
        feasible_ranges: pairs(&st.ranges),
        range_limits: st
            .ranges
            .iter()
            .map(|r| [r.low_limit, r.high_limit])
            .collect(),
        feasible_ranges_per_seed: per_seed,
        any_feasible: st.any_feasible,
        binding_limit: st.binding,
        start: st.start_point().value,
        chosen: p.value,
        chosen_point: p.index,
        chosen_indexes: numeric_cells(&p.cells)
            .into_iter()
            .map(|c| ChosenCell::of(c, paper))
            .collect(),
        diverged: diverged
            .into_iter()
            .map(|(p, c)| describe_diverged(st.stage, p, c))
            .collect(),
        edge_spread: st.edge_spread.clone(),
        seed_share: (scenario.seeds.len() > 1).then(|| st.points.iter().map(|p| p.share).collect()),
        relative_damage: if st.points.iter().any(|p| p.relative_damage().is_some()) {
            st.points.iter().map(|p| p.relative_damage()).collect()
        } else {
            Vec::new()
        },
        held: held(st),
        points: st.points.iter().map(SweepPoint::of).collect(),
    }
}

/// What a stage holds while it sweeps, from its first point's design.
fn held(st: &StageResult) -> String {
    let Some(p0) = st.points.first().map(|p| &p.suspension) else {
        return String::new();
    };
    match st.stage {
        Stage::Stiffness => format!("damping fixed at {}", p0.damping_words()),
        Stage::Damping if p0.ratio() != 1.0 => format!(
            "stiffness fixed at {:.1} N/mm, ratio {:.3}",
            p0.stiffness_n_per_m / 1e3,
            p0.ratio()
        ),
        Stage::Damping => format!(
            "stiffness fixed at {:.1} N/mm, symmetric damping",
            p0.stiffness_n_per_m / 1e3
        ),
        Stage::Ratio => format!(
            "stiffness fixed at {:.1} N/mm, damping at {:.2} N·s/mm (geometric mean of tension and compression)",
            p0.stiffness_n_per_m / 1e3,
            p0.mean_damping_ns_per_m() / 1e3
        ),
        Stage::Design | Stage::Map => format!(
            "tension damping {:.2} N·s/mm, compression damping {:.2} N·s/mm",
            p0.tension_damping_ns_per_m / 1e3,
            p0.compression_damping_ns_per_m / 1e3
        ),
    }
}
