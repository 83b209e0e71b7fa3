//! suspviz: graphical matching of suspension stiffness, damping and tension/compression
//! ratio for vehicles whose load changes a lot between empty and full.
//!
//! ```text
//! scenario.toml
//!   └─ scenario::load        serde mirror of the file → validated, typed Scenario (SI units)
//!       └─ plan              stages × sweep points × speeds × loads × seeds → batches of runs
//!           └─ sim           road + quarter car, stepped in lockstep over a batch → statistics
//!               └─ indexes   statistics → Index1..7, peaks (no I/O, pure functions)
//!                   └─ matching   feasibility, interpolated edges, optimum → next stage
//!                       └─ sink  Rerun (.rrd) and Parquet, written as results arrive
//! report  ← reads the Parquet back, never the simulation
//! ```
//! The frequency domain (partial and modal frequencies, damping ratios, transmissibility,
//! Lyapunov RMS, initial selection) sits beside `sim` in [`vehicle`].

pub mod comfort;
pub mod error;
pub mod indexes;
pub mod road;
pub mod sim;
pub mod vehicle;
pub mod matching;
pub mod scenario;
pub mod sink;
pub mod app;
pub mod cli;
pub mod report;
