//! `suspviz schema`: the JSON Schema of a scenario file, either layout.

use crate::scenario::raw::RawScenario;
use crate::scenario::two_axle::raw::RawVehicleScenario;

/// A scenario file: the quarter car's, or a two-axle vehicle's (`[vehicle] layout =
/// "two_axle"`). Only its schema is used.
#[derive(schemars::JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum ScenarioFile {
    /// The paper's quarter car (one corner).
    QuarterCar(Box<RawScenario>),
    /// A two-axle vehicle with its seat.
    TwoAxle(Box<RawVehicleScenario>),
}

/// `suspviz schema`.
pub fn schema() -> anyhow::Result<()> {
    let schema = schemars::schema_for!(ScenarioFile);
    println!("{}", serde_json::to_string_pretty(&schema)?);
    Ok(())
}
