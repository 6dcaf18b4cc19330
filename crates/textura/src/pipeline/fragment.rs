//! Fragment shading, in stages over all the fragments one triangle leaves in one band:
//!
//! 1. (in [`super::rasterize_band`]) each 2x2 quad yields, per covered pixel, a [`Frag`] and
//!    per texture unit a footprint whose derivatives come from the quad's four pixels;
//! 2. [`resolve`] samples every unit's footprints in one batch (the sampler's eight-lane path),
//! 3. then per fragment: Phong lighting, the texture environments in unit order, the colour
//!    sum, and the per-fragment operations (alpha test, depth test, blending, writes).
//!
//! A triangle covers a pixel at most once, so deferring its fragments changes nothing.

use glam::{Vec2, Vec3, Vec4, Vec4Swizzles};

use super::framebuffer::{from_rgba8, to_rgba8};
use super::state::{DrawState, Shading, MAX_UNITS};
use super::texenv::{self, EnvInputs};
use super::vertex::{vec3_at, vec4_at, EYE, NORMAL, NV, PRIMARY, SECONDARY, TEX};
use crate::sampler::Footprint;
use crate::texture::Target;

/// One fragment waiting for its texels.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frag {
    /// Pixel index within the band.
    pub k: usize,
    /// Window depth.
    pub z: f32,
    /// Primary and secondary colour (before Phong lighting, if any).
    pub primary: Vec4,
    pub secondary: Vec4,
}

/// What Phong shading reads per fragment: the eye-space position and normal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Surface {
    pub eye: Vec3,
    pub normal: Vec3,
}

/// Per-band scratch, reused for every triangle: bounded by the band's pixel count.
#[derive(Default)]
pub(crate) struct Scratch {
    pub frags: Vec<Frag>,
    /// Per fragment, in the same order, when the shading is Phong (else empty).
    pub surfaces: Vec<Surface>,
    pub fps: [Vec<Footprint>; MAX_UNITS],
    pub dirs: [Vec<[Vec3; 3]>; MAX_UNITS],
    pub texels: [Vec<Vec4>; MAX_UNITS],
}

impl Scratch {
    pub fn clear(&mut self) {
        self.frags.clear();
        self.surfaces.clear();
        for u in 0..MAX_UNITS {
            self.fps[u].clear();
            self.dirs[u].clear();
        }
    }
}

/// Fine derivatives inside the quad: d/dx from the pixel's row, d/dy from its column
/// (pixels in the order (x, y), (x+1, y), (x, y+1), (x+1, y+1)).
#[inline(always)]
fn derivs<T: Copy + std::ops::Sub<Output = T>>(v: &[T; 4], p: usize) -> (T, T) {
    let (row, col) = (p & 2, p & 1);
    (v[row + 1] - v[row], v[2 + col] - v[col])
}

/// Stage 1 for one quad: records the covered pixels (`mask`) as fragments and their footprints.
#[inline(always)]
pub(crate) fn push_quad(
    state: &DrawState<'_>,
    flat: Option<&[f32; NV]>,
    attrs: &[[f32; NV]; 4],
    z: &[f32; 4],
    mask: [bool; 4],
    ks: [usize; 4],
    sc: &mut Scratch,
) {
    let phong = state.shading == Shading::Phong && state.lighting.is_some();
    for p in 0..4 {
        if mask[p] {
            let a = flat.unwrap_or(&attrs[p]);
            sc.frags.push(Frag {
                k: ks[p],
                z: z[p],
                primary: vec4_at(a, PRIMARY),
                secondary: vec4_at(a, SECONDARY),
            });
            if phong {
                sc.surfaces.push(Surface {
                    eye: vec3_at(&attrs[p], EYE),
                    normal: vec3_at(&attrs[p], NORMAL),
                });
            }
        }
    }
    for (u, unit) in state.units.iter().enumerate().take(MAX_UNITS) {
        if unit.texture.incomplete().is_some() {
            continue;
        }
        let tc: [Vec4; 4] = std::array::from_fn(|p| vec4_at(&attrs[p], TEX + 4 * u));
        if unit.texture.texture().target() == Target::CubeMap {
            let d: [Vec3; 4] = std::array::from_fn(|p| tc[p].xyz());
            for p in 0..4 {
                if mask[p] {
                    let (dx, dy) = derivs(&d, p);
                    sc.dirs[u].push([d[p], dx, dy]);
                }
            }
        } else {
            // Projective texturing: (s/q, t/q) (chapter 8 introduction).
            let st: [Vec2; 4] = std::array::from_fn(|p| Vec2::new(tc[p].x, tc[p].y) / tc[p].w);
            for p in 0..4 {
                if mask[p] {
                    let (dx, dy) = derivs(&st, p);
                    sc.fps[u].push(Footprint {
                        st: st[p],
                        d_dx: dx,
                        d_dy: dy,
                    });
                }
            }
        }
    }
}

/// Stages 2 and 3: sample, combine, write.
#[inline(always)]
pub(crate) fn resolve(
    state: &DrawState<'_>,
    sc: &mut Scratch,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
    depth_tested: bool,
) {
    let n = sc.frags.len();
    if n == 0 {
        return;
    }
    let mut active = [false; MAX_UNITS];
    for (u, unit) in state.units.iter().enumerate().take(MAX_UNITS) {
        if unit.texture.incomplete().is_some() {
            continue;
        }
        active[u] = true;
        let out = &mut sc.texels[u];
        out.clear();
        out.resize(n, Vec4::ZERO);
        if unit.texture.texture().target() == Target::CubeMap {
            for (o, d) in out.iter_mut().zip(&sc.dirs[u]) {
                *o = unit.texture.sample_cube(d[0], d[1], d[2], unit.lod_bias);
            }
        } else {
            unit.texture.sample_many(&sc.fps[u], unit.lod_bias, out);
        }
    }
    let phong = match (state.shading, &state.lighting) {
        (Shading::Phong, Some(l)) => Some(l),
        _ => None,
    };
    let units = state.units.len().min(MAX_UNITS);
    for (i, f) in sc.frags.iter().enumerate() {
        let (primary, secondary) = match (phong, sc.surfaces.get(i)) {
            // Two-sided lighting is off (GL's default): back faces are lit with the front normal.
            (Some(l), Some(sf)) => {
                let c = l.shade(&state.material, sf.eye, sf.normal.normalize_or_zero());
                (c.primary, c.secondary)
            }
            _ => (f.primary, f.secondary),
        };
        let mut sampled = [None; MAX_UNITS];
        for u in 0..units {
            if active[u] {
                sampled[u] = Some(sc.texels[u][i]);
            }
        }
        let mut c = primary;
        for (u, unit) in state.units.iter().enumerate().take(units) {
            if let Some(texel) = sampled[u] {
                let inp = EnvInputs {
                    previous: c,
                    primary,
                    texel,
                    units: &sampled,
                    constant: unit.env_color,
                };
                c = texenv::apply(&unit.env, unit.texture.texture().base_format(), &inp);
            }
        }
        // Colour sum (section 16.3): the secondary colour is added after texturing.
        let c = (c + secondary.xyz().extend(0.0)).clamp(Vec4::ZERO, Vec4::ONE);
        output(
            state,
            c,
            f.z,
            depth_tested,
            &mut color[f.k],
            &mut depth[f.k],
        );
    }
}

/// Alpha test, depth test, blending and the writes for one fragment (chapter 17).
#[inline(always)]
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
