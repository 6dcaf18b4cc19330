//! Filtering inside one level: NEAREST and LINEAR texel selection (GL 4.6 section 8.14.2),
//! and the seamless cube-map LINEAR filter (section 8.13.1).
//!
//! 1. `u = s * width` is formed in f64, where it is exact for any f32 `s`, so a coordinate
//!    exactly on a texel edge selects the texel the spec's real arithmetic selects.
//! 2. NEAREST: `i = wrap(floor(u))`. LINEAR: `i0 = wrap(floor(u - 1/2))`, `i1 = wrap(i0' + 1)`,
//!    `alpha = frac(u - 1/2)`, and the four texels blend with `(1-alpha)(1-beta)`, ...
//!    RGBA8 levels blend in 16-bit fixed point with Q15 weights (see [`Filtered`]), which also
//!    carries a level's result to the blend of two levels (eq. 8.17).
//! 3. The kernels are generic over the wrap-mode types and over a [`Trace`] that `explain`
//!    uses to record what happened; the sampling path uses [`NoTrace`], which compiles away.

use glam::Vec4;

use super::wrap::{with_wrap, WrapMode};
use super::{MagFilter, Wrap};
use crate::texture::cube::{select as select_face, CubeFace};
use crate::texture::{Image, Texture};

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
pub(crate) type Kernel = fn(&Image, f32, f32, Vec4) -> Filtered;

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
) -> Filtered {
    let (u, v) = texel_coords::<S, T>(img, s, t);
    let (mut i, mut j) = (floor_i32(u), floor_i32(v));
    // Legacy CLAMP with NEAREST is clamp(coord, 0, size-1) (Table 8.28): u' = w selects the edge.
    if S::CLAMP_COORD {
        i = i.min(img.width() as i32 - 1);
    }
    if T::CLAMP_COORD {
        j = j.min(img.height() as i32 - 1);
    }
    if !S::BORDER && !T::BORDER {
        if let Some(texels) = img.unorm8_texels() {
            let (i, j) = (
                S::wrap(i, img.width() as i32),
                T::wrap(j, img.height() as i32),
            );
            tr.texel(None, i, j, 1.0, false);
            return Filtered::Fixed(fixed(
                texels[j as usize * img.width() as usize + i as usize],
            ));
        }
    }
    Filtered::Float(fetch::<S, T, R>(img, i, j, border, 1.0, tr))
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

/// Texels of an RGBA8 level enter the fixed-point filter as `v << FIXED_SHIFT`: units of
/// 1/128 of an 8-bit step, so a blend keeps 7 bits below the texel's own precision in `i16`
/// lanes (the largest value, `255 << 7 = 32640`, and any difference of two fit).
pub(crate) const FIXED_SHIFT: u32 = 7;

/// `(1/255) / 128` as f32 (exactly `unorm8`'s `1/255` scaled by a power of two): a fixed-point
/// value `x` is the colour `x * FIXED_SCALE`, so `v << 7` decodes exactly as the texel `v`.
pub(crate) const FIXED_SCALE: f32 = (1.0 / 255.0) / (1 << FIXED_SHIFT) as f32;

/// A blend weight in `[0, 1)` as a Q15 fixed-point number: `round(w * 2^15)` (ties to even,
/// as the SIMD conversion rounds), at most `2^15 - 1` (the SIMD pack saturates there).
#[inline(always)]
pub(crate) fn weight_q15(w: f32) -> i16 {
    ((w * 32768.0).round_ties_even() as i32).clamp(-32768, 32767) as i16
}

/// `a + (b - a) * w` in fixed point with a Q15 weight: the product rounded to nearest (halves
/// up), which is what x86's `pmulhrsw` computes lane by lane. The result lies between `a`
/// and `b`, and is `a` exactly for `w = 0`.
#[inline(always)]
pub(crate) fn lerp_fixed(a: i16, b: i16, w: i16) -> i16 {
    let d = (b as i32 - a as i32) * w as i32;
    a + ((d + (1 << 14)) >> 15) as i16
}

/// [`lerp_fixed`] on the four channels.
#[inline(always)]
fn lerp_fixed4(a: [i16; 4], b: [i16; 4], w: i16) -> [i16; 4] {
    std::array::from_fn(|c| lerp_fixed(a[c], b[c], w))
}

/// An RGBA8 texel in fixed point (see [`FIXED_SHIFT`]).
#[inline(always)]
fn fixed(v: [u8; 4]) -> [i16; 4] {
    v.map(|c| (c as i16) << FIXED_SHIFT)
}

/// What filtering one level gives, before the levels blend (eq. 8.17).
///
/// RGBA8 levels filter in fixed point, as GPUs do: the spec leaves the precision of the
/// filter weights to the implementation (GPUs keep 8 bits of sub-texel position). textura keeps
/// 15-bit weights and 7 bits below each 8-bit step (see [`lerp_fixed`]), which puts a bilinear,
/// or trilinear, result within 1/40 of an 8-bit step of the real-number blend, and a texel
/// centre exactly on the texel. Both the scalar kernels and the AVX2 ones compute these numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Filtered {
    /// An RGBA8 level's result in units of `FIXED_SCALE` (`v << 7` for a texel `v`).
    Fixed([i16; 4]),
    /// Any other result (float and sRGB texels, border colours, blends across cube faces).
    Float(Vec4),
}

impl Filtered {
    /// The colour.
    #[inline(always)]
    pub(crate) fn color(self) -> Vec4 {
        match self {
            Filtered::Fixed(x) => Vec4::from_array(x.map(|v| v as f32 * FIXED_SCALE)),
            Filtered::Float(c) => c,
        }
    }

    /// `lo * (1 - f) + hi * f` (eq. 8.17): in fixed point with a Q15 `f` when both levels are
    /// fixed, else in f32.
    #[inline(always)]
    pub(crate) fn blend(lo: Filtered, hi: Filtered, f: f32) -> Vec4 {
        match (lo, hi) {
            (Filtered::Fixed(a), Filtered::Fixed(b)) => {
                Filtered::Fixed(lerp_fixed4(a, b, weight_q15(f))).color()
            }
            _ => lo.color() * (1.0 - f) + hi.color() * f,
        }
    }
}

/// LINEAR on an RGBA8 level where no border texel can be read, in fixed point (see
/// [`Filtered`]): the two rows blend with `alpha`, then the rows with `beta`. The AVX2 kernel
/// (`simd::Level::filter8`) computes the same numbers eight lanes at a time.
#[inline(always)]
fn linear_unorm8<S: WrapMode, T: WrapMode, R: Trace>(
    img: &Image,
    texels: &[[u8; 4]],
    (i0, a): (i32, f32),
    (j0, b): (i32, f32),
    tr: &mut R,
) -> Filtered {
    let (w, h) = (img.width() as i32, img.height() as i32);
    let (ia, ib) = (S::wrap(i0, w), S::wrap(i0 + 1, w));
    let (ja, jb) = (T::wrap(j0, h), T::wrap(j0 + 1, h));
    tr.texel(None, ia, ja, (1.0 - a) * (1.0 - b), false);
    tr.texel(None, ib, ja, a * (1.0 - b), false);
    tr.texel(None, ia, jb, (1.0 - a) * b, false);
    tr.texel(None, ib, jb, a * b, false);
    let at = |i: i32, j: i32| fixed(texels[j as usize * w as usize + i as usize]);
    let (wa, wb) = (weight_q15(a), weight_q15(b));
    let top = lerp_fixed4(at(ia, ja), at(ib, ja), wa);
    let bottom = lerp_fixed4(at(ia, jb), at(ib, jb), wa);
    Filtered::Fixed(lerp_fixed4(top, bottom, wb))
}

/// LINEAR: the bilinear blend of the 2x2 texels around `(u - 1/2, v - 1/2)` (eq. 8.14's 2D form).
#[inline(always)]
pub(crate) fn linear<S: WrapMode, T: WrapMode, R: Trace>(
    img: &Image,
    s: f32,
    t: f32,
    border: Vec4,
    tr: &mut R,
) -> Filtered {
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
    Filtered::Float(top + (bottom - top) * b)
}

fn nearest_kernel<S: WrapMode, T: WrapMode>(img: &Image, s: f32, t: f32, border: Vec4) -> Filtered {
    nearest::<S, T, NoTrace>(img, s, t, border, &mut NoTrace)
}

fn linear_kernel<S: WrapMode, T: WrapMode>(img: &Image, s: f32, t: f32, border: Vec4) -> Filtered {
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
) -> Filtered {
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

/// Face `face` of cube level `faces` with a border of one texel: texel `(i + 1, j + 1)` is
/// what [`cube_linear`] reads at `(i, j)` for `i, j` in `[-1, n]` (its neighbour's texel past
/// an edge, the average of three at a corner), as float texels. LINEAR on it at indices
/// `+ 1` is therefore `cube_linear` in every lane, with no lane crossing an edge
/// (`float8::Level::bordered`).
fn bordered_face(faces: &[&Image; 6], face: usize) -> Option<Image> {
    let n = faces[face].width();
    Image::from_fn(n + 2, n + 2, |i, j| {
        cube_texel(faces, face, i as i32 - 1, j as i32 - 1, 1.0, &mut NoTrace)
    })
    .ok()
}

#[cfg(test)]
thread_local! {
    /// Set by tests that check the seamless kernels without the bordered faces (the path of
    /// cube maps too large for them): cube maps first read on this thread while it is set
    /// get none.
    pub(crate) static NO_BORDERED_FACES: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// [`bordered_face`] of every face of every level of a complete cube map, level by level
/// (face `f` of level `d` at `6 d + f`), for `Texture::derived_levels`; `None` for a cube map
/// whose bordered faces would exceed 2^22 texels (64 MB), which keeps the edge lanes' scalar
/// filter. Levels past the first that is not six squares of one size are left out.
pub(crate) fn bordered_levels(t: &Texture) -> Option<Vec<Image>> {
    const MAX_TEXELS: usize = 1 << 22;
    #[cfg(test)]
    if NO_BORDERED_FACES.get() {
        return None;
    }
    if t.face_count() != 6 {
        return None;
    }
    let mut levels = Vec::new();
    let mut texels = 0usize;
    for d in 0..t.levels(0).len() {
        let n = t.levels(0)[d].width();
        if (0..6).any(|f| {
            t.levels(f)
                .get(d)
                .is_none_or(|l| l.width() != n || l.height() != n)
        }) {
            break;
        }
        let faces: [&Image; 6] = std::array::from_fn(|f| &t.levels(f)[d]);
        texels += 6 * (n as usize + 2).pow(2);
        if texels > MAX_TEXELS {
            return None;
        }
        for f in 0..6 {
            levels.push(bordered_face(&faces, f)?);
        }
    }
    Some(levels)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::wrap::Repeat;
    use crate::texture::Encoding;

    /// An RGBA8 image of `texels`, row by row.
    fn rgba8(w: u32, h: u32, texels: &[[u8; 4]]) -> Image {
        let unorm = |v: [u8; 4]| Vec4::from_array(v.map(|c| c as f32 / 255.0));
        Image::from_fn(w, h, |i, j| unorm(texels[(j * w + i) as usize]))
            .unwrap()
            .encoded(Encoding::Unorm8)
    }

    /// The real-number bilinear blend of eq. 8.14's 2D form, in f64, in units of 8-bit steps.
    fn bilinear(t: [[u8; 4]; 4], a: f64, b: f64, c: usize) -> f64 {
        let v = |k: usize| t[k][c] as f64;
        let top = v(0) * (1.0 - a) + v(1) * a;
        let bottom = v(2) * (1.0 - a) + v(3) * a;
        top * (1.0 - b) + bottom * b
    }

    #[test]
    fn fixed_point_blends_stay_within_a_fortieth_of_a_step() {
        // A 2x2 RGBA8 level read at many (alpha, beta), then two such results blended as
        // two mipmap levels: every channel within 1/40 of an 8-bit step of the f64 blend.
        let mut next = crate::sampler::xorshift(0x2545_f491);
        let mut worst = 0f64;
        for _ in 0..20_000 {
            let texels: [[u8; 4]; 4] = std::array::from_fn(|_| next().to_le_bytes());
            let img = rgba8(2, 2, &texels);
            let (a, b, f) = (
                (next() % 4096) as f32 / 4096.0,
                (next() % 4096) as f32 / 4096.0,
                (next() % 4096) as f32 / 4096.0,
            );
            // Texel 0 is centred at s = 1/4: s = (1/2 + alpha) / 2 puts alpha past it.
            let (s, t) = ((0.5 + a) / 2.0, (0.5 + b) / 2.0);
            let lin = linear::<Repeat, Repeat, NoTrace>(&img, s, t, Vec4::ZERO, &mut NoTrace);
            let Filtered::Fixed(x) = lin else {
                panic!("an RGBA8 level filters in fixed point");
            };
            let other = Filtered::Fixed(x.map(|v| 32640 - v));
            let tri = Filtered::blend(lin, other, f).to_array();
            for c in 0..4 {
                let want = bilinear(texels, a as f64, b as f64, c);
                worst = worst.max((x[c] as f64 / 128.0 - want).abs());
                // The second "level" is the first one's complement; blend them as eq. 8.17.
                let want2 = 255.0 - want;
                let want3 = want * (1.0 - f as f64) + want2 * f as f64;
                worst = worst.max((tri[c] as f64 * 255.0 - want3).abs());
            }
        }
        assert!(worst <= 1.0 / 40.0, "worst error {worst} steps");
    }

    #[test]
    fn texel_centres_are_the_texels_exactly() {
        let texels = vec![[0u8, 1, 254, 255], [17, 128, 200, 3]];
        let img = rgba8(2, 1, &texels);
        assert_eq!(img.unorm8_texels(), Some(&texels[..]));
        for (i, want) in texels.iter().enumerate() {
            let s = (i as f32 + 0.5) / 2.0;
            let c = linear::<Repeat, Repeat, NoTrace>(&img, s, 0.5, Vec4::ZERO, &mut NoTrace);
            let n = nearest::<Repeat, Repeat, NoTrace>(&img, s, 0.5, Vec4::ZERO, &mut NoTrace);
            let unorm = Vec4::from_array(want.map(|v| v as f32 * (1.0 / 255.0)));
            assert_eq!((c.color(), n.color()), (unorm, unorm), "texel {i}");
        }
    }

    #[test]
    fn weights_round_to_nearest_even_and_saturate() {
        assert_eq!(weight_q15(0.0), 0);
        assert_eq!(weight_q15(0.5), 16384);
        // 3/65536 is 1.5 units of 2^-15: ties go to the even 2.
        assert_eq!(weight_q15(3.0 / 65536.0), 2);
        assert_eq!(weight_q15(1.0 - 1.0 / 131072.0), 32767);
        assert_eq!(lerp_fixed(0, 32640, 32767), 32639);
        assert_eq!(lerp_fixed(100, 0, 16384), 50);
        assert_eq!(lerp_fixed(1, 0, 16384), 1); // -0.5 rounds up
    }
}
