//! `[map]`: a design-space map (docs/model.md §9.1), checked on its own and against the
//! stages (`[matching]` gives it its weights and feasible share; `[design]` excludes it).

use super::Invalid;
use super::numbers::{Num, grid, positive};
use crate::scenario::MapSpec;
use crate::scenario::raw::{RawMap, RawParam, RawScenario};
use crate::vehicle::Param;

/// The map, if the scenario has one.
pub fn map(raw: &RawScenario) -> Result<Option<MapSpec>, Invalid> {
    let Some(m) = &raw.map else { return Ok(None) };
    let spec = map_spec(m)?;
    if raw.design.is_some() {
        return Err(Invalid::new(
            "map",
            "a map spans designs around the initial selection (or the stages' choice): give [map] without [design]",
        ));
    }
    if raw.matching.is_some() {
        if let Some(v) = m.feasible_share {
            return Err(Invalid::new(
                "map.feasible_share",
                format!(
                    "{} is not allowed here: with [matching] the map takes the stages' feasible_share; give it in [matching] only",
                    Num(v)
                ),
            ));
        }
        if m.weights.is_some() {
            return Err(Invalid::new(
                "map.weights",
                "not allowed here: with [matching] the map takes the stages' weights; give them in [matching] only",
            ));
        }
    }
    Ok(Some(spec))
}

/// A `[map]` section checked on its own.
fn map_spec(m: &RawMap) -> Result<MapSpec, Invalid> {
    let param = |p: RawParam| match p {
        RawParam::Stiffness => Param::Stiffness,
        RawParam::Damping => Param::Damping,
        RawParam::Ratio => Param::Ratio,
    };
    let (x, y) = (param(m.x), param(m.y));
    if x == y {
        return Err(Invalid::new(
            "map.y",
            format!(
                "{:?} is the parameter along x too: map two different parameters (stiffness, damping, ratio)",
                y.as_str()
            ),
        ));
    }
    let mut fixed = None;
    for (p, v) in [
        (Param::Stiffness, m.stiffness),
        (Param::Damping, m.damping),
        (Param::Ratio, m.ratio),
    ] {
        let Some(v) = v else { continue };
        let key = format!("map.{}", p.as_str());
        if p == x || p == y {
            return Err(Invalid::new(
                key,
                format!(
                    "{} = {} is not allowed: {} is mapped (along {}); give a value only for the parameter that is not mapped",
                    p.as_str(),
                    Num(v),
                    p.as_str(),
                    if p == x { "x" } else { "y" }
                ),
            ));
        }
        fixed = Some(positive(&key, v)?);
    }
    Ok(MapSpec {
        x,
        y,
        x_coefficients: grid("map.x_coefficients", &m.x_coefficients)?,
        y_coefficients: grid("map.y_coefficients", &m.y_coefficients)?,
        fixed,
    })
}
