//! Stationary RMS values on a random road from the Lyapunov equation (docs/model.md §7).

use nalgebra::{DMatrix, DVector, Matrix5, Vector5};

use super::LinearCorner;
use crate::road::{Grade, Road, RoadKind, road_gain, road_pole};

/// Stationary RMS values for a random road of one grade at one speed, symmetric damping,
/// from the Lyapunov equation of the 5-state system `[zs, zs', zu, zu', zr]` (docs/model.md §7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StationaryRms {
    /// RMS sprung acceleration, m/s².
    pub sprung_acceleration_m_s2: f64,
    /// RMS suspension workspace `zs − zu`, m.
    pub workspace_m: f64,
    /// RMS tire dynamic load coefficient `(zu − zr)/Δt`, –.
    pub tire_load_coefficient: f64,
    /// RMS road displacement, m.
    pub road_m: f64,
}

/// Solves `A·P + P·Aᵀ + ½·B·Bᵀ = 0` for the random-road corner and returns the RMS values.
/// `road_gain` is `2π·n0·sqrt(Gq(n0)·V)` and `road_pole` `2π·f0` (see `road`).
pub fn stationary_rms(c: &LinearCorner, road_pole: f64, road_gain: f64) -> Option<StationaryRms> {
    let LinearCorner {
        ms,
        mu,
        ks,
        cs,
        kt,
        ct,
    } = *c;
    #[rustfmt::skip]
    let a = Matrix5::new(
        0.0, 1.0, 0.0, 0.0, 0.0,
        -ks / ms, -cs / ms, ks / ms, cs / ms, 0.0,
        0.0, 0.0, 0.0, 1.0, 0.0,
        ks / mu, cs / mu, -(ks + kt) / mu, -(cs + ct) / mu, (kt + ct * (-road_pole)) / mu,
        0.0, 0.0, 0.0, 0.0, -road_pole,
    );
    // zr' = -pole·zr + gain·w enters zu'' through ct·zr' as well.
    let b = Vector5::new(0.0, 0.0, 0.0, ct * road_gain / mu, road_gain);
    let p = lyapunov5(&a, &(b * b.transpose() * 0.5))?;
    let quad = |v: &Vector5<f64>| (v.transpose() * p * v)[(0, 0)].max(0.0).sqrt();
    let acc = Vector5::new(-ks / ms, -cs / ms, ks / ms, cs / ms, 0.0);
    let ws = Vector5::new(1.0, 0.0, -1.0, 0.0, 0.0);
    let dt = c.static_tire_deflection_m();
    let tire = Vector5::new(0.0, 0.0, 1.0 / dt, 0.0, -1.0 / dt);
    let road = Vector5::new(0.0, 0.0, 0.0, 0.0, 1.0);
    Some(StationaryRms {
        sprung_acceleration_m_s2: quad(&acc),
        workspace_m: quad(&ws),
        tire_load_coefficient: quad(&tire),
        road_m: quad(&road),
    })
}

/// [`stationary_rms`] with the tire following the road enveloped by `e' = (zr − e)/τ`
/// (docs/model.md §3.5, §7.1): the 6-state system `[zs, zs', zu, zu', zr, e]`, the tire
/// reading `e` and `e'`, the load coefficient `(zu − e)/Δt`; `road_m` is the RMS of `e`.
pub fn stationary_rms_enveloped(
    c: &LinearCorner,
    road_pole: f64,
    road_gain: f64,
    tau_s: f64,
) -> Option<StationaryRms> {
    let LinearCorner {
        ms,
        mu,
        ks,
        cs,
        kt,
        ct,
    } = *c;
    let it = 1.0 / tau_s;
    // e' = (zr − e)/τ: no white noise enters the tire through ct any more.
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(6, 6, &[
        0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
        -ks / ms, -cs / ms, ks / ms, cs / ms, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
        ks / mu, cs / mu, -(ks + kt) / mu, -(cs + ct) / mu, ct * it / mu, (kt - ct * it) / mu,
        0.0, 0.0, 0.0, 0.0, -road_pole, 0.0,
        0.0, 0.0, 0.0, 0.0, it, -it,
    ]);
    let b = DVector::from_row_slice(&[0.0, 0.0, 0.0, 0.0, road_gain, 0.0]);
    let p = lyapunov(&a, &(&b * b.transpose() * 0.5))?;
    let quad = |v: &[f64]| {
        let v = DVector::from_row_slice(v);
        (v.transpose() * &p * &v)[(0, 0)].max(0.0).sqrt()
    };
    let dt = c.static_tire_deflection_m();
    Some(StationaryRms {
        sprung_acceleration_m_s2: quad(&[-ks / ms, -cs / ms, ks / ms, cs / ms, 0.0, 0.0]),
        workspace_m: quad(&[1.0, 0.0, -1.0, 0.0, 0.0, 0.0]),
        tire_load_coefficient: quad(&[0.0, 0.0, 1.0 / dt, 0.0, 0.0, -1.0 / dt]),
        road_m: quad(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
    })
}

/// Stationary RMS on the random part of the road: for a hybrid road the time-weighted
/// mean square over its segments, through the tire's envelope when the road has a contact
/// length. `None` for deterministic roads.
pub fn stationary_rms_on(
    road: &Road,
    corner: &LinearCorner,
    speed_m_s: f64,
) -> Option<StationaryRms> {
    let parts: Vec<(Grade, f64)> = match &road.kind {
        RoadKind::Random { grade } | RoadKind::RandomPulse { grade, .. } => vec![(*grade, 1.0)],
        RoadKind::Hybrid { segments } => segments.iter().map(|s| (s.grade, s.duration_s)).collect(),
        _ => return None,
    };
    let total: f64 = parts.iter().map(|p| p.1).sum();
    let mut ms = [0.0; 4];
    for (g, w) in parts {
        let r = match road.envelope_time_constant_s(speed_m_s) {
            None => stationary_rms(corner, road_pole(), road_gain(g, speed_m_s))?,
            Some(tau) => {
                stationary_rms_enveloped(corner, road_pole(), road_gain(g, speed_m_s), tau)?
            }
        };
        let v = [
            r.sprung_acceleration_m_s2,
            r.workspace_m,
            r.tire_load_coefficient,
            r.road_m,
        ];
        for (m, x) in ms.iter_mut().zip(v) {
            *m += w / total * x * x;
        }
    }
    Some(StationaryRms {
        sprung_acceleration_m_s2: ms[0].sqrt(),
        workspace_m: ms[1].sqrt(),
        tire_load_coefficient: ms[2].sqrt(),
        road_m: ms[3].sqrt(),
    })
}

/// `A·P + P·Aᵀ + Q = 0` for any size, by the Kronecker form (see [`lyapunov5`]).
fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let mut k = DMatrix::<f64>::zeros(n * n, n * n);
    for i in 0..n {
        for j in 0..n {
            let row = j * n + i;
            for m in 0..n {
                k[(row, j * n + m)] += a[(i, m)];
                k[(row, m * n + i)] += a[(j, m)];
            }
        }
    }
    let rhs = DVector::from_iterator(n * n, q.iter().map(|v| -v));
    let sol = k.lu().solve(&rhs)?;
    let p = DMatrix::from_column_slice(n, n, sol.as_slice());
    Some((&p + p.transpose()) * 0.5)
}

/// `A·P + P·Aᵀ + Q = 0` by the Kronecker form `(I⊗A + A⊗I) vec P = −vec Q`.
fn lyapunov5(a: &Matrix5<f64>, q: &Matrix5<f64>) -> Option<Matrix5<f64>> {
    let n = 5;
    let mut k = DMatrix::<f64>::zeros(n * n, n * n);
    // vec is column-major: index (i, j) -> j*n + i.
    for i in 0..n {
        for j in 0..n {
            let row = j * n + i;
            for m in 0..n {
                k[(row, j * n + m)] += a[(i, m)]; // (A P)_{ij} = Σ_m A_im P_mj
                k[(row, m * n + i)] += a[(j, m)]; // (P Aᵀ)_{ij} = Σ_m P_im A_jm
            }
        }
    }
    let rhs = DVector::from_iterator(n * n, q.iter().map(|v| -v));
    let sol = k.lu().solve(&rhs)?;
    let p = Matrix5::from_iterator(sol.iter().copied());
    Some((p + p.transpose()) * 0.5)
}
