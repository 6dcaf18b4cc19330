//! Mesh files: Wavefront OBJ with its MTL (tobj) and glTF 2.0 (gltf), turned into textura
//! meshes plus the texture units their materials ask for.

use std::path::Path;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::error::{Error, Result, Warning};
use crate::pipeline::{EnvMode, Material, Mesh, Vertex};
use crate::sampler::{MagFilter, MinFilter, SamplerState, Wrap};
use crate::texture::{decode_image, load_image, mipmap, LoadOptions, Texture};

/// A texture unit a mesh file's material asks for.
#[derive(Clone, Debug)]
pub struct FileUnit {
    /// The texture (shared between parts).
    pub texture: Arc<Texture>,
    /// Its sampler (glTF samplers map one to one onto GL's).
    pub sampler: SamplerState,
    /// How it combines.
    pub env: EnvMode,
    /// Which texture-coordinate set it reads.
    pub texcoord: usize,
    /// KHR_texture_transform as a texture matrix.
    pub matrix: Mat4,
}

/// One drawable part of a mesh file: geometry, material, texture units.
#[derive(Clone, Debug)]
pub struct Part {
    /// The triangles, in the file's object space (node transforms applied).
    pub mesh: Mesh,
    /// The material, if the file gave one.
    pub material: Option<Material>,
    /// The units, in order.
    pub units: Vec<FileUnit>,
    /// glTF's `doubleSided`: `Some(false)` (glTF's default) culls back faces, `Some(true)`
    /// draws both sides and lights the back with the normal reversed (GL's
    /// LIGHT_MODEL_TWO_SIDE); `None` (OBJ) leaves it to the scene.
    pub double_sided: Option<bool>,
    /// glTF's `normalTexture`: a tangent-space normal map (green up), with the mesh's
    /// TANGENT attribute in the vertices when the file has one.
    pub normal_map: Option<FileNormalMap>,
}

/// A mesh file's normal map (glTF's `normalTexture`).
#[derive(Clone, Debug)]
pub struct FileNormalMap {
    /// The texture.
    pub texture: Arc<Texture>,
    /// Its sampler.
    pub sampler: SamplerState,
    /// `normalTexture.scale`.
    pub scale: f32,
    /// `normalTexture.texCoord`.
    pub texcoord: usize,
}

/// A camera a mesh file defines (glTF's first camera in its default scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FileCamera {
    /// The view matrix (the inverse of the camera node's world transform).
    pub view: Mat4,
    /// The projection matrix (glTF 3.10.3's perspective or orthographic matrix; an infinite
    /// far plane is given a finite one, 1000 x near, as GL's depth buffer needs).
    pub projection: Mat4,
    /// The aspect ratio it was made for (glTF's `aspectRatio`), if the file says.
    pub aspect: Option<f32>,
}

/// A loaded mesh file and what could not be honoured.
#[derive(Clone, Debug, Default)]
pub struct Loaded {
    /// The parts.
    pub parts: Vec<Part>,
    /// Features of the file that textura did not apply.
    pub warnings: Vec<Warning>,
    /// The file's own camera, if it has one.
    pub camera: Option<FileCamera>,
}

/// A warning that `path` uses `what`, which textura does not render.
fn unsupported(path: &Path, what: String) -> Warning {
    Warning::Unsupported {
        file: path.to_path_buf(),
        what,
    }
}

fn mesh_err(path: &Path, reason: impl Into<String>) -> Error {
    Error::Mesh {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Smooth normals for a mesh without them: area-weighted face normals averaged over the
/// faces whose normal is within `max_angle_degrees` of the vertex's own face (vertices on
/// sharper creases are split).
///
/// Each corner compares its face with the faces around its vertex, which is quadratic in
/// their number; a vertex with more than [`MANY_FACES`] faces around it (a fan of a 100,000
/// triangles, say) compares with their distinct normals instead, grouped, and one whose
/// faces have more than [`MANY_FACES`] distinct normals takes the average of all of them.
/// The work is then linear in the faces, whatever the file.
pub fn compute_normals(mesh: &mut Mesh, max_angle_degrees: f32) {
    let cos_limit = max_angle_degrees.to_radians().cos();
    let face_n: Vec<Vec3> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize].position);
            (b - a).cross(c - a)
        })
        .collect();
    let mut around: Vec<Vec<usize>> = vec![Vec::new(); mesh.vertices.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        for &i in t {
            around[i as usize].push(f);
        }
    }
    // For the crowded vertices: their faces' distinct unit normals with the summed face
    // normals of each, or, when there are too many to compare, the sum of them all.
    let crowds: Vec<Crowd> = around
        .iter()
        .map(|fs| {
            if fs.len() <= MANY_FACES {
                Crowd::Few
            } else {
                match normal_groups(fs, &face_n) {
                    Some(g) => Crowd::Groups(g),
                    None => Crowd::All(fs.iter().fold(Vec3::ZERO, |n, &g| n + face_n[g])),
                }
            }
        })
        .collect();
    let mut vertices = Vec::with_capacity(mesh.triangles.len() * 3);
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    for (f, t) in mesh.triangles.iter().enumerate() {
        let own = face_n[f].normalize_or_zero();
        let mut tri = [0u32; 3];
        for (k, &i) in t.iter().enumerate() {
            let n = match &crowds[i as usize] {
                Crowd::Few => around[i as usize]
                    .iter()
                    .filter(|&&g| face_n[g].normalize_or_zero().dot(own) >= cos_limit)
                    .fold(Vec3::ZERO, |n, &g| n + face_n[g]),
                Crowd::Groups(gs) => gs
                    .iter()
                    .filter(|(u, _)| u.dot(own) >= cos_limit)
                    .fold(Vec3::ZERO, |n, (_, sum)| n + *sum),
                Crowd::All(sum) => *sum,
            };
            let mut v = mesh.vertices[i as usize];
            v.normal = n.normalize_or(own);
            tri[k] = vertices.len() as u32;
            vertices.push(v);
        }
        triangles.push(tri);
    }
    mesh.vertices = vertices;
    mesh.triangles = triangles;
}

/// The faces around one vertex, as [`compute_normals`] compares them.
enum Crowd {
    /// At most [`MANY_FACES`]: each one.
    Few,
    /// Their distinct unit normals, each with the sum of its faces' normals.
    Groups(Vec<(Vec3, Vec3)>),
    /// Too many distinct normals: the sum of all.
    All(Vec3),
}

/// Faces around one vertex past which [`compute_normals`] groups them by normal.
pub const MANY_FACES: usize = 512;

/// The distinct unit normals of faces `fs` with the sum of their face normals, or `None` if
/// there are more than [`MANY_FACES`] of them.
fn normal_groups(fs: &[usize], face_n: &[Vec3]) -> Option<Vec<(Vec3, Vec3)>> {
    let mut keyed: Vec<([u32; 3], Vec3)> = fs
        .iter()
        .map(|&g| {
            (
                face_n[g].normalize_or_zero().to_array().map(f32::to_bits),
                face_n[g],
            )
        })
        .collect();
    keyed.sort_by_key(|(k, _)| *k);
    let mut out: Vec<(Vec3, Vec3)> = Vec::new();
    let mut last = None;
    for (k, n) in keyed {
        if last == Some(k) {
            if let Some(g) = out.last_mut() {
                g.1 += n;
            }
            continue;
        }
        if out.len() == MANY_FACES {
            return None;
        }
        out.push((Vec3::from_array(k.map(f32::from_bits)), n));
        last = Some(k);
    }
    Some(out)
}

/// A normal map as textura samples it: level 0 of `tex` with mipmaps whose normals are
/// renormalised ([`crate::texture::bump::normal_map_texture`]).
fn normal_texture(tex: Arc<Texture>) -> Arc<Texture> {
    let level0 = &tex.levels(0)[0];
    crate::texture::bump::normal_map_texture(level0, tex.encoding())
        .map(Arc::new)
        .unwrap_or(tex)
}

fn texture_from(path: &Path, srgb: bool) -> Result<Arc<Texture>> {
    let l = load_image(
        path,
        &LoadOptions {
            srgb,
            ..LoadOptions::default()
        },
    )?;
    Ok(Arc::new(Texture::new_2d(
        mipmap::generate(l.image, l.encoding),
        l.base_format,
        l.encoding,
    )?))
}

/// Loads an OBJ file: positions, normals (computed when missing), texture coordinates
/// (`t = 1 - v` if `flip_v`), and per material Kd as the diffuse colour and map_Kd as unit 0
/// with MODULATE.
pub fn load_obj(path: &Path, flip_v: bool) -> Result<Loaded> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, materials) =
        tobj::load_obj(path, &opts).map_err(|e| mesh_err(path, e.to_string()))?;
    let mut out = Loaded::default();
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            out.warnings.push(unsupported(
                path,
                format!("material library not loaded: {e}"),
            ));
            Vec::new()
        }
    };
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut tex_cache: Vec<(String, Arc<Texture>)> = Vec::new();
    for m in &models {
        let mm = &m.mesh;
        let n = mm.positions.len() / 3;
        let mut mesh = Mesh::default();
        for i in 0..n {
            let p = Vec3::new(
                mm.positions[3 * i],
                mm.positions[3 * i + 1],
                mm.positions[3 * i + 2],
            );
            let mut v = Vertex {
                position: p,
                ..Vertex::default()
            };
            if mm.normals.len() >= 3 * n {
                v.normal = Vec3::new(
                    mm.normals[3 * i],
                    mm.normals[3 * i + 1],
                    mm.normals[3 * i + 2],
                );
            }
            if mm.texcoords.len() >= 2 * n {
                let (s, t) = (mm.texcoords[2 * i], mm.texcoords[2 * i + 1]);
                v.texcoords[0] = Vec4::new(s, if flip_v { 1.0 - t } else { t }, 0.0, 1.0);
            }
            mesh.vertices.push(v);
        }
        mesh.triangles = mm
            .indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        if mesh.triangles.is_empty() {
            continue;
        }
        if mm.normals.len() < 3 * n {
            compute_normals(&mut mesh, 60.0);
        }
        let mut part = Part {
            mesh,
            material: None,
            units: Vec::new(),
            double_sided: None,
            normal_map: None,
        };
        if let Some(mat) = mm.material_id.and_then(|k| materials.get(k)) {
            let kd = mat.diffuse.unwrap_or([0.8; 3]);
            let ka = mat.ambient.unwrap_or([0.2; 3]);
            let ks = mat.specular.unwrap_or([0.0; 3]);
            part.material = Some(Material {
                ambient: Vec3::from(ka).extend(1.0),
                diffuse: Vec3::from(kd).extend(mat.dissolve.unwrap_or(1.0)),
                specular: Vec3::from(ks).extend(1.0),
                shininess: mat.shininess.unwrap_or(0.0).clamp(0.0, 128.0),
                ..Material::default()
            });
            if let Some(map) = &mat.diffuse_texture {
                let tex = match tex_cache.iter().find(|(k, _)| k == map) {
                    Some((_, t)) => t.clone(),
                    None => {
                        let t = texture_from(&dir.join(map), false)?;
                        tex_cache.push((map.clone(), t.clone()));
                        t
                    }
                };
                part.units.push(FileUnit {
                    texture: tex,
                    sampler: SamplerState {
                        min_filter: MinFilter::LinearMipmapLinear,
                        ..SamplerState::default()
                    },
                    env: EnvMode::Modulate,
                    texcoord: 0,
                    matrix: Mat4::IDENTITY,
                });
            }
        }
        out.parts.push(part);
    }
    if out.parts.is_empty() {
        return Err(mesh_err(path, "has no faces"));
    }
    Ok(out)
}

fn gl_wrap(w: gltf::texture::WrappingMode) -> Wrap {
    match w {
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
    }
}

fn gl_sampler(s: &gltf::texture::Sampler<'_>) -> SamplerState {
    use gltf::texture::{MagFilter as GM, MinFilter as Gm};
    SamplerState {
        wrap_s: gl_wrap(s.wrap_s()),
        wrap_t: gl_wrap(s.wrap_t()),
        mag_filter: match s.mag_filter() {
            Some(GM::Nearest) => MagFilter::Nearest,
            _ => MagFilter::Linear,
        },
        min_filter: match s.min_filter() {
            Some(Gm::Nearest) => MinFilter::Nearest,
            Some(Gm::Linear) => MinFilter::Linear,
            Some(Gm::NearestMipmapNearest) => MinFilter::NearestMipmapNearest,
            Some(Gm::LinearMipmapNearest) => MinFilter::LinearMipmapNearest,
            Some(Gm::NearestMipmapLinear) => MinFilter::NearestMipmapLinear,
            // glTF leaves an absent filter to the implementation: trilinear.
            Some(Gm::LinearMipmapLinear) | None => MinFilter::LinearMipmapLinear,
        },
        ..SamplerState::default()
    }
}

/// KHR_texture_transform: `T(offset) R(rotation) S(scale)` acting on `(s, t)`.
fn khr_matrix(t: Option<gltf::texture::TextureTransform<'_>>) -> (Mat4, Option<u32>) {
    let Some(t) = t else {
        return (Mat4::IDENTITY, None);
    };
    let (o, r, s) = (t.offset(), t.rotation(), t.scale());
    let m3 = Mat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, o[0], o[1], 1.0])
        * Mat3::from_cols_array(&[r.cos(), -r.sin(), 0.0, r.sin(), r.cos(), 0.0, 0.0, 0.0, 1.0])
        * Mat3::from_cols_array(&[s[0], 0.0, 0.0, 0.0, s[1], 0.0, 0.0, 0.0, 1.0]);
    let c = m3.to_cols_array();
    // Embed the 2D affine map in the 4x4 texture matrix: s' = m00 s + m01 t + m02 q.
    let m4 = Mat4::from_cols(
        Vec4::new(c[0], c[1], 0.0, 0.0),
        Vec4::new(c[3], c[4], 0.0, 0.0),
        Vec4::Z,
        Vec4::new(c[6], c[7], 0.0, 1.0),
    );
    (m4, t.tex_coord())
}

/// glTF 3.10.3's projection matrices (the same as gluPerspective and glOrtho for a finite
/// far plane).
fn camera_projection(cam: &gltf::Camera<'_>) -> Mat4 {
    match cam.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let near = p.znear().max(1e-6);
            let far = p.zfar().unwrap_or(near * 1000.0).max(near * (1.0 + 1e-3));
            crate::pipeline::transform::perspective(
                p.yfov().to_degrees().clamp(1e-3, 179.0),
                p.aspect_ratio().unwrap_or(1.0).max(1e-6),
                near,
                far,
            )
        }
        gltf::camera::Projection::Orthographic(o) => {
            let (x, y) = (o.xmag().abs().max(1e-6), o.ymag().abs().max(1e-6));
            let (near, far) = (o.znear(), o.zfar().max(o.znear() + 1e-3));
            crate::pipeline::transform::ortho(-x, x, -y, y, near, far)
        }
    }
}

/// The bytes of a `data:` URI (RFC 2397) holding base64 data, as glTF embeds images.
fn data_uri(uri: &str) -> std::result::Result<Vec<u8>, String> {
    let (head, data) = uri.split_once(',').ok_or("a data: URI without a comma")?;
    if !head.ends_with(";base64") {
        return Err(format!("the data: URI \"{head}\" is not base64"));
    }
    base64::decode(data.trim()).map_err(|e| format!("the data: URI's base64 is invalid: {e}"))
}

/// Loads a glTF 2.0 file (.gltf or .glb): meshes under the default scene's node transforms,
/// TEXCOORD_0/1, baseColorFactor and baseColorTexture (MODULATE), occlusionTexture (MODULATE),
/// emissiveTexture (ADD), each with its sampler and KHR_texture_transform. What textura's
/// fixed-function pipeline cannot apply is listed in the warnings, never dropped silently.
pub fn load_gltf(path: &Path) -> Result<Loaded> {
    let bytes = std::fs::read(path).map_err(|reason| Error::Io {
        path: path.to_path_buf(),
        reason,
    })?;
    // textura's checks come first: the gltf crate's own validation indexes the POSITION
    // accessor without checking it exists, and its readers assume the rest.
    let raw = gltf::Gltf::from_slice_without_validation(&bytes)
        .map_err(|e| mesh_err(path, e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let buffers = gltf::import_buffers(&raw.document, Some(dir), raw.blob.clone())
        .map_err(|e| mesh_err(path, e.to_string()))?;
    let lens: Vec<u64> = buffers.iter().map(|b| b.0.len() as u64).collect();
    super::gltf_check::check(raw.document.as_json(), &lens).map_err(|e| mesh_err(path, e))?;
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| mesh_err(path, e.to_string()))?;
    let doc = &gltf.document;
    let mut out = Loaded::default();
    for ext in doc.extensions_used() {
        if ext != "KHR_texture_transform" {
            out.warnings.push(unsupported(
                path,
                format!("extension {ext} is not supported and was ignored"),
            ));
        }
    }
    let mut images: Vec<Option<Arc<Texture>>> = vec![None; doc.images().count()];
    let mut texture = |img: gltf::image::Image<'_>, srgb: bool| -> Result<Arc<Texture>> {
        if let Some(t) = &images[img.index()] {
            return Ok(t.clone());
        }
        let opts = LoadOptions {
            srgb,
            ..LoadOptions::default()
        };
        let l = match img.source() {
            gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => {
                let name = path.join(format!("#image{}", img.index()));
                decode_image(
                    &data_uri(uri).map_err(|e| mesh_err(&name, e))?,
                    &name,
                    &opts,
                )?
            }
            gltf::image::Source::Uri { uri, .. } => load_image(&dir.join(uri), &opts)?,
            gltf::image::Source::View { view, .. } => {
                let buf = &buffers[view.buffer().index()];
                let bytes = buf
                    .get(view.offset()..view.offset() + view.length())
                    .ok_or_else(|| mesh_err(path, "image buffer view out of range"))?;
                decode_image(bytes, &path.join(format!("#image{}", img.index())), &opts)?
            }
        };
        let t = Arc::new(Texture::new_2d(
            mipmap::generate(l.image, l.encoding),
            l.base_format,
            l.encoding,
        )?);
        images[img.index()] = Some(t.clone());
        Ok(t)
    };
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| mesh_err(path, "has no scene"))?;
    let mut stack: Vec<(gltf::Node<'_>, Mat4)> =
        scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for c in node.children() {
            stack.push((c, m));
        }
        if let (None, Some(cam)) = (&out.camera, node.camera()) {
            out.camera = Some(FileCamera {
                view: m.inverse(),
                projection: camera_projection(&cam),
                aspect: match cam.projection() {
                    gltf::camera::Projection::Perspective(p) => p.aspect_ratio(),
                    gltf::camera::Projection::Orthographic(o) => Some(o.xmag() / o.ymag()),
                },
            });
        }
        let Some(gmesh) = node.mesh() else { continue };
        let nm = Mat3::from_mat4(m).inverse().transpose();
        for prim in gmesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                out.warnings.push(unsupported(
                    path,
                    format!(
                        "mesh {} uses {:?} primitives; only triangles are drawn",
                        gmesh.index(),
                        prim.mode()
                    ),
                ));
                continue;
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let Some(pos) = reader.read_positions() else {
                continue;
            };
            let mut mesh = Mesh {
                vertices: pos
                    .map(|p| Vertex {
                        position: m.transform_point3(Vec3::from(p)),
                        ..Vertex::default()
                    })
                    .collect(),
                triangles: Vec::new(),
            };
            let has_normals = if let Some(ns) = reader.read_normals() {
                for (v, n) in mesh.vertices.iter_mut().zip(ns) {
                    v.normal = (nm * Vec3::from(n)).normalize_or_zero();
                }
                true
            } else {
                false
            };
            if let Some(ts) = reader.read_tangents() {
                // Tangents are surface directions: the node's linear part carries them.
                let lin = Mat3::from_mat4(m);
                let mirror = if lin.determinant() < 0.0 { -1.0 } else { 1.0 };
                for (v, t) in mesh.vertices.iter_mut().zip(ts) {
                    let d = (lin * Vec3::new(t[0], t[1], t[2])).normalize_or_zero();
                    let w = if t[3] < 0.0 { -1.0 } else { 1.0 };
                    v.tangent = d.extend(w * mirror);
                }
            }
            for set in 0..2u32 {
                if let Some(tc) = reader.read_tex_coords(set) {
                    for (v, t) in mesh.vertices.iter_mut().zip(tc.into_f32()) {
                        // glTF's (u, v) has v = 0 at the image's first row, as textura's t.
                        v.texcoords[set as usize] = Vec4::new(t[0], t[1], 0.0, 1.0);
                    }
                }
            }
            if let Some(c) = reader.read_colors(0) {
                for (v, c) in mesh.vertices.iter_mut().zip(c.into_rgba_f32()) {
                    v.color = Vec4::from(c);
                }
            }
            let idx: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..mesh.vertices.len() as u32).collect(),
            };
            let n = mesh.vertices.len();
            if let Some(&bad) = idx.iter().find(|&&i| i as usize >= n) {
                return Err(mesh_err(
                    path,
                    format!(
                        "meshes[{}].primitives[{}].indices: index {bad} is past the {n} vertices",
                        gmesh.index(),
                        prim.index()
                    ),
                ));
            }
            mesh.triangles = idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            if mesh.triangles.is_empty() {
                continue;
            }
            if !has_normals {
                compute_normals(&mut mesh, 60.0);
            }
            let mat = prim.material();
            let pbr = mat.pbr_metallic_roughness();
            let base = Vec4::from(pbr.base_color_factor());
            let mut part = Part {
                mesh,
                material: Some(Material {
                    diffuse: base,
                    ambient: base * Vec4::new(0.2, 0.2, 0.2, 1.0),
                    ..Material::default()
                }),
                units: Vec::new(),
                double_sided: Some(mat.double_sided()),
                normal_map: None,
            };
            let mut add_unit = |info_tex: gltf::texture::Texture<'_>,
                                set: u32,
                                tr,
                                srgb: bool,
                                env: EnvMode|
             -> Result<()> {
                let (matrix, set_override) = khr_matrix(tr);
                part.units.push(FileUnit {
                    texture: texture(info_tex.source(), srgb)?,
                    sampler: gl_sampler(&info_tex.sampler()),
                    env,
                    texcoord: set_override.unwrap_or(set) as usize,
                    matrix,
                });
                Ok(())
            };
            if let Some(t) = pbr.base_color_texture() {
                add_unit(
                    t.texture(),
                    t.tex_coord(),
                    t.texture_transform(),
                    true,
                    EnvMode::Modulate,
                )?;
            }
            if let Some(t) = mat.occlusion_texture() {
                add_unit(t.texture(), t.tex_coord(), None, false, EnvMode::Modulate)?;
            }
            if let Some(t) = mat.emissive_texture() {
                add_unit(
                    t.texture(),
                    t.tex_coord(),
                    t.texture_transform(),
                    true,
                    EnvMode::Add,
                )?;
            }
            if let Some(t) = mat.normal_texture() {
                let scale = t.scale();
                part.normal_map = Some(FileNormalMap {
                    texture: normal_texture(texture(t.texture().source(), false)?),
                    sampler: gl_sampler(&t.texture().sampler()),
                    scale: if scale.is_finite() { scale } else { 1.0 },
                    texcoord: t.tex_coord() as usize,
                });
            }
            if pbr.metallic_roughness_texture().is_some() {
                out.warnings.push(unsupported(
                    path,
                    "metallicRoughnessTexture has no fixed-function meaning and was ignored".into(),
                ));
            }
            out.parts.push(part);
        }
    }
    if out.parts.is_empty() {
        return Err(mesh_err(path, "has no faces"));
    }
    Ok(out)
}
