//! Load cycles and the pseudo-damage they do (docs/model.md §11): rainflow counting of a force
//! signal as it is made ([`rainflow`]), and the relative measure a durability engineer
//! compares designs by, `D = Σ n_i·(ΔF_i / F_ref)^m` with the S–N (Wöhler) slope `m` and the
//! reference range `F_ref` (1 kN for a force in N).
//!
//! Pseudo-damage is not a life: that needs the part's own S–N curve and the stress each
//! newton puts into it. It ranks designs that load the same part: twice the pseudo-damage is
//! half the life, whatever the part's curve, as long as its slope is `m`.

pub mod rainflow;

pub use rainflow::{Cycle, CycleList, Cycles, IndexedCycles, Rainflow, cycles_of};

/// The reference range of a force in N: 1 kN.
pub const REFERENCE_RANGE_N: f64 = 1000.0;

/// A [`Cycles`] sink that sums the pseudo-damage `Σ n·(range/reference)^m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PseudoDamage {
    pub exponent: f64,
    pub reference: f64,
    /// The damage so far.
    pub sum: f64,
    /// Cycles counted so far (a half cycle counts 0.5).
    pub cycles: f64,
    /// The slope when it is a whole number up to 64, raised by multiplication.
    whole: Option<u32>,
}

impl PseudoDamage {
    pub fn new(exponent: f64, reference: f64) -> Self {
        Self {
            exponent,
            reference,
            sum: 0.0,
            cycles: 0.0,
            whole: (exponent == exponent.trunc() && (1.0..=64.0).contains(&exponent))
                .then_some(exponent as u32),
        }
    }

    /// The damage of one cycle of `range` counted `count` times. A whole slope (the usual
    /// 3, 5, 8) is raised by repeated squaring, several times faster than `powf`, within a
    /// few ulp of it.
    #[inline]
    pub fn of(&self, range: f64, count: f64) -> f64 {
        let r = range / self.reference;
        let w = match self.whole {
            Some(m) => {
                let (mut base, mut e, mut w) = (r, m, 1.0);
                while e > 0 {
                    if e & 1 == 1 {
                        w *= base;
                    }
                    base *= base;
                    e >>= 1;
                }
                w
            }
            None => r.powf(self.exponent),
        };
        count * w
    }
}

impl Cycles for PseudoDamage {
    #[inline]
    fn cycle(&mut self, range: f64, _mean: f64, count: f64) {
        self.sum += self.of(range, count);
        self.cycles += count;
    }
}

/// A force whose cycles are counted (`damage.signals`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Signal {
    /// What the spring, the damper and the stops put into the body's mount.
    #[default]
    SuspensionForce,
    /// The wheel's vertical load.
    TireForce,
}

impl Signal {
    pub const ALL: [Signal; 2] = [Signal::SuspensionForce, Signal::TireForce];

    pub const fn as_str(self) -> &'static str {
        match self {
            Signal::SuspensionForce => "suspension_force",
            Signal::TireForce => "tire_force",
        }
    }

    pub fn parse(s: &str) -> Option<Signal> {
        Signal::ALL.into_iter().find(|x| x.as_str() == s)
    }
}

/// Width of a bin of a force's range histogram ([`Spectrum`]), N.
pub const SPECTRUM_BIN_N: f64 = 250.0;

/// Most bins of a [`Spectrum`]: a range beyond the last bin's lower edge counts in the last
/// (25 MN at 250 N: far beyond any corner's force, but a diverging run is bounded too).
pub const SPECTRUM_MAX_BINS: usize = 100_000;

/// A [`Cycles`] sink that keeps the range histogram of the cycles (a load spectrum): bin `i`
/// holds the cycles whose range is in `[i·bin, (i+1)·bin)` (a half cycle counts 0.5).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spectrum {
    /// The bin width, in the signal's units.
    pub bin: f64,
    pub counts: Vec<f64>,
}

impl Spectrum {
    pub fn new(bin: f64) -> Self {
        Self {
            bin,
            counts: Vec::new(),
        }
    }

    /// Per bin, the cycles of a range at least the bin's lower edge: the cumulative
    /// exceedance count, from the largest range down.
    pub fn exceedance(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.counts.len()];
        let mut sum = 0.0;
        for (o, &c) in out.iter_mut().zip(&self.counts).rev() {
            sum += c;
            *o = sum;
        }
        out
    }
}

impl Cycles for Spectrum {
    #[inline]
    fn cycle(&mut self, range: f64, _mean: f64, count: f64) {
        if !range.is_finite() {
            return;
        }
        let i = ((range / self.bin) as usize).min(SPECTRUM_MAX_BINS - 1);
        if i >= self.counts.len() {
            self.counts.resize(i + 1, 0.0);
        }
        self.counts[i] += count;
    }
}

/// Two sinks fed the same cycles.
pub struct Both<'a, A, B>(pub &'a mut A, pub &'a mut B);

impl<A: Cycles, B: Cycles> Cycles for Both<'_, A, B> {
    #[inline]
    fn cycle(&mut self, range: f64, mean: f64, count: f64) {
        self.0.cycle(range, mean, count);
        self.1.cycle(range, mean, count);
    }
}

/// The pseudo-damage of a list of cycles, summed in their order.
pub fn damage_of(cycles: &[Cycle], exponent: f64, reference: f64) -> f64 {
    let mut d = PseudoDamage::new(exponent, reference);
    for c in cycles {
        d.cycle(c.range, c.mean, c.count);
    }
    d.sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_of_whole_periods_does_n_cycles_of_twice_its_amplitude() {
        // n whole periods of A·sin, turning points 0, A, −A, …, −A, 0: the first rise is half
        // a cycle of range A, each extremum after the second closes half a cycle of 2A (the
        // stack never holds more than three points, so §5.4.4 counts halves), and the residue
        // ends with half of 2A and half of A. That is n − 1/2 cycles of 2A and one of A: the
        // damage is n·(2A)^m within the half cycles at the ends.
        let (a, n, m, per) = (2500.0, 40, 5.0, 64);
        let s = (0..=n * per).map(|i| a * (std::f64::consts::TAU * i as f64 / per as f64).sin());
        let c = cycles_of(s);
        let d = damage_of(&c, m, REFERENCE_RANGE_N);
        let exact = n as f64 * (2.0 * a / REFERENCE_RANGE_N).powf(m);
        let ends = (a / REFERENCE_RANGE_N).powf(m) + (2.0 * a / REFERENCE_RANGE_N).powf(m);
        assert!((d - exact).abs() <= ends, "{d} against {exact} ± {ends}");
        let near = |r: f64, x: f64| ((r - x) / a).abs() < 1e-12;
        let of_2a: f64 = c
            .iter()
            .filter(|c| near(c.range, 2.0 * a))
            .map(|c| c.count)
            .sum();
        let of_a: f64 = c.iter().filter(|c| near(c.range, a)).map(|c| c.count).sum();
        assert_eq!((of_2a, of_a), (n as f64 - 0.5, 1.0));
        assert_eq!(of_2a + of_a, c.iter().map(|c| c.count).sum::<f64>());
    }

    #[test]
    fn damage_grows_with_the_slope_as_the_ranges_say() {
        let c = cycles_of([-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]);
        // 3 × 0.5, 4 × 1.5, 6 × 0.5, 8 × 1.0, 9 × 0.5 at m = 1 and 2, reference 1.
        assert_eq!(
            damage_of(&c, 1.0, 1.0),
            0.5 * 3.0 + 1.5 * 4.0 + 0.5 * 6.0 + 8.0 + 0.5 * 9.0
        );
        assert_eq!(
            damage_of(&c, 2.0, 1.0),
            0.5 * 9.0 + 1.5 * 16.0 + 0.5 * 36.0 + 64.0 + 0.5 * 81.0
        );
    }

    #[test]
    fn streaming_damage_is_the_damage_of_the_cycles() {
        let s: Vec<f64> = (0..20000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                3000.0 * (7.0 * t).sin() + 900.0 * (43.0 * t).sin() * (1.3 * t).cos()
            })
            .collect();
        let mut rf = Rainflow::new();
        let mut d = PseudoDamage::new(5.0, REFERENCE_RANGE_N);
        for &x in &s {
            rf.push(x, &mut d);
        }
        rf.finish(&mut d);
        let c = cycles_of(s.iter().copied());
        assert_eq!(d.sum, damage_of(&c, 5.0, REFERENCE_RANGE_N));
        assert_eq!(d.cycles, c.iter().map(|c| c.count).sum::<f64>());
        assert!(d.sum > 0.0);
        // Blocks through the tight loop, as the simulation feeds them (the first block
        // shorter than the two samples the loop starts from, too).
        for first in [1, 2, 64] {
            let mut rf = Rainflow::new();
            let mut e = PseudoDamage::new(5.0, REFERENCE_RANGE_N);
            rf.push_all(s[..first].iter().copied(), &mut e);
            for block in s[first..].chunks(64) {
                rf.push_all(block.iter().copied(), &mut e);
            }
            rf.finish(&mut e);
            assert_eq!((e.sum, e.cycles), (d.sum, d.cycles));
        }
        // A slope that is not whole goes through powf.
        let (mut f, mut g) = (PseudoDamage::new(4.5, 1.0), 0.0);
        for x in &c {
            f.cycle(x.range, x.mean, x.count);
            g += x.count * x.range.powf(4.5);
        }
        assert_eq!(f.sum, g);
    }
}
