//! Rainflow counting as in ASTM E1049-85 (2011) §5.4.4, one sample at a time.
//!
//! The samples go through [`Rainflow::push`] as they come (a simulation step, a row of a
//! file); no series is kept. The counter keeps the last sample and the direction it came from
//! to find the turning points (reversals), and a stack of turning points not yet closed into
//! a cycle: on a bounded signal it stays short. Each cycle is handed to a [`Cycles`] sink the
//! moment it closes; [`Rainflow::finish`] counts what remains (the residue) as half cycles.
//!
//! The rules, with `X` the range of the last two turning points and `Y` the range before it:
//! while there are three or more points, if `X < Y` read the next point; else if `Y` holds the
//! series' first point, count `Y` as a half cycle and drop that first point; else count `Y` as
//! one cycle and drop its two points. At the end, each range left is half a cycle.
//!
//! The first and the last samples are turning points. A sample equal to the one before it is
//! skipped (a plateau's turning point is its last sample); a reversal is where the product of
//! the differences before and after is negative.
//! These are also the rules of the `rainflow` package on PyPI, which the tests count the same
//! random series with.

/// Where a closed cycle goes: its range (`|a − b|`), its mean and its count (1 for a full
/// cycle, 0.5 for a half cycle).
pub trait Cycles {
    fn cycle(&mut self, range: f64, mean: f64, count: f64);
}

/// A cycle as counted, with the sample indexes of its two turning points (the first one's
/// first).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    pub range: f64,
    pub mean: f64,
    pub count: f64,
    pub start: u64,
    pub end: u64,
}

/// Every cycle, in the order it closed (for `suspviz rainflow` and the tests).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CycleList(pub Vec<Cycle>);

/// Most counters [`Rainflow::push_lanes`] counts at once (a batch's lanes).
pub const MAX_LANES: usize = 16;
/// Most samples of each counter [`Rainflow::push_lanes`] takes at once.
pub const LANE_BLOCK: usize = 64;

/// One sample `v` of a series whose last sample was `x`, reached by the difference `d`: `x`
/// is written to `turns[k]` and kept (`k` moves on) when it is a turning point, without a
/// branch. `k` must be below the block's length (it is at most the samples before `v` in the
/// block). `v == x` is `dv == 0` for finite samples: then neither a turning point (the product
/// is 0) nor a new direction.
#[inline(always)]
fn next_sample(v: f64, x: &mut f64, d: &mut f64, turns: &mut [f64; LANE_BLOCK], k: &mut usize) {
    let dv = v - *x;
    turns[*k & (LANE_BLOCK - 1)] = *x;
    *k += usize::from(*d * dv < 0.0);
    *d = if dv == 0.0 { *d } else { dv };
    *x = v;
}

/// The turning points of [`MAX_LANES`] series over one block of at most [`LANE_BLOCK`] rows,
/// side by side: bit `r` of lane `i`'s mask is set when the sample before row `r` (lane `i`'s
/// `x` for `r = 0`) is a turning point, as [`next_sample`] decides it; `x` and `d` move on to
/// the block's end. Exact comparisons only, so every instruction set finds the same points:
/// `avx2` (the caller's instruction-set path has it) compiles the loop for AVX2 where the CPU
/// has it, else it runs on the target's baseline.
fn find_turns<const N: usize>(
    rows: &[[f64; N]],
    offset: usize,
    x: &mut [f64; MAX_LANES],
    d: &mut [f64; MAX_LANES],
    avx2: bool,
) -> [u64; MAX_LANES] {
    #[cfg(target_arch = "x86_64")]
    if avx2 && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2.
        return unsafe { find_turns_avx2(rows, offset, x, d) };
    }
    let _ = avx2;
    find_turns_impl(rows, offset, x, d)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx,sse4.2")]
fn find_turns_avx2<const N: usize>(
    rows: &[[f64; N]],
    offset: usize,
    x: &mut [f64; MAX_LANES],
    d: &mut [f64; MAX_LANES],
) -> [u64; MAX_LANES] {
    find_turns_impl(rows, offset, x, d)
}

#[inline(always)]
fn find_turns_impl<const N: usize>(
    rows: &[[f64; N]],
    offset: usize,
    x: &mut [f64; MAX_LANES],
    d: &mut [f64; MAX_LANES],
) -> [u64; MAX_LANES] {
    debug_assert!(rows.len() <= LANE_BLOCK);
    let mut turns = [0u64; MAX_LANES];
    let (mut xs, mut ds) = (*x, *d);
    for (r, row) in rows.iter().enumerate() {
        let v: &[f64; MAX_LANES] = row[offset..offset + MAX_LANES]
            .try_into()
            .expect("MAX_LANES samples");
        let bit = 1u64 << r;
        for i in 0..MAX_LANES {
            let dv = v[i] - xs[i];
            turns[i] |= if ds[i] * dv < 0.0 { bit } else { 0 };
            ds[i] = if dv == 0.0 { ds[i] } else { dv };
            xs[i] = v[i];
        }
    }
    (*x, *d) = (xs, ds);
    turns
}

/// The sink of one lane of [`Rainflow::push_lanes`].
struct Lane<'a, F>(usize, &'a mut F);

impl<F: FnMut(usize, f64, f64, f64)> Cycles for Lane<'_, F> {
    #[inline]
    fn cycle(&mut self, range: f64, mean: f64, count: f64) {
        (self.1)(self.0, range, mean, count)
    }
}

/// A streaming rainflow counter of one signal.
#[derive(Debug, Clone, Default)]
pub struct Rainflow {
    /// Samples pushed.
    n: u64,
    /// The last sample that differed from the one before it, and the index of the last
    /// sample equal to it.
    x: f64,
    at: u64,
    /// The difference that led to `x` (0 while the series has not moved).
    d: f64,
    /// Turning points not yet closed (value, sample index); the bottom one is the series'
    /// first point until a half cycle drops it.
    stack: Vec<(f64, u64)>,
}

impl Rainflow {
    pub fn new() -> Self {
        Self::default()
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> u64 {
        self.n
    }

    /// The next sample. Cycles that close at it go to `out`.
    #[inline]
    pub fn push(&mut self, value: f64, out: &mut impl Cycles) {
        self.push_indexed(value, &mut Indexless(out));
    }

    /// [`Rainflow::push`] of a run of samples: the same count, faster. The turning points are
    /// found without a branch (on a noisy force most samples are one, and a branch on it
    /// would be mispredicted half the time), collected, and then go to the stack.
    pub fn push_all(&mut self, values: impl IntoIterator<Item = f64>, out: &mut impl Cycles) {
        let mut values = values.into_iter();
        while self.n < 2 {
            match values.next() {
                Some(v) => self.push(v, out),
                None => return,
            }
        }
        const CHUNK: usize = LANE_BLOCK;
        let mut turns = [0.0; CHUNK];
        let (mut x, mut d, mut n) = (self.x, self.d, self.n);
        loop {
            // At most CHUNK samples, so at most CHUNK turning points: the loop holds no test
            // of its own and no call, and `x`, `d` stay in registers.
            let (mut k, mut m) = (0, 0);
            for v in values.by_ref().take(CHUNK) {
                next_sample(v, &mut x, &mut d, &mut turns, &mut k);
                m += 1;
            }
            n += m as u64;
            let mut ts = turns[..k].iter();
            self.turns(
                k,
                || (*ts.next().expect("k points"), 0),
                &mut Indexless(out),
            );
            if m < CHUNK {
                break;
            }
        }
        // The indexes are not kept on this path: its sink takes none.
        (self.x, self.d, self.n, self.at) = (x, d, n, n - 1);
    }

    /// [`Rainflow::push_all`] of several counters at once, one block of samples of each:
    /// `rows[s][offset + i]` is sample `s` of `counters[i]` (at most [`LANE_BLOCK`] rows and
    /// [`MAX_LANES`] counters, each with two samples or more already). The rows are read
    /// whole, every counter's turning points found side by side, and then each counter's go
    /// to its stack in order, so the cycles are `push_all`'s, lane by lane; they go to
    /// `out(lane, range, mean, count)`. With `avx2` (the caller's instruction-set path has
    /// it) the turning points are found by a loop compiled for AVX2, where the CPU has it:
    /// the same points.
    pub fn push_lanes<const N: usize>(
        counters: &mut [Rainflow],
        rows: &[[f64; N]],
        offset: usize,
        avx2: bool,
        mut out: impl FnMut(usize, f64, f64, f64),
    ) {
        assert!(counters.len() <= MAX_LANES && rows.len() <= LANE_BLOCK);
        assert!(offset + MAX_LANES <= N, "a row holds every lane");
        assert!(
            counters.iter().all(|c| c.n >= 2),
            "two samples before push_lanes"
        );
        let (mut x, mut d) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
        for (i, c) in counters.iter().enumerate() {
            (x[i], d[i]) = (c.x, c.d);
        }
        // Lanes past the counters are read too (a batch's spare lanes): their turns are never
        // used.
        let turns = find_turns(rows, offset, &mut x, &mut d, avx2);
        for (i, c) in counters.iter_mut().enumerate() {
            // Bit `r`: the sample before row `r` is a turning point (the counter's last one
            // for `r = 0`), in order.
            let (mut m, first) = (turns[i], c.x);
            let next = || {
                let r = m.trailing_zeros() as usize;
                m &= m - 1;
                (
                    if r == 0 {
                        first
                    } else {
                        rows[r - 1][offset + i]
                    },
                    0,
                )
            };
            let k = turns[i].count_ones() as usize;
            c.turns(k, next, &mut Indexless(&mut Lane(i, &mut out)));
            (c.x, c.d) = (x[i], d[i]);
            c.n += rows.len() as u64;
            c.at = c.n - 1;
        }
    }

    /// [`Rainflow::push`] for a sink that wants the turning points' sample indexes.
    #[inline]
    pub fn push_indexed(&mut self, value: f64, out: &mut impl IndexedCycles) {
        let i = self.n;
        self.n += 1;
        match i {
            0 => {
                self.x = value;
                self.at = 0;
                self.turn(value, 0, out);
            }
            1 => {
                self.d = value - self.x;
                self.x = value;
                self.at = 1;
            }
            _ => {
                if value == self.x {
                    // A plateau's turning point is its last sample.
                    self.at = i;
                    return;
                }
                let d = value - self.x;
                if self.d * d < 0.0 {
                    let (x, at) = (self.x, self.at);
                    self.turn(x, at, out);
                }
                self.x = value;
                self.at = i;
                self.d = d;
            }
        }
    }

    /// The end of the series: its last sample is a turning point, and the ranges left count
    /// as half cycles. The counter is then empty, ready for another series.
    pub fn finish(&mut self, out: &mut impl Cycles) {
        self.finish_indexed(&mut Indexless(out));
    }

    /// [`Rainflow::finish`] for a sink that wants the sample indexes.
    pub fn finish_indexed(&mut self, out: &mut impl IndexedCycles) {
        if self.n >= 2 {
            // The last sample, at its own index (a run of equal samples ends the series).
            let (x, at) = (self.x, self.n - 1);
            self.turn(x, at, out);
        }
        for w in self.stack.windows(2) {
            let ((a, ia), (b, ib)) = (w[0], w[1]);
            out.cycle(a, ia, b, ib, 0.5);
        }
        // Empty again, keeping the stack's allocation.
        self.stack.clear();
        let stack = std::mem::take(&mut self.stack);
        *self = Self {
            stack,
            ..Self::default()
        };
    }

    /// A turning point: onto the stack, closing what it closes.
    #[inline]
    fn turn(&mut self, x: f64, at: u64, out: &mut impl IndexedCycles) {
        self.turns(1, || (x, at), out);
    }

    /// `k` turning points, each `next()` (value, sample index) in order: onto the stack,
    /// closing what each closes. The stack's length is kept in a register and the stack is a
    /// slice as long as it can grow here, instead of a `Vec` whose length is read and written
    /// back around every push and pop (about a sixth faster on a noisy force).
    #[inline]
    fn turns(
        &mut self,
        k: usize,
        mut next: impl FnMut() -> (f64, u64),
        out: &mut impl IndexedCycles,
    ) {
        let mut n = self.stack.len();
        self.stack.resize(n + k, (0.0, 0));
        let s = &mut self.stack[..];
        for _ in 0..k {
            s[n] = next();
            n += 1;
            while n >= 3 {
                let ((x1, i1), (x2, i2), (x3, _)) = (s[n - 3], s[n - 2], s[n - 1]);
                let (big_x, big_y) = ((x3 - x2).abs(), (x2 - x1).abs());
                if big_x < big_y {
                    break;
                }
                if n == 3 {
                    // Y holds the series' first point: half a cycle, and the first point goes.
                    out.cycle(x1, i1, x2, i2, 0.5);
                    (s[0], s[1]) = (s[1], s[2]);
                    n = 2;
                } else {
                    out.cycle(x1, i1, x2, i2, 1.0);
                    s[n - 3] = s[n - 1];
                    n -= 2;
                }
            }
        }
        self.stack.truncate(n);
    }
}

/// A sink that is also told the turning points' sample indexes.
pub trait IndexedCycles {
    fn cycle(&mut self, a: f64, a_at: u64, b: f64, b_at: u64, count: f64);
}

struct Indexless<'a, C: Cycles>(&'a mut C);

impl<C: Cycles> IndexedCycles for Indexless<'_, C> {
    #[inline]
    fn cycle(&mut self, a: f64, _: u64, b: f64, _: u64, count: f64) {
        self.0.cycle((a - b).abs(), 0.5 * (a + b), count);
    }
}

impl IndexedCycles for CycleList {
    fn cycle(&mut self, a: f64, a_at: u64, b: f64, b_at: u64, count: f64) {
        self.0.push(Cycle {
            range: (a - b).abs(),
            mean: 0.5 * (a + b),
            count,
            start: a_at,
            end: b_at,
        });
    }
}

/// The cycles of a whole series.
pub fn cycles_of(series: impl IntoIterator<Item = f64>) -> Vec<Cycle> {
    let mut rf = Rainflow::new();
    let mut out = CycleList::default();
    for x in series {
        rf.push_indexed(x, &mut out);
    }
    rf.finish_indexed(&mut out);
    out.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (range, count) summed per range, sorted by range.
    fn by_range(c: &[Cycle]) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = Vec::new();
        let mut c = c.to_vec();
        c.sort_by(|a, b| a.range.total_cmp(&b.range));
        for x in c {
            match v.last_mut() {
                Some((r, n)) if *r == x.range => *n += x.count,
                _ => v.push((x.range, x.count)),
            }
        }
        v
    }

    #[test]
    fn the_standards_example_gives_its_published_cycles() {
        // ASTM E1049-85 (2011), Fig. 6 and Table 4 (§5.4.4): the sequence and its count.
        let c = cycles_of([-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]);
        assert_eq!(
            by_range(&c),
            vec![(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
        );
        // The full cycle of range 4 is −1…3 (points 4 and 5), the one of range 8 is 4…−4.
        assert!(
            c.iter()
                .any(|x| x.count == 1.0 && x.range == 4.0 && (x.start, x.end) == (4, 5))
        );
    }

    #[test]
    fn pushing_in_pieces_and_at_once_count_the_same() {
        let s: Vec<f64> = (0..5000)
            .map(|i| {
                let t = i as f64 * 0.013;
                (t * 3.1).sin() + 0.4 * (t * 11.7).cos() + 0.1 * (t * 47.0).sin()
            })
            .collect();
        let whole = cycles_of(s.iter().copied());
        let mut rf = Rainflow::new();
        let mut out = CycleList::default();
        for chunk in s.chunks(37) {
            for &x in chunk {
                rf.push_indexed(x, &mut out);
            }
        }
        rf.finish_indexed(&mut out);
        assert_eq!(out.0, whole);
        // Half cycles only at the residue's ends: total count × 2 is whole.
        let total: f64 = whole.iter().map(|c| c.count).sum();
        assert_eq!((2.0 * total).fract(), 0.0);
    }

    /// A (range, mean, count) sink for the side-by-side counters.
    #[derive(Default)]
    struct Plain(Vec<(f64, f64, f64)>);

    impl Cycles for Plain {
        fn cycle(&mut self, range: f64, mean: f64, count: f64) {
            self.0.push((range, mean, count));
        }
    }

    #[test]
    fn counters_side_by_side_count_as_each_alone() {
        // Sixteen series of plateaus, ramps and noise, in rows of 64 values as a batch's
        // block holds them (the lanes at offset 16), counted side by side and one by one.
        let lanes = 13; // fewer counters than lanes: the spare ones are read, never counted
        let value = |i: usize, s: usize| -> f64 {
            let t = s as f64 * 0.011 + i as f64;
            let noise = ((s * 7919 + i * 104_729) % 1000) as f64 / 1000.0 - 0.5;
            ((t * (1.0 + i as f64 * 0.3)).sin() * 3.0 + noise).round() / 4.0
        };
        let steps = 64 * 9 + 17;
        let mut alone: Vec<(Rainflow, Plain)> = (0..lanes).map(|_| Default::default()).collect();
        for (i, (rf, o)) in alone.iter_mut().enumerate() {
            rf.push_all((0..steps).map(|s| value(i, s)), o);
            rf.finish(o);
        }
        // The baseline loop and, where the CPU has it, the AVX2 one.
        for avx2 in [false, true] {
            let mut together: Vec<Rainflow> = vec![Rainflow::new(); lanes];
            let mut out: Vec<Plain> = (0..lanes).map(|_| Plain::default()).collect();
            for (i, rf) in together.iter_mut().enumerate() {
                // The first two samples one by one, as a batch's first block does.
                rf.push_all((0..2).map(|s| value(i, s)), &mut out[i]);
            }
            let mut s = 2;
            while s < steps {
                let n = (steps - s).min(LANE_BLOCK);
                let rows: Vec<[f64; 64]> = (s..s + n)
                    .map(|step| {
                        std::array::from_fn(|c| {
                            if (16..32).contains(&c) {
                                value(c - 16, step)
                            } else {
                                f64::NAN
                            }
                        })
                    })
                    .collect();
                Rainflow::push_lanes(&mut together, &rows, 16, avx2, |i, r, m, c| {
                    out[i].cycle(r, m, c)
                });
                s += n;
            }
            for (i, rf) in together.iter_mut().enumerate() {
                rf.finish(&mut out[i]);
                assert!(!out[i].0.is_empty());
                assert_eq!(out[i].0, alone[i].1.0, "lane {i}, avx2 {avx2}");
            }
        }
    }

    #[test]
    fn flat_and_short_series_count_nothing_or_one_half_cycle() {
        assert!(cycles_of([]).is_empty());
        assert!(cycles_of([1.0]).is_empty());
        assert_eq!(by_range(&cycles_of([1.0, 3.0])), vec![(2.0, 0.5)]);
        assert_eq!(by_range(&cycles_of([2.0; 10])), vec![(0.0, 0.5)]);
        // Repeated samples do not make turning points.
        assert_eq!(
            cycles_of([0.0, 1.0, 1.0, 1.0, 0.0]),
            cycles_of([0.0, 1.0, 1.0, 1.0, 0.0])
        );
        assert_eq!(
            by_range(&cycles_of([0.0, 1.0, 1.0, 1.0, 0.0])),
            vec![(1.0, 1.0)]
        );
    }

    #[test]
    fn a_finished_counter_starts_a_new_series() {
        let mut rf = Rainflow::new();
        let mut a = CycleList::default();
        for x in [0.0, 5.0, 1.0, 4.0] {
            rf.push_indexed(x, &mut a);
        }
        rf.finish_indexed(&mut a);
        let mut b = CycleList::default();
        for x in [0.0, 5.0, 1.0, 4.0] {
            rf.push_indexed(x, &mut b);
        }
        rf.finish_indexed(&mut b);
        assert_eq!(a, b);
        assert_eq!(rf.samples(), 0);
    }
}
