//! `suspviz schema`: the JSON Schema of a scenario file.

/// `suspviz schema`.
pub fn schema() -> anyhow::Result<()> {
    let schema = schemars::schema_for!(crate::scenario::raw::RawScenario);
    println!("{}", serde_json::to_string_pretty(&schema)?);
    Ok(())
}
