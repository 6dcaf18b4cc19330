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
    for (k, v) in [
        ("fovy", cam.fovy),
        ("near", cam.near),
        ("far", cam.far),
        ("left", cam.left),
        ("right", cam.right),
        ("bottom", cam.bottom),
        ("top", cam.top),
    ] {
        finite(p, &format!("camera.{k}"), [v])?;
    }
    if let Some(a) = cam.aspect {
        if !(a.is_finite() && a > 0.0) {
            return Err(p.error(
                "camera.aspect",
                format!("{a} is not a positive finite number"),
            ));
        }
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
        Vec3::from(finite(p, "camera.eye", cam.eye)?),
        Vec3::from(finite(p, "camera.center", cam.center)?),
        Vec3::from(finite(p, "camera.up", cam.up)?),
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
            let f = |k: &str| format!("light[{i}].{k}");
            let pos = Vec4::from(finite(p, &f("position"), l.position)?);
            if !(l.spot_cutoff == 180.0 || (0.0..=90.0).contains(&l.spot_cutoff)) {
                return Err(p.error(
                    &f("spot_cutoff"),
                    format!(
                        "{} is not in 0..=90 or 180 (GL's SPOT_CUTOFF)",
                        l.spot_cutoff
                    ),
                ));
            }
            if !(0.0..=128.0).contains(&l.spot_exponent) {
                return Err(p.error(
                    &f("spot_exponent"),
                    format!("{} is not in 0..=128 (GL's SPOT_EXPONENT)", l.spot_exponent),
                ));
            }
            for (k, a) in [
                ("constant_attenuation", l.constant_attenuation),
                ("linear_attenuation", l.linear_attenuation),
                ("quadratic_attenuation", l.quadratic_attenuation),
            ] {
                if !(a.is_finite() && a >= 0.0) {
                    return Err(p.error(
                        &f(k),
                        format!(
                            "{a} is not a finite number >= 0 (GL refuses negative attenuation)"
                        ),
                    ));
                }
            }
            Ok(Light {
                position: view * pos,
                ambient: Vec4::from(finite(p, &f("ambient"), l.ambient)?),
                diffuse: Vec4::from(finite(p, &f("diffuse"), l.diffuse)?),
                specular: Vec4::from(finite(p, &f("specular"), l.specular)?),
                spot_direction: (view
                    * Vec3::from(finite(p, &f("spot_direction"), l.spot_direction)?).extend(0.0))
                .xyz(),
                spot_exponent: l.spot_exponent,
                spot_cutoff: l.spot_cutoff,
                constant_attenuation: l.constant_attenuation,
                linear_attenuation: l.linear_attenuation,
                quadratic_attenuation: l.quadratic_attenuation,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Lighting {
        global_ambient: Vec4::from(finite(
            p,
            "lighting.global_ambient",
            s.lighting.global_ambient,
        )?),
        local_viewer: s.lighting.local_viewer,
        separate_specular: s.lighting.separate_specular,
        two_side: s.lighting.two_side,
        lights,
    })
}
