//! The report model: what `report` prints in every format and what the Rerun summary and
//! the HTML page show, built from the result model alone. Its serde form is the
//! `report --format json` contract.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::method::outcome::{
    EdgeSpread, Frequency, Limit, Outcome, Point, Range, StageResult, describe_diverged,
};
use crate::method::plan::Stage;
use crate::scenario::Scenario;
use crate::sim::comfort::comfort_band;
use crate::vehicle::{FrequencySummary, Load, Suspension};

/// Most seeds drawn as one curve each in the sweeps; with more, the figures draw per speed
/// the band between the seeds' min and max and their median.
pub const SEED_CURVES: usize = 5;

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

impl From<FrequencySummary> for Freq {
    fn from(f: FrequencySummary) -> Self {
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

#[derive(Debug, Clone, Serialize)]
pub struct LoadFreq {
    pub empty: Freq,
    pub full: Freq,
}

impl From<&Frequency> for LoadFreq {
    fn from(f: &Frequency) -> Self {
        LoadFreq {
            empty: Freq::from(*f.load(Load::Empty)),
            full: Freq::from(*f.load(Load::Full)),
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Initial {
    pub stiffness_n_per_mm: f64,
    pub damping_ns_per_mm: f64,
    pub full_load_frequency_hz: f64,
    pub damping_ratio: f64,
    pub frequency: LoadFreq,
}

#[derive(Debug, Clone, Serialize)]
pub struct ChosenCell {
    pub speed_kmh: f64,
    pub seed: u64,
    pub index1: Option<f64>,
    pub index2: Option<f64>,
    pub index3: Option<f64>,
    pub index4: Option<f64>,
    pub index5: Option<f64>,
    pub index6: Option<f64>,
    pub index7: Option<f64>,
    pub feasible: bool,
    /// ISO 2631-1 Wk-weighted RMS acceleration and its comfort band, empty and full.
    pub weighted_rms_empty_m_s2: Option<f64>,
    pub weighted_rms_full_m_s2: Option<f64>,
    pub comfort_empty: Option<&'static str>,
    pub comfort_full: Option<&'static str>,
    pub peak_tire_load_coefficient_empty: Option<f64>,
    pub time_off_ground_empty_s: Option<f64>,
    /// The corner's elements (docs/model.md §8): present only when the scenario has them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_off_ground_full_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bump_stop_contact_empty_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bump_stop_contact_full_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_bump_stop_force_empty_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_bump_stop_force_full_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rebound_stop_contact_empty_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rebound_stop_contact_full_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_rebound_stop_force_empty_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_rebound_stop_force_full_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_tire_force_empty_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_tire_force_full_n: Option<f64>,
}

/// A stop as the report states it.
#[derive(Debug, Clone, Serialize)]
pub struct StopReport {
    pub clearance_mm: f64,
    /// `[penetration mm, force N]`.
    pub force_n: Vec<[f64; 2]>,
}

/// The corner's elements beyond the paper's model (docs/model.md §8).
#[derive(Debug, Clone, Serialize)]
pub struct CornerReport {
    pub lift_off: bool,
    pub bump_stop: Option<StopReport>,
    pub rebound_stop: Option<StopReport>,
    /// Tension knee, compression knee (m/s), slope after the knee (–).
    pub damper_knees_m_s: Option<[f64; 2]>,
    pub damper_slope_after_knee: Option<f64>,
    pub spring: &'static str,
    /// Caps of the optional limits, when set.
    pub bump_stop_force_cap_n: Option<f64>,
    pub time_off_ground_cap_s: Option<f64>,
    /// What the frequency-domain values mean on this corner.
    pub frequency_domain: &'static str,
}

impl CornerReport {
    /// The corner as (label, value) lines, as every renderer shows it.
    pub fn lines(&self) -> Vec<(&'static str, String)> {
        let stop = |s: &Option<StopReport>| {
            s.as_ref().map_or("none".to_string(), |s| {
                let t: Vec<String> = s
                    .force_n
                    .iter()
                    .map(|p| format!("{} mm {} N", p[0], p[1]))
                    .collect();
                format!("clearance {} mm, {}", s.clearance_mm, t.join(", "))
            })
        };
        let damper = match (self.damper_knees_m_s, self.damper_slope_after_knee) {
            (Some(k), Some(s)) => format!(
                "blow-off, knees {} m/s tension, {} m/s compression, slope after the knee {s}",
                k[0], k[1]
            ),
            _ => "linear in each direction".into(),
        };
        let mut l = vec![
            (
                "tire lift-off",
                if self.lift_off {
                    "yes"
                } else {
                    "no (linear tire)"
                }
                .to_string(),
            ),
            ("bump stop", stop(&self.bump_stop)),
            ("rebound stop", stop(&self.rebound_stop)),
            ("damper", damper),
            ("spring", self.spring.to_string()),
        ];
        if let Some(cap) = self.bump_stop_force_cap_n {
            l.push(("limit", format!("peak bump-stop force < {cap} N")));
        }
        if let Some(cap) = self.time_off_ground_cap_s {
            l.push(("limit", format!("time off the ground < {cap} s")));
        }
        l.push(("frequency domain", self.frequency_domain.to_string()));
        l
    }
}

/// The statement on the frequency domain of a corner with elements.
pub const FREQUENCY_DOMAIN_NOTE: &str = "partial and modal frequencies, damping ratios, the Lyapunov estimate and the transmissibility are the linearisation about static equilibrium (stops out of contact, tire on the ground, damper below its knee); with a levelled spring each load has its own stiffness";

impl ChosenCell {
    /// Index1–7 as the tables print them (4 decimals for the accelerations and Index3, 2 for
    /// the millimetres), `null` where a value is missing.
    pub fn index_texts(&self, null: &str) -> [String; 7] {
        let v = [
            self.index1,
            self.index2,
            self.index3,
            self.index4,
            self.index5,
            self.index6,
            self.index7,
        ];
        std::array::from_fn(|i| {
            v[i].map_or(null.to_string(), |x| {
                if i < 3 {
                    format!("{x:.4}")
                } else {
                    format!("{x:.2}")
                }
            })
        })
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct StageReport {
    pub stage: &'static str,
    /// The swept quantity.
    pub parameter: &'static str,
    pub unit: &'static str,
    pub grid: Vec<f64>,
    pub coefficients: Vec<f64>,
    pub feasible_ranges: Vec<[f64; 2]>,
    /// Limit binding at each range's low and high edge (null: the grid's end).
    pub range_limits: Vec<[Option<Limit>; 2]>,
    pub feasible_ranges_per_seed: BTreeMap<String, Vec<[f64; 2]>>,
    pub any_feasible: bool,
    /// When nothing is feasible: the limit that binds at the least-violating point.
    pub binding_limit: Option<Limit>,
    pub start: f64,
    pub chosen: f64,
    pub chosen_point: usize,
    pub chosen_indexes: Vec<ChosenCell>,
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
}

/// One point of a map as the report gives it.
#[derive(Debug, Clone, Serialize)]
pub struct MapPoint {
    pub x: f64,
    pub y: f64,
    pub stiffness_n_per_mm: f64,
    pub tension_damping_ns_per_mm: f64,
    pub compression_damping_ns_per_mm: f64,
    pub ratio: f64,
    pub feasible: bool,
    /// Share of the seeds meeting every limit, at the worst speed.
    pub seed_share: f64,
    pub objective: f64,
    /// Mean of normalised Index1 and Index2.
    pub ride_comfort: f64,
    /// Normalised Index3.
    pub road_holding: f64,
}

/// One x of a map: its feasible y intervals and the limit at each edge (null: grid end).
#[derive(Debug, Clone, Serialize)]
pub struct MapColumn {
    pub x: f64,
    pub intervals: Vec<[f64; 2]>,
    pub limits: Vec<[Option<Limit>; 2]>,
}

/// A part of the feasible region's boundary: over `x_from`..`x_to`, its low (or high) y edge
/// is bound by `limit` (null: the grid's end).
#[derive(Debug, Clone, Serialize)]
pub struct BoundaryPart {
    pub edge: &'static str,
    pub x_from: f64,
    pub x_to: f64,
    pub limit: Option<Limit>,
}

/// The stages' path and choice on the map.
#[derive(Debug, Clone, Serialize)]
pub struct SequentialReport {
    /// (x, y) of the initial design and each stage's choice.
    pub path: Vec<[f64; 2]>,
    pub choice: [f64; 2],
    pub feasible: bool,
    /// Normalised by the map's reference point.
    pub objective: f64,
    /// (best − sequential) / sequential × 100: negative when the map's best is better.
    pub best_vs_sequential_percent: Option<f64>,
}

/// The design-space map (docs/model.md §9).
#[derive(Debug, Clone, Serialize)]
pub struct MapReport {
    pub x: &'static str,
    pub x_unit: &'static str,
    pub y: &'static str,
    pub y_unit: &'static str,
    /// The parameter not mapped and its value.
    pub fixed: &'static str,
    pub fixed_unit: &'static str,
    pub fixed_value: f64,
    pub x_values: Vec<f64>,
    pub y_values: Vec<f64>,
    /// Share of the seeds that must meet the limits at each speed.
    pub feasible_share_required: f64,
    /// Share of the grid's points that are feasible.
    pub feasible_fraction: f64,
    pub columns: Vec<MapColumn>,
    pub boundary: Vec<BoundaryPart>,
    /// The point the objective is normalised by (coefficients nearest 1, 1).
    pub reference: MapPoint,
    /// Feasible with the lowest objective (null: nothing feasible).
    pub best: Option<MapPoint>,
    /// When nothing is feasible: the least violating point and the limit binding there.
    pub least_violating: Option<MapPoint>,
    pub binding_limit: Option<Limit>,
    pub sequential: Option<SequentialReport>,
    /// Ride comfort against road holding among the feasible points, by ascending comfort.
    pub pareto_front: Vec<MapPoint>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Design {
    pub stiffness_n_per_mm: f64,
    pub tension_damping_ns_per_mm: f64,
    pub compression_damping_ns_per_mm: f64,
    pub ratio: f64,
    pub frequency: LoadFreq,
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub scenario: String,
    pub description: String,
    pub travel_limit_mm: f64,
    pub speeds_kmh: Vec<f64>,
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
}

/// A profile road: its file, ISO 8608 class and IRI (docs/model.md §3.6–3.7).
#[derive(Debug, Clone, Serialize)]
pub struct RoadReport {
    pub file: String,
    pub format: crate::road::file::Format,
    pub sha256: String,
    pub lateral_m: f64,
    pub contact_length_m: f64,
    pub length_m: f64,
    pub spacing_m: f64,
    pub rms_mm: f64,
    pub grade_percent: f64,
    /// ISO 8608 class with w = 2 (`None`: not resolved).
    pub class: Option<&'static str>,
    pub gd_n0_m3: Option<f64>,
    pub iri_m_per_km: Option<f64>,
    /// "ISO 8608 class D (Gd(n0) = ...), IRI 16.54 m/km".
    pub describe: String,
    /// A profile shorter than a run: it is repeated.
    pub notes: Vec<String>,
}

fn road_report(sc: &Scenario) -> Option<RoadReport> {
    let s = sc.road_summary.as_ref()?;
    let src = s.source.as_ref()?;
    let notes = sc
        .speeds_kmh
        .iter()
        .zip(sc.road_laps())
        .filter(|(_, laps)| *laps > 1.0 + 1e-9)
        .map(|(v, laps)| {
            format!(
                "at {v} km/h a run covers the {:.1} m profile {laps:.2} times: it is repeated",
                s.length_m
            )
        })
        .collect();
    Some(RoadReport {
        file: src.file.clone(),
        format: src.format,
        sha256: src.sha256.clone(),
        lateral_m: src.lateral_m,
        contact_length_m: s.contact_length_m,
        length_m: s.length_m,
        spacing_m: s.spacing_m,
        rms_mm: s.rms_mm,
        grade_percent: s.grade_percent,
        class: s.class.map(|c| c.as_str()),
        gd_n0_m3: s.gd_n0_m3,
        iri_m_per_km: s.iri_m_per_km,
        describe: s.describe(),
        notes,
    })
}

fn pairs(r: &[Range]) -> Vec<[f64; 2]> {
    r.iter().map(|r| [r.low, r.high]).collect()
}

/// The report of an outcome: what every renderer draws.
pub fn build(sc: &Scenario, outcome: &Outcome) -> Report {
    let stages = &outcome.stages;
    let init = Suspension::symmetric(sc.initial.stiffness_n_per_m, sc.initial.damping_ns_per_m);
    let last = outcome.design_stage();
    let design = outcome.design;
    let travel = sc.travel_limit_m * 1e3;
    Report {
        scenario: sc.name.clone(),
        description: sc.description.clone(),
        travel_limit_mm: travel,
        speeds_kmh: sc.speeds_kmh.clone(),
        seeds: sc.seeds.clone(),
        // A profile names its contact length with the road (its moving average, not the envelope).
        tire_contact_length_m: (sc.road.contact_length_m > 0.0
            && !matches!(sc.road.kind, crate::road::RoadKind::Profile(_)))
        .then_some(sc.road.contact_length_m),
        initial: Initial {
            stiffness_n_per_mm: init.stiffness_n_per_m / 1e3,
            damping_ns_per_mm: init.tension_damping_ns_per_m / 1e3,
            full_load_frequency_hz: sc.initial.full_load_frequency_hz,
            damping_ratio: sc.initial.damping_ratio,
            frequency: LoadFreq::from(&Frequency::of(sc, &init)),
        },
        map: stages
            .iter()
            .find(|st| st.stage == Stage::Map)
            .map(|st| map_report(sc, st)),
        stages: stages
            .iter()
            .filter(|st| st.stage != Stage::Map)
            .map(|st| {
                let p = &st.points[st.chosen];
                StageReport {
                    stage: st.stage.as_str(),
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
                    feasible_ranges_per_seed: st
                        .ranges_per_seed
                        .iter()
                        .map(|(s, r)| (s.to_string(), pairs(r)))
                        .collect(),
                    any_feasible: st.any_feasible,
                    binding_limit: st.binding,
                    start: st.points[st.start].value,
                    chosen: p.value,
                    chosen_point: p.index,
                    diverged: st
                        .diverged()
                        .map(|(p, c)| describe_diverged(st.stage, p, c))
                        .collect(),
                    edge_spread: st.edge_spread.clone(),
                    seed_share: (sc.seeds.len() > 1)
                        .then(|| st.points.iter().map(|p| p.share).collect()),
                    chosen_indexes: p
                        .cells
                        .iter()
                        .map(|c| {
                            let v = crate::method::indexes::engineering_units(&c.indexes)
                                .map(|x| (!c.diverged).then_some(x));
                            ChosenCell {
                                speed_kmh: c.speed_kmh,
                                seed: c.seed,
                                index1: v[0],
                                index2: v[1],
                                index3: v[2],
                                index4: v[3],
                                index5: v[4],
                                index6: v[5],
                                index7: v[6],
                                feasible: c.feasible,
                                weighted_rms_empty_m_s2: (!c.diverged)
                                    .then_some(c.empty.weighted_rms_m_s2),
                                weighted_rms_full_m_s2: (!c.diverged)
                                    .then_some(c.full.weighted_rms_m_s2),
                                comfort_empty: (!c.diverged)
                                    .then(|| comfort_band(c.empty.weighted_rms_m_s2)),
                                comfort_full: (!c.diverged)
                                    .then(|| comfort_band(c.full.weighted_rms_m_s2)),
                                peak_tire_load_coefficient_empty: (!c.diverged)
                                    .then_some(c.empty.peak_tire_load_coefficient),
                                time_off_ground_empty_s: (!c.diverged)
                                    .then_some(c.empty.time_off_ground_s),
                                time_off_ground_full_s: (!c.diverged
                                    && !sc.vehicle.corner.is_paper())
                                .then_some(c.full.time_off_ground_s),
                                bump_stop_contact_empty_s: c
                                    .empty
                                    .bump_stop_contact_s
                                    .filter(|_| !c.diverged),
                                bump_stop_contact_full_s: c
                                    .full
                                    .bump_stop_contact_s
                                    .filter(|_| !c.diverged),
                                peak_bump_stop_force_empty_n: c
                                    .empty
                                    .peak_bump_stop_force_n
                                    .filter(|_| !c.diverged),
                                peak_bump_stop_force_full_n: c
                                    .full
                                    .peak_bump_stop_force_n
                                    .filter(|_| !c.diverged),
                                rebound_stop_contact_empty_s: c
                                    .empty
                                    .rebound_stop_contact_s
                                    .filter(|_| !c.diverged),
                                rebound_stop_contact_full_s: c
                                    .full
                                    .rebound_stop_contact_s
                                    .filter(|_| !c.diverged),
                                peak_rebound_stop_force_empty_n: c
                                    .empty
                                    .peak_rebound_stop_force_n
                                    .filter(|_| !c.diverged),
                                peak_rebound_stop_force_full_n: c
                                    .full
                                    .peak_rebound_stop_force_n
                                    .filter(|_| !c.diverged),
                                peak_tire_force_empty_n: c
                                    .empty
                                    .peak_tire_force_n
                                    .filter(|_| !c.diverged),
                                peak_tire_force_full_n: c
                                    .full
                                    .peak_tire_force_n
                                    .filter(|_| !c.diverged),
                            }
                        })
                        .collect(),
                }
            })
            .collect(),
        design: Design {
            stiffness_n_per_mm: design.stiffness_n_per_m / 1e3,
            tension_damping_ns_per_mm: design.tension_damping_ns_per_m / 1e3,
            compression_damping_ns_per_mm: design.compression_damping_ns_per_m / 1e3,
            ratio: design.ratio(),
            frequency: LoadFreq::from(last.chosen_point().frequency()),
        },
        corner: corner_report(sc),
        road: road_report(sc),
    }
}

fn map_point(st: &StageResult, p: &Point) -> MapPoint {
    let m = st.map.as_ref().expect("a map stage");
    let s = &p.suspension;
    MapPoint {
        x: m.grid.x.value(s),
        y: m.grid.y.value(s),
        stiffness_n_per_mm: s.stiffness_n_per_m / 1e3,
        tension_damping_ns_per_mm: s.tension_damping_ns_per_m / 1e3,
        compression_damping_ns_per_mm: s.compression_damping_ns_per_m / 1e3,
        ratio: s.ratio(),
        feasible: p.feasible,
        seed_share: p.share,
        objective: p.objective,
        ride_comfort: p.comfort(),
        road_holding: p.road_holding(),
    }
}

/// The boundary's parts: consecutive x values whose lowest interval's low edge (or highest
/// interval's high edge) is bound by the same limit.
fn boundary(columns: &[MapColumn]) -> Vec<BoundaryPart> {
    let mut parts: Vec<BoundaryPart> = Vec::new();
    for edge in ["low", "high"] {
        let mut open: Option<BoundaryPart> = None;
        for c in columns {
            let limit = match edge {
                "low" => c.limits.first().map(|l| l[0]),
                _ => c.limits.last().map(|l| l[1]),
            };
            match (limit, open.as_mut()) {
                (Some(l), Some(part)) if part.limit == l => part.x_to = c.x,
                (Some(l), _) => {
                    parts.extend(open.take());
                    open = Some(BoundaryPart {
                        edge,
                        x_from: c.x,
                        x_to: c.x,
                        limit: l,
                    });
                }
                (None, _) => parts.extend(open.take()),
            }
        }
        parts.extend(open);
    }
    parts
}

pub fn map_report(sc: &Scenario, st: &StageResult) -> MapReport {
    let m = st.map.as_ref().expect("a map stage");
    let g = &m.grid;
    let columns: Vec<MapColumn> = m
        .columns
        .iter()
        .zip(&g.x_values)
        .map(|(c, &x)| MapColumn {
            x,
            intervals: pairs(c),
            limits: c.iter().map(|r| [r.low_limit, r.high_limit]).collect(),
        })
        .collect();
    let best = st.any_feasible.then(|| map_point(st, st.chosen_point()));
    MapReport {
        x: g.x.as_str(),
        x_unit: g.x.unit(),
        y: g.y.as_str(),
        y_unit: g.y.unit(),
        fixed: g.fixed.0.as_str(),
        fixed_unit: g.fixed.0.unit(),
        fixed_value: g.fixed.1,
        x_values: g.x_values.clone(),
        y_values: g.y_values.clone(),
        feasible_share_required: sc.feasible_share,
        feasible_fraction: m.feasible_fraction,
        boundary: boundary(&columns),
        columns,
        reference: map_point(st, st.start_point()),
        least_violating: (!st.any_feasible).then(|| map_point(st, st.chosen_point())),
        binding_limit: st.binding,
        sequential: m.sequential.as_ref().map(|q| {
            let on_map = |s: &crate::vehicle::Suspension| [g.x.value(s), g.y.value(s)];
            SequentialReport {
                path: q.path.iter().map(|p| [p.0, p.1]).collect(),
                choice: on_map(&q.design),
                feasible: q.feasible,
                objective: q.objective,
                best_vs_sequential_percent: best
                    .as_ref()
                    .map(|b| (b.objective - q.objective) / q.objective * 100.0),
            }
        }),
        best,
        pareto_front: m
            .pareto
            .iter()
            .map(|&i| map_point(st, &st.points[i]))
            .collect(),
    }
}

fn corner_report(sc: &Scenario) -> Option<CornerReport> {
    let c = &sc.vehicle.corner;
    if c.is_paper() {
        return None;
    }
    let stop = |s: &crate::vehicle::corner::Stop| StopReport {
        clearance_mm: s.clearance_m * 1e3,
        force_n: s.table().iter().map(|p| [p[0] * 1e3, p[1]]).collect(),
    };
    Some(CornerReport {
        lift_off: c.lift_off,
        bump_stop: c.bump_stop.as_ref().map(stop),
        rebound_stop: c.rebound_stop.as_ref().map(stop),
        damper_knees_m_s: c
            .damper
            .map(|d| [d.tension_knee_m_s, d.compression_knee_m_s]),
        damper_slope_after_knee: c.damper.map(|d| d.slope_after_knee),
        spring: c.spring.as_str(),
        bump_stop_force_cap_n: sc.bump_stop_force_cap,
        time_off_ground_cap_s: sc.time_off_ground_cap,
        frequency_domain: FREQUENCY_DOMAIN_NOTE,
    })
}
