//! The two-axle vehicle in the pitch plane (docs/model.md §10): a body that heaves and
//! pitches on a front and a rear axle, each axle two lumped corners, and the driver on an
//! optional suspended seat.
//!
//! Coordinates, all about static equilibrium: `x` along the body from the front axle,
//! positive rearwards; the body's heave `z` at its own centre of gravity (the sprung mass less
//! the seat) and its pitch `θ`, positive nose up, so that a body point at `x` moves by
//! `z + (x_b − x)·θ`; the wheels `zu_f`, `zu_r`; the seat `z_s`. Everything vertical is
//! positive up, SI units.

mod linear;
mod response;

pub use linear::{ModeLabel, PitchPlane, VehicleMode};
pub use response::{
    SpeedResponse, StationaryVehicle, VehicleResponse, stationary_vehicle_at,
    stationary_vehicle_on, transmissibility,
};

use super::corner::Corner;
use super::{Axle, G, Load, PerLoad, Suspension, Vehicle, non_negative, positive};
use crate::error::ParamError;

/// One load case as weighed: each axle's static load (both sides, unsprung masses, seat and
/// driver included) and the pitch radius of gyration of the whole sprung mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleLoads {
    pub front_axle_load_kg: f64,
    pub rear_axle_load_kg: f64,
    pub pitch_radius_of_gyration_m: f64,
}

/// One corner (wheel station) of an axle: the quarter car's corner data for that axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleCorner {
    pub unsprung_mass_kg: f64,
    pub tire_stiffness_n_per_m: f64,
    pub tire_damping_ns_per_m: f64,
    /// This axle's suspension travel limit (its Index5), m.
    pub travel_m: f64,
    /// docs/model.md §8's elements, for this axle alone.
    pub corner: Corner,
}

/// The driver's suspended seat: a point mass on a spring and damper, mounted on the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seat {
    /// Where it is mounted, from the front axle, positive rearwards, m.
    pub x_from_front_axle_m: f64,
    /// The seated person's vibrating mass with the seat's moving frame, kg.
    pub mass_kg: f64,
    pub stiffness_n_per_m: f64,
    pub damping_ns_per_m: f64,
}

/// The parts of a two-axle vehicle that do not change with the suspension design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoAxle {
    pub wheelbase_m: f64,
    pub loads: PerLoad<AxleLoads>,
    pub front: AxleCorner,
    pub rear: AxleCorner,
    pub seat: Option<Seat>,
}

/// A design of the two axles, each per corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleDesigns {
    pub front: Suspension,
    pub rear: Suspension,
}

impl AxleDesigns {
    pub fn get(&self, axle: Axle) -> &Suspension {
        match axle {
            Axle::Front => &self.front,
            Axle::Rear => &self.rear,
        }
    }

    pub fn get_mut(&mut self, axle: Axle) -> &mut Suspension {
        match axle {
            Axle::Front => &mut self.front,
            Axle::Rear => &mut self.rear,
        }
    }

    /// These designs with `axle`'s replaced by `s`.
    pub fn with(mut self, axle: Axle, s: Suspension) -> Self {
        *self.get_mut(axle) = s;
        self
    }
}

/// The sprung mass at one load: the whole (seat included, as weighed) and the body alone.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Body {
    /// The whole sprung mass: the axle loads less the unsprung masses, kg.
    pub sprung_mass_kg: f64,
    /// Its centre of gravity from the front axle (`a`), m; `b = L − a`.
    pub cg_from_front_axle_m: f64,
    /// Its pitch inertia about its centre of gravity, `m·r²`, kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// The body alone (the seat's point mass removed), kg.
    pub body_mass_kg: f64,
    /// The body alone's centre of gravity from the front axle (`x_b`), m.
    pub body_cg_from_front_axle_m: f64,
    /// The body alone's pitch inertia about its own centre of gravity (parallel axes), kg·m².
    pub body_pitch_inertia_kg_m2: f64,
    /// Each axle's sprung load (its axle load less its two unsprung masses), kg.
    pub front_sprung_kg: f64,
    pub rear_sprung_kg: f64,
}

impl Body {
    /// Olley's dynamic index `DI = r²/(a·b)` of the whole sprung mass.
    pub fn dynamic_index(&self, wheelbase_m: f64) -> f64 {
        let a = self.cg_from_front_axle_m;
        let r2 = self.pitch_inertia_kg_m2 / self.sprung_mass_kg;
        r2 / (a * (wheelbase_m - a))
    }
}

impl TwoAxle {
    pub fn axle(&self, axle: Axle) -> &AxleCorner {
        match axle {
            Axle::Front => &self.front,
            Axle::Rear => &self.rear,
        }
    }

    /// An axle's position from the front axle, m.
    pub fn axle_x_m(&self, axle: Axle) -> f64 {
        match axle {
            Axle::Front => 0.0,
            Axle::Rear => self.wheelbase_m,
        }
    }

    /// The sprung mass at `load`: where the static axle loads put it, and the body without
    /// the seat by the parallel-axis theorem.
    pub fn body(&self, load: Load) -> Body {
        let l = self.loads[load];
        let front_sprung = l.front_axle_load_kg - 2.0 * self.front.unsprung_mass_kg;
        let rear_sprung = l.rear_axle_load_kg - 2.0 * self.rear.unsprung_mass_kg;
        let m = front_sprung + rear_sprung;
        let a = self.wheelbase_m * rear_sprung / m;
        let inertia = m * l.pitch_radius_of_gyration_m * l.pitch_radius_of_gyration_m;
        let (mb, xb, ib) = match self.seat {
            None => (m, a, inertia),
            Some(s) => {
                let mb = m - s.mass_kg;
                let xb = (m * a - s.mass_kg * s.x_from_front_axle_m) / mb;
                let ib = inertia
                    - mb * (xb - a) * (xb - a)
                    - s.mass_kg * (s.x_from_front_axle_m - a) * (s.x_from_front_axle_m - a);
                (mb, xb, ib)
            }
        };
        Body {
            sprung_mass_kg: m,
            cg_from_front_axle_m: a,
            pitch_inertia_kg_m2: inertia,
            body_mass_kg: mb,
            body_cg_from_front_axle_m: xb,
            body_pitch_inertia_kg_m2: ib,
            front_sprung_kg: front_sprung,
            rear_sprung_kg: rear_sprung,
        }
    }

    /// One corner of `axle` as the quarter car sees it: half the axle's sprung load at each
    /// load case, with the axle's unsprung mass, tire and elements. The corner's static
    /// deflection, stop offsets and tire load are this corner's.
    pub fn corner_vehicle(&self, axle: Axle) -> Vehicle {
        let c = self.axle(axle);
        let half = |load| {
            let b = self.body(load);
            0.5 * match axle {
                Axle::Front => b.front_sprung_kg,
                Axle::Rear => b.rear_sprung_kg,
            }
        };
        Vehicle {
            sprung_mass_empty_kg: half(Load::Empty),
            sprung_mass_full_kg: half(Load::Full),
            unsprung_mass_kg: c.unsprung_mass_kg,
            tire_stiffness_n_per_m: c.tire_stiffness_n_per_m,
            tire_damping_ns_per_m: c.tire_damping_ns_per_m,
            corner: c.corner,
        }
    }

    /// The time the rear wheel trails the front one at `speed_m_s`, s.
    pub fn delay_s(&self, speed_m_s: f64) -> f64 {
        self.wheelbase_m / speed_m_s
    }

    /// Checks every field and that each load case's sprung mass, centre of gravity and the
    /// body's inertia (the seat removed) are physical.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("wheelbase_m", self.wheelbase_m)?;
        for (name, c) in [("front", &self.front), ("rear", &self.rear)] {
            let n = |k: &str| format!("axle.{name}.{k}");
            check(&n("unsprung_mass_kg"), c.unsprung_mass_kg)?;
            check(&n("tire_stiffness"), c.tire_stiffness_n_per_m)?;
            non_negative("tire_damping", c.tire_damping_ns_per_m)?;
            check(&n("travel_mm"), c.travel_m)?;
        }
        if let Some(s) = self.seat {
            check("seat.mass_kg", s.mass_kg)?;
            check("seat.stiffness_n_per_mm", s.stiffness_n_per_m)?;
            non_negative("seat.damping_ns_per_mm", s.damping_ns_per_m)?;
            if !s.x_from_front_axle_m.is_finite() {
                return Err(ParamError::new(
                    "seat.x_from_front_axle_m",
                    s.x_from_front_axle_m,
                    "a finite number",
                ));
            }
        }
        for (load, l) in self.loads.iter() {
            let n = |k: &str| format!("vehicle.{}.{k}", load.as_str());
            check(&n("front_axle_load_kg"), l.front_axle_load_kg)?;
            check(&n("rear_axle_load_kg"), l.rear_axle_load_kg)?;
            check(
                &n("pitch_radius_of_gyration_m"),
                l.pitch_radius_of_gyration_m,
            )?;
            let b = self.body(load);
            for (axle, sprung, given) in [
                ("front", b.front_sprung_kg, l.front_axle_load_kg),
                ("rear", b.rear_sprung_kg, l.rear_axle_load_kg),
            ] {
                if !(sprung > 0.0) {
                    return Err(ParamError::new(
                        n(&format!("{axle}_axle_load_kg")),
                        given,
                        format!(
                            "more than the axle's two unsprung masses ({axle} sprung load {sprung:.1} kg)"
                        ),
                    ));
                }
            }
            if let Some(s) = self.seat
                && !(b.body_mass_kg > 0.0 && b.body_pitch_inertia_kg_m2 > 0.0)
            {
                // With no mass left the body's inertia is undefined (0/0): say the mass only.
                let left = if b.body_mass_kg > 0.0 {
                    format!(
                        "body {:.1} kg, {:.1} kg·m²",
                        b.body_mass_kg, b.body_pitch_inertia_kg_m2
                    )
                } else {
                    format!("body {:.1} kg", b.body_mass_kg)
                };
                return Err(ParamError::new(
                    "seat.mass_kg",
                    s.mass_kg,
                    format!(
                        "a seat that leaves the body a positive mass and pitch inertia at {} load \
                         ({left})",
                        load.as_str(),
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The static forces of the linear model at `load`, from gravity alone: each axle's
    /// suspension force (both corners) and tire force (both corners), N, and the seat's
    /// spring force. Solved from the stiffness matrix, not from the loads, so that a test can
    /// check that equilibrium reproduces the weighed axle loads.
    pub fn static_forces(&self, designs: &AxleDesigns, load: Load) -> StaticForces {
        let plane = PitchPlane::new(self, designs, load);
        let q = plane.static_displacement();
        let b = self.body(load);
        let xb = b.body_cg_from_front_axle_m;
        let l = self.wheelbase_m;
        let (z, th, zf, zr) = (q[0], q[1], q[2], q[3]);
        let (kf, kr) = (
            plane.axle_stiffness(Axle::Front),
            plane.axle_stiffness(Axle::Rear),
        );
        // Compression is positive force pushing the body up.
        let front_suspension = -kf * (z + xb * th - zf);
        let rear_suspension = -kr * (z + (xb - l) * th - zr);
        StaticForces {
            front_suspension_n: front_suspension,
            rear_suspension_n: rear_suspension,
            front_tire_n: -2.0 * self.front.tire_stiffness_n_per_m * zf,
            rear_tire_n: -2.0 * self.rear.tire_stiffness_n_per_m * zr,
        }
    }
}

/// Static forces from gravity (see [`TwoAxle::static_forces`]), each positive in compression.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticForces {
    pub front_suspension_n: f64,
    pub rear_suspension_n: f64,
    pub front_tire_n: f64,
    pub rear_tire_n: f64,
}

fn check(name: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(name, v, "a finite number > 0"))
    }
}

/// Gravity, re-exported for the static solution.
pub(crate) const GRAVITY: f64 = G;
