//! Baking a prepared scene's light maps ([`crate::bake`]): the scene's triangles in world
//! space as rays see them, its lights carried back from eye space to the world, and the
//! selected objects' light-map coordinates (set 1).

use glam::{Mat3, Vec2, Vec3, Vec4Swizzles};

use super::textures::Named;
use super::Prepared;
use crate::bake::{self, Albedo, BakeScene, Baked, Settings, Surface, Target};
use crate::error::{Error, Result};
use crate::pipeline::EnvMode;
use crate::scene::parse::Parsed;

/// The light-map coordinate set.
const SET: usize = 1;

impl Prepared {
    /// The names of the objects, in order.
    #[must_use]
    pub fn object_names(&self) -> Vec<String> {
        self.objects.iter().map(|o| o.name.clone()).collect()
    }

    /// Whether object `name` has light-map coordinates (texture coordinate set 1 that are not
    /// all the same).
    #[must_use]
    pub fn has_lightmap_coords(&self, name: &str) -> bool {
        self.objects.iter().filter(|o| o.name == name).any(|o| {
            let mut first = None;
            o.parts
                .iter()
                .flat_map(|p| p.mesh.vertices.iter())
                .any(|v| {
                    let c = v.texcoords[SET];
                    match first {
                        None => {
                            first = Some(c);
                            false
                        }
                        Some(f) => f != c,
                    }
                })
        })
    }

    /// Gives every object without light-map coordinates an unwrapped set 1
    /// ([`crate::scene::unwrap`]) for a `size x size` map; returns their names.
    pub fn unwrap_missing(&mut self, size: u32) -> Vec<String> {
        let missing: Vec<String> = self
            .object_names()
            .into_iter()
            .filter(|n| !self.has_lightmap_coords(n))
            .collect();
        for o in self
            .objects
            .iter_mut()
            .filter(|o| missing.contains(&o.name))
        {
            for part in &mut o.parts {
                crate::scene::unwrap::unwrap(&mut part.mesh, SET, size, 2);
            }
        }
        missing
    }

    /// Bakes the light map of each object named in `names`, in order; `progress` is told the
    /// rows done, counted over all of them.
    pub fn bake(
        &self,
        names: &[String],
        set: &Settings,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<(String, Baked)>> {
        for n in names {
            if !self.objects.iter().any(|o| &o.name == n) {
                return Err(Error::invalid(
                    "bake objects",
                    format!(
                        "no object named \"{n}\" (objects: {})",
                        self.object_names().join(", ")
                    ),
                ));
            }
            if !self.has_lightmap_coords(n) {
                return Err(Error::invalid(
                    format!("object \"{n}\""),
                    "has no light-map coordinates (texture coordinate set 1) to bake into: give its vertices texcoord1, or use a built-in primitive",
                ));
            }
        }
        // One pass over the parts: each triangle as rays see it, and the unit-0 textures its
        // albedo reads (bound once, after, since the binding borrows them).
        let mut textures = Vec::new();
        let mut tris = Vec::new();
        let mut surfaces = Vec::new();
        for o in &self.objects {
            for part in &o.parts {
                let textured = part
                    .units
                    .first()
                    .filter(|u| matches!(u.env, EnvMode::Modulate | EnvMode::Replace));
                if let Some(u) = textured {
                    textures.push((u.texture.clone(), u.sampler));
                }
                let (diffuse, emission) = if o.lighting {
                    (part.material.diffuse.xyz(), part.material.emission.xyz())
                } else {
                    (o.color.xyz(), Vec3::ZERO)
                };
                for (t, (p, n, _)) in part.mesh.triangles.iter().zip(world_triangles(o, part)) {
                    let v = t.map(|i| &part.mesh.vertices[i as usize]);
                    let texture = textured.map(|u| {
                        (
                            textures.len() - 1,
                            v.map(|v| {
                                let c = u.matrix * v.texcoords[u.texcoord];
                                Vec2::new(c.x, c.y) / if c.w != 0.0 { c.w } else { 1.0 }
                            }),
                        )
                    });
                    tris.push(p);
                    surfaces.push(Surface {
                        normals: n,
                        albedo: Albedo { diffuse, texture },
                        emission,
                    });
                }
            }
        }
        let bound = textures
            .iter()
            .map(|(t, s)| s.bind(t))
            .collect::<Result<Vec<_>>>()?;
        // GL placed the lights in eye space with the view; the rays are in the world.
        let world = self.view.inverse();
        let wl = Mat3::from_mat4(world);
        let lights = self
            .lighting
            .lights
            .iter()
            .map(|l| crate::pipeline::Light {
                position: world * l.position,
                spot_direction: wl * l.spot_direction,
                ..*l
            })
            .collect();
        let scene = BakeScene {
            bvh: bake::bvh::Bvh::new(tris),
            surfaces,
            lights,
            ambient: self.lighting.global_ambient.xyz(),
            textures: bound,
        };
        let mut out = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let mut target = Target::default();
            for o in self.objects.iter().filter(|o| &o.name == name) {
                for part in &o.parts {
                    target.triangles.extend(world_triangles(o, part));
                }
            }
            let base = k as u64 * set.size as u64;
            let baked = bake::bake(&scene, &target, set, &|rows| progress(base + rows))?;
            out.push((name.clone(), baked));
        }
        Ok(out)
    }
}

/// A part's triangles in world space: positions, unit normals and light-map coordinates.
fn world_triangles<'a>(
    o: &'a super::objects::PreparedObject,
    part: &'a super::objects::PreparedPart,
) -> impl Iterator<Item = ([Vec3; 3], [Vec3; 3], [Vec2; 3])> + 'a {
    let nm = Mat3::from_mat4(o.model).inverse().transpose();
    part.mesh.triangles.iter().map(move |t| {
        let v = t.map(|i| &part.mesh.vertices[i as usize]);
        (
            v.map(|v| o.model.transform_point3(v.position)),
            v.map(|v| (nm * v.normal).normalize_or_zero()),
            v.map(|v| Vec2::new(v.texcoords[SET].x, v.texcoords[SET].y)),
        )
    })
}

/// Bakes every `bake` texture of `textures` and puts the light maps where the stand-ins
/// were (after the captures: a light map is diffuse light, which no environment changes).
pub(super) fn bake_all(
    p: &Parsed,
    textures: &[Named],
    inputs: &[std::path::PathBuf],
    prepared: &mut Prepared,
) -> Result<()> {
    for (i, t) in textures.iter().enumerate() {
        let Some((c, mipmaps)) = &t.bake else {
            continue;
        };
        let set = Settings {
            size: c.size as u32,
            samples: c.samples as u32,
            bounces: c.bounces as u32,
            margin: c.margin as u32,
            ..Settings::default()
        };
        let cache = c.cache.then(|| cache_path(p, &t.name, inputs));
        let cached = cache.as_ref().and_then(|path| {
            crate::texture::load_image(path, &Default::default())
                .ok()
                .filter(|l| l.image.width() == set.size && l.image.height() == set.size)
                .map(|l| l.image)
        });
        let image = match cached {
            Some(img) => img,
            None => {
                let baked = prepared
                    .bake(&c.objects, &set, &|_| {})
                    .map_err(|e| p.at(&format!("texture[{i}].bake.objects"), e))?;
                let Some(image) = baked.into_iter().next().map(|(_, b)| b.image) else {
                    continue;
                };
                if let Some(path) = &cache {
                    // A cache that cannot be written (a read-only folder) only costs a bake.
                    let _ = path
                        .parent()
                        .map(std::fs::create_dir_all)
                        .transpose()
                        .ok()
                        .and_then(|_| crate::texture::save_exr(path, &image).ok());
                }
                image
            }
        };
        let levels = if *mipmaps {
            crate::texture::mipmap::generate(image, crate::texture::Encoding::Float32)
        } else {
            vec![image]
        };
        let tex = crate::texture::Texture::new_2d(
            levels,
            crate::texture::BaseFormat::Rgba,
            crate::texture::Encoding::Float32,
        )?;
        prepared.replace_texture(&t.texture, tex);
    }
    Ok(())
}

/// Where texture `name`'s baked light map is cached: `.textura-cache/<scene>-<name>-<hash>.exr`
/// next to the scene, the hash (FNV-1a, 64 bits) taken over the scene as parsed (overrides
/// included: geometry, lights, materials and the bake's own settings) and the bytes of every
/// file it reads.
fn cache_path(p: &Parsed, name: &str, inputs: &[std::path::PathBuf]) -> std::path::PathBuf {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    h.write(format!("{:?}", p.scene).as_bytes());
    h.write(name.as_bytes());
    for f in inputs.iter().filter(|f| **f != p.path) {
        h.write(f.to_string_lossy().as_bytes());
        if let Ok(bytes) = std::fs::read(f) {
            h.write(&bytes);
        }
    }
    let stem = p
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    p.dir()
        .join(".textura-cache")
        .join(format!("{stem}-{name}-{:016x}.exr", h.0))
}

/// FNV-1a: a stable hash (std's may change between releases, which would only cost a bake,
/// but a cache named by it would grow for nothing).
struct Fnv(u64);

impl Fnv {
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}
