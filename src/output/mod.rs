//! Outputs: the sinks that implement [`crate::method::sink::Sink`], the tables they write, and
//! a recording folder read back ([`stored`]).

pub mod parquet;
pub mod rerun;
pub mod shard;
pub mod stored;
pub mod table;
pub mod vehicle;

use crate::scenario::Scenario;

/// Version of suspviz written into every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Key-value metadata every output carries: the scenario text, its name, the seeds and the
/// suspviz version; on a profile road also its file's name, SHA-256 and lateral offset, and
/// the road's whole description as JSON (`suspviz.road`: what `report` reads back).
pub fn file_metadata(s: &Scenario) -> Vec<(&'static str, String)> {
    metadata_of(
        &s.source_text,
        &s.name,
        &s.seeds,
        s.road_summary.as_ref(),
        &s.part_files,
    )
}

/// The metadata key of the measured parts' files a scenario read: a JSON object of each
/// file's text by its name as the scenario writes it (what `report`, `replay` and `merge`
/// read instead of the files).
pub const PARTS_KEY: &str = "suspviz.parts";

/// The measured parts' files recorded in a table's metadata (none: read beside the scenario).
pub fn recorded_parts(
    metadata: &std::collections::HashMap<String, String>,
) -> anyhow::Result<crate::scenario::PartFiles> {
    match metadata.get(PARTS_KEY) {
        None => Ok(crate::scenario::PartFiles::Relative),
        Some(j) => Ok(crate::scenario::PartFiles::Recorded(
            serde_json::from_str(j)
                .map_err(|e| anyhow::anyhow!("the {PARTS_KEY} metadata is not readable: {e}"))?,
        )),
    }
}

/// [`file_metadata`] from its parts (a two-axle scenario's as a quarter car's).
pub fn metadata_of(
    source_text: &str,
    name: &str,
    seeds: &[u64],
    road_summary: Option<&crate::road::roughness::Summary>,
    part_files: &std::collections::BTreeMap<String, String>,
) -> Vec<(&'static str, String)> {
    let mut kv = vec![
        ("suspviz.scenario", source_text.to_owned()),
        ("suspviz.scenario_name", name.to_owned()),
        (
            "suspviz.seeds",
            serde_json::to_string(seeds).expect("seeds serialise"),
        ),
        ("suspviz.version", VERSION.to_string()),
    ];
    if let Some(r) = road_summary {
        if let Some(src) = &r.source {
            kv.push(("suspviz.road.file", src.file.clone()));
            kv.push(("suspviz.road.sha256", src.sha256.clone()));
            kv.push(("suspviz.road.lateral_m", src.lateral_m.to_string()));
        }
        kv.push((
            "suspviz.road",
            serde_json::to_string(r).expect("the road description serialises"),
        ));
    }
    if !part_files.is_empty() {
        kv.push((
            PARTS_KEY,
            serde_json::to_string(part_files).expect("the parts' texts serialise"),
        ));
    }
    kv
}
