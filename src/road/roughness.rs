//! What a road is, in road people's terms (docs/model.md §3.7): its displacement PSD and
//! ISO 8608 class, and its International Roughness Index (ASTM E1926).
//!
//! - PSD: Welch's estimate (Hann window, half overlap), one-sided, m³ (m²/(cycle/m)).
//! - ISO 8608 fit: the PSD averaged over third-octave bands (the bins' power integrated over
//!   each band, divided by its width), over the bands the profile resolves (at least
//!   [`MIN_BINS_PER_BAND`] bins wide, above [`MIN_BINS_FROM_ZERO`] bins, below half the
//!   Nyquist frequency, within ISO 8608's 0.011–2.83 cycle/m), fitted in logs: with the
//!   waviness fixed at `w = 2`, `Gd(n0)` is the geometric mean of `G_j·(n_j/n0)²`; free, a
//!   least-squares line. For `G ∝ n⁻²` the mean over a band with edges `a`, `b` is exactly
//!   `G(√(ab))`, so the band averages carry no bias for the fit at the band centres.
//! - IRI: the golden car (`k1 = 653`, `k2 = 63.3`, `c = 6.0`, `µ = 0.15`, per unit sprung
//!   mass) at 80 km/h over the profile smoothed by a 250 mm moving average, stepped exactly
//!   (matrix exponential of the car with the elevation linear between samples), started as
//!   ASTM E1926 does (both masses on the road, moving with the mean slope of the first
//!   11 m); IRI = the mean |sprung − unsprung velocity| / speed, m/km.

use nalgebra::{Matrix6, Vector4};

use crate::error::Num;
use crate::road::profile::moving_average;
use crate::road::{Grade, N0_PER_M};

/// ISO 8608's band of spatial frequencies, cycle/m.
pub const ISO_BAND_PER_M: (f64, f64) = (0.011, 2.83);
/// A third-octave band is resolved when it is at least this many PSD bins wide...
pub const MIN_BINS_PER_BAND: f64 = 3.0;
/// ... and its lower edge at least this many bins above 0 (the window's main lobe).
pub const MIN_BINS_FROM_ZERO: f64 = 4.0;
/// Golden car, ASTM E1926: kt/ms, ks/ms (1/s²), cs/ms (1/s), mu/ms.
pub const GOLDEN_K1: f64 = 653.0;
pub const GOLDEN_K2: f64 = 63.3;
pub const GOLDEN_C: f64 = 6.0;
pub const GOLDEN_MU: f64 = 0.15;
/// IRI speed, m/s (80 km/h).
pub const IRI_SPEED_M_S: f64 = 80.0 / 3.6; // 80 km/h: a const, so written out
/// IRI prefilter base length, m.
pub const IRI_BASE_M: f64 = 0.25;
/// Initial slope length of the IRI, m.
pub const IRI_START_M: f64 = 11.0;

/// A one-sided PSD: bins `n = k·dn`, k ≥ 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    pub dn_per_m: f64,
    pub n_per_m: Vec<f64>,
    pub g_m3: Vec<f64>,
    /// Segments averaged.
    pub segments: usize,
}

/// One third-octave band's average.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Band {
    pub center_per_m: f64,
    pub gd_m3: f64,
}

/// The ISO 8608 fit of a profile.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Fit {
    /// `Gd(n0)` with `w = 2`, m³.
    pub gd_n0_m3: f64,
    pub class: Grade,
    /// The free fit: `Gd(n0)` and waviness.
    pub free_gd_n0_m3: f64,
    pub free_waviness: f64,
    /// The band fitted, cycle/m (band edges).
    pub band_per_m: (f64, f64),
    pub bands: Vec<Band>,
}

/// In-place radix-2 FFT (`re`, `im` of a power-of-two length).
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -std::f64::consts::TAU / len as f64;
        let (wr, wi) = (ang.cos(), ang.sin());
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0, 0.0);
            for k in 0..len / 2 {
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * cr - im[b] * ci;
                let ti = re[b] * ci + im[b] * cr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
                let nr = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = nr;
            }
        }
        len <<= 1;
    }
}

/// Welch PSD of `z` (spacing `dx`): segments of the largest power of two up to a quarter of
/// the profile (so at least seven half-overlapping segments) and no longer than needed to
/// resolve ISO 8608's lowest band. `None` if the profile is shorter than 64 samples.
pub fn psd(z: &[f64], dx: f64) -> Option<Psd> {
    if z.len() < 64 {
        return None;
    }
    let need = (MIN_BINS_PER_BAND
        / ((2f64.powf(1.0 / 6.0) - 2f64.powf(-1.0 / 6.0)) * ISO_BAND_PER_M.0)
        / dx)
        .max(64.0);
    let mut n = 1usize;
    while n * 2 <= z.len() / 4 && (n as f64) < need {
        n *= 2;
    }
    n = n.max(32);
    let w: Vec<f64> = (0..n)
        .map(|j| 0.5 - 0.5 * (std::f64::consts::TAU * j as f64 / n as f64).cos())
        .collect();
    let u = w.iter().map(|x| x * x).sum::<f64>() / n as f64;
    let mut acc = vec![0.0; n / 2];
    let mut segments = 0;
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    let mut start = 0;
    while start + n <= z.len() {
        let seg = &z[start..start + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        for j in 0..n {
            re[j] = (seg[j] - mean) * w[j];
            im[j] = 0.0;
        }
        fft(&mut re, &mut im);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += re[k] * re[k] + im[k] * im[k];
        }
        segments += 1;
        start += n / 2;
    }
    let scale = 2.0 * dx / (n as f64 * u * segments as f64);
    let dn = 1.0 / (n as f64 * dx);
    Some(Psd {
        dn_per_m: dn,
        n_per_m: (1..n / 2).map(|k| k as f64 * dn).collect(),
        g_m3: (1..n / 2).map(|k| acc[k] * scale).collect(),
        segments,
    })
}

/// The PSD's mean over `[lo, hi]`: the bins' power (each bin a rectangle `dn` wide) over the
/// band, divided by its width.
fn band_mean(p: &Psd, lo: f64, hi: f64) -> f64 {
    let h = 0.5 * p.dn_per_m;
    let mut power = 0.0;
    for (&n, &g) in p.n_per_m.iter().zip(&p.g_m3) {
        let overlap = (n + h).min(hi) - (n - h).max(lo);
        if overlap > 0.0 {
            power += g * overlap;
        }
    }
    power / (hi - lo)
}

/// The ISO 8608 fit over the third-octave bands the profile resolves; `None` if fewer than
/// two are resolved.
pub fn fit(p: &Psd, dx: f64) -> Option<Fit> {
    let (e_lo, e_hi) = (2f64.powf(-1.0 / 6.0), 2f64.powf(1.0 / 6.0));
    let top = (0.25 / dx).min(ISO_BAND_PER_M.1 * e_hi);
    let mut bands = Vec::new();
    for j in -12..=15 {
        let c = N0_PER_M * 2f64.powf(j as f64 / 3.0);
        if c < ISO_BAND_PER_M.0 * 0.999 || c > ISO_BAND_PER_M.1 * 1.001 {
            continue;
        }
        let (lo, hi) = (c * e_lo, c * e_hi);
        if hi - lo < MIN_BINS_PER_BAND * p.dn_per_m
            || lo < MIN_BINS_FROM_ZERO * p.dn_per_m
            || hi > top
        {
            continue;
        }
        let g = band_mean(p, lo, hi);
        if g > 0.0 && g.is_finite() {
            bands.push(Band {
                center_per_m: c,
                gd_m3: g,
            });
        }
    }
    if bands.len() < 2 {
        return None;
    }
    let xs: Vec<f64> = bands
        .iter()
        .map(|b| (b.center_per_m / N0_PER_M).ln())
        .collect();
    let ys: Vec<f64> = bands.iter().map(|b| b.gd_m3.ln()).collect();
    let m = xs.len() as f64;
    let log_w2 = xs.iter().zip(&ys).map(|(x, y)| y + 2.0 * x).sum::<f64>() / m;
    let (xm, ym) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - xm) * (y - ym)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - xm) * (x - xm)).sum();
    let slope = sxy / sxx;
    let gd = log_w2.exp();
    Some(Fit {
        gd_n0_m3: gd,
        class: Grade::classify(gd),
        free_gd_n0_m3: (ym - slope * xm).exp(),
        free_waviness: -slope,
        band_per_m: (
            bands[0].center_per_m * e_lo,
            bands[bands.len() - 1].center_per_m * e_hi,
        ),
        bands,
    })
}

/// The golden car's state matrix, state `[zs, zs', zu, zu']`, input the road elevation.
fn golden_a() -> ([[f64; 4]; 4], [f64; 4]) {
    let (k1, k2, c, mu) = (GOLDEN_K1, GOLDEN_K2, GOLDEN_C, GOLDEN_MU);
    (
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k2, -c, k2, c],
            [0.0, 0.0, 0.0, 1.0],
            [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu],
        ],
        [0.0, 0.0, 0.0, k1 / mu],
    )
}

/// The IRI of `z` (spacing `dx`), m/km; `None` if the profile is shorter than the 11 m start
/// plus the prefilter.
pub fn iri(z: &[f64], dx: f64) -> Option<f64> {
    let (_, y) = if dx < IRI_BASE_M {
        moving_average(z, dx, IRI_BASE_M)
    } else {
        (0, z.to_vec())
    };
    let start = (IRI_START_M / dx).round() as usize;
    if y.len() < start.max(1) + 2 {
        return None;
    }
    let dt = dx / IRI_SPEED_M_S;
    let (a, b) = golden_a();
    // Augmented state [x, y, y'], y' constant over a step: exp(M·dt) gives the exact step.
    let mut m = Matrix6::<f64>::zeros();
    for i in 0..4 {
        for j in 0..4 {
            m[(i, j)] = a[i][j];
        }
        m[(i, 4)] = b[i];
    }
    m[(4, 5)] = 1.0;
    let e = (m * dt).exp();
    let phi = e.fixed_view::<4, 4>(0, 0).into_owned();
    let g0 = e.fixed_view::<4, 1>(0, 4).into_owned();
    let g1 = e.fixed_view::<4, 1>(0, 5).into_owned();
    let slope0 = (y[start.min(y.len() - 1)] - y[0]) / (start.min(y.len() - 1) as f64 * dx);
    let v0 = slope0 * IRI_SPEED_M_S;
    let mut x = Vector4::new(y[0], v0, y[0], v0);
    let mut sum = 0.0;
    for i in 0..y.len() - 1 {
        let s = (y[i + 1] - y[i]) / dt;
        x = phi * x + g0 * y[i] + g1 * s;
        sum += (x[1] - x[3]).abs();
    }
    // A spacing far coarser than the golden car's wavelengths (kilometres between samples)
    // makes its step's exponential overflow: no IRI, as for a profile too short.
    Some(sum / (y.len() - 1) as f64 / IRI_SPEED_M_S * 1e3).filter(|i| i.is_finite())
}

/// A road described: its size, roughness, ISO 8608 class and IRI. Recorded with every run on
/// a profile (`suspviz.road` metadata) so the report names it without the file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// The file (profile roads); `None` for a generated road.
    pub source: Option<crate::road::file::Source>,
    pub length_m: f64,
    pub spacing_m: f64,
    /// RMS elevation, mean and trend removed, mm.
    pub rms_mm: f64,
    /// The removed mean elevation, mm, and grade, %.
    pub mean_mm: f64,
    pub grade_percent: f64,
    /// ISO 8608 fit (`None`: the profile resolves fewer than two bands).
    pub gd_n0_m3: Option<f64>,
    pub class: Option<Grade>,
    pub free_gd_n0_m3: Option<f64>,
    pub free_waviness: Option<f64>,
    pub band_per_m: Option<(f64, f64)>,
    /// ASTM E1926 IRI, m/km (`None`: shorter than 11 m and the prefilter).
    pub iri_m_per_km: Option<f64>,
    /// The tire's contact length the runs use, m.
    pub contact_length_m: f64,
}

impl Summary {
    /// Describes evenly spaced elevations `z` (m, mean and trend removed), `dx` apart.
    pub fn of(
        source: Option<crate::road::file::Source>,
        z: &[f64],
        dx: f64,
        mean_m: f64,
        grade: f64,
        contact_length_m: f64,
    ) -> (Self, Option<Psd>, Option<Fit>) {
        let p = psd(z, dx);
        let f = p.as_ref().and_then(|p| fit(p, dx));
        let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
        let s = Summary {
            source,
            length_m: dx * (z.len() - 1) as f64,
            spacing_m: dx,
            rms_mm: rms * 1e3,
            mean_mm: mean_m * 1e3,
            grade_percent: grade * 100.0,
            gd_n0_m3: f.as_ref().map(|f| f.gd_n0_m3),
            class: f.as_ref().map(|f| f.class),
            free_gd_n0_m3: f.as_ref().map(|f| f.free_gd_n0_m3),
            free_waviness: f.as_ref().map(|f| f.free_waviness),
            band_per_m: f.as_ref().map(|f| f.band_per_m),
            iri_m_per_km: iri(z, dx),
            contact_length_m,
        };
        (s, p, f)
    }

    /// "class C (Gd(n0) 250e-6 m³), IRI 3.1 m/km" or what of it is known.
    pub fn describe(&self) -> String {
        let class = match (self.class, self.gd_n0_m3) {
            (Some(c), Some(g)) => format!("ISO 8608 class {} (Gd(n0) = {:.3e} m³)", c.as_str(), g),
            _ if self.rms_mm < 1e-9 => {
                "ISO 8608 class: none (flat once its mean and grade are removed)".to_string()
            }
            _ => "ISO 8608 class: not resolved (too short or too coarse)".to_string(),
        };
        let iri = self
            .iri_m_per_km
            .map_or("IRI: too short".to_string(), |i| format!("IRI {i:.2} m/km"));
        format!("{class}, {iri}")
    }
}

/// RMS road velocity at one speed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SpeedRms {
    pub speed_kmh: f64,
    /// RMS of `zr'` the tire sees, m/s.
    pub rms_road_velocity_m_s: f64,
}

/// A road described with its data: what `suspviz road` prints and writes.
#[derive(Debug, Clone)]
pub struct Described {
    /// What road: the file, or the generated road and its speed and seed.
    pub title: String,
    pub summary: Summary,
    pub dx_m: f64,
    /// Elevation, mean and trend removed, m.
    pub z_m: Vec<f64>,
    /// The road under the tire (the contact-length moving average), m.
    pub under_tire_m: Vec<f64>,
    pub psd: Option<Psd>,
    pub fit: Option<Fit>,
    pub speeds: Vec<SpeedRms>,
    pub notes: Vec<String>,
}

impl Described {
    pub fn new(
        title: String,
        summary: Summary,
        z_m: Vec<f64>,
        under_tire_m: Vec<f64>,
        dx_m: f64,
        psd: Option<Psd>,
        fit: Option<Fit>,
    ) -> Self {
        Self {
            title,
            summary,
            dx_m,
            z_m,
            under_tire_m,
            psd,
            fit,
            speeds: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// The `--format json` form.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "road": self.title,
            "summary": self.summary,
            "samples": self.z_m.len(),
            "bands": self.fit.as_ref().map(|f| f.bands.clone()),
            "rms_road_velocity": self.speeds,
            "notes": self.notes,
        })
    }

    /// The text form.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let s = &self.summary;
        let mut o = String::new();
        let _ = writeln!(o, "road: {}", self.title);
        if let Some(src) = &s.source {
            let lateral = if src.format.is_crg() {
                // `+ 0.0`: a lateral of -0 is the reference line, said as 0.
                format!(", long section at lateral {} m", src.lateral_m + 0.0)
            } else {
                String::new()
            };
            let _ = writeln!(
                o,
                "  file {} ({}{lateral}), sha256 {}",
                src.file, src.format, src.sha256
            );
        }
        let _ = writeln!(
            o,
            "  length {:.2} m, spacing {:.4} m ({} samples)",
            s.length_m,
            s.spacing_m,
            self.z_m.len()
        );
        // A value that rounds to zero is said as 0, not -0 (a flat profile's fitted grade).
        let shown = |x: f64, half: f64| if x.abs() < half { 0.0 } else { x };
        let _ = writeln!(
            o,
            "  RMS elevation {:.2} mm (removed: mean {:.2} mm, grade {:.3} %)",
            s.rms_mm,
            shown(s.mean_mm, 5e-3),
            shown(s.grade_percent, 5e-4)
        );
        match (s.gd_n0_m3, s.class, s.band_per_m) {
            (Some(g), Some(c), Some(b)) => {
                let _ = writeln!(
                    o,
                    "  ISO 8608: Gd(n0) = {g:.3e} m³ (w = 2, fitted over {:.3}–{:.3} cycle/m): class {}",
                    b.0,
                    b.1,
                    c.as_str()
                );
                if let (Some(fg), Some(w)) = (s.free_gd_n0_m3, s.free_waviness) {
                    let _ = writeln!(o, "  free fit: Gd(n0) = {fg:.3e} m³, waviness w = {w:.2}");
                }
            }
            _ if s.rms_mm < 1e-9 => {
                let _ = writeln!(
                    o,
                    "  ISO 8608: no class (the profile is flat once its mean and grade are removed: its PSD is zero)"
                );
            }
            _ => {
                let _ = writeln!(
                    o,
                    "  ISO 8608: not resolved (the profile is too short or too coarse for two third-octave bands in 0.011–2.83 cycle/m)"
                );
            }
        }
        match s.iri_m_per_km {
            Some(i) => {
                let _ = writeln!(
                    o,
                    "  IRI {i:.2} m/km (ASTM E1926 golden car at 80 km/h, 250 mm moving average)"
                );
            }
            None => {
                let _ = writeln!(
                    o,
                    "  IRI: not computed (the profile is shorter than the golden car's 11 m start, or too coarse for it)"
                );
            }
        }
        if s.contact_length_m > 0.0 {
            let how = if s.source.is_some() {
                "the road under the tire is the profile's moving average over it"
            } else {
                "the road under the tire is the generated road's first-order envelope, τ = L/(2V)"
            };
            let _ = writeln!(o, "  tire contact length {} m ({how})", s.contact_length_m);
        }
        if !self.speeds.is_empty() {
            let v: Vec<String> = self
                .speeds
                .iter()
                .map(|r| {
                    format!(
                        "{} km/h {:.3} m/s",
                        Num(r.speed_kmh),
                        r.rms_road_velocity_m_s
                    )
                })
                .collect();
            let _ = writeln!(o, "  RMS road velocity: {}", v.join(", "));
        }
        for n in &self.notes {
            let _ = writeln!(o, "  note: {n}");
        }
        o
    }
}
