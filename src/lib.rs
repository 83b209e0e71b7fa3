//! suspviz: graphical matching of suspension stiffness, damping and tension/compression
//! ratio for vehicles whose load changes a lot between empty and full.
//!
//! ```text
//! scenario.toml
//!   └─ scenario::load        serde mirror of the file → validated, typed Scenario (SI units)
//!       └─ method::plan      stages × sweep points × speeds × seeds → work items (batches of runs)
//!           └─ method::engine  runs the items through sim, stage by stage, hands results to sinks
//!               └─ sim       road + quarter cars stepped in lockstep (RK4) → RunStats, traces
//!                   └─ outcome   indexes, margins, verdicts, frequency summary, ranges, choice:
//!                            the result model, decided once (outcome::analyse)
//!                       └─ output  Parquet (through the table declarations) and Rerun: draw it
//! report  ← reads indexes.parquet through the same declarations, rebuilds the same model
//!           with outcome::analyse, draws it as table, markdown, json, html
//! ```
//!
//! This file is the library's whole public face: the scenario, the plan and the result
//! model, the engine and its sinks, the report, the commands, and the physics (for checks
//! against exact answers). Everything else is private to the crate. The frequency domain
//! (partial and modal frequencies, damping ratios, transmissibility, Lyapunov RMS, initial
//! selection) sits beside `sim` in the vehicle module; the equations are in docs/model.md.

// `!(x <= max)` is the deliberate form of a check that must also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod app;
pub(crate) mod csv;
pub(crate) mod damage;
pub(crate) mod error;
pub(crate) mod look;
pub(crate) mod method;
pub(crate) mod output;
pub(crate) mod report;
pub(crate) mod road;
pub(crate) mod scenario;
pub(crate) mod sim;
pub mod units;
pub(crate) mod vehicle;

/// Errors: bad input (exit code 2) and non-physical parameters.
pub use error::{ParamError, UsageError, chain_text};
/// The engine and the interface of its outputs.
pub use method::engine::{Progress, run};
/// The result model and the one function that decides it.
pub use method::outcome::{
    Cell, Frequency, Limit, Outcome, Point, Range, StageResult, analyse, cell_margins,
    describe_diverged,
};
/// What runs: stages, roles, options.
pub use method::plan::{Options, Role, Stage, TimeSeries};
pub use method::sink::{Sink, TraceGroup, TraceRun};
/// The outputs.
pub use output::{VERSION, parquet::ParquetSink, rerun::RerunSink};
/// Scenario files: load and validate.
pub use scenario::two_axle::VehicleScenario;
pub use scenario::{
    AnyScenario, Initial, PartFiles, Plan, RoadFiles, Scenario, ScenarioError, load, load_any,
    parse, parse_any, parse_any_with, parse_with,
};

/// The Rerun recordings' application ids, timelines and constants.
pub mod rerun_sink {
    pub use crate::output::rerun::{
        FRAME_DT_S, ROAD_APP, ROAD_TIMELINE, SWEEP_TIMELINE, SWEEPS_APP, TIME_TIMELINE,
        TIMESERIES_APP, TRANSMISSIBILITY_POINTS, ViewerUri,
    };
}

/// `suspviz report`: the recording folder read back into the result model, and its renderers.
pub mod reports {
    pub use crate::app::report::of_folder as report;
    pub use crate::output::stored::{Stored, load, read_folder, rebuild};
    pub use crate::report::view::Report;
    pub use crate::report::{Format, render};
}

/// The physics: the quarter car, roads, the time loop, indexes and ISO 2631 comfort.
pub mod physics {
    pub use crate::method::indexes::{INDEX_INFO, IndexInfo, Indexes, engineering_units};
    pub use crate::road::{
        F0_HZ, Grade, N0_PER_M, Pulse, PulseShape, PulseTrain, Road, RoadGen, RoadKind, RoadStep,
        Segment, road_gain, road_pole,
    };
    pub use crate::sim::comfort::{WkFilter, comfort_band, wk_magnitude_analog};
    pub use crate::sim::isa::{self, Isa, IsaError};
    pub use crate::sim::{
        DamageCount, InitialState, LANES, RoadTape, RunSpec, RunStats, RunTrace, Sim, SimConfig,
        SimError, TraceBlock, check,
    };
    pub use crate::vehicle::corner::{
        BlowOff, Corner, Curve, DamperTable, MAX_PART_POINTS, MAX_STOP_POINTS, SpringKind,
        SpringTable, Stop,
    };
    pub use crate::vehicle::{
        FrequencySummary, G, LinearCorner, Load, Mode, Modes, StationaryRms, Suspension,
        Transmissibility, Vehicle, initial_selection, partial_damping_ratio, partial_frequency_hz,
        stationary_rms, stationary_rms_enveloped, stationary_rms_on,
    };
}

/// Load cycles and pseudo-damage (docs/model.md §11): the streaming rainflow counter of
/// ASTM E1049 §5.4.4 and the damage sum `Σ n·(ΔF/F_ref)^m`.
pub mod durability {
    pub use crate::damage::{
        Cycle, CycleList, Cycles, IndexedCycles, PseudoDamage, REFERENCE_RANGE_N, Rainflow,
        cycles_of, damage_of,
    };
}

/// The two-axle vehicle in the pitch plane (docs/model.md §10): its model, modes, response,
/// stationary RMS and time loop.
pub mod two_axle {
    pub use crate::sim::two_axle::{
        DelayLine, SeatStats, VehicleRun, VehicleRunTrace, VehicleSim, VehicleState, VehicleStats,
        VehicleTraceBlock, check_vehicle,
    };
    pub use crate::vehicle::two_axle::{
        AxleCorner, AxleDesigns, AxleLoads, Body, ModeLabel, PitchPlane, Seat, StaticForces,
        StationaryVehicle, TwoAxle, VehicleMode, VehicleResponse, stationary_vehicle_at,
        stationary_vehicle_on,
    };
    pub use crate::vehicle::{Axle, AxleParam, PerLoad};

    /// The method on two axles: a design evaluated, the stages per axle and the map.
    pub use crate::method::vehicle::map::{VehicleMap, map_designs};
    pub use crate::method::vehicle::matching::{
        VehicleMatched, VehiclePoint, VehicleStage, sweep_points,
    };
    pub use crate::method::vehicle::{
        VehicleCell, VehicleLimit, VehicleOutcome, VehicleStudy, evaluate,
    };
    pub use crate::scenario::two_axle::{
        AxleInitial, Objective, VehicleMapSpec, VehicleMatching, VehiclePlan,
    };
}
