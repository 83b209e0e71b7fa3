//! One value per lane: the vector type the kernel is written in.
//!
//! A `V<N>` holds `N` lanes of a batch, a slice of its [`LANES`] runs. Every operation is a
//! loop over the lanes with no dependency between them, which the compiler turns into
//! whole-register instructions for the instruction set selected at run time (the functions
//! are `inline(always)`, so they take the caller's target features). Written operation by
//! operation rather than lane by lane, the kernel keeps its registers interleaved, and its
//! state stays in registers across steps. Each instruction set steps the batch in slices of
//! the width whose state fits its registers ([`super::isa`]); a lane's arithmetic is the same
//! whatever the width, so the bits are.

use super::{L, LANES};

/// `N` lanes of a batch. Aligned to 32 bytes, so that a value the compiler keeps on the stack
/// (a spilled register, a state array) never straddles two cache lines: an AVX2 load or store
/// that does is slower, and a load of it waits longer for the store before it.
#[derive(Clone, Copy)]
#[repr(C, align(32))]
pub(super) struct V<const N: usize>(pub(super) [f64; N]);

// Index loops over the lanes are what the compiler turns into whole-register instructions.
#[allow(clippy::needless_range_loop)]
impl<const N: usize> V<N> {
    /// Lanes `lo..lo + N` of a per-lane value.
    #[inline(always)]
    pub(super) fn of(l: &L, lo: usize) -> Self {
        Self::load(l, lo)
    }
    /// Writes the lanes back to `lo..lo + N` of a per-lane value.
    #[inline(always)]
    pub(super) fn put(self, l: &mut L, lo: usize) {
        self.store(l, lo)
    }
    /// `a[at..at + N]`.
    #[inline(always)]
    pub(super) fn load(a: &[f64], at: usize) -> Self {
        let mut r = [0.0; N];
        r.copy_from_slice(&a[at..at + N]);
        V(r)
    }
    /// Into `a[at..at + N]`.
    #[inline(always)]
    pub(super) fn store(self, a: &mut [f64], at: usize) {
        a[at..at + N].copy_from_slice(&self.0);
    }
    /// Signal `j` of one step (signal-major, [`LANES`] lanes per signal), lanes `lo..lo + N`.
    #[inline(always)]
    pub(super) fn signal(step: &[f64], j: usize, lo: usize) -> Self {
        Self::load(step, j * LANES + lo)
    }
    #[inline(always)]
    pub(super) fn splat(x: f64) -> Self {
        V([x; N])
    }
    /// `a` in the lanes below `at`, `b` in the others.
    #[inline(always)]
    pub(super) fn split_at(at: usize, a: f64, b: f64) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = if i < at { a } else { b };
        }
        V(r)
    }
    #[inline(always)]
    pub(super) fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f(self.0[i]);
        }
        V(r)
    }
    #[inline(always)]
    pub(super) fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f(self.0[i], o.0[i]);
        }
        V(r)
    }
    /// `self·b + c`, fused (one rounding) on every instruction set: an FMA instruction where
    /// there is one, the C library's correctly rounded `fma` on the scalar fallback, so every
    /// path gives the same bits.
    #[inline(always)]
    pub(super) fn madd(self, b: Self, c: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = self.0[i].mul_add(b.0[i], c.0[i]);
        }
        V(r)
    }
    /// Per lane: `t` where `self > 0`, else `f`.
    #[inline(always)]
    pub(super) fn positive_then(self, t: Self, f: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = if self.0[i] > 0.0 { t.0[i] } else { f.0[i] };
        }
        V(r)
    }
    #[inline(always)]
    pub(super) fn max(self, o: Self) -> Self {
        self.zip(o, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    pub(super) fn min(self, o: Self) -> Self {
        self.zip(o, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    pub(super) fn abs(self) -> Self {
        self.map(f64::abs)
    }
    /// True when any lane is > 0.
    #[inline(always)]
    pub(super) fn any_positive(self) -> bool {
        let mut any = false;
        for i in 0..N {
            any |= self.0[i] > 0.0;
        }
        any
    }
    /// 1 where `self > x` is false (`self ≤ x`), else 0.
    #[inline(always)]
    pub(super) fn not_above(self, x: f64) -> Self {
        self.map(|a| if a > x { 0.0 } else { 1.0 })
    }
    /// 1 where `self > x`, else 0.
    #[inline(always)]
    pub(super) fn above(self, x: f64) -> Self {
        self.map(|a| if a > x { 1.0 } else { 0.0 })
    }
}

impl<const N: usize> std::ops::Add for V<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.zip(o, |a, b| a + b)
    }
}
impl<const N: usize> std::ops::Sub for V<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.zip(o, |a, b| a - b)
    }
}
impl<const N: usize> std::ops::Mul for V<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.zip(o, |a, b| a * b)
    }
}
impl<const N: usize> std::ops::Neg for V<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}
