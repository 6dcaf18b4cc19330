//! Mesh files: OBJ with MTL and glTF 2.0, written here by hand and loaded back.

use glam::{Vec3, Vec4};
use textura::pipeline::EnvMode;
use textura::sampler::{MagFilter, Wrap};
use textura::scene::meshes::{load_gltf, load_obj};
use textura::texture::{save_png, Encoding, Image};

fn texture_png(dir: &std::path::Path) {
    let img = Image::from_fn(2, 2, |i, j| Vec4::new(i as f32, j as f32, 0.0, 1.0)).unwrap();
    save_png(&dir.join("tex.png"), &img, Encoding::Unorm8).unwrap();
}

#[test]
fn obj_with_mtl_texture_and_computed_normals() {
    let dir = tempfile::tempdir().unwrap();
    texture_png(dir.path());
    std::fs::write(
        dir.path().join("quad.mtl"),
        "newmtl m\nKd 0.5 0.25 1.0\nmap_Kd tex.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("quad.obj"),
        "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let l = load_obj(&dir.path().join("quad.obj"), true).unwrap();
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    assert_eq!(l.parts.len(), 1);
    let p = &l.parts[0];
    assert_eq!(p.mesh.triangles.len(), 2, "the quad is triangulated");
    p.mesh.validate().unwrap();
    // No vn lines: normals are computed, facing +z for this counter-clockwise quad.
    assert!(p
        .mesh
        .vertices
        .iter()
        .all(|v| (v.normal - Vec3::Z).length() < 1e-6));
    // flip_v: t = 1 - v, so the vertex at v = 0 has t = 1.
    let v0 = p
        .mesh
        .vertices
        .iter()
        .find(|v| v.position == Vec3::ZERO)
        .unwrap();
    assert_eq!(v0.texcoords[0].y, 1.0);
    assert_eq!(p.material.unwrap().diffuse, Vec4::new(0.5, 0.25, 1.0, 1.0));
    assert_eq!(p.units.len(), 1);
    assert_eq!(p.units[0].env, EnvMode::Modulate);
    assert_eq!(p.units[0].texture.levels(0)[0].width(), 2);
}

#[test]
fn gltf_nodes_samplers_and_texture_transform() {
    let dir = tempfile::tempdir().unwrap();
    texture_png(dir.path());
    // One triangle: positions then texcoords, little-endian f32, as a data URI.
    let mut bytes = Vec::new();
    for f in [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
        // TANGENT: (1, 0, 0) with a left-handed frame (w = -1) at each vertex.
        1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0,
    ] {
        bytes.extend_from_slice(&f.to_le_bytes());
    }
    let b64 = base64(&bytes);
    let json = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_texture_transform"],
  "scene": 0,
  "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0, "translation": [2.0, 0.0, 0.0]}}],
  "buffers": [{{"byteLength": {len}, "uri": "data:application/octet-stream;base64,{b64}"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 24}}, {{"buffer": 0, "byteOffset": 60, "byteLength": 48}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}},
    {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}},
    {{"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"}}
  ],
  "images": [{{"uri": "tex.png"}}],
  "samplers": [{{"magFilter": 9728, "minFilter": 9729, "wrapS": 33071, "wrapT": 33648}}],
  "textures": [{{"source": 0, "sampler": 0}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [1.0, 0.5, 0.25, 1.0],
      "baseColorTexture": {{"index": 0, "extensions": {{"KHR_texture_transform": {{"offset": [0.5, 0.0], "scale": [2.0, 2.0]}}}}}}}},
      "normalTexture": {{"index": 0, "scale": 0.5, "texCoord": 0}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1, "TANGENT": 2}}, "material": 0}}]}}]
}}"#,
        len = bytes.len()
    );
    std::fs::write(dir.path().join("tri.gltf"), json).unwrap();
    let l = load_gltf(&dir.path().join("tri.gltf")).unwrap();
    assert_eq!(l.parts.len(), 1);
    let p = &l.parts[0];
    // The node's translation is applied.
    assert!(p
        .mesh
        .vertices
        .iter()
        .any(|v| v.position == Vec3::new(2.0, 0.0, 0.0)));
    assert_eq!(
        p.mesh.vertices[2].texcoords[0].y, 1.0,
        "glTF's v is taken as t"
    );
    assert_eq!(p.material.unwrap().diffuse, Vec4::new(1.0, 0.5, 0.25, 1.0));
    let u = &p.units[0];
    // glTF's sampler enums are GL's.
    assert_eq!(
        (u.sampler.mag_filter, u.sampler.wrap_s, u.sampler.wrap_t),
        (MagFilter::Nearest, Wrap::ClampToEdge, Wrap::MirroredRepeat)
    );
    // KHR_texture_transform: s' = 2 s + 0.5.
    let st = u.matrix * Vec4::new(0.25, 0.5, 0.0, 1.0);
    assert!(
        (st.x - 1.0).abs() < 1e-6 && (st.y - 1.0).abs() < 1e-6,
        "{st}"
    );
    assert_eq!(
        u.texture.encoding(),
        Encoding::Srgb8,
        "base colour textures are sRGB"
    );
    // The normal texture is a normal map with its scale and set, and the file's tangents
    // (handedness included) are kept.
    let nm = p.normal_map.as_ref().expect("normalTexture is read");
    assert_eq!((nm.scale, nm.texcoord), (0.5, 0));
    assert!(nm.texture.levels(0).len() > 1, "with renormalised mipmaps");
    assert!(p
        .mesh
        .vertices
        .iter()
        .all(|v| v.tangent == Vec4::new(1.0, 0.0, 0.0, -1.0)));
    assert!(
        !l.warnings
            .iter()
            .any(|w| w.to_string().contains("normalTexture")),
        "{:?}",
        l.warnings
    );
}

fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn normals_around_a_crowded_vertex_are_linear_work_and_right() {
    use textura::glam::Vec3;
    use textura::pipeline::{Mesh, Vertex};
    use textura::scene::meshes::{compute_normals, MANY_FACES};
    // A flat fan: every face normal is +z, however many faces share the centre (grouped).
    // A cone fan with more distinct normals than MANY_FACES: the centre takes the average of
    // all (the axis), the rim vertices their own two faces (the per-face rule).
    for (k, height) in [
        (100usize, 0.0f32),
        (4 * MANY_FACES, 0.0),
        (4 * MANY_FACES, 0.5),
    ] {
        let mut m = Mesh::default();
        m.vertices.push(Vertex {
            position: Vec3::new(0.0, 0.0, height),
            ..Vertex::default()
        });
        for i in 0..=k {
            let a = std::f32::consts::TAU * i as f32 / k as f32;
            m.vertices.push(Vertex {
                position: Vec3::new(a.cos(), a.sin(), 0.0),
                ..Vertex::default()
            });
        }
        m.triangles = (0..k as u32).map(|i| [0, i + 1, i + 2]).collect();
        compute_normals(&mut m, 60.0);
        for (t, tri) in m.triangles.iter().enumerate() {
            let centre = m.vertices[tri[0] as usize].normal;
            if height == 0.0 {
                assert!(
                    (centre - Vec3::Z).length() < 1e-5,
                    "{k}: face {t}: {centre}"
                );
            } else {
                assert!(
                    centre.z > 0.999,
                    "{k}: the cone's apex takes the axis: {centre}"
                );
                let rim = m.vertices[tri[1] as usize].normal;
                assert!(
                    rim.z < 0.95 && rim.z > 0.8,
                    "{k}: a rim vertex keeps its slope: {rim}"
                );
            }
        }
    }
}
