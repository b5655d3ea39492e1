//! The instruction set the simulation's vector loops run on: the portable build of the target
//! (on x86-64: SSE2, what every x86-64 CPU has) or, where the CPU has AVX2 and FMA, the same
//! loops compiled for them, chosen once per process. Both builds do the same IEEE operations in
//! the same order (Rust never fuses a multiply and an add by itself and reorders no sum), so a
//! run's trace and digest are the same bit for bit on either; only the register width differs.
//! `SAFE_LIRL_ISA=portable` in the environment keeps the portable build (tests/isa.rs compares
//! the two). Other targets (wasm, aarch64) run the portable build.

use std::sync::OnceLock;

/// Which build of the vector loops runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InstructionSet {
    /// The baseline build of the target.
    Portable,
    /// x86-64 with AVX2 and FMA (multiply and add stay separate operations).
    Avx2,
}

impl InstructionSet {
    /// The widest build this CPU runs, unless `SAFE_LIRL_ISA=portable`.
    pub fn detect() -> InstructionSet {
        if std::env::var_os("SAFE_LIRL_ISA").is_some_and(|v| v == "portable") {
            return InstructionSet::Portable;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return InstructionSet::Avx2;
        }
        InstructionSet::Portable
    }

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            InstructionSet::Portable => "portable",
            InstructionSet::Avx2 => "avx2",
        }
    }
}

/// The build this process runs (detected on first use).
pub fn current() -> InstructionSet {
    static CURRENT: OnceLock<InstructionSet> = OnceLock::new();
    *CURRENT.get_or_init(InstructionSet::detect)
}

/// `wide` (an `unsafe` call of a `#[target_feature(enable = "avx2,fma")]` function) where this
/// process runs the AVX2 build, else `portable`; both calls take the same arguments and run the
/// same `#[inline(always)]` body.
macro_rules! dispatch {
    ($wide:expr, $portable:expr) => {{
        #[cfg(target_arch = "x86_64")]
        if $crate::sim::isa::current() == $crate::sim::isa::InstructionSet::Avx2 {
            #[expect(
                unsafe_code,
                reason = "the AVX2 build of a loop, called only where the CPU has AVX2 and FMA"
            )]
            // SAFETY: `current()` is `Avx2` only where `detect` found both features.
            return unsafe { $wide };
        }
        $portable
    }};
}
pub(crate) use dispatch;
