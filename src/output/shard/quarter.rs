//! A quarter car's map shard: its slice of the map's work items (one speed, one seed, a
//! batch of whole points), written as the shard's tables, and the merge's check that the
//! shards' runs cover the map once.

use std::path::Path;

use super::super::file_metadata;
use super::super::table::{INDEX_COLUMNS, RUN_COLUMNS, RunRow, Writer};
use super::{Read, shard_metadata, write_manifest};
use crate::error::UsageError;
use crate::method::engine::MapWork;
use crate::method::outcome::{self, Cell, Point};
use crate::method::plan::{RunIndex, Stage, SweepStats};
use crate::method::shard::Shard;
use crate::scenario::Scenario;
use crate::sim::RunStats;

/// Writes a shard's folder contents into `dir` (a temporary folder the caller moves into
/// place): `stats` are the statistics of the shard's items, in item order.
pub fn write(
    dir: &Path,
    scenario: &Scenario,
    work: &MapWork,
    shard: Shard,
    stats: &[Vec<RunStats>],
    opts: &crate::method::plan::Options,
) -> anyhow::Result<()> {
    let range = shard.items(work.items.len());
    let kv = shard_metadata(file_metadata(scenario), shard);
    let mut runs = Writer::create(&dir.join(super::RUNS), RUN_COLUMNS, &kv, 3)?;
    let mut indexes = Writer::create(&dir.join("indexes.parquet"), INDEX_COLUMNS, &kv, 3)?;
    let grid = work.grid.map.as_ref().expect("a map's grid");
    let mut n_runs = 0;
    for (it, st) in work.items[range.clone()].iter().zip(stats) {
        let (speed_kmh, seed) = (scenario.speeds_kmh[it.speed], scenario.seeds[it.seed]);
        for (&r, s) in it.runs.iter().zip(st) {
            let run = RunIndex::at(r);
            runs.push(RunRow::of(run.point, None, run.load, speed_kmh, seed, s));
            n_runs += 1;
        }
        // Batches hold whole points: a point's empty and full run side by side.
        for (pair, s) in it.runs.chunks(2).zip(st.chunks(2)) {
            let p = RunIndex::at(pair[0]).point;
            debug_assert_eq!(pair, RunIndex::of_point(p).map(RunIndex::position));
            let (coefficient, suspension) = work.grid.points[p];
            let mut point = Point::new(Stage::Map, p, coefficient, suspension, vec![]);
            point.y_coefficient = Some(grid.y_coefficients[grid.xy(p).1]);
            point.objective = f64::NAN;
            point.share = f64::NAN;
            let mut cell = Cell::new(speed_kmh, seed, s[0], s[1]);
            cell.margins = outcome::cell_margins(scenario, &cell);
            cell.feasible = !cell.margins.iter().any(|&v| v <= 0.0);
            indexes.push(crate::output::parquet::row_of(
                Stage::Map,
                p == work.grid.start,
                false,
                &scenario.vehicle,
                &point,
                &cell,
            ));
        }
        if runs.pending() >= 1 << 16 {
            runs.flush()?;
            indexes.flush()?;
        }
    }
    runs.close()?;
    indexes.close()?;
    write_manifest(
        dir,
        &scenario.name,
        &scenario.source_text,
        shard,
        range,
        n_runs,
        opts,
    )
}
/// Every run's statistics from the shards' rows, each shard checked to hold its own items and
/// each run to be in exactly one shard.
pub(super) fn fill_stats(
    dir: &Path,
    scenario: &Scenario,
    work: &MapWork,
    read: &[Read],
    count: usize,
) -> Result<SweepStats, UsageError> {
    let mut cover = Coverage::new(scenario, work.specs.len());
    for r in read {
        let expected = Shard {
            index: r.manifest.shard,
            count,
        }
        .items(work.items.len());
        if r.manifest.items != [expected.start, expected.end] {
            return Err(UsageError(format!(
                "{}: holds items {:?}, a shard {}/{count} of this map holds {expected:?}",
                r.label, r.manifest.items, r.manifest.shard
            )));
        }
        for row in &r.rows {
            cover.fill(scenario, &r.label, row)?;
        }
    }
    cover.finish(dir, scenario)
}

/// The statistics filled so far, and which runs (per speed and seed) they cover.
struct Coverage {
    stats: SweepStats,
    /// Per (speed, seed, run), speed-major.
    seen: Vec<bool>,
    n_runs: usize,
}

impl Coverage {
    fn new(scenario: &Scenario, n_runs: usize) -> Self {
        Self {
            stats: SweepStats::new(scenario, n_runs),
            seen: vec![false; n_runs * scenario.speeds_kmh.len() * scenario.seeds.len()],
            n_runs,
        }
    }

    /// One run's row of the shard `label`: of a speed, seed and point the map has, and not
    /// already in another shard.
    fn fill(&mut self, scenario: &Scenario, label: &str, row: &RunRow) -> Result<(), UsageError> {
        let speed = scenario
            .speeds_kmh
            .iter()
            .position(|&v| v.to_bits() == row.speed_kmh.to_bits());
        let seed = scenario.seeds.iter().position(|&v| v as i64 == row.seed);
        let run = RunIndex::new(row.point as usize, row.load).position();
        let (Some(speed), Some(seed)) = (speed, seed) else {
            return Err(UsageError(format!(
                "{label}: a run at {} km/h, seed {}, which the scenario does not have",
                row.speed_kmh, row.seed
            )));
        };
        if row.point < 0 || run >= self.n_runs {
            return Err(UsageError(format!(
                "{label}: map point {} does not exist",
                row.point
            )));
        }
        let slot = (speed * scenario.seeds.len() + seed) * self.n_runs + run;
        if std::mem::replace(&mut self.seen[slot], true) {
            return Err(UsageError(format!(
                "{label}: point {} {} at {} km/h seed {} is in two shards",
                row.point,
                row.load.as_str(),
                row.speed_kmh,
                row.seed
            )));
        }
        self.stats.set(speed, seed, RunIndex::at(run), row.stats());
        Ok(())
    }

    /// The statistics, once no run of the map is missing.
    fn finish(self, dir: &Path, scenario: &Scenario) -> Result<SweepStats, UsageError> {
        if let Some(slot) = self.seen.iter().position(|s| !s) {
            let (road, run) = (slot / self.n_runs, RunIndex::at(slot % self.n_runs));
            return Err(UsageError(format!(
                "{}: the shards lack point {} {} at {} km/h seed {}",
                dir.display(),
                run.point,
                run.load.as_str(),
                scenario.speeds_kmh[road / scenario.seeds.len()],
                scenario.seeds[road % scenario.seeds.len()]
            )));
        }
        Ok(self.stats)
    }
}
