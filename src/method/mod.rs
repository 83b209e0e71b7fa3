//! The method: what runs (plan), running it (engine), the result model it decides once
//! (outcome), the seven indexes, and a map split across machines (shard).

pub mod engine;
pub mod indexes;
pub mod outcome;
pub mod plan;
pub mod shard;
pub mod sink;
pub mod vehicle;
