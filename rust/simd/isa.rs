//! The instruction set of a run, as a type with its lane types, and the one place that
//! enters code compiled for it.
//!
//! * [`Isa`]: an instruction-set build. Its lane types (`L4`: four lanes, `L2`: two) and
//!   `IsaLanes::run` are crate-private (the AVX lane type must not be reachable from safe code
//!   outside the crate); its public face is [`Isa::detect`].
//! * [`Baseline`]: the x86-64 baseline (SSE2: [`super::Sse4`], [`super::Pd2`]), or the
//!   portable [`super::F4`] on other architectures. Always available.
//! * [`Avx2`]: AVX2 (`Avx4`, [`super::Pd2`]). A token with a private field: only
//!   [`Avx2::detect`] creates one, after checking the CPU, so holding an `Avx2` proves that the
//!   AVX2 code may run.
//! * `Kernel`: code generic over the instruction set. `IsaLanes::run` runs it in the build's
//!   out-of-line copy: for `Avx2` a `#[target_feature(enable = "avx2")]` function into which
//!   the kernel (`#[inline(always)]`) is inlined, so all of it is compiled for AVX2.
//! * `select`: the build of a run, chosen once: `Avx2` where the CPU has it and
//!   [`super::set_baseline_only`] was not asked for, `Baseline` otherwise.
//!
//! Both builds perform the same IEEE operations in the same order (no FMA): their results are
//! bit-identical (`tests/simd_builds.rs`). Kernels must not use closures for their hot parts:
//! a closure passed in is compiled on its own, without the build's target features.

use super::Lane4;

/// Code generic over the instruction set, run by `IsaLanes::run`. Implementations mark
/// `Kernel::run` `#[inline(always)]`, so that it is compiled into each build's copy.
pub(crate) trait Kernel {
    type Output;
    fn run<I: Isa>(self, isa: I) -> Self::Output;
}

/// The crate-private part of [`Isa`]: the lane types and the entry point (crate-private, so
/// that no code outside the crate can name `Avx2`'s lane type; see `super::avx`).
pub(crate) trait IsaLanes: Copy {
    /// Four lanes.
    type L4: Lane4;
    /// Two lanes (or more: lane-generic code for two values fills the rest with copies).
    type L2: Lane4;
    /// `k` compiled for this instruction set, out of line.
    fn run<K: Kernel>(self, k: K) -> K::Output;
}

/// An instruction-set build: [`Baseline`] or [`Avx2`].
#[allow(private_bounds)]
pub trait Isa: IsaLanes + Send + Sync + 'static {
    /// The build's token where this CPU can run it (the only way to obtain an [`Avx2`]).
    fn detect() -> Option<Self>;
}

/// The baseline build (always available).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Baseline;

/// The AVX2 build; a value proves that the CPU has AVX2 ([`Avx2::detect`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Avx2 {
    _checked: (),
}

impl Isa for Baseline {
    #[inline(always)]
    fn detect() -> Option<Self> {
        Some(Baseline)
    }
}

#[inline(never)]
fn run_baseline<K: Kernel>(k: K) -> K::Output {
    k.run(Baseline)
}

impl IsaLanes for Baseline {
    #[cfg(target_arch = "x86_64")]
    type L4 = super::Sse4;
    #[cfg(target_arch = "x86_64")]
    type L2 = super::Pd2;
    #[cfg(not(target_arch = "x86_64"))]
    type L4 = super::F4;
    #[cfg(not(target_arch = "x86_64"))]
    type L2 = super::F4;
    #[inline(always)]
    fn run<K: Kernel>(self, k: K) -> K::Output {
        run_baseline(k)
    }
}

impl Isa for Avx2 {
    /// `Some` where the CPU has AVX2 (a cached flag read).
    #[inline(always)]
    fn detect() -> Option<Self> {
        super::cpu_has_avx2().then_some(Avx2 { _checked: () })
    }
}

/// The AVX2 copy of `k`. Safety: the CPU must have AVX2 (the `Avx2` argument proves it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn run_avx2<K: Kernel>(isa: Avx2, k: K) -> K::Output {
    k.run(isa)
}

impl IsaLanes for Avx2 {
    #[cfg(target_arch = "x86_64")]
    type L4 = super::Avx4;
    #[cfg(target_arch = "x86_64")]
    type L2 = super::Pd2;
    #[cfg(not(target_arch = "x86_64"))]
    type L4 = super::F4;
    #[cfg(not(target_arch = "x86_64"))]
    type L2 = super::F4;
    #[inline(always)]
    fn run<K: Kernel>(self, k: K) -> K::Output {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: an `Avx2` exists only where `Avx2::detect` found AVX2 on this CPU.
            unsafe { run_avx2(self, k) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        run_baseline(k)
    }
}

/// Runs `k` in the build of this run: [`Avx2`] where [`super::avx2_enabled`], else
/// [`Baseline`] (one check; pass the token on instead of selecting again).
#[inline(always)]
pub(crate) fn select<K: Kernel>(k: K) -> K::Output {
    if !super::BASELINE_ONLY.load(std::sync::atomic::Ordering::Relaxed) {
        if let Some(isa) = Avx2::detect() {
            return isa.run(k);
        }
    }
    Baseline.run(k)
}

/// Lanes of two values: `[a, b, a, b]` (a two-lane type uses the first two).
#[inline(always)]
pub(crate) fn pair<V: Lane4>(a: f64, b: f64) -> V {
    V::from_array([a, b, a, b])
}
