//! Perturbed normals, per fragment: Blinn's bump mapping and normal mapping. The normal they
//! give is what the fragment is lit with and what its environment lookups reflect about.
//!
//! **Bump mapping** (Blinn 1978, the lecture's five steps). The surface is displaced along
//! its unit normal `N^` by a height `B(u, v)`: `P' = P + B N^`. Its tangents are then
//! `P'_u = S_u + B_u N^` and `P'_v = S_v + B_v N^` (dropping `B dN^/du`, small for small
//! bumps), and the new normal is their cross product:
//!
//! ```text
//! N' = S_u x S_v + B_u (N^ x S_v) + B_v (S_u x N^)
//!    = N + B_u (N^ x S_v) - B_v (N^ x S_u)
//! ```
//!
//! With an orthonormal frame (`S_u = U`, `S_v = V`, `N^ = U x V`): `N^ x V = -U` and
//! `N^ x U = V`, so `N' = N^ - B_u U - B_v V`: a height rising along +u tilts the normal
//! towards -u, away from the slope, as a real bump's near side faces away from its top. The
//! lecture's step 5 writes the two cross-product terms with the opposite signs, which tilts
//! the normal up the slope: the bumps look lit from the other side (`signs = "lecture"`
//! shows it). Here `N` is `|S_u x S_v| N^` (the interpolated normal, at the length of the
//! parameterisation's cross product, oriented as `N^` also where the texture is mirrored),
//! and `S_u`, `S_v` are made tangent to `N^` first.
//!
//! **Normal mapping**: a texel `c` holds a unit normal as `2c - 1`; in tangent space its
//! components are along the tangent `T`, the bitangent `B = w (N^ x T)` (MikkTSpace's, glTF's)
//! and `N^`; GL's and glTF's green points up the picture, DirectX's down. In object space it
//! is a normal of the object, carried to the eye by the normal matrix.

use glam::{Mat3, Vec3};

use super::interpolate::Block;
use super::raster::LANES;
use super::vertex::{BITANGENT, BUMP_ST, HANDEDNESS, NORMAL, TANGENT};
use crate::sampler::{BoundTexture, Sample8, Texels8};

/// What perturbs a draw's normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfaceKind {
    /// Blinn bump mapping: the texture is the height's gradient `(dh/du, dh/dv)` in red and
    /// green (per unit of the texture coordinates), and the height is `scale` times `h`.
    Bump {
        /// The displacement of a height of 1, in object units.
        scale: f32,
        /// Use the lecture's step-5 signs (wrong: the bumps look lit from the other side).
        lecture_signs: bool,
    },
    /// A normal map.
    Normal {
        /// glTF's `normalTexture.scale`: the map's x and y are multiplied by it.
        scale: f32,
        /// Tangent space (true) or object space (false).
        tangent_space: bool,
        /// DirectX's convention: the green channel points down the picture.
        green_down: bool,
    },
}

/// A draw's bump or normal map: the texture, how to read it, and the coordinate set it uses
/// (the vertices carry the matching tangent frame, [`crate::pipeline::Vertex::tangent`]).
#[derive(Clone)]
pub struct SurfaceMap<'a> {
    /// The gradient texture (bump) or the normal map, with its sampler.
    pub texture: BoundTexture<'a>,
    /// Bump or normal map.
    pub kind: SurfaceKind,
    /// The texture-coordinate set the map is addressed by.
    pub texcoord: usize,
}

/// The per-draw part of a surface map: its eight-lane lookup and the object-to-eye normal
/// matrix (for object-space normal maps).
#[derive(Clone, Copy)]
pub(crate) struct SurfacePlan {
    pub sample: Sample8,
    pub normal_matrix: Mat3,
}

/// The perturbed unit normals (eye space) of a block's eight lanes, as three lanes of x, y, z;
/// `texels` is the map sampled at the lanes' coordinates. A lane whose perturbed normal is
/// not finite keeps its interpolated one.
pub(crate) fn perturb8(
    kind: SurfaceKind,
    plan: &SurfacePlan,
    b: &Block,
    texels: &Texels8,
) -> [[f32; LANES]; 3] {
    let mut out = [[0.0; LANES]; 3];
    for i in 0..LANES {
        let n_hat = b.vec3(NORMAL, i).normalize_or_zero();
        let n = match kind {
            SurfaceKind::Bump {
                scale,
                lecture_signs,
            } => {
                let (su, sv) = (b.vec3(TANGENT, i), b.vec3(BITANGENT, i));
                let (su, sv) = (su - su.dot(n_hat) * n_hat, sv - sv.dot(n_hat) * n_hat);
                let cross = su.cross(sv);
                let sigma = if cross.dot(n_hat) < 0.0 { -1.0 } else { 1.0 };
                let (bu, bv) = (scale * texels[0][i], scale * texels[1][i]);
                if bu == 0.0 && bv == 0.0 {
                    // A flat height: the interpolated normal itself, bit for bit.
                    (out[0][i], out[1][i], out[2][i]) = (n_hat.x, n_hat.y, n_hat.z);
                    continue;
                }
                let d = bu * n_hat.cross(sv) - bv * n_hat.cross(su);
                let d = if lecture_signs { -d } else { d };
                cross.length() * n_hat + sigma * d
            }
            SurfaceKind::Normal {
                scale,
                tangent_space,
                green_down,
            } => {
                let c = Vec3::new(texels[0][i], texels[1][i], texels[2][i]) * 2.0 - 1.0;
                let c = Vec3::new(
                    c.x * scale,
                    if green_down { -c.y } else { c.y } * scale,
                    c.z,
                );
                if tangent_space && c.x == 0.0 && c.y == 0.0 {
                    // The flat normal (0, 0, 1): the interpolated normal itself.
                    (out[0][i], out[1][i], out[2][i]) = (n_hat.x, n_hat.y, n_hat.z);
                    continue;
                }
                if tangent_space {
                    let t = b.vec3(TANGENT, i);
                    let t = (t - t.dot(n_hat) * n_hat).normalize_or_zero();
                    let w = if b.a[HANDEDNESS][i] < 0.0 { -1.0 } else { 1.0 };
                    let bt = w * n_hat.cross(t);
                    c.x * t + c.y * bt + c.z * n_hat
                } else {
                    plan.normal_matrix * c
                }
            }
        };
        let n = n.normalize_or_zero();
        let n = if n == Vec3::ZERO || !n.is_finite() {
            n_hat
        } else {
            n
        };
        (out[0][i], out[1][i], out[2][i]) = (n.x, n.y, n.z);
    }
    out
}

/// The map's coordinates of a block's lanes: the interpolated `(s, t)` of its set.
#[inline(always)]
pub(crate) fn coords(b: &Block) -> ([f32; LANES], [f32; LANES]) {
    (b.a[BUMP_ST], b.a[BUMP_ST + 1])
}
