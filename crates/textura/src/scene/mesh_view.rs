//! A scene for a mesh file on its own (`textura render model.glb -o out.png`): the file's
//! own camera when it has one, else a camera that frames the mesh's bounds from the front and
//! a little above, with a headlight (a directional light from the eye), as a model viewer
//! shows a model. The scene is TOML text like any other, so `--set` reaches every key.

use std::path::Path;

use glam::{Mat4, Vec3, Vec4};

use super::meshes::{self, Loaded};
use crate::error::{Error, Result};

/// Vertical field of view of the framing camera, in degrees.
const FOVY: f32 = 40.0;

/// The scene text that shows the mesh file at `path` (OBJ, glTF or GLB).
pub fn mesh_scene(path: &Path) -> Result<String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let loaded: Loaded = match ext.as_str() {
        "obj" => meshes::load_obj(path, true)?,
        "gltf" | "glb" => meshes::load_gltf(path)?,
        _ => {
            return Err(Error::Mesh {
                path: path.to_path_buf(),
                reason: "unknown mesh format (use .obj, .gltf or .glb)".into(),
            })
        }
    };
    let (lo, hi) = loaded
        .parts
        .iter()
        .flat_map(|p| p.mesh.vertices.iter())
        .map(|v| v.position)
        .filter(|p| p.is_finite())
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(Error::Mesh {
            path: path.to_path_buf(),
            reason: "has no finite vertex to frame".into(),
        });
    }
    let center = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-6);
    let abs = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let mesh = toml::Value::String(abs.to_string_lossy().into_owned()).to_string();
    let list = |m: Mat4| {
        let v: Vec<String> = m.to_cols_array().iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", v.join(", "))
    };
    let (camera, toward_eye, width) = match loaded.camera {
        Some(c) => {
            // The eye looks down its -z: the direction to the eye is +z of its frame.
            let to_eye = c.view.inverse() * Vec4::Z;
            let width = (512.0 * c.aspect.unwrap_or(1.0))
                .round()
                .clamp(16.0, 4096.0);
            (
                format!(
                    "projection_matrix = {}\nview_matrix = {}\n",
                    list(c.projection),
                    list(c.view)
                ),
                to_eye.truncate().normalize_or(Vec3::Z),
                width as u32,
            )
        }
        None => {
            let dir = Vec3::new(0.0, 0.35, 1.0).normalize();
            let dist = radius / (FOVY.to_radians() * 0.5).sin() * 1.05;
            let eye = center + dir * dist;
            let v3 = |v: Vec3| format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z);
            (
                format!(
                    "fovy = {FOVY:?}\nnear = {:?}\nfar = {:?}\neye = {}\ncenter = {}\n",
                    (dist - radius * 1.5).max(dist * 0.01),
                    dist + radius * 1.5,
                    v3(eye),
                    v3(center)
                ),
                dir,
                512,
            )
        }
    };
    Ok(format!(
        "# {}, framed\n[output]\nwidth = {width}\nheight = 512\nbackground = [0.2, 0.2, 0.22, 1.0]\n\n[camera]\n{camera}\n# A headlight: a directional light from the eye.\n[[light]]\nposition = [{:?}, {:?}, {:?}, 0.0]\n\n[[object]]\nmesh = {mesh}\n",
        path.display(),
        toward_eye.x,
        toward_eye.y,
        toward_eye.z
    ))
}
