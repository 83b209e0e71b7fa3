//! Outputs. Each sink receives results in the stable order of [`crate::engine::Sink`].

pub mod parquet;
pub mod rerun;

use crate::scenario::Scenario;

/// Version of suspviz written into every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Key-value metadata every output carries: the scenario text, its name, the seeds and the
/// suspviz version.
pub fn file_metadata(s: &Scenario) -> Vec<(&'static str, String)> {
    vec![
        ("suspviz.scenario", s.source_text.clone()),
        ("suspviz.scenario_name", s.name.clone()),
        ("suspviz.seeds", serde_json::to_string(&s.seeds).expect("seeds serialise")),
        ("suspviz.version", VERSION.to_string()),
    ]
}
