//! The one query for the CPU features textura's fast paths are compiled for.
//!
//! The eight-lane sampler kernels, the rasteriser's loop and the texture environments each
//! have a form compiled for AVX2 and FMA and a baseline form; both compute the same numbers
//! (Rust never fuses a multiply and an add on its own), so the choice changes speed, never
//! pixels. The choice is made here, once per process:
//!
//! - on x86-64 with AVX2 and FMA the AVX2 forms run;
//! - `TEXTURA_SIMD=off` (or `0`, `false`, `none`) in the environment forces the baseline forms,
//!   which is how the test suite checks them on a machine that has AVX2 (`.ci/run` runs the
//!   suite both ways).

use std::sync::OnceLock;

/// Whether the AVX2 + FMA forms run in this process (see the module documentation).
#[must_use]
pub fn simd() -> bool {
    static SIMD: OnceLock<bool> = OnceLock::new();
    *SIMD.get_or_init(|| !disabled_by_env() && has_avx2_fma())
}

/// Which forms run, in words, for benchmark reports: `avx2+fma`, or `baseline` with the
/// reason.
#[must_use]
pub fn describe() -> &'static str {
    match (simd(), disabled_by_env()) {
        (true, _) => "avx2+fma",
        (false, true) => "baseline (TEXTURA_SIMD=off)",
        (false, false) => "baseline (the CPU has no AVX2+FMA)",
    }
}

/// Whether `TEXTURA_SIMD` asks for the baseline forms.
fn disabled_by_env() -> bool {
    std::env::var("TEXTURA_SIMD").is_ok_and(|v| {
        matches!(
            v.trim().to_ascii_lowercase().as_str(),
            "off" | "0" | "false" | "none"
        )
    })
}

/// Whether the CPU has AVX2 and FMA.
fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
