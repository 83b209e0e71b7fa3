//! A two-axle map shard: its slice of the map's points, each simulated at every speed, seed
//! and load ([`crate::method::vehicle::simulate`]), written as the shard's tables; and the
//! merge's check that the shards' runs cover every point once, the cells rebuilt from their
//! bits.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use super::super::table::{
    self, INDEX_COLUMNS, RUN_COLUMNS, RunRow, VEHICLE_RUN_COLUMNS, VehicleRunRow, Writer,
};
use super::{Read, shard_metadata, write_manifest};
use crate::error::UsageError;
use crate::method::plan::Options;
use crate::method::shard::Shard;
use crate::method::vehicle::{self, PointDesign, VehicleCell, VehicleLimit, cell_of, judge};
use crate::output::vehicle::{metadata, provisional_rows};
use crate::scenario::two_axle::VehicleScenario;
use crate::sim::RunStats;
use crate::sim::two_axle::VehicleStats;
use crate::vehicle::{Axle, Load, PerLoad};

const VEHICLE_RUNS: &str = "vehicle_runs.parquet";

/// A map's designs as [`crate::method::vehicle::map::designs_of`] gives them: x-major, each
/// with its x and y coefficient.
pub type MapDesigns = [PointDesign];

/// A two-axle map's shards put together.
pub struct GatheredMap {
    pub scenario: VehicleScenario,
    /// Every point's design, and the start point.
    pub designs: Vec<PointDesign>,
    pub start: usize,
    /// Per point, its cells (speed-major, then seed), not yet judged.
    pub cells: Vec<Vec<VehicleCell>>,
}

/// Writes the shard's folder contents into `dir` (a temporary folder the caller moves into
/// place): `cells` are those of the map's points `points`, in order.
#[allow(clippy::too_many_arguments)]
pub fn write(
    dir: &Path,
    s: &VehicleScenario,
    shard: Shard,
    points: Range<usize>,
    designs: &MapDesigns,
    start: usize,
    cells: &[Vec<VehicleCell>],
    opts: &Options,
) -> anyhow::Result<()> {
    let kv = shard_metadata(metadata(s), shard);
    let mut runs = Writer::create(&dir.join("runs.parquet"), RUN_COLUMNS, &kv, 3)?;
    let mut vehicle_runs = Writer::create(&dir.join(VEHICLE_RUNS), VEHICLE_RUN_COLUMNS, &kv, 3)?;
    let mut indexes = Writer::create(&dir.join("indexes.parquet"), INDEX_COLUMNS, &kv, 3)?;
    let limits = VehicleLimit::of(s);
    let corners = crate::output::vehicle::corners(s);
    let m = s.map.as_ref().expect("a map's shard");
    let sweep_axle = m.x.common_axle(m.y);
    let mut n_runs = 0;
    for (p, point_cells) in points.clone().zip(cells) {
        for c in point_cells {
            for load in Load::BOTH {
                let st = c.stats.get(load);
                for a in Axle::ALL {
                    runs.push(RunRow::of(
                        p,
                        Some(a),
                        load,
                        c.speed_kmh,
                        c.seed,
                        st.axle(a),
                    ));
                }
                vehicle_runs.push(VehicleRunRow::of(p, load, c.speed_kmh, c.seed, st));
                n_runs += 1;
            }
            let mut judged = c.clone();
            judge(s, &limits, &mut judged);
            for row in provisional_rows(sweep_axle, p, &designs[p], &corners, p == start, &judged) {
                indexes.push(row);
            }
        }
        if runs.pending() >= 1 << 16 {
            runs.flush()?;
            vehicle_runs.flush()?;
            indexes.flush()?;
        }
    }
    runs.close()?;
    vehicle_runs.close()?;
    indexes.close()?;
    write_manifest(dir, &s.name, &s.source_text, shard, points, n_runs, opts)
}

/// One run's three rows as the shards give them: the front and rear corners', the vehicle's.
#[derive(Default, Clone)]
struct Slot {
    front: Option<RunStats>,
    rear: Option<RunStats>,
    vehicle: Option<VehicleRunRow>,
}

/// Puts the shards `read` (found in the folders `found`) of the two-axle map `s` together:
/// each shard checked to hold its own points and each run to be in exactly one shard.
pub(super) fn gather(
    dir: &Path,
    s: VehicleScenario,
    found: &BTreeMap<(usize, usize), PathBuf>,
    read: &[Read],
    count: usize,
) -> anyhow::Result<GatheredMap> {
    let (designs, start) = vehicle::map::designs_of(&s, None)
        .ok_or_else(|| UsageError("the shards' scenario is not a map alone".into()))?;
    let (n_speeds, n_seeds) = (s.speeds_kmh.len(), s.seeds.len());
    let mut slots = vec![Slot::default(); designs.len() * n_speeds * n_seeds * 2];
    for r in read {
        let expected = Shard {
            index: r.manifest.shard,
            count,
        }
        .items(designs.len());
        if r.manifest.items != [expected.start, expected.end] {
            return Err(UsageError(format!(
                "{}: holds points {:?}, a shard {}/{count} of this map holds {expected:?}",
                r.label, r.manifest.items, r.manifest.shard
            ))
            .into());
        }
        let at = |point: i32, load: Load, speed_kmh: f64, seed: i64| -> Result<usize, UsageError> {
            let i = s
                .speeds_kmh
                .iter()
                .position(|&v| v.to_bits() == speed_kmh.to_bits());
            let j = s.seeds.iter().position(|&v| v as i64 == seed);
            let (Some(i), Some(j)) = (i, j) else {
                return Err(UsageError(format!(
                    "{}: a run at {speed_kmh} km/h, seed {seed}, which the scenario does not have",
                    r.label
                )));
            };
            if point < 0 || !expected.contains(&(point as usize)) {
                return Err(UsageError(format!(
                    "{}: map point {point} is not one of its points {expected:?}",
                    r.label
                )));
            }
            Ok(((point as usize * n_speeds + i) * n_seeds + j) * 2 + load as usize)
        };
        let twice = |what: &str, point: i32, load: Load, v: f64, seed: i64| {
            UsageError(format!(
                "{}: {what} of point {point} {} at {v} km/h seed {seed} is given twice",
                r.label,
                load.as_str()
            ))
        };
        for row in &r.rows {
            let k = at(row.point, row.load, row.speed_kmh, row.seed)?;
            let slot = match row.axle {
                Some(Axle::Front) => &mut slots[k].front,
                Some(Axle::Rear) => &mut slots[k].rear,
                None => {
                    return Err(UsageError(format!(
                        "{}: a quarter car's run in a two-axle map's shard; rerun it",
                        r.label
                    ))
                    .into());
                }
            };
            if slot.replace(row.stats()).is_some() {
                let axle = row.axle.map_or("", Axle::as_str);
                return Err(twice(
                    &format!("the {axle} corner"),
                    row.point,
                    row.load,
                    row.speed_kmh,
                    row.seed,
                )
                .into());
            }
        }
        let path = found[&(count, r.manifest.shard)].join(VEHICLE_RUNS);
        for row in table::read(&path, VEHICLE_RUN_COLUMNS)?.rows {
            let k = at(row.point, row.load, row.speed_kmh, row.seed)?;
            let (p, l, v, seed) = (row.point, row.load, row.speed_kmh, row.seed);
            if slots[k].vehicle.replace(row).is_some() {
                return Err(twice("the vehicle's run", p, l, v, seed).into());
            }
        }
    }
    let mut stats: Vec<VehicleStats> = Vec::with_capacity(slots.len());
    for (k, slot) in slots.into_iter().enumerate() {
        let found = match (slot.front, slot.rear, slot.vehicle) {
            (Some(f), Some(r), Some(v)) => v.stats(f, r),
            _ => None,
        };
        let Some(st) = found else {
            let (road, load) = (k / 2, Load::BOTH[k % 2]);
            let (p, rest) = (road / (n_speeds * n_seeds), road % (n_speeds * n_seeds));
            return Err(UsageError(format!(
                "{}: the shards lack point {p} {} at {} km/h seed {} (or part of its rows)",
                dir.display(),
                load.as_str(),
                s.speeds_kmh[rest / n_seeds],
                s.seeds[rest % n_seeds]
            ))
            .into());
        };
        stats.push(st);
    }
    let cells = stats
        .chunks(n_speeds * n_seeds * 2)
        .map(|point| {
            point
                .chunks(2)
                .enumerate()
                .map(|(road, pair)| {
                    cell_of(
                        s.speeds_kmh[road / n_seeds],
                        s.seeds[road % n_seeds],
                        PerLoad::new(pair[0], pair[1]),
                    )
                })
                .collect()
        })
        .collect();
    Ok(GatheredMap {
        scenario: s,
        designs,
        start,
        cells,
    })
}
