//! The instruction set the step's contact loops run with, chosen when the program runs.
//!
//! The portable build runs on every x86-64 CPU (SSE2). On a CPU with AVX2 (Intel from 2013,
//! AMD from 2015) the pair stage, the per-particle stage (walls and meshes) and the
//! integration's passes run a second copy of their code compiled for AVX2, the pair stage's four
//! contacts in one 256-bit register ([`crate::lanes::avx::Y4`]) instead of two SSE2 halves;
//! with AVX-512 (F, VL, DQ, BW, CD: x86-64-v4) a third copy, the same code compiled with the 32
//! vector registers of AVX-512VL. Every copy performs the same IEEE operations in the same order
//! (Rust never fuses a multiply and an add, and no floating-point sum is reassociated), so the
//! results are bitwise the same whichever runs (`tests/determinism.rs` checks it).

#![allow(unsafe_code)] // calls into the copies compiled for AVX, on CPUs that have it; prefetchw

use std::fmt;
use std::sync::atomic::{AtomicU8, Ordering};

/// The instruction set of worlds made from now on, as an index into [`InstructionSet::ALL`]
/// (`u8::MAX`: the widest this CPU has).
static FOR_NEW_WORLDS: AtomicU8 = AtomicU8::new(u8::MAX);

/// Makes `isa` the instruction set of the worlds made from now on (the command line's `bench
/// --isa`; a world can also be switched on its own: `World::use_instruction_set`). An error
/// naming the widest available when this CPU does not have it.
pub fn use_for_new_worlds(isa: InstructionSet) -> Result<(), String> {
    if !isa.is_available() {
        return Err(format!(
            "this CPU cannot run the {isa} instruction set; the widest it has is {}",
            InstructionSet::detected()
        ));
    }
    let index = InstructionSet::ALL
        .iter()
        .position(|&i| i == isa)
        .unwrap_or(0);
    FOR_NEW_WORLDS.store(index as u8, Ordering::Relaxed);
    Ok(())
}

/// The instruction set of the step's contact loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InstructionSet {
    /// The portable build's (SSE2 on x86-64).
    Baseline,
    /// AVX2 (x86-64-v3).
    Avx2,
    /// AVX-512 F, VL, DQ, BW and CD (x86-64-v4).
    Avx512,
}

impl InstructionSet {
    /// Every instruction set, from the most portable.
    pub const ALL: [InstructionSet; 3] = [
        InstructionSet::Baseline,
        InstructionSet::Avx2,
        InstructionSet::Avx512,
    ];

    /// The widest instruction set this CPU has.
    pub fn detected() -> InstructionSet {
        Self::ALL
            .into_iter()
            .rev()
            .find(|isa| isa.is_available())
            .unwrap_or(InstructionSet::Baseline)
    }

    /// Whether this CPU can run the copy compiled for `self`.
    pub fn is_available(self) -> bool {
        match self {
            InstructionSet::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx2 => std::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx512 => {
                std::is_x86_feature_detected!("avx2")
                    && std::is_x86_feature_detected!("avx512f")
                    && std::is_x86_feature_detected!("avx512vl")
                    && std::is_x86_feature_detected!("avx512dq")
                    && std::is_x86_feature_detected!("avx512bw")
                    && std::is_x86_feature_detected!("avx512cd")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The name the command line uses: `baseline`, `avx2`, `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            InstructionSet::Baseline => "baseline",
            InstructionSet::Avx2 => "avx2",
            InstructionSet::Avx512 => "avx512",
        }
    }

    /// The instruction set of a name ([`InstructionSet::name`]).
    pub fn from_name(name: &str) -> Option<InstructionSet> {
        Self::ALL.into_iter().find(|isa| isa.name() == name)
    }
}

/// An instruction set this CPU has (checked when made): what the step's stages take, so that
/// the copies compiled for it are called only where they can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Available(InstructionSet);

impl Available {
    /// The widest instruction set this CPU has.
    pub fn detected() -> Available {
        Available(InstructionSet::detected())
    }

    /// The instruction set of a new world: the one [`use_for_new_worlds`] chose, else the
    /// widest this CPU has.
    pub fn for_new_world() -> Available {
        let chosen = InstructionSet::ALL
            .get(FOR_NEW_WORLDS.load(Ordering::Relaxed) as usize)
            .copied();
        chosen
            .and_then(Available::new)
            .unwrap_or_else(Available::detected)
    }

    /// `isa`, when this CPU has it.
    pub fn new(isa: InstructionSet) -> Option<Available> {
        isa.is_available().then_some(Available(isa))
    }

    /// The instruction set.
    pub fn get(self) -> InstructionSet {
        self.0
    }

    /// Calls `f` from code compiled for this instruction set: `f`, and what it calls that is
    /// inlined into it (pass a closure marked `#[inline(always)]`), is compiled for it.
    #[inline(always)]
    pub fn run<R>(self, f: impl FnOnce() -> R) -> R {
        match self.0 {
            // SAFETY (for both): this CPU has the instruction set (checked when made).
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx2 => unsafe { run_avx2(f) },
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx512 => unsafe { run_avx512(f) },
            _ => f(),
        }
    }
}

/// `f()` compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn run_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// `f()` compiled for AVX-512 F, VL, DQ, BW and CD.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw,avx512cd")]
#[inline]
fn run_avx512<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// Asks the processor to bring the cache lines that hold `data` into this core's cache for
/// writing (x86-64 `prefetchw`, on CPUs that have it; nothing elsewhere), so that a pass about
/// to write them waits for the lines other cores hold once, all at a time, instead of for one
/// after the other as its stores reach them. The two-thread integration passes lost as much
/// time as they took for that (performance.md, "How far apart the cores are"). A prefetch
/// changes no value: results are the same with it and without.
#[inline]
pub fn prefetch_for_write<T>(data: &[T]) {
    #[cfg(not(target_arch = "x86_64"))]
    let _ = data;
    #[cfg(target_arch = "x86_64")]
    if has_prefetchw() {
        let (start, bytes) = (data.as_ptr().cast::<u8>(), std::mem::size_of_val(data));
        if bytes == 0 {
            return;
        }
        // Every line the bytes touch, from the one of the first to the one of the last.
        let first_line = start.wrapping_sub(start as usize % CACHE_LINE);
        let end = start.wrapping_add(bytes);
        let mut line = first_line;
        while line < end {
            // SAFETY: a prefetch reads and writes no memory and never faults; the CPU has the
            // instruction (`has_prefetchw`).
            unsafe {
                std::arch::asm!(
                    "prefetchw [{0}]",
                    in(reg) line,
                    options(nostack, readonly, preserves_flags)
                );
            }
            line = line.wrapping_add(CACHE_LINE);
        }
    }
}

/// Bytes per cache line of the x86-64 CPUs this is written for.
#[cfg(target_arch = "x86_64")]
const CACHE_LINE: usize = 64;

/// Whether this CPU has `prefetchw` (CPUID 0x8000_0001, ECX bit 8), asked once.
#[cfg(target_arch = "x86_64")]
fn has_prefetchw() -> bool {
    static HAS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *HAS.get_or_init(|| {
        use std::arch::x86_64::__cpuid;
        // (The extended leaf is asked only when the CPU has it.)
        let highest = __cpuid(0x8000_0000).eax;
        highest >= 0x8000_0001 && (__cpuid(0x8000_0001).ecx >> 8) & 1 == 1
    })
}

impl fmt::Display for InstructionSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_prefetch_changes_no_value_of_any_slice() {
        let data: Vec<f64> = (0..1000).map(|k| k as f64 * 0.5).collect();
        let before = data.clone();
        for range in [0..0, 0..1, 3..11, 1..1000, 0..1000] {
            prefetch_for_write(&data[range]);
        }
        prefetch_for_write::<u8>(&[]);
        assert_eq!(data, before);
    }

    #[test]
    fn the_detected_set_is_available_and_names_round_trip() {
        assert!(InstructionSet::detected().is_available());
        assert!(InstructionSet::Baseline.is_available());
        for isa in InstructionSet::ALL {
            assert_eq!(InstructionSet::from_name(isa.name()), Some(isa));
        }
        assert_eq!(InstructionSet::from_name("sse9"), None);
    }
}
