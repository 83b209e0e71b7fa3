//! What the replayed quarter car looks like: its geometry, m (y up; the 2D view's y points
//! down, so it is negated when logged), and the colours of its wheel and stops.

use crate::output::rerun::style::Rgba;

pub(super) const ROW_PITCH: f32 = 2.0;
/// Extra space between the empty rows and the full rows (they are shown in separate views).
pub(super) const LOAD_GAP: f32 = 4.0;
/// Height of a row's road line in the 2D view (y down).
pub(super) fn row_y(slot: usize) -> f32 {
    slot as f32 * ROW_PITCH + if slot >= 2 { LOAD_GAP } else { 0.0 }
}
/// Height of the labels above the road.
pub(super) const LABEL: f32 = BODY + BODY_HALF[1] + 0.42;
pub(super) const WHEEL_R: f32 = 0.22;
pub(super) const AXLE_HALF: [f32; 2] = [0.30, 0.07];
pub(super) const SPRING_REST: f32 = 0.45;
pub(super) const BODY_HALF: [f32; 2] = [0.55, 0.14];
pub(super) const SPRING_X: f32 = -0.22;
pub(super) const DAMPER_X: f32 = 0.22;
/// Lengths of the damper cylinder (hanging from the body) and rod (standing on the axle).
pub(super) const CYLINDER: f32 = 0.30;
pub(super) const ROD: f32 = 0.36;
/// Height of the axle top (spring seat) above the road at rest.
pub(super) const SEAT: f32 = WHEEL_R + AXLE_HALF[1];
/// Height of the body centre above the road at rest.
pub(super) const BODY: f32 = SEAT + SPRING_REST + BODY_HALF[1];
pub(super) const VIEW_HALF_WIDTH: f32 = 1.5;
/// The largest exaggerated displacement drawn, m.
pub(super) const MAX_DRAWN: f64 = 0.28;
/// The bump stop: an elastomer block hanging from the body between spring and damper.
pub(super) const BUMP_STOP_HALF_WIDTH: f32 = 0.05;
/// The rebound stop: a strap from body to axle beside the bump stop, folded in
/// `STRAP_LEGS` legs while slack.
pub(super) const STRAP_X: f32 = 0.10;
pub(super) const STRAP_LEGS: usize = 4;
/// The shortest block or strap drawn, m (a stop whose clearance is beyond the drawing).
pub(super) const MIN_PART: f32 = 0.02;

/// A stop out of contact, a stop in contact, a wheel on the ground, a wheel in the air.
pub(super) const STOP_FREE: Rgba = [130, 130, 138, 255];
pub(super) const STOP_CONTACT: Rgba = [230, 40, 40, 255];
pub(super) const WHEEL: Rgba = [70, 70, 78, 255];
pub(super) const WHEEL_AIRBORNE: Rgba = [255, 225, 0, 255];
