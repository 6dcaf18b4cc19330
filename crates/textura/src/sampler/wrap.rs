//! Wrap modes: how an integer texel coordinate outside `[0, size)` is brought back
//! (GL 4.6 section 8.14.2, Table 8.28).
//!
//! Each mode is one small type implementing `WrapMode`, so the scalar level filters are
//! compiled once per pair of modes (behind function pointers chosen at bind) and the
//! per-texel path holds no `match` on the mode. The AVX2 kernels have their own eight-lane
//! forms (`simd::Wrap8`), tested against these.
//! [`wrap`] is the same rule behind a runtime value, for callers outside the hot path.
//!
//! Results in `-1` or `size` stand for the border (only `ClampToBorder` and the legacy
//! `Clamp` with LINEAR produce them); the kernels fetch the border colour there.

use super::Wrap;

/// One wrap mode, as a type. `wrap` maps any `i32` to `[0, size)`, or to `-1`/`size` for the
/// border modes.
pub(crate) trait WrapMode {
    /// Whether [`WrapMode::wrap`] can return a border index (`-1` or `size`).
    const BORDER: bool;
    /// Legacy CLAMP clamps the texel-space coordinate to `[0, size]` before selection (eq. 8.14's u').
    const CLAMP_COORD: bool = false;
    /// Wraps texel index `i` for a dimension of `size` texels (`size >= 1`).
    fn wrap(i: i32, size: i32) -> i32;
}

/// The non-negative modulo the spec's table means by "mod": `i - size*floor(i/size)`.
/// Powers of two take a mask (the branch is perfectly predictable for a given texture).
#[inline(always)]
fn modulo(i: i32, size: i32) -> i32 {
    if size & (size - 1) == 0 {
        i & (size - 1)
    } else {
        i.rem_euclid(size)
    }
}

/// `mirror(a)`: `a` if `a >= 0`, else `-(1 + a)` (section 8.14.2).
#[inline(always)]
fn mirror(a: i32) -> i32 {
    if a >= 0 {
        a
    } else {
        -(1 + a)
    }
}

/// GL_REPEAT: `i mod size`. With 4 texels, index -1 -> 3 and 5 -> 1 (s = -0.25 -> 0.75).
pub(crate) struct Repeat;
impl WrapMode for Repeat {
    const BORDER: bool = false;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        modulo(i, size)
    }
}

/// GL_MIRRORED_REPEAT: `(size-1) - mirror((i mod 2size) - size)`. With 4 texels,
/// -1 -> 0, 4 -> 3, 5 -> 2, 8 -> 0 (s = 1.25 -> 0.75).
pub(crate) struct MirroredRepeat;
impl WrapMode for MirroredRepeat {
    const BORDER: bool = false;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        // 2*size cannot overflow: sizes are at most 2^16 or so by the decoding limits, and
        // rem_euclid on i64 keeps it exact for any i32 anyway.
        let m = (i as i64).rem_euclid(2 * size as i64) as i32;
        (size - 1) - mirror(m - size)
    }
}

/// GL_CLAMP_TO_EDGE: `clamp(i, 0, size-1)`: outside texels repeat the edge texel.
pub(crate) struct ClampToEdge;
impl WrapMode for ClampToEdge {
    const BORDER: bool = false;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        i.clamp(0, size - 1)
    }
}

/// GL_CLAMP_TO_BORDER: `clamp(i, -1, size)`: indices -1 and size fetch the border colour.
pub(crate) struct ClampToBorder;
impl WrapMode for ClampToBorder {
    const BORDER: bool = true;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        i.clamp(-1, size)
    }
}

/// GL_MIRROR_CLAMP_TO_EDGE: `clamp(mirror(i), 0, size-1)`: one mirrored copy around 0, then
/// the edge. With 4 texels, -1 -> 0, -3 -> 2, -9 -> 3, 7 -> 3.
pub(crate) struct MirrorClampToEdge;
impl WrapMode for MirrorClampToEdge {
    const BORDER: bool = false;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        mirror(i).clamp(0, size - 1)
    }
}

/// Legacy GL_CLAMP: the coordinate is clamped to `[0, size]` first (u' of eq. 8.14), then
/// `clamp(i, -1, size)`. NEAREST therefore never reaches the border; LINEAR blends the edge
/// texel half-and-half with the border colour at the very edge, as the lecture shows.
pub(crate) struct Clamp;
impl WrapMode for Clamp {
    const BORDER: bool = true;
    const CLAMP_COORD: bool = true;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        i.clamp(-1, size)
    }
}

/// Runs `$body` with the type alias `$W` naming the wrap-mode type of `$mode`.
macro_rules! with_wrap {
    ($mode:expr, $W:ident => $body:expr) => {
        match $mode {
            $crate::sampler::Wrap::Repeat => {
                type $W = $crate::sampler::wrap::Repeat;
                $body
            }
            $crate::sampler::Wrap::MirroredRepeat => {
                type $W = $crate::sampler::wrap::MirroredRepeat;
                $body
            }
            $crate::sampler::Wrap::ClampToEdge => {
                type $W = $crate::sampler::wrap::ClampToEdge;
                $body
            }
            $crate::sampler::Wrap::ClampToBorder => {
                type $W = $crate::sampler::wrap::ClampToBorder;
                $body
            }
            $crate::sampler::Wrap::MirrorClampToEdge => {
                type $W = $crate::sampler::wrap::MirrorClampToEdge;
                $body
            }
            $crate::sampler::Wrap::Clamp => {
                type $W = $crate::sampler::wrap::Clamp;
                $body
            }
        }
    };
}
pub(crate) use with_wrap;

/// Wraps texel index `i` of a dimension of `size` texels by `mode` (Table 8.28).
///
/// For the legacy `Clamp` this is the LINEAR rule `clamp(i, -1, size)`; its coordinate clamp
/// is applied before the index is formed (see [`clamps_coordinate`]).
///
/// ```
/// use textura::sampler::{wrap, Wrap};
/// assert_eq!(wrap(Wrap::Repeat, -1, 4), 3);
/// assert_eq!(wrap(Wrap::MirroredRepeat, 5, 4), 2);
/// assert_eq!(wrap(Wrap::ClampToBorder, 9, 4), 4); // the border
/// assert_eq!(wrap(Wrap::MirrorClampToEdge, -3, 4), 2);
/// ```
#[must_use]
pub fn wrap(mode: Wrap, i: i32, size: i32) -> i32 {
    with_wrap!(mode, W => W::wrap(i, size.max(1)))
}

/// Whether `mode` clamps the texel-space coordinate to `[0, size]` before texel selection
/// (only the legacy `Clamp`).
#[must_use]
pub fn clamps_coordinate(mode: Wrap) -> bool {
    with_wrap!(mode, W => W::CLAMP_COORD)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::names::Named;

    /// The spec's table, written out plainly for sizes 1..6 and indices -20..20.
    fn reference(mode: Wrap, i: i64, size: i64) -> i64 {
        let md = |a: i64, b: i64| ((a % b) + b) % b;
        let mir = |a: i64| if a >= 0 { a } else { -(1 + a) };
        match mode {
            Wrap::Repeat => md(i, size),
            Wrap::MirroredRepeat => (size - 1) - mir(md(i, 2 * size) - size),
            Wrap::ClampToEdge => i.clamp(0, size - 1),
            Wrap::ClampToBorder | Wrap::Clamp => i.clamp(-1, size),
            Wrap::MirrorClampToEdge => mir(i).clamp(0, size - 1),
        }
    }

    #[test]
    fn every_mode_matches_table_8_28() {
        for &mode in Wrap::ALL {
            for size in 1..7 {
                for i in -20..20 {
                    assert_eq!(
                        wrap(mode, i, size) as i64,
                        reference(mode, i as i64, size as i64),
                        "{mode:?} i={i} size={size}"
                    );
                }
            }
        }
    }

    #[test]
    fn extreme_indices_stay_in_range() {
        for &mode in Wrap::ALL {
            for i in [i32::MIN, i32::MIN + 1, i32::MAX, i32::MAX - 1] {
                for size in [1, 3, 4, 1000] {
                    let r = wrap(mode, i, size);
                    assert!((-1..=size).contains(&r), "{mode:?} {i} {size} -> {r}");
                }
            }
        }
    }

    #[test]
    fn documented_examples() {
        assert_eq!(wrap(Wrap::Repeat, 5, 4), 1);
        assert_eq!(wrap(Wrap::MirroredRepeat, -1, 4), 0);
        assert_eq!(wrap(Wrap::MirroredRepeat, 4, 4), 3);
        assert_eq!(wrap(Wrap::MirroredRepeat, 8, 4), 0);
        assert_eq!(wrap(Wrap::MirrorClampToEdge, -9, 4), 3);
        assert_eq!(wrap(Wrap::MirrorClampToEdge, 7, 4), 3);
    }
}
