//! suspviz: graphical matching of suspension stiffness, damping and tension/compression
//! ratio for vehicles whose load changes a lot between empty and full.
//!
//! ```text
//! scenario.toml
//!   └─ scenario::load        serde mirror of the file → validated, typed Scenario (SI units)
//!       └─ plan              stages × sweep points × speeds × seeds → work items (batches of runs)
//!           └─ engine        runs the items through sim, stage by stage, hands results to sinks
//!               └─ sim       road + quarter cars stepped in lockstep (RK4) → RunStats, traces
//!                   └─ model indexes, margins, verdicts, frequency summary, ranges, choice:
//!                            the result model, decided once (model::analyse)
//!                       └─ sink  Parquet (through the table declarations) and Rerun: draw it
//! report  ← reads indexes.parquet through the same declarations, rebuilds the same model
//!           with model::analyse, draws it as table, markdown, json
//! ```
//!
//! This file is the library's whole public face: the scenario, the plan and the result
//! model, the engine and its sinks, the report, the commands, and the physics (for checks
//! against exact answers). Everything else is private to the crate. The frequency domain
//! (partial and modal frequencies, damping ratios, transmissibility, Lyapunov RMS, initial
//! selection) sits beside `sim` in the vehicle module; the equations are in docs/model.md.

pub(crate) mod comfort;
pub(crate) mod corner;
pub(crate) mod crg;
pub(crate) mod engine;
pub(crate) mod error;
pub(crate) mod indexes;
pub(crate) mod model;
pub(crate) mod plan;
pub(crate) mod profile;
pub(crate) mod report;
pub(crate) mod road;
pub(crate) mod roughness;
pub(crate) mod scenario;
pub(crate) mod shard;
pub(crate) mod sim;
pub(crate) mod sink;
pub(crate) mod table;
pub(crate) mod vehicle;
pub(crate) mod commands;

/// Errors: bad input (exit code 2) and non-physical parameters.
pub use error::{ParamError, UsageError};
/// Scenario files: load and validate.
pub use scenario::{Initial, Plan, RoadFiles, Scenario, ScenarioError, load, parse, parse_with};
/// What runs: stages, roles, options.
pub use plan::{Options, Role, Stage, TimeSeries};
/// The result model and the one function that decides it.
pub use model::{Cell, Frequency, Limit, Outcome, Point, Range, StageResult, analyse, cell_margins, describe_diverged};
/// The engine and the interface of its outputs.
pub use engine::{Progress, Sink, TraceGroup, TraceRun, run};
/// The outputs.
pub use sink::{VERSION, parquet::ParquetSink, rerun::RerunSink};

/// The Rerun recordings' application ids, timelines and constants.
pub mod rerun_sink {
    pub use crate::sink::rerun::{FRAME_DT_S, ROAD_APP, ROAD_TIMELINE, SWEEP_TIMELINE, SWEEPS_APP, TIME_TIMELINE, TIMESERIES_APP, TRANSMISSIBILITY_POINTS, ViewerUri};
}

/// `suspviz report`: the recording folder read back into the result model, and its renderers.
pub mod reports {
    pub use crate::report::model::Report;
    pub use crate::report::{Format, Stored, load, read_folder, rebuild, render, report};
}

/// The commands behind the command line.
pub mod app {
    pub use crate::commands::{
        CheckArgs, ESTIMATED_RUN_STEPS_PER_S_PER_CORE, MergeArgs, ReplayArgs, RoadArgs, RunArgs, check, describe_road, merge, replay, report, road, run, schema,
    };
    pub use crate::shard::{Shard, ShardArg, from_env as shard_from_env};
}

/// The physics: the quarter car, roads, the time loop, indexes and ISO 2631 comfort.
pub mod physics {
    pub use crate::comfort::{WkFilter, comfort_band, wk_magnitude_analog};
    pub use crate::corner::{BlowOff, Corner, MAX_STOP_POINTS, SpringKind, Stop};
    pub use crate::indexes::{INDEX_INFO, IndexInfo, Indexes, engineering_units};
    pub use crate::road::{F0_HZ, Grade, N0_PER_M, Pulse, PulseShape, PulseTrain, Road, RoadGen, RoadKind, RoadStep, Segment, road_gain, road_pole};
    pub use crate::sim::{InitialState, LANES, RoadTape, RunSpec, RunStats, RunTrace, SimConfig, SimError, TraceBlock, check, free_decay, simulate, simulate_batch, simulate_on, simulate_traced};
    pub use crate::vehicle::{
        FrequencySummary, G, LinearCorner, Load, Mode, Modes, StationaryRms, Suspension, Transmissibility, Vehicle, initial_selection,
        partial_damping_ratio, partial_frequency_hz, stationary_rms, stationary_rms_enveloped, stationary_rms_on,
    };
}
