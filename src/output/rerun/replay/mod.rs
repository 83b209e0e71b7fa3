//! The animated quarter car of `timeseries.rrd`: per traced group, rows of cars (start and
//! chosen, empty and full) driving over the road, one row per frame.
//!
//! By what they do: `frames` gathers what a group's replay needs while its blocks arrive,
//! `scene` draws the cars and their motion, `stops` the corner's elements, `car` says what the
//! car looks like; this file lays out a replay's tab.

mod car;
mod frames;
mod scene;
mod stops;

use rerun::RecordingStream;
use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::external::re_sdk_types::datatypes as dt;

pub(super) use frames::Replay;
pub(super) use scene::Group;
use scene::{Scene, cars};

use super::blueprint::Node;
use super::style::{capitalise, path};
use crate::method::plan::Stage;
use crate::vehicle::Load;

impl Replay {
    /// Writes the replay of the group whose blocks have all arrived.
    ///
    /// One set of entities per group holds four rows of cars (start and chosen, empty and
    /// full); the blueprint shows the empty rows in one 2D view and the full rows in another.
    /// Everything is drawn relative to a moving average of the road (a camera that follows the
    /// slow rise and fall of the road), so the exaggeration can make the suspension's motion
    /// visible.
    pub(super) fn write(&self, rec: &RecordingStream, group: &Group) -> anyhow::Result<()> {
        let cars = cars(group.runs);
        if cars.is_empty() {
            return Ok(());
        }
        let scene = Scene::new(self, group, cars);
        scene.write_shapes(rec)?;
        scene.write_motion(rec)?;
        if !self.forces.is_empty() {
            let corner = &group.vehicle.corner;
            if let Some(stop) = corner.bump_stop {
                scene.write_bump_stops(rec, stop.clearance_m)?;
            }
            if let Some(stop) = corner.rebound_stop {
                scene.write_rebound_stops(rec, stop.clearance_m)?;
            }
            if corner.lift_off {
                scene.write_lift_off(rec)?;
            }
        }
        scene.write_info(rec)
    }
}

/// The replay tab of one stage, speed and seed: the empty rows, the full rows (each in its own
/// 2D view) and the text about the replay.
pub(super) fn blueprint_row(stage: Stage, tag: &str, title: &str) -> Node {
    let sname = stage.as_str();
    let mut row = Vec::new();
    for (li, load) in Load::BOTH.iter().enumerate() {
        // Rows 2·li (start) and 2·li + 1 (chosen) of the group's entities; one design has one row.
        let top = car::row_y(2 * li) - car::LABEL - 0.2;
        let bottom = car::row_y(2 * li + (stage != Stage::Design) as usize) + 0.35;
        let bounds = dt::Range2D {
            x_range: [-car::VIEW_HALF_WIDTH as f64, car::VIEW_HALF_WIDTH as f64].into(),
            y_range: [top as f64, bottom as f64].into(),
        };
        let view = Node::view(
            format!("replay/{sname}/{tag}/{}", load.as_str()),
            "2D",
            format!(
                "Replay · {} · {title} · {}",
                capitalise(sname),
                load.as_str()
            ),
            path(&["replay", sname, tag]),
        )
        .with_property(
            "VisualBounds2D",
            &bpa::VisualBounds2D::new(bpc::VisualBounds2D(bounds)),
        );
        row.push(Node::View(view));
    }
    let info = Node::view(
        format!("replay_info/{sname}/{tag}"),
        "TextDocument",
        "About this replay",
        path(&["replay_info", sname, tag]),
    );
    row.push(Node::View(info));
    Node::horizontal(
        format!("replay/{sname}/{tag}/row"),
        title.to_string(),
        row,
        vec![2.0, 2.0, 1.0],
    )
}
