//! Filtering inside one level: NEAREST and LINEAR texel selection (GL 4.6 section 8.14.2),
//! and the seamless cube-map LINEAR filter (section 8.13.1).
//!
//! 1. `u = s * width` is formed in f64, where it is exact for any f32 `s`, so a coordinate
//!    exactly on a texel edge selects the texel the spec's real arithmetic selects.
//! 2. NEAREST: `i = wrap(floor(u))`. LINEAR: `i0 = wrap(floor(u - 1/2))`, `i1 = wrap(i0' + 1)`,
//!    `alpha = frac(u - 1/2)`, and the four texels blend with `(1-alpha)(1-beta)`, ...
//! 3. The kernels are generic over the wrap-mode types and over a [`Trace`] that `explain`
//!    uses to record what happened; the sampling path uses [`NoTrace`], which compiles away.

use glam::Vec4;

use super::wrap::{with_wrap, WrapMode};
use super::{MagFilter, Wrap};
use crate::texture::cube::{select as select_face, CubeFace};
use crate::texture::Image;

/// Coordinates are clamped to +-2^30 texels before wrapping (so `floor` fits an `i32`).
const COORD_LIMIT: f64 = (1u64 << 30) as f64;

/// What a kernel reports about each texel it reads (see [`super::explain`]).
pub(crate) trait Trace {
    /// Texel `(i, j)` of face `face` (None: the face being filtered) was read with `weight`;
    /// `border` if it was the border colour.
    #[inline(always)]
    fn texel(&mut self, _face: Option<usize>, _i: i32, _j: i32, _weight: f32, _border: bool) {}
}

/// The trace of the sampling path: records nothing.
pub(crate) struct NoTrace;
impl Trace for NoTrace {}

/// A level filter behind a function pointer, chosen once per bind.
pub(crate) type Kernel = fn(&Image, f32, f32, Vec4) -> Vec4;

/// `c * size` in f64, with NaN taken as 0 and the result clamped to +-2^30.
#[inline(always)]
pub(crate) fn texel_space(c: f32, size: u32) -> f64 {
    let u = c as f64 * size as f64;
    if u.is_nan() {
        0.0
    } else {
        u.clamp(-COORD_LIMIT, COORD_LIMIT)
    }
}

#[inline(always)]
pub(crate) fn fetch<S: WrapMode, T: WrapMode, R: Trace>(
    img: &Image,
    i: i32,
    j: i32,
    border: Vec4,
    weight: f32,
    tr: &mut R,
) -> Vec4 {
    let (w, h) = (img.width() as i32, img.height() as i32);
    let (i, j) = (S::wrap(i, w), T::wrap(j, h));
    if (S::BORDER || T::BORDER) && (i < 0 || i >= w || j < 0 || j >= h) {
        tr.texel(None, i, j, weight, true);
        return border;
    }
    tr.texel(None, i, j, weight, false);
    img.texel_wrapped(i, j)
}

/// `(u, v) = (s * width, t * height)` per [`texel_space`], with the legacy CLAMP's clamp of
/// the coordinate to `[0, size]` (eq. 8.14's u') where a mode asks for it.
#[inline(always)]
pub(crate) fn texel_coords<S: WrapMode, T: WrapMode>(img: &Image, s: f32, t: f32) -> (f64, f64) {
    let mut u = texel_space(s, img.width());
    let mut v = texel_space(t, img.height());
    if S::CLAMP_COORD {
        u = u.clamp(0.0, img.width() as f64);
    }
    if T::CLAMP_COORD {
        v = v.clamp(0.0, img.height() as f64);
    }
    (u, v)
}

/// NEAREST: the texel containing `(u, v)`.
#[inline(always)]
pub(crate) fn nearest<S: WrapMode, T: WrapMode, R: Trace>(
    img: &Image,
    s: f32,
    t: f32,
    border: Vec4,
    tr: &mut R,
) -> Vec4 {
    let (u, v) = texel_coords::<S, T>(img, s, t);
    let (mut i, mut j) = (floor_i32(u), floor_i32(v));
    // Legacy CLAMP with NEAREST is clamp(coord, 0, size-1) (Table 8.28): u' = w selects the edge.
    if S::CLAMP_COORD {
        i = i.min(img.width() as i32 - 1);
    }
    if T::CLAMP_COORD {
        j = j.min(img.height() as i32 - 1);
    }
    fetch::<S, T, R>(img, i, j, border, 1.0, tr)
}

/// `floor(x)` for `|x| <= 2^30` by truncation and a correction: one instruction pair on
/// every x86-64, where `f64::floor` without SSE4.1 is a library call.
#[inline(always)]
pub(crate) fn floor_i32(x: f64) -> i32 {
    let t = x as i32;
    t - ((t as f64) > x) as i32
}

/// `floor(x - 1/2)` as an index and the fraction `alpha`.
#[inline(always)]
pub(crate) fn linear_split(u: f64) -> (i32, f32) {
    let x = u - 0.5;
    let i = floor_i32(x);
    (i, (x - i as f64) as f32)
}

/// `alpha` of an 8-bit LINEAR blend in fixed point: `round(alpha * 2^14)` (ties to even, as
/// the SIMD conversion rounds), in `[0, 2^14]`.
pub(crate) const ALPHA_ONE: i32 = 1 << 14;

/// `2^-14 / 255` as f32 (exactly `unorm8`'s `1/255` scaled by a power of two): takes an
/// 8-bit blend in units of `2^-14` texel values back to `[0, 1]`.
pub(crate) const UNORM8_FIXED_SCALE: f32 = (1.0 / 255.0) / ALPHA_ONE as f32;

/// `alpha` in units of `2^-14` (see [`ALPHA_ONE`]).
#[inline(always)]
pub(crate) fn alpha_fixed(a: f32) -> i32 {
    (a * ALPHA_ONE as f32).round_ties_even() as i32
}

/// LINEAR on an RGBA8 level where no border texel can be read: the horizontal blends are
/// exact integer sums `t0 * (2^14 - A) + t1 * A` with `A = round(alpha * 2^14)` (a subtexel
/// precision of 1/16384; GPUs use 1/256), the vertical blend is f32 with the exact `beta`,
/// and the result is scaled back by `2^-14 / 255`. At texel centres this is exactly
/// `unorm8` of the texel; elsewhere within 1e-5 of the real-number blend. The AVX2 kernel
/// (`simd::Level::filter8`) computes the same numbers eight lanes at a time.
#[inline(always)]
fn linear_unorm8<S: WrapMode, T: WrapMode, R: Trace>(
    img: &Image,
    texels: &[[u8; 4]],
    (i0, a): (i32, f32),
    (j0, b): (i32, f32),
    tr: &mut R,
) -> Vec4 {
    let (w, h) = (img.width() as i32, img.height() as i32);
    let (ia, ib) = (S::wrap(i0, w), S::wrap(i0 + 1, w));
    let (ja, jb) = (T::wrap(j0, h), T::wrap(j0 + 1, h));
    tr.texel(None, ia, ja, (1.0 - a) * (1.0 - b), false);
    tr.texel(None, ib, ja, a * (1.0 - b), false);
    tr.texel(None, ia, jb, (1.0 - a) * b, false);
    tr.texel(None, ib, jb, a * b, false);
    let at = |i: i32, j: i32| texels[j as usize * w as usize + i as usize];
    let aq = alpha_fixed(a);
    let row = |p: [u8; 4], q: [u8; 4]| {
        Vec4::from_array(std::array::from_fn(|c| {
            (p[c] as i32 * (ALPHA_ONE - aq) + q[c] as i32 * aq) as f32
        }))
    };
    let top = row(at(ia, ja), at(ib, ja));
    let bottom = row(at(ia, jb), at(ib, jb));
    (top + (bottom - top) * b) * UNORM8_FIXED_SCALE
}

/// LINEAR: the bilinear blend of the 2x2 texels around `(u - 1/2, v - 1/2)` (eq. 8.14's 2D form).
#[inline(always)]
pub(crate) fn linear<S: WrapMode, T: WrapMode, R: Trace>(
    img: &Image,
    s: f32,
    t: f32,
    border: Vec4,
    tr: &mut R,
) -> Vec4 {
    let (u, v) = texel_coords::<S, T>(img, s, t);
    let (i0, a) = linear_split(u);
    let (j0, b) = linear_split(v);
    if !S::BORDER && !T::BORDER {
        if let Some(texels) = img.unorm8_texels() {
            return linear_unorm8::<S, T, R>(img, texels, (i0, a), (j0, b), tr);
        }
    }
    let t00 = fetch::<S, T, R>(img, i0, j0, border, (1.0 - a) * (1.0 - b), tr);
    let t10 = fetch::<S, T, R>(img, i0 + 1, j0, border, a * (1.0 - b), tr);
    let t01 = fetch::<S, T, R>(img, i0, j0 + 1, border, (1.0 - a) * b, tr);
    let t11 = fetch::<S, T, R>(img, i0 + 1, j0 + 1, border, a * b, tr);
    let top = t00 + (t10 - t00) * a;
    let bottom = t01 + (t11 - t01) * a;
    top + (bottom - top) * b
}

fn nearest_kernel<S: WrapMode, T: WrapMode>(img: &Image, s: f32, t: f32, border: Vec4) -> Vec4 {
    nearest::<S, T, NoTrace>(img, s, t, border, &mut NoTrace)
}

fn linear_kernel<S: WrapMode, T: WrapMode>(img: &Image, s: f32, t: f32, border: Vec4) -> Vec4 {
    linear::<S, T, NoTrace>(img, s, t, border, &mut NoTrace)
}

/// The kernel for `filter` with wrap modes `(ws, wt)`: one of 72 monomorphised functions.
pub(crate) fn kernel(filter: MagFilter, ws: Wrap, wt: Wrap) -> Kernel {
    with_wrap!(ws, S => with_wrap!(wt, T => match filter {
        MagFilter::Nearest => nearest_kernel::<S, T> as Kernel,
        MagFilter::Linear => linear_kernel::<S, T> as Kernel,
    }))
}

/// The same filter with a trace, for `explain` (dispatches on the modes per call).
pub(crate) fn traced<R: Trace>(
    filter: MagFilter,
    ws: Wrap,
    wt: Wrap,
    img: &Image,
    s: f32,
    t: f32,
    border: Vec4,
    tr: &mut R,
) -> Vec4 {
    with_wrap!(ws, S => with_wrap!(wt, T => match filter {
        MagFilter::Nearest => nearest::<S, T, R>(img, s, t, border, tr),
        MagFilter::Linear => linear::<S, T, R>(img, s, t, border, tr),
    }))
}

/// Texel `(i, j)` of `face` where one or both indices may be one outside `[0, n)`: inside,
/// the texel itself; across one edge, the adjacent face's texel found by projecting the
/// texel centre's direction (so adjacency and orientation come from the geometry, not from
/// a hand-written table); at a corner, the average of the three texels that exist there
/// (section 8.13.1's recommendation).
fn cube_texel<R: Trace>(
    faces: &[&Image; 6],
    face: usize,
    i: i32,
    j: i32,
    weight: f32,
    tr: &mut R,
) -> Vec4 {
    let n = faces[face].width() as i32;
    let inside = |k: i32| (0..n).contains(&k);
    match (inside(i), inside(j)) {
        (true, true) => {
            tr.texel(Some(face), i, j, weight, false);
            faces[face].texel(i as u32, j as u32)
        }
        (false, false) => {
            let (ci, cj) = (i.clamp(0, n - 1), j.clamp(0, n - 1));
            let third = weight / 3.0;
            (cube_texel(faces, face, ci, cj, third, tr)
                + cube_texel(faces, face, i, cj, third, tr)
                + cube_texel(faces, face, ci, j, third, tr))
                / 3.0
        }
        _ => {
            let centre = |k: i32| 2.0 * (k as f32 + 0.5) / n as f32 - 1.0;
            let dir = CubeFace::ALL[face].direction(centre(i), centre(j));
            let fc = select_face(dir);
            let g = fc.face.index();
            let gi = ((fc.st.x * n as f32).floor() as i32).clamp(0, n - 1);
            let gj = ((fc.st.y * n as f32).floor() as i32).clamp(0, n - 1);
            tr.texel(Some(g), gi, gj, weight, false);
            faces[g].texel(gi as u32, gj as u32)
        }
    }
}

/// Seamless LINEAR on a cube level: texels past a face edge come from the neighbouring face.
pub(crate) fn cube_linear<R: Trace>(
    faces: &[&Image; 6],
    face: usize,
    s: f32,
    t: f32,
    tr: &mut R,
) -> Vec4 {
    let n = faces[face].width();
    let (i0, a) = linear_split(texel_space(s, n));
    let (j0, b) = linear_split(texel_space(t, n));
    // (s, t) of a selected face is within [0, 1], so i0 is in [-1, n-1].
    let t00 = cube_texel(faces, face, i0, j0, (1.0 - a) * (1.0 - b), tr);
    let t10 = cube_texel(faces, face, i0 + 1, j0, a * (1.0 - b), tr);
    let t01 = cube_texel(faces, face, i0, j0 + 1, (1.0 - a) * b, tr);
    let t11 = cube_texel(faces, face, i0 + 1, j0 + 1, a * b, tr);
    let top = t00 + (t10 - t00) * a;
    let bottom = t01 + (t11 - t01) * a;
    top + (bottom - top) * b
}
