//! glTF files as careless or hostile users bring them: every malformed document is a clear
//! error naming the file and the JSON path, never a panic; well-formed ones load, embedded
//! `data:` images included.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};
use textura::scene::meshes::load_gltf;

/// A buffer of three vertices (positions, normals, texcoords, colours) and three u16
/// indices, `indices` giving their values.
fn buffer(indices: [u16; 3]) -> Vec<u8> {
    let mut b = Vec::new();
    let f = |b: &mut Vec<u8>, v: &[f32]| v.iter().for_each(|x| b.extend(x.to_le_bytes()));
    f(&mut b, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    f(&mut b, &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    f(&mut b, &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    f(&mut b, &[1.0; 12]);
    indices.iter().for_each(|i| b.extend(i.to_le_bytes()));
    b.extend([0, 0]);
    b
}

fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A 2x2 PNG as a data URI.
fn png_uri() -> String {
    let mut png = Vec::new();
    image::RgbaImage::from_raw(2, 2, [255, 0, 0, 255].repeat(4))
        .unwrap()
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    format!("data:image/png;base64,{}", base64(&png))
}

/// A well-formed one-triangle glTF with every attribute textura reads and an embedded
/// base-colour image.
fn document(indices: [u16; 3]) -> Value {
    let buf = buffer(indices);
    json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": buf.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&buf)) }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 144 },
            { "buffer": 0, "byteOffset": 144, "byteLength": 6 }
        ],
        "accessors": [
            { "bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0] },
            { "bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3, "type": "VEC3" },
            { "bufferView": 0, "byteOffset": 72, "componentType": 5126, "count": 3, "type": "VEC2" },
            { "bufferView": 0, "byteOffset": 96, "componentType": 5126, "count": 3, "type": "VEC4" },
            { "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }
        ],
        "images": [{ "uri": png_uri() }],
        "textures": [{ "source": 0 }],
        "materials": [{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }],
        "meshes": [{ "primitives": [{
            "attributes": { "POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "COLOR_0": 3 },
            "indices": 4,
            "material": 0
        }] }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }],
        "scene": 0
    })
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p
}

#[test]
fn a_well_formed_file_with_an_embedded_image_loads() {
    let dir = tempfile::tempdir().unwrap();
    let l = load_gltf(&write(dir.path(), "ok.gltf", &document([0, 1, 2]))).unwrap();
    assert_eq!(l.parts.len(), 1);
    assert_eq!(l.parts[0].mesh.triangles, vec![[0, 1, 2]]);
    // The data: image is the base-colour texture: red.
    let unit = &l.parts[0].units[0];
    let t = unit.texture.levels(0)[0].texel(0, 0);
    assert_eq!(t.to_array(), [1.0, 0.0, 0.0, 1.0]);
}

#[test]
fn malformed_documents_are_errors_that_name_the_file_and_the_place() {
    let dir = tempfile::tempdir().unwrap();
    type Edit = fn(&mut Value);
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "color_vec2",
            |d| d["accessors"][3]["type"] = json!("VEC2"),
            "COLOR_0",
        ),
        (
            "missing_accessor",
            |d| d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(99),
            "accessor",
        ),
        (
            "float_indices",
            |d| d["accessors"][4]["componentType"] = json!(5126),
            "indices",
        ),
        (
            "normal_vec2",
            |d| d["accessors"][1]["type"] = json!("VEC2"),
            "NORMAL",
        ),
        (
            "texcoord_scalar",
            |d| d["accessors"][2]["type"] = json!("SCALAR"),
            "TEXCOORD_0",
        ),
        (
            "image_view_no_mime",
            |d| d["images"][0] = json!({ "bufferView": 1 }),
            "mimeType",
        ),
        (
            "image_no_source",
            |d| d["images"][0] = json!({}),
            "images[0]",
        ),
        (
            "node_own_child",
            |d| d["nodes"][0]["children"] = json!([0]),
            "nodes[0]",
        ),
        (
            "node_cycle",
            |d| {
                d["nodes"] = json!([{ "mesh": 0, "children": [1] }, { "children": [0] }]);
            },
            "nodes",
        ),
        (
            "indices_past_buffer",
            |d| d["accessors"][4]["count"] = json!(300),
            "indices",
        ),
        (
            "positions_past_buffer",
            |d| d["accessors"][0]["byteOffset"] = json!(140),
            "POSITION",
        ),
        (
            "view_past_buffer",
            |d| d["bufferViews"][0]["byteLength"] = json!(100000),
            "bufferViews[0]",
        ),
        (
            "count_mismatch",
            |d| d["accessors"][2]["count"] = json!(2),
            "POSITION has 3",
        ),
        (
            "bad_data_uri",
            |d| d["images"][0]["uri"] = json!("data:image/png;base64,@@@"),
            "base64",
        ),
    ];
    for (name, edit, needle) in cases {
        let mut d = document([0, 1, 2]);
        edit(&mut d);
        let p = write(dir.path(), &format!("{name}.gltf"), &d);
        let e = load_gltf(&p).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(&format!("{name}.gltf")), "{name}: {e}");
        assert!(e.contains(needle), "{name}: {e}");
    }
    // Indices past the vertices, and no normals to read (textura generates them).
    let mut d = document([0, 1, 7]);
    d["meshes"][0]["primitives"][0]["attributes"]
        .as_object_mut()
        .unwrap()
        .remove("NORMAL");
    let e = load_gltf(&write(dir.path(), "far.gltf", &d))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("index 7 is past the 3 vertices"), "{e}");
}

/// Renders the one-triangle document with `double_sided` seen from `eye_z` (+3: its front,
/// -3: its back) under a headlight; returns the brightest red and how many pixels are not the
/// background.
fn seen(double_sided: Option<bool>, eye_z: f32) -> (u8, usize) {
    let dir = tempfile::tempdir().unwrap();
    let mut d = document([0, 1, 2]);
    d["materials"][0] = match double_sided {
        Some(b) => json!({ "doubleSided": b }),
        None => json!({}),
    };
    write(dir.path(), "tri.gltf", &d);
    let scene = dir.path().join("s.toml");
    std::fs::write(
        &scene,
        format!(
            "[output]\nwidth = 32\nheight = 32\nbackground = [0.0, 0.0, 1.0, 1.0]\n[camera]\nprojection = \"ortho\"\nnear = 0.1\nfar = 10.0\neye = [0.0, 0.0, {eye_z:?}]\n[lighting]\nglobal_ambient = [0.0, 0.0, 0.0, 1.0]\n[[light]]\nposition = [0.0, 0.0, {:?}, 0.0]\n[[object]]\nmesh = \"tri.gltf\"\n",
            eye_z.signum()
        ),
    )
    .unwrap();
    let (fb, _) = textura::scene::load(&scene, &[]).unwrap().render().unwrap();
    let mut brightest = 0u8;
    let mut drawn = 0;
    for y in 0..32 {
        for x in 0..32 {
            let p = fb.pixel(x, y);
            if p != [0, 0, 255, 255] {
                drawn += 1;
                brightest = brightest.max(p[0]);
            }
        }
    }
    (brightest, drawn)
}

#[test]
fn double_sided_materials_have_a_lit_back_and_single_sided_ones_none() {
    // The front: drawn and lit either way (N.L = 1: the material's diffuse 1 x light 1).
    let (front, n) = seen(Some(false), 3.0);
    assert!(n > 50 && front == 255, "{front} {n}");
    assert_eq!(seen(Some(true), 3.0).0, 255);
    // The back of a single-sided material (glTF's default) is culled.
    assert_eq!(seen(Some(false), -3.0).1, 0);
    assert_eq!(seen(None, -3.0).1, 0);
    // The back of a double-sided one is drawn and lit with the normal reversed.
    let (back, n) = seen(Some(true), -3.0);
    assert!(n > 50 && back == 255, "{back} {n}");
}
