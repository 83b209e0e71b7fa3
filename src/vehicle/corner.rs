//! The elements that act at the corner's limits (docs/model.md §8): bump and rebound stops,
//! a tire that can leave the ground, a blow-off damper, a levelled (air) spring, and a
//! measured damper and spring (their curves, §8.10). Every one is optional;
//! [`Corner::default`] is the paper's linear model.
//!
//! Plain data in SI units, `Copy` (it rides in [`crate::vehicle::Vehicle`]); the functions here
//! are the scalar definitions of the forces. The kernel (`sim`) evaluates the same forces in
//! lane vectors, in the forms noted at each function.

/// Most points in one stop's force table (a [`Curve`] holds it).
pub const MAX_STOP_POINTS: usize = 16;
const _: () = assert!(MAX_STOP_POINTS <= MAX_PART_POINTS);

/// An elastomer stop: a clearance from the spring's free length and a piecewise-linear
/// force against penetration, its last slope continued.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Deformation beyond the free length at which the stop touches, m (compression for the
    /// bump stop, extension for the rebound stop).
    pub clearance_m: f64,
    /// `[penetration m, force N]`, the first `[0, 0]`, penetrations and forces increasing.
    curve: Curve,
}

impl Stop {
    /// A stop from its clearance and table (`[penetration m, force N]`; at most
    /// [`MAX_STOP_POINTS`], validated by the scenario).
    pub fn new(clearance_m: f64, table: &[[f64; 2]]) -> Self {
        assert!(
            (2..=MAX_STOP_POINTS).contains(&table.len()),
            "a stop table has 2..={MAX_STOP_POINTS} points"
        );
        Self {
            clearance_m,
            curve: Curve::new(table),
        }
    }

    pub fn table(&self) -> &[[f64; 2]] {
        self.curve.table()
    }

    /// Force at penetration `p` (m), N: linear interpolation in the table, the last slope
    /// continued; 0 for `p ≤ 0`.
    pub fn force(&self, p: f64) -> f64 {
        if p <= 0.0 { 0.0 } else { self.curve.value(p) }
    }

    /// Energy stored at penetration `p`, J: the integral of [`Stop::force`] from 0, segment
    /// by segment (trapezoids are exact on a linear segment).
    pub fn energy(&self, p: f64) -> f64 {
        let t = self.table();
        let mut e = 0.0;
        for (i, w) in t.windows(2).enumerate() {
            let p0 = w[0][0];
            if p <= p0 {
                break;
            }
            let end = if i + 2 == t.len() { p } else { p.min(w[1][0]) };
            e += 0.5 * (self.force(p0) + self.force(end)) * (end - p0);
        }
        e
    }

    /// The table as a sum of ramps, the form the kernel evaluates:
    /// `F(p) = Σ_i b_i·max(0, p − p_i)` over the segment starts `p_i` with slope increments
    /// `b_i` (the first slope, then each change of slope): the curve's ramps about its start.
    /// Equal to [`Stop::force`] for every `p` (up to rounding).
    pub fn ramps(&self) -> Vec<(f64, f64)> {
        let r = self.curve.ramps();
        std::iter::once((0.0, r.slope_right)).chain(r.up).collect()
    }

    /// The steepest slope of the table, N/m (for the step-size check).
    pub fn max_slope(&self) -> f64 {
        self.curve.max_slope()
    }
}

/// A two-stage (blow-off) damper: beyond the knee velocity the force grows with
/// `slope_after_knee` times the coefficient of its direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlowOff {
    /// Knee in tension (extension, `v > 0`), m/s.
    pub tension_knee_m_s: f64,
    /// Knee in compression (`v ≤ 0`), as a positive speed, m/s.
    pub compression_knee_m_s: f64,
    /// Slope after the knee as a fraction of the coefficient, –.
    pub slope_after_knee: f64,
}

impl BlowOff {
    /// The damper force (positive in extension) at relative velocity `v` with coefficient `c`
    /// of that direction: `c·(vc + s·(v − vc))`, `vc = clamp(v, −knee_c, knee_t)`.
    pub fn force(&self, c: f64, v: f64) -> f64 {
        let vc = v.max(-self.compression_knee_m_s).min(self.tension_knee_m_s);
        c * (vc + self.slope_after_knee * (v - vc))
    }
}

/// Most points in a measured part's table (a damper's force–velocity curve, a spring's
/// force–deflection curve).
pub const MAX_PART_POINTS: usize = 64;

/// A breakpoint of a curve as a ramp: where it starts and its change of slope.
pub type Ramp = (f64, f64);

/// A measured part's curve `y(x)`: piecewise linear through its points, which include
/// `(0, 0)` and increase strictly in both columns, the first and the last slope continued
/// beyond the ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curve {
    len: usize,
    points: [[f64; 2]; MAX_PART_POINTS],
}

/// A curve as the kernel evaluates it, about its point `(0, 0)`:
/// `y(x) = s·x + Σ_up Δ_i·max(0, x − x_i) − Σ_down d_i·max(0, x_i − x)`, with `s` the slope
/// right of 0 for `x > 0` and left of it for `x ≤ 0`. The up ramps start at the breakpoints
/// right of 0 (ascending), the down ramps at those left of it (descending); each `Δ`, `d` is
/// the change of slope going outwards from 0.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CurveRamps {
    pub slope_right: f64,
    pub slope_left: f64,
    pub up: Vec<(f64, f64)>,
    pub down: Vec<(f64, f64)>,
}

impl Curve {
    /// The curve through `table` (`[x, y]`, 2..=[`MAX_PART_POINTS`] points, validated by the
    /// scenario: `(0, 0)` among them, both columns strictly increasing).
    pub fn new(table: &[[f64; 2]]) -> Self {
        assert!(
            (2..=MAX_PART_POINTS).contains(&table.len()),
            "a part's table has 2..={MAX_PART_POINTS} points"
        );
        let mut points = [[0.0; 2]; MAX_PART_POINTS];
        points[..table.len()].copy_from_slice(table);
        Self {
            len: table.len(),
            points,
        }
    }

    pub fn table(&self) -> &[[f64; 2]] {
        &self.points[..self.len]
    }

    /// The segment that holds `x`: the first whose end is at or beyond it, the first and the
    /// last continued beyond the table.
    pub fn segment(&self, x: f64) -> usize {
        let t = self.table();
        t.windows(2)
            .position(|w| x <= w[1][0])
            .unwrap_or(t.len() - 2)
    }

    /// The slope of segment `seg` (from point `seg` to point `seg + 1`).
    pub fn slope_of(&self, seg: usize) -> f64 {
        let t = self.table();
        (t[seg + 1][1] - t[seg][1]) / (t[seg + 1][0] - t[seg][0])
    }

    /// `y(x)`, linear interpolation, the end slopes continued.
    pub fn value(&self, x: f64) -> f64 {
        let t = self.table();
        let seg = self.segment(x);
        let ([x0, y0], [x1, y1]) = (t[seg], t[seg + 1]);
        y0 + (y1 - y0) / (x1 - x0) * (x - x0)
    }

    /// The tangent slope `dy/dx` at `x` (at a breakpoint, the segment below it).
    pub fn slope(&self, x: f64) -> f64 {
        self.slope_of(self.segment(x))
    }

    /// The slope just above `x` (at a breakpoint, the segment beyond it).
    pub fn slope_above(&self, x: f64) -> f64 {
        let t = self.table();
        let seg = t
            .windows(2)
            .position(|w| x < w[1][0])
            .unwrap_or(t.len() - 2);
        self.slope_of(seg)
    }

    /// The `x` at which the curve reaches `y` (the curve is strictly increasing).
    pub fn inverse(&self, y: f64) -> f64 {
        let t = self.table();
        let seg = t
            .windows(2)
            .position(|w| y <= w[1][1])
            .unwrap_or(t.len() - 2);
        let ([x0, y0], [x1, y1]) = (t[seg], t[seg + 1]);
        x0 + (x1 - x0) / (y1 - y0) * (y - y0)
    }

    /// The steepest slope of the curve.
    pub fn max_slope(&self) -> f64 {
        (0..self.len - 1)
            .map(|s| self.slope_of(s))
            .fold(0.0, f64::max)
    }

    /// The curve's breakpoints about `x` (which lies in segment `s`, see [`Curve::segment`]),
    /// up and down:
    /// `y(x + d) = y(x) + slope_of(s)·d + Σ_up Δ_i·max(0, d − u_i) − Σ_down D_j·max(0, −d − l_j)`
    /// with `u_i = x_i − x` the distances to the interior points above the segment (ascending),
    /// `l_j = x − x_j` to those at or below its start (ascending), and `Δ_i`, `D_j` the changes
    /// of slope going outwards there.
    pub fn breakpoints_about(&self, x: f64) -> (Vec<Ramp>, Vec<Ramp>) {
        let t = self.table();
        let s = self.segment(x);
        let up = (s + 1..t.len() - 1)
            .map(|i| (t[i][0] - x, self.slope_of(i) - self.slope_of(i - 1)))
            .collect();
        let down = (1..=s)
            .rev()
            .map(|j| (x - t[j][0], self.slope_of(j - 1) - self.slope_of(j)))
            .collect();
        (up, down)
    }

    /// The curve as ramps about its point `(0, 0)` (see [`CurveRamps`]).
    pub fn ramps(&self) -> CurveRamps {
        let t = self.table();
        let n = t.len();
        let z = t
            .iter()
            .position(|p| p[0] == 0.0)
            .expect("a part's curve passes through (0, 0)");
        let slope_right = self.slope_of(z.min(n - 2));
        let slope_left = if z > 0 {
            self.slope_of(z - 1)
        } else {
            slope_right
        };
        let up = (z + 1..n - 1)
            .map(|i| (t[i][0], self.slope_of(i) - self.slope_of(i - 1)))
            .collect();
        let down = (1..z)
            .rev()
            .map(|i| (t[i][0], self.slope_of(i - 1) - self.slope_of(i)))
            .collect();
        CurveRamps {
            slope_right,
            slope_left,
            up,
            down,
        }
    }
}

/// A damper measured on the test bench: its force against the extension velocity (positive
/// in rebound), read at the rating velocity as two equivalent coefficients.
///
/// The design's coefficients `c_t`, `c_c` scale the curve: the force is `c_t·g(v)` in
/// extension and `c_c·g(v)` in compression, `g` the curve divided by its own equivalent
/// coefficient of that direction. The curve as measured is the design `c_t = F(v_r)/v_r`,
/// `c_c = |F(−v_r)|/v_r`; scaling both scales the whole curve, and moving their ratio at
/// their geometric mean scales rebound against compression (docs/model.md §8.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DamperTable {
    /// `[extension velocity m/s, force N]`.
    pub curve: Curve,
    /// Where the equivalent coefficients are read, m/s.
    pub rating_velocity_m_s: f64,
}

impl DamperTable {
    /// `c_t = F(v_r)/v_r`, N·s/m.
    pub fn tension_coefficient(&self) -> f64 {
        self.curve.value(self.rating_velocity_m_s) / self.rating_velocity_m_s
    }

    /// `c_c = |F(−v_r)|/v_r`, N·s/m.
    pub fn compression_coefficient(&self) -> f64 {
        -self.curve.value(-self.rating_velocity_m_s) / self.rating_velocity_m_s
    }

    /// The force at extension velocity `v` of the design with coefficients `ct`, `cc`, N.
    pub fn force(&self, ct: f64, cc: f64, v: f64) -> f64 {
        if v > 0.0 {
            ct * (self.curve.value(v) / self.tension_coefficient())
        } else {
            cc * (self.curve.value(v) / self.compression_coefficient())
        }
    }

    /// The steepest slope of the curve per unit of the design's coefficient (either
    /// direction's): the design of coefficient `c` is at most `c` times this steep.
    pub fn max_slope_per_coefficient(&self) -> f64 {
        let t = self.curve.table();
        (0..t.len() - 1)
            .map(|s| {
                let c = if t[s + 1][0] > 0.0 {
                    self.tension_coefficient()
                } else {
                    self.compression_coefficient()
                };
                self.curve.slope_of(s) / c
            })
            .fold(0.0, f64::max)
    }

    /// The design's slopes at zero velocity, N·s/m: in tension (just above 0) and in
    /// compression (just below), the linearisation of the frequency domain.
    pub fn zero_slopes(&self, ct: f64, cc: f64) -> (f64, f64) {
        (
            ct * self.curve.slope_above(0.0) / self.tension_coefficient(),
            cc * self.curve.slope(0.0) / self.compression_coefficient(),
        )
    }
}

/// A spring measured on the test bench: its force against the compression from its free
/// length. The design's stiffness scales the force: a design of stiffness `ks` is the curve
/// times `ks/k_nominal`, `k_nominal` the curve's own tangent rate at its full-load static
/// deflection (docs/model.md §8.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringTable {
    /// `[compression m, force N]`.
    pub curve: Curve,
    /// The unscaled curve's tangent rate at its full-load static deflection, N/m.
    pub nominal_rate_n_per_m: f64,
}

impl SpringTable {
    /// The curve, with its nominal rate under the full-load sprung mass `sprung_full_kg`.
    pub fn new(curve: Curve, sprung_full_kg: f64) -> Self {
        let d = curve.inverse(sprung_full_kg * crate::vehicle::G);
        Self {
            curve,
            nominal_rate_n_per_m: curve.slope(d),
        }
    }

    /// The scale of the design of stiffness `ks`: `ks/k_nominal`.
    pub fn scale(&self, ks: f64) -> f64 {
        ks / self.nominal_rate_n_per_m
    }

    /// The static deflection under `sprung_kg` of the design of stiffness `ks`, m.
    pub fn static_deflection_m(&self, ks: f64, sprung_kg: f64) -> f64 {
        self.curve
            .inverse(sprung_kg * crate::vehicle::G / self.scale(ks))
    }

    /// The tangent rate of the design `ks` at its static deflection under `sprung_kg`, N/m.
    pub fn tangent_rate(&self, ks: f64, sprung_kg: f64) -> f64 {
        self.scale(ks) * self.curve.slope(self.static_deflection_m(ks, sprung_kg))
    }
}

/// How the suspension spring's stiffness depends on the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SpringKind {
    /// One stiffness at both loads (the paper).
    #[default]
    Linear,
    /// An air spring with load levelling: the stiffness is proportional to the carried
    /// sprung mass, `k_empty = k_full·msE/msF`; the swept and reported stiffness is `k_full`.
    Levelled,
}

impl SpringKind {
    pub fn as_str(self) -> &'static str {
        match self {
            SpringKind::Linear => "linear",
            SpringKind::Levelled => "levelled",
        }
    }
}

/// The elements of a corner beyond the paper's linear model. The default is none of them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Corner {
    /// The tire can only push: its force is `max(0, W + kt·(zr − zu) + ct·(zr' − zu'))`.
    pub lift_off: bool,
    /// Acting in compression, touching at `d = −clearance`.
    pub bump_stop: Option<Stop>,
    /// Acting in extension, touching at `d = +clearance`.
    pub rebound_stop: Option<Stop>,
    /// A blow-off damper; `None`: the linear damper of each direction.
    pub damper: Option<BlowOff>,
    pub spring: SpringKind,
    /// A measured damper curve (excludes `damper`); `None`: the coefficients alone.
    pub damper_table: Option<DamperTable>,
    /// A measured spring curve (the kind is then `Linear`); `None`: the stiffness alone.
    pub spring_table: Option<SpringTable>,
}

impl Corner {
    /// True when some element makes the time-domain model nonlinear beyond the damper's
    /// tension/compression switch (stops, lift-off, blow-off, a measured part): the corner
    /// kernel runs, and the contact statistics are recorded. A levelled spring alone is
    /// still linear at each load.
    pub fn nonlinear(&self) -> bool {
        self.lift_off
            || self.bump_stop.is_some()
            || self.rebound_stop.is_some()
            || self.damper.is_some()
            || self.damper_table.is_some()
            || self.spring_table.is_some()
    }

    /// True when the corner's only elements are a measured damper or spring (no stop, no
    /// lift-off, no blow-off): the paper's kernel runs with their forces.
    pub fn measured_parts_only(&self) -> bool {
        (self.damper_table.is_some() || self.spring_table.is_some())
            && !self.lift_off
            && self.bump_stop.is_none()
            && self.rebound_stop.is_none()
            && self.damper.is_none()
    }

    /// True when the corner is the paper's model exactly.
    pub fn is_paper(&self) -> bool {
        !self.nonlinear() && self.spring == SpringKind::Linear
    }
}
