//! The SIMD level of the batched calls, chosen at run time: the wheel is a portable x86-64
//! build, and the batch driver instantiates the lane-generic kernels once per level inside a
//! function compiled with that level's target features (the kernels are `#[inline(always)]`
//! or generic below it, so that they are compiled with those features too).
//!
//! | level    | lanes | instruction set                                  |
//! |----------|-------|--------------------------------------------------|
//! | `scalar` | 1     | one sample at a time through the checked f64 path |
//! | `sse2`   | 4     | [`F4`](crate::lanes::F4) at the compile target's baseline (SSE2 on x86-64; the same portable lanes, e.g. NEON on aarch64, elsewhere) |
//! | `avx2`   | 4 (8) | four lanes in one AVX register, computed with AVX intrinsics (`lanes::F4Avx`), FMA available to the compiler; two registers side by side (8 samples a step) for the same kernels as `avx512` |
//! | `avx512` | 8 (16) | eight lanes in one AVX-512 register, computed with AVX-512F/DQ intrinsics (`lanes::F8Avx512`), AVX-512F, DQ, VL; two registers side by side ([`Pair`](crate::lanes::Pair), 16 samples a step) for every kernel but the derivatives, the regressor, the Jacobians and the dynamics terms (`Kernel::PAIRED`) |
//!
//! The default is [`best`]: the widest level the CPU has (`avx2` on the AVX-512 Xeons that
//! lower their clock for it, see there); the environment variable `ASYMBOT_SIMD` (`scalar`, `sse2`,
//! `avx2` or `avx512`, read once) forces one. An unknown value, or a level the CPU lacks, is
//! reported on stderr and the default level is used instead. Every level
//! gives the same bits: the kernels are IEEE operations lane by lane (Rust does not contract
//! `a * b + c` into a fused multiply-add) and sin/cos is the one polynomial of
//! [`crate::trig`] at every width. Without the `std` feature there is no detection: the
//! batched calls run at `sse2`, the compile target's baseline.

use core::fmt;
use core::str::FromStr;

/// A SIMD level of the batched calls (see the [module documentation](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SimdLevel {
    /// one sample at a time, the scalar path
    Scalar,
    /// four lanes at the compile target's baseline (SSE2 on x86-64)
    Sse2,
    /// four lanes in AVX2 registers, FMA available
    Avx2,
    /// eight lanes in AVX-512 registers
    Avx512,
}

/// The former name of [`SimdLevel`].
#[deprecated(note = "renamed `SimdLevel` (the configuration checks are `kinematics::Check`)")]
pub type Level = SimdLevel;

impl SimdLevel {
    /// Every level, the narrowest first.
    pub const ALL: [SimdLevel; 4] = [SimdLevel::Scalar, SimdLevel::Sse2, SimdLevel::Avx2, SimdLevel::Avx512];

    /// The name `ASYMBOT_SIMD` and `asymbot_rs.simd_level()` use (`const`: the C API's
    /// NUL-terminated names are built from it at compile time).
    pub const fn name(self) -> &'static str {
        match self {
            SimdLevel::Scalar => "scalar",
            SimdLevel::Sse2 => "sse2",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }

    /// How many samples one register of the level holds (`avx2` and `avx512` compute most
    /// kernels two registers at a time: see the [module documentation](self)).
    pub fn lanes(self) -> usize {
        match self {
            SimdLevel::Scalar => 1,
            SimdLevel::Sse2 | SimdLevel::Avx2 => 4,
            SimdLevel::Avx512 => 8,
        }
    }

    /// Whether this CPU has the level (always for `scalar` and `sse2`; `avx2` needs AVX2 and
    /// FMA, `avx512` AVX-512F, DQ and VL, detected at run time with the `std` feature).
    pub fn available(self) -> bool {
        match self {
            SimdLevel::Scalar | SimdLevel::Sse2 => true,
            SimdLevel::Avx2 => detect::avx2(),
            SimdLevel::Avx512 => detect::avx512(),
        }
    }
}

impl fmt::Display for SimdLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A level name that is none of `scalar`, `sse2`, `avx2`, `avx512`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownLevel;

impl fmt::Display for UnknownLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("unknown SIMD level (expected scalar, sse2, avx2 or avx512)")
    }
}

impl FromStr for SimdLevel {
    type Err = UnknownLevel;
    fn from_str(s: &str) -> Result<Self, UnknownLevel> {
        SimdLevel::ALL.into_iter().find(|l| l.name() == s).ok_or(UnknownLevel)
    }
}

/// A level this CPU lacks, asked of [`crate::Mechanism::with_simd_level`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unavailable(pub SimdLevel);

impl fmt::Display for Unavailable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "this CPU lacks the SIMD level {}", self.0)
    }
}

#[cfg(feature = "std")]
impl std::error::Error for UnknownLevel {}
#[cfg(feature = "std")]
impl std::error::Error for Unavailable {}

/// The default level: the widest the CPU has, except on AVX-512 CPUs without AVX-512 VBMI2,
/// where it is `avx2`. Those are the Skylake-SP to Cooper Lake Xeons, on which 512-bit code lowers
/// the clock of everything running beside it. Ice Lake and later, and AMD Zen 4 and later,
/// have VBMI2 and lose little or no clock. On this project's Xeon (Sapphire Rapids class)
/// `avx512` is the fastest level for every batched call, in inverse dynamics 0.7–0.93 × the
/// time of `avx2` (docs/performance.md, "Batched kernels"). `ASYMBOT_SIMD` or
/// [`crate::Mechanism::with_simd_level`] selects another.
pub fn best() -> SimdLevel {
    if detect::avx512_light() {
        return SimdLevel::Avx512;
    }
    [SimdLevel::Avx2, SimdLevel::Sse2].into_iter().find(|l| l.available()).unwrap_or(SimdLevel::Sse2)
}

/// The level the batched calls use unless a [`crate::Mechanism`] was given another:
/// `ASYMBOT_SIMD` if set to a level the CPU has, else [`best`] (read once).
#[cfg(feature = "std")]
pub fn level() -> SimdLevel {
    static LEVEL: std::sync::OnceLock<SimdLevel> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| match std::env::var("ASYMBOT_SIMD") {
        Err(_) => best(),
        Ok(name) => match name.parse::<SimdLevel>() {
            Ok(l) if l.available() => l,
            Ok(l) => {
                eprintln!("asymbot: ASYMBOT_SIMD={name}: this CPU lacks {l}; using {}", best());
                best()
            }
            Err(e) => {
                eprintln!("asymbot: ASYMBOT_SIMD={name}: {e}; using {}", best());
                best()
            }
        },
    })
}

/// The level the batched calls use: without `std`, the compile target's baseline.
#[cfg(not(feature = "std"))]
pub fn level() -> SimdLevel {
    SimdLevel::Sse2
}

#[cfg(all(feature = "std", any(target_arch = "x86", target_arch = "x86_64")))]
mod detect {
    pub fn avx2() -> bool {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    pub fn avx512() -> bool {
        std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl")
            && avx2()
    }
    /// AVX-512 on a CPU that does not lower its clock much for it (see `best`).
    pub fn avx512_light() -> bool {
        avx512() && std::is_x86_feature_detected!("avx512vbmi2")
    }
}

#[cfg(not(all(feature = "std", any(target_arch = "x86", target_arch = "x86_64"))))]
mod detect {
    pub fn avx2() -> bool {
        false
    }
    pub fn avx512() -> bool {
        false
    }
    pub fn avx512_light() -> bool {
        false
    }
}

/// Work that [`Isa::run`] compiles for an instruction set: its `run` is `#[inline(always)]`
/// (a closure's call is not always inlined, and what is not inlined is compiled without the
/// instruction set).
pub(crate) trait Job {
    /// what the job returns
    type Output;
    /// Does the job.
    fn run(self) -> Self::Output;
}

/// An instruction set the batch driver compiles a chunk loop for: `run(job)` runs `job`
/// inlined into a function with these target features.
pub(crate) trait Isa {
    /// `job.run()`, compiled for this instruction set.
    fn run<J: Job>(job: J) -> J::Output;
    /// `f()`, compiled for this instruction set in a function of its own that is called, not
    /// inlined: for kernels too large to be inlined into the chunk loop of `run` (which would
    /// leave them at the baseline, see `Kernel::eval_at` in rust/src/mechanism.rs).
    fn apart<T>(f: impl FnOnce() -> T) -> T;
}

/// The compile target's baseline (the `scalar` and `sse2` levels).
pub(crate) struct Baseline;
impl Isa for Baseline {
    // a function of its own, as at the other levels: the serial and the parallel path of the
    // batch driver call one copy of the chunk loop (inlined, each had its own: build time)
    #[inline(never)]
    fn run<J: Job>(job: J) -> J::Output {
        job.run()
    }
    #[inline(never)]
    fn apart<T>(f: impl FnOnce() -> T) -> T {
        f()
    }
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
pub(crate) use x86::{Avx2, Avx512};

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod x86 {
    use super::{Isa, Job, SimdLevel};

    /// AVX2 and FMA (the `avx2` level).
    pub(crate) struct Avx2;
    /// AVX-512F, DQ and VL (the `avx512` level).
    pub(crate) struct Avx512;

    #[target_feature(enable = "avx2,fma")]
    unsafe fn avx2<J: Job>(job: J) -> J::Output {
        job.run()
    }

    #[target_feature(enable = "avx2,fma,avx512f,avx512dq,avx512vl")]
    unsafe fn avx512<J: Job>(job: J) -> J::Output {
        job.run()
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline(never)]
    unsafe fn avx2_apart<T>(f: impl FnOnce() -> T) -> T {
        f()
    }

    #[target_feature(enable = "avx2,fma,avx512f,avx512dq,avx512vl")]
    #[inline(never)]
    unsafe fn avx512_apart<T>(f: impl FnOnce() -> T) -> T {
        f()
    }

    impl Isa for Avx2 {
        #[inline(always)]
        fn run<J: Job>(job: J) -> J::Output {
            assert!(SimdLevel::Avx2.available(), "the avx2 level on a CPU without AVX2 and FMA");
            // SAFETY: the CPU has AVX2 and FMA (run-time detection of SimdLevel::available, just
            // checked), all that `avx2` enables.
            unsafe { avx2(job) }
        }
        #[inline(always)]
        fn apart<T>(f: impl FnOnce() -> T) -> T {
            assert!(SimdLevel::Avx2.available(), "the avx2 level on a CPU without AVX2 and FMA");
            // SAFETY: as in `run`
            unsafe { avx2_apart(f) }
        }
    }

    impl Isa for Avx512 {
        #[inline(always)]
        fn run<J: Job>(job: J) -> J::Output {
            assert!(SimdLevel::Avx512.available(), "the avx512 level on a CPU without AVX-512F/DQ/VL");
            // SAFETY: the CPU has AVX-512F, DQ, VL, AVX2 and FMA (run-time detection of
            // SimdLevel::available, just checked), all that `avx512` enables.
            unsafe { avx512(job) }
        }
        #[inline(always)]
        fn apart<T>(f: impl FnOnce() -> T) -> T {
            assert!(SimdLevel::Avx512.available(), "the avx512 level on a CPU without AVX-512F/DQ/VL");
            // SAFETY: as in `run`
            unsafe { avx512_apart(f) }
        }
    }
}
