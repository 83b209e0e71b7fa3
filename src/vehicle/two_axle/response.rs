//! The two-axle vehicle's response to the road in the frequency domain: transmissibility with
//! the wheelbase filter, and stationary RMS values on a random road by quadrature
//! (docs/model.md §10.4).

use nalgebra::Complex;

use super::linear::{PitchPlane, THETA, Z, Z_SEAT, ZU_FRONT, ZU_REAR};
use crate::road::{Grade, Road, RoadKind, road_gain, road_pole};

/// The response to a front road displacement of 1 m at one frequency, the rear wheel's road
/// the same `L/v` later (`e^(−iωL/v)`): complex amplitudes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleResponse {
    pub frequency_hz: f64,
    /// The seat's acceleration, 1/s² (0 without a seat).
    pub seat_acceleration: Complex<f64>,
    /// The floor's acceleration at the seat's mount (at the front axle without a seat), 1/s².
    pub floor_acceleration: Complex<f64>,
    /// The body's vertical acceleration above each axle, 1/s².
    pub front_body_acceleration: Complex<f64>,
    pub rear_body_acceleration: Complex<f64>,
    /// The pitch acceleration, rad/s² per m.
    pub pitch_acceleration: Complex<f64>,
    /// Each axle's tire dynamic load coefficient `kt·(zu − zr)/W`, 1/m.
    pub front_tire_load: Complex<f64>,
    pub rear_tire_load: Complex<f64>,
    /// Each axle's suspension travel (body point − wheel), –.
    pub front_workspace: Complex<f64>,
    pub rear_workspace: Complex<f64>,
    /// The seat's travel (seat − floor), –.
    pub seat_travel: Complex<f64>,
}

/// `D(s)` factored at one frequency: the response there at any delay (speed).
pub struct Factored<'a> {
    plane: &'a PitchPlane,
    f_hz: f64,
    s: Complex<f64>,
    lu: Lu,
}

/// nalgebra's LU of `D(s)` on the stack, for the vehicle's two sizes (with and without a seat).
enum Lu {
    Four(nalgebra::linalg::LU<Complex<f64>, nalgebra::Const<4>, nalgebra::Const<4>>),
    Five(nalgebra::linalg::LU<Complex<f64>, nalgebra::Const<5>, nalgebra::Const<5>>),
}

impl PitchPlane {
    /// `D(s)` at `f_hz`, factored. On the stack: the quadrature factors it at some 24 000
    /// nodes per load and panel width, and the dynamic matrices' allocations took most of that
    /// time. nalgebra's LU is one generic algorithm for both storages, and `D(s)` has the
    /// elements [`PitchPlane::dynamic_stiffness`] has, so the values are the same bits.
    pub fn factor(&self, f_hz: f64) -> Factored<'_> {
        let s = Complex::new(0.0, std::f64::consts::TAU * f_hz);
        let s2 = s * s;
        let d = |i: usize, j: usize| self.dynamic_stiffness_at(s, s2, i, j);
        let lu = match self.n {
            4 => Lu::Four(nalgebra::SMatrix::<Complex<f64>, 4, 4>::from_fn(d).lu()),
            5 => Lu::Five(nalgebra::SMatrix::<Complex<f64>, 5, 5>::from_fn(d).lu()),
            n => unreachable!("a pitch plane has 4 or 5 coordinates, not {n}"),
        };
        Factored {
            plane: self,
            f_hz,
            s,
            lu,
        }
    }

    /// The response at `f_hz` with the rear wheel `delay_s` behind the front one.
    pub fn response(&self, f_hz: f64, delay_s: f64) -> VehicleResponse {
        self.factor(f_hz).response(delay_s)
    }
}

impl Factored<'_> {
    /// `q` of `D(s)·q = f`, NaN where `D(s)` is singular (the coordinates past the plane's
    /// zero).
    fn solve(&self, f: &[Complex<f64>; 5]) -> [Complex<f64>; 5] {
        let mut q = [Complex::new(0.0, 0.0); 5];
        macro_rules! solved {
            ($lu:expr, $n:literal) => {
                match $lu.solve(&nalgebra::SVector::<Complex<f64>, $n>::from_fn(|i, _| f[i])) {
                    Some(x) => q[..$n].copy_from_slice(x.as_slice()),
                    None => q = [Complex::new(f64::NAN, 0.0); 5],
                }
            };
        }
        match &self.lu {
            Lu::Four(lu) => solved!(lu, 4),
            Lu::Five(lu) => solved!(lu, 5),
        }
        q
    }

    /// The response with the rear wheel `delay_s` behind the front one.
    pub fn response(&self, delay_s: f64) -> VehicleResponse {
        let (p, s) = (self.plane, self.s);
        let rear_road = Complex::from_polar(1.0, -s.im * delay_s);
        let roads = [Complex::new(1.0, 0.0), rear_road];
        let mut f = [Complex::new(0.0, 0.0); 5];
        for (i, zr) in roads.iter().enumerate() {
            let (kt, ct) = p.tire[i];
            f[ZU_FRONT + i] = (s * ct + kt) * 2.0 * zr;
        }
        let q = self.solve(&f);
        let s2 = s * s;
        let at = |x: f64| q[Z] + q[THETA] * (p.x_b - x);
        let x_floor = p.x_seat.unwrap_or(0.0);
        let seat = if p.n > Z_SEAT { q[Z_SEAT] } else { at(x_floor) };
        let tire = |i: usize| {
            let (kt, _) = p.tire[i];
            (q[ZU_FRONT + i] - roads[i]) * (kt / p.corner_load_n[i])
        };
        VehicleResponse {
            frequency_hz: self.f_hz,
            seat_acceleration: if p.n > Z_SEAT {
                seat * s2
            } else {
                Complex::new(0.0, 0.0)
            },
            floor_acceleration: at(x_floor) * s2,
            front_body_acceleration: at(0.0) * s2,
            rear_body_acceleration: at(p.wheelbase_m) * s2,
            pitch_acceleration: q[THETA] * s2,
            front_tire_load: tire(0),
            rear_tire_load: tire(1),
            front_workspace: at(0.0) - q[ZU_FRONT],
            rear_workspace: at(p.wheelbase_m) - q[ZU_REAR],
            seat_travel: seat - at(x_floor),
        }
    }
}

/// Stationary RMS values of the two-axle vehicle on the random part of a road at one speed,
/// from `∫|H(ω)|²·G(ω)dω` (the delay rules out a finite Lyapunov equation).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StationaryVehicle {
    /// The seat's RMS acceleration and its ISO 2631-1 Wk-weighted RMS a_w, m/s² (0 without a
    /// seat).
    pub seat_acceleration_m_s2: f64,
    pub seat_weighted_m_s2: f64,
    /// The floor's (at the seat's mount) RMS acceleration and a_w, m/s².
    pub floor_acceleration_m_s2: f64,
    pub floor_weighted_m_s2: f64,
    pub front_body_acceleration_m_s2: f64,
    pub rear_body_acceleration_m_s2: f64,
    pub pitch_acceleration_rad_s2: f64,
    pub front_tire_load_coefficient: f64,
    pub rear_tire_load_coefficient: f64,
    pub front_workspace_m: f64,
    pub rear_workspace_m: f64,
    pub seat_travel_m: f64,
    /// The quadrature's estimated relative error (the largest over the values: the change
    /// when the panels are halved).
    pub quadrature_relative_error: f64,
}

const OUTPUTS: usize = 12;

/// `|H|²` of each output, `wk` the comfort weighting's magnitude at the response's frequency.
fn magnitudes(r: &VehicleResponse, wk: f64) -> [f64; OUTPUTS] {
    [
        r.seat_acceleration.norm_sqr(),
        r.seat_acceleration.norm_sqr() * wk * wk,
        r.floor_acceleration.norm_sqr(),
        r.floor_acceleration.norm_sqr() * wk * wk,
        r.front_body_acceleration.norm_sqr(),
        r.rear_body_acceleration.norm_sqr(),
        r.pitch_acceleration.norm_sqr(),
        r.front_tire_load.norm_sqr(),
        r.rear_tire_load.norm_sqr(),
        r.front_workspace.norm_sqr(),
        r.rear_workspace.norm_sqr(),
        r.seat_travel.norm_sqr(),
    ]
}

/// Gauss–Legendre nodes and weights on [−1, 1], five points.
const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// The highest frequency integrated, rad/s; beyond it every spectrum here falls as `1/ω²`
/// or faster and the tail is added in that form.
const OMEGA_MAX: f64 = std::f64::consts::TAU * 2000.0;

/// One speed's part of the quadrature: the rear wheel's delay, the road gains (a hybrid
/// road's grades), the tire envelope's time constant.
struct SpeedTerms {
    delay_s: f64,
    gains: Vec<f64>,
    tau: Option<f64>,
}

/// The width of the uniform panels at `delay_s`, rad/s: fine enough for the resonances and
/// the wheelbase filter's period `2π·v/L`.
fn panel_step(delay_s: f64, refine: usize) -> f64 {
    let period = std::f64::consts::TAU / delay_s;
    (period / 24.0).min(0.25) / refine as f64
}

/// Mean squares `(1/π)·∫₀^∞ |H(ω)|²·½g²/(a² + ω²)·|E(ω)|² dω` of the road
/// `zr' = −a·zr + g·w` (white noise of intensity ½, as in §7) with the tire's envelope `E`,
/// by five-point Gauss–Legendre on panels: uniform to 60 Hz ([`panel_step`]), `64·refine`
/// geometric beyond, and the tail past [`OMEGA_MAX`]. For each of `speeds`, whose panels must
/// be the same (`step`), one sum per road gain: the response at each node does not depend on
/// the grade, and `D(s)` there not on the speed, so each node factors `D(s)` once for all.
fn mean_squares(
    plane: &PitchPlane,
    speeds: &[&SpeedTerms],
    pole: f64,
    step: f64,
    refine: usize,
    weighting: &dyn Fn(f64) -> f64,
) -> Vec<Vec<[f64; OUTPUTS]>> {
    let omega_uniform = std::f64::consts::TAU * 60.0;
    let n_uniform = (omega_uniform / step).ceil() as usize;
    let n_geometric = 64 * refine;
    let ratio = (OMEGA_MAX / omega_uniform).powf(1.0 / n_geometric as f64);
    let mut edges: Vec<f64> = (0..=n_uniform)
        .map(|i| omega_uniform * i as f64 / n_uniform as f64)
        .collect();
    for i in 1..=n_geometric {
        edges.push(omega_uniform * ratio.powi(i as i32));
    }
    let spectrum = |gain: f64, tau: Option<f64>, w: f64| {
        let env = tau.map_or(1.0, |t| 1.0 / (1.0 + w * w * t * t));
        0.5 * gain * gain / (pole * pole + w * w) * env
    };
    let mut sums: Vec<Vec<[f64; OUTPUTS]>> = speeds
        .iter()
        .map(|t| vec![[0.0; OUTPUTS]; t.gains.len()])
        .collect();
    let mut last = vec![[0.0; OUTPUTS]; speeds.len()];
    for e in edges.windows(2) {
        let (mid, half) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
        for (x, wgt) in GL5 {
            let w = mid + half * x;
            let f_hz = w / std::f64::consts::TAU;
            let (at, wk) = (plane.factor(f_hz), weighting(f_hz));
            for ((t, sums), last) in speeds.iter().zip(&mut sums).zip(&mut last) {
                let h = magnitudes(&at.response(t.delay_s), wk);
                for (sum, &gain) in sums.iter_mut().zip(&t.gains) {
                    let g = spectrum(gain, t.tau, w) * wgt * half;
                    for (s, v) in sum.iter_mut().zip(h) {
                        *s += v * g;
                    }
                }
                *last = h;
            }
        }
    }
    // The tail: |H|² held at its last value, the spectrum's `1/ω²` (and the envelope's).
    for ((t, sums), last) in speeds.iter().zip(&mut sums).zip(&last) {
        for (sum, &gain) in sums.iter_mut().zip(&t.gains) {
            let tail = spectrum(gain, t.tau, OMEGA_MAX) * OMEGA_MAX;
            for (s, v) in sum.iter_mut().zip(last) {
                *s += v * tail;
            }
        }
    }
    sums.into_iter()
        .map(|sums| {
            sums.into_iter()
                .map(|sum| sum.map(|s| s / std::f64::consts::PI))
                .collect()
        })
        .collect()
}

/// A design's transmissibility at one load and speed: its response at each frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedResponse {
    pub load: crate::vehicle::Load,
    pub speed_kmh: f64,
    pub responses: Vec<VehicleResponse>,
}

/// The transmissibility of `designs` on `vehicle` at every load and speed: the response at
/// each of `frequencies_hz` to a front road displacement of 1 m, the rear wheel's road the
/// wheelbase's `L/v` later (docs/model.md §10.4).
pub fn transmissibility(
    vehicle: &super::TwoAxle,
    designs: &super::AxleDesigns,
    speeds_kmh: &[f64],
    frequencies_hz: &[f64],
) -> Vec<SpeedResponse> {
    let mut out = Vec::new();
    for load in crate::vehicle::Load::BOTH {
        let plane = PitchPlane::new(vehicle, designs, load);
        for &speed_kmh in speeds_kmh {
            let delay = vehicle.delay_s(crate::units::Speed::from_kmh(speed_kmh).m_s());
            let responses = frequencies_hz
                .iter()
                .map(|&f| plane.response(f, delay))
                .collect();
            out.push(SpeedResponse {
                load,
                speed_kmh,
                responses,
            });
        }
    }
    out
}

/// Stationary RMS values on `road`'s random part at `speed_m_s` (for a hybrid road the
/// time-weighted mean square over its segments), through the tire's envelope when the road
/// has a contact length; `None` for deterministic roads. `weighting(f_hz)` is the comfort
/// weighting's magnitude (ISO 2631-1 Wk: `sim::comfort::wk_magnitude_analog`).
pub fn stationary_vehicle_on(
    road: &Road,
    plane: &PitchPlane,
    delay_s: f64,
    speed_m_s: f64,
    weighting: &dyn Fn(f64) -> f64,
) -> Option<StationaryVehicle> {
    stationary_vehicle_at(road, plane, &[(delay_s, speed_m_s)], weighting)
        .pop()
        .flatten()
}

/// [`stationary_vehicle_on`] at each of `speeds`, `(delay_s, speed_m_s)`: the speeds that
/// integrate on the same panels (every speed whose wheelbase filter's period is at least
/// 6 rad/s, i.e. above `L/1.05 s`) share each node's factored `D(s)`. Each speed's values are
/// the bits it has alone.
pub fn stationary_vehicle_at(
    road: &Road,
    plane: &PitchPlane,
    speeds: &[(f64, f64)],
    weighting: &dyn Fn(f64) -> f64,
) -> Vec<Option<StationaryVehicle>> {
    let parts: Vec<(Grade, f64)> = match &road.kind {
        RoadKind::Random { grade } | RoadKind::RandomPulse { grade, .. } => vec![(*grade, 1.0)],
        RoadKind::Hybrid { segments } => segments.iter().map(|s| (s.grade, s.duration_s)).collect(),
        _ => return vec![None; speeds.len()],
    };
    let total: f64 = parts.iter().map(|p| p.1).sum();
    let terms: Vec<SpeedTerms> = speeds
        .iter()
        .map(|&(delay_s, speed_m_s)| SpeedTerms {
            delay_s,
            gains: parts
                .iter()
                .map(|&(g, _)| road_gain(g, speed_m_s))
                .collect(),
            tau: road.envelope_time_constant_s(speed_m_s),
        })
        .collect();
    // Per refinement (1, then 2), per speed, per part: the mean squares.
    let mut at: [Vec<Vec<[f64; OUTPUTS]>>; 2] =
        [vec![vec![]; speeds.len()], vec![vec![]; speeds.len()]];
    for (k, refine) in [1, 2].into_iter().enumerate() {
        let steps: Vec<f64> = terms
            .iter()
            .map(|t| panel_step(t.delay_s, refine))
            .collect();
        let mut done = vec![false; terms.len()];
        for i in 0..terms.len() {
            if done[i] {
                continue;
            }
            let group: Vec<usize> = (i..terms.len())
                .filter(|&j| !done[j] && steps[j].to_bits() == steps[i].to_bits())
                .collect();
            let group_terms: Vec<&SpeedTerms> = group.iter().map(|&j| &terms[j]).collect();
            let sums = mean_squares(
                plane,
                &group_terms,
                road_pole(),
                steps[i],
                refine,
                weighting,
            );
            for (&j, sums) in group.iter().zip(sums) {
                at[k][j] = sums;
                done[j] = true;
            }
        }
    }
    let [coarse_at, fine_at] = at;
    coarse_at
        .iter()
        .zip(&fine_at)
        .map(|(a, b)| {
            let mut coarse = [0.0; OUTPUTS];
            let mut fine = [0.0; OUTPUTS];
            for ((&(_, wgt), a), b) in parts.iter().zip(a).zip(b) {
                for i in 0..OUTPUTS {
                    coarse[i] += wgt / total * a[i];
                    fine[i] += wgt / total * b[i];
                }
            }
            stationary_of(&coarse, &fine)
        })
        .collect()
}

/// The RMS values from the fine sums, with the change from the coarse ones as their error;
/// `None` where one is not finite.
fn stationary_of(coarse: &[f64; OUTPUTS], fine: &[f64; OUTPUTS]) -> Option<StationaryVehicle> {
    let err = coarse
        .iter()
        .zip(fine)
        .filter(|(_, f)| **f > 0.0)
        .map(|(c, f)| ((c.sqrt() - f.sqrt()) / f.sqrt()).abs())
        .fold(0.0, f64::max);
    let r = fine.map(|x| x.max(0.0).sqrt());
    if r.iter().any(|x| !x.is_finite()) {
        return None;
    }
    Some(StationaryVehicle {
        seat_acceleration_m_s2: r[0],
        seat_weighted_m_s2: r[1],
        floor_acceleration_m_s2: r[2],
        floor_weighted_m_s2: r[3],
        front_body_acceleration_m_s2: r[4],
        rear_body_acceleration_m_s2: r[5],
        pitch_acceleration_rad_s2: r[6],
        front_tire_load_coefficient: r[7],
        rear_tire_load_coefficient: r[8],
        front_workspace_m: r[9],
        rear_workspace_m: r[10],
        seat_travel_m: r[11],
        quadrature_relative_error: err,
    })
}
