//! A sampler bound to a texture, and the reference lookup: the per-lookup algorithm of
//! section 8.14, one footprint at a time.
//!
//! This module depends only on the levels below it ([`super::filter`], [`super::lod`],
//! [`super::wrap()`]). The eight-lane and batch paths ([`super::batch`]) and the explanation
//! ([`super::explain`]) build on it and give the same results bit for bit; every lookup that
//! they cannot do eight at a time comes back here.

use glam::{Vec2, Vec3, Vec4};

use super::filter::{self, Filtered, Kernel, NoTrace, Trace};
use super::lanes::{Cube8, Lanes8, LANES};
use super::lod::{self, Levels};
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

impl SamplerState {
    /// Pairs this state with a texture for sampling (step 2 of the module documentation):
    /// the state is checked, then bound.
    pub fn bind<'a>(&self, texture: &'a Texture) -> crate::Result<BoundTexture<'a>> {
        self.validate()?;
        Ok(BoundTexture::new(*self, texture))
    }
}

/// The anisotropic probes of one lookup.
pub(super) struct Probes {
    /// rho_max.
    pub(super) rho_max: f32,
    /// The probes' level of detail (of rho_max / N).
    pub(super) lambda: f32,
    /// N.
    pub(super) probes: u32,
    /// The major axis (the derivative along it).
    pub(super) axis: Vec2,
}

/// What [`BoundTexture::probe_rule`] finds for one footprint.
#[derive(Clone, Copy, Debug)]
struct ProbeRule {
    rho_max: f32,
    /// The level of detail of rho_max / N.
    lambda: f32,
    /// N, as a float.
    n: f32,
    /// Whether the probes apply (N > 1, minified, finite).
    probed: bool,
    /// Whether the major axis is the x derivative.
    major_x: bool,
}

/// The anisotropy of eight lookups ([`BoundTexture::anisotropy8`]), lane by lane.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Probes8 {
    /// The level of detail: the probes' where they apply, else the isotropic one.
    pub(super) lambda: [f32; LANES],
    /// N, or 0 for an isotropic lookup.
    pub(super) probes: [u32; LANES],
    /// Whether the major axis is the x derivative (else the y one).
    pub(super) major_x: [bool; LANES],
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
    /// The levels checked for the fused eight-lane lookup, where the binding is of its kind.
    #[cfg(target_arch = "x86_64")]
    pub(super) chain8: Option<super::chain8::Chain<'a>>,
}

impl<'a> BoundTexture<'a> {
    fn new(state: SamplerState, texture: &'a Texture) -> Self {
        let needs = state.min_filter.uses_mipmaps();
        let incomplete = texture.completeness(needs).err();
        let seamless = texture.target() == Target::CubeMap && state.cube_seamless;
        let wrap = match texture.target() {
            // A 1D texture ignores t: one row, so no border or wrap enters. Any mode without
            // a border maps every row index to 0 on a dimension of one texel; REPEAT (a mask
            // of 0) lets a 1D texture of a power-of-two width take the REPEAT kernels.
            Target::Texture1D => (state.wrap_s, Wrap::Repeat),
            // Seamless cube filtering ignores the wrap modes (8.13.1): NEAREST clamps to edge,
            // LINEAR reads across faces (filter::cube_linear).
            Target::CubeMap if seamless => (Wrap::ClampToEdge, Wrap::ClampToEdge),
            // A tiled texture's lookups tile the plane themselves (crate::texture::Tiling).
            _ if texture.tiling().is_some() => (Wrap::Repeat, Wrap::Repeat),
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
        let border = texture.base_format().expand(state.border_color);
        #[cfg(target_arch = "x86_64")]
        let chain8 = super::chain8::Chain::new(
            &state,
            texture,
            (wrap, border),
            (base, q),
            incomplete.is_none(),
        );
        BoundTexture {
            state,
            texture,
            incomplete,
            border,
            kernels,
            wrap,
            base,
            q,
            seamless,
            #[cfg(target_arch = "x86_64")]
            chain8,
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
        match self.texture.tiling() {
            Some(t) => super::tiling::sample(self, t, fp, unit_bias),
            None => self.sample_untiled(fp, unit_bias),
        }
    }

    /// [`BoundTexture::sample`] of a complete 1D or 2D texture, reading its levels as GL does
    /// (a tiled texture's lookups are made of these).
    #[inline]
    pub(super) fn sample_untiled(&self, fp: &Footprint, unit_bias: f32) -> Vec4 {
        let fp = self.planar(fp);
        self.lookup(0, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut NoTrace)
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

    /// Whether lookups may be anisotropic: EXT_texture_filter_anisotropic applies to
    /// mipmapped minification with a maximum anisotropy above 1.
    #[inline(always)]
    pub(super) fn anisotropic(&self) -> bool {
        self.state.max_anisotropy > 1.0 && self.state.min_filter.uses_mipmaps()
    }

    /// Whether this is a cube map filtered seamlessly (section 8.13.1).
    #[inline(always)]
    pub(super) fn seamless(&self) -> bool {
        self.seamless
    }

    /// 1D textures read only `s`: `t` is fixed at the centre of the single row.
    #[inline(always)]
    pub(super) fn planar(&self, fp: &Footprint) -> Footprint {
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
    pub(super) fn lookup<O: Observer>(
        &self,
        face: usize,
        st: Vec2,
        dx: Vec2,
        dy: Vec2,
        unit_bias: f32,
        o: &mut O,
    ) -> Vec4 {
        if let Some(a) = self.anisotropy(face, dx, dy, unit_bias) {
            o.lod(a.rho_max, a.lambda, a.probes);
            let n = a.probes as f32;
            let mut acc = Vec4::ZERO;
            for i in 1..=a.probes {
                let off = i as f32 / (n + 1.0) - 0.5;
                acc += self.at_lambda(face, st + a.axis * off, a.lambda, o);
            }
            return acc / n;
        }
        let (r2, lam) = self.lambda(face, dx, dy, unit_bias);
        o.lod(r2.sqrt(), lam, 1);
        self.at_lambda(face, st, lam, o)
    }

    /// Anisotropic filtering (section 8.14, EXT_texture_filter_anisotropic) where it applies
    /// to derivatives `dx`, `dy`: N probes along the major axis at the level of rho_max / N.
    #[inline(always)]
    pub(super) fn anisotropy(
        &self,
        face: usize,
        dx: Vec2,
        dy: Vec2,
        unit_bias: f32,
    ) -> Option<Probes> {
        if !self.anisotropic() {
            return None;
        }
        let base_img = &self.texture.levels(face)[self.base as usize];
        let (w, h) = (base_img.width() as f32, base_img.height() as f32);
        // Texel-space derivatives of the base level (eq. 8.11).
        let a = self.probe_rule(dx.x * w, dx.y * h, dy.x * w, dy.y * h, unit_bias);
        a.probed.then_some(Probes {
            rho_max: a.rho_max,
            lambda: a.lambda,
            probes: a.n as u32,
            axis: if a.major_x { dx } else { dy },
        })
    }

    /// The anisotropic rule for one footprint whose base-level texel-space derivatives are
    /// `(ux, vx)` along x and `(uy, vy)` along y: rho_max and rho_min are the two lengths,
    /// N = min(ceil(rho_max / rho_min), max anisotropy), and probes apply where N > 1 and the
    /// lookup minifies (lambda of rho_max > 0). Branch-free (the probes' level of detail is
    /// computed whether or not they apply) so that [`BoundTexture::anisotropy8`]'s eight
    /// lanes vectorise; [`BoundTexture::anisotropy`] is the one-lookup form.
    #[inline(always)]
    fn probe_rule(&self, ux: f32, vx: f32, uy: f32, vy: f32, unit_bias: f32) -> ProbeRule {
        let bias = self.state.lod_bias + unit_bias;
        let (min_lod, max_lod) = (self.state.min_lod, self.state.max_lod);
        let max_n = self
            .state
            .max_anisotropy
            .min(MAX_TEXTURE_MAX_ANISOTROPY)
            .floor();
        let nan_inf = |v: f32| if v.is_nan() { f32::INFINITY } else { v };
        let rx = nan_inf((ux * ux + vx * vx).sqrt());
        let ry = nan_inf((uy * uy + vy * vy).sqrt());
        let (pmax, pmin) = (rx.max(ry), rx.min(ry));
        let ratio = (pmax / pmin).ceil();
        let n = if ratio.is_nan() {
            1.0
        } else {
            ratio.min(max_n).max(1.0)
        };
        // (`lambda` is never NaN: its clamps take the finite bound.)
        let probed = lod::lambda(pmax, bias, min_lod, max_lod) > 0.0 && n > 1.0 && pmax.is_finite();
        ProbeRule {
            rho_max: pmax,
            lambda: lod::lambda(pmax / n, bias, min_lod, max_lod),
            n,
            probed,
            major_x: rx > ry,
        }
    }

    /// [`BoundTexture::anisotropy`] of eight 2D footprints: [`BoundTexture::probe_rule`] lane
    /// by lane, so that the eight lanes vectorise; where no probes apply, a lane's level of
    /// detail is its isotropic one, `iso` (what [`super::batch::lambdas`] gives). For an
    /// anisotropic binding only.
    #[inline(always)]
    pub(super) fn anisotropy8(&self, fp: &Lanes8, iso: &[f32; LANES], unit_bias: f32) -> Probes8 {
        let base_img = &self.texture.levels(0)[self.base as usize];
        let (w, h) = (base_img.width() as f32, base_img.height() as f32);
        let mut p = Probes8::default();
        for k in 0..LANES {
            let (ux, vx) = (fp.ds_dx[k] * w, fp.dt_dx[k] * h);
            let (uy, vy) = (fp.ds_dy[k] * w, fp.dt_dy[k] * h);
            let a = self.probe_rule(ux, vx, uy, vy, unit_bias);
            p.lambda[k] = if a.probed { a.lambda } else { iso[k] };
            p.probes[k] = if a.probed { a.n as u32 } else { 0 };
            p.major_x[k] = a.major_x;
        }
        p
    }

    /// The level(s) a lookup with derivatives `dx`, `dy` reads (section 8.14.3): at the
    /// anisotropic probes' level of detail where they apply, else the isotropic one.
    #[inline]
    pub(super) fn levels_read(&self, dx: Vec2, dy: Vec2, unit_bias: f32) -> Levels {
        let lam = match self.anisotropy(0, dx, dy, unit_bias) {
            Some(a) => a.lambda,
            None => self.lambda(0, dx, dy, unit_bias).1,
        };
        lod::select(lam, self.state.min_filter, self.base, self.q)
    }

    /// The squared scale factor and the isotropic level of detail for derivatives `dx`, `dy`
    /// (eqs. 8.11-8.13, with the bias and the LOD clamps).
    #[inline(always)]
    pub(super) fn lambda(&self, face: usize, dx: Vec2, dy: Vec2, unit_bias: f32) -> (f32, f32) {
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
    pub(super) fn filter_level<O: Observer>(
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

/// The face and its `(s, t)` footprint for direction `r` with derivatives: `s = (s_c/|m_a| + 1)/2`
/// differentiated by the quotient rule, on the face `r` selects.
#[inline(always)]
pub(super) fn cube_footprint(r: Vec3, dr_dx: Vec3, dr_dy: Vec3) -> (usize, Footprint) {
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

/// [`cube_footprint`] of eight lanes (lanes outside `c.bits` take the first asked lane's
/// direction), lane by lane: the plain kernels' form, and the reference for
/// [`cube_footprints8_avx2`].
#[inline(always)]
pub(super) fn cube_footprints8(c: &Cube8) -> ([usize; LANES], Lanes8) {
    let first = c.bits.trailing_zeros() as usize % LANES;
    let lanes: [(usize, Footprint); LANES] = std::array::from_fn(|k| {
        let q = if c.bits >> k & 1 == 1 { k } else { first };
        let (r, dr_dx, dr_dy) = c.lane(q);
        cube_footprint(r, dr_dx, dr_dy)
    });
    (
        lanes.map(|(face, _)| face),
        Lanes8::from_footprints(&lanes.map(|(_, fp)| fp)),
    )
}

/// [`cube_footprints8`] by AVX2 intrinsics, the same operations in the same order lane by
/// lane as [`cube_footprint`] (so the same bits; the cube tests compare them): each lane's
/// face of table 8.27 becomes masks of its major axis and sign, each choice of component a
/// blend by them, and the stand-ins (lanes not asked for, directions zero or not finite)
/// blends too. (LLVM, left to vectorise the plain loops, gathered each lane's vectors one
/// at a time: a fifth of a cube-mapped block's lookup.)
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) unsafe fn cube_footprints8_avx2(c: &Cube8) -> ([usize; LANES], Lanes8) {
    use std::arch::x86_64::*;
    // Helpers as `inline(always)` functions, not closures: a closure is compiled without
    // the AVX2 of the function it is in, and its intrinsics become calls.
    #[inline(always)]
    unsafe fn neg(v: __m256) -> __m256 {
        unsafe { _mm256_xor_ps(v, _mm256_set1_ps(-0.0)) }
    }
    #[inline(always)]
    unsafe fn abs(v: __m256) -> __m256 {
        unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), v) }
    }
    #[inline(always)]
    unsafe fn finite(v: __m256) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(abs(v), _mm256_set1_ps(f32::INFINITY)) }
    }
    #[inline(always)]
    unsafe fn ge(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_GE_OQ>(a, b) }
    }
    /// The lanes of `a`, lane `first`'s where `on` is clear.
    #[inline(always)]
    unsafe fn load(a: &[f32; LANES], first: usize, on: __m256) -> __m256 {
        unsafe { _mm256_blendv_ps(_mm256_set1_ps(a[first]), _mm256_loadu_ps(a.as_ptr()), on) }
    }
    /// Table 8.27's `(s_c, t_c, m_a)` of `(x, y, z)` on each lane's face (`xm`, `ym`: x or
    /// y major; `pos`: the major component's sign): s_c is -z, z on +x, -x; x on +y, -y,
    /// +z; -x on -z. t_c is z, -z on +y, -y; -y elsewhere. m_a is the major component.
    #[inline(always)]
    unsafe fn project(
        [x, y, z]: [__m256; 3],
        [xm, ym, pos]: [__m256; 3],
    ) -> (__m256, __m256, __m256) {
        unsafe {
            let sc = _mm256_blendv_ps(
                _mm256_blendv_ps(neg(x), x, _mm256_or_ps(ym, pos)),
                _mm256_blendv_ps(z, neg(z), pos),
                xm,
            );
            let tc = _mm256_blendv_ps(neg(y), _mm256_blendv_ps(neg(z), z, pos), ym);
            let ma = _mm256_blendv_ps(_mm256_blendv_ps(z, y, ym), x, xm);
            (sc, tc, ma)
        }
    }
    /// `0.5 * (dc * am - c * dam) / am2`: a face coordinate's derivative.
    #[inline(always)]
    unsafe fn derivative(c: __m256, dc: __m256, am: __m256, dam: __m256, am2: __m256) -> __m256 {
        unsafe {
            let n = _mm256_sub_ps(_mm256_mul_ps(dc, am), _mm256_mul_ps(c, dam));
            _mm256_div_ps(_mm256_mul_ps(_mm256_set1_ps(0.5), n), am2)
        }
    }
    // SAFETY: loads and stores of whole arrays of eight, register arithmetic; AVX2 by the
    // caller's guarantee.
    unsafe {
        // Lanes not asked for take the first asked lane's values.
        let first = c.bits.trailing_zeros() as usize % LANES;
        let lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        let on = _mm256_castsi256_ps(_mm256_cmpeq_epi32(
            _mm256_and_si256(_mm256_set1_epi32(i32::from(c.bits)), lane_bit),
            lane_bit,
        ));
        let (x, y, z) = (
            load(&c.r[0], first, on),
            load(&c.r[1], first, on),
            load(&c.r[2], first, on),
        );
        // `select`'s stand-in for a zero or non-finite direction: +x.
        let zero = _mm256_setzero_ps();
        let is_zero = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_EQ_OQ>(x, zero),
            _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(y, zero),
                _mm256_cmp_ps::<_CMP_EQ_OQ>(z, zero),
            ),
        );
        let ok = _mm256_andnot_ps(
            is_zero,
            _mm256_and_ps(finite(x), _mm256_and_ps(finite(y), finite(z))),
        );
        let one = _mm256_set1_ps(1.0);
        let (x, y, z) = (
            _mm256_blendv_ps(one, x, ok),
            _mm256_and_ps(y, ok),
            _mm256_and_ps(z, ok),
        );
        // The major axis (ties to x, then y) and its sign, as `CubeFace::major`.
        let (ax, ay, az) = (abs(x), abs(y), abs(z));
        let xm = _mm256_and_ps(ge(ax, ay), ge(ax, az));
        let ym = _mm256_andnot_ps(xm, ge(ay, az));
        let zm = _mm256_andnot_ps(
            _mm256_or_ps(xm, ym),
            _mm256_castsi256_ps(_mm256_set1_epi32(-1)),
        );
        let pos = _mm256_or_ps(
            _mm256_and_ps(xm, ge(x, zero)),
            _mm256_or_ps(
                _mm256_and_ps(ym, ge(y, zero)),
                _mm256_and_ps(zm, ge(z, zero)),
            ),
        );
        // The face's index: 2 for y, 4 for z, plus 1 if negative.
        let (ymi, zmi, posi) = (
            _mm256_castps_si256(ym),
            _mm256_castps_si256(zm),
            _mm256_castps_si256(pos),
        );
        let face = _mm256_or_si256(
            _mm256_or_si256(
                _mm256_and_si256(ymi, _mm256_set1_epi32(2)),
                _mm256_and_si256(zmi, _mm256_set1_epi32(4)),
            ),
            _mm256_andnot_si256(posi, _mm256_set1_epi32(1)),
        );
        let masks = [xm, ym, pos];
        let (sc, tc, ma) = project([x, y, z], masks);
        let am = abs(ma);
        let inv = _mm256_div_ps(one, am);
        let half = _mm256_set1_ps(0.5);
        let mut fp = Lanes8::default();
        _mm256_storeu_ps(
            fp.s.as_mut_ptr(),
            _mm256_mul_ps(half, _mm256_add_ps(_mm256_mul_ps(sc, inv), one)),
        );
        _mm256_storeu_ps(
            fp.t.as_mut_ptr(),
            _mm256_mul_ps(half, _mm256_add_ps(_mm256_mul_ps(tc, inv), one)),
        );
        // `signum` of a non-zero number: 1 with its sign.
        let sign = _mm256_or_ps(_mm256_and_ps(ma, _mm256_set1_ps(-0.0)), one);
        let am2 = _mm256_mul_ps(am, am);
        for (dr, ds, dt) in [
            (&c.dr_dx, &mut fp.ds_dx, &mut fp.dt_dx),
            (&c.dr_dy, &mut fp.ds_dy, &mut fp.dt_dy),
        ] {
            let d = [
                load(&dr[0], first, on),
                load(&dr[1], first, on),
                load(&dr[2], first, on),
            ];
            let (dsc, dtc, dma) = project(d, masks);
            let dam = _mm256_mul_ps(dma, sign);
            _mm256_storeu_ps(ds.as_mut_ptr(), derivative(sc, dsc, am, dam, am2));
            _mm256_storeu_ps(dt.as_mut_ptr(), derivative(tc, dtc, am, dam, am2));
        }
        let mut f = [0i32; LANES];
        _mm256_storeu_si256(f.as_mut_ptr().cast(), face);
        let mut faces = [0usize; LANES];
        for k in 0..LANES {
            faces[k] = f[k] as usize;
        }
        (faces, fp)
    }
}
