//! Light maps, baked: the lecture's "pre-compute canonical light effects as texture maps".
//!
//! For each texel of an object's light-map coordinates (set 1), the baker computes the light
//! arriving there as GL's lighting equation counts it, without the object's own material:
//!
//! ```text
//! E = a_cs + sum_i att_i spot_i (a_cli + V_i max(N.VP_i, 0) d_cli) + indirect
//! ```
//!
//! with `V_i` the light's visibility (a shadow ray through a [`bvh::Bvh`] of the scene's
//! triangles), so that MODULATE by the object's texture (reflectance x irradiance =
//! radiosity) reproduces GL's per-fragment diffuse lighting where nothing is occluded. The
//! indirect part is path traced: cosine-weighted rays from the texel; at each hit the
//! surface's radiosity `B = emission + albedo x E(hit)` (its material's diffuse colour times
//! its unit-0 texture, and its GL emission, which makes it an area light), continued for
//! `bounces` bounces. With cosine-weighted sampling the mean of `B` over the rays is the
//! irradiance, in the same units as the direct terms.
//!
//! Deterministic: each texel's random numbers come from a hash of the seed, the texel and the
//! sample, so the image is the same for any thread count.

pub mod bvh;
pub mod chart;

use std::sync::atomic::{AtomicU64, Ordering};

use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::pipeline::Light;
use crate::sampler::{BoundTexture, Footprint};
use crate::texture::Image;
use bvh::Bvh;

/// How a surface reflects: its diffuse colour, times a texture at its coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Albedo {
    /// The material's diffuse colour.
    pub diffuse: Vec3,
    /// A texture (index into [`BakeScene::textures`]) and the triangle's coordinates in it.
    pub texture: Option<(usize, [Vec2; 3])>,
}

/// One triangle of the scene as rays see it (its positions are in the [`Bvh`]).
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    /// World-space vertex normals.
    pub normals: [Vec3; 3],
    /// Its reflectance.
    pub albedo: Albedo,
    /// Its GL emission: light it sends out (an area light).
    pub emission: Vec3,
}

/// Everything light bounces off, in world space.
pub struct BakeScene<'a> {
    /// The triangles.
    pub bvh: Bvh,
    /// Their shading, in the same order.
    pub surfaces: Vec<Surface>,
    /// GL's lights, positions and spot directions in world space.
    pub lights: Vec<Light>,
    /// LIGHT_MODEL_AMBIENT.
    pub ambient: Vec3,
    /// The surfaces' textures.
    pub textures: Vec<BoundTexture<'a>>,
}

/// The triangles of the object being baked, world space, with their light-map coordinates.
#[derive(Clone, Debug, Default)]
pub struct Target {
    /// Each triangle's positions, normals and set-1 coordinates.
    pub triangles: Vec<([Vec3; 3], [Vec3; 3], [Vec2; 3])>,
}

/// How a bake samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The light map's width and height.
    pub size: u32,
    /// Paths per texel for the indirect light (direct light is exact per texel).
    pub samples: u32,
    /// Bounces of indirect light (0: direct and ambient only).
    pub bounces: u32,
    /// Texels of dilation around the charts (Blender's bake margin).
    pub margin: u32,
    /// The seed of the random numbers.
    pub seed: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            size: 256,
            samples: 64,
            bounces: 2,
            margin: 4,
            seed: 1,
        }
    }
}

/// A baked light map.
#[derive(Clone, Debug)]
pub struct Baked {
    /// The irradiance per texel, float RGB (alpha 1), row 0 = t 0.
    pub image: Image,
    /// Which texels lie in a chart (before dilation).
    pub covered: Vec<bool>,
    /// Rays traced (shadow and path rays).
    pub rays: u64,
}

/// Largest light map side.
pub const MAX_SIZE: u32 = 8192;

/// Offset of ray origins along the normal, against self-intersection.
const EPS: f32 = 1e-4;

/// The nearest hit a ray takes (its origin is already off its surface by [`EPS`]): near zero,
/// so that a corner's other wall, closer than `EPS`, is not skipped.
const T_MIN: f32 = 1e-7;

impl BakeScene<'_> {
    /// GL's direct terms at `p` (normal `n`), each light's diffuse part shadowed.
    fn direct(&self, p: Vec3, n: Vec3, rays: &mut u64) -> Vec3 {
        let mut e = self.ambient;
        let o = p + n * EPS;
        for l in &self.lights {
            let (vp, k, dist) = l.toward(p);
            if k <= 0.0 {
                continue;
            }
            e += k * l.ambient.truncate();
            let ndl = n.dot(vp);
            if ndl > 0.0 {
                *rays += 1;
                let far = if dist.is_finite() {
                    dist - 2.0 * EPS
                } else {
                    f32::INFINITY
                };
                if !self.bvh.occluded(o, vp, T_MIN, far) {
                    e += k * ndl * l.diffuse.truncate();
                }
            }
        }
        e
    }

    /// The radiosity seen along the ray `o + t d`, with `depth` bounces left.
    fn radiosity(&self, o: Vec3, d: Vec3, depth: u32, rng: &mut Rng, rays: &mut u64) -> Vec3 {
        *rays += 1;
        let Some(h) = self.bvh.closest(o, d, T_MIN, f32::INFINITY) else {
            return Vec3::ZERO;
        };
        let s = &self.surfaces[h.triangle];
        let w = Vec3::new(1.0 - h.u - h.v, h.u, h.v);
        let mut n =
            (s.normals[0] * w.x + s.normals[1] * w.y + s.normals[2] * w.z).normalize_or_zero();
        if n.dot(d) > 0.0 {
            n = -n;
        }
        let q = o + d * h.t;
        let albedo = match s.albedo.texture {
            None => s.albedo.diffuse,
            Some((k, uv)) => {
                let st = uv[0] * w.x + uv[1] * w.y + uv[2] * w.z;
                let fp = Footprint {
                    st,
                    d_dx: Vec2::ZERO,
                    d_dy: Vec2::ZERO,
                };
                s.albedo.diffuse * self.textures[k].sample(&fp, 0.0).truncate()
            }
        };
        let mut e = self.direct(q, n, rays);
        if depth > 1 {
            e += self.radiosity(q + n * EPS, rng.cosine(n), depth - 1, rng, rays);
        }
        s.emission + albedo * e
    }

    /// The irradiance at `p` (normal `n`): direct, then `samples` paths of `bounces`.
    fn irradiance(&self, p: Vec3, n: Vec3, set: &Settings, rng: &mut Rng, rays: &mut u64) -> Vec3 {
        let mut e = self.direct(p, n, rays);
        if set.bounces > 0 && set.samples > 0 {
            let mut sum = Vec3::ZERO;
            for _ in 0..set.samples {
                sum += self.radiosity(p + n * EPS, rng.cosine(n), set.bounces, rng, rays);
            }
            e += sum / set.samples as f32;
        }
        e
    }
}

/// Bakes `target`'s light map in `scene`; `progress` is told the rows done as they finish.
pub fn bake(
    scene: &BakeScene<'_>,
    target: &Target,
    set: &Settings,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Baked> {
    if !(1..=MAX_SIZE).contains(&set.size) {
        return Err(Error::invalid(
            "bake size",
            format!("{} is outside 1..={MAX_SIZE}", set.size),
        ));
    }
    let n = set.size;
    let points = chart::texels(target, n);
    let rays = AtomicU64::new(0);
    let done = AtomicU64::new(0);
    let rows: Vec<Vec<Vec4>> = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut r = 0u64;
            let row = (0..n)
                .map(|i| match points[(j * n + i) as usize] {
                    None => Vec4::ZERO,
                    Some((p, nn)) => {
                        let mut rng = Rng::new(set.seed, j * n + i);
                        scene.irradiance(p, nn, set, &mut rng, &mut r).extend(1.0)
                    }
                })
                .collect();
            rays.fetch_add(r, Ordering::Relaxed);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            row
        })
        .collect();
    let covered: Vec<bool> = points.iter().map(Option::is_some).collect();
    let mut texels = rows.concat();
    chart::dilate(&mut texels, &covered, n, set.margin);
    // Texels no chart reaches, even after dilation, are black and opaque like the rest.
    for t in texels.iter_mut().filter(|t| t.w == 0.0) {
        t.w = 1.0;
    }
    Ok(Baked {
        image: Image::new(n, n, texels)?,
        covered,
        rays: rays.into_inner(),
    })
}

/// A small random number generator (xorshift, seeded by a hash of the seed and the texel).
struct Rng(u32);

impl Rng {
    fn new(seed: u32, texel: u32) -> Self {
        let h = crate::texture::procedural::lowbias32(
            seed ^ crate::texture::procedural::lowbias32(texel.wrapping_add(0x9E37_79B9)),
        );
        Rng(h | 1)
    }

    fn next(&mut self) -> f32 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.0 = x;
        (x >> 8) as f32 / (1u32 << 24) as f32
    }

    /// A direction about `n` with density cos θ / π (Malley's method).
    fn cosine(&mut self, n: Vec3) -> Vec3 {
        let (u1, u2) = (self.next(), self.next());
        let r = u1.sqrt();
        let phi = std::f32::consts::TAU * u2;
        let (x, y, z) = (r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
        let (t, b) = n.any_orthonormal_pair();
        (t * x + b * y + n * z).normalize_or_zero()
    }
}
