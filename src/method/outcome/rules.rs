//! The rules that decide a stage: the feasibility of each cell and point under the share of
//! seeds, the objective, the choice, and the feasible ranges with their binding limits
//! (docs/model.md §5, §9.2).

use super::Frequency;
use super::{Cell, EdgeSpread, Limit, Point, Range, Spread, StageResult};
use crate::method::plan::{self, Stage};
use crate::scenario::Scenario;
use crate::sim::RunStats;

/// Margins, verdicts, objective, frequency summary, ranges and choice of a stage from its
/// points' cells, after the stages `previous` (whose first one's start point is the initial
/// selection the relative damage is measured against). The engine and the report both come
/// through here.
pub fn analyse(
    scenario: &Scenario,
    stage: Stage,
    mut pts: Vec<Point>,
    start: usize,
    previous: &[StageResult],
) -> StageResult {
    let reference = damage_reference(scenario, &pts, start, previous);
    evaluate(
        scenario,
        &mut pts,
        start,
        plan::weights(scenario),
        &reference,
    );
    for p in &mut pts {
        p.frequency = Some(Frequency::of(scenario, &p.suspension));
    }
    summarise(scenario, stage, pts, start)
}

/// The cells the relative damage of a stage's points is measured against: the initial
/// selection's, which is the start point of the first stage (`previous`'s first, else this
/// one's), in the order of every point's cells (speed-major, then seed). A `[design]` alone
/// has none: its ratios are null.
pub(super) fn damage_reference(
    scenario: &Scenario,
    pts: &[Point],
    start: usize,
    previous: &[StageResult],
) -> Vec<Cell> {
    if matches!(scenario.plan, crate::scenario::Plan::Design(_)) {
        return Vec::new();
    }
    match previous.first() {
        Some(first) => first.start_point().cells.clone(),
        None => pts[start].cells.clone(),
    }
}

/// `d / d_ref`, with a reference of no damage: 1 where the cell has none either, else +inf.
fn ratio(d: Option<f64>, d_ref: Option<f64>) -> Option<f64> {
    match (d, d_ref) {
        (Some(d), Some(r)) if r > 0.0 => Some(d / r),
        (Some(d), Some(_)) => Some(if d > 0.0 { f64::INFINITY } else { 1.0 }),
        _ => None,
    }
}

/// The four damage values per km of a cell the relative damage compares (suspension force
/// empty and full, then tire force empty and full), for each of `cells` (one point's, in
/// speed-major order): the cell's own, or with `damage.speed_shares` its seed's
/// share-weighted sum over the speeds, the same at every speed (docs/model.md §11.3).
/// `None` where not counted or diverged (a share of 0 leaves its speed out).
pub(crate) fn compared_damage(scenario: &Scenario, cells: &[Cell]) -> Vec<[Option<f64>; 4]> {
    let cells: Vec<&Cell> = cells.iter().collect();
    compared_damage_with(scenario.damage.as_ref(), scenario.seeds.len(), &cells)
}

/// [`compared_damage`] of `cells` (one point's, speed-major then seed, of `n_seeds` seeds)
/// under `damage` (its speed shares): of either layout. No cells (a `[design]` alone has no
/// initial selection to compare with): none.
pub(crate) fn compared_damage_with(
    damage: Option<&crate::scenario::Damage>,
    n_seeds: usize,
    cells: &[&Cell],
) -> Vec<[Option<f64>; 4]> {
    let own: Vec<[Option<f64>; 4]> = cells
        .iter()
        .map(|c| {
            let kept = |v: Option<f64>| v.filter(|_| !c.diverged);
            [
                kept(c.empty.suspension_damage_per_km),
                kept(c.full.suspension_damage_per_km),
                kept(c.empty.tire_damage_per_km),
                kept(c.full.tire_damage_per_km),
            ]
        })
        .collect();
    let Some(shares) = damage.and_then(|d| d.speed_shares.as_ref()) else {
        return own;
    };
    let duty: Vec<[Option<f64>; 4]> = (0..n_seeds)
        .map(|j| {
            std::array::from_fn(|q| {
                shares
                    .iter()
                    .enumerate()
                    .filter(|&(_, &w)| w > 0.0)
                    .try_fold(0.0, |sum, (i, &w)| {
                        own.get(i * n_seeds + j)?[q].map(|d| sum + w * d)
                    })
            })
        })
        .collect();
    (0..cells.len()).map(|k| duty[k % n_seeds]).collect()
}

/// What each of `cells` (one point's, speed-major then seed) is told of its damage under
/// `damage`: its [`Cell::relative_damage`] against `reference` (the initial selection's
/// [`compared_damage_with`], in the same order; empty: unknown) and, with speed shares, its
/// [`Cell::duty_damage_per_km`]. Nothing without `[damage]`. Of either layout.
pub(crate) fn damage_against(
    damage: Option<&crate::scenario::Damage>,
    n_seeds: usize,
    cells: &[&Cell],
    reference: &[[Option<f64>; 4]],
) -> Vec<DamageOf> {
    if damage.is_none() {
        return Vec::new();
    }
    let shares = damage.is_some_and(|d| d.speed_shares.is_some());
    compared_damage_with(damage, n_seeds, cells)
        .iter()
        .enumerate()
        .map(|(k, own)| DamageOf {
            relative: relative_damage(own, reference.get(k)),
            duty: shares.then_some(*own),
        })
        .collect()
}

/// A cell's damage against the reference's ([`damage_against`]).
pub(crate) struct DamageOf {
    pub relative: [Option<f64>; 4],
    pub duty: Option<[Option<f64>; 4]>,
}

impl DamageOf {
    /// Sets it on the cell.
    pub(crate) fn set(&self, c: &mut Cell) {
        c.relative_damage = self.relative;
        if let Some(d) = self.duty {
            c.duty_damage_per_km = d;
        }
    }
}

/// Each compared damage of a cell over the reference's ([`Cell::relative_damage`]).
fn relative_damage(
    own: &[Option<f64>; 4],
    reference: Option<&[Option<f64>; 4]>,
) -> [Option<f64>; 4] {
    match reference {
        Some(r) => std::array::from_fn(|q| ratio(own[q], r[q])),
        None => [None; 4],
    }
}

/// The feasibility rule: normalised margins of one cell, in [`Limit::of`] order, each > 0
/// when its limit is met. A diverged cell meets none. The relative damage is the cell's
/// [`Cell::relative_damage`]; without any (a shard's rows, before the merge, or a diverged
/// reference) its margin is not known and counts as met.
pub fn cell_margins(scenario: &Scenario, cell: &Cell) -> Vec<f64> {
    let (indexes, diverged) = (&cell.indexes, cell.diverged);
    let travel = scenario.travel_limit_m;
    // Either load: the worse of empty and full (a missing value counts as 0).
    let worst = |f: fn(&RunStats) -> Option<f64>| {
        f(&cell.empty)
            .unwrap_or(0.0)
            .max(f(&cell.full).unwrap_or(0.0))
    };
    Limit::of(scenario)
        .iter()
        .map(|l| {
            if diverged {
                return -f64::INFINITY;
            }
            match l {
                Limit::Index4TopOut => -indexes.index4 / travel,
                Limit::Index5BumpStop => (indexes.index5 + travel) / travel,
                Limit::Index3TireLoad => {
                    let cap = scenario
                        .tire_load_cap
                        .expect("the cap is set when its limit is checked");
                    (cap - indexes.index3) / cap
                }
                Limit::BumpStopForce => {
                    let cap = scenario
                        .bump_stop_force_cap
                        .expect("the cap is set when its limit is checked");
                    (cap - worst(|s| s.peak_bump_stop_force_n)) / cap
                }
                Limit::TimeOffGround => {
                    let cap = scenario
                        .time_off_ground_cap
                        .expect("the cap is set when its limit is checked");
                    (cap - worst(|s| Some(s.time_off_ground_s))) / cap
                }
                Limit::RelativeDamage => {
                    let cap = scenario
                        .relative_damage_cap
                        .expect("the cap is set when its limit is checked");
                    // No ratio known: nothing to cap.
                    cell.worst_relative_damage()
                        .map_or(f64::INFINITY, |worst| (cap - worst) / cap)
                }
            }
        })
        .collect()
}

/// Seeds that must meet every limit at each speed for a point to be feasible: the scenario's
/// `feasible_share` of them, rounded up (every seed at the default share of 1).
pub fn seeds_needed(scenario: &Scenario) -> usize {
    seeds_needed_of(scenario.feasible_share, scenario.seeds.len())
}

/// Seeds of `n` that a `share` needs, rounded up (at least one).
pub(crate) fn seeds_needed_of(share: f64, n: usize) -> usize {
    ((share * n as f64 - 1e-9).ceil() as usize).clamp(1, n)
}

/// Feasibility, share, margins and objective of every cell and point.
///
/// A point is feasible when at every speed at least [`seeds_needed`] seeds meet every limit.
/// Its margin to a limit is, at each speed, the margin that many seeds reach (the lowest of
/// all seeds when every seed must meet the limits), and then the lowest over the speeds, so
/// an edge interpolated on margins crosses zero where the share is met.
///
/// `damage_reference` are the initial selection's cells ([`damage_reference`]), which the
/// relative damage is measured against.
pub(super) fn evaluate(
    scenario: &Scenario,
    pts: &mut [Point],
    start: usize,
    weights: [f64; 3],
    damage_reference: &[Cell],
) {
    let n_seeds = scenario.seeds.len();
    let need = seeds_needed(scenario);
    let limits = Limit::of(scenario);
    let pts_reference: Vec<Cell> = pts[start].cells.clone();
    let damage_reference = compared_damage(scenario, damage_reference);
    for p in pts.iter_mut() {
        // Without [damage] nothing is compared: the ratios stay unknown.
        let cells: Vec<&Cell> = p.cells.iter().collect();
        let damage = damage_against(scenario.damage.as_ref(), n_seeds, &cells, &damage_reference);
        for (k, c) in p.cells.iter_mut().enumerate() {
            if let Some(d) = damage.get(k) {
                d.set(c);
            }
            c.margins = cell_margins(scenario, c);
            c.feasible = !c.margins.iter().any(|&v| v <= 0.0);
        }
        (p.objective, p.normalised) = objective_of(
            p.cells
                .iter()
                .zip(&pts_reference)
                .filter(|(c, _)| !c.diverged),
            parts,
            weights,
        );
        let v = verdict(
            &limits,
            p.cells.iter().map(|c| (c.margins.as_slice(), c.feasible)),
            n_seeds,
            need,
        );
        p.share = v.share;
        p.feasible = v.feasible;
        p.feasible_per_seed = v.per_seed;
        p.margins = v.margins;
    }
}

/// A point's verdict from its cells' margins and verdicts.
pub(crate) struct Verdict<L> {
    /// Per limit, the margin the share of seeds reaches at the worst speed.
    pub margins: Vec<(L, f64)>,
    /// Feasible at every speed, per seed.
    pub per_seed: Vec<bool>,
    /// The share of seeds that meet every limit, at the speed where it is lowest.
    pub share: f64,
    /// At every speed at least `need` seeds meet every limit.
    pub feasible: bool,
}

/// The share rule (docs/model.md §9.2) over a point's cells, speed-major then seed, each
/// given as its margins (in `limits` order) and verdict: the one place a point's
/// feasibility is decided, for the quarter car and the two-axle vehicle.
///
/// A point is feasible when at every speed at least `need` seeds meet every limit. Its
/// margin to a limit is, at each speed, the margin that many seeds reach (the lowest of all
/// seeds when every seed must meet the limits), and then the lowest over the speeds, so an
/// edge interpolated on margins crosses zero where the share is met.
pub(crate) fn verdict<'a, L: Copy>(
    limits: &[L],
    cells: impl Iterator<Item = (&'a [f64], bool)>,
    n_seeds: usize,
    need: usize,
) -> Verdict<L> {
    let cells: Vec<(&[f64], bool)> = cells.collect();
    let mut margins: Vec<(L, f64)> = limits.iter().map(|&l| (l, f64::INFINITY)).collect();
    let mut per_seed = vec![true; n_seeds];
    for (ci, (m, feasible)) in cells.iter().enumerate() {
        if need == n_seeds {
            for (slot, v) in margins.iter_mut().zip(m.iter()) {
                slot.1 = slot.1.min(*v);
            }
        }
        if !feasible {
            per_seed[ci % n_seeds] = false;
        }
    }
    let speeds: Vec<&[(&[f64], bool)]> = cells.chunks(n_seeds).collect();
    if need < n_seeds {
        for (li, slot) in margins.iter_mut().enumerate() {
            for cells in &speeds {
                let mut m: Vec<f64> = cells.iter().map(|c| c.0[li]).collect();
                m.sort_by(|a, b| b.total_cmp(a));
                slot.1 = slot.1.min(m[need - 1]);
            }
        }
    }
    let met: Vec<usize> = speeds
        .iter()
        .map(|cells| cells.iter().filter(|c| c.1).count())
        .collect();
    Verdict {
        margins,
        per_seed,
        share: met
            .iter()
            .map(|&k| k as f64 / n_seeds as f64)
            .fold(1.0, f64::min),
        feasible: met.iter().all(|&k| k >= need),
    }
}

/// Index1–3 of `c` normalised by the same cell of the reference point (a part whose
/// reference is not > 0 counts 0): the parts of the objective (docs/model.md §5.4).
pub(super) fn parts(c: &Cell, reference: &Cell) -> [f64; 3] {
    let r = [
        reference.indexes.index1,
        reference.indexes.index2,
        reference.indexes.index3,
    ];
    let ix = [c.indexes.index1, c.indexes.index2, c.indexes.index3];
    normalised_parts(ix, r)
}

/// Each value over its reference (a part whose reference is not > 0 counts 0).
pub(crate) fn normalised_parts<const N: usize>(ix: [f64; N], r: [f64; N]) -> [f64; N] {
    std::array::from_fn(|j| if r[j] > 0.0 { ix[j] / r[j] } else { 0.0 })
}

/// One cell's term of the objective: its weighted parts over the sum of the weights.
pub(crate) fn weighted(parts: [f64; 3], weights: [f64; 3], wsum: f64) -> f64 {
    (0..3).map(|j| weights[j] * parts[j]).sum::<f64>() / wsum
}

/// The objective of cells on the same roads as `reference`'s, as [`evaluate`] computes a
/// point's: the weighted, normalised Index1–3, averaged over the cells that did not diverge.
pub(super) fn objective_against(cells: &[Cell], reference: &[Cell], weights: [f64; 3]) -> f64 {
    objective_of(
        cells.iter().zip(reference).filter(|(c, _)| !c.diverged),
        parts,
        weights,
    )
    .0
}

/// The objective (docs/model.md §5.4) over cells paired with the reference point's on the
/// same roads, the diverged left out: the mean of each cell's weighted parts, and the mean
/// of each part (`∞` with no cell). The one place it is summed, for either layout.
pub(crate) fn objective_of<'a, C: 'a>(
    cells: impl Iterator<Item = (&'a C, &'a C)>,
    parts: impl Fn(&C, &C) -> [f64; 3],
    weights: [f64; 3],
) -> (f64, [f64; 3]) {
    let wsum: f64 = weights.iter().sum();
    let (mut objective, mut normalised, mut n) = (0.0, [0.0; 3], 0.0);
    for (c, r) in cells {
        let part = parts(c, r);
        objective += weighted(part, weights, wsum);
        for (v, x) in normalised.iter_mut().zip(part) {
            *v += x;
        }
        n += 1.0;
    }
    if n > 0.0 {
        (objective / n, normalised.map(|x| x / n))
    } else {
        (f64::INFINITY, [f64::INFINITY; 3])
    }
}

/// What the rules need of a sweep point, the quarter car's or the two-axle vehicle's.
pub(crate) trait Swept {
    type Limit: Copy;
    fn feasible(&self) -> bool;
    fn feasible_per_seed(&self) -> &[bool];
    fn objective(&self) -> f64;
    /// Per limit, the point's margin.
    fn margins(&self) -> &[(Self::Limit, f64)];
    fn n_cells(&self) -> usize;
    /// The margin of cell `ci` to the limit at `li`.
    fn cell_margin(&self, ci: usize, li: usize) -> f64;
}

/// `Swept` for a point type with fields `feasible`, `feasible_per_seed`, `objective`,
/// `margins` (per limit of type `$limit`) and `cells` (each with `margins`).
macro_rules! swept {
    ($point:ty, $limit:ty) => {
        impl $crate::method::outcome::Swept for $point {
            type Limit = $limit;
            fn feasible(&self) -> bool {
                self.feasible
            }
            fn feasible_per_seed(&self) -> &[bool] {
                &self.feasible_per_seed
            }
            fn objective(&self) -> f64 {
                self.objective
            }
            fn margins(&self) -> &[($limit, f64)] {
                &self.margins
            }
            fn n_cells(&self) -> usize {
                self.cells.len()
            }
            fn cell_margin(&self, ci: usize, li: usize) -> f64 {
                self.cells[ci].margins[li]
            }
        }
    };
}
pub(crate) use swept;

swept!(Point, Limit);

/// The chosen point (feasible with the lowest objective, else the least violating) and, when
/// nothing is feasible, the limit binding there.
pub(crate) fn choose<P: Swept>(pts: &[P]) -> (usize, Option<P::Limit>) {
    let min_margin = |p: &P| {
        p.margins()
            .iter()
            .map(|m| m.1)
            .fold(f64::INFINITY, f64::min)
    };
    if pts.iter().any(|p| p.feasible()) {
        let c = (0..pts.len())
            .filter(|&i| pts[i].feasible())
            .min_by(|&a, &b| pts[a].objective().total_cmp(&pts[b].objective()))
            .expect("a feasible point exists");
        (c, None)
    } else {
        let c = (0..pts.len())
            .max_by(|&a, &b| min_margin(&pts[a]).total_cmp(&min_margin(&pts[b])))
            .unwrap_or(0);
        let bind = pts[c]
            .margins()
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|m| m.0);
        (c, bind)
    }
}

/// The margin of point `p` to the limit at `li` over the cells of seed `si` alone.
pub(super) fn seed_margin<P: Swept>(n_seeds: usize, si: usize) -> impl Fn(&P, usize) -> f64 {
    move |p: &P, li: usize| {
        (0..p.n_cells())
            .filter(|ci| ci % n_seeds == si)
            .map(|ci| p.cell_margin(ci, li))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Per joint range, the spread over the seeds of their own ranges' edges: each seed's
/// ranges that overlap the joint one, taken together.
pub(super) fn edge_spread<L>(
    ranges: &[Range<L>],
    per_seed: &[(u64, Vec<Range<L>>)],
) -> Vec<EdgeSpread> {
    if per_seed.len() < 2 {
        return vec![];
    }
    ranges
        .iter()
        .map(|r| {
            let (mut lows, mut highs) = (Vec::new(), Vec::new());
            for (_, own) in per_seed {
                let over: Vec<&Range<L>> = own
                    .iter()
                    .filter(|o| o.low <= r.high && o.high >= r.low)
                    .collect();
                if let (Some(first), Some(last)) = (over.first(), over.last()) {
                    lows.push(first.low);
                    highs.push(last.high);
                }
            }
            EdgeSpread {
                low: Spread::of(lows),
                high: Spread::of(highs),
            }
        })
        .collect()
}

pub(super) fn summarise(
    scenario: &Scenario,
    stage: Stage,
    pts: Vec<Point>,
    start: usize,
) -> StageResult {
    let values: Vec<f64> = pts.iter().map(|p| p.value).collect();
    let d = decide(&pts, &values, &scenario.seeds);
    StageResult {
        stage,
        points: pts,
        start,
        chosen: d.chosen,
        any_feasible: d.any_feasible,
        ranges: d.ranges,
        ranges_per_seed: d.ranges_per_seed,
        binding: d.binding,
        edge_spread: d.edge_spread,
        map: None,
    }
}

/// What the rules decide of a sweep: its choice, and its feasible ranges for all seeds and
/// per seed with the spread of their edges.
pub(crate) struct Decision<L> {
    pub any_feasible: bool,
    pub chosen: usize,
    pub binding: Option<L>,
    pub ranges: Vec<Range<L>>,
    pub ranges_per_seed: Vec<(u64, Vec<Range<L>>)>,
    pub edge_spread: Vec<EdgeSpread>,
}

/// The choice and ranges of a sweep's analysed points, whose swept values are `values`.
pub(crate) fn decide<P: Swept>(pts: &[P], values: &[f64], seeds: &[u64]) -> Decision<P::Limit> {
    let any_feasible = pts.iter().any(|p| p.feasible());
    let (chosen, binding) = choose(pts);
    let ranges = feasible_ranges(pts, values, |p| p.feasible(), |p, li| p.margins()[li].1);
    let n_seeds = seeds.len();
    let ranges_per_seed: Vec<(u64, Vec<Range<P::Limit>>)> = seeds
        .iter()
        .enumerate()
        .map(|(si, &seed)| {
            (
                seed,
                feasible_ranges(
                    pts,
                    values,
                    |p| p.feasible_per_seed()[si],
                    seed_margin(n_seeds, si),
                ),
            )
        })
        .collect();
    let edge_spread = edge_spread(&ranges, &ranges_per_seed);
    Decision {
        any_feasible,
        chosen,
        binding,
        ranges,
        ranges_per_seed,
        edge_spread,
    }
}

/// Contiguous feasible runs of grid points, with edges interpolated where the binding limit's
/// margin crosses zero between the last infeasible and the first feasible point. `margin`
/// gives a point's margin to the limit at position `li` of [`Limit::of`].
pub(crate) fn feasible_ranges<P: Swept>(
    pts: &[P],
    values: &[f64],
    feasible: impl Fn(&P) -> bool,
    margin: impl Fn(&P, usize) -> f64,
) -> Vec<Range<P::Limit>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        if !feasible(&pts[i]) {
            i += 1;
            continue;
        }
        let lo = i;
        while i + 1 < pts.len() && feasible(&pts[i + 1]) {
            i += 1;
        }
        let hi = i;
        let (low, low_limit) = if lo == 0 {
            (values[0], None)
        } else {
            edge(
                (&pts[lo - 1], values[lo - 1]),
                (&pts[lo], values[lo]),
                &margin,
            )
        };
        let (high, high_limit) = if hi + 1 == pts.len() {
            (values[hi], None)
        } else {
            edge(
                (&pts[hi + 1], values[hi + 1]),
                (&pts[hi], values[hi]),
                &margin,
            )
        };
        out.push(Range {
            low,
            high,
            low_limit,
            high_limit,
        });
        i += 1;
    }
    out
}

/// Where the limits violated at `bad` are all met again on the way to `good` (each with its
/// value along the axis): the crossing
/// nearest to `good` among the violated limits, by linear interpolation of their margins.
pub(super) fn edge<P: Swept>(
    (bad, bad_value): (&P, f64),
    (good, good_value): (&P, f64),
    margin: &impl Fn(&P, usize) -> f64,
) -> (f64, Option<P::Limit>) {
    let mut best: Option<(f64, P::Limit)> = None;
    for (li, &(limit, _)) in bad.margins().iter().enumerate() {
        let (mb, mg) = (margin(bad, li), margin(good, li));
        if mb > 0.0 {
            continue;
        }
        let t = if mb.is_finite() && mg.is_finite() && mg > mb {
            mb / (mb - mg)
        } else {
            1.0
        };
        let x = bad_value + t.clamp(0.0, 1.0) * (good_value - bad_value);
        let nearer = match best {
            None => true,
            Some((bx, _)) => (x - good_value).abs() < (bx - good_value).abs(),
        };
        if nearer {
            best = Some((x, limit));
        }
    }
    match best {
        Some((x, l)) => (x, Some(l)),
        None => (0.5 * (bad_value + good_value), None),
    }
}
