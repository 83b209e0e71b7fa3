//! A measured (profile) road as the report states it.

use serde::Serialize;

use crate::scenario::Scenario;

/// A profile road: its file, ISO 8608 class and IRI (docs/model.md §3.6–3.7).
#[derive(Debug, Clone, Serialize)]
pub struct RoadReport {
    pub file: String,
    pub format: crate::road::file::Format,
    pub sha256: String,
    pub lateral_m: f64,
    pub contact_length_m: f64,
    pub length_m: f64,
    pub spacing_m: f64,
    pub rms_mm: f64,
    pub grade_percent: f64,
    /// ISO 8608 class with w = 2 (`None`: not resolved).
    pub class: Option<&'static str>,
    pub gd_n0_m3: Option<f64>,
    pub iri_m_per_km: Option<f64>,
    /// "ISO 8608 class D (Gd(n0) = ...), IRI 16.54 m/km".
    pub describe: String,
    /// A profile shorter than a run: it is repeated.
    pub notes: Vec<String>,
    /// An OpenCRG file's lateral offset of the long section, m (`None`: a CSV or Parquet
    /// file, which holds one long section).
    #[serde(skip)]
    pub crg_lateral_m: Option<f64>,
}

/// The road, when it is a profile.
pub(super) fn road_report(scenario: &Scenario) -> Option<RoadReport> {
    let s = scenario.road_summary.as_ref()?;
    let src = s.source.as_ref()?;
    let mut repeated: Vec<(f64, f64)> = scenario
        .speeds_kmh
        .iter()
        .copied()
        .zip(scenario.road_laps())
        .filter(|(_, laps)| *laps > 1.0 + 1e-9)
        .collect();
    repeated.sort_by(|a, b| a.0.total_cmp(&b.0));
    let notes = repeated
        .into_iter()
        .map(|(v, laps)| {
            format!(
                "at {v} km/h a run covers the {:.1} m profile {laps:.2} times: it is repeated",
                s.length_m
            )
        })
        .collect();
    Some(RoadReport {
        file: src.file.clone(),
        format: src.format,
        sha256: src.sha256.clone(),
        lateral_m: src.lateral_m,
        contact_length_m: s.contact_length_m,
        length_m: s.length_m,
        spacing_m: s.spacing_m,
        rms_mm: s.rms_mm,
        grade_percent: s.grade_percent,
        class: s.class.map(|c| c.as_str()),
        gd_n0_m3: s.gd_n0_m3,
        iri_m_per_km: s.iri_m_per_km,
        describe: s.describe(),
        notes,
        crg_lateral_m: src.format.is_crg().then_some(src.lateral_m),
    })
}
