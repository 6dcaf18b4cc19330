//! Fragment shading of a 2x2 quad: lighting (Phong), texture units with their environments,
//! the colour sum, then the per-fragment operations (alpha test, depth test, blending).

use glam::{Vec2, Vec3, Vec4, Vec4Swizzles};

use super::framebuffer::{from_rgba8, to_rgba8};
use super::state::{DrawState, Shading, MAX_UNITS};
use super::texenv::{self, EnvInputs};
use super::vertex::{vec3_at, vec4_at, EYE, NORMAL, NV, PRIMARY, SECONDARY, TEX};
use crate::sampler::Footprint;
use crate::texture::Target;

/// The four pixels of a quad, in the order (x, y), (x+1, y), (x, y+1), (x+1, y+1).
pub(crate) struct Quad {
    /// Covered (and, with early depth, passing the depth test).
    pub mask: [bool; 4],
    /// Interpolated attributes.
    pub attrs: [[f32; NV]; 4],
    /// Window depth.
    pub z: [f32; 4],
}

/// Fine derivatives inside the quad: d/dx from the pixel's row, d/dy from its column.
#[inline(always)]
fn derivs<T: Copy + std::ops::Sub<Output = T>>(v: &[T; 4], p: usize) -> (T, T) {
    let (row, col) = (p & 2, p & 1);
    (v[row + 1] - v[row], v[2 + col] - v[col])
}

/// Shades the covered pixels of a quad, returning their colours (before per-fragment ops).
pub(crate) fn shade(state: &DrawState<'_>, flat: Option<&[f32; NV]>, q: &Quad) -> [Vec4; 4] {
    let mut out = [Vec4::ZERO; 4];
    let mut primary = [Vec4::ZERO; 4];
    let mut secondary = [Vec4::ZERO; 4];
    for p in 0..4 {
        let a = flat.unwrap_or(&q.attrs[p]);
        (primary[p], secondary[p]) = (vec4_at(a, PRIMARY), vec4_at(a, SECONDARY));
        if let (Shading::Phong, Some(l)) = (state.shading, &state.lighting) {
            if q.mask[p] {
                // Two-sided lighting is off (GL's default): back faces are lit with the front normal.
                let n = vec3_at(&q.attrs[p], NORMAL).normalize_or_zero();
                let c = l.shade(&state.material, vec3_at(&q.attrs[p], EYE), n);
                (primary[p], secondary[p]) = (c.primary, c.secondary);
            }
        }
    }
    // Texture units: coordinates of all four pixels first (for the derivatives), then sampling
    // and the environment on the covered pixels.
    let mut sampled: [[Option<Vec4>; MAX_UNITS]; 4] = [[None; MAX_UNITS]; 4];
    for (u, unit) in state.units.iter().enumerate().take(MAX_UNITS) {
        if unit.texture.incomplete().is_some() {
            continue;
        }
        let tc: [Vec4; 4] = std::array::from_fn(|p| vec4_at(&q.attrs[p], TEX + 4 * u));
        match unit.texture.texture().target() {
            Target::CubeMap => {
                let d: [Vec3; 4] = std::array::from_fn(|p| tc[p].xyz());
                for p in 0..4 {
                    if q.mask[p] {
                        let (dx, dy) = derivs(&d, p);
                        sampled[p][u] = Some(unit.texture.sample_cube(d[p], dx, dy, unit.lod_bias));
                    }
                }
            }
            _ => {
                // Projective texturing: (s/q, t/q) (chapter 8 introduction).
                let st: [Vec2; 4] = std::array::from_fn(|p| Vec2::new(tc[p].x, tc[p].y) / tc[p].w);
                for p in 0..4 {
                    if q.mask[p] {
                        let (dx, dy) = derivs(&st, p);
                        sampled[p][u] = Some(unit.texture.sample(
                            &Footprint {
                                st: st[p],
                                d_dx: dx,
                                d_dy: dy,
                            },
                            unit.lod_bias,
                        ));
                    }
                }
            }
        }
    }
    for p in 0..4 {
        if !q.mask[p] {
            continue;
        }
        let mut c = primary[p];
        for (u, unit) in state.units.iter().enumerate().take(MAX_UNITS) {
            if let Some(texel) = sampled[p][u] {
                let inp = EnvInputs {
                    previous: c,
                    primary: primary[p],
                    texel,
                    units: &sampled[p],
                    constant: unit.env_color,
                };
                c = texenv::apply(&unit.env, unit.texture.texture().base_format(), &inp);
            }
        }
        // Colour sum (section 16.3): the secondary colour is added after texturing.
        out[p] = (c + secondary[p].xyz().extend(0.0)).clamp(Vec4::ZERO, Vec4::ONE);
    }
    out
}

/// Alpha test, depth test, blending and the writes for one fragment (chapter 17).
#[inline]
pub(crate) fn output(
    state: &DrawState<'_>,
    color: Vec4,
    z: f32,
    depth_tested: bool,
    dst: &mut [u8; 4],
    depth: &mut f32,
) {
    if let Some((func, reference)) = state.alpha_test {
        if !func.passes(color.w, reference.clamp(0.0, 1.0)) {
            return;
        }
    }
    if !depth_tested {
        if let Some(f) = state.depth_test {
            if !f.passes(z, *depth) {
                return;
            }
        }
    }
    let c = match state.blend {
        Some((sf, df)) => {
            let d = from_rgba8(*dst);
            (color * sf.of(color, d) + d * df.of(color, d)).clamp(Vec4::ZERO, Vec4::ONE)
        }
        None => color,
    };
    *dst = to_rgba8(c);
    if state.depth_test.is_some() && state.depth_write {
        *depth = z;
    }
}
