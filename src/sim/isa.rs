//! The instruction sets the kernel is compiled for, which one runs, and how many lanes each
//! steps at a time.
//!
//! The best one this CPU has runs, unless [`select`] (or `SUSPVIZ_ISA`, read by the command
//! line) asks for another this CPU also has: benchmarks and tests compare them side by side.
//! Every path gives the same bits: each lane's arithmetic is the same sequence of IEEE
//! operations whatever the width, and every multiply-add is fused (an FMA instruction, or the
//! C library's correctly rounded `fma` on the scalar fallback).

use std::sync::atomic::{AtomicU8, Ordering};

use super::LANES;

/// An instruction-set path of the kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Isa {
    /// x86-64 with AVX-512 (F, VL, DQ) and FMA: 32 registers of 8 f64.
    Avx512,
    /// x86-64 with AVX2 and FMA: 16 registers of 4 f64.
    Avx2,
    /// AArch64 with NEON: 32 registers of 2 f64, FMA always.
    Neon,
    /// The baseline of the target (SSE2 on x86-64), FMA in software.
    Scalar,
}

impl Isa {
    /// Every path, best first.
    pub const ALL: [Isa; 4] = [Isa::Avx512, Isa::Avx2, Isa::Neon, Isa::Scalar];

    /// The name `SUSPVIZ_ISA` takes and the benchmarks print.
    pub const fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Neon => "neon",
            Isa::Scalar => "scalar",
        }
    }

    pub fn from_name(name: &str) -> Option<Isa> {
        Isa::ALL.into_iter().find(|i| i.name() == name)
    }

    /// Lanes stepped at a time. The RK4 step is a chain of dependent operations, so the
    /// wider the slice, the more of them are in flight at once, until its state no longer
    /// fits the registers and spills. Measured side by side (docs/speed.md): on AVX-512,
    /// sixteen lanes (two registers per value) are the fastest; on AVX2, sixteen lanes are
    /// four registers per value and spill, and eight (two per value) are about 17 % faster.
    /// NEON holds as many f64 in its registers as AVX2 and takes its width (not measured).
    pub const fn lanes(self) -> usize {
        match self {
            Isa::Avx512 => 16,
            Isa::Avx2 => 8,
            Isa::Neon => 8,
            Isa::Scalar => 2,
        }
    }

    /// Lanes the corner kernel (docs/model.md §8) steps at a time: its stops, knees and
    /// tire cap are six more values per lane in the registers. Measured side by side, the
    /// same widths as the paper's kernel are the fastest.
    pub const fn corner_lanes(self) -> usize {
        match self {
            Isa::Avx512 => 16,
            Isa::Avx2 => 8,
            Isa::Neon => 8,
            Isa::Scalar => 2,
        }
    }

    /// Whether this CPU can run the path.
    pub fn supported(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && Isa::Avx2.supported()
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                    && std::arch::is_x86_feature_detected!("sse4.2")
            }
            #[cfg(target_arch = "aarch64")]
            Isa::Neon => std::arch::is_aarch64_feature_detected!("neon"),
            Isa::Scalar => true,
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The paths this CPU can run, best first.
    pub fn available() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.supported()).collect()
    }

    /// The path that runs: the one [`select`]ed, else the best this CPU has.
    pub fn selected() -> Isa {
        match SELECTED.load(Ordering::Relaxed) {
            0 => {
                let best = Isa::available()[0];
                SELECTED.store(best as u8 + 1, Ordering::Relaxed);
                best
            }
            i => Isa::ALL[(i - 1) as usize],
        }
    }
}

impl std::fmt::Display for Isa {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

// Each path's width divides the batch.
const _: () = {
    let mut i = 0;
    while i < Isa::ALL.len() {
        assert!(LANES.is_multiple_of(Isa::ALL[i].lanes()));
        assert!(LANES.is_multiple_of(Isa::ALL[i].corner_lanes()));
        i += 1;
    }
};

/// 0: not chosen yet; else 1 + the index in [`Isa::ALL`] (which matches the enum's order).
static SELECTED: AtomicU8 = AtomicU8::new(0);

/// A path this CPU does not have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IsaError {
    #[error("{name:?} is not an instruction-set path: give one of avx512, avx2, neon, scalar")]
    Unknown { name: String },
    #[error("this CPU cannot run the {isa} path: it has {}", available())]
    Unsupported { isa: Isa },
}

fn available() -> String {
    Isa::available()
        .iter()
        .map(|i| i.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs every later batch of this process on `isa`.
pub fn select(isa: Isa) -> Result<(), IsaError> {
    if !isa.supported() {
        return Err(IsaError::Unsupported { isa });
    }
    SELECTED.store(isa as u8 + 1, Ordering::Relaxed);
    Ok(())
}

/// [`select`] by name.
pub fn select_by_name(name: &str) -> Result<Isa, IsaError> {
    let isa = Isa::from_name(name).ok_or_else(|| IsaError::Unknown {
        name: name.to_owned(),
    })?;
    select(isa)?;
    Ok(isa)
}
