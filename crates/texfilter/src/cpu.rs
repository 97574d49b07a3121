//! What the CPU can run: the choice between the x86-64-v3 and the baseline x86-64 code of
//! the hot paths, made at run time, and the start-up check of a build compiled for more.
//!
//! The default build targets baseline x86-64 (SSE2), so that one binary and one Python
//! wheel run on any x86-64 CPU. The hot paths (the rasterizer's per-triangle loop, the
//! sampler's lookups, the resolve) exist twice in it: once compiled for x86-64-v3 (AVX2,
//! FMA, BMI1/2, LZCNT, F16C: every x86 CPU since 2013 to 2015) and once for the
//! baseline. `dispatch!` picks one per call from [`has_v3`], which asks CPUID once. Both
//! compute the same bits on a machine: the filters use no fused multiply-adds and no
//! approximate instructions, and the few explicit AVX2 kernels (gathers) have scalar twins
//! that the tests hold equal. (Across machines, libm's `expf`, `exp2f` and `log2f`, which a
//! few paths call, are glibc's choice of variant for the CPU; QEMU's Westmere and Haswell
//! rendered the host's bytes in `scripts/tests.d/25-old-cpu.sh`.) `TEXFILTER_DISPATCH=portable` in the environment forces the baseline
//! code (the test suite runs the library's tests both ways: scripts/tests.d/15-portable.sh).
//!
//! How the v3 copy comes about: a function compiled with `#[target_feature]` may use those
//! instructions, and so may every function inlined into it. The hot paths' functions are
//! therefore `#[inline(always)]` below each `dispatch!` entry; a hot function left out
//! of line is compiled once, for the baseline, and shows up in a profile under its own
//! name.
//!
//! A build with `RUSTFLAGS="-C target-cpu=x86-64-v3"` compiles everything for that CPU
//! level; on an older CPU its first AVX instruction would end the process with SIGILL and
//! no word of why, so the command line and the Python module call [`runs_this_build`]
//! first and say what to do instead. It checks the x86-64-v3 features only: a build for a
//! newer CPU (`target-cpu=native` on an AVX-512 machine) is not checked for its extra
//! features. It asks CPUID directly:
//! `std::is_x86_feature_detected!` answers true, without asking, for every feature the
//! build was compiled with. The check is scalar integer code and its message a static
//! string, so that it needs none of the instructions it checks for. The Python package
//! calls it through ctypes (`texfilter_runs_this_build`) before the native module's
//! initialization. `scripts/tests.d/25-old-cpu.sh` runs the default build under QEMU's
//! emulation of a Westmere (no AVX) and of a Haswell.

use std::sync::atomic::{AtomicU8, Ordering};

/// The features of x86-64-v3 beyond baseline x86-64, by bit, and whether this build was
/// compiled to use each everywhere (only with a `target-cpu` of v3 or above).
const FEATURES: [(&str, bool); 15] = [
    ("sse3", cfg!(target_feature = "sse3")),
    ("ssse3", cfg!(target_feature = "ssse3")),
    ("sse4.1", cfg!(target_feature = "sse4.1")),
    ("sse4.2", cfg!(target_feature = "sse4.2")),
    ("popcnt", cfg!(target_feature = "popcnt")),
    ("cmpxchg16b", cfg!(target_feature = "cmpxchg16b")),
    ("xsave", cfg!(target_feature = "xsave")),
    ("avx", cfg!(target_feature = "avx")),
    ("avx2", cfg!(target_feature = "avx2")),
    ("fma", cfg!(target_feature = "fma")),
    ("bmi1", cfg!(target_feature = "bmi1")),
    ("bmi2", cfg!(target_feature = "bmi2")),
    ("lzcnt", cfg!(target_feature = "lzcnt")),
    ("f16c", cfg!(target_feature = "f16c")),
    ("movbe", cfg!(target_feature = "movbe")),
];

/// The bits of [`FEATURES`] this build was compiled to use.
const NEEDED: u32 = {
    let (mut mask, mut bit) = (0, 0);
    while bit < FEATURES.len() {
        if FEATURES[bit].1 {
            mask |= 1 << bit;
        }
        bit += 1;
    }
    mask
};

/// The words of [`UNSUPPORTED_CPU`], as a literal for `concat!`.
macro_rules! unsupported_cpu {
    () => {
        "this build of texfilter was compiled for x86-64-v3 instructions (AVX2, FMA, BMI1/2, \
         LZCNT, F16C) that this processor lacks; build it without a target-cpu in RUSTFLAGS \
         (the default build runs on any x86-64 CPU and uses AVX2 where there is one)"
    };
}

/// What the command line prints on a CPU that cannot run this build (the Python package
/// raises ImportError with the same words, [`UNSUPPORTED_CPU_NUL`]).
pub const UNSUPPORTED_CPU: &str = unsupported_cpu!();

/// [`UNSUPPORTED_CPU`] ending in a NUL byte, for C callers (the Python package's ctypes).
pub const UNSUPPORTED_CPU_NUL: &str = concat!(unsupported_cpu!(), "\0");

/// Whether this CPU has every feature this build was compiled to use (always true off
/// x86-64, and for the default build). The command line calls it first thing.
///
/// ```
/// // The machine running the doc tests runs this build.
/// assert!(texfilter::cpu::runs_this_build());
/// ```
#[inline(never)]
pub fn runs_this_build() -> bool {
    // NEEDED is 0 in the default build (nothing to check), which clippy takes for a bug.
    #[allow(clippy::bad_bit_mask)]
    let runs = present() & NEEDED == NEEDED;
    runs
}

/// Whether the hot paths run their x86-64-v3 code: this CPU has every feature of
/// `FEATURES` (and the OS saves the AVX registers), and `TEXFILTER_DISPATCH` is not
/// `portable`. Asked once; then one load per call.
///
/// ```
/// // Either answer renders the same images; the doc tests only check that it answers.
/// let _ = texfilter::cpu::has_v3();
/// ```
#[inline(always)]
pub fn has_v3() -> bool {
    match V3.load(Ordering::Relaxed) {
        V3_YES => true,
        V3_NO => false,
        _ => detect_v3(),
    }
}

/// [`has_v3`]'s answer once known ([`V3_YES`] or [`V3_NO`]; 0 before).
static V3: AtomicU8 = AtomicU8::new(0);
const V3_NO: u8 = 1;
const V3_YES: u8 = 2;

/// The environment variable that forces the baseline code ([`DISPATCH_PORTABLE`]).
pub const DISPATCH_VARIABLE: &str = "TEXFILTER_DISPATCH";
/// The value of [`DISPATCH_VARIABLE`] that forces the baseline code.
pub const DISPATCH_PORTABLE: &str = "portable";

/// Which code the hot paths run: `"x86-64-v3"` or `"portable"` (for `--version`-like
/// reports and the benchmarks' records).
pub fn dispatch_name() -> &'static str {
    if has_v3() {
        "x86-64-v3"
    } else {
        "portable"
    }
}

#[cold]
#[inline(never)]
fn detect_v3() -> bool {
    let all = (1 << FEATURES.len()) - 1;
    let forced = std::env::var_os(DISPATCH_VARIABLE).is_some_and(|v| v == DISPATCH_PORTABLE);
    let yes = cfg!(target_arch = "x86_64") && !forced && present() & all == all;
    V3.store(if yes { V3_YES } else { V3_NO }, Ordering::Relaxed);
    yes
}

/// Evaluates `$body` compiled for x86-64-v3 when [`has_v3`] says so, else compiled for
/// the build's target. Everything `$body` calls that should get the v3 instructions must
/// be `#[inline(always)]` (the module docs say why).
///
/// The v3 copy is a closure called from a `#[target_feature]` function: the closure is
/// inlined into it (one call site), and its callees after it. So `$body` must not `return`,
/// `break` or use `?`: in the v3 copy they would act on the closure.
///
/// `dispatch!(const V3 => $body)` also names a `const V3: bool` in `$body`, true in the v3
/// copy and false in the other, for code that passes it on as a const parameter: code
/// given `V3 = true` may use the v3 instructions without asking [`has_v3`] (one load and
/// branch per call, which the hot loops cannot hoist). Outside the v3 copy, `true` may be
/// passed only where the CPU is known to have x86-64-v3 (tests under [`has_v3`], the AVX2
/// kernels' own callees).
macro_rules! dispatch {
    (const $v3:ident => $body:expr) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(
                enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt,f16c,sse3,ssse3,sse4.1,sse4.2"
            )]
            unsafe fn v3<R>(body: impl FnOnce() -> R) -> R {
                body()
            }
            if $crate::cpu::has_v3() {
                // SAFETY: the CPU has every feature enabled on `v3` (has_v3 asked CPUID,
                // and the OS saves the AVX registers).
                unsafe {
                    v3(
                        #[inline(always)]
                        || {
                            #[allow(dead_code)]
                            const $v3: bool = true;
                            $body
                        },
                    )
                }
            } else {
                #[allow(dead_code)]
                const $v3: bool = false;
                $body
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            #[allow(dead_code)]
            const $v3: bool = false;
            $body
        }
    }};
    ($body:expr) => {
        $crate::cpu::dispatch!(const _V3 => $body)
    };
}
pub(crate) use dispatch;

/// The features of [`FEATURES`] this CPU has, by bit, from CPUID.
#[cfg(target_arch = "x86_64")]
#[inline(never)]
// (`__cpuid` is a safe function since Rust 1.89 and unsafe before; rust-version is 1.85.)
#[allow(unused_unsafe)]
fn present() -> u32 {
    use std::arch::x86_64::{__cpuid, __cpuid_count};
    // SAFETY: CPUID exists on every x86-64 CPU; leaves above the maximum are not read.
    let (max, l1) = unsafe { (__cpuid(0).eax, __cpuid(1)) };
    let l7_ebx = if max >= 7 {
        unsafe { __cpuid_count(7, 0).ebx }
    } else {
        0
    };
    let ext_max = unsafe { __cpuid(0x8000_0000).eax };
    let e1_ecx = if ext_max >= 0x8000_0001 {
        unsafe { __cpuid(0x8000_0001).ecx }
    } else {
        0
    };
    // AVX needs the OS to save the YMM registers too: XCR0 bits 1 (SSE) and 2 (AVX),
    // readable when OSXSAVE (leaf 1, ECX bit 27) is set.
    let ymm_saved = l1.ecx & (1 << 27) != 0 && {
        // SAFETY: XGETBV exists when the OS has enabled XSAVE (OSXSAVE, just checked).
        unsafe { xcr0() & 0b110 == 0b110 }
    };
    decode(l1.ecx, l7_ebx, e1_ecx, ymm_saved)
}

#[cfg(not(target_arch = "x86_64"))]
fn present() -> u32 {
    u32::MAX
}

/// XCR0 (XGETBV with ECX = 0), by instruction, as the `xsave` target feature may be off.
///
/// # Safety
/// The CPU must support XGETBV (CPUID leaf 1, ECX bit 27).
#[cfg(target_arch = "x86_64")]
unsafe fn xcr0() -> u64 {
    let (eax, edx): (u32, u32);
    // SAFETY: the caller's contract; XGETBV reads a register and changes nothing else.
    unsafe {
        std::arch::asm!("xgetbv", in("ecx") 0u32, out("eax") eax, out("edx") edx,
            options(nomem, nostack, preserves_flags));
    }
    (edx as u64) << 32 | eax as u64
}

/// [`FEATURES`]' bits from CPUID leaf 1 ECX, leaf 7 EBX, leaf 0x80000001 ECX and whether
/// the OS saves the YMM registers (AVX and everything built on it count only then).
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
fn decode(l1_ecx: u32, l7_ebx: u32, e1_ecx: u32, ymm_saved: bool) -> u32 {
    let bit = |r: u32, b: u32| (r >> b) & 1;
    let avx = bit(l1_ecx, 28) & ymm_saved as u32;
    bit(l1_ecx, 0)
        | bit(l1_ecx, 9) << 1
        | bit(l1_ecx, 19) << 2
        | bit(l1_ecx, 20) << 3
        | bit(l1_ecx, 23) << 4
        | bit(l1_ecx, 13) << 5
        | bit(l1_ecx, 26) << 6
        | avx << 7
        | (bit(l7_ebx, 5) & avx) << 8
        | (bit(l1_ecx, 12) & avx) << 9
        | bit(l7_ebx, 3) << 10
        | bit(l7_ebx, 8) << 11
        | bit(e1_ecx, 5) << 12
        | (bit(l1_ecx, 29) & avx) << 13
        | bit(l1_ecx, 22) << 14
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names of the bits set in `mask`.
    fn names(mask: u32) -> Vec<&'static str> {
        (0..FEATURES.len())
            .filter(|&b| mask & (1 << b) != 0)
            .map(|b| FEATURES[b].0)
            .collect()
    }

    #[test]
    fn cpuid_bits_decode_to_the_features() {
        // A Haswell: every x86-64-v3 feature.
        let l1 = 1
            | 1 << 9
            | 1 << 12
            | 1 << 13
            | 1 << 19
            | 1 << 20
            | 1 << 22
            | 1 << 23
            | 1 << 26
            | 1 << 27
            | 1 << 28
            | 1 << 29;
        let (l7, e1) = (1 << 3 | 1 << 5 | 1 << 8, 1 << 5);
        assert_eq!(decode(l1, l7, e1, true), (1 << FEATURES.len()) - 1);
        // A Sandy Bridge: AVX but no AVX2, FMA, BMI, LZCNT, F16C or MOVBE.
        let sandy = decode(l1 & !(1 << 12 | 1 << 22 | 1 << 29), 0, 0, true);
        assert_eq!(
            names(!sandy & ((1 << FEATURES.len()) - 1)),
            ["avx2", "fma", "bmi1", "bmi2", "lzcnt", "f16c", "movbe"]
        );
        // An OS that does not save the YMM registers: no AVX of any kind.
        let no_ymm = decode(l1, l7, e1, false);
        assert_eq!(
            names(!no_ymm & ((1 << FEATURES.len()) - 1)),
            ["avx", "avx2", "fma", "f16c"]
        );
    }

    #[test]
    fn this_build_needs_what_it_was_compiled_for() {
        // The x86-64-v3 build needs all of them; a portable build none; this CPU has them.
        let v3 = cfg!(target_feature = "avx2");
        let avx_class = 1 << 7 | 1 << 8 | 1 << 9 | 1 << 10 | 1 << 11 | 1 << 12 | 1 << 13;
        assert_eq!(NEEDED & avx_class, if v3 { avx_class } else { 0 });
        assert!(runs_this_build());
    }
}
