//! The corner's elements on each car (docs/model.md §8), one row per frame: the bump stop,
//! the rebound stop, and with lift-off the wheel's radius and colour. Only a scenario with such
//! elements gets these entities; the paper's replay is unchanged.
//!
//! The drawn gap between the body's underside and the axle's top is SPRING_REST + zs − zu
//! (drawn), the deformation d = zs − zu − Δ.

use rerun::components::Radius;
use rerun::{Boxes2D, LineStrips2D, RecordingStream};

use super::car::{self, STOP_CONTACT, STOP_FREE, WHEEL, WHEEL_AIRBORNE};
use super::scene::Scene;
use crate::output::rerun::style::Rgba;

impl Scene<'_> {
    /// Static suspension deflection Δ of each car (its stiffness at its load).
    fn static_deflections(&self) -> Vec<f64> {
        let vehicle = self.group.vehicle;
        self.cars
            .iter()
            .map(|&(i, _)| {
                let r = &self.group.runs[i];
                vehicle.static_deflection_m(r.suspension.stiffness_n_per_m, r.load)
            })
            .collect()
    }

    /// The bump stop: a block hanging from the body, red in the frames it pushes.
    pub(super) fn write_bump_stops(
        &self,
        rec: &RecordingStream,
        clearance_m: f64,
    ) -> anyhow::Result<()> {
        let (nf, n) = (self.frames(), self.cars.len());
        // The block touches the axle where −d = clearance: its height is the gap there.
        let h: Vec<f32> = self
            .static_deflections()
            .iter()
            .map(|d| {
                (car::SPRING_REST + ((d - clearance_m) * self.scale) as f32).max(car::MIN_PART)
            })
            .collect();
        rec.log_static(
            self.base("bump_stops"),
            &Boxes2D::update_fields()
                .with_half_sizes(h.iter().map(|h| [car::BUMP_STOP_HALF_WIDTH, h / 2.0]))
                .with_radii([Radius::new_ui_points(1.0)])
                .with_draw_order(17.0),
        )?;
        let mut centers = Vec::with_capacity(nf * n);
        let mut colors = Vec::with_capacity(nf * n);
        for f in 0..nf {
            for (k, &(i, _)) in self.cars.iter().enumerate() {
                let (zs, _) = self.drawn(f, i);
                let underside = car::BODY - car::BODY_HALF[1] + zs;
                centers.push([0.0, self.rows[k] - (underside - h[k] / 2.0)]);
                colors.push(contact(self.replay.forces[i][f][0] > 0.0));
            }
        }
        rec.send_columns(
            self.base("bump_stops"),
            self.time(),
            Boxes2D::update_fields()
                .with_centers(centers)
                .with_colors(colors)
                .columns(std::iter::repeat_n(n, nf))?,
        )?;
        Ok(())
    }

    /// The rebound stop: a strap from body to axle, folded while slack, red while it pulls.
    pub(super) fn write_rebound_stops(
        &self,
        rec: &RecordingStream,
        clearance_m: f64,
    ) -> anyhow::Result<()> {
        let (nf, n) = (self.frames(), self.cars.len());
        // The strap is taut where d = clearance: its length is the gap there.
        let len: Vec<f32> = self
            .static_deflections()
            .iter()
            .map(|d| {
                (car::SPRING_REST + ((d + clearance_m) * self.scale) as f32).max(car::MIN_PART)
            })
            .collect();
        rec.log_static(
            self.base("rebound_stops"),
            &LineStrips2D::update_fields()
                .with_radii([Radius::new_ui_points(1.5)])
                .with_draw_order(16.0),
        )?;
        let mut strips = Vec::with_capacity(nf * n);
        let mut colors = Vec::with_capacity(nf * n);
        for f in 0..nf {
            for (k, &(i, _)) in self.cars.iter().enumerate() {
                strips.push(self.strap(f, i, self.rows[k], len[k]));
                colors.push(contact(self.replay.forces[i][f][1] > 0.0));
            }
        }
        rec.send_columns(
            self.base("rebound_stops"),
            self.time(),
            LineStrips2D::update_fields()
                .with_strips(strips)
                .with_colors(colors)
                .columns(std::iter::repeat_n(n, nf))?,
        )?;
        Ok(())
    }

    /// Run `i`'s strap of length `len` at frame `f` on the row at `y0`: slack, it is folded in
    /// legs of len/n each, whose sideways reach makes up the length.
    fn strap(&self, f: usize, i: usize, y0: f32, len: f32) -> Vec<[f32; 2]> {
        let (zs, zu) = self.drawn(f, i);
        let top = car::BODY - car::BODY_HALF[1] + zs;
        let gap = (car::SPRING_REST + zs - zu).max(0.0);
        let n = car::STRAP_LEGS;
        let reach = (len * len - gap * gap).max(0.0).sqrt() / n as f32;
        (0..=n)
            .map(|m| {
                let x = if m == 0 || m == n {
                    0.0
                } else if m % 2 == 1 {
                    reach / 2.0
                } else {
                    -reach / 2.0
                };
                [car::STRAP_X + x, y0 - (top - gap * m as f32 / n as f32)]
            })
            .collect()
    }

    /// Tire lift-off: on the ground the tire touches the road (its radius grows as it
    /// unloads, from the static radius); off the ground it has its free radius, at most down
    /// to the road, and is yellow.
    pub(super) fn write_lift_off(&self, rec: &RecordingStream) -> anyhow::Result<()> {
        let (nf, n) = (self.frames(), self.cars.len());
        let vehicle = self.group.vehicle;
        let mut radii = Vec::with_capacity(nf * n);
        let mut colors = Vec::with_capacity(nf * n);
        for f in 0..nf {
            for &(i, _) in &self.cars {
                let load = self.group.runs[i].load;
                let free = vehicle.static_tire_load_n(load) / vehicle.tire_stiffness_n_per_m;
                let above = self.replay.frames[i][f].1 - self.replay.frame_road[f];
                let airborne = self.replay.forces[i][f][2] <= 0.0;
                let grow = if airborne { above.min(free) } else { above };
                radii.push(car::WHEEL_R + (grow.max(0.0) * self.scale) as f32);
                colors.push(if airborne { WHEEL_AIRBORNE } else { WHEEL });
            }
        }
        rec.send_columns(
            self.base("wheels"),
            self.time(),
            rerun::Points2D::update_fields()
                .with_radii(radii)
                .with_colors(colors)
                .columns(std::iter::repeat_n(n, nf))?,
        )?;
        Ok(())
    }
}

/// A stop's colour: in contact or not.
fn contact(on: bool) -> Rgba {
    if on { STOP_CONTACT } else { STOP_FREE }
}
