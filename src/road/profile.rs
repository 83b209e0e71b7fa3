//! Measured roads (docs/model.md §3.6): a long section read from a profile file
//! ([`crate::road::file`]), its mean and linear trend removed, and driven at `x = v·t`.
//!
//! The road under the tire is the profile's linear interpolant `z(x)`; with a contact length
//! `Lc > 0` it is that interpolant's exact moving average over `Lc`,
//! `z̄(x) = (Z(x + Lc/2) − Z(x − Lc/2))/Lc` with `Z` the running integral of `z`, whose
//! slope is `(z(x + Lc/2) − z(x − Lc/2))/Lc`: both come from the samples by a few
//! multiply-adds at any `x`. Before the start the road holds its first value; past the end it
//! starts over (a run longer than the profile repeats it).

use std::path::Path;
use std::sync::Arc;

use crate::road::file::{self, Columns, FileError, Source};

/// A long section as read: evenly spaced elevations from distance 0, mean and trend removed.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub source: Source,
    /// Spacing, m.
    pub dx_m: f64,
    /// Elevation, m, mean and linear trend removed.
    pub z_m: Vec<f64>,
    /// Distance of the first sample in the file, m.
    pub start_m: f64,
    /// The removed mean elevation, m, and grade (linear trend), m/m.
    pub mean_m: f64,
    pub grade: f64,
}

impl Profile {
    /// Length, m.
    pub fn length_m(&self) -> f64 {
        self.dx_m * (self.z_m.len() - 1) as f64
    }
    /// RMS elevation (after the trend is removed), m.
    pub fn rms_m(&self) -> f64 {
        (self.z_m.iter().map(|z| z * z).sum::<f64>() / self.z_m.len() as f64).sqrt()
    }
}

/// Reads a profile file (see [`file::read`]) and removes its mean and trend. The error names
/// the file, the line or record, and what is wrong.
pub fn read(
    path: &Path,
    given: &str,
    columns: &Columns,
    lateral_m: f64,
) -> Result<Profile, FileError> {
    let samples = file::read(path, given, columns, lateral_m)?;
    Ok(from_samples(
        samples.source,
        samples.start_m,
        samples.dx_m,
        samples.z_m,
    ))
}

/// A profile from evenly spaced samples (mean and trend removed here).
pub fn from_samples(source: Source, start_m: f64, dx_m: f64, mut z: Vec<f64>) -> Profile {
    let (mean, grade) = detrend(&mut z, dx_m);
    Profile {
        source,
        dx_m,
        z_m: z,
        start_m,
        mean_m: mean,
        grade,
    }
}

/// Removes the least-squares line from `z` (samples `dx` apart); returns its mean and slope.
pub fn detrend(z: &mut [f64], dx: f64) -> (f64, f64) {
    let n = z.len() as f64;
    let xm = 0.5 * (n - 1.0) * dx;
    let zm = z.iter().sum::<f64>() / n;
    let (mut sxz, mut sxx) = (0.0, 0.0);
    for (i, &v) in z.iter().enumerate() {
        let d = i as f64 * dx - xm;
        sxz += d * (v - zm);
        sxx += d * d;
    }
    let b = if sxx > 0.0 { sxz / sxx } else { 0.0 };
    for (i, v) in z.iter_mut().enumerate() {
        *v -= zm + b * (i as f64 * dx - xm);
    }
    (zm, b)
}

/// The linear interpolant of evenly spaced samples `z` (`dx` apart), repeated past the end,
/// and its running integral `Z`: what the road under the tire and the IRI's prefilter
/// evaluate. It keeps what it derives from `z`; the samples are passed in.
#[derive(Debug, Clone, PartialEq)]
struct Interpolant {
    /// `Z` at the samples: `cum[i] = ∫₀^{x_i} z dx` of the linear interpolant.
    cum: Vec<f64>,
    dx: f64,
    length: f64,
    inv_length: f64,
    inv_dx: f64,
}

impl Interpolant {
    fn new(z: &[f64], dx: f64) -> Self {
        let mut cum = Vec::with_capacity(z.len());
        let mut c = 0.0;
        cum.push(0.0);
        for w in z.windows(2) {
            c += 0.5 * (w[0] + w[1]) * dx;
            cum.push(c);
        }
        let length = dx * (z.len() - 1) as f64;
        Self {
            cum,
            dx,
            length,
            inv_length: 1.0 / length,
            inv_dx: 1.0 / dx,
        }
    }

    /// Index and fraction of `x` (≥ 0) in the repeated profile, and the number of whole
    /// lengths before it.
    #[inline]
    fn locate(&self, x: f64) -> (usize, f64, f64) {
        let laps = (x * self.inv_length).floor();
        let s = (x - laps * self.length) * self.inv_dx;
        let i = (s as usize).min(self.cum.len() - 2);
        (i, s - i as f64, laps)
    }

    /// The linear interpolant of `z`, its slope and the running integral `Z` at `x`.
    #[inline]
    fn eval(&self, z: &[f64], x: f64) -> (f64, f64, f64) {
        if x < 0.0 {
            return (z[0], 0.0, z[0] * x);
        }
        let (i, u, laps) = self.locate(x);
        let d = z[i + 1] - z[i];
        let integral =
            laps * self.cum[self.cum.len() - 1] + self.cum[i] + self.dx * u * (z[i] + 0.5 * u * d);
        (z[i] + u * d, d * self.inv_dx, integral)
    }

    /// The running integral `Z(x)` of `z`.
    #[inline]
    fn integral(&self, z: &[f64], x: f64) -> f64 {
        self.eval(z, x).2
    }
}

/// A profile as the vehicle drives it: the samples, their running integral, and the
/// contact length.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileRoad {
    pub profile: Arc<Profile>,
    /// Tire contact length of the moving average, m (0: a point follower).
    pub contact_length_m: f64,
    curve: Interpolant,
    /// When the contact length is `k` whole spacings (`k ≥ 1`): the moving average is a
    /// quadratic in each cell `[x_j − Lc/2, x_{j+1} − Lc/2)`, `z̄ = a + Δx·u·(s + u·q/2)`,
    /// slope `s + u·q`, stored as `[a, s, q]` for `k ≤ j ≤ n − 2` (one lookup a position
    /// instead of two); empty otherwise, and outside those cells the general form is used.
    cells: Vec<[f64; 3]>,
    k: usize,
}

impl ProfileRoad {
    pub fn new(profile: Arc<Profile>, contact_length_m: f64) -> Self {
        let z = &profile.z_m;
        let curve = Interpolant::new(z, profile.dx_m);
        let cum = &curve.cum;
        let ratio = contact_length_m * curve.inv_dx;
        let k = ratio.round() as usize;
        let n = z.len();
        let mut cells = Vec::new();
        if contact_length_m > 0.0 && k >= 1 && (ratio - k as f64).abs() < 1e-9 * ratio && k + 2 <= n
        {
            let l = contact_length_m;
            cells = vec![[0.0; 3]; n - 1];
            for j in k..n - 1 {
                let m = j - k;
                cells[j] = [
                    (cum[j] - cum[m]) / l,
                    (z[j] - z[m]) / l,
                    ((z[j + 1] - z[j]) - (z[m + 1] - z[m])) / l,
                ];
            }
        }
        Self {
            profile,
            contact_length_m,
            curve,
            cells,
            k,
        }
    }

    pub fn length_m(&self) -> f64 {
        self.profile.length_m()
    }

    /// Height (m) and slope (m/m) of the road under the tire at distance `x`.
    #[inline]
    pub fn at(&self, x: f64) -> (f64, f64) {
        let l = self.contact_length_m;
        let z = &self.profile.z_m;
        let curve = &self.curve;
        if l <= 0.0 {
            if x < 0.0 {
                return (z[0], 0.0);
            }
            let (i, u, _) = curve.locate(x);
            let d = z[i + 1] - z[i];
            return (z[i] + u * d, d * curve.inv_dx);
        }
        let h = 0.5 * l;
        if !self.cells.is_empty() && x >= 0.0 {
            let laps = (x * curve.inv_length).floor();
            let w = (x - laps * curve.length + h) * curve.inv_dx;
            let j = w as usize;
            if j >= self.k && j < self.cells.len() {
                let u = w - j as f64;
                let [a, s, q] = self.cells[j];
                return (a + curve.dx * u * (s + 0.5 * u * q), s + u * q);
            }
        }
        let (zp, _, ip) = curve.eval(z, x + h);
        let (zm, _, im) = curve.eval(z, x - h);
        ((ip - im) / l, (zp - zm) / l)
    }

    /// The road under the tire at every sample, m (the profile filtered by the contact).
    pub fn sampled(&self) -> Vec<f64> {
        (0..self.profile.z_m.len())
            .map(|i| self.at(i as f64 * self.profile.dx_m).0)
            .collect()
    }
}

/// The moving average over `base` of the linear interpolant of `z` (spacing `dx`), at the
/// samples where the whole window lies on the profile (`k` of them dropped at each end,
/// `k = ⌈base/(2·dx)⌉`): the IRI's 250 mm prefilter. Returns the first kept sample's index
/// and the averages.
pub fn moving_average(z: &[f64], dx: f64, base: f64) -> (usize, Vec<f64>) {
    if base <= 0.0 {
        return (0, z.to_vec());
    }
    let curve = Interpolant::new(z, dx);
    let h = 0.5 * base;
    let k = ((h / dx) - 1e-9).ceil().max(0.0) as usize;
    if z.len() <= 2 * k + 1 {
        return (0, Vec::new());
    }
    (
        k,
        (k..z.len() - k)
            .map(|i| {
                (curve.integral(z, i as f64 * dx + h) - curve.integral(z, i as f64 * dx - h)) / base
            })
            .collect(),
    )
}
