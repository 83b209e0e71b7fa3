//! The commands behind the CLI, one file each. Errors are typed enough for `main` to pick the
//! exit code: [`UsageError`](crate::UsageError) (bad input, exit 2), anything else exit 1.
//! The commands that write a recording (`run`, `merge`) write it through the atomic output
//! folder of [`output_dir`]: SIGINT and SIGTERM remove the temporary folder and exit 130 / 143.

mod check;
mod merge;
mod output_dir;
mod replay;
pub(crate) mod report;
mod road;
mod road_copy;
mod run;
mod schema;
mod viewer;

pub use crate::method::shard::{Shard, ShardArg, ShardError, from_env as shard_from_env};
pub use check::{CheckArgs, ESTIMATED_RUN_STEPS_PER_S_PER_CORE, check};
pub use merge::{MergeArgs, merge};
pub use replay::{ReplayArgs, replay};
pub use report::report;
pub use road::{RoadArgs, describe_road, road};
pub use run::{RunArgs, run};
pub use schema::schema;
