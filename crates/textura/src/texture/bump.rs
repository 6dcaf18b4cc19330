//! Height maps for bump mapping (Blinn 1978): the height's derivatives in texture space,
//! `B_u` and `B_v`, by central differences on the repeating texture, stored as a two-channel
//! gradient image or folded into a tangent-space normal map.
//!
//! Signs, derived rather than copied from the lecture's step 5 (whose cross-product terms are
//! flipped): the displaced surface is `P' = P + B N`, so `P'_u = P_u + B_u N` (the term `B N_u`
//! dropped for small bumps) and the normal `P'_u x P'_v = N' ≈ N + B_u (P_v x N) + B_v (N x P_u)`.
//! With an orthonormal frame `P_u = U`, `P_v = V`, `N = U x V`: `V x N = U`, `N x U = V`, so
//! `N' = N - B_u U - B_v V`: a height rising along +u tilts the normal towards -u.
//!
//! Texture space here is textura's: `u = s` to the right, `v = t` downwards in the picture. A
//! normal map uses GL's and glTF's convention instead (green up): its y axis points up the
//! picture, towards -v, so its y component is `+B_v`.

use glam::Vec4;

use super::image::Image;
use super::{BaseFormat, Encoding, Texture};
use crate::error::Result;

/// `(B_u, B_v)` of the red channel of `height`, times `scale`, per unit of u and v (the whole
/// texture is 1 across), by central differences with REPEAT at the edges.
#[must_use]
pub fn gradient_at(height: &Image, scale: f32, i: u32, j: u32) -> (f32, f32) {
    let (w, h) = (height.width(), height.height());
    let at = |x: i64, y: i64| {
        height
            .texel(x.rem_euclid(w as i64) as u32, y.rem_euclid(h as i64) as u32)
            .x
    };
    let (x, y) = (i as i64, j as i64);
    let bu = (at(x + 1, y) - at(x - 1, y)) * 0.5 * w as f32;
    let bv = (at(x, y + 1) - at(x, y - 1)) * 0.5 * h as f32;
    (scale * bu, scale * bv)
}

/// The tangent-space normal map of `height` displaced by `scale` (in units of the texture's
/// width): `N' = normalize(-B_u, +B_v, 1)` in GL's green-up convention, stored as
/// `0.5 + 0.5 N'` (alpha 1).
pub fn normal_map(height: &Image, scale: f32) -> Result<Image> {
    Image::from_fn(height.width(), height.height(), |i, j| {
        let (bu, bv) = gradient_at(height, scale, i, j);
        let n = glam::Vec3::new(-bu, bv, 1.0).normalize();
        (n * 0.5 + 0.5).extend(1.0)
    })
}

/// The gradient image: `(B_u, B_v)` in red and green, unencoded (for a float file).
pub fn gradient(height: &Image, scale: f32) -> Result<Image> {
    Image::from_fn(height.width(), height.height(), |i, j| {
        let (bu, bv) = gradient_at(height, scale, i, j);
        Vec4::new(bu, bv, 0.0, 1.0)
    })
}

/// A normal map's texture: `level0` with a mipmap chain whose texels are renormalised unit
/// normals (a box filter of unit vectors shortens them; lit unrenormalised, minified bumps
/// would darken). Level 0 is kept as it is.
pub fn normal_map_texture(level0: &Image, encoding: Encoding) -> Result<Texture> {
    let mut levels = super::mipmap::generate(level0.clone(), encoding);
    for l in levels.iter_mut().skip(1) {
        let n = Image::from_fn(l.width(), l.height(), |i, j| {
            let c = l.texel(i, j);
            let v = (c.truncate() * 2.0 - 1.0).normalize_or(glam::Vec3::Z);
            (v * 0.5 + 0.5).extend(c.w)
        })?;
        *l = n.encoded(encoding);
    }
    Texture::new_2d(levels, BaseFormat::Rgba, encoding)
}

/// A height texture's gradient texture for bump mapping: `(dh/du, dh/dv)` of `level0`'s red
/// channel per unit of the texture coordinates ([`gradient`] with scale 1), in float, with
/// its own mipmap chain (so minified bumps average out instead of sparkling).
pub fn gradient_texture(level0: &Image) -> Result<Texture> {
    Texture::with_mipmaps(gradient(level0, 1.0)?, BaseFormat::Rgba, Encoding::Float32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_height_rising_along_u_tilts_the_normal_towards_minus_u() {
        // h = a u on a 16-texel ramp (the interior, away from REPEAT's wrap): N' ∝ (-a, 0, 1).
        let a = 0.25f32;
        let img = Image::from_fn(16, 4, |i, _| Vec4::splat((i as f32 + 0.5) / 16.0)).unwrap();
        let nm = normal_map(&img, a).unwrap();
        for i in 2..14 {
            let n = nm.texel(i, 1).truncate() * 2.0 - 1.0;
            let want = glam::Vec3::new(-a, 0.0, 1.0).normalize();
            assert!((n - want).length() < 1e-5, "texel {i}: {n} vs {want}");
            assert!(n.x < 0.0, "tilted towards -u");
        }
        // The lecture's signs would tilt it towards +u.
        let lecture = glam::Vec3::new(a, 0.0, 1.0).normalize();
        let n = nm.texel(8, 1).truncate() * 2.0 - 1.0;
        assert!((n - lecture).length() > 0.3);
        // A height rising down the picture (+v) tilts the normal up the picture: +y, green up.
        let img = Image::from_fn(4, 16, |_, j| Vec4::splat((j as f32 + 0.5) / 16.0)).unwrap();
        let n = normal_map(&img, a).unwrap().texel(1, 8).truncate() * 2.0 - 1.0;
        assert!(n.y > 0.0 && n.x.abs() < 1e-6, "{n}");
        // A constant height is the flat normal (0, 0, 1) exactly.
        let flat = normal_map(&Image::filled(4, 4, Vec4::splat(0.7)).unwrap(), 3.0).unwrap();
        assert_eq!(flat.texel(2, 2), Vec4::new(0.5, 0.5, 1.0, 1.0));
    }
}
