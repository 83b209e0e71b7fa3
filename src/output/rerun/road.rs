//! `road.rrd` of `suspviz road --out` (application id `suspviz-road`): the profile along
//! distance and its displacement PSD, log–log, against the ISO 8608 class boundaries.
//!
//! Both plots run along one sequence timeline, `road`, each view with its own x range (so
//! both show at once): `/profile` at the distance in mm (elevation and the road under the
//! tire, mm); `/psd/*` at `1000·log10(n)` (n in cycle/m: −1000 is 0.1 cycle/m, the ISO
//! reference n0), values `log10(Gd / m³)`: `welch` (the Welch bins up to 10 cycle/m, averaged per x step),
//! `bands` (the third-octave averages fitted), `fit` (the w = 2 line), `classes` (the
//! boundaries A/B … G/H as straight lines). Property `road`: the description (file, SHA-256,
//! class, IRI).

use std::path::Path;

use rerun::components::MarkerShape;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::{RecordingStream, RecordingStreamBuilder, Scalars, TimeColumn};

use super::blueprint::{Node, ViewNode, send_blueprint};
use super::style::{fnv, path, send_points_style, send_series_style};
use super::{any_values, floats, strings};
use crate::road::roughness::{Described, Fit, Psd};
use crate::road::{Grade, N0_PER_M};

pub const ROAD_APP: &str = "suspviz-road";
pub const ROAD_TIMELINE: &str = "road";
/// The PSD is drawn up to this spatial frequency, cycle/m (the Parquet table has every bin).
const MAX_PSD_PER_M: f64 = 10.0;
/// Most profile rows written (a longer profile is decimated for the plot only).
const MAX_PROFILE_ROWS: usize = 200_000;

/// A spatial frequency on the timeline: 1000·log10(n).
fn key(n: f64) -> i64 {
    (1000.0 * n.log10()).round() as i64
}

/// Writes `road.rrd`: the profile, the PSD against the ISO 8608 classes, the layout.
pub fn write_road(file: &Path, d: &Described) -> anyhow::Result<()> {
    let id = format!("suspviz-road-{:08x}", fnv(&d.title, 0) as u32);
    let builder = RecordingStreamBuilder::new(ROAD_APP)
        .recording_id(id.clone())
        .send_properties(true)
        .recording_name(d.title.clone());
    let (rec, out) = super::stream(builder, file, super::Compression::Lz4, None)?;
    send_properties(&rec, d)?;
    let px = write_profile(&rec, d)?;
    let psd = PsdRange::of(d);
    if let Some(p) = &d.psd {
        write_welch(&rec, p, &psd)?;
    }
    if let Some(f) = &d.fit {
        write_fit(&rec, f, &psd)?;
    }
    write_classes(&rec, &psd)?;
    send_layout(&rec, &id, px, (key(psd.lo), key(psd.hi)))?;
    out.close(&rec)
}

/// The properties `road` (the description) and `suspviz` (the version).
fn send_properties(rec: &RecordingStream, d: &Described) -> anyhow::Result<()> {
    let s = &d.summary;
    let mut props = vec![
        strings("title", &d.title),
        floats("length_m", s.length_m),
        floats("spacing_m", s.spacing_m),
        floats("rms_mm", s.rms_mm),
        floats("contact_length_m", s.contact_length_m),
        strings("class", s.class.map_or("", |c| c.as_str())),
        floats("gd_n0_m3", s.gd_n0_m3.unwrap_or(f64::NAN)),
        floats("iri_m_per_km", s.iri_m_per_km.unwrap_or(f64::NAN)),
    ];
    if let Some(src) = &s.source {
        props.push(strings("file", &src.file));
        props.push(strings("sha256", &src.sha256));
        props.push(strings("format", src.format.as_str()));
        props.push(floats("lateral_m", src.lateral_m));
    }
    rec.send_property("road", &any_values(props)?)?;
    rec.send_property(
        "suspviz",
        &any_values(vec![strings("version", crate::output::VERSION)])?,
    )?;
    Ok(())
}

/// The profile (`/profile`): elevation and the road under the tire, mm, at the distance in
/// mm; returns the view's x range.
fn write_profile(rec: &RecordingStream, d: &Described) -> anyhow::Result<(i64, i64)> {
    let step = d.z_m.len().div_ceil(MAX_PROFILE_ROWS).max(1);
    let idx: Vec<usize> = (0..d.z_m.len()).step_by(step).collect();
    let xs: Vec<i64> = idx
        .iter()
        .map(|&i| (i as f64 * d.dx_m * 1e3).round() as i64)
        .collect();
    let vals: Vec<f64> = idx
        .iter()
        .flat_map(|&i| [d.z_m[i] * 1e3, d.under_tire_m[i] * 1e3])
        .collect();
    let p = path(&["profile"]);
    send_series_style(
        rec,
        &p,
        &["elevation (mm)".into(), "under the tire (mm)".into()],
        &[[165, 165, 165, 255], [255, 150, 40, 255]],
        1.5,
        None,
    )?;
    rec.send_columns(
        p,
        [TimeColumn::new_sequence(ROAD_TIMELINE, xs.clone())],
        Scalars::new(vals).columns(std::iter::repeat_n(2, xs.len()))?,
    )?;
    Ok((0, xs.last().copied().unwrap_or(1).max(1)))
}

/// The spatial frequencies the PSD plot spans, cycle/m: from ISO 8608's lowest band (or the
/// lowest bin) to 10 cycle/m (or the highest bin).
struct PsdRange {
    lo: f64,
    hi: f64,
}

impl PsdRange {
    fn of(d: &Described) -> Self {
        Self {
            lo: 0.011f64.min(d.psd.as_ref().map_or(0.011, |p| p.n_per_m[0])),
            hi: d.psd.as_ref().map_or(2.83, |p| {
                p.n_per_m.last().copied().unwrap_or(2.83).min(MAX_PSD_PER_M)
            }),
        }
    }

    /// Both ends on the timeline.
    fn ends(&self) -> Vec<i64> {
        [self.lo, self.hi].map(key).to_vec()
    }
}

/// The Welch bins up to the range's end (`/psd/welch`), averaged per timeline step, log10.
fn write_welch(rec: &RecordingStream, psd: &Psd, range: &PsdRange) -> anyhow::Result<()> {
    let mut rows: Vec<(i64, f64, usize)> = Vec::new();
    for (&n, &g) in psd
        .n_per_m
        .iter()
        .zip(&psd.g_m3)
        .filter(|(n, _)| **n <= range.hi)
    {
        let k = key(n);
        match rows.last_mut() {
            Some(r) if r.0 == k => {
                r.1 += g;
                r.2 += 1;
            }
            _ => rows.push((k, g, 1)),
        }
    }
    let p = path(&["psd", "welch"]);
    send_series_style(
        rec,
        &p,
        &["Welch PSD".into()],
        &[[165, 165, 165, 255]],
        1.0,
        None,
    )?;
    let (k, v): (Vec<i64>, Vec<f64>) = rows
        .iter()
        .filter(|r| r.1 > 0.0)
        .map(|r| (r.0, (r.1 / r.2 as f64).log10()))
        .unzip();
    rec.send_columns(
        p,
        [TimeColumn::new_sequence(ROAD_TIMELINE, k)],
        Scalars::new(v).columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// The third-octave averages fitted (`/psd/bands`) and the w = 2 line (`/psd/fit`).
fn write_fit(rec: &RecordingStream, f: &Fit, range: &PsdRange) -> anyhow::Result<()> {
    let p = path(&["psd", "bands"]);
    send_points_style(
        rec,
        &p,
        &["third-octave bands".into()],
        &[[90, 150, 240, 255]],
        MarkerShape::Circle,
        5.0,
    )?;
    send_series_style(
        rec,
        &p,
        &["third-octave bands".into()],
        &[[90, 150, 240, 255]],
        1.0,
        None,
    )?;
    let (k, v): (Vec<i64>, Vec<f64>) = f
        .bands
        .iter()
        .map(|b| (key(b.center_per_m), b.gd_m3.log10()))
        .unzip();
    rec.send_columns(
        p,
        [TimeColumn::new_sequence(ROAD_TIMELINE, k)],
        Scalars::new(v).columns_of_unit_batches()?,
    )?;
    let p = path(&["psd", "fit"]);
    send_series_style(
        rec,
        &p,
        &[format!("fit, w = 2: class {}", f.class.as_str())],
        &[[255, 150, 40, 255]],
        2.5,
        None,
    )?;
    let ends = [range.lo, range.hi];
    rec.send_columns(
        p,
        [TimeColumn::new_sequence(ROAD_TIMELINE, range.ends())],
        Scalars::new(ends.map(|n| (f.gd_n0_m3 * (n / N0_PER_M).powi(-2)).log10()))
            .columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// The ISO 8608 class boundaries A/B … G/H as straight lines (`/psd/classes`).
fn write_classes(rec: &RecordingStream, range: &PsdRange) -> anyhow::Result<()> {
    let p = path(&["psd", "classes"]);
    let names: Vec<String> = Grade::ALL[..7]
        .iter()
        .zip(&Grade::ALL[1..])
        .map(|(a, b)| format!("{}/{}", a.as_str(), b.as_str()))
        .collect();
    let colors: Vec<[u8; 4]> = (0..7)
        .map(|i| {
            super::style::lerp_color(
                &[[70, 210, 110], [240, 220, 80], [255, 70, 70]],
                i as f64 / 6.0,
            )
        })
        .collect();
    send_series_style(rec, &p, &names, &colors, 1.0, None)?;
    let ends = [range.lo, range.hi];
    let vals: Vec<f64> = ends
        .iter()
        .flat_map(|&n| {
            Grade::ALL[..7]
                .iter()
                .map(move |g| (g.band_m3().1 * (n / N0_PER_M).powi(-2)).log10())
        })
        .collect();
    rec.send_columns(
        p,
        [TimeColumn::new_sequence(ROAD_TIMELINE, range.ends())],
        Scalars::new(vals).columns(std::iter::repeat_n(7, 2))?,
    )?;
    Ok(())
}

/// The layout: the profile above the PSD, each over its own x range.
fn send_layout(
    rec: &RecordingStream,
    id: &str,
    px: (i64, i64),
    fx: (i64, i64),
) -> anyhow::Result<()> {
    let views = vec![
        Node::View(ViewNode::plot(
            "road/profile".into(),
            "Profile: elevation (mm) along distance (mm)",
            path(&["profile"]),
            px,
            bpc::Corner2D::RightTop,
            true,
        )),
        Node::View(ViewNode::plot(
            "road/psd".into(),
            "PSD: log10 Gd (m³) against 1000·log10 n (cycle/m); −1000 = n0 = 0.1 cycle/m",
            path(&["psd"]),
            fx,
            bpc::Corner2D::LeftBottom,
            true,
        )),
    ];
    let root = Node::grid("road-root".into(), "suspviz road", views, 1);
    send_blueprint(
        rec,
        ROAD_APP,
        &format!("{id}-blueprint"),
        &root,
        ROAD_TIMELINE,
    )
}
