//! `capture`: an environment rendered from the scene itself, the lecture's "eye at the
//! centre of the object". Six 90° views from the capture's position, one per cube face,
//! each oriented as Table 8.27 reads the face (GL's cube map is left-handed, so each view is
//! mirrored left to right), drawn with the scene's own pipeline, lights and background, then
//! read back (glCopyTexImage2D into each face), converted to the texture's layout if it is
//! not a cube, and given fresh mipmaps.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::textures::Named;
use super::{camera, finite, Eye, Prepared};
use crate::environment::{EnvMap, Layout};
use crate::error::Result;
use crate::pipeline::{transform, Framebuffer};
use crate::scene::parse::Parsed;
use crate::texture::{CubeFace, Encoding, Image};

/// Renders every capture texture of `textures` in order (a later capture sees the earlier
/// ones' results) and puts the results where the stand-ins were.
pub(super) fn run_all(p: &Parsed, textures: &[Named], prepared: &mut Prepared) -> Result<()> {
    for (i, t) in textures.iter().enumerate() {
        let Some((c, mipmaps)) = &t.capture else {
            continue;
        };
        let f = |k: &str| format!("texture[{i}].capture.{k}");
        let position = Vec3::from(finite(p, &f("position"), c.position)?);
        if !(c.near.is_finite() && c.far.is_finite() && c.near > 0.0 && c.far > c.near) {
            return Err(p.error(
                &f("near"),
                format!("needs 0 < near < far (near {}, far {})", c.near, c.far),
            ));
        }
        for (k, name) in c.exclude.iter().enumerate() {
            if !prepared.objects.iter().any(|o| &o.name == name) {
                let names: Vec<&str> = prepared.objects.iter().map(|o| o.name.as_str()).collect();
                return Err(p.error(
                    &f(&format!("exclude[{k}]")),
                    format!("no object named \"{name}\" (objects: {})", names.join(", ")),
                ));
            }
        }
        // Objects that show this texture are left out: they are what looks at the capture.
        let stand_in = t.texture.clone();
        let skip: Vec<bool> = prepared
            .objects
            .iter()
            .map(|o| {
                c.exclude.contains(&o.name)
                    || o.parts.iter().any(|part| {
                        part.units
                            .iter()
                            .any(|u| Arc::ptr_eq(&u.texture, &stand_in))
                    })
            })
            .collect();
        let n = c.size as u32;
        let projection = transform::perspective(90.0, 1.0, c.near, c.far);
        let mut faces = Vec::with_capacity(6);
        for face in CubeFace::ALL {
            let view = face_view(face, position);
            let lighting = camera::lighting(p, view)?;
            let eye = Eye {
                projection,
                view,
                lighting: &lighting,
            };
            let mut fb = if prepared.hdr {
                Framebuffer::new_hdr(n, n)?
            } else {
                Framebuffer::new(n, n)?
            };
            prepared.draw_scene(&mut fb, &eye, &|o| skip[o])?;
            // glCopyTexImage2D of the whole view (bottom row first, as GL copies), then in a
            // face's order: its top row first, and the view's right is the face's -s (the
            // cube map is left-handed).
            let img = fb.copy_to_image(0, 0, n, n)?;
            faces.push(Image::from_fn(n, n, |x, y| {
                img.texel(n - 1 - x, n - 1 - y)
            })?);
        }
        let enc = if prepared.hdr {
            Encoding::Float32
        } else {
            Encoding::Unorm8
        };
        let mut map = EnvMap::new(Layout::Cube, faces, enc).map_err(|e| p.at(&f("size"), e))?;
        if t.layout != Layout::Cube {
            map = map
                .convert(t.layout, n)
                .map_err(|e| p.at(&f("layout"), e))?;
        }
        prepared.replace_texture(&stand_in, map.texture(*mipmaps)?);
    }
    Ok(())
}

/// The view of cube face `face` from `position`: looking along the face's axis with the
/// face's t axis pointing down the view (t = 0 is the top row of a face's picture).
pub(super) fn face_view(face: CubeFace, position: Vec3) -> Mat4 {
    let forward = face.direction(0.0, 0.0);
    let down = face.direction(0.0, 1.0) - forward;
    transform::look_at(position, position + forward, -down)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn each_face_view_sees_its_face_mirrored() {
        // A pixel's view ray, through the face's projection, is the direction of the face's
        // texel at the mirrored column and the same row (counted from the top).
        let proj = transform::perspective(90.0, 1.0, 0.1, 10.0);
        for face in CubeFace::ALL {
            let inv = (proj * face_view(face, Vec3::ZERO)).inverse();
            for (x, y) in [(0.25f32, 0.3f32), (0.8, 0.1), (0.5, 0.5)] {
                // Window (x, y) from the top left, in [0, 1].
                let ndc = Vec4::new(2.0 * x - 1.0, 1.0 - 2.0 * y, 0.5, 1.0);
                let w = inv * ndc;
                let ray = (w.truncate() / w.w).normalize();
                let fc = crate::texture::cube::select(ray);
                assert_eq!(fc.face, face);
                assert!(
                    (fc.st.x - (1.0 - x)).abs() < 1e-5,
                    "{face:?} s {} vs {}",
                    fc.st.x,
                    1.0 - x
                );
                assert!((fc.st.y - y).abs() < 1e-5, "{face:?} t");
            }
        }
    }
}
