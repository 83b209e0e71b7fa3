//! The elements that act at the corner's limits (docs/model.md §8): bump and rebound stops,
//! a tire that can leave the ground, a blow-off damper, a levelled (air) spring. Every one is
//! optional; [`Corner::default`] is the paper's linear model.
//!
//! Plain data in SI units, `Copy` (it rides in [`crate::vehicle::Vehicle`]); the functions here
//! are the scalar definitions of the forces. The kernel (`sim`) evaluates the same forces in
//! lane vectors, in the forms noted at each function.

/// Most points in one stop's force table.
pub const MAX_STOP_POINTS: usize = 16;

/// An elastomer stop: a clearance from the spring's free length and a piecewise-linear
/// force against penetration, its last slope continued.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Deformation beyond the free length at which the stop touches, m (compression for the
    /// bump stop, extension for the rebound stop).
    pub clearance_m: f64,
    /// Number of points used in `points`.
    pub len: usize,
    /// `[penetration m, force N]`, the first `[0, 0]`, penetrations and forces increasing.
    pub points: [[f64; 2]; MAX_STOP_POINTS],
}

impl Stop {
    /// A stop from its clearance and table (`[penetration m, force N]`; at most
    /// [`MAX_STOP_POINTS`], validated by the scenario).
    pub fn new(clearance_m: f64, table: &[[f64; 2]]) -> Self {
        assert!(
            (2..=MAX_STOP_POINTS).contains(&table.len()),
            "a stop table has 2..={MAX_STOP_POINTS} points"
        );
        let mut points = [[0.0; 2]; MAX_STOP_POINTS];
        points[..table.len()].copy_from_slice(table);
        Self {
            clearance_m,
            len: table.len(),
            points,
        }
    }

    pub fn table(&self) -> &[[f64; 2]] {
        &self.points[..self.len]
    }

    /// Force at penetration `p` (m), N: linear interpolation in the table, the last slope
    /// continued; 0 for `p ≤ 0`.
    pub fn force(&self, p: f64) -> f64 {
        if p <= 0.0 {
            return 0.0;
        }
        let t = self.table();
        let seg = t
            .windows(2)
            .position(|w| p <= w[1][0])
            .unwrap_or(t.len() - 2);
        let ([p0, f0], [p1, f1]) = (t[seg], t[seg + 1]);
        f0 + (f1 - f0) / (p1 - p0) * (p - p0)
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
    /// `b_i` (the first slope, then each change of slope). Equal to [`Stop::force`] for every
    /// `p` (up to rounding).
    pub fn ramps(&self) -> Vec<(f64, f64)> {
        let t = self.table();
        let mut prev = 0.0;
        t.windows(2)
            .map(|w| {
                let s = (w[1][1] - w[0][1]) / (w[1][0] - w[0][0]);
                let r = (w[0][0], s - prev);
                prev = s;
                r
            })
            .collect()
    }

    /// The steepest slope of the table, N/m (for the step-size check).
    pub fn max_slope(&self) -> f64 {
        self.table()
            .windows(2)
            .map(|w| (w[1][1] - w[0][1]) / (w[1][0] - w[0][0]))
            .fold(0.0, f64::max)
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
}

impl Corner {
    /// True when some element makes the time-domain model nonlinear beyond the damper's
    /// tension/compression switch (stops, lift-off, blow-off): the corner kernel runs, and
    /// the contact statistics are recorded. A levelled spring alone is still linear at each
    /// load.
    pub fn nonlinear(&self) -> bool {
        self.lift_off
            || self.bump_stop.is_some()
            || self.rebound_stop.is_some()
            || self.damper.is_some()
    }

    /// True when the corner is the paper's model exactly.
    pub fn is_paper(&self) -> bool {
        !self.nonlinear() && self.spring == SpringKind::Linear
    }
}
