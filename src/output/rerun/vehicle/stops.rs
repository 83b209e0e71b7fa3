//! The corner's elements in the two-axle side view, per axle that has them (docs/model.md §8),
//! drawn as the quarter car's replay draws them: the bump stop a block under the frame above
//! the axle, touching the axle's striker exactly at `d = −clearance` and red in the frames
//! where it pushes; the rebound stop a strap from the frame to the axle, red while it pulls;
//! with lift-off the wheel yellow while its tire carries no load.

use rerun::components::Radius;
use rerun::{Boxes2D, LineStrips2D, Points2D, RecordingStream, TimeColumn};

use super::super::style::Rgba;

pub(super) const CONTACT: Rgba = [230, 40, 40, 255];
pub(super) const IDLE: Rgba = [150, 150, 150, 255];
pub(super) const AIRBORNE: Rgba = [255, 215, 0, 255];
const STOP_HALF_WIDTH: f32 = 0.07;
const STRIKER_HALF: [f32; 2] = [0.12, 0.02];

/// One axle's drawn state at one frame.
pub(super) struct AxleFrame {
    /// Drawn x, the wheel centre's and the frame's height above the road, m (up).
    pub(super) x: f32,
    pub(super) wheel: f32,
    pub(super) frame: f32,
    pub(super) bump_n: f32,
    pub(super) rebound_n: f32,
    pub(super) tire_n: f32,
}

/// What one axle's elements look like as drawn (heights above the wheel centre, m).
pub(super) struct AxleStops {
    /// The striker on the axle, above the wheel centre; the block's length under the frame:
    /// the block touches the striker when the drawn gap is the gap at `d = −clearance`.
    pub(super) bump: Option<(f32, f32)>,
    /// The drawn gap at which the strap is taut (`d = +clearance`).
    pub(super) rebound: Option<f32>,
    pub(super) lift_off: bool,
}

impl AxleStops {
    /// The elements of an axle whose drawn frame-to-wheel gap is `gap(d)` at deformation `d`.
    pub(super) fn new(corner: &crate::vehicle::corner::Corner, gap: impl Fn(f32) -> f32) -> Self {
        let bump = corner.bump_stop.map(|s| {
            let touch = gap(-s.clearance_m as f32);
            let striker = (0.5 * touch).max(0.05);
            (striker, (touch - striker).max(0.02))
        });
        AxleStops {
            bump,
            rebound: corner.rebound_stop.map(|s| gap(s.clearance_m as f32)),
            lift_off: corner.lift_off,
        }
    }

    fn any(&self) -> bool {
        self.bump.is_some() || self.rebound.is_some() || self.lift_off
    }
}

/// Writes the stops of both axles under `base` (`bump_stops`, `strikers`, `rebound_stops`,
/// `wheel_contact`), one row per frame.
pub(super) fn write(
    rec: &RecordingStream,
    base: &dyn Fn(&str) -> rerun::EntityPath,
    time: &dyn Fn() -> [TimeColumn; 1],
    stops: &[AxleStops; 2],
    frames: &[[AxleFrame; 2]],
) -> anyhow::Result<()> {
    if !stops.iter().any(AxleStops::any) {
        return Ok(());
    }
    let ui = Radius::new_ui_points;
    let nf = frames.len();
    let bumps: Vec<usize> = (0..2).filter(|&a| stops[a].bump.is_some()).collect();
    if !bumps.is_empty() {
        let (mut centers, mut halves, mut colors) = (vec![], vec![], vec![]);
        let (mut s_centers, mut s_halves) = (vec![], vec![]);
        for f in frames {
            for &a in &bumps {
                let (striker, len) = stops[a].bump.expect("a bump stop");
                let x = f[a].x + 0.3;
                centers.push([x, -(f[a].frame - len / 2.0)]);
                halves.push([STOP_HALF_WIDTH, len / 2.0]);
                colors.push(if f[a].bump_n > 0.0 { CONTACT } else { IDLE });
                s_centers.push([x, -(f[a].wheel + striker)]);
                s_halves.push(STRIKER_HALF);
            }
        }
        let per = std::iter::repeat_n(bumps.len(), nf);
        rec.send_columns(
            base("bump_stops"),
            time(),
            Boxes2D::update_fields()
                .with_centers(centers)
                .with_half_sizes(halves)
                .with_colors(colors)
                .columns(per.clone())?,
        )?;
        rec.log_static(
            base("strikers"),
            &Boxes2D::update_fields()
                .with_colors([IDLE])
                .with_radii([ui(1.0)])
                .with_draw_order(24.0),
        )?;
        rec.send_columns(
            base("strikers"),
            time(),
            Boxes2D::update_fields()
                .with_centers(s_centers)
                .with_half_sizes(s_halves)
                .columns(per)?,
        )?;
    }
    let rebounds: Vec<usize> = (0..2).filter(|&a| stops[a].rebound.is_some()).collect();
    if !rebounds.is_empty() {
        let (mut strips, mut colors) = (vec![], vec![]);
        for f in frames {
            for &a in &rebounds {
                let x = f[a].x - 0.45;
                let taut = stops[a].rebound.expect("a rebound stop");
                let gap = f[a].frame - f[a].wheel;
                // Slack, the strap folds sideways by what its length exceeds the gap.
                let bow = ((taut * taut - gap * gap).max(0.0)).sqrt() / 2.0;
                let mid = (f[a].frame + f[a].wheel) / 2.0;
                strips.push(vec![[x, -f[a].frame], [x - bow, -mid], [x, -f[a].wheel]]);
                colors.push(if f[a].rebound_n > 0.0 { CONTACT } else { IDLE });
            }
        }
        rec.log_static(
            base("rebound_stops"),
            &LineStrips2D::update_fields()
                .with_radii([ui(2.0)])
                .with_draw_order(24.0),
        )?;
        rec.send_columns(
            base("rebound_stops"),
            time(),
            LineStrips2D::update_fields()
                .with_strips(strips)
                .with_colors(colors)
                .columns(std::iter::repeat_n(rebounds.len(), nf))?,
        )?;
    }
    let lifting: Vec<usize> = (0..2).filter(|&a| stops[a].lift_off).collect();
    if !lifting.is_empty() {
        let (mut pos, mut colors) = (vec![], vec![]);
        for f in frames {
            for &a in &lifting {
                pos.push([f[a].x, -f[a].wheel]);
                colors.push(if f[a].tire_n <= 0.0 {
                    AIRBORNE
                } else {
                    [0, 0, 0, 0]
                });
            }
        }
        rec.log_static(
            base("wheel_contact"),
            &Points2D::update_fields()
                .with_radii([0.2])
                .with_draw_order(12.0),
        )?;
        rec.send_columns(
            base("wheel_contact"),
            time(),
            Points2D::update_fields()
                .with_positions(pos)
                .with_colors(colors)
                .columns(std::iter::repeat_n(lifting.len(), nf))?,
        )?;
    }
    Ok(())
}
