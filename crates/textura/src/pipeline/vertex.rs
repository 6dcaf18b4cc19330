//! The vertex stage: transform, lighting per vertex, texgen and the texture matrix
//! (GL 4.6 compatibility chapter 12), producing clip-space vertices with their attributes.

use glam::{Mat3, Vec3, Vec4, Vec4Swizzles};

use super::clip::ClipVertex;
use super::geometry::Vertex;
use super::mapped::{self, SpaceXf};
use super::state::{DrawState, Shading, MAX_UNITS};
use super::texgen::{self, TexGenInput};
use crate::mapping::Per;

/// Attribute slots: primary colour 0..4, then `(s, t, r, q)` of each texture unit, then the
/// secondary colour, the eye-space position and normal, the back-face colours (two-sided
/// lighting), the tangent frame and coordinates of a bump or normal map, padded to a
/// multiple of eight. The order puts what nearly every draw needs
/// first, so interpolation reads one contiguous run of whole eight-float chunks (one AVX
/// register each).
pub const NV: usize = 64;
/// First slot of the primary colour.
pub const PRIMARY: usize = 0;
/// First slot of texture unit 0's coordinates.
pub const TEX: usize = 4;
/// First slot of the secondary colour.
pub const SECONDARY: usize = TEX + 4 * MAX_UNITS;
/// First slot of the eye-space position.
pub const EYE: usize = SECONDARY + 4;
/// First slot of the eye-space normal.
pub const NORMAL: usize = EYE + 3;
/// First slot of the back-face primary colour (two-sided per-vertex lighting), then the
/// back-face secondary colour: a back-facing triangle takes them as its colours.
pub const BACK_PRIMARY: usize = NORMAL + 3;
/// First slot of the back-face secondary colour.
pub const BACK_SECONDARY: usize = BACK_PRIMARY + 4;

/// First slot of the eye-space tangent (a bump map's `dP/du`, a normal map's unit tangent).
pub const TANGENT: usize = BACK_SECONDARY + 4;
/// First slot of the eye-space bitangent (a bump map's `dP/dv`).
pub const BITANGENT: usize = TANGENT + 3;
/// The slot of a normal map's handedness (±1).
pub const HANDEDNESS: usize = BITANGENT + 3;
/// First slot of the bump or normal map's `(s, t)`.
pub const BUMP_ST: usize = HANDEDNESS + 1;

const _: () = assert!(BUMP_ST + 2 <= NV && NV.is_multiple_of(8));

/// The slots `a..b` as a mask (bit `c` for slot `c`), `a <= b <= NV`.
#[must_use]
pub(crate) const fn slot_range(a: usize, b: usize) -> u64 {
    if a >= b {
        return 0;
    }
    (u64::MAX >> (64 - b)) & !((1u64 << a) - 1)
}

/// A clip-space vertex with its attributes.
pub type Processed = ClipVertex<NV>;

/// The normal matrix: the inverse transpose of the modelview's upper 3x3 (section 12.1.1).
#[must_use]
pub fn normal_matrix(state: &DrawState<'_>) -> Mat3 {
    Mat3::from_mat4(state.eye_from_object).inverse().transpose()
}

/// What the vertex stage computes once per draw: the normal matrix and the spaces of the
/// units mapped per vertex.
pub struct PerDraw {
    /// The normal matrix ([`normal_matrix`]).
    pub normal: Mat3,
    spaces: [Option<SpaceXf>; MAX_UNITS],
}

impl PerDraw {
    /// The per-draw values of `state`.
    #[must_use]
    pub fn new(state: &DrawState<'_>) -> Self {
        let mut spaces = [None; MAX_UNITS];
        for (x, unit) in spaces.iter_mut().zip(&state.units) {
            *x = unit
                .mapping
                .filter(|m| m.per == Per::Vertex)
                .map(|m| m.space)
                .or(unit
                    .environment
                    .filter(|e| e.per == Per::Vertex)
                    .map(|e| e.space))
                .map(|space| SpaceXf::new(space, state));
        }
        PerDraw {
            normal: normal_matrix(state),
            spaces,
        }
    }
}

/// Runs the vertex stage on one vertex.
#[must_use]
pub fn process(state: &DrawState<'_>, pd: &PerDraw, v: &Vertex) -> Processed {
    let nm = &pd.normal;
    let object = v.position.extend(1.0);
    let eye = state.eye_from_object * object;
    let n = (*nm * v.normal).normalize_or_zero();
    let mut attrs = [0.0f32; NV];
    let (primary, secondary) = match (&state.lighting, state.shading) {
        (Some(l), Shading::Flat | Shading::Gouraud) => {
            let c = l.shade(&state.material, eye.xyz() / eye.w, n);
            if l.two_side {
                // The back colour: the back material with the normal reversed (12.2.1).
                let m = state.back_material.as_ref().unwrap_or(&state.material);
                let b = l.shade(m, eye.xyz() / eye.w, -n);
                attrs[BACK_PRIMARY..BACK_PRIMARY + 4].copy_from_slice(&b.primary.to_array());
                attrs[BACK_SECONDARY..BACK_SECONDARY + 4].copy_from_slice(&b.secondary.to_array());
            }
            (c.primary, c.secondary)
        }
        _ => (state.color.unwrap_or(v.color), Vec4::ZERO),
    };
    attrs[PRIMARY..PRIMARY + 4].copy_from_slice(&primary.to_array());
    attrs[SECONDARY..SECONDARY + 4].copy_from_slice(&secondary.to_array());
    attrs[EYE..EYE + 3].copy_from_slice(&(eye.xyz() / eye.w).to_array());
    attrs[NORMAL..NORMAL + 3].copy_from_slice(&n.to_array());
    if let Some(sf) = &state.surface {
        // Tangents are directions on the surface: they go to the eye by the modelview's
        // linear part (not the normal matrix).
        let m = glam::Mat3::from_mat4(state.eye_from_object);
        attrs[TANGENT..TANGENT + 3].copy_from_slice(&(m * v.tangent.truncate()).to_array());
        attrs[BITANGENT..BITANGENT + 3].copy_from_slice(&(m * v.bitangent).to_array());
        attrs[HANDEDNESS] = v.tangent.w;
        let st = v.texcoords.get(sf.texcoord).copied().unwrap_or(Vec4::W);
        attrs[BUMP_ST..BUMP_ST + 2].copy_from_slice(&[st.x, st.y]);
    }
    let inp = TexGenInput {
        object,
        eye,
        normal: n,
    };
    for (u, unit) in state.units.iter().enumerate().take(MAX_UNITS) {
        if let Some(um) = &unit.mapping {
            // Mapped units: the raw (s, t) per vertex (per fragment, nothing here); the
            // texture matrix is applied per fragment, after the seam is resolved.
            if let Some(xf) = &pd.spaces[u] {
                let tc = mapped::eval_vertex(um, xf, v.position, v.normal);
                attrs[TEX + 4 * u..TEX + 4 * u + 4].copy_from_slice(&tc.to_array());
            }
            continue;
        }
        if let Some(env) = &unit.environment {
            // Environment lookups per vertex: the direction, interpolated as GL interpolates
            // REFLECTION_MAP's (s, t, r); per fragment, nothing here.
            if let Some(xf) = &pd.spaces[u] {
                let d = mapped::env_vertex(env, xf, v.position, v.normal);
                attrs[TEX + 4 * u..TEX + 4 * u + 4].copy_from_slice(&d.extend(1.0).to_array());
            }
            continue;
        }
        let mut tc = v.texcoords.get(unit.texcoord).copied().unwrap_or(Vec4::W);
        for (c, g) in unit.texgen.iter().enumerate() {
            if let Some(g) = g {
                tc[c] = texgen::generate(g, c, &inp);
            }
        }
        let tc = unit.matrix * tc;
        attrs[TEX + 4 * u..TEX + 4 * u + 4].copy_from_slice(&tc.to_array());
    }
    ClipVertex {
        clip: state.clip_from_eye * eye,
        attrs,
    }
}

/// `Vec3` from three attribute slots.
#[inline(always)]
#[must_use]
pub fn vec3_at(a: &[f32], k: usize) -> Vec3 {
    Vec3::new(a[k], a[k + 1], a[k + 2])
}

/// `Vec4` from four attribute slots.
#[inline(always)]
#[must_use]
pub fn vec4_at(a: &[f32], k: usize) -> Vec4 {
    Vec4::new(a[k], a[k + 1], a[k + 2], a[k + 3])
}
