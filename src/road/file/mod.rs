//! Profile files: the readers of each format.

pub mod crg;
