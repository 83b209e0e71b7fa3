//! Rerun recordings (stub: being written).

use std::path::Path;

use crate::matching::{Outcome, Sink, StageResult, TraceGroup};
use crate::scenario::Scenario;

/// Writes the `.rrd` recordings of a run into the output folder.
pub struct RerunSink {}

impl RerunSink {
    /// `timeseries`: whether traced runs will be sent (time series and replay).
    pub fn create(_dir: &Path, _scenario: &Scenario, _timeseries: bool) -> anyhow::Result<Self> {
        Ok(Self {})
    }
}

impl Sink for RerunSink {
    fn trace(&mut self, _group: &TraceGroup) -> anyhow::Result<()> {
        Ok(())
    }
    fn stage(&mut self, _scenario: &Scenario, _stage: &StageResult) -> anyhow::Result<()> {
        Ok(())
    }
    fn finish(&mut self, _scenario: &Scenario, _outcome: &Outcome) -> anyhow::Result<()> {
        Ok(())
    }
}
