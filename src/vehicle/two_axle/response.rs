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

impl PitchPlane {
    /// `q` of `D(s)·q = f` (NaN where `D(s)` is singular). For the vehicle's two sizes (with
    /// and without a seat) on the stack: the quadrature solves it some 24 000 times per speed
    /// and load, and the allocations of the dynamic matrices took most of that time. nalgebra's
    /// LU is one generic algorithm for both storages, and `D(s)` is formed element by element
    /// as [`PitchPlane::dynamic_stiffness`] forms it, so the values are the same bits.
    fn solve(&self, s: Complex<f64>, f: &[Complex<f64>; 5]) -> [Complex<f64>; 5] {
        let nan = || [Complex::new(f64::NAN, 0.0); 5];
        let out = |q: &[Complex<f64>]| {
            let mut o = [Complex::new(0.0, 0.0); 5];
            o[..q.len()].copy_from_slice(q);
            o
        };
        let s2 = s * s;
        let d = |i: usize, j: usize| {
            let c = |m: &nalgebra::DMatrix<f64>| Complex::new(m[(i, j)], 0.0);
            c(&self.mass) * s2 + c(&self.damping) * s + c(&self.stiffness)
        };
        macro_rules! on_stack {
            ($n:literal) => {
                nalgebra::SMatrix::<Complex<f64>, $n, $n>::from_fn(d)
                    .lu()
                    .solve(&nalgebra::SVector::<Complex<f64>, $n>::from_fn(|i, _| f[i]))
                    .map_or_else(nan, |q| out(q.as_slice()))
            };
        }
        match self.n {
            4 => on_stack!(4),
            5 => on_stack!(5),
            n => unreachable!("a pitch plane has 4 or 5 coordinates, not {n}"),
        }
    }

    /// The response at `f_hz` with the rear wheel `delay_s` behind the front one.
    pub fn response(&self, f_hz: f64, delay_s: f64) -> VehicleResponse {
        let w = std::f64::consts::TAU * f_hz;
        let s = Complex::new(0.0, w);
        let rear_road = Complex::from_polar(1.0, -w * delay_s);
        let roads = [Complex::new(1.0, 0.0), rear_road];
        let mut f = [Complex::new(0.0, 0.0); 5];
        for (i, zr) in roads.iter().enumerate() {
            let (kt, ct) = self.tire[i];
            f[ZU_FRONT + i] = (s * ct + kt) * 2.0 * zr;
        }
        let q = self.solve(s, &f);
        let s2 = s * s;
        let at = |x: f64| q[Z] + q[THETA] * (self.x_b - x);
        let x_floor = self.x_seat.unwrap_or(0.0);
        let seat = if self.n > Z_SEAT {
            q[Z_SEAT]
        } else {
            at(x_floor)
        };
        let tire = |i: usize| {
            let (kt, _) = self.tire[i];
            (q[ZU_FRONT + i] - roads[i]) * (kt / self.corner_load_n[i])
        };
        VehicleResponse {
            frequency_hz: f_hz,
            seat_acceleration: if self.n > Z_SEAT {
                seat * s2
            } else {
                Complex::new(0.0, 0.0)
            },
            floor_acceleration: at(x_floor) * s2,
            front_body_acceleration: at(0.0) * s2,
            rear_body_acceleration: at(self.wheelbase_m) * s2,
            pitch_acceleration: q[THETA] * s2,
            front_tire_load: tire(0),
            rear_tire_load: tire(1),
            front_workspace: at(0.0) - q[ZU_FRONT],
            rear_workspace: at(self.wheelbase_m) - q[ZU_REAR],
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

fn magnitudes(r: &VehicleResponse, weighting: &dyn Fn(f64) -> f64) -> [f64; OUTPUTS] {
    let wk = weighting(r.frequency_hz);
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

/// Mean squares `(1/π)·∫₀^∞ |H(ω)|²·½g²/(a² + ω²)·|E(ω)|² dω` of the road
/// `zr' = −a·zr + g·w` (white noise of intensity ½, as in §7) with the tire's envelope `E`,
/// by five-point Gauss–Legendre on `panels` panels: uniform to 60 Hz (fine enough for the
/// resonances and the wheelbase filter's period `2π·v/L`), geometric beyond, and the tail
/// past [`OMEGA_MAX`]. One sum per road gain in `gains` (a hybrid road's grades): the
/// response at each node does not depend on the grade and is solved once for all of them.
fn mean_squares(
    plane: &PitchPlane,
    delay_s: f64,
    pole: f64,
    gains: &[f64],
    tau: Option<f64>,
    refine: usize,
    weighting: &dyn Fn(f64) -> f64,
) -> Vec<[f64; OUTPUTS]> {
    let omega_uniform = std::f64::consts::TAU * 60.0;
    let period = std::f64::consts::TAU / delay_s;
    let step = (period / 24.0).min(0.25) / refine as f64;
    let n_uniform = (omega_uniform / step).ceil() as usize;
    let n_geometric = 64 * refine;
    let ratio = (OMEGA_MAX / omega_uniform).powf(1.0 / n_geometric as f64);
    let mut edges: Vec<f64> = (0..=n_uniform)
        .map(|i| omega_uniform * i as f64 / n_uniform as f64)
        .collect();
    for i in 1..=n_geometric {
        edges.push(omega_uniform * ratio.powi(i as i32));
    }
    let spectrum = |gain: f64, w: f64| {
        let env = tau.map_or(1.0, |t| 1.0 / (1.0 + w * w * t * t));
        0.5 * gain * gain / (pole * pole + w * w) * env
    };
    let mut sums = vec![[0.0; OUTPUTS]; gains.len()];
    let mut last = [0.0; OUTPUTS];
    for e in edges.windows(2) {
        let (mid, half) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
        for (x, wgt) in GL5 {
            let w = mid + half * x;
            let h = magnitudes(
                &plane.response(w / std::f64::consts::TAU, delay_s),
                weighting,
            );
            for (sum, &gain) in sums.iter_mut().zip(gains) {
                let g = spectrum(gain, w) * wgt * half;
                for (s, v) in sum.iter_mut().zip(h) {
                    *s += v * g;
                }
            }
            last = h;
        }
    }
    // The tail: |H|² held at its last value, the spectrum's `1/ω²` (and the envelope's).
    for (sum, &gain) in sums.iter_mut().zip(gains) {
        let tail = spectrum(gain, OMEGA_MAX) * OMEGA_MAX;
        for (s, v) in sum.iter_mut().zip(last) {
            *s += v * tail;
        }
    }
    sums.into_iter()
        .map(|sum| sum.map(|s| s / std::f64::consts::PI))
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
    let parts: Vec<(Grade, f64)> = match &road.kind {
        RoadKind::Random { grade } | RoadKind::RandomPulse { grade, .. } => vec![(*grade, 1.0)],
        RoadKind::Hybrid { segments } => segments.iter().map(|s| (s.grade, s.duration_s)).collect(),
        _ => return None,
    };
    let total: f64 = parts.iter().map(|p| p.1).sum();
    let tau = road.envelope_time_constant_s(speed_m_s);
    let mut coarse = [0.0; OUTPUTS];
    let mut fine = [0.0; OUTPUTS];
    let gains: Vec<f64> = parts
        .iter()
        .map(|&(g, _)| road_gain(g, speed_m_s))
        .collect();
    let a = mean_squares(plane, delay_s, road_pole(), &gains, tau, 1, weighting);
    let b = mean_squares(plane, delay_s, road_pole(), &gains, tau, 2, weighting);
    for ((&(_, wgt), a), b) in parts.iter().zip(&a).zip(&b) {
        for i in 0..OUTPUTS {
            coarse[i] += wgt / total * a[i];
            fine[i] += wgt / total * b[i];
        }
    }
    let err = coarse
        .iter()
        .zip(&fine)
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
