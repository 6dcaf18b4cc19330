//! Texture environments: how a texture unit combines its texel with the incoming colour
//! (GL 4.6 compatibility section 16.1, Tables 16.1-16.6).
//!
//! `C_p`/`A_p` is the previous unit's result (the fragment's primary colour for unit 0),
//! `C_s`/`A_s` the texture's base colour (Table 16.1; textura stores texels expanded so
//! this is the sampled RGBA), `C_c`/`A_c` the TEXTURE_ENV_COLOR, `C_v`/`A_v` the result.

use glam::{Vec3, Vec4, Vec4Swizzles};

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
    use BaseFormat::*;
    let (cp, ap) = (inp.previous.xyz(), inp.previous.w);
    let (cs, a_s) = (inp.texel.xyz(), inp.texel.w);
    let (cc, ac) = (inp.constant.xyz(), inp.constant.w);
    let alpha_only = fmt == Alpha;
    let has_alpha = matches!(fmt, Alpha | LuminanceAlpha | Intensity | Rgba);
    let out = match mode {
        EnvMode::Replace => {
            let c = if alpha_only { cp } else { cs };
            c.extend(if has_alpha { a_s } else { ap })
        }
        EnvMode::Modulate => {
            let c = if alpha_only { cp } else { cp * cs };
            c.extend(if has_alpha { ap * a_s } else { ap })
        }
        EnvMode::Decal => match fmt {
            Rgba => (cp * (1.0 - a_s) + cs * a_s).extend(ap),
            Rgb | Rg | Red => cs.extend(ap),
            _ => inp.previous,
        },
        EnvMode::Blend => {
            let c = if alpha_only {
                cp
            } else {
                cp * (Vec3::ONE - cs) + cc * cs
            };
            let a = match fmt {
                Intensity => ap * (1.0 - a_s) + ac * a_s,
                Alpha | LuminanceAlpha | Rgba => ap * a_s,
                _ => ap,
            };
            c.extend(a)
        }
        EnvMode::Add => {
            let c = if alpha_only { cp } else { cp + cs };
            let a = match fmt {
                Intensity => ap + a_s,
                Alpha | LuminanceAlpha | Rgba => ap * a_s,
                _ => ap,
            };
            c.extend(a)
        }
        EnvMode::Combine(cb) => combine(cb, inp),
    };
    out.clamp(Vec4::ZERO, Vec4::ONE)
}

fn source(s: Source, inp: &EnvInputs<'_>) -> Vec4 {
    match s {
        Source::Texture => inp.texel,
        // Referencing a disabled unit is undefined in GL; textura reads it as the previous colour.
        Source::TextureUnit(n) => inp.units.get(n).copied().flatten().unwrap_or(inp.previous),
        Source::Constant => inp.constant,
        Source::PrimaryColor => inp.primary,
        Source::Previous => inp.previous,
    }
}

fn operand_rgb(op: Operand, c: Vec4) -> Vec3 {
    match op {
        Operand::SrcColor => c.xyz(),
        Operand::OneMinusSrcColor => Vec3::ONE - c.xyz(),
        Operand::SrcAlpha => Vec3::splat(c.w),
        Operand::OneMinusSrcAlpha => Vec3::splat(1.0 - c.w),
    }
}

fn operand_alpha(op: Operand, c: Vec4) -> f32 {
    match op {
        Operand::SrcColor | Operand::SrcAlpha => c.w,
        Operand::OneMinusSrcColor | Operand::OneMinusSrcAlpha => 1.0 - c.w,
    }
}

/// Table 16.4 with the arguments of Tables 16.5 and 16.6.
fn combine(cb: &Combine, inp: &EnvInputs<'_>) -> Vec4 {
    let arg = |k: usize| {
        operand_rgb(cb.op_rgb[k], source(cb.src_rgb[k], inp)).clamp(Vec3::ZERO, Vec3::ONE)
    };
    let arga =
        |k: usize| operand_alpha(cb.op_alpha[k], source(cb.src_alpha[k], inp)).clamp(0.0, 1.0);
    let half = Vec3::splat(0.5);
    let dot3 = |a: Vec3, b: Vec3| 4.0 * (a - half).dot(b - half);
    let rgb = match cb.rgb {
        CombineFn::Replace => arg(0),
        CombineFn::Modulate => arg(0) * arg(1),
        CombineFn::Add => arg(0) + arg(1),
        CombineFn::AddSigned => arg(0) + arg(1) - half,
        CombineFn::Interpolate => arg(0) * arg(2) + arg(1) * (Vec3::ONE - arg(2)),
        CombineFn::Subtract => arg(0) - arg(1),
        CombineFn::Dot3Rgb | CombineFn::Dot3Rgba => Vec3::splat(dot3(arg(0), arg(1))),
    };
    if cb.rgb == CombineFn::Dot3Rgba {
        let v = (rgb.x * cb.rgb_scale).clamp(0.0, 1.0);
        return Vec4::splat(v);
    }
    let a = match cb.alpha {
        CombineFn::Replace => arga(0),
        CombineFn::Modulate => arga(0) * arga(1),
        CombineFn::Add => arga(0) + arga(1),
        CombineFn::AddSigned => arga(0) + arga(1) - 0.5,
        CombineFn::Interpolate => arga(0) * arga(2) + arga(1) * (1.0 - arga(2)),
        CombineFn::Subtract => arga(0) - arga(1),
        // DOT3 is not a valid alpha function; treated as MODULATE's default.
        CombineFn::Dot3Rgb | CombineFn::Dot3Rgba => arga(0) * arga(1),
    };
    ((rgb * cb.rgb_scale).clamp(Vec3::ZERO, Vec3::ONE)).extend((a * cb.alpha_scale).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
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
