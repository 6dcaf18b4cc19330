//! The `[[object]]` tables: each object's meshes (a file's parts, or a built-in primitive),
//! its material, transform, units and per-object state (lighting, shading, culling, blending,
//! depth and alpha tests).

use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};

use super::textures::Named as NamedTexture;
use super::units::{self, UnitSpec};
use super::{file, finite, mat16, Ctx};
use crate::error::{Result, Warning};
use crate::names::Named;
use crate::pipeline::SurfaceKind;
use crate::pipeline::Vertex;
use crate::pipeline::{self, BlendFactor, CompareFunc, Cull, Material, Mesh, Shading};
use crate::sampler::SamplerState;
use crate::scene::config::{
    BlendCfg, FacesCfg, Green, NormalSpace, ObjectCfg, PrimitiveCfg, PrimitiveKind, Signs,
    VertexCfg,
};
use crate::scene::meshes;
use crate::scene::parse::Parsed;
use crate::scene::primitives;
use crate::scene::tangents;
use crate::texture::{Target, Texture};

/// One drawable piece of an object: a mesh with its material and units.
#[derive(Clone, Debug)]
pub(super) struct PreparedPart {
    pub(super) mesh: Mesh,
    pub(super) material: Material,
    pub(super) units: Vec<UnitSpec>,
    /// The file's `doubleSided`, if it has one (see [`meshes::Part::double_sided`]).
    pub(super) double_sided: Option<bool>,
    /// Its bump or normal map (the scene's, else the file's `normalTexture`).
    pub(super) surface: Option<PartSurface>,
}

/// A part's bump or normal map, ready to bind; its mesh carries the matching tangents.
#[derive(Clone, Debug)]
pub(super) struct PartSurface {
    pub(super) texture: Arc<Texture>,
    pub(super) sampler: SamplerState,
    pub(super) kind: SurfaceKind,
    pub(super) texcoord: usize,
}

/// An object ready to draw: its parts and the state they share.
#[derive(Clone, Debug)]
pub(super) struct PreparedObject {
    /// Its name (`[[object]] name`, default `object<index>`).
    pub(super) name: String,
    pub(super) parts: Vec<PreparedPart>,
    pub(super) model: Mat4,
    pub(super) lighting: bool,
    pub(super) shading: Shading,
    pub(super) color: Vec4,
    pub(super) cull: Cull,
    pub(super) blend: Option<(BlendFactor, BlendFactor)>,
    pub(super) depth_test: Option<CompareFunc>,
    pub(super) depth_write: bool,
    pub(super) alpha_test: Option<(CompareFunc, f32)>,
    pub(super) perspective_correct: bool,
}

/// The bytes a mesh of `vertices` and `triangles` takes, stored and drawn: each vertex and
/// its transformed form (the draw's vertex stage), each triangle's indices. (A draw sets up
/// its triangles a bounded chunk at a time, `pipeline::TRIANGLE_CHUNK`.)
fn mesh_bytes(vertices: u64, triangles: u64) -> u64 {
    let per_vertex = (std::mem::size_of::<crate::pipeline::Vertex>()
        + std::mem::size_of::<crate::pipeline::vertex::Processed>()) as u64;
    vertices
        .saturating_mul(per_vertex)
        .saturating_add(triangles.saturating_mul(12))
}

/// The mesh of a built-in primitive, its size charged to `ctx` before it is made.
fn primitive(p: &Parsed, o: usize, c: &PrimitiveCfg, ctx: &mut Ctx) -> Result<Mesh> {
    let f = format!("object[{o}].primitive");
    let size = |d: f32| if c.size > 0.0 { c.size } else { d };
    if c.slices < 3 || c.stacks < 1 || c.slices > 4096 || c.stacks > 4096 {
        return Err(p.error(
            &f,
            format!(
                "slices {} / stacks {} out of range (3..=4096 / 1..=4096)",
                c.slices, c.stacks
            ),
        ));
    }
    for (k, v) in [
        ("size", c.size),
        ("height", c.height),
        ("minor_radius", c.minor_radius),
        ("repeat", c.repeat),
    ] {
        finite(p, &format!("{f}.{k}"), [v])?;
    }
    let sub = c.subdivisions.clamp(1, 64);
    let (v, t) = primitives::estimate(c.kind, c.slices, c.stacks, sub);
    ctx.charge(
        p,
        &f,
        &format!("a {} of {v} vertices and {t} triangles", c.kind.name()),
        mesh_bytes(v, t),
    )?;
    Ok(match c.kind {
        PrimitiveKind::Quad => primitives::quad(size(2.0)),
        PrimitiveKind::Plane => primitives::plane(size(2.0), c.repeat),
        PrimitiveKind::Cube => primitives::cube(size(2.0)),
        PrimitiveKind::Sphere => primitives::sphere(size(1.0), c.slices, c.stacks),
        PrimitiveKind::Cylinder => primitives::cylinder(size(1.0), c.height, c.slices),
        PrimitiveKind::Cone => primitives::cone(size(1.0), c.height, c.slices),
        PrimitiveKind::Torus => primitives::torus(size(1.0), c.minor_radius, c.slices, c.stacks),
        PrimitiveKind::Teapot => primitives::teapot(sub).map_err(|e| p.at(&f, e))?,
    })
}

/// The mesh of inline vertices: glBegin(mode), then each vertex.
fn inline(p: &Parsed, o: usize, vs: &[VertexCfg], faces: FacesCfg, ctx: &mut Ctx) -> Result<Mesh> {
    let f = |k: usize, key: &str| format!("object[{o}].vertices[{k}].{key}");
    ctx.charge(
        p,
        &format!("object[{o}].vertices"),
        &format!("{} inline vertices", vs.len()),
        mesh_bytes(vs.len() as u64, vs.len() as u64),
    )?;
    let coords = |k: usize, key: &str, c: &[f32]| -> Result<Vec4> {
        if c.len() > 4 || c.iter().any(|x| !x.is_finite()) {
            return Err(p.error(&f(k, key), "needs 1 to 4 finite numbers (s, t, r, q)"));
        }
        let mut v = Vec4::new(0.0, 0.0, 0.0, 1.0);
        for (i, x) in c.iter().enumerate() {
            v[i] = *x;
        }
        Ok(v)
    };
    let mut vertices = Vec::with_capacity(vs.len());
    for (k, v) in vs.iter().enumerate() {
        let mut vx = Vertex {
            position: Vec3::from(finite(p, &f(k, "position"), v.position)?),
            normal: Vec3::from(finite(p, &f(k, "normal"), v.normal)?),
            color: Vec4::from(finite(p, &f(k, "color"), v.color)?),
            ..Vertex::default()
        };
        vx.texcoords[0] = coords(k, "texcoord", &v.texcoord)?;
        vx.texcoords[1] = coords(k, "texcoord1", &v.texcoord1)?;
        vertices.push(vx);
    }
    let (n, per) = (
        vertices.len(),
        match faces {
            FacesCfg::Polygon => vertices.len().max(3),
            FacesCfg::Quads => 4,
            FacesCfg::Triangles => 3,
        },
    );
    if n < 3 || n % per != 0 {
        return Err(p.error(
            &format!("object[{o}].vertices"),
            format!("{n} vertices do not make whole {} faces", faces.name()),
        ));
    }
    let mut mesh = Mesh::default();
    for face in vertices.chunks_exact(per) {
        mesh.append(&Mesh::polygon(face));
    }
    Ok(mesh)
}

/// The parts of a mesh file, each with the file's units first and the scene's after.
fn mesh_parts(
    p: &Parsed,
    o: usize,
    obj: &ObjectCfg,
    rel: &str,
    material: Material,
    units: &[UnitSpec],
    warnings: &mut Vec<Warning>,
    ctx: &mut Ctx,
) -> Result<Vec<PreparedPart>> {
    let field = format!("object[{o}].mesh");
    let path = file(p, rel);
    ctx.input(path.clone());
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let loaded = match ext.as_str() {
        "obj" => meshes::load_obj(&path, obj.flip_v),
        "gltf" | "glb" => meshes::load_gltf(&path),
        _ => {
            return Err(p.error(
                &field,
                format!(
                    "{}: unknown mesh format (use .obj, .gltf or .glb)",
                    path.display()
                ),
            ))
        }
    }
    .map_err(|e| p.at(&field, e))?;
    let (v, t) = loaded.parts.iter().fold((0u64, 0u64), |(v, t), part| {
        (
            v + part.mesh.vertices.len() as u64,
            t + part.mesh.triangles.len() as u64,
        )
    });
    ctx.charge(
        p,
        &field,
        &format!("{}: {v} vertices and {t} triangles", path.display()),
        mesh_bytes(v, t),
    )?;
    // The file's own textures (each decoded within the image limits): charged once each.
    let mut seen: Vec<*const crate::texture::Texture> = Vec::new();
    let mut texels = 0u64;
    for u in loaded.parts.iter().flat_map(|part| part.units.iter()) {
        let ptr = std::sync::Arc::as_ptr(&u.texture);
        if !seen.contains(&ptr) {
            seen.push(ptr);
            texels += u
                .texture
                .levels(0)
                .iter()
                .map(|l| l.width() as u64 * l.height() as u64)
                .sum::<u64>();
        }
    }
    ctx.charge(
        p,
        &field,
        &format!("{}: its {} textures", path.display(), seen.len()),
        texels.saturating_mul(16),
    )?;
    warnings.extend(loaded.warnings);
    loaded
        .parts
        .into_iter()
        .map(|part| {
            part.mesh
                .validate()
                .map_err(|e| p.error(&field, format!("{}: {e}", path.display())))?;
            // Scene units come after the file's own (map_Kd, baseColorTexture).
            let mut us: Vec<UnitSpec> = part.units.iter().map(UnitSpec::from_file).collect();
            if us.len() + units.len() > pipeline::MAX_UNITS {
                return Err(p.error(
                    &format!("object[{o}].unit"),
                    format!(
                        "{}: its material uses {} texture units, and with the scene's {} that is more than {}",
                        path.display(),
                        us.len(),
                        units.len(),
                        pipeline::MAX_UNITS
                    ),
                ));
            }
            us.extend(units.iter().cloned());
            let surface = part.normal_map.map(|nm| PartSurface {
                texture: nm.texture,
                sampler: nm.sampler,
                kind: SurfaceKind::Normal {
                    scale: nm.scale,
                    tangent_space: true,
                    green_down: false,
                },
                texcoord: nm.texcoord.min(pipeline::geometry::MAX_TEXCOORDS - 1),
            });
            Ok(PreparedPart {
                mesh: part.mesh,
                material: part.material.unwrap_or(material),
                units: us,
                double_sided: part.double_sided,
                surface,
            })
        })
        .collect()
}

/// The object's `bump` or `normal_map`, built: the height's gradient texture (with its own
/// mipmaps) or the normal map with renormalised mipmaps, under the named texture's sampler.
fn surface(
    p: &Parsed,
    o: usize,
    obj: &ObjectCfg,
    textures: &[NamedTexture],
    ctx: &mut Ctx,
) -> Result<Option<PartSurface>> {
    let f = |k: &str| format!("object[{o}].{k}");
    let (key, name, texcoord) = match (&obj.bump, &obj.normal_map) {
        (None, None) => return Ok(None),
        (Some(_), Some(_)) => {
            return Err(p.error(
                &f("normal_map"),
                "give bump or normal_map, not both (a normal map can hold the bumps: textura bump makes one)",
            ))
        }
        (Some(b), None) => ("bump", &b.texture, b.texcoord),
        (None, Some(n)) => ("normal_map", &n.texture, n.texcoord),
    };
    let Some(t) = textures.iter().find(|t| &t.name == name) else {
        let names: Vec<&str> = textures.iter().map(|t| t.name.as_str()).collect();
        return Err(p.error(
            &f(&format!("{key}.texture")),
            format!(
                "no texture named \"{name}\" (textures: {})",
                names.join(", ")
            ),
        ));
    };
    if t.texture.target() != Target::Texture2D || t.layout.is_environment() {
        return Err(p.error(
            &f(&format!("{key}.texture")),
            format!("\"{name}\" is not a 2D texture"),
        ));
    }
    if !(0..pipeline::geometry::MAX_TEXCOORDS as i64).contains(&texcoord) {
        return Err(p.error(
            &f(&format!("{key}.texcoord")),
            format!(
                "{texcoord} is out of range (sets 0..{})",
                pipeline::geometry::MAX_TEXCOORDS
            ),
        ));
    }
    let level0 =
        &t.texture.levels(0)[(t.texture.base_level() as usize).min(t.texture.levels(0).len() - 1)];
    let (w, h) = (level0.width() as u64, level0.height() as u64);
    ctx.charge(
        p,
        &f(key),
        &format!("the {w}x{h} {key} texture"),
        w * h * 56,
    )?;
    let here = f(key);
    let (texture, kind) = if let Some(b) = &obj.bump {
        let scale = finite(p, &f("bump.scale"), [b.scale])?[0];
        (
            crate::texture::bump::gradient_texture(level0).map_err(|e| p.at(&here, e))?,
            SurfaceKind::Bump {
                scale,
                lecture_signs: b.signs == Signs::Lecture,
            },
        )
    } else {
        let n = obj.normal_map.as_ref().expect("checked above");
        let scale = finite(p, &f("normal_map.scale"), [n.scale])?[0];
        (
            crate::texture::bump::normal_map_texture(level0, t.texture.encoding())
                .map_err(|e| p.at(&here, e))?,
            SurfaceKind::Normal {
                scale,
                tangent_space: n.space == NormalSpace::Tangent,
                green_down: n.green == Green::Down,
            },
        )
    };
    Ok(Some(PartSurface {
        texture: Arc::new(texture),
        sampler: t.sampler,
        kind,
        texcoord: texcoord as usize,
    }))
}

/// The model matrix: glTranslate * glRotate * glScale, or an explicit matrix.
fn model(p: &Parsed, o: usize, obj: &ObjectCfg) -> Result<Mat4> {
    let f = |k: &str| format!("object[{o}].{k}");
    let tr = &obj.transform;
    if let Some(m) = &tr.matrix {
        return mat16(p, &f("transform.matrix"), m);
    }
    let rotate = finite(p, &f("transform.rotate"), tr.rotate)?;
    let axis = Vec3::new(rotate[0], rotate[1], rotate[2]);
    let r = if rotate[3] == 0.0 {
        Mat4::IDENTITY
    } else {
        Mat4::from_axis_angle(
            axis.try_normalize()
                .ok_or_else(|| p.error(&f("transform.rotate"), "the rotation axis is zero"))?,
            rotate[3].to_radians(),
        )
    };
    Ok(Mat4::from_translation(Vec3::from(finite(
        p,
        &f("transform.translate"),
        tr.translate,
    )?)) * r
        * Mat4::from_scale(Vec3::from(finite(p, &f("transform.scale"), tr.scale)?)))
}

/// Object `o`; the warnings of its mesh file go to `warnings`.
pub(super) fn build(
    p: &Parsed,
    o: usize,
    obj: &ObjectCfg,
    textures: &[NamedTexture],
    warnings: &mut Vec<Warning>,
    ctx: &mut Ctx,
) -> Result<PreparedObject> {
    let f = |k: &str| format!("object[{o}].{k}");
    let m = &obj.material;
    let material = Material {
        ambient: Vec4::from(finite(p, &f("material.ambient"), m.ambient)?),
        diffuse: Vec4::from(finite(p, &f("material.diffuse"), m.diffuse)?),
        specular: Vec4::from(finite(p, &f("material.specular"), m.specular)?),
        emission: Vec4::from(finite(p, &f("material.emission"), m.emission)?),
        shininess: m.shininess,
    };
    if !(0.0..=128.0).contains(&material.shininess) {
        return Err(p.error(
            &f("material.shininess"),
            format!("{} is outside 0..=128", material.shininess),
        ));
    }
    let units = obj
        .unit
        .iter()
        .enumerate()
        .map(|(u, c)| units::build(p, o, u, c, textures))
        .collect::<Result<Vec<_>>>()?;
    if units.len() > pipeline::MAX_UNITS {
        return Err(p.error(
            &f("unit"),
            format!("{} units, at most {}", units.len(), pipeline::MAX_UNITS),
        ));
    }
    let parts = match (&obj.mesh, &obj.primitive, &obj.vertices) {
        (Some(m), None, None) => mesh_parts(p, o, obj, m, material, &units, warnings, ctx)?,
        (None, Some(pc), None) => vec![PreparedPart {
            mesh: primitive(p, o, pc, ctx)?,
            material,
            units,
            double_sided: None,
            surface: None,
        }],
        (None, None, Some(vs)) => vec![PreparedPart {
            mesh: inline(p, o, vs, obj.faces, ctx)?,
            material,
            units,
            double_sided: None,
            surface: None,
        }],
        _ => {
            return Err(p.error(
                &format!("object[{o}]"),
                "give exactly one of mesh, primitive, vertices",
            ))
        }
    };
    let mut parts = parts;
    if obj.unwrap {
        for part in &mut parts {
            crate::scene::unwrap::unwrap(&mut part.mesh, 1, 256, 2);
        }
    }
    if let Some(sf) = surface(p, o, obj, textures, ctx)? {
        for part in &mut parts {
            part.surface = Some(sf.clone());
        }
    }
    for (k, part) in parts.iter_mut().enumerate() {
        let Some(sf) = &part.surface else { continue };
        let m = &mut part.mesh;
        match sf.kind {
            SurfaceKind::Bump { .. } => tangents::parametric(m, sf.texcoord),
            SurfaceKind::Normal {
                tangent_space: true,
                ..
            } => {
                // A mesh file's own tangents (glTF's TANGENT) are kept; otherwise MikkTSpace.
                let given = m
                    .vertices
                    .iter()
                    .all(|v| v.tangent.truncate() != Vec3::ZERO);
                if !given && !tangents::mikktspace(m, sf.texcoord) {
                    return Err(p.error(
                        &f("normal_map"),
                        format!("part {k}: no tangents can be made from texture coordinate set {} (are they all the same?)", sf.texcoord),
                    ));
                }
            }
            SurfaceKind::Normal { .. } => {}
        }
    }
    if obj.lighting
        && obj.shading != Shading::Phong
        && parts.iter().any(|part| part.surface.is_some())
    {
        warnings.push(Warning::Object {
            object: o,
            warning: Box::new(Warning::LitPerFragment {
                shading: obj.shading.name(),
            }),
        });
    }
    let blend = match obj.blend {
        BlendCfg::None => None,
        BlendCfg::Alpha => Some((BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha)),
        BlendCfg::Add => Some((BlendFactor::One, BlendFactor::One)),
        BlendCfg::Multiply => Some((BlendFactor::DstColor, BlendFactor::Zero)),
    };
    Ok(PreparedObject {
        name: obj.name.clone().unwrap_or_else(|| format!("object{o}")),
        parts,
        model: model(p, o, obj)?,
        lighting: obj.lighting,
        shading: obj.shading,
        color: Vec4::from(finite(p, &f("color"), obj.color)?),
        cull: obj.cull,
        blend,
        depth_test: obj.depth_test.0,
        depth_write: obj.depth_write,
        alpha_test: obj.alpha_test.as_ref().map(|a| (a.func, a.reference)),
        perspective_correct: obj.perspective_correction == crate::scene::config::HintCfg::Nicest,
    })
}
