//! Numbers of a scenario: finite, positive, in SI units, and the grids of the sweeps.

use super::Invalid;
use crate::scenario::raw::RawGrid;

/// Most points in one stage's grid.
const MAX_GRID_POINTS: u64 = 10_000;

pub use crate::error::Num;

/// `v`, if finite.
pub fn finite(key: &str, v: f64) -> Result<f64, Invalid> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Invalid::new(key, format!("{v} is not a finite number")))
    }
}

/// Fastest speed a scenario or `road --speed-kmh` may give, km/h: above any road vehicle's
/// (a finite speed so large that the road's distance overflows is bad input, not a NaN).
pub const MAX_SPEED_KMH: f64 = 500.0;
/// Largest road input a pulse's height or a sine's amplitude may give, mm: a metre, beyond
/// any obstacle a wheel is driven over (a finite height so large that the response
/// overflows is bad input, not a NaN in the tables).
pub const MAX_ROAD_INPUT_MM: f64 = 1000.0;

/// Largest damping ratio the initial selection may be given: ten times critical, far past
/// any suspension (a finite ratio so large that c0 overflows is bad input).
pub const MAX_DAMPING_RATIO: f64 = 10.0;
/// Highest full-load partial frequency the initial selection may be given, Hz: a body on its
/// suspension rides at 1–3 Hz, and the wheel hop is near 10.
pub const MAX_FREQUENCY_HZ: f64 = 100.0;

/// An initial selection's full-load frequency, Hz: > 0 and at most [`MAX_FREQUENCY_HZ`].
pub fn initial_frequency(key: &str, v: f64) -> Result<f64, Invalid> {
    within(
        key,
        positive(key, v)?,
        MAX_FREQUENCY_HZ,
        "Hz",
        "a body rides at 1–3 Hz",
    )
}

/// An initial selection's damping ratio: > 0 and at most [`MAX_DAMPING_RATIO`].
pub fn damping_ratio(key: &str, v: f64) -> Result<f64, Invalid> {
    within(
        key,
        positive(key, v)?,
        MAX_DAMPING_RATIO,
        "",
        "ten times critical damping",
    )
}

/// `v`, if finite and at most `max` in magnitude (`unit` and `why` for the message).
pub fn within(key: &str, v: f64, max: f64, unit: &str, why: &str) -> Result<f64, Invalid> {
    finite(key, v)?;
    if v.abs() <= max {
        Ok(v)
    } else {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        Err(Invalid::new(
            key,
            format!(
                "{}{unit} is not allowed: must be at most {}{unit} in magnitude ({why})",
                Num(v),
                Num(max)
            ),
        ))
    }
}

/// `v`, if finite and > 0.
pub fn positive(key: &str, v: f64) -> Result<f64, Invalid> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(Invalid::new(
            key,
            format!("{} is not allowed: must be > 0", Num(v)),
        ))
    }
}

/// `v`, if finite and >= 0.
pub fn non_negative(key: &str, v: f64) -> Result<f64, Invalid> {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(Invalid::new(
            key,
            format!("{} is not allowed: must be >= 0", Num(v)),
        ))
    }
}

/// A length in mm in metres, which must not underflow to 0 (5e-324 mm is 0 m).
pub fn in_m(key: &str, mm: f64) -> Result<f64, Invalid> {
    let m = mm / 1e3;
    if m == 0.0 && mm != 0.0 {
        Err(Invalid::new(
            key,
            format!("{} mm is too small: it is 0 m", Num(mm)),
        ))
    } else {
        Ok(m)
    }
}

/// A value per mm (N/mm, N·s/mm) in SI units (per m), which must stay finite.
pub fn per_mm(key: &str, v: f64) -> Result<f64, Invalid> {
    let si = v * 1e3;
    if si.is_finite() {
        Ok(si)
    } else {
        Err(Invalid::new(
            key,
            format!("{} is too large: {si} per m", Num(v)),
        ))
    }
}

/// A sweep's grid, a list or a range `from`, `to`, `step` (rounded to 9 decimals): positive,
/// without duplicates, ascending.
pub fn grid(key: &str, g: &RawGrid) -> Result<Vec<f64>, Invalid> {
    let values = match g {
        RawGrid::List(v) => {
            if v.is_empty() {
                return Err(Invalid::new(
                    key,
                    "the list is empty: give at least one value",
                ));
            }
            for (i, &x) in v.iter().enumerate() {
                positive(&format!("{key}[{i}]"), x)?;
            }
            v.clone()
        }
        RawGrid::Range(r) => {
            let from = positive(&format!("{key}.from"), r.from)?;
            let to = positive(&format!("{key}.to"), r.to)?;
            let step = finite(&format!("{key}.step"), r.step)?;
            if step <= 0.0 {
                return Err(Invalid::new(
                    format!("{key}.step"),
                    format!("{} is not allowed: the step must be > 0", Num(step)),
                ));
            }
            if to < from {
                return Err(Invalid::new(
                    format!("{key}.to"),
                    format!(
                        "the range is reversed: to = {} is below from = {}",
                        Num(to),
                        Num(from)
                    ),
                ));
            }
            // Counted in floating point first: a huge count must not wrap when cast.
            let count = ((to - from) / step + 1e-9).floor() + 1.0;
            if !(count <= MAX_GRID_POINTS as f64) {
                return Err(Invalid::new(
                    format!("{key}.step"),
                    format!(
                        "{} gives {} points from {} to {}: too many for one stage (at most {MAX_GRID_POINTS})",
                        Num(step),
                        Num(count),
                        Num(from),
                        Num(to)
                    ),
                ));
            }
            let values: Vec<f64> = (0..count as u64)
                .map(|i| {
                    let x = from + i as f64 * step;
                    let rounded = (x * 1e9).round() / 1e9;
                    if rounded.is_finite() { rounded } else { x }
                })
                .collect();
            if values[0] <= 0.0 {
                return Err(Invalid::new(
                    format!("{key}.from"),
                    format!(
                        "{} rounds to {} (grids are rounded to 9 decimals): give at least 1e-9",
                        Num(from),
                        values[0]
                    ),
                ));
            }
            if let Some(w) = values.windows(2).find(|w| w[0] >= w[1]) {
                return Err(Invalid::new(
                    format!("{key}.step"),
                    format!(
                        "{step} is too small: points {} and {} coincide (grids are rounded to 9 decimals)",
                        w[0], w[1]
                    ),
                ));
            }
            values
        }
    };
    // Duplicates (only a list can have them): sorted by value, then by position.
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
    if let Some(w) = order.windows(2).find(|w| values[w[0]] == values[w[1]]) {
        return Err(Invalid::new(
            format!("{key}[{}]", w[1]),
            format!("{} appears twice (also at position {})", values[w[1]], w[0]),
        ));
    }
    let mut sorted = values;
    sorted.sort_by(f64::total_cmp);
    Ok(sorted)
}
