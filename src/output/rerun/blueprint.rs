//! The layouts, written by hand (see the module documentation): a tree of [`Node`]s, sent as
//! the recording's active and default blueprint, and where the legends go.

use anyhow::Context;
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::external::re_sdk_types::datatypes as dt;
use rerun::{
    AsComponents, EntityPath, RecordingStream, RecordingStreamBuilder, SerializedComponentBatch,
};

use super::style::{name_uuid, uuid_string};

pub(super) struct ViewNode {
    key: String,
    class: &'static str,
    name: String,
    origin: EntityPath,
    contents: Vec<String>,
    properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
}

pub(super) enum Node {
    View(ViewNode),
    Container {
        key: String,
        kind: bpc::ContainerKind,
        name: String,
        children: Vec<Node>,
        active: Option<usize>,
        columns: Option<u32>,
        /// Row shares (vertical) or column shares (horizontal).
        shares: Option<Vec<f32>>,
    },
}

impl Node {
    fn blueprint_path(&self) -> String {
        match self {
            Node::View(v) => format!("view/{}", uuid_string(name_uuid(&v.key))),
            Node::Container { key, .. } => format!("container/{}", uuid_string(name_uuid(key))),
        }
    }

    pub(super) fn view(
        key: String,
        class: &'static str,
        name: impl Into<String>,
        origin: EntityPath,
    ) -> ViewNode {
        ViewNode {
            key,
            class,
            name: name.into(),
            origin,
            contents: vec!["$origin/**".into()],
            properties: vec![],
        }
    }

    pub(super) fn tabs(
        key: String,
        name: impl Into<String>,
        children: Vec<Node>,
        active: usize,
    ) -> Node {
        let active = (!children.is_empty()).then_some(active.min(children.len().saturating_sub(1)));
        Node::Container {
            key,
            kind: bpc::ContainerKind::Tabs,
            name: name.into(),
            children,
            active,
            columns: None,
            shares: None,
        }
    }

    pub(super) fn grid(
        key: String,
        name: impl Into<String>,
        children: Vec<Node>,
        columns: u32,
    ) -> Node {
        Node::Container {
            key,
            kind: bpc::ContainerKind::Grid,
            name: name.into(),
            children,
            active: None,
            columns: Some(columns),
            shares: None,
        }
    }

    pub(super) fn horizontal(
        key: String,
        name: impl Into<String>,
        children: Vec<Node>,
        shares: Vec<f32>,
    ) -> Node {
        Node::Container {
            key,
            kind: bpc::ContainerKind::Horizontal,
            name: name.into(),
            children,
            active: None,
            columns: None,
            shares: Some(shares),
        }
    }

    pub(super) fn vertical(
        key: String,
        name: impl Into<String>,
        children: Vec<Node>,
        shares: Vec<f32>,
    ) -> Node {
        Node::Container {
            key,
            kind: bpc::ContainerKind::Vertical,
            name: name.into(),
            children,
            active: None,
            columns: None,
            shares: Some(shares),
        }
    }
}

impl ViewNode {
    pub(super) fn with_property(
        mut self,
        name: &'static str,
        archetype: &dyn AsComponents,
    ) -> Self {
        self.properties
            .push((name, archetype.as_serialized_batches()));
        self
    }

    pub(super) fn with_contents(mut self, extra: impl IntoIterator<Item = String>) -> Self {
        self.contents.extend(extra);
        self
    }

    /// A time-series view with a fixed x range (in the timeline's own integer units) and a
    /// legend in `corner`.
    pub(super) fn plot(
        key: String,
        name: impl Into<String>,
        origin: EntityPath,
        x: (i64, i64),
        corner: bpc::Corner2D,
        legend: bool,
    ) -> Self {
        let range = dt::TimeRange {
            start: dt::TimeRangeBoundary::Absolute(dt::TimeInt(x.0)),
            end: dt::TimeRangeBoundary::Absolute(dt::TimeInt(x.1)),
        };
        Node::view(key, "TimeSeries", name, origin)
            .with_property(
                "TimeAxis",
                &bpa::TimeAxis::new()
                    .with_link(bpc::LinkAxis::Independent)
                    .with_view_range(bpc::TimeRange(range)),
            )
            .with_property(
                "PlotLegend",
                &bpa::PlotLegend::new()
                    .with_corner(corner)
                    .with_visible(legend),
            )
    }
}

fn log_node(bp: &RecordingStream, node: &Node) -> anyhow::Result<()> {
    match node {
        Node::View(v) => {
            let p = node.blueprint_path();
            bp.log(
                format!("{p}/ViewContents"),
                &bpa::ViewContents::new(
                    v.contents
                        .iter()
                        .map(|q| bpc::QueryExpression(q.clone().into())),
                ),
            )?;
            bp.log(
                p.as_str(),
                &bpa::ViewBlueprint::new(bpc::ViewClass(v.class.into()))
                    .with_display_name(v.name.clone())
                    .with_space_origin(v.origin.to_string()),
            )?;
            for (name, batches) in &v.properties {
                bp.log_serialized_batches(format!("{p}/{name}"), false, batches.iter().cloned())?;
            }
        }
        Node::Container {
            kind,
            name,
            children,
            active,
            columns,
            shares,
            ..
        } => {
            for c in children {
                log_node(bp, c)?;
            }
            let mut arch = bpa::ContainerBlueprint::new(*kind)
                .with_display_name(name.clone())
                .with_contents(
                    children
                        .iter()
                        .map(|c| bpc::IncludedContent(c.blueprint_path().into())),
                );
            if let Some(i) = active {
                arch = arch.with_active_tab(bpc::ActiveTab(
                    children[*i].blueprint_path().as_str().into(),
                ));
            }
            if let Some(n) = columns {
                arch = arch.with_grid_columns(bpc::GridColumns(dt::UInt32(*n)));
            }
            if let Some(sh) = shares {
                if *kind == bpc::ContainerKind::Vertical {
                    arch = arch.with_row_shares(sh.iter().map(|&v| bpc::RowShare(dt::Float32(v))));
                } else {
                    arch =
                        arch.with_col_shares(sh.iter().map(|&v| bpc::ColumnShare(dt::Float32(v))));
                }
            }
            bp.log(node.blueprint_path(), &arch)?;
        }
    }
    Ok(())
}

/// Sends `root` as the recording's active and default layout, on `timeline`, time paused,
/// side panels folded.
pub(super) fn send_blueprint(
    rec: &RecordingStream,
    app: &'static str,
    blueprint_id: &str,
    root: &Node,
    timeline: &str,
) -> anyhow::Result<()> {
    let (bp, storage) = RecordingStreamBuilder::new(app)
        .recording_id(blueprint_id)
        .blueprint()
        .enabled(true)
        .memory()?;
    bp.set_time_sequence("blueprint", 0);
    log_node(&bp, root)?;
    let root_id = match root {
        Node::Container { key, .. } => name_uuid(key),
        Node::View(_) => anyhow::bail!("the blueprint root must be a container"),
    };
    bp.log(
        "viewport",
        &bpa::ViewportBlueprint::new()
            .with_root_container(bpc::RootContainer(dt::Uuid { bytes: root_id }))
            .with_auto_layout(false)
            .with_auto_views(false),
    )?;
    bp.log(
        "time_panel",
        &bpa::TimePanelBlueprint::new()
            .with_timeline(timeline)
            .with_state(bpc::PanelState::Collapsed)
            .with_play_state(bpc::PlayState::Paused),
    )?;
    bp.log(
        "blueprint_panel",
        &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed),
    )?;
    bp.log(
        "selection_panel",
        &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed),
    )?;
    bp.flush_blocking()?;
    let msgs: Vec<LogMsg> = storage.take();
    let id = msgs
        .iter()
        .find_map(|m| {
            if let LogMsg::SetStoreInfo(i) = m {
                Some(i.info.store_id.clone())
            } else {
                None
            }
        })
        .context("the blueprint stream has no store info")?;
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id: id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

/// The legend corner that covers the fewest plotted points, and how many it covers. `series`
/// are polylines in plot coordinates, `x` the view's x range; the legend has `entries` lines
/// of at most `chars` characters. Sizes assume a plot of about 440 × 220 points (a 3 × 3 grid
/// on a laptop screen).
fn legend_fit(
    series: &[Vec<(f64, f64)>],
    x: (f64, f64),
    entries: usize,
    chars: usize,
) -> (bpc::Corner2D, usize) {
    use bpc::Corner2D as C;
    let ys: Vec<f64> = series
        .iter()
        .flatten()
        .map(|p| p.1)
        .filter(|y| y.is_finite())
        .collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
            (a.min(y), b.max(y))
        });
    if !lo.is_finite() || !hi.is_finite() {
        return (C::RightTop, 0);
    }
    let span = if hi > lo { hi - lo } else { 1.0 };
    let xs = if x.1 > x.0 { x.1 - x.0 } else { 1.0 };
    let w = ((chars as f64 * 7.0 + 40.0) / 440.0).min(0.95);
    let h = ((entries as f64 * 21.0 + 12.0) / 220.0).min(0.95);
    let boxes = [
        (C::RightTop, (1.0 - w, 1.0), (1.0 - h, 1.0)),
        (C::LeftTop, (0.0, w), (1.0 - h, 1.0)),
        (C::RightBottom, (1.0 - w, 1.0), (0.0, h)),
        (C::LeftBottom, (0.0, w), (0.0, h)),
    ];
    let mut counts = [0usize; 4];
    for s in series {
        let pts: Vec<(f64, f64)> = s
            .iter()
            .map(|p| ((p.0 - x.0) / xs, (p.1 - lo) / span))
            .collect();
        let mut visit = |u: f64, v: f64| {
            if u.is_finite() && v.is_finite() {
                for (k, (_, bu, bv)) in boxes.iter().enumerate() {
                    if u >= bu.0 && u <= bu.1 && v >= bv.0 && v <= bv.1 {
                        counts[k] += 1;
                    }
                }
            }
        };
        for w2 in pts.windows(2) {
            for i in 0..16 {
                let f = i as f64 / 16.0;
                visit(
                    w2[0].0 + f * (w2[1].0 - w2[0].0),
                    w2[0].1 + f * (w2[1].1 - w2[0].1),
                );
            }
        }
        if let Some(&(u, v)) = pts.last() {
            visit(u, v);
        }
    }
    let best = (0..4).min_by_key(|&k| counts[k]).unwrap_or(0);
    (boxes[best].0, counts[best])
}

/// The pieces of one sweep plot: the curves (for the legend placement) and how many names.
#[derive(Default)]
pub(super) struct PlotData {
    pub(super) series: Vec<Vec<(f64, f64)>>,
    /// Legend lines.
    names: Vec<String>,
}

impl PlotData {
    pub(super) fn name(&mut self, n: &str) {
        if !self.names.iter().any(|m| m == n) {
            self.names.push(n.to_string());
        }
    }

    pub(super) fn fit(&self, x: (f64, f64)) -> (bpc::Corner2D, usize) {
        legend_fit(
            &self.series,
            x,
            self.names.len(),
            self.names
                .iter()
                .map(|n| n.chars().count())
                .max()
                .unwrap_or(0),
        )
    }
}

/// One sweep plot before its view is made: the view's key, title and origin, and what it draws.
pub(super) struct Plot {
    pub(super) key: String,
    pub(super) title: String,
    pub(super) origin: EntityPath,
    pub(super) data: PlotData,
}

impl Plot {
    /// Its time-series view over `xr`, the legend (if shown) in `corner`.
    pub(super) fn view(self, xr: (i64, i64), corner: bpc::Corner2D, legend: bool) -> ViewNode {
        ViewNode::plot(self.key, self.title, self.origin, xr, corner, legend)
    }
}

/// Plots of one kind: the legend is shown once, in the plot and corner where it hides least.
pub(super) fn place_legend(plots: Vec<Plot>, xr: (i64, i64)) -> Vec<ViewNode> {
    let fits: Vec<(bpc::Corner2D, usize)> = plots
        .iter()
        .map(|p| p.data.fit((xr.0 as f64, xr.1 as f64)))
        .collect();
    let best = (0..fits.len()).min_by_key(|&i| fits[i].1).unwrap_or(0);
    plots
        .into_iter()
        .enumerate()
        .map(|(i, plot)| plot.view(xr, fits[i].0, i == best))
        .collect()
}
