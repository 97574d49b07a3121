//! What this build assumes of the CPU, checked at start-up.
//!
//! The workspace builds for x86-64-v3 (`.cargo/config.toml`: AVX2 and FMA, every x86 CPU
//! since 2013 to 2015), so the compiler may use those instructions anywhere. On an older
//! CPU the first of them would end the process with SIGILL and no word of why; the command
//! line and the Python module call [`missing_features`] first and say what to do instead.
//! A build with `RUSTFLAGS="-C target-cpu=x86-64"` runs on any x86-64 CPU, on the portable
//! paths (scripts/tests.d/15-portable.sh tests them); choosing between the two at run time
//! in one binary is not done yet.

/// The instruction-set extensions this build was compiled to use that the CPU running it
/// lacks (empty when it can run; always empty off x86-64).
///
/// ```
/// // The machine running the doc tests runs this build.
/// assert!(texfilter::cpu::missing_features().is_empty());
/// ```
pub fn missing_features() -> Vec<&'static str> {
    #[allow(unused_mut)]
    let mut missing = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        macro_rules! check {
            ($($feature:tt),*) => {
                $(
                    if cfg!(target_feature = $feature) && !std::is_x86_feature_detected!($feature) {
                        missing.push($feature);
                    }
                )*
            };
        }
        check!(
            "sse4.1", "sse4.2", "popcnt", "avx", "avx2", "fma", "bmi1", "bmi2", "lzcnt", "f16c",
            "movbe"
        );
    }
    missing
}

/// [`missing_features`] as the message a user reads, or `None` when the CPU runs this build.
pub fn unsupported_cpu_message() -> Option<String> {
    message_for(&missing_features())
}

/// The message for these missing features (`None` for none).
///
/// ```
/// let m = texfilter::cpu::message_for(&["avx2", "fma"]).unwrap();
/// assert!(m.contains("(avx2, fma)") && m.contains("RUSTFLAGS=\"-C target-cpu=x86-64\""));
/// assert_eq!(texfilter::cpu::message_for(&[]), None);
/// ```
pub fn message_for(missing: &[&str]) -> Option<String> {
    if missing.is_empty() {
        return None;
    }
    Some(format!(
        "this build of texfilter uses CPU instructions this processor lacks ({}); rebuild it \
         for any x86-64 CPU with RUSTFLAGS=\"-C target-cpu=x86-64\" (slower; the output is \
         the same)",
        missing.join(", ")
    ))
}
