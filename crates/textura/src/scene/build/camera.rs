//! The camera (gluPerspective or glOrtho, gluLookAt, or explicit matrices) and the lights.

use glam::{Mat4, Vec3, Vec4, Vec4Swizzles};

use super::{finite, mat16};
use crate::error::Result;
use crate::pipeline::{transform, Light, Lighting};
use crate::scene::config::Projection;
use crate::scene::parse::Parsed;

/// The projection matrix of `[camera]` for an output of `width x height`.
pub(super) fn projection(p: &Parsed, width: u32, height: u32) -> Result<Mat4> {
    let cam = &p.scene.camera;
    if let Some(m) = &cam.projection_matrix {
        return mat16(p, "camera.projection_matrix", m);
    }
    Ok(match cam.projection {
        Projection::Perspective => {
            if !(cam.near > 0.0 && cam.far > cam.near && cam.fovy > 0.0 && cam.fovy < 180.0) {
                return Err(p.error(
                    "camera",
                    format!(
                        "perspective needs 0 < near < far and 0 < fovy < 180 (near {}, far {}, fovy {})",
                        cam.near, cam.far, cam.fovy
                    ),
                ));
            }
            transform::perspective(
                cam.fovy,
                cam.aspect.unwrap_or(width as f32 / height as f32),
                cam.near,
                cam.far,
            )
        }
        Projection::Ortho => {
            if cam.left == cam.right || cam.bottom == cam.top || cam.near == cam.far {
                return Err(p.error(
                    "camera",
                    "ortho needs left != right, bottom != top, near != far",
                ));
            }
            transform::ortho(cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far)
        }
    })
}

/// The view matrix of `[camera]`.
pub(super) fn view(p: &Parsed) -> Result<Mat4> {
    let cam = &p.scene.camera;
    if let Some(m) = &cam.view_matrix {
        return mat16(p, "camera.view_matrix", m);
    }
    let (e, c, u) = (
        Vec3::from(cam.eye),
        Vec3::from(cam.center),
        Vec3::from(cam.up),
    );
    if (c - e).length_squared() == 0.0 || (c - e).cross(u).length_squared() == 0.0 {
        return Err(p.error(
            "camera",
            "eye, center and up must give a view direction not parallel to up",
        ));
    }
    Ok(transform::look_at(e, c, u))
}

/// The light model and the lights. Lights are given in world space and stored in eye space
/// (as glLight does with the modelview current at the time: the view matrix).
pub(super) fn lighting(p: &Parsed, view: Mat4) -> Result<Lighting> {
    let s = &p.scene;
    let lights = s
        .light
        .iter()
        .enumerate()
        .map(|(i, l)| -> Result<Light> {
            let pos = Vec4::from(finite(p, &format!("light[{i}].position"), l.position)?);
            Ok(Light {
                position: view * pos,
                ambient: Vec4::from(l.ambient),
                diffuse: Vec4::from(l.diffuse),
                specular: Vec4::from(l.specular),
                spot_direction: (view * Vec3::from(l.spot_direction).extend(0.0)).xyz(),
                spot_exponent: l.spot_exponent,
                spot_cutoff: l.spot_cutoff,
                constant_attenuation: l.constant_attenuation,
                linear_attenuation: l.linear_attenuation,
                quadratic_attenuation: l.quadratic_attenuation,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Lighting {
        global_ambient: Vec4::from(s.lighting.global_ambient),
        local_viewer: s.lighting.local_viewer,
        separate_specular: s.lighting.separate_specular,
        two_side: s.lighting.two_side,
        lights,
    })
}
