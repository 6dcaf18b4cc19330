//! The `[[object]]` tables: each object's meshes (a file's parts, or a built-in primitive),
//! its material, transform, units and per-object state (lighting, shading, culling, blending,
//! depth and alpha tests).

use glam::{Mat4, Vec3, Vec4};

use super::textures::Named as NamedTexture;
use super::units::{self, UnitSpec};
use super::{file, finite, mat16, Ctx};
use crate::error::{Result, Warning};
use crate::names::Named;
use crate::pipeline::Vertex;
use crate::pipeline::{self, BlendFactor, CompareFunc, Cull, Material, Mesh, Shading};
use crate::scene::config::{BlendCfg, FacesCfg, ObjectCfg, PrimitiveCfg, PrimitiveKind, VertexCfg};
use crate::scene::meshes;
use crate::scene::parse::Parsed;
use crate::scene::primitives;

/// One drawable piece of an object: a mesh with its material and units.
#[derive(Clone, Debug)]
pub(super) struct PreparedPart {
    pub(super) mesh: Mesh,
    pub(super) material: Material,
    pub(super) units: Vec<UnitSpec>,
    /// The file's `doubleSided`, if it has one (see [`meshes::Part::double_sided`]).
    pub(super) double_sided: Option<bool>,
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
            Ok(PreparedPart {
                mesh: part.mesh,
                material: part.material.unwrap_or(material),
                units: us,
                double_sided: part.double_sided,
            })
        })
        .collect()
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
        }],
        (None, None, Some(vs)) => vec![PreparedPart {
            mesh: inline(p, o, vs, obj.faces, ctx)?,
            material,
            units,
            double_sided: None,
        }],
        _ => {
            return Err(p.error(
                &format!("object[{o}]"),
                "give exactly one of mesh, primitive, vertices",
            ))
        }
    };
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
