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
