//! The commands behind the CLI, one file each. Errors are typed enough for `main` to pick the
//! exit code: [`UsageError`](crate::UsageError) (bad input, exit 2), anything else exit 1.
//! The commands that write a recording (`run`, `merge`) write it through the atomic output
//! folder of [`output_dir`]: SIGINT and SIGTERM remove the temporary folder and exit 130 / 143.

mod check;
mod merge;
mod output_dir;
mod rainflow;
mod replay;
pub(crate) mod report;
mod road;
mod road_copy;
mod run;
mod schema;
mod vehicle;
mod viewer;

pub use crate::method::shard::{Shard, ShardArg, ShardError, from_env as shard_from_env};
pub use check::{
    CheckArgs, ESTIMATED_RUN_STEPS_PER_S_PER_CORE, ESTIMATED_VEHICLE_STEPS_PER_S_PER_CORE, check,
};
pub use merge::{MergeArgs, merge};
pub use rainflow::{RainflowArgs, RainflowFormat, rainflow, rainflow_text};
pub use replay::{ReplayArgs, replay};
pub use report::report;
pub use road::{RoadArgs, describe_road, road};
pub use run::{RunArgs, run};
pub use schema::schema;

/// `SUSPVIZ_ISA=avx512|avx2|neon|scalar`: every simulation of this process on that
/// instruction-set path (for benchmarks and for comparing paths), if this CPU has it. The
/// results are the same bits on every path; only the speed differs.
pub fn isa_from_env() -> Result<(), crate::UsageError> {
    match std::env::var("SUSPVIZ_ISA") {
        Ok(name) => crate::sim::isa::select_by_name(name.trim())
            .map(|_| ())
            .map_err(|e| crate::UsageError(format!("SUSPVIZ_ISA={name:?}: {e}"))),
        Err(_) => Ok(()),
    }
}
