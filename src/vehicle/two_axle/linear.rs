//! The linear pitch-plane model: its mass, damping and stiffness matrices, its static
//! solution and its modes, labelled by their eigenvectors (docs/model.md §10.3).

use nalgebra::{Complex, DMatrix, DVector};

use super::{AxleDesigns, GRAVITY, TwoAxle};
use crate::vehicle::{Axle, Load};

/// The coordinates `[z, θ, zu_f, zu_r, z_s]` (the seat's last, where there is one).
pub const Z: usize = 0;
pub const THETA: usize = 1;
pub const ZU_FRONT: usize = 2;
pub const ZU_REAR: usize = 3;
pub const Z_SEAT: usize = 4;

/// The linear two-axle vehicle at one load: each axle's two corners lumped, the stiffness
/// acting at that load (levelled springs levelled), the dampers at their equivalent
/// symmetric coefficient, stops out of contact and the tires on the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct PitchPlane {
    pub n: usize,
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// The body alone's centre of gravity from the front axle, m.
    pub x_b: f64,
    pub wheelbase_m: f64,
    /// The seat's position, m.
    pub x_seat: Option<f64>,
    /// Per axle (front, rear): one corner's tire stiffness and damping.
    pub tire: [(f64, f64); 2],
    /// Per axle: one corner's spring stiffness at this load and equivalent damping.
    pub suspension: [(f64, f64); 2],
    /// Per axle: one corner's static tire load `W`, N.
    pub corner_load_n: [f64; 2],
}

/// Which coordinate a mode moves most.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeLabel {
    #[default]
    Bounce,
    Pitch,
    FrontWheelHop,
    RearWheelHop,
    Seat,
}

impl ModeLabel {
    pub const ALL: [ModeLabel; 5] = [
        ModeLabel::Bounce,
        ModeLabel::Pitch,
        ModeLabel::FrontWheelHop,
        ModeLabel::RearWheelHop,
        ModeLabel::Seat,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            ModeLabel::Bounce => "bounce",
            ModeLabel::Pitch => "pitch",
            ModeLabel::FrontWheelHop => "front_wheel_hop",
            ModeLabel::RearWheelHop => "rear_wheel_hop",
            ModeLabel::Seat => "seat",
        }
    }
    /// The label named `s` (as written in the tables).
    pub fn parse(s: &str) -> Option<ModeLabel> {
        ModeLabel::ALL.into_iter().find(|l| l.as_str() == s)
    }
    fn coordinate(self) -> usize {
        match self {
            ModeLabel::Bounce => Z,
            ModeLabel::Pitch => THETA,
            ModeLabel::FrontWheelHop => ZU_FRONT,
            ModeLabel::RearWheelHop => ZU_REAR,
            ModeLabel::Seat => Z_SEAT,
        }
    }
}

/// A mode found among the state matrix's roots, before it is labelled.
struct Found {
    wn: f64,
    zeta: f64,
    overdamped: bool,
    /// Each coordinate's share of the mode's kinetic energy.
    shares: Vec<f64>,
    /// The root (or an overdamped mode's two) whose shapes give its nodes.
    roots: Vec<Complex<f64>>,
}

/// One mode of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct VehicleMode {
    pub label: ModeLabel,
    /// Undamped natural frequency `|λ|/2π` (an overdamped pair: `sqrt(λ1·λ2)/2π`), Hz.
    pub frequency_hz: f64,
    /// `−Re λ/|λ|`; ≥ 1 for an overdamped pair.
    pub damping_ratio: f64,
    pub overdamped: bool,
    /// The labelled coordinate's share of the mode's kinetic energy, –.
    pub share: f64,
    /// The body's oscillation centre (where it does not move) from the front axle, m, for
    /// the bounce and pitch modes; `None` for the others or when the body does not pitch.
    pub node_from_front_axle_m: Option<f64>,
}

impl PitchPlane {
    pub fn new(v: &TwoAxle, designs: &AxleDesigns, load: Load) -> Self {
        let body = v.body(load);
        let n = if v.seat.is_some() { 5 } else { 4 };
        let xb = body.body_cg_from_front_axle_m;
        let mut mass = DMatrix::zeros(n, n);
        mass[(Z, Z)] = body.body_mass_kg;
        mass[(THETA, THETA)] = body.body_pitch_inertia_kg_m2;
        mass[(ZU_FRONT, ZU_FRONT)] = 2.0 * v.front.unsprung_mass_kg;
        mass[(ZU_REAR, ZU_REAR)] = 2.0 * v.rear.unsprung_mass_kg;
        let mut damping = DMatrix::zeros(n, n);
        let mut stiffness = DMatrix::zeros(n, n);
        // An element between coordinates: its stretch is `eᵀ·q`.
        let mut element = |e: &[f64], k: f64, c: f64| {
            let e = DVector::from_column_slice(e);
            let ee = &e * e.transpose();
            stiffness += &ee * k;
            damping += &ee * c;
        };
        let mut suspension = [(0.0, 0.0); 2];
        let mut tire = [(0.0, 0.0); 2];
        let mut corner_load_n = [0.0; 2];
        for (i, axle) in Axle::ALL.into_iter().enumerate() {
            let corner = v.corner_vehicle(axle);
            let s = designs.get(axle);
            let ks = corner.stiffness_at(s.stiffness_n_per_m, load);
            let cs = corner.linear_damping_ns_per_m(s);
            let (x, zu) = (v.axle_x_m(axle), ZU_FRONT + i);
            let mut e = vec![0.0; n];
            e[Z] = 1.0;
            e[THETA] = xb - x;
            e[zu] = -1.0;
            element(&e, 2.0 * ks, 2.0 * cs);
            let mut e = vec![0.0; n];
            e[zu] = 1.0;
            element(
                &e,
                2.0 * corner.tire_stiffness_n_per_m,
                2.0 * corner.tire_damping_ns_per_m,
            );
            suspension[i] = (ks, cs);
            tire[i] = (corner.tire_stiffness_n_per_m, corner.tire_damping_ns_per_m);
            corner_load_n[i] = corner.static_tire_load_n(load);
        }
        if let Some(seat) = v.seat {
            mass[(Z_SEAT, Z_SEAT)] = seat.mass_kg;
            let mut e = vec![0.0; n];
            e[Z_SEAT] = 1.0;
            e[Z] = -1.0;
            e[THETA] = -(xb - seat.x_from_front_axle_m);
            element(&e, seat.stiffness_n_per_m, seat.damping_ns_per_m);
        }
        PitchPlane {
            n,
            mass,
            damping,
            stiffness,
            x_b: xb,
            wheelbase_m: v.wheelbase_m,
            x_seat: v.seat.map(|s| s.x_from_front_axle_m),
            tire,
            suspension,
            corner_load_n,
        }
    }

    /// Both corners' spring stiffness of `axle`, N/m.
    pub fn axle_stiffness(&self, axle: Axle) -> f64 {
        2.0 * self.suspension[axle as usize].0
    }

    /// The static displacements under gravity, `K·q = −g·M·[1, 0, 1, 1, 1]`, m and rad.
    pub fn static_displacement(&self) -> DVector<f64> {
        let mut f = DVector::zeros(self.n);
        for i in 0..self.n {
            if i != THETA {
                f[i] = -GRAVITY * self.mass[(i, i)];
            }
        }
        self.stiffness
            .clone()
            .lu()
            .solve(&f)
            .expect("a vehicle on its springs and tires has a static position")
    }

    /// The state matrix of `[q, q']` with the road held at zero.
    pub fn state_matrix(&self) -> DMatrix<f64> {
        let n = self.n;
        let minv = DMatrix::from_diagonal(&self.mass.diagonal().map(|m| 1.0 / m));
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n))
            .copy_from(&DMatrix::identity(n, n));
        a.view_mut((n, 0), (n, n))
            .copy_from(&(-&minv * &self.stiffness));
        a.view_mut((n, n), (n, n))
            .copy_from(&(-&minv * &self.damping));
        a
    }

    /// `D(s) = s²·M + s·C + K`.
    pub fn dynamic_stiffness(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let s2 = s * s;
        DMatrix::from_fn(self.n, self.n, |i, j| {
            self.dynamic_stiffness_at(s, s2, i, j)
        })
    }

    /// Element `(i, j)` of `D(s)`, with `s2 = s·s`: the one formula of every storage of it.
    pub(super) fn dynamic_stiffness_at(
        &self,
        s: Complex<f64>,
        s2: Complex<f64>,
        i: usize,
        j: usize,
    ) -> Complex<f64> {
        let c = |m: &DMatrix<f64>| Complex::new(m[(i, j)], 0.0);
        c(&self.mass) * s2 + c(&self.damping) * s + c(&self.stiffness)
    }

    /// The shape of the mode of eigenvalue `l`: the null vector of `D(l)`, from its SVD. Where
    /// `D(l)` is not finite (coefficients so large that `l²` overflows) or the SVD does not
    /// converge, no coordinate moves (zeros): an SVD of a matrix with an infinity or a NaN
    /// never ends.
    fn shape(&self, l: Complex<f64>) -> DVector<Complex<f64>> {
        let d = self.dynamic_stiffness(l);
        let still = || DVector::zeros(self.n);
        if !d.iter().all(|x| x.re.is_finite() && x.im.is_finite()) {
            return still();
        }
        // nalgebra's own `svd` is this (its tolerance, 5 ε) with no bound on the iterations.
        let Some(svd) = d.try_svd(false, true, 5.0 * f64::EPSILON, 100_000) else {
            return still();
        };
        let vt = svd.v_t.expect("asked for V");
        let i = svd.singular_values.imin();
        vt.row(i).transpose().map(|x| x.conj())
    }

    /// The coordinates' shares of a shape's kinetic energy `M_ii·|q_i|²`.
    fn shares(&self, q: &DVector<Complex<f64>>) -> Vec<f64> {
        let e: Vec<f64> = (0..self.n)
            .map(|i| self.mass[(i, i)] * q[i].norm_sqr())
            .collect();
        let total: f64 = e.iter().sum::<f64>().max(1e-300);
        e.iter().map(|x| x / total).collect()
    }

    /// Every mode, labelled by the coordinate that moves most in it (by kinetic energy), one
    /// mode per coordinate, never by frequency order: the pairing of modes with coordinates
    /// is the one that takes the largest shares first.
    pub fn modes(&self) -> Vec<VehicleMode> {
        let eig = self.state_matrix().complex_eigenvalues();
        let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max).max(1e-300);
        let mut complex = Vec::new();
        let mut real = Vec::new();
        for l in eig.iter() {
            if l.im.abs() <= 1e-9 * scale {
                real.push(l.re);
            } else if l.im > 0.0 {
                complex.push(*l);
            }
        }
        let mut found: Vec<Found> = complex
            .iter()
            .map(|l| {
                let wn = l.norm();
                Found {
                    wn,
                    zeta: -l.re / wn,
                    overdamped: false,
                    shares: self.shares(&self.shape(*l)),
                    roots: vec![*l],
                }
            })
            .collect();
        // Real roots: an overdamped mode is two of them (the 2n roots less the complex
        // pairs are even in number), `s² + 2ζω·s + ω² = (s − r₁)(s − r₂)`. Pair first the
        // two whose shapes overlap most (the sum over the coordinates of the smaller
        // share), so that every root is in one mode even when a pair's two shapes move
        // different coordinates most.
        let mut real: Vec<(f64, Vec<f64>)> = real
            .into_iter()
            .map(|r| (r, self.shares(&self.shape(Complex::new(r, 0.0)))))
            .collect();
        let overlap = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x.min(*y)).sum::<f64>();
        while real.len() >= 2 {
            let mut best = (0, 1, f64::NEG_INFINITY);
            for i in 0..real.len() {
                for j in i + 1..real.len() {
                    let o = overlap(&real[i].1, &real[j].1);
                    if o > best.2 {
                        best = (i, j, o);
                    }
                }
            }
            let (r2, s2) = real.remove(best.1);
            let (r1, s1) = real.remove(best.0);
            let wn = (r1 * r2).abs().sqrt().max(1e-300);
            let shares = s1.iter().zip(&s2).map(|(a, b)| 0.5 * (a + b)).collect();
            found.push(Found {
                wn,
                zeta: -(r1 + r2) / (2.0 * wn),
                overdamped: true,
                shares,
                roots: vec![Complex::new(r1, 0.0), Complex::new(r2, 0.0)],
            });
        }
        // A root left alone (never, by the count above, short of rounding at the test
        // between real and complex): a critically damped mode at its own rate.
        if let Some((r, s)) = real.pop() {
            let wn = r.abs().max(1e-300);
            found.push(Found {
                wn,
                zeta: 1.0,
                overdamped: true,
                shares: s,
                roots: vec![Complex::new(r, 0.0)],
            });
        }
        // Largest share first, each mode and each coordinate taken once.
        let labels: Vec<ModeLabel> = ModeLabel::ALL
            .into_iter()
            .filter(|l| l.coordinate() < self.n)
            .collect();
        let mut pairs: Vec<(f64, usize, ModeLabel)> = Vec::new();
        for (m, f) in found.iter().enumerate() {
            for &label in &labels {
                pairs.push((f.shares[label.coordinate()], m, label));
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut taken_mode = vec![false; found.len()];
        let mut out: Vec<VehicleMode> = Vec::new();
        for (share, m, label) in pairs {
            if taken_mode[m] || out.iter().any(|o| o.label == label) {
                continue;
            }
            taken_mode[m] = true;
            let Found {
                wn,
                zeta,
                overdamped,
                roots,
                ..
            } = &found[m];
            // The node of a body mode is where its shape holds the body still: of an
            // overdamped pair, the shape of the root that moves the mode's coordinate most
            // (a real shape: its node is real too).
            let node = match label {
                ModeLabel::Bounce | ModeLabel::Pitch => {
                    let c = label.coordinate();
                    let q = roots
                        .iter()
                        .map(|r| self.shape(*r))
                        .max_by(|a, b| self.shares(a)[c].total_cmp(&self.shares(b)[c]))
                        .expect("a mode has a root");
                    let ratio = q[Z] / q[THETA];
                    (q[THETA].norm() > 1e-12 * q[Z].norm()).then_some(self.x_b + ratio.re)
                }
                _ => None,
            };
            out.push(VehicleMode {
                label,
                frequency_hz: wn / std::f64::consts::TAU,
                damping_ratio: *zeta,
                overdamped: *overdamped,
                share,
                node_from_front_axle_m: node,
            });
        }
        out.sort_by_key(|m| m.label);
        out
    }

    /// The mode labelled `label`.
    pub fn mode(&self, label: ModeLabel) -> Option<VehicleMode> {
        self.modes().into_iter().find(|m| m.label == label)
    }
}
