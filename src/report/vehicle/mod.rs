//! The report of a two-axle design (docs/model.md §10): the vehicle (loads, centre of
//! gravity, inertia, Olley's figures), its modes, each axle's indexes at every speed, the
//! seat against the floor, and the limit that binds. One view, rendered as text, Markdown,
//! JSON or HTML.

use std::fmt::Write as _;

use serde::Serialize;

mod stages;

pub use stages::{InitialView, MapView, MatchingView, StageView};

use crate::method::vehicle::{LoadFigures, VehicleOutcome, VehicleStudy};
use crate::scenario::two_axle::VehicleScenario;
use crate::sim::comfort::comfort_band;
use crate::vehicle::{Axle, Load};

/// One axle's indexes and corner figures at one speed (the worst seed for the limits, the
/// mean over the seeds for the RMS values).
#[derive(Debug, Clone, Serialize)]
pub struct AxleRow {
    pub axle: Axle,
    pub speed_kmh: f64,
    /// Index1–7 in engineering units (m/s², m/s², –, mm, mm, mm, mm), mean over the seeds;
    /// Index4 the highest and Index5 the lowest over the seeds.
    pub indexes: [f64; 7],
    pub weighted_rms_m_s2: [f64; 2],
}

/// The seat and the body at one speed, empty and full (means over the seeds).
#[derive(Debug, Clone, Serialize)]
pub struct SeatRow {
    pub speed_kmh: f64,
    pub seat_weighted_rms_m_s2: [f64; 2],
    pub floor_weighted_rms_m_s2: [f64; 2],
    /// a_w of the body above the front axle, empty, full.
    pub front_body_weighted_rms_m_s2: [f64; 2],
    pub seat_effective_amplitude_pct: [f64; 2],
    pub seat_vdv_m_s175: [f64; 2],
    pub seat_travel_peak_mm: [f64; 2],
    pub rms_pitch_acceleration_rad_s2: [f64; 2],
    /// The frequency domain's quick estimate of the seat's a_w (random roads).
    pub stationary_seat_weighted_rms_m_s2: [Option<f64>; 2],
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct VehicleReport {
    pub name: String,
    pub description: String,
    pub layout: &'static str,
    pub wheelbase_m: f64,
    pub road: String,
    pub speeds_kmh: Vec<f64>,
    pub seeds: Vec<u64>,
    /// Each axle's initial selection (`initial.front`, `initial.rear`), with stages or a map.
    pub initial: Option<InitialView>,
    /// The stages: each sweep with its stage and axle (`matching.stages[i]`; also `stages`).
    pub matching: Option<MatchingView>,
    pub stages: Vec<StageView>,
    /// The map (`[map]`).
    pub map: Option<MapView>,
    /// The design evaluated: as given, or the one the stages end with.
    pub design: DesignView,
    pub loads: Vec<LoadFigures>,
    pub axles: Vec<AxleRow>,
    pub seat: Vec<SeatRow>,
    pub feasible: bool,
    /// The limit with the least margin, where and by how much.
    pub binding: Option<Binding>,
    pub limits: Vec<String>,
    /// Each axle's measured parts and its design as ordered (docs/model.md §8.10); empty
    /// without any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub measured_parts: Vec<AxleParts>,
    /// With measured parts: what the frequency domain takes of them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_frequency_domain: Option<&'static str>,
    /// With `[damage]`: what is counted on each axle's corner, and the cap on it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damage: Option<crate::report::view::DamageReport>,
    /// With `[damage]`: the design's damage per axle and speed against the initial
    /// selection's.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub axle_damage: Vec<AxleDamageRow>,
    /// With `[damage]` and time series: each axle's load spectra of the design and the
    /// initial selection, as the page draws them (the table is `spectra.parquet`).
    #[serde(skip)]
    pub spectra: Vec<(Axle, crate::report::view::spectra::SpectraReport)>,
    /// The design's transmissibility at each load and speed (the rear wheel's road the
    /// front's `L/v` later), as the page draws it and `transmissibility.parquet` holds it;
    /// the run's, set beside `spectra`.
    #[serde(skip)]
    pub transmissibility: Vec<crate::vehicle::two_axle::SpeedResponse>,
    /// The vehicle has a seat (`[seat]`), whatever its runs gave.
    #[serde(skip)]
    pub has_seat: bool,
}

/// One axle's load cycles at one speed (docs/model.md §11): each counted force's
/// pseudo-damage per km, empty and full, the mean over the seeds, and its ratio to the
/// initial selection's, the highest over the seeds (with `speed_shares`: of the
/// share-weighted damage, which the limit compares, the same at every speed).
#[derive(Debug, Clone, Serialize)]
pub struct AxleDamageRow {
    pub axle: Axle,
    pub speed_kmh: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension_force_per_km: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire_force_per_km: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension_force_ratio: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire_force_ratio: Option<[f64; 2]>,
}

impl AxleDamageRow {
    /// The row as the tables show it: axle, speed, then each force's damage per km and its
    /// ratio, empty / full.
    pub fn cells(&self) -> [String; 6] {
        let pair = |x: Option<[f64; 2]>, ratio: bool| {
            x.map_or("–".into(), |[e, f]| {
                if ratio {
                    format!("{e:.3} / {f:.3}")
                } else {
                    format!("{e:.4e} / {f:.4e}")
                }
            })
        };
        [
            self.axle.as_str().to_string(),
            format!("{}", self.speed_kmh),
            pair(self.suspension_force_per_km, false),
            pair(self.suspension_force_ratio, true),
            pair(self.tire_force_per_km, false),
            pair(self.tire_force_ratio, true),
        ]
    }
}

/// The design's [`AxleDamageRow`]s from its cells (none without `[damage]`).
fn axle_damage(s: &VehicleScenario, o: &VehicleOutcome) -> Vec<AxleDamageRow> {
    if s.damage.is_none() {
        return Vec::new();
    }
    let mut rows = Vec::new();
    for a in Axle::ALL {
        for &v in &s.speeds_kmh {
            let cells: Vec<&crate::method::outcome::Cell> = o
                .cells
                .iter()
                .filter(|c| c.speed_kmh == v && !c.diverged)
                .map(|c| c.axle(a))
                .collect();
            let per_load = |f: &dyn Fn(&crate::method::outcome::Cell, Load) -> Option<f64>,
                            reduce: fn(f64, f64) -> f64|
             -> Option<[f64; 2]> {
                let at = |l: Load| {
                    let v: Option<Vec<f64>> = cells.iter().map(|c| f(c, l)).collect();
                    v.filter(|v| !v.is_empty())
                };
                match (at(Load::Empty), at(Load::Full)) {
                    (Some(e), Some(f)) => {
                        let r = |v: Vec<f64>| v.into_iter().reduce(reduce).unwrap_or(f64::NAN);
                        Some([r(e), r(f)])
                    }
                    _ => None,
                }
            };
            let n = cells.len().max(1) as f64;
            let sum = |x: f64, y: f64| x + y;
            let mean = |v: Option<[f64; 2]>| v.map(|v| v.map(|x| x / n));
            rows.push(AxleDamageRow {
                axle: a,
                speed_kmh: v,
                suspension_force_per_km: mean(per_load(
                    &|c, l| c.stats(l).suspension_damage_per_km,
                    sum,
                )),
                tire_force_per_km: mean(per_load(&|c, l| c.stats(l).tire_damage_per_km, sum)),
                suspension_force_ratio: per_load(&|c, l| c.relative_damage[l as usize], f64::max),
                tire_force_ratio: per_load(&|c, l| c.relative_damage[2 + l as usize], f64::max),
            });
        }
    }
    rows
}

/// One axle's measured parts: the curves as given, and the design's order.
#[derive(Debug, Clone, Serialize)]
pub struct AxleParts {
    pub axle: Axle,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damper_curve: Option<crate::report::view::corner::MeasuredDamper>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_curve: Option<crate::report::view::corner::MeasuredSpring>,
    pub as_ordered: crate::report::view::corner::AsOrdered,
}

impl AxleParts {
    /// The report's lines of this axle's parts.
    pub fn lines(&self) -> Vec<String> {
        let a = self.axle.as_str();
        let mut l = Vec::new();
        if let Some(d) = &self.damper_curve {
            l.push(format!("{a} measured damper: {}", d.describe()));
        }
        if let Some(s) = &self.spring_curve {
            l.push(format!("{a} measured spring: {}", s.describe()));
        }
        l.push(format!("{a} as ordered: {}", self.as_ordered.line()));
        l
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct DesignView {
    /// Per corner: stiffness N/mm, tension and compression damping N·s/mm, ratio.
    pub front: [f64; 4],
    pub rear: [f64; 4],
}

#[derive(Debug, Clone, Serialize)]
pub struct Binding {
    pub limit: String,
    pub speed_kmh: f64,
    pub seed: u64,
    /// Normalised margin (> 0: met).
    pub margin: f64,
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// The report's view, built once: `s` with the design `o` evaluated (the stages' choice
/// after `matched`).
pub fn build(s: &VehicleScenario, o: &VehicleOutcome, study: &VehicleStudy) -> VehicleReport {
    let matching = study.matched.as_ref().map(|m| stages::matching(s, m));
    let map = study.map.as_ref().map(|(st, m)| stages::map(st, m));
    let design = |a: Axle| {
        let d = s.designs.get(a);
        [
            d.stiffness_n_per_m / 1e3,
            d.tension_damping_ns_per_m / 1e3,
            d.compression_damping_ns_per_m / 1e3,
            d.ratio(),
        ]
    };
    let at = |v: f64| {
        o.cells
            .iter()
            .filter(move |c| c.speed_kmh == v && !c.diverged)
    };
    let mut axles = Vec::new();
    for a in Axle::ALL {
        for &v in &s.speeds_kmh {
            let ix = |i: usize| at(v).map(move |c| c.axle(a).indexes.to_array()[i]);
            let scale = [1.0, 1.0, 1.0, 1e3, 1e3, 1e3, 1e3];
            let mut indexes = [0.0; 7];
            for (i, x) in indexes.iter_mut().enumerate() {
                *x = scale[i]
                    * match i {
                        3 => ix(i).fold(f64::NEG_INFINITY, f64::max),
                        4 => ix(i).fold(f64::INFINITY, f64::min),
                        _ => mean(ix(i)),
                    };
            }
            axles.push(AxleRow {
                axle: a,
                speed_kmh: v,
                indexes,
                weighted_rms_m_s2: Load::BOTH
                    .map(|l| mean(at(v).map(|c| c.axle(a).stats(l).weighted_rms_m_s2))),
            });
        }
    }
    let seat = s
        .speeds_kmh
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let per = |f: &dyn Fn(&crate::sim::two_axle::VehicleStats) -> f64| {
                Load::BOTH.map(|l| mean(at(v).map(|c| f(&c.stats[l]))))
            };
            let seat = |f: fn(&crate::sim::two_axle::SeatStats) -> f64| {
                per(&|x| x.seat.as_ref().map_or(f64::NAN, f))
            };
            SeatRow {
                speed_kmh: v,
                seat_weighted_rms_m_s2: seat(|x| x.weighted_rms_m_s2),
                floor_weighted_rms_m_s2: seat(|x| x.floor_weighted_rms_m_s2),
                front_body_weighted_rms_m_s2: per(&|x| x.front.weighted_rms_m_s2),
                seat_effective_amplitude_pct: seat(|x| x.seat_effective_amplitude_pct),
                seat_vdv_m_s175: seat(|x| x.vdv_m_s175),
                seat_travel_peak_mm: seat(|x| x.travel_peak_m * 1e3),
                rms_pitch_acceleration_rad_s2: per(&|x| x.rms_pitch_acceleration_rad_s2),
                stationary_seat_weighted_rms_m_s2: [0, 1].map(|l| {
                    o.loads[l].stationary[i]
                        .filter(|_| s.vehicle.seat.is_some())
                        .map(|st| st.seat_weighted_m_s2)
                }),
            }
        })
        .collect();
    VehicleReport {
        name: s.name.clone(),
        description: s.description.clone(),
        layout: "two_axle",
        wheelbase_m: s.vehicle.wheelbase_m,
        road: s.road.name().to_string(),
        speeds_kmh: s.speeds_kmh.clone(),
        seeds: s.seeds.clone(),
        initial: stages::initial(s),
        stages: matching.as_ref().map_or(vec![], |m| m.stages.clone()),
        matching,
        map,
        design: DesignView {
            front: design(Axle::Front),
            rear: design(Axle::Rear),
        },
        loads: o.loads.to_vec(),
        axles,
        seat,
        feasible: o.feasible,
        binding: o.binding.map(|(l, v, seed, m)| Binding {
            limit: l.describe(),
            speed_kmh: v,
            seed,
            margin: m,
        }),
        limits: o.limits.iter().map(|l| l.describe()).collect(),
        measured_frequency_domain: Axle::ALL
            .iter()
            .any(|&a| {
                let c = s.vehicle.corner_vehicle(a).corner;
                c.damper_table.is_some() || c.spring_table.is_some()
            })
            .then_some(crate::report::view::corner::MEASURED_FREQUENCY_NOTE),
        measured_parts: Axle::ALL
            .into_iter()
            .filter_map(|a| {
                let cv = s.vehicle.corner_vehicle(a);
                let sources = &s.part_sources[a as usize];
                Some(AxleParts {
                    axle: a,
                    damper_curve: crate::report::view::corner::MeasuredDamper::of(
                        &cv.corner, sources,
                    ),
                    spring_curve: crate::report::view::corner::MeasuredSpring::of(
                        &cv.corner,
                        sources,
                        cv.sprung_mass_full_kg,
                    ),
                    as_ordered: crate::report::view::corner::AsOrdered::of(&cv, s.designs.get(a))?,
                })
            })
            .collect(),
        damage: s.damage.as_ref().and_then(|d| {
            crate::report::view::DamageReport::from(d, s.limits.relative_damage_cap, &s.speeds_kmh)
        }),
        axle_damage: axle_damage(s, o),
        spectra: Vec::new(),
        transmissibility: Vec::new(),
        has_seat: s.vehicle.seat.is_some(),
    }
}

/// The self-contained HTML page (each axle's travel, mm, and the seat's cap draw the limits).
pub fn render_html(
    r: &VehicleReport,
    travel_mm: [f64; 2],
    seat_cap: Option<f64>,
) -> anyhow::Result<String> {
    super::html::vehicle::render(r, travel_mm, seat_cap)
}

pub fn render_json(r: &VehicleReport) -> anyhow::Result<String> {
    Ok(serde_json::to_string_pretty(r)? + "\n")
}

/// Text, or Markdown when `markdown` (the same document, tables in Markdown).
pub fn render_text(r: &VehicleReport, markdown: bool) -> String {
    let mut o = String::new();
    let h = |o: &mut String, t: &str| {
        if markdown {
            let _ = writeln!(o, "\n## {t}\n");
        } else {
            let _ = writeln!(o, "\n{t}\n{}", "-".repeat(t.chars().count()));
        }
    };
    // In Markdown a table, and each line of its own, must have a blank line above it: else a
    // line under a table is read as one of its rows, and lines in a row as one paragraph.
    let blank = |o: &mut String| {
        if markdown && !o.ends_with("\n\n") {
            o.push('\n');
        }
    };
    let line = |o: &mut String, t: &str| {
        blank(o);
        let _ = writeln!(o, "{t}");
    };
    let table = |o: &mut String, head: &[&str], rows: &[Vec<String>]| {
        if markdown {
            blank(o);
            let _ = writeln!(o, "| {} |", head.join(" | "));
            let _ = writeln!(o, "|{}", "---|".repeat(head.len()));
            for r in rows {
                let _ = writeln!(o, "| {} |", r.join(" | "));
            }
        } else {
            let w: Vec<usize> = (0..head.len())
                .map(|i| {
                    rows.iter()
                        .map(|r| r[i].chars().count())
                        .chain([head[i].chars().count()])
                        .max()
                        .unwrap_or(0)
                })
                .collect();
            let line = |cells: Vec<&str>| {
                cells
                    .iter()
                    .zip(&w)
                    .map(|(c, w)| format!("{c:>w$}"))
                    .collect::<Vec<_>>()
                    .join("  ")
            };
            let _ = writeln!(o, "{}", line(head.to_vec()));
            for r in rows {
                let _ = writeln!(o, "{}", line(r.iter().map(|s| s.as_str()).collect()));
            }
        }
    };
    if markdown {
        let _ = writeln!(o, "# {} (two-axle vehicle)", r.name);
    } else {
        let _ = writeln!(o, "{} (two-axle vehicle)", r.name);
    }
    if !r.description.is_empty() {
        let _ = writeln!(o, "\n{}", r.description);
    }
    let _ = writeln!(
        o,
        "\nroad {}, speeds {:?} km/h, seeds {:?}, wheelbase {} m",
        r.road, r.speeds_kmh, r.seeds, r.wheelbase_m
    );
    if let Some(i) = &r.initial {
        h(
            &mut o,
            "Initial selection (per corner, from each axle's full-load sprung mass)",
        );
        // A measured part's value is marked, and a target it made unused is not printed.
        let row = |a: Axle, x: &stages::InitialAxle| x.cells(a, "-").to_vec();
        table(
            &mut o,
            &["axle", "ms full kg", "f Hz", "zeta", "k0 N/mm", "c0 N·s/mm"],
            &[row(Axle::Front, &i.front), row(Axle::Rear, &i.rear)],
        );
        for (a, x) in [(Axle::Front, &i.front), (Axle::Rear, &i.rear)] {
            if let Some(n) = x.measured_note(a) {
                line(&mut o, &n);
            }
        }
    }
    if let Some(m) = &r.matching {
        h(
            &mut o,
            &format!(
                "Stages (comfort: {}; weights {:?}; each sweep on the axle named, the other at its current design)",
                m.objective, m.weights
            ),
        );
        let rows: Vec<Vec<String>> = m
            .stages
            .iter()
            .map(|st| {
                // Empty / full, as the JSON's `figures` has them.
                let f = &st.figures;
                let pair = |x: [f64; 2], p: usize| format!("{:.p$} / {:.p$}", x[0], x[1]);
                vec![
                    st.stage.to_string(),
                    st.axle.as_str().to_string(),
                    format!("{:.2}", st.start_value),
                    format!(
                        "{:.2}{}",
                        st.chosen_value,
                        if st.any_feasible {
                            ""
                        } else {
                            " (none feasible)"
                        }
                    ),
                    stages::describe_ranges(&st.ranges),
                    pair(f.frequency_ratio, 3),
                    format!(
                        "{} / {}",
                        f.mode_hz(false, 0, "-"),
                        f.mode_hz(false, 1, "-")
                    ),
                    format!("{} / {}", f.mode_hz(true, 0, "-"), f.mode_hz(true, 1, "-")),
                    pair(f.dynamic_index, 2),
                ]
            })
            .collect();
        table(
            &mut o,
            &[
                "stage",
                "axle",
                "start",
                "chosen",
                "feasible range [limit at each edge]",
                "rear/front f (empty / full)",
                "bounce Hz (empty / full)",
                "pitch Hz (empty / full)",
                "DI (empty / full)",
            ],
            &rows,
        );
        if let Some(d) = &r.damage {
            let cap = d
                .relative_damage_cap
                .map_or(String::new(), |c| format!(" (limit < {c})"));
            for st in &m.stages {
                let per: Vec<String> = st
                    .points
                    .iter()
                    .map(|p| {
                        p.relative_damage
                            .map_or("–".into(), |[f, r]| format!("{f:.3}/{r:.3}"))
                    })
                    .collect();
                if st.points.iter().any(|p| p.relative_damage.is_some()) {
                    line(
                        &mut o,
                        &format!(
                            "{}, {}: damage over the initial selection's per point, front/rear (worst over speeds, seeds, loads, forces): {}{cap}",
                            st.stage,
                            st.axle.as_str(),
                            per.join(", ")
                        ),
                    );
                }
            }
        }
        for st in &m.stages {
            if let Some(n) = st.infeasible_note() {
                line(&mut o, &format!("{}, {}: {n}", st.stage, st.axle.as_str()));
            }
        }
    }
    if let Some(m) = &r.map {
        h(
            &mut o,
            &format!("Map: {} ({}) × {} ({})", m.x, m.x_unit, m.y, m.y_unit),
        );
        let fixed: Vec<String> = m.fixed.iter().map(|(p, v)| format!("{p} {v:.2}")).collect();
        line(
            &mut o,
            &format!(
                "{:.0} % of the map is feasible; held: {}",
                100.0 * m.feasible_fraction,
                fixed.join(", ")
            ),
        );
        line(
            &mut o,
            &format!(
                "best point: {} {:.2}, {} {:.2} ({}); full: bounce {}, pitch {}, rear/front f {:.3}",
                m.x,
                m.best[0],
                m.y,
                m.best[1],
                if m.best_feasible {
                    "feasible"
                } else {
                    "least violating: nothing is feasible"
                },
                m.best_figures.mode_hz_in(false, 1, "-", " Hz"),
                m.best_figures.mode_hz_in(true, 1, "-", " Hz"),
                m.best_figures.frequency_ratio[1]
            ),
        );
        if let (Some(d), Some((lo, hi))) = (m.best_relative_damage, m.damage_span()) {
            line(
                &mut o,
                &format!(
                    "damage over the initial selection's (worst over both axles): {d:.3} at the best point, {lo:.3}–{hi:.3} over the map; the Pareto front weighs it as a third axis"
                ),
            );
        }
        if !m.path.is_empty() {
            let path: Vec<String> = m
                .path
                .iter()
                .map(|p| format!("({:.1}, {:.1})", p[0], p[1]))
                .collect();
            line(&mut o, &format!("the stages' path: {}", path.join(" → ")));
        }
        let rows: Vec<Vec<String>> = m
            .columns
            .iter()
            .map(|c| vec![format!("{:.2}", c.x), stages::describe_ranges(&c.ranges)])
            .collect();
        table(
            &mut o,
            &[&m.x, &format!("feasible {} [limit at each edge]", m.y)],
            &rows,
        );
    }
    h(&mut o, "Design (per corner)");
    let d = |x: &[f64; 4]| {
        vec![
            format!("{:.1}", x[0]),
            format!("{:.2}", x[1]),
            format!("{:.2}", x[2]),
            format!("{:.2}", x[3]),
        ]
    };
    let mut front = vec!["front".to_string()];
    front.extend(d(&r.design.front));
    let mut rear = vec!["rear".to_string()];
    rear.extend(d(&r.design.rear));
    table(
        &mut o,
        &["axle", "k N/mm", "c_t N·s/mm", "c_c N·s/mm", "c_t/c_c"],
        &[front, rear],
    );
    for p in &r.measured_parts {
        for l in p.lines() {
            line(&mut o, &l);
        }
    }
    if let Some(n) = r.measured_frequency_domain {
        line(&mut o, &format!("frequency domain: {n}"));
    }
    line(&mut o, crate::report::view::corner::RUN_ALONE);
    crate::report::text::code_block(&mut o, &design_toml(r), markdown);
    h(&mut o, "Vehicle");
    let rows: Vec<Vec<String>> = r
        .loads
        .iter()
        .map(|f| {
            vec![
                f.load.as_str().to_string(),
                format!("{:.0}", f.axle_loads_kg[0]),
                format!("{:.0}", f.axle_loads_kg[1]),
                format!("{:.0}", f.body.sprung_mass_kg),
                format!("{:.3}", f.body.cg_from_front_axle_m),
                format!("{:.0}", f.body.pitch_inertia_kg_m2),
                format!("{:.3}", f.dynamic_index),
                format!("{:.3}", f.partial_frequency_hz[0]),
                format!("{:.3}", f.partial_frequency_hz[1]),
                format!("{:.3}", f.frequency_ratio),
            ]
        })
        .collect();
    table(
        &mut o,
        &[
            "load",
            "front axle kg",
            "rear axle kg",
            "sprung kg",
            "CG from front m",
            "I kg·m²",
            "DI",
            "front f Hz",
            "rear f Hz",
            "rear/front",
        ],
        &rows,
    );
    h(&mut o, "Modes (labelled by eigenvector)");
    let mut rows = Vec::new();
    for f in &r.loads {
        for m in &f.modes {
            rows.push(vec![
                f.load.as_str().to_string(),
                m.label.as_str().to_string(),
                format!("{:.3}", m.frequency_hz),
                format!(
                    "{:.3}{}",
                    m.damping_ratio,
                    if m.overdamped { " (overdamped)" } else { "" }
                ),
                m.node_from_front_axle_m
                    .map_or("".into(), |x| format!("{x:.2}")),
            ]);
        }
    }
    table(
        &mut o,
        &["load", "mode", "f Hz", "zeta", "node from front m"],
        &rows,
    );
    h(
        &mut o,
        "Axles (mean over seeds; Index4 highest, Index5 lowest)",
    );
    let rows: Vec<Vec<String>> = r
        .axles
        .iter()
        .map(|a| {
            let mut v = vec![a.axle.as_str().to_string(), format!("{}", a.speed_kmh)];
            v.extend(a.indexes.iter().enumerate().map(|(i, x)| {
                if i < 3 {
                    format!("{x:.4}")
                } else {
                    format!("{x:.1}")
                }
            }));
            v
        })
        .collect();
    table(
        &mut o,
        &[
            "axle",
            "km/h",
            "Index1",
            "Index2",
            "Index3",
            "Index4 mm",
            "Index5 mm",
            "Index6 mm",
            "Index7 mm",
        ],
        &rows,
    );
    h(&mut o, "Seat and body (ISO 2631-1 a_w, m/s²; empty / full)");
    let ef = |x: [f64; 2], p: usize| format!("{:.p$} / {:.p$}", x[0], x[1]);
    let rows: Vec<Vec<String>> = r
        .seat
        .iter()
        .map(|s| {
            vec![
                format!("{}", s.speed_kmh),
                ef(s.seat_weighted_rms_m_s2, 3),
                ef(s.floor_weighted_rms_m_s2, 3),
                ef(s.front_body_weighted_rms_m_s2, 3),
                ef(s.seat_effective_amplitude_pct, 0),
                ef(s.seat_vdv_m_s175, 2),
                ef(s.rms_pitch_acceleration_rad_s2, 3),
                match s.stationary_seat_weighted_rms_m_s2 {
                    [Some(a), Some(b)] => ef([a, b], 3),
                    _ => "".into(),
                },
                comfort_band(s.seat_weighted_rms_m_s2[1].max(s.seat_weighted_rms_m_s2[0]))
                    .to_string(),
            ]
        })
        .collect();
    table(
        &mut o,
        &[
            "km/h",
            "seat a_w",
            "floor a_w",
            "body above front a_w",
            "SEAT %",
            "seat VDV",
            "pitch rad/s²",
            "seat a_w (freq. domain)",
            "ISO 2631 band",
        ],
        &rows,
    );
    if let Some(d) = &r.damage {
        h(
            &mut o,
            "Load cycles (docs/model.md §11; each axle's corner)",
        );
        line(&mut o, &d.line());
        let rows: Vec<Vec<String>> = r.axle_damage.iter().map(|x| x.cells().to_vec()).collect();
        let compared = if d.speed_shares.is_some() {
            "× initial (share-weighted)"
        } else {
            "× initial"
        };
        table(
            &mut o,
            &[
                "axle",
                "km/h",
                "suspension force 1/km",
                compared,
                "tire force 1/km",
                compared,
            ],
            &rows,
        );
        line(&mut o, crate::report::view::NOT_A_LIFE);
    }
    h(&mut o, "Verdict");
    line(
        &mut o,
        &format!(
            "the design {} every limit at every speed, seed and load",
            if r.feasible { "meets" } else { "does not meet" },
        ),
    );
    line(&mut o, &format!("limits checked: {}", r.limits.join("; ")));
    if let Some(b) = &r.binding {
        line(
            &mut o,
            &format!(
                "binding: {} at {} km/h, seed {} (margin {:+.1} %)",
                b.limit,
                b.speed_kmh,
                b.seed,
                100.0 * b.margin
            ),
        );
    }
    o
}

/// The `[design.front]` and `[design.rear]` tables that run the report's design alone.
pub(crate) fn design_toml(r: &VehicleReport) -> Vec<String> {
    let mut toml = Vec::new();
    for (axle, x) in [(Axle::Front, &r.design.front), (Axle::Rear, &r.design.rear)] {
        let ordered = r.measured_parts.iter().find(|p| p.axle == axle);
        toml.extend(crate::report::view::corner::design_toml(
            &format!("design.{}", axle.as_str()),
            x[0],
            x[1],
            x[2],
            ordered.map(|p| &p.as_ordered),
        ));
    }
    toml
}
