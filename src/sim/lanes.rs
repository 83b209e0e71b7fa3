//! One value per lane: the vector type the kernel is written in.
//!
//! Every operation is a loop over the [`LANES`] lanes with no dependency between lanes, which
//! the compiler turns into whole-register instructions for the instruction set selected at
//! run time (the functions are `inline(always)`, so they take the caller's target features).
//! Written operation by operation rather than lane by lane, the kernel keeps a batch's
//! registers interleaved, and its state stays in registers across steps.

use super::kernel::{CornerSignals, Signals};
use super::{L, LANES};

/// One value per lane of a batch.
#[derive(Clone, Copy)]
pub(super) struct V(pub(super) L);

// Index loops over the lanes are what the compiler turns into whole-register instructions.
#[allow(clippy::needless_range_loop)]
impl V {
    /// Signal `j` of one step.
    #[inline(always)]
    pub(super) fn signal(step: &Signals, j: usize) -> V {
        let mut r = [0.0; LANES];
        r.copy_from_slice(&step[j * LANES..(j + 1) * LANES]);
        V(r)
    }
    /// Corner signal `j` of one step.
    #[inline(always)]
    pub(super) fn corner_signal(step: &CornerSignals, j: usize) -> V {
        let mut r = [0.0; LANES];
        r.copy_from_slice(&step[j * LANES..(j + 1) * LANES]);
        V(r)
    }
    #[inline(always)]
    pub(super) fn splat(x: f64) -> V {
        V([x; LANES])
    }
    #[inline(always)]
    pub(super) fn map(self, f: impl Fn(f64) -> f64) -> V {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = f(self.0[i]);
        }
        V(r)
    }
    #[inline(always)]
    pub(super) fn zip(self, o: V, f: impl Fn(f64, f64) -> f64) -> V {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = f(self.0[i], o.0[i]);
        }
        V(r)
    }
    /// `self·b + c`, fused where the instruction set has FMA (one rounding instead of two).
    #[inline(always)]
    pub(super) fn madd<const FMA: bool>(self, b: V, c: V) -> V {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = if FMA {
                self.0[i].mul_add(b.0[i], c.0[i])
            } else {
                self.0[i] * b.0[i] + c.0[i]
            };
        }
        V(r)
    }
    /// Per lane: `t` where `self > 0`, else `f`.
    #[inline(always)]
    pub(super) fn positive_then(self, t: V, f: V) -> V {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = if self.0[i] > 0.0 { t.0[i] } else { f.0[i] };
        }
        V(r)
    }
    #[inline(always)]
    pub(super) fn max(self, o: V) -> V {
        self.zip(o, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    pub(super) fn min(self, o: V) -> V {
        self.zip(o, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    pub(super) fn abs(self) -> V {
        self.map(f64::abs)
    }
    /// True when any lane is > 0.
    #[inline(always)]
    pub(super) fn any_positive(self) -> bool {
        let mut any = false;
        for i in 0..LANES {
            any |= self.0[i] > 0.0;
        }
        any
    }
    /// 1 where `self > x` is false (`self ≤ x`), else 0.
    #[inline(always)]
    pub(super) fn not_above(self, x: f64) -> V {
        self.map(|a| if a > x { 0.0 } else { 1.0 })
    }
    /// 1 where `self > x`, else 0.
    #[inline(always)]
    pub(super) fn above(self, x: f64) -> V {
        self.map(|a| if a > x { 1.0 } else { 0.0 })
    }
}

impl std::ops::Add for V {
    type Output = V;
    #[inline(always)]
    fn add(self, o: V) -> V {
        self.zip(o, |a, b| a + b)
    }
}
impl std::ops::Sub for V {
    type Output = V;
    #[inline(always)]
    fn sub(self, o: V) -> V {
        self.zip(o, |a, b| a - b)
    }
}
impl std::ops::Mul for V {
    type Output = V;
    #[inline(always)]
    fn mul(self, o: V) -> V {
        self.zip(o, |a, b| a * b)
    }
}
impl std::ops::Neg for V {
    type Output = V;
    #[inline(always)]
    fn neg(self) -> V {
        self.map(|a| -a)
    }
}
