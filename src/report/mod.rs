//! The report: feasible ranges and the chosen design of an outcome, in four formats.
//!
//! `suspviz report` reads a recording folder back into the result model
//! ([`crate::output::stored`]); the report's view ([`view::build`]) is drawn from that once,
//! and each format's renderer reads only the view.

mod html;
pub mod json;
pub mod markdown;
pub mod text;
pub mod vehicle;
pub mod view;
pub use view::map_report;

use crate::method::outcome::Outcome;
use crate::scenario::Scenario;

/// `x` with `p` decimals, in scientific notation from 1e9 on: a table's column stays a
/// readable width for a value no design gives (an edited table, a run near divergence),
/// instead of printing its hundreds of integer digits.
pub(crate) fn fixed(x: f64, p: usize) -> String {
    if x.abs() >= 1e9 {
        format!("{x:.p$e}")
    } else {
        format!("{x:.p$}")
    }
}

/// Output formats of `report`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Table,
    Markdown,
    Json,
    /// One self-contained page with the method's figures (inline SVG).
    Html,
}

/// Renders the report of an outcome in one format.
pub fn render(scenario: &Scenario, outcome: &Outcome, format: Format) -> anyhow::Result<String> {
    render_with(scenario, outcome, &[], format)
}

/// [`render`] with the recorded runs' load spectra (`spectra.parquet`), which the page draws
/// as exceedance diagrams.
pub fn render_with(
    scenario: &Scenario,
    outcome: &Outcome,
    spectra: &[crate::output::table::SpectrumRow],
    format: Format,
) -> anyhow::Result<String> {
    let mut report = view::build(scenario, outcome);
    report.spectra = view::spectra::of(outcome, spectra);
    Ok(match format {
        Format::Json => json::render(&report)?,
        Format::Table => text::render(&report),
        Format::Markdown => markdown::render(&report),
        Format::Html => html::render(&report)?,
    })
}
