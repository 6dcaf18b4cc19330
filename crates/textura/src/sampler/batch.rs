//! The eight-lane and batch paths: many lookups of one binding, with the results of
//! [`BoundTexture::sample`] bit for bit.
//!
//! 1. The level of detail of eight footprints is computed lane by lane with the same scalar
//!    formulas as [`super::lod`], in a branch-free loop the compiler vectorises.
//! 2. When all eight lanes read the same level(s) with the same filter (magnification, or a
//!    trilinear blend of one pair of levels, which is what neighbouring pixels almost always
//!    do), the level is filtered for all eight at once: by the AVX2 kernels ([`super::simd`])
//!    where the level has an eight-lane form, else lane by lane with the binding's scalar
//!    kernels.
//! 3. Anisotropic lookups whose lanes take the same number of probes at shared levels go
//!    probe by probe, eight lanes at a time; a 1D texture's lanes are made 2D first (t in
//!    the middle of its row). Anything else (lanes on different levels or with different
//!    probe counts) goes one lookup at a time through the reference path
//!    ([`BoundTexture::sample`]), out of line: it is the cold case, and one copy of it serves
//!    every wrap mode, sink and instruction set.
//!
//! Every value is computed by the same operations in the same order as the reference path,
//! so the results are identical bit for bit.
//!
//! What is compiled more than once, and why: the isotropic AVX2 forms exist per result type
//! (the rasteriser's channel arrays, which `sample_many` also calls eight lanes at a time,
//! and its RGBA8 pairs) and per kind of eight-lane wrap ([`super::simd::RepeatPow2`],
//! the hot case, and [`super::simd::AnyWrap`]); the anisotropic ones per kind of wrap only
//! (out of line: probes are many lookups, a call is nothing beside them); only the cube-map
//! form carries the seamless kernels; the baseline forms exist once. Each inlined copy of
//! the level kernels is seconds of every release build.

use glam::{Vec2, Vec4};

#[cfg(target_arch = "x86_64")]
use super::bound::cube_footprints8_avx2;
use super::bound::{cube_footprints8, BoundTexture, INCOMPLETE_COLOR};
use super::filter::{self, Filtered, NoTrace};
use super::lanes::{lane, Cube8, Lanes8, Out, Rgba8Pairs, RunLevels, Texels8, LANES, PAIR_ORDER};
use super::lod::{self, Levels};
use super::{Footprint, MagFilter, MinFilter};
use crate::texture::image::to_unorm8x4;
use crate::texture::{Encoding, Image, Target};

#[cfg(target_arch = "x86_64")]
use super::float8;
#[cfg(target_arch = "x86_64")]
use super::simd::{self, AnyWrap, RepeatPow2, Wrap8};

/// Eight 2D lookups given as lanes, each with the result of [`BoundTexture::sample`] bit for
/// bit, stored in `O`: what [`BoundTexture::sample8`] hands out. With `O` the RGBA8
/// [`Rgba8Pairs`], each result is [`to_unorm8x4`] of that colour.
pub(crate) type Sample8<O = Texels8> = fn(&BoundTexture<'_>, &Lanes8, f32, &mut O);

/// Eight cube-map lookups, each with the result of [`BoundTexture::sample_cube`] bit for bit
/// in the lanes asked for, stored in `O` as for [`Sample8`]: what
/// [`BoundTexture::sample_cube8`] hands out.
pub(crate) type SampleCube8<O = Texels8> = fn(&BoundTexture<'_>, &Cube8, f32, &mut O);

/// Where eight results go: channel by channel ([`Texels8`], what a rasteriser shading eight
/// lanes wants), as RGBA8 pixels ([`Rgba8Pairs`]) or as eight `Vec4` (`sample_many`); each
/// stores the AVX2 kernels' fixed-point results directly.
pub(crate) trait Sink8: Default {
    /// Stores `c` as lane `k`.
    fn set_lane(&mut self, k: usize, c: Vec4);
    /// Takes the lanes `mask` (bit `k` for lane `k`) of `from`.
    fn take_lanes(&mut self, from: &Self, mask: u8);
    /// Stores the eight results of an AVX2 kernel.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    unsafe fn store_fixed(&mut self, c: simd::Fixed8);
    /// Stores the eight results of a float AVX2 kernel (lane by lane unless the sink is
    /// channel by channel itself).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_float(&mut self, c: float8::Float8) {
        let mut t: Texels8 = [[0.0; LANES]; 4];
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { float8::store_lanes(c, &mut t) };
        for k in 0..LANES {
            self.set_lane(k, lane(&t, k));
        }
    }
}

impl Sink8 for Texels8 {
    #[inline(always)]
    fn set_lane(&mut self, k: usize, c: Vec4) {
        self[0][k] = c.x;
        self[1][k] = c.y;
        self[2][k] = c.z;
        self[3][k] = c.w;
    }
    #[inline(always)]
    fn take_lanes(&mut self, from: &Self, mask: u8) {
        for ch in 0..4 {
            for k in 0..LANES {
                if mask >> k & 1 == 1 {
                    self[ch][k] = from[ch][k];
                }
            }
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_fixed(&mut self, c: simd::Fixed8) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { simd::store_lanes(c, self) }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_float(&mut self, c: float8::Float8) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { float8::store_lanes(c, self) }
    }
}

impl Sink8 for [Vec4; LANES] {
    #[inline(always)]
    fn set_lane(&mut self, k: usize, c: Vec4) {
        self[k] = c;
    }
    #[inline(always)]
    fn take_lanes(&mut self, from: &Self, mask: u8) {
        for k in 0..LANES {
            if mask >> k & 1 == 1 {
                self[k] = from[k];
            }
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_fixed(&mut self, c: simd::Fixed8) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { simd::store_rgba(c, self) }
    }
}

impl Sink8 for Rgba8Pairs {
    #[inline(always)]
    fn set_lane(&mut self, k: usize, c: Vec4) {
        self.0[PAIR_ORDER[k]] = to_unorm8x4(c);
    }
    #[inline(always)]
    fn take_lanes(&mut self, from: &Self, mask: u8) {
        for k in 0..LANES {
            if mask >> k & 1 == 1 {
                self.0[PAIR_ORDER[k]] = from.0[PAIR_ORDER[k]];
            }
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_fixed(&mut self, c: simd::Fixed8) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { simd::store_rgba8_pairs(c, &mut self.0) }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_float(&mut self, c: float8::Float8) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { float8::store_rgba8_pairs(c, &mut self.0) }
    }
}

/// Which level filter the eight-lane step uses: the binding's scalar kernels lane by lane
/// (`Plain`, the baseline build, which keeps the defaults), or the AVX2 kernels of one kind
/// of wrap where a level has an eight-lane form.
trait Kernels: Sized {
    /// Filters `img` at the eight lanes into `out`, or returns `false` (nothing written) if
    /// this is not possible with these kernels.
    #[inline(always)]
    fn level(
        _b: &BoundTexture<'_>,
        _img: &Image,
        _f: MagFilter,
        _s: &[f32; LANES],
        _t: &[f32; LANES],
        _out: &mut impl Sink8,
    ) -> bool {
        false
    }
    /// The two levels blended by `frac` (per lane), or `false` as [`Kernels::level`].
    #[inline(always)]
    fn two_levels(
        _b: &BoundTexture<'_>,
        _imgs: (&Image, &Image),
        _f: MagFilter,
        _st: (&[f32; LANES], &[f32; LANES]),
        _frac: &[f32; LANES],
        _out: &mut impl Sink8,
    ) -> bool {
        false
    }
    /// Each lane's cube face and its footprint on it ([`cube_footprints8`]).
    #[inline(always)]
    fn cube_footprints(c: &Cube8) -> ([usize; LANES], Lanes8) {
        cube_footprints8(c)
    }
    /// The largest of eight levels of detail, NaN lanes left out (`-inf` if every lane is
    /// NaN): the fold of `f32::max` from `-inf`.
    #[inline(always)]
    fn max_lambda(lam: &[f32; LANES]) -> f32 {
        lam.iter().fold(f32::NEG_INFINITY, |m, &l| m.max(l))
    }
    /// Seamless LINEAR on face `face` of level `levels.0` (blended with level `d2` by
    /// `frac` where `levels.1` is `Some((d2, frac))`) into `out`; returns the lanes (bit `k`
    /// for lane `k`) whose results are not the seamless filter's (their texels cross a face
    /// edge), or `None` (nothing written) where these kernels have no such form.
    #[inline(always)]
    fn cube_linear(
        _b: &BoundTexture<'_>,
        _face: usize,
        _levels: (u32, Option<(u32, &[f32; LANES])>),
        _st: (&[f32; LANES], &[f32; LANES]),
        _out: &mut impl Sink8,
    ) -> Option<u8> {
        None
    }
    /// The anisotropic eight-lane lookup ([`aniso_lanes`]; `iso` the lanes' isotropic levels
    /// of detail) into `out`. Out of line for the AVX2 kernels: one copy per kind of wrap
    /// serves every sink, where inlined it was one more copy of every level kernel per sink.
    #[inline(always)]
    fn aniso(
        b: &BoundTexture<'_>,
        fp: &Lanes8,
        iso: &[f32; LANES],
        unit_bias: f32,
        out: &mut [Vec4; LANES],
    ) -> Aniso {
        aniso_lanes::<Self>(b, fp, iso, unit_bias, out)
    }
}

/// The binding's scalar kernels only.
struct Plain;

impl Kernels for Plain {}

/// The AVX2 kernels with wraps of kind `W`. Only used in functions compiled for AVX2 and
/// FMA, chosen where the CPU has them ([`crate::cpu::simd`]).
#[cfg(target_arch = "x86_64")]
struct Avx2<W>(std::marker::PhantomData<W>);

#[cfg(target_arch = "x86_64")]
impl<W: Wrap8> Kernels for Avx2<W> {
    #[inline(always)]
    fn cube_footprints(c: &Cube8) -> ([usize; LANES], Lanes8) {
        // SAFETY: as in `level`.
        unsafe { cube_footprints8_avx2(c) }
    }
    #[inline(always)]
    fn max_lambda(lam: &[f32; LANES]) -> f32 {
        // In registers, from one load of the eight (just stored by the vectorised lambda
        // loop): the fold's eight scalar loads of them waited on store forwarding, and its
        // chain of eight maxima, each with its NaN test, on one another. NaN lanes become
        // -inf first, which the fold's `max` also leaves out; the maximum of the others does
        // not depend on the order (only a zero's sign could, and `lod::select` reads -0
        // as +0).
        use std::arch::x86_64::*;
        // SAFETY: as in `level`; the load reads the eight floats of `lam`.
        unsafe {
            let v = _mm256_loadu_ps(lam.as_ptr());
            let v = _mm256_blendv_ps(
                v,
                _mm256_set1_ps(f32::NEG_INFINITY),
                _mm256_cmp_ps::<_CMP_UNORD_Q>(v, v),
            );
            simd::max8(v)
        }
    }
    #[inline(always)]
    fn level(
        b: &BoundTexture<'_>,
        img: &Image,
        f: MagFilter,
        s: &[f32; LANES],
        t: &[f32; LANES],
        out: &mut impl Sink8,
    ) -> bool {
        // SAFETY: `Avx2` kernels run only inside functions compiled for AVX2 and FMA, which
        // are chosen only where the CPU has them.
        unsafe {
            let (sv, tv) = simd::load_st(s, t);
            if let Some(level) = simd::Level::<W>::new(img, b.wrap) {
                out.store_fixed(level.filter8(f, sv, tv));
            } else if let Some(level) = float8::Level::new(img, b.wrap, b.border) {
                out.store_float(level.filter8(f, sv, tv));
            } else {
                return false;
            }
        }
        true
    }
    #[inline(always)]
    fn two_levels(
        b: &BoundTexture<'_>,
        imgs: (&Image, &Image),
        f: MagFilter,
        (s, t): (&[f32; LANES], &[f32; LANES]),
        frac: &[f32; LANES],
        out: &mut impl Sink8,
    ) -> bool {
        // SAFETY: as in `level`.
        unsafe {
            let (sv, tv) = simd::load_st(s, t);
            let fr = simd::load_st(frac, frac).0;
            if let (Some(l1), Some(l2)) = (
                simd::Level::<W>::new(imgs.0, b.wrap),
                simd::Level::<W>::new(imgs.1, b.wrap),
            ) {
                let (lo, hi) = (l1.filter8(f, sv, tv), l2.filter8(f, sv, tv));
                out.store_fixed(simd::blend_levels(lo, hi, simd::weights8(fr)));
            } else if let (Some(l1), Some(l2)) = (
                float8::Level::new(imgs.0, b.wrap, b.border),
                float8::Level::new(imgs.1, b.wrap, b.border),
            ) {
                let (lo, hi) = (l1.filter8(f, sv, tv), l2.filter8(f, sv, tv));
                out.store_float(float8::blend_levels(lo, hi, fr));
            } else {
                return false;
            }
        }
        true
    }
    #[inline(always)]
    fn cube_linear(
        b: &BoundTexture<'_>,
        face: usize,
        (d, two): (u32, Option<(u32, &[f32; LANES])>),
        (s, t): (&[f32; LANES], &[f32; LANES]),
        out: &mut impl Sink8,
    ) -> Option<u8> {
        // The bordered faces where the cube map has them (no lane then crosses an edge),
        // else the face itself, whose edge lanes the caller filters one at a time.
        // (A function, not a closure: the closure was compiled out of line.)
        #[inline(always)]
        fn level<'a>(
            tex: &'a crate::texture::Texture,
            bordered: Option<&'a [Image]>,
            face: usize,
            d: u32,
        ) -> Option<float8::Level<'a>> {
            match bordered.and_then(|v| v.get(6 * d as usize + face)) {
                Some(img) => float8::Level::bordered(img),
                None => float8::Level::seamless(&tex.levels(face)[d as usize]),
            }
        }
        let tex = b.texture();
        let bordered = tex.derived_levels(filter::bordered_levels);
        let lo = level(tex, bordered, face, d)?;
        let hi = match two {
            Some((d2, frac)) => Some((level(tex, bordered, face, d2)?, frac)),
            None => None,
        };
        // SAFETY: as in `level`.
        unsafe {
            let (sv, tv) = simd::load_st(s, t);
            let (c, edges) = lo.cube_linear8(sv, tv);
            match hi {
                None => {
                    out.store_float(c);
                    Some(edges)
                }
                Some((hi, frac)) => {
                    let (c2, edges2) = hi.cube_linear8(sv, tv);
                    let fr = simd::load_st(frac, frac).0;
                    out.store_float(float8::blend_levels(c, c2, fr));
                    Some(edges | edges2)
                }
            }
        }
    }
    #[inline(always)]
    fn aniso(
        b: &BoundTexture<'_>,
        fp: &Lanes8,
        iso: &[f32; LANES],
        unit_bias: f32,
        out: &mut [Vec4; LANES],
    ) -> Aniso {
        // SAFETY: as in `level`.
        unsafe { aniso_avx2::<W>(b, fp, iso, unit_bias, out) }
    }
}

/// [`aniso_lanes`] compiled for AVX2 and FMA, out of line (see [`Kernels::aniso`]).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn aniso_avx2<W: Wrap8>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    iso: &[f32; LANES],
    unit_bias: f32,
    out: &mut [Vec4; LANES],
) -> Aniso {
    aniso_lanes::<Avx2<W>>(b, fp, iso, unit_bias, out)
}

impl BoundTexture<'_> {
    /// Whether the isotropic eight-lane path applies to a complete texture of this target
    /// (1D and 2D ones, or cube maps in `cube_eight`; anisotropic 1D and 2D lookups have
    /// their own eight-lane path, anisotropic cube lookups go lane by lane).
    fn lanes_ok(&self, cube: bool) -> bool {
        self.incomplete().is_none()
            && (self.texture().target() == Target::CubeMap) == cube
            && !self.anisotropic()
    }

    /// The filter of every lookup when the level of detail cannot change what is read: a
    /// minification filter without mipmaps reads the base level (section 8.14.3) with the
    /// filter that magnification uses too (NEAREST with NEAREST, LINEAR with LINEAR), so
    /// lambda need not be computed (the result of eqs. 8.8-8.10 would be thrown away).
    fn lod_free(&self) -> Option<MagFilter> {
        let st = self.state();
        (!st.min_filter.uses_mipmaps() && st.min_filter.texel_filter() == st.mag_filter)
            .then_some(st.mag_filter)
    }

    /// Whether both wrap modes are REPEAT on a power-of-two texture (so on every level of
    /// its chain), the case with its own AVX2 kernels.
    #[cfg(target_arch = "x86_64")]
    fn repeats(&self) -> bool {
        super::chain8::repeats(self.texture(), self.wrap)
    }

    /// Samples many footprints (the batch form of [`BoundTexture::sample`], with the same
    /// results bit for bit), eight at a time; on x86-64 with AVX2 and FMA compiled for them
    /// (chosen at run time).
    pub fn sample_many(&self, fps: &[Footprint], unit_bias: f32, out: &mut [Vec4]) {
        if self.incomplete().is_some() || self.texture().target() == Target::CubeMap {
            out.iter_mut().for_each(|o| *o = INCOMPLETE_COLOR);
            return;
        }
        // Eight at a time through the rasteriser's eight-lane lookup (a tiled texture's too),
        // results channel by channel (the same numbers as any sink), then as `Vec4`s: its
        // AVX2 forms are large, and an inlined copy of them here, then a form for `Vec4`
        // results, were a tenth of the crate's code.
        let eight = self.sample8::<Texels8>();
        let n = fps.len().min(out.len());
        let (f8s, f_rest) = fps[..n].as_chunks::<LANES>();
        let (o8s, o_rest) = out[..n].as_chunks_mut::<LANES>();
        for (f8, o8) in f8s.iter().zip(o8s.iter_mut()) {
            let mut c = Texels8::default();
            eight(self, &Lanes8::from_footprints(f8), unit_bias, &mut c);
            for (k, o) in o8.iter_mut().enumerate() {
                *o = lane(&c, k);
            }
        }
        for (fp, o) in f_rest.iter().zip(o_rest.iter_mut()) {
            *o = self.sample(fp, unit_bias);
        }
    }

    /// Samples every `(s, t)` of `st` with one pair of window-space derivatives shared by all
    /// (GLSL's `textureGrad` with the same gradients for every lookup: an affine warp of an
    /// image, a screen-aligned quad). The level of detail is computed once, so the results
    /// equal [`BoundTexture::sample`] at each footprint bit for bit at a fraction of the cost.
    /// Writes `min(st.len(), out.len())` results.
    ///
    /// ```
    /// use textura::glam::{Vec2, Vec4};
    /// use textura::sampler::SamplerState;
    /// use textura::texture::{procedural::Procedural, BaseFormat, Encoding, Texture};
    ///
    /// // An 8x8 checkerboard of 1-texel checks, mipmapped (GL's default min filter needs it).
    /// let img = Procedural::Checker { checks: 8, a: Vec4::ONE, b: Vec4::ZERO }.generate(8, 8)?;
    /// let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8)?;
    /// let bound = SamplerState::default().bind(&tex)?;
    /// // Two neighbouring texel centres, one texel per pixel: lambda = 0, magnification.
    /// let st = [Vec2::new(0.0625, 0.0625), Vec2::new(0.1875, 0.0625)];
    /// let mut out = [Vec4::ZERO; 2];
    /// bound.sample_grad(&st, Vec2::new(0.125, 0.0), Vec2::new(0.0, 0.125), 0.0, &mut out);
    /// assert_eq!((out[0], out[1]), (Vec4::ONE, Vec4::ZERO));
    /// # Ok::<(), textura::Error>(())
    /// ```
    pub fn sample_grad(
        &self,
        st: &[Vec2],
        d_dx: Vec2,
        d_dy: Vec2,
        unit_bias: f32,
        out: &mut [Vec4],
    ) {
        self.grad(st, d_dx, d_dy, unit_bias, Out::Rgba(out));
    }

    /// [`BoundTexture::sample_grad`] with each result stored as an RGBA8 texel (GL's unorm
    /// conversion, as a colour buffer stores it): a quarter of the memory traffic.
    pub fn sample_grad_rgba8(
        &self,
        st: &[Vec2],
        d_dx: Vec2,
        d_dy: Vec2,
        unit_bias: f32,
        out: &mut [[u8; 4]],
    ) {
        self.grad(st, d_dx, d_dy, unit_bias, Out::Rgba8(out));
    }

    fn grad(&self, st: &[Vec2], d_dx: Vec2, d_dy: Vec2, unit_bias: f32, out: Out<'_>) {
        let n = st.len().min(out.len());
        let (st, mut out) = (&st[..n], out.take(n));
        if self.incomplete().is_some() || self.texture().target() == Target::CubeMap {
            (0..n).for_each(|k| out.put(k, INCOMPLETE_COLOR));
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if self.lanes_ok(false)
            && self.texture().target() == Target::Texture2D
            && self.texture().tiling().is_none()
            && crate::cpu::simd()
        {
            let run = self.run_levels(d_dx, d_dy, unit_bias);
            // SAFETY: the CPU has the features the functions are compiled for.
            let done = unsafe {
                if self.repeats() {
                    simd::run::<RepeatPow2>(&run, self.wrap, st, out.reborrow())
                } else {
                    simd::run::<AnyWrap>(&run, self.wrap, st, out.reborrow())
                }
            };
            if done {
                return;
            }
        }
        for (k, p) in st.iter().enumerate() {
            let fp = Footprint { st: *p, d_dx, d_dy };
            out.put(k, self.sample(&fp, unit_bias));
        }
    }

    /// The level(s) and filter that one footprint's derivatives select (section 8.14.3).
    #[cfg(target_arch = "x86_64")]
    fn run_levels(&self, d_dx: Vec2, d_dy: Vec2, unit_bias: f32) -> RunLevels<'_> {
        let (_, lam) = self.lambda(0, d_dx, d_dy, unit_bias);
        let levels = self.texture().levels(0);
        let st = self.state();
        let min = st.min_filter;
        match lod::select(lam, min, self.base_level(), self.last_level()) {
            Levels::Magnify => RunLevels {
                lo: &levels[self.base_level() as usize],
                hi: None,
                filter: st.mag_filter,
            },
            Levels::One(d) => RunLevels {
                lo: &levels[d as usize],
                hi: None,
                filter: min.texel_filter(),
            },
            Levels::Two(d1, d2, f) => RunLevels {
                lo: &levels[d1 as usize],
                hi: Some((&levels[d2 as usize], f)),
                filter: min.texel_filter(),
            },
        }
    }

    /// The eight-lane lookup of this binding, compiled for AVX2 and FMA where the CPU has
    /// them: a rasteriser calls it once per eight fragments.
    pub(crate) fn sample8<O: Sink8>(&self) -> Sample8<O> {
        if self.texture().tiling().is_some() {
            return super::tiling::eight::<O>;
        }
        self.sample8_untiled()
    }

    /// Where this binding's fused lookup reads RGBA8 levels with REPEAT on powers of two
    /// through their quads (the commonest binding) and the CPU has AVX2: the general
    /// eight-lane lookup for the blocks [`BoundTexture::fused8`] leaves. An AVX2 rasteriser
    /// inlines `fused8` for such a binding (no call, no spilled state around one) and calls
    /// this for the rest.
    pub(crate) fn fused8_fallback<O: Sink8>(&self) -> Option<Sample8<O>> {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd()
            && self.texture().tiling().is_none()
            && self.chain8.as_ref().is_some_and(|c| c.has_quads())
        {
            // A chain with quads is one of REPEAT on powers of two (`Chain::new`).
            return Some(eight_avx2_entry::<O, RepeatPow2>);
        }
        None
    }

    /// The fused lookup of a binding [`BoundTexture::fused8_fallback`] answers for, into
    /// `out`, or `false` (nothing written) for a block it does not take whole: what the
    /// binding's [`BoundTexture::sample8`] computes, bit for bit.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(crate) unsafe fn fused8<O: Sink8>(&self, fp: &Lanes8, unit_bias: f32, out: &mut O) -> bool {
        match &self.chain8 {
            // SAFETY: AVX2 and FMA by the caller's guarantee.
            Some(c) => unsafe { c.lookup_quads(fp, unit_bias, out) },
            None => false,
        }
    }

    /// The eight-lane cube-map lookup of this binding ([`BoundTexture::sample_cube`] for each
    /// lane asked for), compiled for AVX2 and FMA where the CPU has them.
    pub(crate) fn sample_cube8<O: Sink8>(&self) -> SampleCube8<O> {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            return cube_eight_avx2_entry::<O>;
        }
        cube_eight_plain::<O>
    }

    /// [`BoundTexture::sample8`] reading the levels as GL does, whatever the texture's tiling
    /// (the lookups a tiled texture is made of).
    pub(super) fn sample8_untiled<O: Sink8>(&self) -> Sample8<O> {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            if self.chain8.is_some() {
                return chain8_avx2_entry::<O>;
            }
            return if self.repeats() {
                eight_avx2_entry::<O, RepeatPow2>
            } else {
                eight_avx2_entry::<O, AnyWrap>
            };
        }
        eight_plain::<O>
    }
}

/// The reference lookup of each of eight footprints: the cold case of the eight-lane paths,
/// kept out of line so that one copy serves them all.
#[cold]
#[inline(never)]
fn one_by_one(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32) -> [Vec4; LANES] {
    std::array::from_fn(|k| b.sample_untiled(&fp.footprint(k), unit_bias))
}

/// Eight lookups: all at once where the lanes share their levels, else one by one.
#[inline(always)]
fn eight<K: Kernels, O: Sink8>(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32, out: &mut O) {
    // A 1D texture reads s alone: t at the middle of its one row, no t-derivatives (what
    // `BoundTexture::planar` does to one footprint), then it is a 2D lookup like any other.
    let one_d;
    let fp = if b.texture().target() == Target::Texture1D {
        one_d = Lanes8 {
            t: [0.5; LANES],
            dt_dx: [0.0; LANES],
            dt_dy: [0.0; LANES],
            ..*fp
        };
        &one_d
    } else {
        fp
    };
    // Complete 1D and 2D textures, isotropic or not, go eight lanes at a time.
    if b.incomplete().is_none()
        && b.texture().target() != Target::CubeMap
        && lanes::<K, O>(b, fp, unit_bias, out)
    {
        return;
    }
    let c = one_by_one(b, fp, unit_bias);
    (0..LANES).for_each(|k| out.set_lane(k, c[k]));
}

/// The baseline eight-lane lookup: one non-generic body ([`eight_vec4`]), its `Vec4`s handed
/// to the sink (which is what the sinks' `set_lane` would have been given anyway).
fn eight_plain<O: Sink8>(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32, out: &mut O) {
    let c = eight_vec4(b, fp, unit_bias);
    (0..LANES).for_each(|k| out.set_lane(k, c[k]));
}

#[inline(never)]
fn eight_vec4(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32) -> [Vec4; LANES] {
    let mut c = [Vec4::ZERO; LANES];
    eight::<Plain, _>(b, fp, unit_bias, &mut c);
    c
}

#[cfg(target_arch = "x86_64")]
fn eight_avx2_entry<O: Sink8, W: Wrap8>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) {
    // SAFETY: `sample8` hands this function out only where `cpu::simd` found AVX2 and FMA.
    unsafe { eight_avx2::<O, W>(b, fp, unit_bias, out) }
}

/// The fused lookup's results into a sink.
#[cfg(target_arch = "x86_64")]
impl<O: Sink8> super::chain8::Store8 for O {
    #[inline(always)]
    unsafe fn fixed(&mut self, c: simd::Fixed8) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { self.store_fixed(c) }
    }
    #[inline(always)]
    unsafe fn float(&mut self, c: float8::Float8) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { self.store_float(c) }
    }
}

#[cfg(target_arch = "x86_64")]
fn chain8_avx2_entry<O: Sink8>(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32, out: &mut O) {
    // SAFETY: `sample8` hands this function out only where `cpu::simd` found AVX2 and FMA.
    unsafe { chain8_avx2::<O>(b, fp, unit_bias, out) }
}

/// The fused lookup of a binding with a [`super::chain8::Chain`], the general one
/// ([`eight_avx2`]) for the blocks it leaves.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chain8_avx2<O: Sink8>(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32, out: &mut O) {
    // SAFETY: AVX2 and FMA by the caller's guarantee.
    unsafe {
        // `sample8` hands this function out only for a binding with a chain.
        let Some(c) = &b.chain8 else {
            return eight_avx2::<O, AnyWrap>(b, fp, unit_bias, out);
        };
        if c.lookup(fp, unit_bias, out) {
            return;
        }
        if c.repeats {
            eight_avx2::<O, RepeatPow2>(b, fp, unit_bias, out);
        } else {
            eight_avx2::<O, AnyWrap>(b, fp, unit_bias, out);
        }
    }
}

/// [`eight`] compiled for AVX2 and FMA. Never inlined: its callers are small entries, and
/// inlined into [`chain8_avx2`] its stack frame would be set up for every block.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn eight_avx2<O: Sink8, W: Wrap8>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) {
    eight::<Avx2<W>, O>(b, fp, unit_bias, out);
}

/// Filters the same level for eight lanes: with `K`'s kernels where they apply, else lane by
/// lane with the binding's scalar kernels.
#[inline(always)]
fn level_lanes<K: Kernels, O: Sink8>(
    b: &BoundTexture<'_>,
    img: &Image,
    f: MagFilter,
    s: &[f32; LANES],
    t: &[f32; LANES],
    out: &mut O,
) {
    if K::level(b, img, f, s, t, out) {
        return;
    }
    let kernel = b.kernels[f as usize];
    for k in 0..LANES {
        out.set_lane(k, kernel(img, s[k], t[k], b.border).color());
    }
}

/// The isotropic level of detail of eight 2D footprints, each as [`BoundTexture::lambda`]
/// computes it (the same operations, so the same bits), in a loop the compiler vectorises;
/// or 0 in every lane when all eight are magnified (`lambda <= 0`, all that [`lod::select`]
/// then reads).
#[inline(always)]
pub(super) fn lambdas(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32) -> [f32; LANES] {
    lambdas_unless_magnified(b, fp, unit_bias).unwrap_or([0.0; LANES])
}

/// [`lambdas`], or `None` when all eight lanes are magnified (`lambda <= 0`).
#[inline(always)]
fn lambdas_unless_magnified(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
) -> Option<[f32; LANES]> {
    let st = b.state();
    let base_img = &b.texture().levels(0)[b.base_level() as usize];
    let (w, h) = (base_img.width() as f32, base_img.height() as f32);
    let bias = st.lod_bias + unit_bias;
    let mut r2 = [0f32; LANES];
    let mut magnified = true;
    for k in 0..LANES {
        r2[k] = lod::rho_sq(
            fp.ds_dx[k] * w,
            fp.dt_dx[k] * h,
            fp.ds_dy[k] * w,
            fp.dt_dy[k] * h,
        );
        magnified &= r2[k] <= 1.0;
    }
    // Without a bias, and with MIN_LOD <= 0, lambda <= 0 (magnification, all that is then
    // asked of it) exactly when rho <= 1: `fast_log2` is <= 0 exactly for arguments <= 1.
    // A block magnified whole (a texture drawn at or above its size) skips the logarithms.
    if magnified && bias == 0.0 && st.min_lod <= 0.0 {
        return None;
    }
    let mut lam = [0f32; LANES];
    for k in 0..LANES {
        lam[k] = lod::lambda_sq(r2[k], bias, st.min_lod, st.max_lod);
    }
    Some(lam)
}

/// Eight lookups at once; `false` if the lanes do not share their levels (the caller then
/// takes the one-at-a-time path). An anisotropic binding's lanes whose footprints are round
/// or magnified (a texture drawn face on) take the isotropic path, straight into `out`.
#[inline(always)]
fn lanes<K: Kernels, O: Sink8>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) -> bool {
    // (Never for an anisotropic binding: anisotropy needs a mipmapped min filter.)
    if let Some(f) = b.lod_free() {
        let base = &b.texture().levels(0)[b.base_level() as usize];
        level_lanes::<K, _>(b, base, f, &fp.s, &fp.t, out);
        return true;
    }
    let Some(lam) = lambdas_unless_magnified(b, fp, unit_bias) else {
        // Every lane magnified (a texture drawn above its size): the base level with the
        // mag filter (section 8.15), what the grouping below would find, without it.
        // Anisotropic probes apply to minification only.
        let base = &b.texture().levels(0)[b.base_level() as usize];
        level_lanes::<K, _>(b, base, b.state().mag_filter, &fp.s, &fp.t, out);
        return true;
    };
    if b.anisotropic() {
        let mut c = [Vec4::ZERO; LANES];
        match K::aniso(b, fp, &lam, unit_bias, &mut c) {
            Aniso::Probed => {
                (0..LANES).for_each(|k| out.set_lane(k, c[k]));
                return true;
            }
            Aniso::Isotropic => {}
            Aniso::Failed => return false,
        }
    }
    grouped::<K, O, false>(b, &[0; LANES], &lam, &fp.s, &fp.t, out)
}

/// Eight lookups at levels of detail `lam` and points `(s, t)` of faces `faces` (all 0 but
/// for a cube map), [`at_lambdas`] for each group of lanes that share their face and levels.
/// Usually all eight do. Where they do not (a block across lambda = 0, across a whole level
/// or across a cube's edge), each group is one eight-lane lookup with the other lanes given
/// a member's lambda (their results are dropped): the same numbers per lane. `false` (lanes
/// left to the caller's lane by lane path) past [`MAX_GROUPS`] groups.
#[inline(always)]
fn grouped<K: Kernels, O: Sink8, const CUBE: bool>(
    b: &BoundTexture<'_>,
    faces: &[usize; LANES],
    lam: &[f32; LANES],
    s: &[f32; LANES],
    t: &[f32; LANES],
    out: &mut O,
) -> bool {
    // The common case first, all eight lanes on one face and its levels, straight into
    // `out` (without the groups' spare sink, whose setting up was a tenth of a trilinear
    // lookup's own instructions).
    let one_face = faces.iter().all(|&f| f == faces[0]);
    if one_face && at_lambdas::<K, O, CUBE>(b, faces[0], lam, s, t, out) {
        return true;
    }
    // `todo` holds the lanes not yet written, `group` the lanes the next lookup writes.
    let (mut cur, mut todo, mut group) = (*lam, 0xffu8, 0u8);
    let mut spare: Option<O> = None;
    for _ in 0..=MAX_GROUPS {
        let whole = todo == 0xff;
        if group != 0 {
            let face = faces[group.trailing_zeros() as usize];
            let sink = if whole {
                &mut *out
            } else {
                spare.get_or_insert_with(O::default)
            };
            if at_lambdas::<K, O, CUBE>(b, face, &cur, s, t, sink) {
                if let (false, Some(from)) = (whole, &spare) {
                    out.take_lanes(from, group);
                }
                todo &= !group;
                if todo == 0 {
                    return true;
                }
            } else if group != 0xff {
                // A group shares its levels by construction; should one still fail (a NaN
                // lambda reads differently in `select` and in `at_lambdas`' tests), the
                // caller's lane by lane path writes every lane.
                return false;
            }
        }
        let lead = todo.trailing_zeros() as usize;
        let key = (faces[lead], level_key(b, lam[lead]));
        group = 0;
        for k in 0..LANES {
            let member = todo >> k & 1 == 1 && (faces[k], level_key(b, lam[k])) == key;
            group |= u8::from(member) << k;
            cur[k] = if member { lam[k] } else { lam[lead] };
        }
    }
    false
}

/// At most this many groups of lanes sharing their levels are looked up eight lanes at a
/// time ([`grouped`]); a block with more goes lane by lane.
const MAX_GROUPS: usize = 3;

/// What a lookup at level of detail `lambda` reads ([`reads`] of its levels).
#[inline(always)]
fn level_key(b: &BoundTexture<'_>, lambda: f32) -> (u32, u32, MagFilter) {
    let st = b.state();
    reads(
        b,
        lod::select(lambda, st.min_filter, b.base_level(), b.last_level()),
    )
}

/// Whether every lane's level of detail in `lam` reads the single level `key` (a [`reads`] of
/// `Magnify` or `One`): `level_key(b, l) == key` for the eight, as one branch-free loop per
/// kind of min filter over what [`lod::select`] computes (the same `base + lambda` and
/// rounding), which vectorises. (Eight calls of `select`, whose rounding a closure had left
/// as library calls, were half of a `*_MIPMAP_NEAREST` block's lookup.)
#[inline(always)]
fn lanes_read(b: &BoundTexture<'_>, lam: &[f32; LANES], key: (u32, u32, MagFilter)) -> bool {
    let st = b.state();
    let (base, q) = (b.base_level(), b.last_level());
    // What a magnified lane reads matches or not whatever its lambda; a minified lane reads
    // one level with the min filter's texel filter, or two.
    let mag = reads(b, Levels::Magnify) == key;
    let one = key.1 == u32::MAX && key.2 == st.min_filter.texel_filter();
    let mut same = true;
    match st.min_filter {
        MinFilter::Nearest | MinFilter::Linear => {
            let one = one && key.0 == base;
            for &l in lam {
                same &= if l <= 0.0 { mag } else { one };
            }
        }
        MinFilter::NearestMipmapNearest | MinFilter::LinearMipmapNearest => {
            // The lanes' answers combined with `&`, no branch (`nearest_mip_level` is a
            // select too), so that the loop is vector compares, a round and blends: with the
            // branches LLVM left it a lane at a time, a seventh of a minified block's
            // lookup. A NaN lambda is not magnified, and reads `q`.
            let d = key.0 as f32;
            for &l in lam {
                let dl = lod::nearest_mip_level(base as f32 + l, q);
                let magnified = l <= 0.0;
                same &= (magnified & mag) | (!magnified & one & (dl == d));
            }
        }
        MinFilter::NearestMipmapLinear | MinFilter::LinearMipmapLinear => {
            // One level only at or beyond the last.
            let (qf, one) = (q as f32, one && key.0 == q);
            for &l in lam {
                same &= if l <= 0.0 {
                    mag
                } else {
                    one & (base as f32 + l >= qf)
                };
            }
        }
    }
    same
}

/// What a lookup at `levels` reads, as [`at_lambdas`] and [`grouped`] tell lanes apart: one
/// level (second field `u32::MAX`) and the filter inside it, magnification and a single
/// minified level alike (a non-mipmapped LINEAR minifies with what LINEAR magnifies with), or
/// two levels to blend.
#[inline(always)]
fn reads(b: &BoundTexture<'_>, levels: Levels) -> (u32, u32, MagFilter) {
    let st = b.state();
    match levels {
        Levels::Magnify => (b.base_level(), u32::MAX, st.mag_filter),
        Levels::One(d) => (d, u32::MAX, st.min_filter.texel_filter()),
        Levels::Two(d1, d2, _) => (d1, d2, st.min_filter.texel_filter()),
    }
}

/// What [`aniso_lanes`] did with eight lookups.
pub(super) enum Aniso {
    /// Some lanes took probes; all eight results are in `out`.
    Probed,
    /// No lane takes probes: nothing written, the isotropic path is the lookup.
    Isotropic,
    /// A group's lanes did not share their levels (`out` partly written).
    Failed,
}

/// Eight anisotropic lookups at once (each the mean of its probes along its major axis, as
/// [`BoundTexture::sample`] takes them, or one isotropic lookup where the footprint is round
/// or magnified; a block with no probes at all is left to the isotropic path). Lanes are
/// grouped by their number of probes (at most three groups, which neighbouring pixels nearly
/// always make); each group's probes are eight-lane lookups, the other lanes standing in with
/// the group's first lane's footprint so that all eight share its levels. Inlined into
/// [`Kernels::aniso`], like every function between the AVX2 entry points and the kernels:
/// out of line without the entry's target features, its kernels' intrinsics would become
/// calls (20x slower, measured).
#[inline(always)]
fn aniso_lanes<K: Kernels>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    iso: &[f32; LANES],
    unit_bias: f32,
    out: &mut [Vec4; LANES],
) -> Aniso {
    const GROUPS: usize = 3;
    // Eight lanes' probe counts and levels at once (vectorised), where this was lane by lane
    // 3.5x the cost of a face-on quad's bilinear lookup.
    let p = b.anisotropy8(fp, iso, unit_bias);
    let (lam, n) = (&p.lambda, &p.probes);
    if n.iter().all(|&nk| nk == 0) {
        return Aniso::Isotropic;
    }
    let axis: [Vec2; LANES] = std::array::from_fn(|k| {
        if p.major_x[k] {
            Vec2::new(fp.ds_dx[k], fp.dt_dx[k])
        } else {
            Vec2::new(fp.ds_dy[k], fp.dt_dy[k])
        }
    });
    let mut groups = [0u32; GROUPS];
    let mut count = 0;
    for &nk in n {
        if !groups[..count].contains(&nk) {
            if count == GROUPS {
                return Aniso::Failed;
            }
            groups[count] = nk;
            count += 1;
        }
    }
    for &g in &groups[..count] {
        let rep = n.iter().position(|&x| x == g).unwrap_or(0);
        let pick = |k: usize| if n[k] == g { k } else { rep };
        let glam: [f32; LANES] = std::array::from_fn(|k| lam[pick(k)]);
        let (s0, t0): ([f32; LANES], [f32; LANES]) = (
            std::array::from_fn(|k| fp.s[pick(k)]),
            std::array::from_fn(|k| fp.t[pick(k)]),
        );
        if g == 0 {
            let mut c = [Vec4::ZERO; LANES];
            if !at_lambdas::<K, _, false>(b, 0, &glam, &s0, &t0, &mut c) {
                return Aniso::Failed;
            }
            for k in (0..LANES).filter(|&k| n[k] == g) {
                out[k] = c[k];
            }
            continue;
        }
        let nf = g as f32;
        let mut acc = [Vec4::ZERO; LANES];
        for i in 1..=g {
            let off = i as f32 / (nf + 1.0) - 0.5;
            let mut s = [0f32; LANES];
            let mut t = [0f32; LANES];
            for k in 0..LANES {
                // `st + axis * off`, as the reference lookup computes it.
                let p = Vec2::new(s0[k], t0[k]) + axis[pick(k)] * off;
                (s[k], t[k]) = (p.x, p.y);
            }
            let mut c = [Vec4::ZERO; LANES];
            if !at_lambdas::<K, _, false>(b, 0, &glam, &s, &t, &mut c) {
                return Aniso::Failed;
            }
            for k in 0..LANES {
                acc[k] += c[k];
            }
        }
        for k in (0..LANES).filter(|&k| n[k] == g) {
            out[k] = acc[k] / nf;
        }
    }
    Aniso::Probed
}

/// Eight lookups at levels of detail `lam` and points `(s, t)` of face `face` (0 but for a
/// cube map, whose seamless LINEAR reads across the face's edges: `CUBE`, false for 1D and
/// 2D lookups, which then carry no copy of the seamless kernels); `false` if the lanes do not
/// share their levels.
#[inline(always)]
fn at_lambdas<K: Kernels, O: Sink8, const CUBE: bool>(
    b: &BoundTexture<'_>,
    face: usize,
    lam: &[f32; LANES],
    s: &[f32; LANES],
    t: &[f32; LANES],
    out: &mut O,
) -> bool {
    let st = b.state();
    let levels = b.texture().levels(face);
    let base = b.base_level();
    // The lanes' levels are told by the largest lambda's (with magnified lanes joining a
    // blend of the base level, below).
    let top = K::max_lambda(lam);
    let first = lod::select(top, st.min_filter, base, b.last_level());
    match first {
        Levels::Magnify | Levels::One(_) => {
            // Magnification is `lambda <= 0` (8.15); other single levels ask `select`.
            // What a single level reads: the level and the filter inside it. Magnification
            // and minification by a non-mipmapped filter can read the same (LINEAR on the base
            // level both): lanes on either side of lambda = 0 then filter alike.
            let key = reads(b, first);
            let (d, f) = (key.0, key.2);
            if !lanes_read(b, lam, key) {
                return false;
            }
            if CUBE && b.seamless() && f == MagFilter::Linear {
                cube_lanes::<K, _>(b, face, (d, None), (s, t), out);
            } else {
                level_lanes::<K, _>(b, &levels[d as usize], f, s, t, out);
            }
            true
        }
        Levels::Two(d1, d2, _) => {
            // `select` gives lane k the same pair exactly when lambda > 0, base + lambda < q
            // and floor(base + lambda) = d1; its weight is then fract(lambda). The test is
            // branch-free so the eight lanes vectorise.
            //
            // A magnified lane whose mag filter is the one the levels use inside each (LINEAR
            // with LINEAR_MIPMAP_LINEAR, NEAREST with NEAREST_MIPMAP_LINEAR) reads what the
            // blend of the base level and the next with weight 0 gives: the base level's texel
            // bit for bit, as both blends (`Filtered::blend`, fixed point and float) return
            // their first level at weight 0 for finite non-negative texels (RGBA8 and sRGB
            // levels; a float level may hold an infinity). So a block across lambda = 0 (every
            // block of a texture drawn near its own size) is one lookup.
            let (lo, q) = (d1 as f32, b.last_level() as f32);
            let joins = !CUBE
                && d1 == base
                && st.mag_filter == st.min_filter.texel_filter()
                && b.texture().encoding() != Encoding::Float32;
            let mut frac = [0f32; LANES];
            let mut same = true;
            for k in 0..LANES {
                let bl = base as f32 + lam[k];
                let magnified = lam[k] <= 0.0;
                same &= ((lam[k] > 0.0) & (bl < q) & (bl >= lo) & (bl < lo + 1.0))
                    | (joins & magnified);
                frac[k] = if magnified { 0.0 } else { lam[k].fract() };
            }
            if !same {
                return false;
            }
            let f = st.min_filter.texel_filter();
            if CUBE && b.seamless() && f == MagFilter::Linear {
                cube_lanes::<K, _>(b, face, (d1, Some((d2, &frac))), (s, t), out);
                return true;
            }
            let (img1, img2) = (&levels[d1 as usize], &levels[d2 as usize]);
            if K::two_levels(b, (img1, img2), f, (s, t), &frac, out) {
                return true;
            }
            // Levels without an eight-lane form take the scalar kernels and blend.
            let kernel = b.kernels[f as usize];
            for k in 0..LANES {
                let lo = kernel(img1, s[k], t[k], b.border);
                let hi = kernel(img2, s[k], t[k], b.border);
                out.set_lane(k, Filtered::blend(lo, hi, frac[k]));
            }
            true
        }
    }
}

/// Seamless LINEAR on face `face` of level `d` (blended with a second level where `two`
/// says), eight lanes: by `K`'s kernels where the lanes' texels lie inside the face, the
/// scalar seamless filter (`filter::cube_linear`, which reads across face edges) for the
/// lanes whose texels do not and for all lanes where `K` has no kernel.
#[inline(always)]
fn cube_lanes<K: Kernels, O: Sink8>(
    b: &BoundTexture<'_>,
    face: usize,
    (d, two): (u32, Option<(u32, &[f32; LANES])>),
    (s, t): (&[f32; LANES], &[f32; LANES]),
    out: &mut O,
) {
    let mut redo = K::cube_linear(b, face, (d, two), (s, t), out).unwrap_or(0xff);
    while redo != 0 {
        let k = redo.trailing_zeros() as usize;
        redo &= redo - 1;
        out.set_lane(
            k,
            cube_lane(b, face, (d, two.map(|(d2, f)| (d2, f[k]))), s[k], t[k]),
        );
    }
}

/// One lane of [`cube_lanes`] by the reference lookup's level filter and blend; out of line
/// (the lanes at face edges are few).
#[cold]
#[inline(never)]
fn cube_lane(
    b: &BoundTexture<'_>,
    face: usize,
    (d, two): (u32, Option<(u32, f32)>),
    s: f32,
    t: f32,
) -> Vec4 {
    let st = Vec2::new(s, t);
    let lo = b.filter_level(face, d, MagFilter::Linear, st, &mut NoTrace);
    match two {
        None => lo.color(),
        Some((d2, f)) => {
            let hi = b.filter_level(face, d2, MagFilter::Linear, st, &mut NoTrace);
            Filtered::blend(lo, hi, f)
        }
    }
}

/// Eight cube-map lookups: where the lanes asked for select one face and share its levels
/// (isotropic filtering), at once as eight 2D lookups on that face; else lane by lane.
#[inline(always)]
fn cube_eight<K: Kernels, O: Sink8>(b: &BoundTexture<'_>, c: &Cube8, unit_bias: f32, out: &mut O) {
    if c.bits == 0 {
        return;
    }
    // Lanes not asked for stand in with the first lane asked for.
    let (faces, fp) = K::cube_footprints(c);
    // The faces of a complete cube map are squares of one size, so the level of detail is
    // the same whichever face it is computed on.
    if b.lanes_ok(true) {
        let lam = lambdas(b, &fp, unit_bias);
        if grouped::<K, _, true>(b, &faces, &lam, &fp.s, &fp.t, out) {
            return;
        }
    }
    let mut m = c.bits;
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let (r, dr_dx, dr_dy) = c.lane(k);
        out.set_lane(k, b.sample_cube(r, dr_dx, dr_dy, unit_bias));
    }
}

fn cube_eight_plain<O: Sink8>(b: &BoundTexture<'_>, c: &Cube8, unit_bias: f32, out: &mut O) {
    cube_eight::<Plain, O>(b, c, unit_bias, out);
}

#[cfg(target_arch = "x86_64")]
fn cube_eight_avx2_entry<O: Sink8>(b: &BoundTexture<'_>, c: &Cube8, unit_bias: f32, out: &mut O) {
    // SAFETY: `sample_cube8` hands this function out only where `cpu::simd` found AVX2 and FMA.
    unsafe { cube_eight_avx2(b, c, unit_bias, out) }
}

/// [`cube_eight`] compiled for AVX2 and FMA (every wrap as data: a cube face wraps as
/// CLAMP_TO_EDGE when seamless, else as its sampler says).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn cube_eight_avx2<O: Sink8>(b: &BoundTexture<'_>, c: &Cube8, unit_bias: f32, out: &mut O) {
    cube_eight::<Avx2<AnyWrap>, O>(b, c, unit_bias, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::{MinFilter, SamplerState, Wrap};
    use crate::texture::{procedural::Procedural, BaseFormat, Encoding, Texture};

    #[test]
    fn one_d_textures_go_eight_lanes_at_a_time_with_the_same_results() {
        let row = Procedural::Random { seed: 3 }.generate(64, 1).unwrap();
        let levels = crate::texture::mipmap::generate(row, Encoding::Unorm8);
        let tex = Texture::new_1d(levels, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
        for aniso in [1.0, 8.0] {
            let state = SamplerState {
                min_filter: MinFilter::LinearMipmapLinear,
                max_anisotropy: aniso,
                ..SamplerState::default()
            };
            let b = state.bind(&tex).unwrap();
            for ds in [0.001f32, 0.05, 0.3] {
                // t and its derivatives are ignored: wild values must not matter.
                let fp = Lanes8 {
                    s: std::array::from_fn(|k| 0.13 * k as f32 - 0.2),
                    t: std::array::from_fn(|k| 7.0 * k as f32),
                    ds_dx: [ds; 8],
                    dt_dx: [3.0; 8],
                    ds_dy: [ds * 0.01; 8],
                    dt_dy: [-2.0; 8],
                };
                let mut out = Texels8::default();
                b.sample8::<Texels8>()(&b, &fp, 0.0, &mut out);
                for k in 0..8 {
                    let one = b.sample(&fp.footprint(k), 0.0);
                    let lane = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                    assert_eq!(lane, one, "aniso {aniso} ds {ds} lane {k}");
                }
            }
        }
    }

    #[test]
    fn a_1d_texture_reads_what_its_row_clamped_in_t_reads() {
        // A 1D texture has no t: its binding wraps t by REPEAT (so a power-of-two width
        // takes the REPEAT kernels), which on one row must read exactly what GL's picture
        // of it, the row as a 2D texture clamped to its edge in t, reads.
        use crate::sampler::{MagFilter, Wrap};
        for width in [64u32, 48] {
            let row = Procedural::Random { seed: 5 }.generate(width, 1).unwrap();
            let levels = crate::texture::mipmap::generate(row, Encoding::Unorm8);
            let one_d = Texture::new_1d(levels.clone(), BaseFormat::Rgba, Encoding::Unorm8);
            let two_d = Texture::new_2d(levels, BaseFormat::Rgba, Encoding::Unorm8);
            let (one_d, two_d) = (one_d.unwrap(), two_d.unwrap());
            for (min_filter, mag_filter) in [
                (MinFilter::Nearest, MagFilter::Nearest),
                (MinFilter::LinearMipmapLinear, MagFilter::Linear),
                (MinFilter::NearestMipmapLinear, MagFilter::Linear),
            ] {
                for wrap_s in [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge] {
                    let state = SamplerState {
                        min_filter,
                        mag_filter,
                        wrap_s,
                        wrap_t: Wrap::ClampToEdge,
                        ..SamplerState::default()
                    };
                    let (b1, b2) = (state.bind(&one_d).unwrap(), state.bind(&two_d).unwrap());
                    for ds in [0.002f32, 0.04, 0.3] {
                        let fp = Lanes8 {
                            s: std::array::from_fn(|k| 0.37 * k as f32 - 1.1),
                            t: [0.5; 8],
                            ds_dx: [ds; 8],
                            dt_dx: [0.0; 8],
                            ds_dy: [ds * 0.3; 8],
                            dt_dy: [0.0; 8],
                        };
                        let (mut o1, mut o2) = (Texels8::default(), Texels8::default());
                        b1.sample8::<Texels8>()(&b1, &fp, 0.0, &mut o1);
                        b2.sample8::<Texels8>()(&b2, &fp, 0.0, &mut o2);
                        assert_eq!(o1, o2, "width {width} {min_filter:?} {wrap_s:?} ds {ds}");
                        for k in 0..8 {
                            let one = b1.sample(&fp.footprint(k), 0.0);
                            assert_eq!(one, b2.sample(&fp.footprint(k), 0.0));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_avx2_largest_lambda_is_the_fold_of_max() {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            let specials = [
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                -0.0,
                0.0,
                1.5,
                -3.25,
            ];
            let mut next = crate::sampler::xorshift(0x1a_2b);
            for case in 0..4000 {
                let lam: [f32; LANES] = std::array::from_fn(|_| {
                    let r = next();
                    if r.is_multiple_of(4) {
                        specials[(r >> 8) as usize % specials.len()]
                    } else {
                        (r >> 8) as f32 / (1u32 << 20) as f32 - 6.0
                    }
                });
                let avx2 = <Avx2<RepeatPow2> as Kernels>::max_lambda(&lam);
                assert_eq!(avx2, Plain::max_lambda(&lam), "case {case}: {lam:?}");
            }
            let nan = [f32::NAN; LANES];
            assert_eq!(
                <Avx2<RepeatPow2> as Kernels>::max_lambda(&nan),
                f32::NEG_INFINITY
            );
        }
    }

    #[test]
    fn eight_cube_lanes_equal_one_at_a_time() {
        // `sample_cube8` (what the rasteriser's blocks call) against `sample_cube` in each
        // lane asked for: blocks of neighbouring directions on one face (the eight-lane
        // path), at face edges and corners (lanes patched by the scalar seamless filter),
        // straddling faces, and scattered; seamless or not, every filter, three encodings,
        // anisotropy (lane by lane); the baseline form too. Seamless LINEAR twice: on the
        // bordered faces, and on the faces themselves with the edge lanes patched
        // (`NO_BORDERED_FACES`).
        use glam::Vec3;
        let mut next = crate::sampler::xorshift(0x51f1_5eed);
        let mut rnd = move || (next() % 1_000_000) as f32 / 500_000.0 - 1.0;
        let encodings = [Encoding::Unorm8, Encoding::Srgb8, Encoding::Float32];
        for (enc, bordered) in encodings.into_iter().flat_map(|e| [(e, true), (e, false)]) {
            super::filter::NO_BORDERED_FACES.set(!bordered);
            let faces: [Vec<crate::texture::Image>; 6] = std::array::from_fn(|f| {
                let img = Procedural::Random {
                    seed: 11 + f as u32,
                }
                .generate(16, 16)
                .unwrap();
                crate::texture::mipmap::generate(img, enc)
            });
            let tex = Texture::new_cube(faces, BaseFormat::Rgba, enc).unwrap();
            for (min, mag, seamless, aniso) in [
                (MinFilter::LinearMipmapLinear, MagFilter::Linear, true, 1.0),
                (MinFilter::Linear, MagFilter::Linear, true, 1.0),
                (
                    MinFilter::NearestMipmapNearest,
                    MagFilter::Nearest,
                    true,
                    1.0,
                ),
                (
                    MinFilter::LinearMipmapNearest,
                    MagFilter::Linear,
                    false,
                    1.0,
                ),
                (MinFilter::LinearMipmapLinear, MagFilter::Linear, true, 4.0),
            ] {
                let state = SamplerState {
                    min_filter: min,
                    mag_filter: mag,
                    cube_seamless: seamless,
                    max_anisotropy: aniso,
                    ..SamplerState::default()
                };
                let b = state.bind(&tex).unwrap();
                let forms: [(SampleCube8, SampleCube8<Rgba8Pairs>); 2] = [
                    (b.sample_cube8(), b.sample_cube8()),
                    (cube_eight_plain, cube_eight_plain),
                ];
                for round in 0..400 {
                    // A centre direction, near +z's edge towards +x in the first rounds.
                    let centre = if round < 100 {
                        Vec3::new(0.97 + 0.06 * rnd().abs(), 0.9 * rnd(), 1.0)
                    } else {
                        Vec3::new(rnd(), rnd(), rnd())
                    };
                    let spread = [0.0005, 0.01, 0.2][round % 3];
                    let scale = [0.0002, 0.02, 0.3][(round / 3) % 3];
                    let mut c = Cube8 {
                        bits: if round % 5 == 4 { 0b1011_0110 } else { 0xff },
                        ..Cube8::default()
                    };
                    for k in 0..LANES {
                        let o = Vec3::new((k % 4) as f32, (k / 4) as f32, 0.0) * spread;
                        let dx = Vec3::new(scale, 0.1 * scale * rnd(), 0.0);
                        let dy = Vec3::new(0.0, scale, 0.2 * scale * rnd());
                        c.set_lane(k, centre + o, dx, dy);
                    }
                    // Asked lanes with no direction: `select`'s +x stand-in.
                    if round % 7 == 6 {
                        let (_, dx, dy) = c.lane(1);
                        c.set_lane(1, Vec3::new(f32::NAN, 1.0, 0.0), dx, dy);
                        let (_, dx, dy) = c.lane(2);
                        c.set_lane(2, Vec3::ZERO, dx, dy);
                    }
                    // A lane not asked for may hold anything.
                    if c.bits != 0xff {
                        let (_, dx, dy) = c.lane(0);
                        c.set_lane(0, Vec3::ZERO, dx, dy);
                        let (r, _, dy) = c.lane(3);
                        c.set_lane(3, r, Vec3::splat(f32::NAN), dy);
                    }
                    for (form, (sample, sample_rgba8)) in forms.iter().enumerate() {
                        let mut out = Texels8::default();
                        sample(&b, &c, 0.25, &mut out);
                        let mut px = Rgba8Pairs::default();
                        sample_rgba8(&b, &c, 0.25, &mut px);
                        for k in (0..LANES).filter(|&k| c.bits >> k & 1 == 1) {
                            let (r, dr_dx, dr_dy) = c.lane(k);
                            let one = b.sample_cube(r, dr_dx, dr_dy, 0.25);
                            let lane = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                            let at = format!(
                                "{enc:?} (bordered {bordered}) {min:?} {mag:?} seamless {seamless} x{aniso} round {round} lane {k} form {form}"
                            );
                            assert_eq!(lane, one, "{at}");
                            // The RGBA8 sink (the direct path's): GL's unorm conversion.
                            assert_eq!(px.0[PAIR_ORDER[k]], to_unorm8x4(one), "{at}, RGBA8");
                        }
                    }
                }
            }
            // The seamless lookups made the bordered faces (or, told not to, none).
            assert_eq!(
                tex.derived_levels(|_| None).is_some(),
                bordered && crate::cpu::simd()
            );
        }
        super::filter::NO_BORDERED_FACES.set(false);
    }

    #[test]
    fn lanes_read_is_every_lanes_level_key() {
        // The branch-free test of "all eight lanes read this single level" against
        // `level_key` (`select`'s levels) lane by lane: every min and mag filter, base levels
        // 0 and 2 (last levels 6 and 4), lambdas on and beside each rounding edge
        // (`base + lambda + 1/2` an integer, `base + lambda` the last level), zero, signed
        // zeros, NaN and infinities, mixed in blocks.
        let img = Procedural::Random { seed: 5 }.generate(64, 64).unwrap();
        let mut tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
        let mut edges = vec![0.0f32, -0.0, 1e-7, -1e-7, f32::NAN, f32::INFINITY];
        edges.push(f32::NEG_INFINITY);
        for i in 0..16 {
            let x = 0.5 * i as f32 - 2.0;
            edges.extend([x, x.next_up(), x.next_down()]);
        }
        let mut next = crate::sampler::xorshift(0x1a4b_da55);
        let mut checked = [0usize; 2];
        for base in [0u32, 2] {
            tex.set_level_range(base, 1000);
            for min in [
                MinFilter::Nearest,
                MinFilter::Linear,
                MinFilter::NearestMipmapNearest,
                MinFilter::LinearMipmapNearest,
                MinFilter::NearestMipmapLinear,
                MinFilter::LinearMipmapLinear,
            ] {
                for mag in [MagFilter::Nearest, MagFilter::Linear] {
                    let state = SamplerState {
                        min_filter: min,
                        mag_filter: mag,
                        ..SamplerState::default()
                    };
                    let b = state.bind(&tex).unwrap();
                    for round in 0..3000 {
                        // Blocks of one value, of two neighbouring values, and of any.
                        let pick = |r: u32| edges[r as usize % edges.len()];
                        let (a, c) = (pick(next()), pick(next()));
                        let lam: [f32; LANES] = std::array::from_fn(|_| match round % 3 {
                            0 => a,
                            1 if next().is_multiple_of(2) => a,
                            1 => c,
                            _ => pick(next()),
                        });
                        for lead in [0, 3] {
                            let key = level_key(&b, lam[lead]);
                            if key.1 != u32::MAX {
                                continue;
                            }
                            let want = lam.iter().all(|&l| level_key(&b, l) == key);
                            assert_eq!(
                                lanes_read(&b, &lam, key),
                                want,
                                "base {base} {min:?} {mag:?} lambdas {lam:?} key {key:?}"
                            );
                            checked[usize::from(want)] += 1;
                        }
                    }
                }
            }
        }
        // Both answers were asked for, many times.
        assert!(checked.iter().all(|&n| n > 2000), "{checked:?}");
    }

    #[test]
    fn eight_lanes_equal_one_at_a_time() {
        // What the rasteriser's blocks call (`sample8`, results channel by channel) against
        // `sample` at each footprint: lanes sharing a level pair (the AVX2 path), lanes on
        // different levels and magnified lanes (the one-at-a-time fallback), for modes with
        // and without an eight-lane kernel, sizes a power of two or not, each kind of AVX2
        // wrap, the float kernels (sRGB and float texels, border modes, legacy CLAMP);
        // and the baseline form, whatever this CPU has. sRGB twice: read through the
        // decoded copy, and through the decode table (`NO_DECODED_COPY`).
        let encodings = [
            (Encoding::Unorm8, true),
            (Encoding::Srgb8, true),
            (Encoding::Srgb8, false),
            (Encoding::Float32, true),
        ];
        for ((w, h), (enc, copy)) in [(64u32, 32u32), (24, 20)]
            .into_iter()
            .flat_map(|d| encodings.map(|e| (d, e)))
        {
            crate::texture::image::NO_DECODED_COPY.set(!copy);
            let img = Procedural::Random { seed: 7 }.generate(w, h).unwrap();
            let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, enc).unwrap();
            let wraps = [
                (Wrap::Repeat, Wrap::Repeat),
                (Wrap::ClampToEdge, Wrap::ClampToEdge),
                (Wrap::ClampToBorder, Wrap::ClampToBorder),
                (Wrap::MirroredRepeat, Wrap::MirrorClampToEdge),
                (Wrap::Repeat, Wrap::ClampToEdge),
                (Wrap::MirroredRepeat, Wrap::MirroredRepeat),
                (Wrap::Clamp, Wrap::Clamp),
                (Wrap::ClampToBorder, Wrap::Repeat),
                (Wrap::Clamp, Wrap::MirroredRepeat),
            ];
            for (ws, wt) in wraps {
                for (min, mag, aniso) in [
                    (MinFilter::LinearMipmapLinear, MagFilter::Linear, 1.0),
                    (MinFilter::NearestMipmapNearest, MagFilter::Nearest, 1.0),
                    (MinFilter::LinearMipmapLinear, MagFilter::Linear, 4.0),
                    (MinFilter::NearestMipmapLinear, MagFilter::Linear, 16.0),
                    (MinFilter::LinearMipmapLinear, MagFilter::Nearest, 2.0),
                ] {
                    let state = SamplerState {
                        wrap_s: ws,
                        wrap_t: wt,
                        min_filter: min,
                        mag_filter: mag,
                        max_anisotropy: aniso,
                        border_color: Vec4::new(0.25, 0.5, 0.75, 1.0),
                        ..SamplerState::default()
                    };
                    let b = state.bind(&tex).unwrap();
                    let forms: [(Sample8<Texels8>, Sample8<Rgba8Pairs>); 2] = [
                        (b.sample8::<Texels8>(), b.sample8::<Rgba8Pairs>()),
                        (eight_plain::<Texels8>, eight_plain::<Rgba8Pairs>),
                    ];
                    // Spread -1 is anisotropic: long in x, short in y, the same number of
                    // probes in every lane; -2 magnifies every lane; -3 mixes lanes 0-3,
                    // anisotropic, with lanes 4-7, round (one probe: the isotropic lookup) at
                    // slightly different levels of detail.
                    // -5 and -6 put every lane of the block beside the image: past both
                    // edges (the border colour only, or one clamped texel), past one.
                    for spread in [0.0f32, 0.3, 4.0, -1.0, -2.0, -3.0, -4.0, -5.0, -6.0] {
                        // -4: coordinates NaN and infinite in some lanes.
                        let odd = spread == -4.0;
                        let beside = (spread == -5.0 || spread == -6.0).then_some(spread == -5.0);
                        let aniso_fp = spread == -1.0;
                        let mixed = spread == -3.0;
                        let round = |k: usize| mixed && k >= 4;
                        let scale = if spread == -2.0 { 0.01 } else { 1.0 };
                        let spread = spread.max(0.0);
                        let odd_s = [
                            f32::NAN,
                            0.3,
                            f32::INFINITY,
                            0.7,
                            f32::NEG_INFINITY,
                            -0.0,
                            1.0,
                            1e30,
                        ];
                        let odd_t = [
                            0.2,
                            f32::NAN,
                            0.5,
                            f32::NEG_INFINITY,
                            0.0,
                            f32::INFINITY,
                            -1e30,
                            0.9,
                        ];
                        let fp = Lanes8 {
                            s: std::array::from_fn(|k| {
                                if odd {
                                    odd_s[k]
                                } else if beside.is_some() {
                                    -0.6 - 0.01 * k as f32
                                } else {
                                    0.1 + 0.37 * k as f32 - 0.5
                                }
                            }),
                            t: std::array::from_fn(|k| {
                                if odd {
                                    odd_t[k]
                                } else if let Some(both) = beside {
                                    if both {
                                        1.7 + 0.02 * k as f32
                                    } else {
                                        0.3 + 0.02 * k as f32
                                    }
                                } else {
                                    0.9 - 0.21 * k as f32
                                }
                            }),
                            ds_dx: std::array::from_fn(|k| {
                                if round(k) {
                                    0.03 + 0.001 * k as f32
                                } else if aniso_fp || mixed {
                                    0.2 + 0.001 * k as f32
                                } else {
                                    0.03 * scale * (1.0 + spread * k as f32)
                                }
                            }),
                            dt_dx: std::array::from_fn(
                                |k| if round(k) { 0.0 } else { 0.01 * scale },
                            ),
                            ds_dy: std::array::from_fn(
                                |k| if round(k) { 0.0 } else { -0.004 * scale },
                            ),
                            dt_dy: std::array::from_fn(|k| {
                                if round(k) {
                                    // The same length in texels as along x.
                                    (0.03 + 0.001 * k as f32) * w as f32 / h as f32
                                } else {
                                    scale * (0.02 + spread * 0.001 * k as f32)
                                }
                            }),
                        };
                        // A unit bias, and none (a block magnified whole then skips the
                        // levels' grouping).
                        for (form, bias) in [(0, 0.5), (1, 0.5), (0, 0.0), (1, 0.0)] {
                            let (sample8, sample8_rgba8) = forms[form];
                            let mut out = Texels8::default();
                            sample8(&b, &fp, bias, &mut out);
                            let mut px = Rgba8Pairs::default();
                            sample8_rgba8(&b, &fp, bias, &mut px);
                            for k in 0..8 {
                                let one = b.sample(&fp.footprint(k), bias);
                                let lane = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                                let at = format!(
                                    "{w}x{h} {enc:?} (copy {copy}) {ws:?}/{wt:?} {min:?} x{aniso} spread {spread} scale {scale} lane {k} form {form} bias {bias}"
                                );
                                assert_eq!(lane, one, "{at}");
                                // The RGBA8 sink: GL's unorm conversion of the same colour.
                                assert_eq!(px.0[PAIR_ORDER[k]], to_unorm8x4(one), "{at}, RGBA8");
                            }
                        }
                    }
                }
            }
        }
        crate::texture::image::NO_DECODED_COPY.set(false);
    }
}
