//! An environment map's images ([`EnvMap`]) and conversion between layouts.
//!
//! A converted texel is the average of the source over the texel's solid angle: the texel is
//! cut into `n x n` cells, each cell's direction is looked up in the source (bilinear, with
//! the source layout's wraps and seamless cube filtering) and weighted by the cell's solid
//! angle. `n` is the square root of how many source texels the output texel covers
//! (`ceil(√(Ω_out / Ω_src))`, at most [`MAX_CELLS`]): one cell when magnifying, so
//! enlarging is bilinear, not blocky; as many as needed when shrinking, so nothing aliases.

use glam::{DVec3, DVec4, Vec2, Vec3, Vec4};
use rayon::prelude::*;

use super::Layout;
use crate::error::{Error, Result};
use crate::sampler::{BoundTexture, Footprint, MagFilter, MinFilter, SamplerState};
use crate::texture::{BaseFormat, Encoding, Image, Texture};

/// The most cells per axis a converted texel averages (a 16 x 16 grid).
pub const MAX_CELLS: u32 = 16;

/// The largest `size` a conversion makes (a cube face, a sphere map's edge, a paraboloid
/// half's, a lat-long map's width).
pub const MAX_SIZE: u32 = 8192;

/// An environment map: its layout and its images (six cube faces in GL's order, or one).
#[derive(Clone, Debug)]
pub struct EnvMap {
    layout: Layout,
    images: Vec<Image>,
    encoding: Encoding,
}

impl EnvMap {
    /// A map of `layout` from its images (six square faces of one size for `cube`, else
    /// one image), stored in `encoding`.
    pub fn new(layout: Layout, images: Vec<Image>, encoding: Encoding) -> Result<Self> {
        if layout == Layout::Flat {
            return Err(Error::invalid(
                "layout",
                "\"2d\" is not an environment layout (cube, sphere_map, latlong, paraboloid)",
            ));
        }
        if images.len() != layout.faces() {
            return Err(Error::invalid(
                "environment map",
                format!(
                    "a {} map has {} image(s), got {}",
                    crate::names::Named::name(layout),
                    layout.faces(),
                    images.len()
                ),
            ));
        }
        if layout == Layout::Cube {
            let w = images[0].width();
            if let Some((f, i)) = images
                .iter()
                .enumerate()
                .find(|(_, i)| i.width() != w || i.height() != w)
            {
                return Err(Error::invalid(
                    format!("cube face {}", crate::texture::CubeFace::ALL[f].name()),
                    format!(
                        "is {}x{}; the faces must be square and {w}x{w} like +x",
                        i.width(),
                        i.height()
                    ),
                ));
            }
        }
        Ok(EnvMap {
            layout,
            images: images.into_iter().map(|i| i.encoded(encoding)).collect(),
            encoding,
        })
    }

    /// The layout.
    #[must_use]
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The images (six faces in GL's order for a cube).
    #[must_use]
    pub fn images(&self) -> &[Image] {
        &self.images
    }

    /// How the texels are stored (RGBA32F for HDR maps).
    #[must_use]
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// The map's `size` as [`Layout::image_size`] counts it.
    #[must_use]
    pub fn size(&self) -> u32 {
        let i = &self.images[0];
        match self.layout {
            Layout::Paraboloid => i.height(),
            Layout::LatLong => i.width(),
            _ => i.width(),
        }
    }

    /// The images as a texture (a cube map for `cube`, else 2D), with their mipmap chains
    /// generated when `mipmaps` is set.
    pub fn texture(&self, mipmaps: bool) -> Result<Texture> {
        let chain = |img: &Image| {
            if mipmaps {
                crate::texture::mipmap::generate(img.clone(), self.encoding)
            } else {
                vec![img.clone()]
            }
        };
        if self.layout == Layout::Cube {
            let faces: [Vec<Image>; 6] = std::array::from_fn(|f| chain(&self.images[f]));
            Texture::new_cube(faces, BaseFormat::Rgba, self.encoding)
        } else {
            Texture::new_2d(chain(&self.images[0]), BaseFormat::Rgba, self.encoding)
        }
    }

    /// The sampler a conversion reads this map with: LINEAR without mipmaps, the layout's
    /// wraps, seamless across cube faces.
    fn sampler(&self) -> SamplerState {
        let (s, t) = self.layout.wrap();
        SamplerState {
            min_filter: MinFilter::Linear,
            mag_filter: MagFilter::Linear,
            wrap_s: s,
            wrap_t: t,
            cube_seamless: true,
            ..SamplerState::default()
        }
    }

    /// A map of `layout` whose `size` is `size`, each texel the solid-angle average of
    /// `f` over `cells x cells` cells (an analytic environment, say).
    pub fn from_fn(
        layout: Layout,
        size: u32,
        encoding: Encoding,
        cells: u32,
        f: impl Fn(DVec3) -> Vec4 + Sync,
    ) -> Result<EnvMap> {
        let cells = cells.clamp(1, MAX_CELLS);
        resample(layout, size, encoding, |_, _| cells, f)
    }

    /// This map in `to` at `size` (see the module's introduction for the filter). HDR values
    /// stay float.
    pub fn convert(&self, to: Layout, size: u32) -> Result<EnvMap> {
        let tex = self.texture(false)?;
        let bound = self.sampler().bind(&tex)?;
        let src = self.layout;
        let (w, h) = (self.images[0].width(), self.images[0].height());
        let cells = |omega: f64, d: DVec3| {
            let (face, s, t) = src.locate(d);
            let src_omega = src.texel_solid_angle(face, s, t, w, h).max(1e-30);
            ((omega / src_omega).sqrt().ceil() as u32).clamp(1, MAX_CELLS)
        };
        resample(to, size, self.encoding, cells, |d| read(&bound, src, d))
    }

    /// The map's value in direction `d`, filtered bilinearly (what a conversion reads).
    pub fn lookup(&self, d: DVec3) -> Result<Vec4> {
        let tex = self.texture(false)?;
        Ok(read(&self.sampler().bind(&tex)?, self.layout, d))
    }
}

/// A bilinear lookup of direction `d` in a bound single-level map of `layout`.
fn read(bound: &BoundTexture<'_>, layout: Layout, d: DVec3) -> Vec4 {
    if layout == Layout::Cube {
        bound.sample_cube(d.as_vec3(), Vec3::ZERO, Vec3::ZERO, 0.0)
    } else {
        let (_, s, t) = layout.locate(d);
        let fp = Footprint {
            st: Vec2::new(s as f32, t as f32),
            d_dx: Vec2::ZERO,
            d_dy: Vec2::ZERO,
        };
        bound.sample(&fp, 0.0)
    }
}

/// Builds a map of `layout` at `size`: each output texel split into `cells(Ω, d)` cells per
/// axis (Ω its solid angle, d its centre's direction), each cell's `f` weighted by the cell's
/// solid angle. Rows in parallel; the result does not depend on the thread count.
fn resample(
    layout: Layout,
    size: u32,
    encoding: Encoding,
    cells: impl Fn(f64, DVec3) -> u32 + Sync,
    f: impl Fn(DVec3) -> Vec4 + Sync,
) -> Result<EnvMap> {
    if layout == Layout::Flat {
        return Err(Error::invalid(
            "layout",
            "\"2d\" is not an environment layout (cube, sphere_map, latlong, paraboloid)",
        ));
    }
    if !(1..=MAX_SIZE).contains(&size) || (layout == Layout::LatLong && size < 2) {
        return Err(Error::invalid(
            "size",
            format!("{size} is outside 1..={MAX_SIZE} (2.. for latlong, whose height is size / 2)"),
        ));
    }
    let (w, h) = layout.image_size(size);
    let images = (0..layout.faces())
        .map(|face| {
            let rows: Vec<Vec<Vec4>> = (0..h)
                .into_par_iter()
                .map(|j| {
                    (0..w)
                        .map(|i| texel(layout, face, i, j, w, h, &cells, &f))
                        .collect()
                })
                .collect();
            Image::new(w, h, rows.concat())
        })
        .collect::<Result<Vec<_>>>()?;
    EnvMap::new(layout, images, encoding)
}

/// One output texel of [`resample`].
#[allow(clippy::too_many_arguments)]
fn texel(
    layout: Layout,
    face: usize,
    i: u32,
    j: u32,
    w: u32,
    h: u32,
    cells: &impl Fn(f64, DVec3) -> u32,
    f: &impl Fn(DVec3) -> Vec4,
) -> Vec4 {
    let (s, t) = ((i as f64 + 0.5) / w as f64, (j as f64 + 0.5) / h as f64);
    let omega = layout.texel_solid_angle(face, s, t, w, h);
    let n = cells(omega, layout.direction(face, s, t)).max(1);
    let (mut sum, mut total, mut plain) = (DVec4::ZERO, 0.0, DVec4::ZERO);
    for b in 0..n {
        for a in 0..n {
            let cs = (i as f64 + (a as f64 + 0.5) / n as f64) / w as f64;
            let ct = (j as f64 + (b as f64 + 0.5) / n as f64) / h as f64;
            let v = f(layout.direction(face, cs, ct)).as_dvec4();
            let wgt = if n == 1 {
                1.0
            } else {
                layout.texel_solid_angle(face, cs, ct, w * n, h * n)
            };
            sum += v * wgt;
            total += wgt;
            plain += v;
        }
    }
    // Outside the sphere map's disc every cell is the rim's one direction (weight 0).
    if total > 0.0 {
        (sum / total).as_vec4()
    } else {
        (plain / (n * n) as f64).as_vec4()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth environment: low-order functions of the direction.
    fn smooth(d: DVec3) -> Vec4 {
        Vec4::new(
            (0.5 + 0.4 * d.x) as f32,
            (0.5 + 0.3 * d.y * d.z + 0.1 * d.y) as f32,
            (0.5 + 0.4 * d.z * d.x.abs()) as f32,
            1.0,
        )
    }

    fn psnr(a: &EnvMap, b: &EnvMap) -> f64 {
        let mut se = 0.0;
        let mut n = 0usize;
        for (x, y) in a.images().iter().zip(b.images()) {
            for (p, q) in x.texels().iter().zip(y.texels().iter()) {
                let d = (*p - *q).truncate().as_dvec3();
                se += d.length_squared();
                n += 3;
            }
        }
        10.0 * (1.0 / (se / n as f64)).log10()
    }

    #[test]
    fn cube_to_latlong_to_cube_of_a_smooth_map_is_above_40_db() {
        let cube = EnvMap::from_fn(Layout::Cube, 64, Encoding::Float32, 4, smooth).unwrap();
        for via in [Layout::LatLong, Layout::Paraboloid, Layout::SphereMap] {
            let size = if via == Layout::LatLong { 256 } else { 128 };
            let there = cube.convert(via, size).unwrap();
            let back = there.convert(Layout::Cube, 64).unwrap();
            let p = psnr(&cube, &back);
            // The sphere map squeezes the back hemisphere into its rim: it loses more.
            let want = if via == Layout::SphereMap { 30.0 } else { 40.0 };
            assert!(p > want, "cube -> {via:?} -> cube: {p:.1} dB");
        }
    }

    #[test]
    fn six_constant_faces_convert_to_exact_constants_away_from_edges() {
        let colours: [Vec4; 6] =
            std::array::from_fn(|f| Vec4::new(f as f32 / 5.0, 1.0 - f as f32 / 5.0, 0.5, 1.0));
        let faces = colours.map(|c| Image::filled(32, 32, c).unwrap()).to_vec();
        let cube = EnvMap::new(Layout::Cube, faces, Encoding::Unorm8).unwrap();
        let ll = cube.convert(Layout::LatLong, 128).unwrap();
        let img = &ll.images()[0];
        let mut checked = 0;
        for j in 0..img.height() {
            for i in 0..img.width() {
                let s = (i as f64 + 0.5) / img.width() as f64;
                let t = (j as f64 + 0.5) / img.height() as f64;
                let d = Layout::LatLong.direction(0, s, t);
                // Away from the cube's edges: the major component clearly the largest.
                let a = d.abs();
                let mut c = [a.x, a.y, a.z];
                c.sort_by(f64::total_cmp);
                if c[2] - c[1] < 0.15 {
                    continue;
                }
                let (face, _, _) = Layout::Cube.locate(d);
                // The 8-bit value of the face, exactly (the float path differs by an ulp).
                let want = cube.images()[face].texel(0, 0);
                assert!(
                    (img.texel(i, j) - want).abs().max_element() < 1e-6,
                    "({i}, {j})"
                );
                checked += 1;
            }
        }
        assert!(checked > 5000);
    }

    #[test]
    fn hdr_values_above_one_survive_a_round_trip() {
        let sun = |d: DVec3| {
            if d.y > 0.9 {
                Vec4::new(20.0, 18.0, 15.0, 1.0)
            } else {
                Vec4::new(0.3, 0.4, 0.5, 1.0)
            }
        };
        let ll = EnvMap::from_fn(Layout::LatLong, 128, Encoding::Float32, 2, sun).unwrap();
        let cube = ll.convert(Layout::Cube, 32).unwrap();
        let back = cube.convert(Layout::LatLong, 128).unwrap();
        let top = back.images()[0].texel(10, 1);
        assert!(top.x > 19.0 && top.x < 20.001, "{top}");
        // The energy of the bright cap is kept (solid-angle weighted means agree).
        let mean = |m: &EnvMap| {
            let img = &m.images()[0];
            let mut s = 0.0;
            let mut w = 0.0;
            for j in 0..img.height() {
                for i in 0..img.width() {
                    let (u, v) = ((i as f64 + 0.5) / 128.0, (j as f64 + 0.5) / 64.0);
                    let o = Layout::LatLong.texel_solid_angle(0, u, v, 128, 64);
                    s += img.texel(i, j).x as f64 * o;
                    w += o;
                }
            }
            s / w
        };
        let (a, b) = (mean(&ll), mean(&back));
        assert!((a - b).abs() / a < 0.02, "{a} vs {b}");
    }

    #[test]
    fn shrinking_averages_instead_of_aliasing() {
        // A lat-long map of 1-texel stripes in longitude: shrunk 8 times it is their mean,
        // not whichever stripe a point sample hits.
        let stripes = Image::from_fn(512, 256, |i, _| {
            if i % 2 == 0 {
                Vec4::ONE
            } else {
                Vec4::new(0.0, 0.0, 0.0, 1.0)
            }
        })
        .unwrap();
        let ll = EnvMap::new(Layout::LatLong, vec![stripes], Encoding::Float32).unwrap();
        let small = ll.convert(Layout::LatLong, 64).unwrap();
        for (k, t) in small.images()[0].texels().iter().enumerate() {
            assert!((t.x - 0.5).abs() < 0.05, "texel {k}: {t}");
        }
    }

    #[test]
    fn colours_are_continuous_across_every_seam() {
        // Paths of directions crossing the paraboloid's z = 0 circle, the cube's face edges
        // and the lat-long map's longitude seam, in steps of 0.002 rad: each step's colour
        // change stays within what a smooth map changes over that step (no jump).
        let src = EnvMap::from_fn(Layout::Cube, 64, Encoding::Float32, 2, smooth).unwrap();
        for layout in [Layout::Paraboloid, Layout::Cube, Layout::LatLong] {
            let m = if layout == Layout::Cube {
                src.clone()
            } else {
                src.convert(layout, 128).unwrap()
            };
            let tex = m.texture(false).unwrap();
            let bound = m.sampler().bind(&tex).unwrap();
            for (axis, y) in [(0usize, 0.0), (0, 0.4), (1, 0.0), (1, -0.5)] {
                let dir = |a: f64| match axis {
                    // Around y: through +x, +z and -z (the paraboloid's rim, the cube's
                    // vertical edges, the lat-long seam at +z).
                    0 => DVec3::new(a.cos(), y, a.sin()),
                    _ => DVec3::new(a.sin(), y + a.cos(), 0.7),
                };
                let mut prev = read(&bound, layout, dir(0.0));
                for k in 1..3200 {
                    let v = read(&bound, layout, dir(k as f64 * 0.002));
                    let step = (v - prev).abs().max_element();
                    assert!(
                        step < 0.01,
                        "{layout:?} axis {axis} y {y} step {k}: {prev} -> {v}"
                    );
                    prev = v;
                }
            }
        }
    }

    #[test]
    fn every_layout_converts_to_every_other() {
        let src = EnvMap::from_fn(Layout::LatLong, 128, Encoding::Unorm8, 2, smooth).unwrap();
        for a in [
            Layout::Cube,
            Layout::SphereMap,
            Layout::LatLong,
            Layout::Paraboloid,
        ] {
            let m = src.convert(a, 32).unwrap();
            assert_eq!(m.images().len(), a.faces());
            assert_eq!(
                (m.images()[0].width(), m.images()[0].height()),
                a.image_size(32)
            );
            // The colour in a few directions matches the analytic one.
            for d in [
                DVec3::X,
                DVec3::new(0.3, 0.5, -0.8),
                DVec3::new(-0.2, -0.6, 0.4),
            ] {
                let v = m.lookup(d).unwrap();
                assert!(
                    (v - smooth(d.normalize())).abs().max_element() < 0.03,
                    "{a:?} {d}: {v}"
                );
            }
        }
        assert!(src.convert(Layout::Flat, 32).is_err());
        assert!(src.convert(Layout::Cube, 0).is_err());
    }
}
