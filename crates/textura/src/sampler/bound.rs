//! A sampler bound to a texture: the per-lookup algorithm of section 8.14.

use std::marker::PhantomData;

use glam::{Vec2, Vec3, Vec4};

use super::batch::{Lanes8, Out, RunLevels, Sink8, Texels8};
use super::explain::{Explanation, Recorder};
use super::filter::{self, Filtered, Kernel, NoTrace, Trace};
use super::lod::{self, Levels};
use super::wrap::{with_wrap, WrapMode};
use super::{Footprint, MagFilter, SamplerState, Wrap, MAX_TEXTURE_MAX_ANISOTROPY};
use crate::texture::cube::select as select_face;
use crate::texture::{Image, Incomplete, Target, Texture};

/// What GL returns from an incomplete texture (section 8.17.2, for shaders).
pub const INCOMPLETE_COLOR: Vec4 = Vec4::new(0.0, 0.0, 0.0, 1.0);

/// What a lookup reports beyond the texels (the level of detail and the levels used); the
/// sampling path's [`NoTrace`] ignores it all.
pub(crate) trait Observer: Trace + Sized {
    #[inline(always)]
    fn lod(&mut self, _rho: f32, _lambda: f32, _probes: u32) {}
    #[inline(always)]
    fn level(&mut self, _face: usize, _level: u32, _weight: f32, _magnified: bool) {}
    /// Filters one level with the bound kernel (or, when tracing, its traced twin).
    fn filter2d(
        &mut self,
        b: &BoundTexture<'_>,
        filter: MagFilter,
        img: &Image,
        s: f32,
        t: f32,
    ) -> Filtered;
}

impl Observer for NoTrace {
    #[inline(always)]
    fn filter2d(
        &mut self,
        b: &BoundTexture<'_>,
        filter: MagFilter,
        img: &Image,
        s: f32,
        t: f32,
    ) -> Filtered {
        (b.kernels[filter as usize])(img, s, t, b.border)
    }
}

/// A [`SamplerState`] paired with a [`Texture`] (GL's texture unit binding): completeness is
/// known, the border colour is in the texture's format and the kernels are chosen.
#[derive(Clone)]
pub struct BoundTexture<'a> {
    state: SamplerState,
    texture: &'a Texture,
    incomplete: Option<Incomplete>,
    pub(crate) border: Vec4,
    /// The kernels for NEAREST and LINEAR with the effective wrap modes.
    pub(crate) kernels: [Kernel; 2],
    pub(crate) wrap: (Wrap, Wrap),
    base: u32,
    q: u32,
    seamless: bool,
}

impl<'a> BoundTexture<'a> {
    pub(super) fn new(state: SamplerState, texture: &'a Texture) -> Self {
        let needs = state.min_filter.uses_mipmaps();
        let incomplete = texture.completeness(needs).err();
        let seamless = texture.target() == Target::CubeMap && state.cube_seamless;
        let wrap = match texture.target() {
            // A 1D texture ignores t: one row, clamped, so no border or wrap enters.
            Target::Texture1D => (state.wrap_s, Wrap::ClampToEdge),
            // Seamless cube filtering ignores the wrap modes (8.13.1): NEAREST clamps to edge,
            // LINEAR reads across faces (filter::cube_linear).
            Target::CubeMap if seamless => (Wrap::ClampToEdge, Wrap::ClampToEdge),
            _ => (state.wrap_s, state.wrap_t),
        };
        let kernels = [
            filter::kernel(MagFilter::Nearest, wrap.0, wrap.1),
            filter::kernel(MagFilter::Linear, wrap.0, wrap.1),
        ];
        let base = texture.base_level();
        let q = if needs {
            texture.last_level().unwrap_or(base)
        } else {
            base
        };
        BoundTexture {
            state,
            texture,
            incomplete,
            border: texture.base_format().expand(state.border_color),
            kernels,
            wrap,
            base,
            q,
            seamless,
        }
    }

    /// `Some` if the texture is incomplete for this sampler (section 8.17): every lookup then
    /// returns (0,0,0,1), and a fixed-function texture unit passes its input through.
    #[must_use]
    pub fn incomplete(&self) -> Option<&Incomplete> {
        self.incomplete.as_ref()
    }

    /// The texture.
    #[must_use]
    pub fn texture(&self) -> &'a Texture {
        self.texture
    }

    /// TEXTURE_BASE_LEVEL of the bound texture.
    pub(crate) fn base_level(&self) -> u32 {
        self.base
    }

    /// `q`, the last level the filter may read.
    pub(crate) fn last_level(&self) -> u32 {
        self.q
    }

    /// The sampler state.
    #[must_use]
    pub fn state(&self) -> &SamplerState {
        &self.state
    }

    /// Samples a 1D or 2D texture at `fp` (for 1D, `t` and its derivatives are ignored).
    /// `unit_bias` is the texture unit's TEXTURE_LOD_BIAS, added to the sampler's.
    /// A cube map sampled this way gives (0,0,0,1): use [`BoundTexture::sample_cube`].
    #[inline]
    #[must_use]
    pub fn sample(&self, fp: &Footprint, unit_bias: f32) -> Vec4 {
        if self.incomplete.is_some() || self.texture.target() == Target::CubeMap {
            return INCOMPLETE_COLOR;
        }
        let fp = self.planar(fp);
        self.lookup(0, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut NoTrace)
    }

    /// Samples many footprints (the batch form of [`BoundTexture::sample`], with the same
    /// results bit for bit). The wrap modes are resolved once for the whole batch, so the
    /// level filters inline into one loop; on x86-64 with AVX2 and FMA that loop is compiled
    /// for them (chosen at run time).
    pub fn sample_many(&self, fps: &[Footprint], unit_bias: f32, out: &mut [Vec4]) {
        if self.incomplete.is_some() || self.texture.target() == Target::CubeMap {
            out.iter_mut().for_each(|o| *o = INCOMPLETE_COLOR);
            return;
        }
        with_wrap!(self.wrap.0, S => with_wrap!(self.wrap.1, T => {
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                    // SAFETY: the CPU has the features the function is compiled for.
                    unsafe { batch_avx2::<S, T>(self, fps, unit_bias, out) };
                    return;
                }
            }
            batch::<S, T, false>(self, fps, unit_bias, out)
        }))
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
        if self.incomplete.is_some() || self.texture.target() == Target::CubeMap {
            (0..n).for_each(|k| out.put(k, INCOMPLETE_COLOR));
            return;
        }
        // The eight-lane path reads isotropic 2D lookups (anisotropy and 1D go one by one).
        #[cfg(target_arch = "x86_64")]
        if self.texture.target() == Target::Texture2D
            && !(self.state.max_anisotropy > 1.0 && self.state.min_filter.uses_mipmaps())
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
        {
            let (_, lam) = self.lambda(0, d_dx, d_dy, unit_bias);
            let levels = self.texture.levels(0);
            let min = self.state.min_filter;
            let run = match lod::select(lam, min, self.base, self.q) {
                Levels::Magnify => RunLevels {
                    lo: &levels[self.base as usize],
                    hi: None,
                    filter: self.state.mag_filter,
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
            };
            let done = with_wrap!(self.wrap.0, S => with_wrap!(self.wrap.1, T => {
                // SAFETY: the CPU has the features the function is compiled for.
                unsafe { super::simd::run::<S, T>(&run, st, out.reborrow()) }
            }));
            if done {
                return;
            }
        }
        for (k, p) in st.iter().enumerate() {
            let fp = Footprint { st: *p, d_dx, d_dy };
            out.put(k, self.sample(&fp, unit_bias));
        }
    }

    /// Samples a cube map in direction `r`, with `dr_dx`, `dr_dy` its window-space
    /// derivatives (section 8.13). Other targets give (0,0,0,1).
    #[inline]
    #[must_use]
    pub fn sample_cube(&self, r: Vec3, dr_dx: Vec3, dr_dy: Vec3, unit_bias: f32) -> Vec4 {
        if self.incomplete.is_some() || self.texture.target() != Target::CubeMap {
            return INCOMPLETE_COLOR;
        }
        let (face, fp) = cube_footprint(r, dr_dx, dr_dy);
        self.lookup(face, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut NoTrace)
    }

    /// What [`BoundTexture::sample`] does at `fp`, step by step.
    #[must_use]
    pub fn explain(&self, fp: &Footprint, unit_bias: f32) -> Explanation {
        let mut rec = Recorder::default();
        let color = match (&self.incomplete, self.texture.target()) {
            (Some(i), _) => {
                rec.note(i.to_string());
                INCOMPLETE_COLOR
            }
            (None, Target::CubeMap) => {
                rec.note("a cube map is sampled with a direction (--cube)".into());
                INCOMPLETE_COLOR
            }
            (None, _) => {
                let fp = self.planar(fp);
                self.lookup(0, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut rec)
            }
        };
        rec.finish(color)
    }

    /// What [`BoundTexture::sample_cube`] does, step by step.
    #[must_use]
    pub fn explain_cube(&self, r: Vec3, dr_dx: Vec3, dr_dy: Vec3, unit_bias: f32) -> Explanation {
        let mut rec = Recorder::default();
        let color = if let Some(i) = &self.incomplete {
            rec.note(i.to_string());
            INCOMPLETE_COLOR
        } else if self.texture.target() != Target::CubeMap {
            rec.note("not a cube map".into());
            INCOMPLETE_COLOR
        } else {
            let (face, fp) = cube_footprint(r, dr_dx, dr_dy);
            rec.note(format!(
                "direction ({}, {}, {}) selects face {} at (s, t) = ({}, {})",
                r.x,
                r.y,
                r.z,
                crate::texture::CubeFace::ALL[face].name(),
                fp.st.x,
                fp.st.y
            ));
            self.lookup(face, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut rec)
        };
        rec.finish(color)
    }

    /// 1D textures read only `s`: `t` is fixed at the centre of the single row.
    #[inline(always)]
    fn planar(&self, fp: &Footprint) -> Footprint {
        if self.texture.target() == Target::Texture1D {
            Footprint {
                st: Vec2::new(fp.st.x, 0.5),
                d_dx: Vec2::new(fp.d_dx.x, 0.0),
                d_dy: Vec2::new(fp.d_dy.x, 0.0),
            }
        } else {
            *fp
        }
    }

    /// Section 8.14: scale factor, level of detail, anisotropic probes, then the level(s).
    #[inline(always)]
    fn lookup<O: Observer>(
        &self,
        face: usize,
        st: Vec2,
        dx: Vec2,
        dy: Vec2,
        unit_bias: f32,
        o: &mut O,
    ) -> Vec4 {
        let levels = self.texture.levels(face);
        let base_img = &levels[self.base as usize];
        let (w, h) = (base_img.width() as f32, base_img.height() as f32);
        // Texel-space derivatives of the base level (eq. 8.11).
        let (ux, vx, uy, vy) = (dx.x * w, dx.y * h, dy.x * w, dy.y * h);
        let bias = self.state.lod_bias + unit_bias;
        let (min_lod, max_lod) = (self.state.min_lod, self.state.max_lod);

        if self.state.max_anisotropy > 1.0 && self.state.min_filter.uses_mipmaps() {
            // Anisotropic filtering (section 8.14, EXT_texture_filter_anisotropic): N probes
            // along the major axis at the level of rho_max / N.
            let nan_inf = |v: f32| if v.is_nan() { f32::INFINITY } else { v };
            let rx = nan_inf((ux * ux + vx * vx).sqrt());
            let ry = nan_inf((uy * uy + vy * vy).sqrt());
            let (pmax, pmin) = (rx.max(ry), rx.min(ry));
            if lod::lambda(pmax, bias, min_lod, max_lod) > 0.0 {
                let max_n = self
                    .state
                    .max_anisotropy
                    .min(MAX_TEXTURE_MAX_ANISOTROPY)
                    .floor();
                let ratio = (pmax / pmin).ceil();
                let n = if ratio.is_nan() {
                    1.0
                } else {
                    ratio.min(max_n).max(1.0)
                };
                if n > 1.0 && pmax.is_finite() {
                    let lam = lod::lambda(pmax / n, bias, min_lod, max_lod);
                    o.lod(pmax, lam, n as u32);
                    let axis = if rx > ry { dx } else { dy };
                    let mut acc = Vec4::ZERO;
                    for i in 1..=n as u32 {
                        let off = i as f32 / (n + 1.0) - 0.5;
                        acc += self.at_lambda(face, st + axis * off, lam, o);
                    }
                    return acc / n;
                }
            }
        }
        let (r2, lam) = self.lambda(face, dx, dy, unit_bias);
        o.lod(r2.sqrt(), lam, 1);
        self.at_lambda(face, st, lam, o)
    }

    /// The squared scale factor and the isotropic level of detail for derivatives `dx`, `dy`
    /// (eqs. 8.11-8.13, with the bias and the LOD clamps).
    #[inline(always)]
    fn lambda(&self, face: usize, dx: Vec2, dy: Vec2, unit_bias: f32) -> (f32, f32) {
        let base_img = &self.texture.levels(face)[self.base as usize];
        let (w, h) = (base_img.width() as f32, base_img.height() as f32);
        let r2 = lod::rho_sq(dx.x * w, dx.y * h, dy.x * w, dy.y * h);
        let lam = lod::lambda_sq(
            r2,
            self.state.lod_bias + unit_bias,
            self.state.min_lod,
            self.state.max_lod,
        );
        (r2, lam)
    }

    #[inline(always)]
    fn at_lambda<O: Observer>(&self, face: usize, st: Vec2, lam: f32, o: &mut O) -> Vec4 {
        let min = self.state.min_filter;
        match lod::select(lam, min, self.base, self.q) {
            Levels::Magnify => {
                o.level(face, self.base, 1.0, true);
                self.filter_level(face, self.base, self.state.mag_filter, st, o)
                    .color()
            }
            Levels::One(d) => {
                o.level(face, d, 1.0, false);
                self.filter_level(face, d, min.texel_filter(), st, o)
                    .color()
            }
            Levels::Two(d1, d2, f) => {
                o.level(face, d1, 1.0 - f, false);
                let a = self.filter_level(face, d1, min.texel_filter(), st, o);
                o.level(face, d2, f, false);
                let b = self.filter_level(face, d2, min.texel_filter(), st, o);
                Filtered::blend(a, b, f)
            }
        }
    }

    #[inline(always)]
    fn filter_level<O: Observer>(
        &self,
        face: usize,
        level: u32,
        f: MagFilter,
        st: Vec2,
        o: &mut O,
    ) -> Filtered {
        if self.seamless && f == MagFilter::Linear {
            let faces: [&Image; 6] =
                std::array::from_fn(|k| &self.texture.levels(k)[level as usize]);
            return Filtered::Float(filter::cube_linear(&faces, face, st.x, st.y, o));
        }
        o.filter2d(
            self,
            f,
            &self.texture.levels(face)[level as usize],
            st.x,
            st.y,
        )
    }
}

/// An observer that filters with the kernels of wrap types `S`, `T` inlined.
struct Direct<S, T>(PhantomData<(S, T)>);
impl<S: WrapMode, T: WrapMode> Trace for Direct<S, T> {}
impl<S: WrapMode, T: WrapMode> Observer for Direct<S, T> {
    #[inline(always)]
    fn filter2d(
        &mut self,
        b: &BoundTexture<'_>,
        f: MagFilter,
        img: &Image,
        s: f32,
        t: f32,
    ) -> Filtered {
        filter::untraced::<S, T>(f, img, s, t, b.border)
    }
}

#[inline(always)]
fn batch<S: WrapMode, T: WrapMode, const SIMD: bool>(
    b: &BoundTexture<'_>,
    fps: &[Footprint],
    unit_bias: f32,
    out: &mut [Vec4],
) {
    let mut obs = Direct::<S, T>(PhantomData);
    let mut one = |fp: &Footprint, o: &mut Vec4| {
        let fp = b.planar(fp);
        *o = b.lookup(0, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut obs);
    };
    let lanes_ok = b.lanes_ok();
    let n = fps.len().min(out.len());
    let (fps, out) = (&fps[..n], &mut out[..n]);
    let (f8s, f_rest) = fps.as_chunks::<8>();
    let (o8s, o_rest) = out.as_chunks_mut::<8>();
    for (f8, o8) in f8s.iter().zip(o8s.iter_mut()) {
        let l8 = Lanes8::from_footprints(f8);
        if !(lanes_ok && super::batch::lanes::<S, T, _, SIMD>(b, &l8, unit_bias, o8)) {
            for (fp, o) in f8.iter().zip(o8.iter_mut()) {
                one(fp, o);
            }
        }
    }
    for (fp, o) in f_rest.iter().zip(o_rest.iter_mut()) {
        one(fp, o);
    }
}

/// Eight 2D lookups given as lanes, each with the result of [`BoundTexture::sample`] bit for
/// bit, stored in `O`: what [`BoundTexture::sample8`] hands out. With `O` the RGBA8
/// [`super::Rgba8Pairs`], each result is [`crate::texture::image::to_unorm8x4`] of that
/// colour.
pub(crate) type Sample8<O = Texels8> = fn(&BoundTexture<'_>, &Lanes8, f32, &mut O);

impl BoundTexture<'_> {
    /// Whether the eight-lane path applies: isotropic 2D lookups (1D textures and anisotropy
    /// go one by one).
    fn lanes_ok(&self) -> bool {
        self.texture.target() == Target::Texture2D
            && !(self.state.max_anisotropy > 1.0 && self.state.min_filter.uses_mipmaps())
    }

    /// The eight-lane lookup of this binding, with its wrap modes resolved and compiled for
    /// AVX2 and FMA where the CPU has them: a rasteriser calls it once per eight fragments.
    pub(crate) fn sample8<O: Sink8>(&self) -> Sample8<O> {
        with_wrap!(self.wrap.0, S => with_wrap!(self.wrap.1, T => {
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                    return eight_avx2_entry::<S, T, O>;
                }
            }
            eight_plain::<S, T, O>
        }))
    }
}

#[inline(always)]
fn eight<S: WrapMode, T: WrapMode, O: Sink8, const SIMD: bool>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) {
    if b.incomplete.is_some() || b.texture.target() == Target::CubeMap {
        (0..8).for_each(|k| out.set_lane(k, INCOMPLETE_COLOR));
        return;
    }
    if !(b.lanes_ok() && super::batch::lanes::<S, T, _, SIMD>(b, fp, unit_bias, out)) {
        let mut obs = Direct::<S, T>(PhantomData);
        for k in 0..8 {
            let f = b.planar(&fp.footprint(k));
            let c = b.lookup(0, f.st, f.d_dx, f.d_dy, unit_bias, &mut obs);
            out.set_lane(k, c);
        }
    }
}

fn eight_plain<S: WrapMode, T: WrapMode, O: Sink8>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) {
    eight::<S, T, O, false>(b, fp, unit_bias, out);
}

#[cfg(target_arch = "x86_64")]
fn eight_avx2_entry<S: WrapMode, T: WrapMode, O: Sink8>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) {
    // SAFETY: `sample8` hands this function out only after detecting AVX2 and FMA.
    unsafe { eight_avx2::<S, T, O>(b, fp, unit_bias, out) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn eight_avx2<S: WrapMode, T: WrapMode, O: Sink8>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) {
    eight::<S, T, O, true>(b, fp, unit_bias, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn batch_avx2<S: WrapMode, T: WrapMode>(
    b: &BoundTexture<'_>,
    fps: &[Footprint],
    unit_bias: f32,
    out: &mut [Vec4],
) {
    batch::<S, T, true>(b, fps, unit_bias, out)
}

/// The face and its `(s, t)` footprint for direction `r` with derivatives: `s = (s_c/|m_a| + 1)/2`
/// differentiated by the quotient rule, on the face `r` selects.
fn cube_footprint(r: Vec3, dr_dx: Vec3, dr_dy: Vec3) -> (usize, Footprint) {
    let fc = select_face(r);
    let (sc, tc) = (fc.sc_tc.x, fc.sc_tc.y);
    let am = fc.ma.abs();
    let d = |dr: Vec3| {
        let (dsc, dtc, dma) = fc.face.project(dr);
        let dam = dma * fc.ma.signum();
        Vec2::new(
            0.5 * (dsc * am - sc * dam) / (am * am),
            0.5 * (dtc * am - tc * dam) / (am * am),
        )
    };
    (
        fc.face.index(),
        Footprint {
            st: fc.st,
            d_dx: d(dr_dx),
            d_dy: d(dr_dy),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::MinFilter;
    use crate::texture::{procedural::Procedural, BaseFormat, Encoding};

    #[test]
    fn eight_lanes_equal_one_at_a_time() {
        // What the rasteriser's blocks call (`sample8`, results channel by channel) against
        // `sample` at each footprint: lanes sharing a level pair (the AVX2 path), lanes on
        // different levels and magnified lanes (the one-at-a-time fallback), for modes with
        // and without an eight-lane kernel, sizes a power of two or not.
        for (w, h) in [(64u32, 32u32), (24, 20)] {
            let img = Procedural::Random { seed: 7 }.generate(w, h).unwrap();
            let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
            for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::ClampToBorder] {
                for min in [
                    MinFilter::LinearMipmapLinear,
                    MinFilter::NearestMipmapNearest,
                ] {
                    let state = SamplerState {
                        wrap_s: wrap,
                        wrap_t: wrap,
                        min_filter: min,
                        border_color: Vec4::new(0.25, 0.5, 0.75, 1.0),
                        ..SamplerState::default()
                    };
                    let b = state.bind(&tex).unwrap();
                    let sample8 = b.sample8::<Texels8>();
                    let sample8_rgba8 = b.sample8::<crate::sampler::Rgba8Pairs>();
                    for spread in [0.0f32, 0.3, 4.0] {
                        let fp = Lanes8 {
                            s: std::array::from_fn(|k| 0.1 + 0.37 * k as f32 - 0.5),
                            t: std::array::from_fn(|k| 0.9 - 0.21 * k as f32),
                            ds_dx: std::array::from_fn(|k| 0.03 * (1.0 + spread * k as f32)),
                            dt_dx: [0.01; 8],
                            ds_dy: [-0.004; 8],
                            dt_dy: std::array::from_fn(|k| 0.02 + spread * 0.001 * k as f32),
                        };
                        let mut out = Texels8::default();
                        sample8(&b, &fp, 0.5, &mut out);
                        let mut px = crate::sampler::Rgba8Pairs::default();
                        sample8_rgba8(&b, &fp, 0.5, &mut px);
                        for k in 0..8 {
                            let one = b.sample(&fp.footprint(k), 0.5);
                            let lane = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                            assert_eq!(
                                lane, one,
                                "{w}x{h} {wrap:?} {min:?} spread {spread} lane {k}"
                            );
                            // The RGBA8 sink: GL's unorm conversion of the same colour.
                            assert_eq!(
                                px.0[crate::sampler::PAIR_ORDER[k]],
                                crate::texture::image::to_unorm8x4(one),
                                "{w}x{h} {wrap:?} {min:?} spread {spread} lane {k}, RGBA8"
                            );
                        }
                    }
                }
            }
        }
    }
}
