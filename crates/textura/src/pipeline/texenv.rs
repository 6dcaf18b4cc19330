//! Texture environments: how a texture unit combines its texel with the incoming colour
//! (GL 4.6 compatibility section 16.1, Tables 16.1-16.6).
//!
//! `C_p`/`A_p` is the previous unit's result (the fragment's primary colour for unit 0),
//! `C_s`/`A_s` the texture's base colour (Table 16.1; textura stores texels expanded so
//! this is the sampled RGBA), `C_c`/`A_c` the TEXTURE_ENV_COLOR, `C_v`/`A_v` the result.

use std::ops::{Add, Mul, Sub};

use glam::Vec4;

use super::state::MAX_UNITS;

use crate::sampler::Texels8;
use crate::texture::BaseFormat;

/// TEXTURE_ENV_MODE.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum EnvMode {
    /// GL_REPLACE: the texture replaces the colour (the lecture's "decalque").
    Replace,
    /// GL_MODULATE (default): colour times texture ("modulação"; keeps the lighting).
    #[default]
    Modulate,
    /// GL_DECAL: the texture over the colour by its alpha (RGB and RGBA only).
    Decal,
    /// GL_BLEND: the texture blends the colour towards TEXTURE_ENV_COLOR.
    Blend,
    /// GL_ADD: colour plus texture.
    Add,
    /// GL_COMBINE with its functions, sources and operands.
    Combine(Combine),
}

/// COMBINE_RGB / COMBINE_ALPHA functions (Table 16.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CombineFn {
    /// Arg0.
    Replace,
    /// Arg0 · Arg1 (default).
    #[default]
    Modulate,
    /// Arg0 + Arg1.
    Add,
    /// Arg0 + Arg1 - 0.5.
    AddSigned,
    /// Arg0 · Arg2 + Arg1 · (1 - Arg2).
    Interpolate,
    /// Arg0 - Arg1.
    Subtract,
    /// 4 · Σ (Arg0_c - ½)(Arg1_c - ½) into RGB (RGB function only).
    Dot3Rgb,
    /// The same into RGBA; COMBINE_ALPHA is then ignored (RGB function only).
    Dot3Rgba,
}

crate::names::named!(CombineFn, "combine function", {
    Replace => "replace",
    Modulate => "modulate",
    Add => "add",
    AddSigned => "add_signed",
    Interpolate => "interpolate",
    Subtract => "subtract",
    Dot3Rgb => "dot3_rgb",
    Dot3Rgba => "dot3_rgba",
});

/// SRCn_RGB / SRCn_ALPHA (Tables 16.5, 16.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// This unit's texture.
    Texture,
    /// The texture of unit `n` (GL_TEXTUREn).
    TextureUnit(usize),
    /// TEXTURE_ENV_COLOR.
    Constant,
    /// The fragment's primary colour.
    PrimaryColor,
    /// The previous unit's result.
    Previous,
}

/// OPERANDn_RGB / OPERANDn_ALPHA.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operand {
    /// SRC_COLOR (RGB only).
    SrcColor,
    /// ONE_MINUS_SRC_COLOR (RGB only).
    OneMinusSrcColor,
    /// SRC_ALPHA.
    SrcAlpha,
    /// ONE_MINUS_SRC_ALPHA.
    OneMinusSrcAlpha,
}

crate::names::named!(Operand, "operand", {
    SrcColor => "src_color",
    OneMinusSrcColor => "one_minus_src_color",
    SrcAlpha => "src_alpha",
    OneMinusSrcAlpha => "one_minus_src_alpha",
});

/// GL_COMBINE state. Defaults are GL's: MODULATE for both, sources (TEXTURE, PREVIOUS,
/// CONSTANT), RGB operands (SRC_COLOR, SRC_COLOR, SRC_ALPHA), alpha operands SRC_ALPHA, scales 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Combine {
    /// COMBINE_RGB.
    pub rgb: CombineFn,
    /// COMBINE_ALPHA.
    pub alpha: CombineFn,
    /// SRC0..2_RGB.
    pub src_rgb: [Source; 3],
    /// SRC0..2_ALPHA.
    pub src_alpha: [Source; 3],
    /// OPERAND0..2_RGB.
    pub op_rgb: [Operand; 3],
    /// OPERAND0..2_ALPHA.
    pub op_alpha: [Operand; 3],
    /// RGB_SCALE (1, 2 or 4).
    pub rgb_scale: f32,
    /// ALPHA_SCALE (1, 2 or 4).
    pub alpha_scale: f32,
}

impl Default for Combine {
    fn default() -> Self {
        Combine {
            rgb: CombineFn::Modulate,
            alpha: CombineFn::Modulate,
            src_rgb: [Source::Texture, Source::Previous, Source::Constant],
            src_alpha: [Source::Texture, Source::Previous, Source::Constant],
            op_rgb: [Operand::SrcColor, Operand::SrcColor, Operand::SrcAlpha],
            op_alpha: [Operand::SrcAlpha; 3],
            rgb_scale: 1.0,
            alpha_scale: 1.0,
        }
    }
}

/// The colours a texture environment can draw on for one fragment.
pub struct EnvInputs<'a> {
    /// C_p, A_p.
    pub previous: Vec4,
    /// C_f, A_f.
    pub primary: Vec4,
    /// C_s, A_s of this unit.
    pub texel: Vec4,
    /// The sampled colour of every unit (for GL_TEXTUREn sources); `None` for a disabled unit.
    pub units: &'a [Option<Vec4>],
    /// C_c, A_c.
    pub constant: Vec4,
}

/// Applies the fixed modes of Tables 16.2/16.3, or COMBINE, for a texture of base format
/// `fmt`. Results are clamped to [0, 1] (fragment colour clamping is on in fixed function).
/// DECAL on formats where GL leaves it undefined passes the colour through.
#[must_use]
pub fn apply(mode: &EnvMode, fmt: BaseFormat, inp: &EnvInputs<'_>) -> Vec4 {
    let mut units = [Rgba::splat(0.0); MAX_UNITS];
    let mut active = 0u8;
    for (u, v) in inp.units.iter().enumerate().take(MAX_UNITS) {
        if let Some(v) = v {
            units[u] = Rgba::from(*v);
            active |= 1 << u;
        }
    }
    let n = inp.units.len().min(MAX_UNITS);
    let lanes = Inputs {
        previous: &inp.previous.into(),
        primary: &inp.primary.into(),
        texel: &inp.texel.into(),
        units: &units[..n],
        active,
        constant: &inp.constant.into(),
    };
    apply_lanes(mode, fmt, &lanes).into()
}

/// One colour channel of one fragment (`f32`) or of eight ([`F8`]). The tables are written
/// once, over this, so the pipeline's eight-lane path and [`apply`] compute the same numbers.
pub(crate) trait Chan:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    /// Every lane `v`.
    fn splat(v: f32) -> Self;
    /// `min(max(x, 0), 1)` with SSE's `maxps`/`minps` rule (NaN gives 0), as glam's clamp.
    fn clamp01(self) -> Self;
}

impl Chan for f32 {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn clamp01(self) -> Self {
        let x = if self > 0.0 { self } else { 0.0 };
        if x < 1.0 {
            x
        } else {
            1.0
        }
    }
}

/// One channel of eight lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub(crate) struct F8(pub [f32; 8]);

macro_rules! f8_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                F8(std::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
f8_op!(Add, add, +);
f8_op!(Sub, sub, -);
f8_op!(Mul, mul, *);

impl Chan for F8 {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        F8([v; 8])
    }
    #[inline(always)]
    fn clamp01(self) -> Self {
        F8(std::array::from_fn(|i| self.0[i].clamp01()))
    }
}

/// An RGBA colour of one fragment or of eight lanes (for eight, laid out as the sampler's
/// [`Texels8`]: see [`Rgba::texels_mut`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Rgba<C> {
    pub r: C,
    pub g: C,
    pub b: C,
    pub a: C,
}

const _: () = assert!(
    std::mem::size_of::<Rgba<F8>>() == std::mem::size_of::<Texels8>()
        && std::mem::align_of::<Rgba<F8>>() == std::mem::align_of::<Texels8>()
);

impl Rgba<F8> {
    /// Every channel of every lane `v`.
    pub(crate) const fn splat_f8(v: f32) -> Self {
        let c = F8([v; 8]);
        Rgba {
            r: c,
            g: c,
            b: c,
            a: c,
        }
    }

    /// The same eight colours as the sampler's channel arrays, for a lookup to write them in
    /// place (copying a unit's 128 bytes of texels into the shader's array was 13% of a
    /// two-unit frame).
    #[inline(always)]
    pub(crate) fn texels_mut(&mut self) -> &mut Texels8 {
        // SAFETY: `Rgba` is `repr(C)` with four `F8` fields, each a `repr(transparent)`
        // `[f32; 8]`: the size, alignment and layout of `[[f32; 8]; 4]`, and every bit
        // pattern is valid for both.
        unsafe { &mut *(self as *mut Self).cast::<Texels8>() }
    }
}

impl From<Vec4> for Rgba<f32> {
    fn from(v: Vec4) -> Self {
        Rgba {
            r: v.x,
            g: v.y,
            b: v.z,
            a: v.w,
        }
    }
}

impl Rgba<f32> {
    /// The colour in every one of eight lanes.
    #[inline(always)]
    pub(crate) fn splat_lanes(self) -> Rgba<F8> {
        Rgba {
            r: F8::splat(self.r),
            g: F8::splat(self.g),
            b: F8::splat(self.b),
            a: F8::splat(self.a),
        }
    }
}

impl From<Rgba<f32>> for Vec4 {
    fn from(c: Rgba<f32>) -> Self {
        Vec4::new(c.r, c.g, c.b, c.a)
    }
}

impl<C: Chan> Rgba<C> {
    /// `f` of each colour channel (with `o`'s), alpha `a`.
    #[inline(always)]
    fn rgb_with(self, o: Self, a: C, f: impl Fn(C, C) -> C) -> Self {
        Rgba {
            r: f(self.r, o.r),
            g: f(self.g, o.g),
            b: f(self.b, o.b),
            a,
        }
    }

    /// The colour channels, alpha `a`.
    #[inline(always)]
    fn alpha(self, a: C) -> Self {
        Rgba { a, ..self }
    }

    /// Every channel `v`.
    #[inline(always)]
    fn splat(v: C) -> Self {
        Rgba {
            r: v,
            g: v,
            b: v,
            a: v,
        }
    }

    /// Every channel clamped to [0, 1].
    #[inline(always)]
    pub(crate) fn clamp01(self) -> Self {
        Rgba {
            r: self.r.clamp01(),
            g: self.g.clamp01(),
            b: self.b.clamp01(),
            a: self.a.clamp01(),
        }
    }
}

/// What [`EnvInputs`] holds, per channel type.
/// (By reference: a unit's inputs are made once per block and unit, and copying four
/// eight-lane colours into it each time was measured at 3% of a two-unit frame.)
pub(crate) struct Inputs<'a, C> {
    pub previous: &'a Rgba<C>,
    pub primary: &'a Rgba<C>,
    pub texel: &'a Rgba<C>,
    /// Every unit's texel; unit `n`'s is read only if bit `n` of `active` is set.
    pub units: &'a [Rgba<C>],
    /// The units that sampled a texel (bit `n` for unit `n`): not a disabled or incomplete one.
    pub active: u8,
    pub constant: &'a Rgba<C>,
}

/// The eight-lane environment of one unit, chosen per draw by its mode (a fixed-function
/// unit's state is known for a whole draw, so the branch on the mode leaves the per-fragment
/// work; llvmpipe JIT-compiles each state for the same reason). The texture's base format is
/// read as data: its branches go the same way for every fragment of a draw. The `Combine`
/// argument is read by COMBINE only.
pub(crate) type EnvLanes = fn(&Combine, BaseFormat, &Inputs<'_, F8>, bool) -> Rgba<F8>;

/// The [`EnvLanes`] of `mode`: compiled for AVX2 where the CPU has it ([`crate::cpu::simd`]),
/// else for the baseline.
///
/// The rasteriser's AVX2 loop reads the result as 32-byte vectors. Compiled for the baseline,
/// an environment writes it 16 bytes at a time, and each such pair of stores read back by one
/// 32-byte load cannot be forwarded: the load waits for the stores to retire (a seventh of the
/// AVX2 loop's time in the receding-floor profile).
pub(crate) fn env_lanes(mode: &EnvMode) -> EnvLanes {
    fn pick<M: Env>() -> EnvLanes {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            return env_avx2_entry::<M>;
        }
        env_plain::<M>
    }
    match mode {
        EnvMode::Replace => pick::<ReplaceEnv>(),
        EnvMode::Modulate => pick::<ModulateEnv>(),
        EnvMode::Decal => pick::<DecalEnv>(),
        EnvMode::Blend => pick::<BlendEnv>(),
        EnvMode::Add => pick::<AddEnv>(),
        EnvMode::Combine(_) => pick::<CombineEnv>(),
    }
}

/// How a unit's eight-lane environment runs in the shader: REPLACE and MODULATE, nearly
/// every draw's, inlined into the rasteriser's loop (compiled with its instruction set, the
/// lanes in registers); the other modes through their [`EnvLanes`]. The same operations
/// either way, so the same numbers.
#[derive(Clone, Copy)]
pub(crate) enum EnvRun {
    /// GL_REPLACE, inlined.
    Replace,
    /// GL_MODULATE, inlined.
    Modulate,
    /// Any mode, called.
    Call(EnvLanes),
}

impl EnvRun {
    /// How `mode` runs.
    pub(crate) fn new(mode: &EnvMode) -> EnvRun {
        match mode {
            EnvMode::Replace => EnvRun::Replace,
            EnvMode::Modulate => EnvRun::Modulate,
            _ => EnvRun::Call(env_lanes(mode)),
        }
    }

    /// The environment's colour for eight lanes, clamped to [0, 1] where `clamp` asks (as
    /// an [`EnvLanes`]).
    #[inline(always)]
    pub(crate) fn run(
        self,
        cb: &Combine,
        fmt: BaseFormat,
        inp: &Inputs<'_, F8>,
        clamp: bool,
    ) -> Rgba<F8> {
        let c = match self {
            EnvRun::Replace => ReplaceEnv::apply(cb, fmt, inp),
            EnvRun::Modulate => ModulateEnv::apply(cb, fmt, inp),
            EnvRun::Call(f) => return f(cb, fmt, inp, clamp),
        };
        if clamp {
            c.clamp01()
        } else {
            c
        }
    }
}

/// Environment `M` for eight lanes, baseline.
fn env_plain<M: Env>(cb: &Combine, fmt: BaseFormat, inp: &Inputs<'_, F8>, clamp: bool) -> Rgba<F8> {
    let c = M::apply(cb, fmt, inp);
    if clamp {
        c.clamp01()
    } else {
        c
    }
}

#[cfg(target_arch = "x86_64")]
fn env_avx2_entry<M: Env>(
    cb: &Combine,
    fmt: BaseFormat,
    inp: &Inputs<'_, F8>,
    clamp: bool,
) -> Rgba<F8> {
    // SAFETY: `env_lanes` hands this function out only where `cpu::simd` found AVX2 and FMA.
    unsafe { env_avx2::<M>(cb, fmt, inp, clamp) }
}

/// [`env_plain`] compiled for AVX2.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn env_avx2<M: Env>(
    cb: &Combine,
    fmt: BaseFormat,
    inp: &Inputs<'_, F8>,
    clamp: bool,
) -> Rgba<F8> {
    let c = M::apply(cb, fmt, inp);
    if clamp {
        c.clamp01()
    } else {
        c
    }
}

/// [`apply`] over any channel type: the mode's table, then GL's clamp to [0, 1].
#[inline(always)]
pub(crate) fn apply_lanes<C: Chan>(
    mode: &EnvMode,
    fmt: BaseFormat,
    inp: &Inputs<'_, C>,
) -> Rgba<C> {
    let d = Combine::default();
    match mode {
        EnvMode::Replace => ReplaceEnv::apply(&d, fmt, inp),
        EnvMode::Modulate => ModulateEnv::apply(&d, fmt, inp),
        EnvMode::Decal => DecalEnv::apply(&d, fmt, inp),
        EnvMode::Blend => BlendEnv::apply(&d, fmt, inp),
        EnvMode::Add => AddEnv::apply(&d, fmt, inp),
        EnvMode::Combine(cb) => CombineEnv::apply(cb, fmt, inp),
    }
    .clamp01()
}

/// One texture environment function (before the clamp), as a type, so that each mode is
/// compiled once per instruction set.
trait Env {
    fn apply<C: Chan>(cb: &Combine, fmt: BaseFormat, inp: &Inputs<'_, C>) -> Rgba<C>;
}

/// What a base format contributes (Table 16.1): whether it is ALPHA alone, whether it has
/// an alpha channel of its own.
#[inline(always)]
fn alpha_kind(fmt: BaseFormat) -> (bool, bool) {
    use BaseFormat::*;
    (
        fmt == Alpha,
        matches!(fmt, Alpha | LuminanceAlpha | Intensity | Rgba),
    )
}

/// GL_REPLACE (Table 16.2).
struct ReplaceEnv;
impl Env for ReplaceEnv {
    #[inline(always)]
    fn apply<C: Chan>(_: &Combine, fmt: BaseFormat, inp: &Inputs<'_, C>) -> Rgba<C> {
        let (p, s) = (*inp.previous, *inp.texel);
        let (alpha_only, has_alpha) = alpha_kind(fmt);
        let a = if has_alpha { s.a } else { p.a };
        if alpha_only { p } else { s }.alpha(a)
    }
}

/// GL_MODULATE (Table 16.2).
struct ModulateEnv;
impl Env for ModulateEnv {
    #[inline(always)]
    fn apply<C: Chan>(_: &Combine, fmt: BaseFormat, inp: &Inputs<'_, C>) -> Rgba<C> {
        let (p, s) = (*inp.previous, *inp.texel);
        let (alpha_only, has_alpha) = alpha_kind(fmt);
        let a = if has_alpha { p.a * s.a } else { p.a };
        if alpha_only {
            p.alpha(a)
        } else {
            p.rgb_with(s, a, |x, y| x * y)
        }
    }
}

/// GL_DECAL (Table 16.2; undefined formats pass the colour through).
struct DecalEnv;
impl Env for DecalEnv {
    #[inline(always)]
    fn apply<C: Chan>(_: &Combine, fmt: BaseFormat, inp: &Inputs<'_, C>) -> Rgba<C> {
        use BaseFormat::*;
        let (p, s) = (*inp.previous, *inp.texel);
        let one = C::splat(1.0);
        match fmt {
            Rgba => p.rgb_with(s, p.a, |x, y| x * (one - s.a) + y * s.a),
            Rgb | Rg | Red => s.alpha(p.a),
            _ => p,
        }
    }
}

/// GL_BLEND (Table 16.3).
struct BlendEnv;
impl Env for BlendEnv {
    #[inline(always)]
    fn apply<C: Chan>(_: &Combine, fmt: BaseFormat, inp: &Inputs<'_, C>) -> Rgba<C> {
        use BaseFormat::*;
        let (p, s, c) = (*inp.previous, *inp.texel, *inp.constant);
        let one = C::splat(1.0);
        let a = match fmt {
            Intensity => p.a * (one - s.a) + c.a * s.a,
            Alpha | LuminanceAlpha | Rgba => p.a * s.a,
            _ => p.a,
        };
        if fmt == Alpha {
            p.alpha(a)
        } else {
            let pc = p.rgb_with(s, a, |x, y| x * (one - y));
            let cc = c.rgb_with(s, a, |x, y| x * y);
            pc.rgb_with(cc, a, |x, y| x + y)
        }
    }
}

/// GL_ADD (Table 16.3).
struct AddEnv;
impl Env for AddEnv {
    #[inline(always)]
    fn apply<C: Chan>(_: &Combine, fmt: BaseFormat, inp: &Inputs<'_, C>) -> Rgba<C> {
        use BaseFormat::*;
        let (p, s) = (*inp.previous, *inp.texel);
        let a = match fmt {
            Intensity => p.a + s.a,
            Alpha | LuminanceAlpha | Rgba => p.a * s.a,
            _ => p.a,
        };
        if fmt == Alpha {
            p.alpha(a)
        } else {
            p.rgb_with(s, a, |x, y| x + y)
        }
    }
}

/// GL_COMBINE (Tables 16.4-16.6); the format does not enter.
struct CombineEnv;
impl Env for CombineEnv {
    #[inline(always)]
    fn apply<C: Chan>(cb: &Combine, _: BaseFormat, inp: &Inputs<'_, C>) -> Rgba<C> {
        combine(cb, inp)
    }
}

// The helpers of COMBINE are inlined into their environment (`env_avx2` compiles it for
// AVX2): out of line, they were compiled for the baseline and called per block.
#[inline(always)]
fn source<C: Chan>(s: Source, inp: &Inputs<'_, C>) -> Rgba<C> {
    match s {
        Source::Texture => *inp.texel,
        // Referencing a disabled unit is undefined in GL; textura reads it as the previous colour.
        Source::TextureUnit(n) => match inp.units.get(n) {
            Some(c) if inp.active >> n & 1 == 1 => *c,
            _ => *inp.previous,
        },
        Source::Constant => *inp.constant,
        Source::PrimaryColor => *inp.primary,
        Source::Previous => *inp.previous,
    }
}

/// An RGB operand, clamped (its alpha is unused).
#[inline(always)]
fn operand_rgb<C: Chan>(op: Operand, c: Rgba<C>) -> Rgba<C> {
    let one = C::splat(1.0);
    match op {
        Operand::SrcColor => c,
        Operand::OneMinusSrcColor => Rgba::splat(one).rgb_with(c, c.a, |x, y| x - y),
        Operand::SrcAlpha => Rgba::splat(c.a),
        Operand::OneMinusSrcAlpha => Rgba::splat(one - c.a),
    }
    .clamp01()
}

#[inline(always)]
fn operand_alpha<C: Chan>(op: Operand, c: Rgba<C>) -> C {
    match op {
        Operand::SrcColor | Operand::SrcAlpha => c.a,
        Operand::OneMinusSrcColor | Operand::OneMinusSrcAlpha => C::splat(1.0) - c.a,
    }
    .clamp01()
}

/// Argument `k` of COMBINE's RGB function (Table 16.5).
#[inline(always)]
fn rgb_arg<C: Chan>(cb: &Combine, inp: &Inputs<'_, C>, k: usize) -> Rgba<C> {
    operand_rgb(cb.op_rgb[k], source(cb.src_rgb[k], inp))
}

/// Argument `k` of COMBINE's alpha function (Table 16.6).
#[inline(always)]
fn alpha_arg<C: Chan>(cb: &Combine, inp: &Inputs<'_, C>, k: usize) -> C {
    operand_alpha(cb.op_alpha[k], source(cb.src_alpha[k], inp))
}

/// Table 16.4 with the arguments of Tables 16.5 and 16.6.
#[inline(always)]
fn combine<C: Chan>(cb: &Combine, inp: &Inputs<'_, C>) -> Rgba<C> {
    let arg = |k: usize| rgb_arg(cb, inp, k);
    let arga = |k: usize| alpha_arg(cb, inp, k);
    let (one, half) = (C::splat(1.0), C::splat(0.5));
    let z = C::splat(0.0);
    let rgb = match cb.rgb {
        CombineFn::Replace => arg(0),
        CombineFn::Modulate => arg(0).rgb_with(arg(1), z, |x, y| x * y),
        CombineFn::Add => arg(0).rgb_with(arg(1), z, |x, y| x + y),
        CombineFn::AddSigned => arg(0).rgb_with(arg(1), z, |x, y| x + y - half),
        CombineFn::Interpolate => {
            let a2 = arg(2);
            let lhs = arg(0).rgb_with(a2, z, |x, y| x * y);
            let rhs = arg(1).rgb_with(a2, z, |x, y| x * (one - y));
            lhs.rgb_with(rhs, z, |x, y| x + y)
        }
        CombineFn::Subtract => arg(0).rgb_with(arg(1), z, |x, y| x - y),
        CombineFn::Dot3Rgb | CombineFn::Dot3Rgba => {
            // 4 ((r0 - 1/2)(r1 - 1/2) + (g0 - 1/2)(g1 - 1/2) + (b0 - 1/2)(b1 - 1/2)).
            let (a, b) = (arg(0), arg(1));
            let d = (a.r - half) * (b.r - half)
                + (a.g - half) * (b.g - half)
                + (a.b - half) * (b.b - half);
            Rgba::splat(C::splat(4.0) * d)
        }
    };
    let rgb_scale = C::splat(cb.rgb_scale);
    if cb.rgb == CombineFn::Dot3Rgba {
        return Rgba::splat((rgb.r * rgb_scale).clamp01());
    }
    let a = match cb.alpha {
        CombineFn::Replace => arga(0),
        CombineFn::Modulate => arga(0) * arga(1),
        CombineFn::Add => arga(0) + arga(1),
        CombineFn::AddSigned => arga(0) + arga(1) - half,
        CombineFn::Interpolate => arga(0) * arga(2) + arga(1) * (one - arga(2)),
        CombineFn::Subtract => arga(0) - arga(1),
        // DOT3 is not a valid alpha function; treated as MODULATE's default.
        CombineFn::Dot3Rgb | CombineFn::Dot3Rgba => arga(0) * arga(1),
    };
    let scaled = rgb.rgb_with(rgb, z, |x, _| (x * rgb_scale).clamp01());
    scaled.alpha((a * C::splat(cb.alpha_scale)).clamp01())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::names::Named;
    use BaseFormat::*;

    const CP: Vec4 = Vec4::new(0.5, 0.25, 1.0, 0.5);
    const CS: Vec4 = Vec4::new(0.2, 0.4, 0.6, 0.8);
    const CC: Vec4 = Vec4::new(1.0, 0.0, 0.5, 0.25);

    fn run(mode: EnvMode, fmt: BaseFormat) -> Vec4 {
        // The texel as the sampler returns it for this format (Table 16.1 expansion).
        let texel = fmt.expand(CS);
        apply(
            &mode,
            fmt,
            &EnvInputs {
                previous: CP,
                primary: CP,
                texel,
                units: &[],
                constant: CC,
            },
        )
    }

    fn close(a: Vec4, b: Vec4) {
        assert!((a - b).abs().max_element() < 1e-6, "{a} vs {b}");
    }

    #[test]
    fn tables_16_2_and_16_3() {
        let l = 0.2; // luminance/intensity = R of the source
                     // REPLACE
        close(run(EnvMode::Replace, Alpha), Vec4::new(0.5, 0.25, 1.0, 0.8));
        close(run(EnvMode::Replace, Luminance), Vec4::new(l, l, l, 0.5));
        close(
            run(EnvMode::Replace, LuminanceAlpha),
            Vec4::new(l, l, l, 0.8),
        );
        close(run(EnvMode::Replace, Intensity), Vec4::new(l, l, l, l));
        close(run(EnvMode::Replace, Rgb), Vec4::new(0.2, 0.4, 0.6, 0.5));
        close(run(EnvMode::Replace, Rgba), CS);
        // MODULATE
        close(
            run(EnvMode::Modulate, Alpha),
            Vec4::new(0.5, 0.25, 1.0, 0.4),
        );
        close(
            run(EnvMode::Modulate, Luminance),
            Vec4::new(0.5 * l, 0.25 * l, l, 0.5),
        );
        close(
            run(EnvMode::Modulate, Intensity),
            Vec4::new(0.5 * l, 0.25 * l, l, 0.5 * l),
        );
        close(run(EnvMode::Modulate, Rgb), Vec4::new(0.1, 0.1, 0.6, 0.5));
        close(run(EnvMode::Modulate, Rgba), Vec4::new(0.1, 0.1, 0.6, 0.4));
        // DECAL
        close(run(EnvMode::Decal, Rgb), Vec4::new(0.2, 0.4, 0.6, 0.5));
        close(
            run(EnvMode::Decal, Rgba),
            Vec4::new(
                0.5 * 0.2 + 0.2 * 0.8,
                0.25 * 0.2 + 0.4 * 0.8,
                1.0 * 0.2 + 0.6 * 0.8,
                0.5,
            ),
        );
        // BLEND: C_p(1 - C_s) + C_c C_s
        let blend = |p: f32, s: f32, c: f32| p * (1.0 - s) + c * s;
        close(
            run(EnvMode::Blend, Rgb),
            Vec4::new(
                blend(0.5, 0.2, 1.0),
                blend(0.25, 0.4, 0.0),
                blend(1.0, 0.6, 0.5),
                0.5,
            ),
        );
        close(
            run(EnvMode::Blend, Rgba),
            Vec4::new(
                blend(0.5, 0.2, 1.0),
                blend(0.25, 0.4, 0.0),
                blend(1.0, 0.6, 0.5),
                0.4,
            ),
        );
        close(
            run(EnvMode::Blend, Intensity),
            Vec4::new(
                blend(0.5, l, 1.0),
                blend(0.25, l, 0.0),
                blend(1.0, l, 0.5),
                blend(0.5, l, 0.25),
            ),
        );
        close(run(EnvMode::Blend, Alpha), Vec4::new(0.5, 0.25, 1.0, 0.4));
        // ADD (clamped)
        close(run(EnvMode::Add, Rgba), Vec4::new(0.7, 0.65, 1.0, 0.4));
        close(run(EnvMode::Add, Intensity), Vec4::new(0.7, 0.45, 1.0, 0.7));
        close(run(EnvMode::Add, Luminance), Vec4::new(0.7, 0.45, 1.0, 0.5));
    }

    #[test]
    fn eight_lanes_equal_one_at_a_time() {
        // Every mode (COMBINE with a non-default state too) on every format: the eight-lane
        // function `env_lanes` picks gives, lane by lane, what `apply` gives.
        let cb = Combine {
            rgb: CombineFn::Interpolate,
            alpha: CombineFn::AddSigned,
            src_rgb: [Source::Texture, Source::PrimaryColor, Source::Constant],
            op_rgb: [
                Operand::OneMinusSrcColor,
                Operand::SrcColor,
                Operand::SrcAlpha,
            ],
            rgb_scale: 2.0,
            ..Combine::default()
        };
        let modes = [
            EnvMode::Replace,
            EnvMode::Modulate,
            EnvMode::Decal,
            EnvMode::Blend,
            EnvMode::Add,
            EnvMode::Combine(Combine::default()),
            EnvMode::Combine(cb),
        ];
        let v = |k: usize, i: usize| ((k * 37 + i * 11) % 17) as f32 / 16.0;
        let col = |k: usize, i: usize| Vec4::new(v(k, i), v(k + 1, i), v(k + 2, i), v(k + 3, i));
        let lanes = |k: usize| super::Rgba {
            r: F8(std::array::from_fn(|i| v(k, i))),
            g: F8(std::array::from_fn(|i| v(k + 1, i))),
            b: F8(std::array::from_fn(|i| v(k + 2, i))),
            a: F8(std::array::from_fn(|i| v(k + 3, i))),
        };
        for mode in modes {
            for &fmt in BaseFormat::ALL {
                let cb = match mode {
                    EnvMode::Combine(cb) => cb,
                    _ => Combine::default(),
                };
                let inp = Inputs {
                    previous: &lanes(0),
                    primary: &lanes(4),
                    texel: &lanes(8),
                    units: &[],
                    active: 0,
                    constant: &lanes(12),
                };
                let out = env_lanes(&mode)(&cb, fmt, &inp, true);
                for i in 0..8 {
                    let one = apply(
                        &mode,
                        fmt,
                        &EnvInputs {
                            previous: col(0, i),
                            primary: col(4, i),
                            texel: col(8, i),
                            units: &[],
                            constant: col(12, i),
                        },
                    );
                    let lane = Vec4::new(out.r.0[i], out.g.0[i], out.b.0[i], out.a.0[i]);
                    assert_eq!(lane, one, "{mode:?} on {fmt:?}, lane {i}");
                }
            }
        }
    }

    #[test]
    fn combine_functions() {
        let c = |rgb, alpha| {
            EnvMode::Combine(Combine {
                rgb,
                alpha,
                ..Combine::default()
            })
        };
        // Defaults: Arg0 = texture, Arg1 = previous, Arg2 = constant (alpha operand for rgb).
        close(run(c(CombineFn::Replace, CombineFn::Replace), Rgba), CS);
        close(
            run(c(CombineFn::Modulate, CombineFn::Modulate), Rgba),
            Vec4::new(0.1, 0.1, 0.6, 0.4),
        );
        close(
            run(c(CombineFn::AddSigned, CombineFn::AddSigned), Rgba),
            Vec4::new(0.2, 0.15, 1.0, 0.8),
        );
        close(
            run(c(CombineFn::Subtract, CombineFn::Subtract), Rgba),
            Vec4::new(0.0, 0.15, 0.0, 0.3),
        );
        // INTERPOLATE with Arg2 = constant alpha 0.25: 0.25 * tex + 0.75 * prev.
        let want = CS.truncate() * 0.25 + CP.truncate() * 0.75;
        close(
            run(c(CombineFn::Interpolate, CombineFn::Interpolate), Rgba),
            want.extend(0.8 * 0.25 + 0.5 * 0.75),
        );
        // DOT3: 4((0.2-.5)(0.5-.5) + (0.4-.5)(0.25-.5) + (0.6-.5)(1-.5)) = 4(0 + 0.025 + 0.05) = 0.3
        close(
            run(c(CombineFn::Dot3Rgb, CombineFn::Replace), Rgba),
            Vec4::new(0.3, 0.3, 0.3, 0.8),
        );
        close(
            run(c(CombineFn::Dot3Rgba, CombineFn::Replace), Rgba),
            Vec4::splat(0.3),
        );
        // Scale and operands.
        let m = EnvMode::Combine(Combine {
            rgb: CombineFn::Replace,
            op_rgb: [
                Operand::OneMinusSrcColor,
                Operand::SrcColor,
                Operand::SrcAlpha,
            ],
            rgb_scale: 2.0,
            ..Combine::default()
        });
        close(run(m, Rgba), Vec4::new(1.0, 1.0, 0.8, 0.4));
    }
}
