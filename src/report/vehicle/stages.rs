//! The matching of a two-axle vehicle in the report (docs/model.md §10.7): each axle's
//! initial selection, then each sweep (its stage and axle, the feasible ranges with the limit
//! and axle that set each edge, the choice, and the vehicle's figures there: the front/rear
//! frequency ratio, bounce and pitch, DI), and the design the stages end with.

use serde::Serialize;

use crate::method::outcome::Range;
use crate::method::vehicle::matching::{VehicleMatched, VehiclePoint, VehicleStage};
use crate::method::vehicle::{LoadFigures, VehicleLimit};
use crate::report::view::InitialMeasured;
use crate::scenario::Initial;
use crate::scenario::two_axle::VehicleScenario;
use crate::vehicle::two_axle::AxleDesigns;
use crate::vehicle::{Axle, Load};

/// One axle's initial selection per corner.
#[derive(Debug, Clone, Serialize)]
pub struct InitialAxle {
    /// The target full-load partial frequency and damping ratio as given (with `measured`,
    /// what of them the selection used is said there).
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    /// `k0 = m·(2πf)²`, N/mm (with a measured spring, its nominal rate).
    pub stiffness_n_per_mm: f64,
    /// `c0 = 2ζ·sqrt(k0·m)`, N·s/mm (with a measured damper, its geometric-mean coefficient).
    pub damping_ns_per_mm: f64,
    /// The full-load sprung mass per corner it comes from, kg.
    pub sprung_mass_full_kg: f64,
    /// With a measured spring or damper on the axle: which of `k0`, `c0` are the parts as
    /// given (scale 1) rather than the formulas, and the ratio the stages start at (as the
    /// quarter car's `initial.measured`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured: Option<InitialMeasured>,
}

impl InitialAxle {
    /// Whether `k0` is the measured spring's nominal rate.
    pub fn spring_measured(&self) -> bool {
        self.measured.as_ref().is_some_and(|m| m.spring)
    }

    /// Whether `c0` (and the starting ratio) is the measured damper's.
    pub fn damper_measured(&self) -> bool {
        self.measured.as_ref().is_some_and(|m| m.damper)
    }

    /// Whether the target frequency entered the selection: it gives `k0`, and with a measured
    /// spring still `c0` (through the formula's `k0`) unless the damper is measured too.
    pub fn frequency_used(&self) -> bool {
        !(self.spring_measured() && self.damper_measured())
    }

    /// Whether the damping ratio entered the selection (it gives `c0` unless the damper is
    /// measured).
    pub fn damping_ratio_used(&self) -> bool {
        !self.damper_measured()
    }

    /// The row the reports print: axle, sprung mass, f, ζ, k0, c0; a measured part's value
    /// marked, a target the parts left unused as `dash`.
    pub fn cells(&self, axle: Axle, dash: &str) -> [String; 6] {
        let measured = |yes: bool| if yes { " (measured)" } else { "" };
        [
            axle.as_str().to_string(),
            format!("{:.0}", self.sprung_mass_full_kg),
            if self.frequency_used() {
                format!("{:.3}", self.frequency_hz)
            } else {
                dash.into()
            },
            if self.damping_ratio_used() {
                format!("{:.4}", self.damping_ratio)
            } else {
                dash.into()
            },
            format!(
                "{:.1}{}",
                self.stiffness_n_per_mm,
                measured(self.spring_measured())
            ),
            format!(
                "{:.2}{}",
                self.damping_ns_per_mm,
                measured(self.damper_measured())
            ),
        ]
    }

    /// With measured parts, which values are theirs, in the quarter car's words, after the
    /// axle's name: the table's frequency and damping ratio are then not where `k0`, `c0`
    /// come from. `None` without measured parts.
    pub fn measured_note(&self, axle: Axle) -> Option<String> {
        let m = self.measured.as_ref()?;
        let formula = if m.spring && !m.damper {
            "; c0 is still the formula's, from the target frequency's k0 = m·(2πf)² and ζ"
        } else {
            ""
        };
        Some(format!("{}: {}{formula}", axle.as_str(), m.line()))
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct InitialView {
    pub front: InitialAxle,
    pub rear: InitialAxle,
}

/// A feasible range with the limit (and axle) that sets each edge (`None`: the grid's end).
#[derive(Debug, Clone, Serialize)]
pub struct RangeView {
    pub low: f64,
    pub high: f64,
    pub low_limit: Option<String>,
    pub high_limit: Option<String>,
}

/// The vehicle's figures at one design, empty and full.
#[derive(Debug, Clone, Serialize)]
pub struct FiguresView {
    /// Rear over front partial frequency per corner.
    pub frequency_ratio: [f64; 2],
    pub front_partial_frequency_hz: [f64; 2],
    pub rear_partial_frequency_hz: [f64; 2],
    /// The bounce and pitch modes' frequencies as the modes' table gives them (an overdamped
    /// mode's is its oscillator's `ω = sqrt(r₁·r₂)`, flagged in `*_overdamped`).
    pub bounce_hz: [Option<f64>; 2],
    pub pitch_hz: [Option<f64>; 2],
    pub bounce_overdamped: [bool; 2],
    pub pitch_overdamped: [bool; 2],
    pub dynamic_index: [f64; 2],
}

impl FiguresView {
    pub fn of(f: &[LoadFigures; 2]) -> Self {
        let bp = f.each_ref().map(|x| x.bounce_pitch_hz());
        FiguresView {
            frequency_ratio: f.each_ref().map(|x| x.frequency_ratio),
            front_partial_frequency_hz: f.each_ref().map(|x| x.partial_frequency_hz[0]),
            rear_partial_frequency_hz: f.each_ref().map(|x| x.partial_frequency_hz[1]),
            bounce_hz: bp.map(|x| x[0].map(|m| m.0)),
            pitch_hz: bp.map(|x| x[1].map(|m| m.0)),
            bounce_overdamped: bp.map(|x| x[0].is_some_and(|m| m.1)),
            pitch_overdamped: bp.map(|x| x[1].is_some_and(|m| m.1)),
            dynamic_index: f.each_ref().map(|x| x.dynamic_index),
        }
    }

    /// The bounce (`pitch` false) or pitch mode's frequency at load `i` in words: `2.51`,
    /// `7.14 (overdamped)`, or `none` where the mode is absent.
    pub fn mode_hz(&self, pitch: bool, i: usize, none: &str) -> String {
        self.mode_hz_in(pitch, i, none, "")
    }

    /// [`FiguresView::mode_hz`] with its `unit` (` Hz`) before the flag: `7.14 Hz (overdamped)`.
    pub fn mode_hz_in(&self, pitch: bool, i: usize, none: &str, unit: &str) -> String {
        let (hz, od) = if pitch {
            (self.pitch_hz[i], self.pitch_overdamped[i])
        } else {
            (self.bounce_hz[i], self.bounce_overdamped[i])
        };
        match hz {
            None => none.to_owned(),
            Some(v) if od => format!("{v:.2}{unit} (overdamped)"),
            Some(v) => format!("{v:.2}{unit}"),
        }
    }
}

/// One point of a sweep.
#[derive(Debug, Clone, Serialize)]
pub struct PointView {
    pub coefficient: f64,
    pub value: f64,
    pub feasible: bool,
    pub seed_share: f64,
    pub objective: f64,
    /// Comfort (mean of empty and full) and road holding, normalised by the start point.
    pub comfort: f64,
    pub road_holding: f64,
    /// The limit with the least margin there, and that margin.
    pub tightest: Option<String>,
    pub margin: f64,
    /// Front, rear: Index1–3 (m/s², m/s², –) the highest, Index4 (mm) the highest and Index5
    /// (mm) the lowest over every speed and seed.
    pub axles: [[f64; 5]; 2],
    /// The seat's a_w, empty and full, the highest over every speed and seed (`None`: no seat).
    pub seat_weighted_rms_m_s2: Option<[f64; 2]>,
    /// With `[damage]`, front, rear: the axle's worst pseudo-damage ratio to the initial
    /// selection's over speeds, seeds, loads and forces (what `limits.relative_damage` caps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_damage: Option<[f64; 2]>,
}

/// Per corner: stiffness N/mm, tension and compression damping N·s/mm, ratio.
#[derive(Debug, Clone, Serialize)]
pub struct AxleDesignView {
    pub front: [f64; 4],
    pub rear: [f64; 4],
}

impl AxleDesignView {
    pub fn of(d: &AxleDesigns) -> Self {
        let one = |a: Axle| {
            let s = d.get(a);
            [
                s.stiffness_n_per_m / 1e3,
                s.tension_damping_ns_per_m / 1e3,
                s.compression_damping_ns_per_m / 1e3,
                s.ratio(),
            ]
        };
        AxleDesignView {
            front: one(Axle::Front),
            rear: one(Axle::Rear),
        }
    }
}

/// One sweep.
#[derive(Debug, Clone, Serialize)]
pub struct StageView {
    pub stage: &'static str,
    /// The axle the sweep varies.
    pub axle: Axle,
    /// `rear_stiffness`.
    pub parameter: String,
    pub unit: &'static str,
    pub start_value: f64,
    pub chosen_value: f64,
    pub chosen_coefficient: f64,
    pub any_feasible: bool,
    pub ranges: Vec<RangeView>,
    /// With nothing feasible: the limit binding at the chosen point.
    pub binding: Option<String>,
    /// With nothing feasible: the limits no point of the sweep meets; the choice is the lowest
    /// objective among the points that meet the others (if any).
    pub unreachable: Vec<String>,
    /// Whether that rule made the choice: `unreachable` is not empty and the choice meets
    /// every other limit (else, with nothing feasible, the choice is the least violating
    /// point). Not in the JSON, which has the points' verdicts.
    #[serde(skip)]
    pub chosen_among_the_rest: bool,
    /// Both axles' design after the sweep (its choice).
    pub design: AxleDesignView,
    /// The vehicle's figures at the choice.
    pub figures: FiguresView,
    pub points: Vec<PointView>,
}

impl StageView {
    /// With nothing feasible, how the choice was made, in the words every format uses: the
    /// least violating point, or the lowest objective among the points that meet every limit
    /// but those no point of the sweep meets (which it cannot mend). `None` when a point is
    /// feasible.
    pub fn infeasible_note(&self) -> Option<String> {
        if self.any_feasible {
            return None;
        }
        let binding = self.binding.as_deref().unwrap_or("no limit");
        Some(if self.unreachable.is_empty() {
            format!("no point is feasible; the least violating is chosen ({binding})")
        } else if self.chosen_among_the_rest {
            format!(
                "no point is feasible; no point meets {}, which this sweep cannot mend: the choice is the lowest objective among the points that meet every other limit",
                self.unreachable.join("; ")
            )
        } else {
            format!(
                "no point is feasible; no point meets {}, which this sweep cannot mend, and none meets every other limit: the least violating is chosen ({binding})",
                self.unreachable.join("; ")
            )
        })
    }
}

/// The matching in the report.
#[derive(Debug, Clone, Serialize)]
pub struct MatchingView {
    pub objective: &'static str,
    /// Comfort empty, comfort full, road holding.
    pub weights: [f64; 3],
    pub feasible_share: f64,
    pub axles: Vec<Axle>,
    pub stages: Vec<StageView>,
}

fn ranges(r: &[Range<VehicleLimit>]) -> Vec<RangeView> {
    r.iter()
        .map(|r| RangeView {
            low: r.low,
            high: r.high,
            low_limit: r.low_limit.map(|l| l.describe()),
            high_limit: r.high_limit.map(|l| l.describe()),
        })
        .collect()
}

fn point(p: &VehiclePoint) -> PointView {
    let tightest = p.margins.iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let cells = || p.cells.iter().filter(|c| !c.diverged);
    let max = |f: &dyn Fn(&crate::method::vehicle::VehicleCell) -> f64| {
        cells().map(f).fold(f64::NEG_INFINITY, f64::max)
    };
    let axles = Axle::ALL.map(|a| {
        [
            max(&|c| c.axle(a).indexes.index1),
            max(&|c| c.axle(a).indexes.index2),
            max(&|c| c.axle(a).indexes.index3),
            max(&|c| c.axle(a).indexes.index4 * 1e3),
            -max(&|c| -c.axle(a).indexes.index5 * 1e3),
        ]
    });
    // From a cell that did not diverge: a diverged one has no seat figures (and a table read
    // back none for either load).
    let seat = cells().next().and_then(|c| c.stats.empty.seat).map(|_| {
        Load::BOTH.map(|l| max(&|c| c.stats[l].seat.map_or(f64::NAN, |x| x.weighted_rms_m_s2)))
    });
    PointView {
        coefficient: p.coefficient,
        value: p.value,
        feasible: p.feasible,
        seed_share: p.share,
        objective: p.objective,
        comfort: p.comfort(),
        road_holding: p.road_holding(),
        tightest: tightest.map(|m| m.0.describe()),
        margin: tightest.map_or(f64::INFINITY, |m| m.1),
        axles,
        seat_weighted_rms_m_s2: seat,
        relative_damage: worst_relative_damage(p),
    }
}

/// Each axle's worst damage ratio over a point's cells (`None` where either is unknown).
fn worst_relative_damage(p: &VehiclePoint) -> Option<[f64; 2]> {
    match Axle::ALL.map(|a| p.worst_relative_damage(a)) {
        [Some(f), Some(r)] => Some([f, r]),
        _ => None,
    }
}

/// One sweep's view.
pub fn stage(st: &VehicleStage) -> StageView {
    let chosen = st.chosen_point();
    StageView {
        stage: st.stage.as_str(),
        axle: st.axle(),
        parameter: st.param.name(),
        unit: st.param.param.unit(),
        start_value: st.start_point().value,
        chosen_value: chosen.value,
        chosen_coefficient: chosen.coefficient,
        any_feasible: st.any_feasible,
        ranges: ranges(&st.ranges),
        binding: st.binding.map(|l| l.describe()),
        unreachable: st.unreachable.iter().map(|l| l.describe()).collect(),
        chosen_among_the_rest: st.chosen_among_the_rest,
        design: AxleDesignView::of(&chosen.designs),
        figures: FiguresView::of(&chosen.figures),
        points: st.points.iter().map(point).collect(),
    }
}

/// Each axle's initial selection.
pub fn initial(s: &VehicleScenario) -> Option<InitialView> {
    let i = s.initial.as_ref()?;
    let one = |a: Axle, x: &Initial| InitialAxle {
        frequency_hz: x.full_load_frequency_hz,
        damping_ratio: x.damping_ratio,
        stiffness_n_per_mm: x.stiffness_n_per_m / 1e3,
        damping_ns_per_mm: x.damping_ns_per_m / 1e3,
        sprung_mass_full_kg: s.vehicle.corner_vehicle(a).sprung_mass_kg(Load::Full),
        measured: (x.spring_measured || x.damper_measured).then_some(InitialMeasured {
            spring: x.spring_measured,
            damper: x.damper_measured,
            ratio: x.ratio,
        }),
    };
    Some(InitialView {
        front: one(Axle::Front, &i.front),
        rear: one(Axle::Rear, &i.rear),
    })
}

/// The matching's view.
pub fn matching(s: &VehicleScenario, m: &VehicleMatched) -> MatchingView {
    let axles = match &s.plan {
        crate::scenario::two_axle::VehiclePlan::Matching(mm) => mm.axles.to_vec(),
        _ => vec![],
    };
    MatchingView {
        objective: s.objective.as_str(),
        weights: s.weights,
        feasible_share: s.feasible_share,
        axles,
        stages: m.stages.iter().map(stage).collect(),
    }
}

/// Ranges in words: `[195.2 (Index4 < 0 (tops out, rear, empty)) – 330.0 (grid end)]`.
pub fn describe_ranges(r: &[RangeView]) -> String {
    if r.is_empty() {
        return "none".into();
    }
    let edge = |l: &Option<String>| l.clone().unwrap_or_else(|| "grid end".into());
    r.iter()
        .map(|r| {
            format!(
                "{:.2} [{}] – {:.2} [{}]",
                r.low,
                edge(&r.low_limit),
                r.high,
                edge(&r.high_limit)
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// One column of a map: its x value and the feasible y intervals there.
#[derive(Debug, Clone, Serialize)]
pub struct ColumnView {
    pub x: f64,
    pub ranges: Vec<RangeView>,
}

/// The map in the report.
#[derive(Debug, Clone, Serialize)]
pub struct MapView {
    pub x: String,
    pub y: String,
    pub x_unit: &'static str,
    pub y_unit: &'static str,
    pub x_values: Vec<f64>,
    pub y_values: Vec<f64>,
    /// The parameters not mapped, at their values (units of each).
    pub fixed: Vec<(String, f64)>,
    pub feasible_fraction: f64,
    pub columns: Vec<ColumnView>,
    /// The best point: feasible with the lowest objective (else the least violating).
    pub best: [f64; 2],
    pub best_feasible: bool,
    pub best_design: AxleDesignView,
    pub best_figures: FiguresView,
    /// The Pareto front of comfort against road holding, as (x, y).
    pub pareto: Vec<[f64; 2]>,
    /// The stages' path: the initial design and each sweep's choice, as (x, y).
    pub path: Vec<[f64; 2]>,
    /// Each limit whose margin crosses zero on the map, with that contour's segments.
    pub contours: Vec<(String, Vec<crate::method::outcome::Segment>)>,
    /// The line of equal front and rear full-load partial frequency, as segments.
    pub equal_frequency: Vec<crate::method::outcome::Segment>,
    /// With `[damage]`, per point (x-major): the worst pseudo-damage ratio to the initial
    /// selection's over both axles (null where the point diverged everywhere); the Pareto
    /// front then has it as a third axis.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub relative_damage: Vec<Option<f64>>,
    /// With `[damage]`: the best point's worst ratio.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_relative_damage: Option<f64>,
}

impl MapView {
    /// With `[damage]`: the least and the most of the points' worst damage ratios.
    pub fn damage_span(&self) -> Option<(f64, f64)> {
        let d = || self.relative_damage.iter().flatten().copied();
        d().next().map(|_| {
            (
                d().fold(f64::INFINITY, f64::min),
                d().fold(f64::NEG_INFINITY, f64::max),
            )
        })
    }
}

/// The map's view.
pub fn map(st: &VehicleStage, m: &crate::method::vehicle::map::VehicleMap) -> MapView {
    let best = st.chosen_point();
    let xy = |p: &VehiclePoint| [m.x.value(&p.designs), m.y.value(&p.designs)];
    MapView {
        x: m.x.name(),
        y: m.y.name(),
        x_unit: m.x.param.unit(),
        y_unit: m.y.param.unit(),
        x_values: m.x_values.clone(),
        y_values: m.y_values.clone(),
        fixed: m.fixed.iter().map(|(p, v)| (p.name(), *v)).collect(),
        feasible_fraction: m.feasible_fraction,
        columns: m
            .x_values
            .iter()
            .zip(&m.columns)
            .map(|(&x, r)| ColumnView {
                x,
                ranges: ranges(r),
            })
            .collect(),
        best: xy(best),
        best_feasible: best.feasible,
        best_design: AxleDesignView::of(&best.designs),
        best_figures: FiguresView::of(&best.figures),
        pareto: m.pareto.iter().map(|&i| xy(&st.points[i])).collect(),
        path: m.path.iter().map(|&(x, y)| [x, y]).collect(),
        contours: m
            .contours
            .iter()
            .filter(|(_, s)| !s.is_empty())
            .map(|(l, s)| (l.describe(), s.clone()))
            .collect(),
        equal_frequency: m.equal_frequency.clone(),
        relative_damage: m.relative_damage.clone(),
        best_relative_damage: crate::method::vehicle::map::worst_damage(best),
    }
}
