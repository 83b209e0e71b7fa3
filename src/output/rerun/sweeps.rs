//! `sweeps.rrd`: the recording while its stages arrive, one tab per stage with the Index
//! plots (the curves per speed and seed, or the seeds' band, the limit line, the feasible band
//! and the chosen point), the frequency plots ([`super::modes`]) and the line above them; the
//! `Map` tab ([`super::map`]) and the `Chosen design` tab ([`super::design`]); and the layout
//! of every tab.

use rerun::components::MarkerShape;
use rerun::{EntityPath, RecordingStream, Scalars, SeriesPoints, TextDocument, TimeColumn};

use super::blueprint::{Node, Plot, PlotData, place_legend, send_blueprint};
use super::plot::StagePlots;
use super::style::{
    LIMIT_COLOR, Rgba, SEED_MARKERS, capitalise, damage_title, lighten, limit_name, path,
    ranges_text, send_series_style, speed_color, value_label,
};
use super::{CURSOR_HOME, SWEEP_TIMELINE, SWEEPS_APP, design, map, modes};
use crate::look::SEED_CURVES;
use crate::method::indexes::{INDEX_INFO, engineering_units};
use crate::method::outcome::{Limit, Outcome, StageResult};
use crate::method::plan::Stage;
use crate::scenario::Scenario;

/// One stage's tab, remembered for the blueprint.
struct StageTab {
    stage: Stage,
    title: String,
    views: Vec<Node>,
}

/// The sweeps recording while its stages arrive; the layout is sent at the end, when every
/// tab is known.
pub(super) struct Sweeps {
    pub(super) rec: RecordingStream,
    id: String,
    tabs: Vec<StageTab>,
    map_tab: Option<Node>,
    design_tab: Option<Node>,
    spectra_tab: Option<Node>,
}

impl Sweeps {
    pub(super) fn new(rec: RecordingStream, id: &str) -> anyhow::Result<Self> {
        // The viewer starts the time cursor at the first row it reads (and may play until the
        // blueprint, written last, pauses it): start it far left of every plot so no cursor
        // line crosses them.
        rec.send_columns(
            path(&["cursor_home"]),
            [TimeColumn::new_sequence(SWEEP_TIMELINE, [CURSOR_HOME])],
            Scalars::new([f64::NAN]).columns_of_unit_batches()?,
        )?;
        Ok(Self {
            rec,
            id: id.to_string(),
            tabs: vec![],
            map_tab: None,
            design_tab: None,
            spectra_tab: None,
        })
    }

    /// One stage's tab: the Index plots, the frequencies and damping ratios, the header. A
    /// map has a tab of its own.
    pub(super) fn write_stage(
        &mut self,
        scenario: &Scenario,
        st: &StageResult,
    ) -> anyhow::Result<()> {
        if st.stage == Stage::Map {
            self.map_tab = Some(map::write(&self.rec, scenario, st)?);
            return Ok(());
        }
        let rec = &self.rec;
        let sp = StagePlots::of(st);
        let curves = Curves::of(scenario, st);
        let mut index_plots = (0..INDEX_INFO.len())
            .map(|j| write_index_plot(rec, scenario, &sp, &curves, j))
            .collect::<anyhow::Result<Vec<_>>>()?;
        if st.points.iter().any(|p| p.relative_damage().is_some()) {
            index_plots.push(write_damage_plot(rec, scenario, &sp, &curves)?);
        }
        let mode_plots = modes::write(rec, &sp)?;
        let mut views: Vec<Node> = place_legend(index_plots, sp.xr)
            .into_iter()
            .map(Node::View)
            .collect();
        views.extend(modes::views(&sp, mode_plots));

        let number = self.tabs.len() + 1;
        rec.log_static(
            path(&[st.stage.as_str(), "about"]),
            &TextDocument::from_markdown(stage_header(scenario, st, number)),
        )?;
        self.tabs.push(StageTab {
            stage: st.stage,
            title: tab_title(&sp, number),
            views,
        });
        Ok(())
    }

    /// The `Chosen design` tab.
    pub(super) fn write_design(
        &mut self,
        scenario: &Scenario,
        outcome: &Outcome,
    ) -> anyhow::Result<()> {
        self.design_tab = Some(design::write(&self.rec, scenario, outcome)?);
        Ok(())
    }

    /// With recorded spectra: the load spectra tab, after the chosen design's.
    pub(super) fn write_spectra(
        &mut self,
        outcome: &Outcome,
        rows: &[crate::output::table::SpectrumRow],
    ) -> anyhow::Result<()> {
        self.spectra_tab = super::spectra::write(&self.rec, outcome, rows)?;
        Ok(())
    }

    /// The layout: one tab per stage, then the chosen design.
    pub(super) fn blueprint(&mut self) -> anyhow::Result<()> {
        let mut tabs: Vec<Node> = self.tabs.drain(..).map(StageTab::layout).collect();
        tabs.extend(self.map_tab.take());
        if let Some(d) = self.design_tab.take() {
            tabs.push(d);
        }
        tabs.extend(self.spectra_tab.take());
        let root = Node::tabs("sweeps-root".into(), "suspviz sweeps", tabs, 0);
        send_blueprint(
            &self.rec,
            SWEEPS_APP,
            &format!("{}-sweeps-blueprint", self.id),
            &root,
            SWEEP_TIMELINE,
        )
    }
}

impl StageTab {
    /// The tab: the line about the stage above the grid of its plots.
    fn layout(self) -> Node {
        let key = format!("sweeps/{}", self.stage.as_str());
        let about = Node::view(
            format!("{key}/about"),
            "TextDocument",
            "About this stage",
            path(&[self.stage.as_str(), "about"]),
        );
        let grid = Node::grid(
            format!("{key}/grid"),
            "Indexes, frequencies, damping ratios",
            self.views,
            3,
        );
        Node::vertical(
            key,
            self.title,
            vec![Node::View(about), grid],
            vec![1.0, 13.0],
        )
    }
}

/// The tab's title: the stage and its x axis.
fn tab_title(sp: &StagePlots, number: usize) -> String {
    let (quantity, unit) = (sp.axis.quantity, sp.axis.unit);
    match sp.stage() {
        Stage::Design => format!("Design · x: {quantity} [{unit}]"),
        stage => format!(
            "{number} · {} · x: {quantity} [{unit}]",
            capitalise(stage.as_str())
        ),
    }
}

/// The curves of the Index plots and their legend: one series per speed and seed (the order
/// of the cells: colour by speed, a lighter colour and another marker for each further seed),
/// or with more than [`SEED_CURVES`] seeds, per speed the band between the seeds' min and max
/// and their median.
struct Curves {
    names: Vec<String>,
    colors: Vec<Rgba>,
    markers: Vec<MarkerShape>,
    /// values[point][series][index], engineering units; a diverged cell is NaN (a gap).
    table: Vec<Vec<[f64; COLS]>>,
}

impl Curves {
    fn of(scenario: &Scenario, st: &StageResult) -> Self {
        let (n_sp, n_seeds) = (scenario.speeds_kmh.len(), scenario.seeds.len());
        let mut table = index_table(st);
        if n_seeds > SEED_CURVES {
            table = (table.iter())
                .map(|row| row.chunks(n_seeds).flat_map(band).collect())
                .collect();
        }
        let mut c = Self::empty(table);
        for (si, v) in scenario.speeds_kmh.iter().enumerate() {
            for (name, light, marker) in series_of(scenario, &format!("{v} km/h")) {
                c.names.push(name);
                c.colors.push(lighten(speed_color(si, n_sp), light));
                c.markers.push(marker);
            }
        }
        c
    }

    /// The first speed's series alone, named and drawn as one curve of their own: with
    /// `damage.speed_shares` the damage ratio is the share-weighted one, the same at every
    /// speed.
    fn share_weighted(&self, scenario: &Scenario) -> Self {
        let series = series_of(scenario, "share-weighted");
        let per_speed = series.len();
        Self {
            colors: (0..per_speed)
                .map(|i| lighten(WEIGHTED_COLOR, 0.55 * i as f64 / per_speed as f64))
                .collect(),
            markers: series.iter().map(|s| s.2).collect(),
            names: series.into_iter().map(|s| s.0).collect(),
            table: (self.table.iter())
                .map(|row| row[..per_speed].to_vec())
                .collect(),
        }
    }

    fn empty(table: Vec<Vec<[f64; COLS]>>) -> Self {
        Self {
            names: Vec::new(),
            colors: Vec::new(),
            markers: Vec::new(),
            table,
        }
    }

    /// How many series each Index plot has.
    fn width(&self) -> usize {
        self.names.len()
    }

    /// Index `j` of every series, row by row.
    fn rows(&self, j: usize) -> Vec<f64> {
        self.table
            .iter()
            .flat_map(|row| row.iter().map(move |v| v[j]))
            .collect()
    }
}

/// One speed's series, `label` naming it (its speed, or what stands for every speed): name,
/// how much lighter than the speed's colour, marker. One per seed, or with more than
/// [`SEED_CURVES`] seeds the band's edges and the median between them.
fn series_of(scenario: &Scenario, label: &str) -> Vec<(String, f64, MarkerShape)> {
    let n_seeds = scenario.seeds.len();
    if n_seeds > SEED_CURVES {
        let spread = format!("{label} · min–max of {n_seeds} seeds");
        vec![
            (spread.clone(), 0.5, MarkerShape::Down),
            (format!("{label} · median"), 0.0, MarkerShape::Circle),
            (spread, 0.5, MarkerShape::Up),
        ]
    } else {
        (scenario.seeds.iter().enumerate())
            .map(|(ei, seed)| {
                let name = if n_seeds > 1 {
                    format!("{label} · seed {seed}")
                } else {
                    label.to_string()
                };
                let light = 0.55 * ei as f64 / n_seeds as f64;
                (name, light, SEED_MARKERS[ei % SEED_MARKERS.len()])
            })
            .collect()
    }
}

/// The share-weighted damage's series (`damage.speed_shares`), apart from every speed's.
const WEIGHTED_COLOR: Rgba = [190, 140, 255, 255];

/// The columns of a cell's row in the sweep plots: Index1–7, then with `[damage]` its worst
/// pseudo-damage ratio to the initial selection's (over loads and forces; NaN without).
const COLS: usize = 8;
const DAMAGE_COL: usize = 7;

/// Every cell's indexes in engineering units and its damage ratio,
/// values[point][cell][column]; a diverged cell is NaN (a gap).
fn index_table(st: &StageResult) -> Vec<Vec<[f64; COLS]>> {
    st.points
        .iter()
        .map(|p| {
            p.cells
                .iter()
                .map(|c| {
                    let mut row = [f64::NAN; COLS];
                    if !c.diverged {
                        row[..DAMAGE_COL].copy_from_slice(&engineering_units(&c.indexes));
                        row[DAMAGE_COL] = c.worst_relative_damage().unwrap_or(f64::NAN);
                    }
                    row
                })
                .collect()
        })
        .collect()
}

/// Min, median and max over the seeds of each column (NaN where every seed diverged).
fn band(seeds: &[[f64; COLS]]) -> [[f64; COLS]; 3] {
    let mut out = [[f64::NAN; COLS]; 3];
    for j in 0..COLS {
        if let Some(s) = crate::method::outcome::Spread::of(seeds.iter().map(|s| s[j])) {
            (out[0][j], out[1][j], out[2][j]) = (s.min, s.median, s.max);
        }
    }
    out
}

/// The limit on index `j`, if any: its bound in the plot's unit, the title's suffix and the
/// line's legend name.
fn index_limit(scenario: &Scenario, j: usize) -> Option<(f64, String, String)> {
    let (limit, bound) =
        Limit::on_index(scenario, j).and_then(|l| l.bound(scenario).map(|b| (l, b.1)))?;
    let (suffix, name) = limit_label(limit, bound);
    Some((bound, suffix, name))
}

/// How a limit is written on its plot: the title's suffix and the line's legend name.
fn limit_label(limit: Limit, bound: f64) -> (String, String) {
    match limit {
        Limit::Index3TireLoad => (format!("< {bound}"), format!("cap {bound} (Index3)")),
        Limit::Index4TopOut => (format!("< {bound}"), format!("limit {bound} mm (tops out)")),
        Limit::Index5BumpStop => (
            format!("> −{}", -bound),
            format!("limit −{} mm (bump stop)", -bound),
        ),
        // These bound no index and are never drawn on an index plot.
        Limit::BumpStopForce | Limit::TimeOffGround | Limit::RelativeDamage => {
            (format!("< {bound}"), limit.short_name().to_string())
        }
    }
}

/// Index `j + 1`'s plot (`/<stage>/index<j+1>`): the curves, the limit line, the marks.
fn write_index_plot(
    rec: &RecordingStream,
    scenario: &Scenario,
    sp: &StagePlots,
    curves: &Curves,
    j: usize,
) -> anyhow::Result<Plot> {
    let info = &INDEX_INFO[j];
    let limit = index_limit(scenario, j);
    let plain = format!("{} · {} [{}]", info.name(), info.title, info.symbol);
    let title = match &limit {
        Some((_, suffix, _)) => format!("{plain} · {suffix}"),
        None => plain,
    };
    let sname = sp.stage().as_str();
    let base = format!("index{}", j + 1);
    let mut plot = PlotData::default();
    write_index_curves(
        rec,
        sp,
        curves,
        &path(&[sname, &base, "speeds"]),
        j,
        &mut plot,
    )?;
    if let Some((y, _, name)) = limit {
        write_limit_line(
            rec,
            sp,
            &path(&[sname, &base, "limit"]),
            y,
            &name,
            &mut plot,
        )?;
    }
    let chosen = curves.table[sp.chosen].iter().map(|v| v[j]).collect();
    sp.send_marks(rec, &[sname, &base], chosen, &mut plot)?;
    Ok(Plot {
        key: format!("sweeps/{sname}/{base}"),
        title,
        origin: path(&[sname, &base]),
        data: plot,
    })
}

/// With `[damage]`, the damage plot (`/<stage>/damage`): each cell's worst pseudo-damage
/// ratio to the initial selection's against the swept value, the cap of
/// `limits.relative_damage`, the marks (docs/model.md §11.3).
fn write_damage_plot(
    rec: &RecordingStream,
    scenario: &Scenario,
    sp: &StagePlots,
    curves: &Curves,
) -> anyhow::Result<Plot> {
    let sname = sp.stage().as_str();
    let mut plot = PlotData::default();
    // With speed_shares a point's ratio is one value over all the speeds (every speed's cell
    // holds it): the first speed's series alone, named for what they are.
    let shares = (scenario.damage.as_ref()).and_then(|d| d.speed_shares.as_ref());
    let weighted = shares.map(|_| curves.share_weighted(scenario));
    let curves = weighted.as_ref().unwrap_or(curves);
    let p = path(&[sname, "damage", "speeds"]);
    write_index_curves(rec, sp, curves, &p, DAMAGE_COL, &mut plot)?;
    let mut title = format!(
        "{} / the initial selection's (worst of loads and forces) [–]",
        damage_title(shares.is_some())
    );
    if let Some(cap) = scenario.relative_damage_cap {
        let (suffix, name) = limit_label(Limit::RelativeDamage, cap);
        title = format!("{title} · {suffix}");
        let lp = path(&[sname, "damage", "limit"]);
        write_limit_line(rec, sp, &lp, cap, &name, &mut plot)?;
    }
    let chosen = curves.table[sp.chosen]
        .iter()
        .map(|v| v[DAMAGE_COL])
        .collect();
    sp.send_marks(rec, &[sname, "damage"], chosen, &mut plot)?;
    Ok(Plot {
        key: format!("sweeps/{sname}/damage"),
        title,
        origin: path(&[sname, "damage"]),
        data: plot,
    })
}

/// The curves of column `j` (an index, or the damage), one series per speed and seed (or
/// the seeds' band), at `p`.
fn write_index_curves(
    rec: &RecordingStream,
    sp: &StagePlots,
    curves: &Curves,
    p: &EntityPath,
    j: usize,
    plot: &mut PlotData,
) -> anyhow::Result<()> {
    let n = curves.width();
    sp.send_rows(rec, p, curves.rows(j), n)?;
    send_series_style(rec, p, &curves.names, &curves.colors, 1.5, None)?;
    rec.log_static(
        p.clone(),
        &SeriesPoints::new()
            .with_names(curves.names.clone())
            .with_colors(curves.colors.clone())
            .with_markers(curves.markers.clone())
            .with_marker_sizes(vec![sp.marker; n]),
    )?;
    for si in 0..n {
        plot.series.push(
            sp.xs
                .iter()
                .zip(&curves.table)
                .map(|(&x, row)| (x as f64, row[si][j]))
                .collect(),
        );
    }
    curves.names.iter().for_each(|n| plot.name(n));
    Ok(())
}

/// A limit as a horizontal line at `y` across the view, at `p`.
fn write_limit_line(
    rec: &RecordingStream,
    sp: &StagePlots,
    p: &EntityPath,
    y: f64,
    name: &str,
    plot: &mut PlotData,
) -> anyhow::Result<()> {
    let (xr, xrf) = (sp.xr, sp.xr_f64());
    super::plot::send_sweep_rows(rec, p, &sp.axis, &[xr.0, xr.1], vec![y, y], 1)?;
    send_series_style(rec, p, &[name.to_string()], &[LIMIT_COLOR], 2.0, None)?;
    plot.series.push(vec![(xrf.0, y), (xrf.1, y)]);
    plot.name(name);
    Ok(())
}

/// The line above a stage's plots: what is fixed, the choice, the feasible range and its edges.
fn stage_header(s: &Scenario, st: &StageResult, number: usize) -> String {
    let seeds = seeds_note(s);
    if st.stage == Stage::Design {
        return design_header(st, &seeds);
    }
    format!(
        "**Stage {number} · {}** at {}: chosen **{}** ◆ — {}.{seeds}",
        st.stage.as_str(),
        fixed_text(st),
        chosen_text(st),
        feasible_text(st)
    )
}

/// What the stage holds fixed while it sweeps its parameter.
fn fixed_text(st: &StageResult) -> String {
    let p0 = &st.points[0].suspension;
    match st.stage {
        Stage::Stiffness => format!("damping {}", p0.damping_words()),
        Stage::Damping => format!("stiffness {:.1} N/mm", p0.stiffness_n_per_m / 1e3),
        Stage::Ratio => format!(
            "stiffness {:.1} N/mm, damping {:.2} N·s/mm (geometric mean)",
            p0.stiffness_n_per_m / 1e3,
            p0.mean_damping_ns_per_m() / 1e3
        ),
        Stage::Design | Stage::Map => "one design".into(),
    }
}

/// The stage's choice (a ratio with its two damping coefficients).
fn chosen_text(st: &StageResult) -> String {
    let c = &st.points[st.chosen];
    match st.stage {
        Stage::Ratio => format!(
            "{} ({:.2} / {:.2} N·s/mm)",
            value_label(st.stage, &c.suspension),
            c.suspension.tension_damping_ns_per_m / 1e3,
            c.suspension.compression_damping_ns_per_m / 1e3
        ),
        _ => value_label(st.stage, &c.suspension),
    }
}

/// The feasible range(s) and the limits at their edges, or what binds when none is.
fn feasible_text(st: &StageResult) -> String {
    if st.ranges.is_empty() {
        return format!(
            "**no feasible point** (the least violating is marked; binding: {})",
            st.binding.map_or("-", |l| l.describe())
        );
    }
    let edges: Vec<String> = st
        .ranges
        .iter()
        .map(|r| format!("{} – {}", limit_name(r.low_limit), limit_name(r.high_limit)))
        .collect();
    format!(
        "feasible **{}** (green bar; edges: {})",
        ranges_text(st.stage, &st.ranges),
        edges.join("; ")
    )
}

/// How the curves show several seeds (nothing for one seed).
fn seeds_note(s: &Scenario) -> String {
    if s.seeds.len() > SEED_CURVES {
        format!(
            " Per speed, the median of the {} seeds and the band between their min and max (▽ min, △ max).",
            s.seeds.len()
        )
    } else if s.seeds.len() > 1 {
        format!(
            " One curve per speed and seed ({} seeds: lighter colours and other markers).",
            s.seeds.len()
        )
    } else {
        String::new()
    }
}

/// The line above one design's plots: the design and whether it meets every limit.
fn design_header(st: &StageResult, seeds: &str) -> String {
    let c = &st.points[st.chosen];
    let d = &c.suspension;
    let verdict = if c.feasible {
        "meets every limit at every speed and seed".to_string()
    } else {
        format!(
            "**violates {}**",
            st.binding.map_or("a limit", |l| l.describe())
        )
    };
    format!(
        "**Design** {:.1} N/mm, tension {:.2} / compression {:.2} N·s/mm: {verdict}. One point per speed.{seeds}",
        d.stiffness_n_per_m / 1e3,
        d.tension_damping_ns_per_m / 1e3,
        d.compression_damping_ns_per_m / 1e3
    )
}
