//! The two-axle vehicle's method (docs/model.md §10): a design evaluated at every speed,
//! seed and load (design), the limits it is judged by (limit), and the matching: each
//! stage's sweep on each axle in turn, judged on the whole vehicle (matching).

mod design;
mod limit;
pub mod matching;

pub use design::*;
pub use limit::VehicleLimit;
