//! Environment maps: the lecture's "texture indexed by the reflected ray", stored in any of
//! the four layouts it names, with the exact formulas from a direction `d = (x, y, z)` to a
//! texel and back ([`Layout`]), conversion between them that integrates each output texel's
//! solid angle ([`EnvMap::convert`]), and the files they are kept in ([`io`]).
//!
//! Directions are in the map's own frame (the scene's world or eye space, as the lookup
//! says), y up. `t = 0` is the picture's top row, as everywhere in textura; `d` need not be
//! unit length (every formula normalises it first).
//!
//! | layout | `(s, t)` of a direction | the texel's direction |
//! |---|---|---|
//! | `cube` | Table 8.27: face of the major axis, `((s_c/\|m_a\| + 1)/2, (t_c/\|m_a\| + 1)/2)` | the face's plane point `(s_c, t_c) = (2s - 1, 2t - 1)` |
//! | `sphere_map` | `m = 2√(x² + y² + (z + 1)²)`, `(1/2 + x/m, 1/2 - y/m)` (GL's 12.1.3, `t` from the top) | ball normal `n = (2s - 1, 1 - 2t, √(1 - n_x² - n_y²))`, `d = 2 n_z n - (0, 0, 1)` |
//! | `latlong` | `(1/2 + atan2(x, -z)/2π, acos(y)/π)`: the centre looks along -z, +x to the right | `(sin θ sin φ, cos θ, -sin θ cos φ)`, `φ = 2π(s - 1/2)`, `θ = πt` |
//! | `paraboloid` | front (z ≥ 0, left half): `(1/4 + x/(4(1 + z)), 1/2 - y/(2(1 + z)))`; back (right half): `(3/4 - x/(4(1 - z)), 1/2 - y/(2(1 - z)))` | `(±2u, 2v, ±(1 - u² - v²))/(1 + u² + v²)` with `(u, v)` the half's `[-1, 1]²` point |
//!
//! The sphere map is GL's SPHERE_MAP image (Miller and Hoffman's mirrored ball seen from far
//! along +z; GL's `t` grows upwards, so with `t = 0` at the top the ball's picture is read
//! upright). The lat-long map is Blinn and Newell's 1976 longitude and latitude. The dual
//! paraboloid is Heidrich and Seidel's 1998: each half is the picture of a mirrored
//! paraboloid seen along its axis (the front one from +z, the back one from -z, hence the
//! mirrored x), side by side so that the halves touch at (±1, 0, 0): a lookup that filters
//! across the middle or around the sides (REPEAT in s) meets the same directions.
//!
//! Every layout but the cube has one singular direction or line: the sphere map's -z (its
//! rim), the lat-long map's poles and its longitude seam, the paraboloid's z = 0 circle
//! between halves. The lookups ([`Layout::st`]) are written over [`Real`] so that their level
//! of detail comes from the derivatives of the direction through the formula (the chain rule
//! of a [`crate::mapping::Dual`]), which are smooth across the seam where `atan2` jumps.

pub mod convert;
pub mod io;
pub mod room;

pub use convert::EnvMap;

use glam::DVec3;

use crate::mapping::{Real, V3};
use crate::sampler::Wrap;
use crate::texture::cube::CubeFace;

/// How an environment texture's texels are laid out over the sphere of directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Layout {
    /// An ordinary 2D texture, read by its coordinates (default).
    #[default]
    Flat,
    /// Six faces (GL's cube map, section 8.13).
    Cube,
    /// GL's sphere map: a mirrored ball seen from infinitely far along +z.
    SphereMap,
    /// Longitude and latitude (equirectangular), width twice the height.
    LatLong,
    /// Heidrich and Seidel's dual paraboloid: front and back halves side by side.
    Paraboloid,
}
crate::names::named!(Layout, "texture layout", {
    Flat => "2d",
    Cube => "cube",
    SphereMap => "sphere_map",
    LatLong => "latlong",
    Paraboloid => "paraboloid",
});

impl Layout {
    /// Whether this layout is looked up by direction.
    #[must_use]
    pub fn is_environment(self) -> bool {
        self != Layout::Flat
    }

    /// The wrap modes a 2D layout is filtered with (s, t): the lat-long map and the
    /// paraboloid wrap around in s (longitude; the halves' outer sides meet at (±1, 0, 0)) and
    /// stop at the edge in t; the sphere map stops at its edges.
    #[must_use]
    pub fn wrap(self) -> (Wrap, Wrap) {
        match self {
            Layout::LatLong | Layout::Paraboloid => (Wrap::Repeat, Wrap::ClampToEdge),
            Layout::SphereMap => (Wrap::ClampToEdge, Wrap::ClampToEdge),
            Layout::Flat | Layout::Cube => (Wrap::Repeat, Wrap::Repeat),
        }
    }

    /// The image size of a map of this layout whose `size` is `n`: the edge of a cube face
    /// or of the sphere map, the height of each paraboloid half (the image is 2n x n), the
    /// width of a lat-long map (whose height is n / 2).
    #[must_use]
    pub fn image_size(self, n: u32) -> (u32, u32) {
        match self {
            Layout::Paraboloid => (2 * n, n),
            Layout::LatLong => (n, (n / 2).max(1)),
            _ => (n, n),
        }
    }

    /// `(s, t)` of direction `d` in a 2D layout (None for `2d` and `cube`), with its
    /// derivatives when `R` is a dual number.
    #[must_use]
    pub fn st<R: Real>(self, d: V3<R>) -> Option<(R, R)> {
        let d = d.normalize();
        let c = R::from_f32;
        let (x, y, z) = (d.x, d.y, d.z);
        Some(match self {
            Layout::SphereMap => {
                let zp = z + c(1.0);
                let m2 = x * x + y * y + zp * zp;
                // At d = -z the whole rim is the answer; a tiny m picks its nearest point.
                let m = c(2.0) * if m2.value() > 1e-12 { m2 } else { c(1e-12) }.sqrt();
                (c(0.5) + x / m, c(0.5) - y / m)
            }
            Layout::LatLong => {
                let yc = if y.value() > 1.0 {
                    c(1.0)
                } else if y.value() < -1.0 {
                    c(-1.0)
                } else {
                    y
                };
                (
                    c(0.5) + R::atan2(x, -z) * c(0.5 / std::f32::consts::PI),
                    yc.acos() * c(1.0 / std::f32::consts::PI),
                )
            }
            Layout::Paraboloid => {
                if z.value() >= 0.0 {
                    let k = c(1.0) + z;
                    (c(0.25) + x / (c(4.0) * k), c(0.5) - y / (c(2.0) * k))
                } else {
                    let k = c(1.0) - z;
                    (c(0.75) - x / (c(4.0) * k), c(0.5) - y / (c(2.0) * k))
                }
            }
            Layout::Flat | Layout::Cube => return None,
        })
    }

    /// The 2D lookup of direction `d` carrying its screen derivatives: `[s, t, ds/dx, dt/dx,
    /// ds/dy, dt/dy]` (None for `2d` and `cube`). The derivatives are the chain rule's
    /// ([`Footprint::Analytic`]) except that a lat-long row at colatitude θ, `2π sin θ` long,
    /// is measured in the sphere's own lengths: its s-derivatives are multiplied by `sin θ`,
    /// so the level of detail follows the solid angle the pixel sees and the poles are not
    /// smeared by a level chosen for the whole row.
    #[must_use]
    pub fn footprint(self, d: V3<crate::mapping::Dual>) -> Option<[f32; 6]> {
        let (s, t) = self.st(d)?;
        let k = if self == Layout::LatLong {
            let u = d.value().normalize_or_zero();
            (1.0 - u.y * u.y).max(0.0).sqrt()
        } else {
            1.0
        };
        Some([s.v, t.v, s.dx * k, t.dx, s.dy * k, t.dy])
    }

    /// The unit direction at `(s, t)` of a 2D layout's image, or of cube face `face` (0..6,
    /// GL's order; ignored by the other layouts). Points of the sphere map outside its disc
    /// take the nearest rim direction (-z); a `2d` layout has no directions and gives +z.
    #[must_use]
    pub fn direction(self, face: usize, s: f64, t: f64) -> DVec3 {
        match self {
            Layout::Cube => CubeFace::ALL[face.min(5)]
                .direction((2.0 * s - 1.0) as f32, (2.0 * t - 1.0) as f32)
                .as_dvec3()
                .normalize(),
            Layout::SphereMap => {
                let (mut nx, mut ny) = (2.0 * s - 1.0, 1.0 - 2.0 * t);
                let r2 = nx * nx + ny * ny;
                if r2 > 1.0 {
                    let r = r2.sqrt();
                    (nx, ny) = (nx / r, ny / r);
                }
                let nz = (1.0 - nx * nx - ny * ny).max(0.0).sqrt();
                DVec3::new(2.0 * nz * nx, 2.0 * nz * ny, 2.0 * nz * nz - 1.0).normalize()
            }
            Layout::LatLong => {
                let phi = (s - 0.5) * std::f64::consts::TAU;
                let theta = t.clamp(0.0, 1.0) * std::f64::consts::PI;
                DVec3::new(
                    theta.sin() * phi.sin(),
                    theta.cos(),
                    -theta.sin() * phi.cos(),
                )
            }
            Layout::Paraboloid => {
                let front = s.rem_euclid(1.0) < 0.5;
                let s = s.rem_euclid(1.0);
                let u = if front { 4.0 * s - 1.0 } else { 4.0 * s - 3.0 };
                let v = 1.0 - 2.0 * t;
                let k = 1.0 + u * u + v * v;
                let z = (1.0 - u * u - v * v) / k;
                if front {
                    DVec3::new(2.0 * u / k, 2.0 * v / k, z)
                } else {
                    DVec3::new(-2.0 * u / k, 2.0 * v / k, -z)
                }
            }
            Layout::Flat => DVec3::Z,
        }
    }

    /// The faces of a map of this layout (6 for a cube, else 1).
    #[must_use]
    pub fn faces(self) -> usize {
        if self == Layout::Cube {
            6
        } else {
            1
        }
    }

    /// Where direction `d` falls: the face (0 for 2D layouts) and `(s, t)` (f64, for the
    /// conversions and tests; the pipeline uses [`Layout::st`]).
    #[must_use]
    pub fn locate(self, d: DVec3) -> (usize, f64, f64) {
        if self == Layout::Cube {
            let fc = crate::texture::cube::select(d.as_vec3());
            return (fc.face.index(), fc.st.x as f64, fc.st.y as f64);
        }
        let d = d.normalize_or(DVec3::Z);
        let (x, y, z) = (d.x, d.y, d.z);
        let (s, t) = match self {
            Layout::SphereMap => {
                let m = 2.0 * (x * x + y * y + (z + 1.0) * (z + 1.0)).max(1e-300).sqrt();
                (0.5 + x / m, 0.5 - y / m)
            }
            Layout::LatLong => (
                0.5 + x.atan2(-z) / std::f64::consts::TAU,
                y.clamp(-1.0, 1.0).acos() / std::f64::consts::PI,
            ),
            Layout::Paraboloid => {
                if z >= 0.0 {
                    (0.25 + x / (4.0 * (1.0 + z)), 0.5 - y / (2.0 * (1.0 + z)))
                } else {
                    (0.75 - x / (4.0 * (1.0 - z)), 0.5 - y / (2.0 * (1.0 - z)))
                }
            }
            _ => (0.5, 0.5),
        };
        (0, s, t)
    }

    /// The solid angle (steradians) of a `w x h` texel grid's cell at `(s, t)` of `face`:
    /// `|∂d/∂s x ∂d/∂t| / (w h)`, by central differences over the cell.
    #[must_use]
    pub fn texel_solid_angle(self, face: usize, s: f64, t: f64, w: u32, h: u32) -> f64 {
        let (hs, ht) = (0.5 / w as f64, 0.5 / h as f64);
        let ds = self.direction(face, s + hs, t) - self.direction(face, s - hs, t);
        let dt = self.direction(face, s, t + ht) - self.direction(face, s, t - ht);
        ds.cross(dt).length()
    }
}

/// Which direction a unit with an environment texture looks up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Direction {
    /// The reflected view ray `R = U - 2(N·U)N`, `U` the unit vector from the eye to the
    /// point (GL's REFLECTION_MAP, section 12.1.3) (default).
    #[default]
    Reflection,
    /// The surface normal `N` (GL's NORMAL_MAP; irradiance-style lookups).
    Normal,
    /// The view ray `U` itself: what lies behind the point (a background, a window).
    View,
    /// The refracted view ray (Snell's law with the unit's index ratio, GLSL's `refract`);
    /// total internal reflection gives the reflected ray.
    Refraction,
}
crate::names::named!(Direction, "lookup direction", {
    Reflection => "reflection",
    Normal => "normal",
    View => "view",
    Refraction => "refraction",
});

/// Where the level of detail of a direction lookup comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Footprint {
    /// The derivatives of the direction carried through the layout's formula (the chain
    /// rule): no seam line at the lat-long wrap, no false blur at the paraboloid's middle
    /// (default).
    #[default]
    Analytic,
    /// GL's rule on the looked-up `(s, t)`: differences between the quad's fragments, which
    /// jump by a whole texture width across a seam (the line the lecture's users see).
    Quad,
}
crate::names::named!(Footprint, "footprint", {
    Analytic => "analytic",
    Quad => "quad",
});

/// How a texture unit looks up its environment texture: the layout, which direction, where
/// it is computed and in which space. The texture matrix's linear part then turns the
/// direction (to rotate an environment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvLookup {
    /// The texture's layout (not `2d`).
    pub layout: Layout,
    /// Which direction.
    pub direction: Direction,
    /// At every fragment from the interpolated position and normal (default), or at the
    /// vertices and then interpolated, as GL's REFLECTION_MAP texgen does.
    pub per: crate::mapping::Per,
    /// The space of the direction: world (default: the environment stays put as the camera
    /// moves), eye (GL's texgen) or object.
    pub space: crate::mapping::Space,
    /// The index ratio n1 / n2 of [`Direction::Refraction`] (default 1 / 1.5: air into glass).
    pub eta: f32,
    /// Where the level of detail comes from.
    pub footprint: Footprint,
}

impl Default for EnvLookup {
    fn default() -> Self {
        EnvLookup {
            layout: Layout::Cube,
            direction: Direction::Reflection,
            per: crate::mapping::Per::Fragment,
            space: crate::mapping::Space::World,
            eta: 1.0 / 1.5,
            footprint: Footprint::Analytic,
        }
    }
}

impl EnvLookup {
    /// The lookup direction at point `p` with normal `n` (any length), seen from `eye`,
    /// all in the lookup's space (not normalised).
    #[must_use]
    #[inline]
    pub fn direction<R: Real>(&self, p: V3<R>, n: V3<R>, eye: glam::Vec3) -> V3<R> {
        let u = p.minus(V3::constant(eye)).normalize();
        let n = n.normalize();
        match self.direction {
            Direction::Reflection => reflect(u, n),
            Direction::Normal => n,
            Direction::View => u,
            Direction::Refraction => refract(u, n, self.eta),
        }
    }
}

/// GLSL's `refract(u, n, eta)` for unit `u` and `n` (the ray `u` meeting a surface of normal
/// `n` with index ratio `eta` = n1 / n2), generic over [`Real`]; total internal reflection
/// gives the reflected ray instead of GLSL's zero vector, so that a lookup always has a
/// direction.
pub fn refract<R: Real>(u: V3<R>, n: V3<R>, eta: f32) -> V3<R> {
    let c = R::from_f32;
    let ndu = n.dot(u);
    let k = c(1.0) - c(eta * eta) * (c(1.0) - ndu * ndu);
    if k.value() <= 0.0 {
        return reflect(u, n);
    }
    u.scale(c(eta)).minus(n.scale(c(eta) * ndu + k.sqrt()))
}

/// `u - 2(n·u)n`, the reflection of `u` about unit `n`.
pub fn reflect<R: Real>(u: V3<R>, n: V3<R>) -> V3<R> {
    u.minus(n.scale(R::from_f32(2.0) * n.dot(u)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mapping::Dual;

    /// Directions spread over the sphere (a Fibonacci lattice) plus the axes.
    pub(crate) fn directions() -> Vec<DVec3> {
        let n = 2000;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let mut v: Vec<DVec3> = (0..n)
            .map(|i| {
                let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - y * y).sqrt();
                let phi = golden * i as f64;
                DVec3::new(r * phi.cos(), y, r * phi.sin())
            })
            .collect();
        v.extend([DVec3::X, -DVec3::X, DVec3::Z, -DVec3::Z]);
        v
    }

    fn angle(a: DVec3, b: DVec3) -> f64 {
        a.normalize()
            .cross(b.normalize())
            .length()
            .atan2(a.normalize().dot(b.normalize()))
    }

    #[test]
    fn direction_texel_direction_round_trips_within_1e5_rad() {
        for layout in [
            Layout::Cube,
            Layout::SphereMap,
            Layout::LatLong,
            Layout::Paraboloid,
        ] {
            for d in directions() {
                if layout == Layout::SphereMap && d.z < -0.999 {
                    continue; // the sphere map's rim: one direction for a whole circle
                }
                let (face, s, t) = layout.locate(d);
                let back = layout.direction(face, s, t);
                assert!(
                    angle(d, back) < 1e-5,
                    "{layout:?}: {d} -> ({face}, {s}, {t}) -> {back}"
                );
                // The f32 formula the pipeline uses agrees with the f64 one.
                if layout != Layout::Cube {
                    let (s32, t32) = layout.st(V3::<f32>::from(d.as_vec3())).unwrap();
                    let ds = (s32 as f64 - s).abs();
                    let ds = ds.min((ds - 1.0).abs()); // the lat-long wrap
                    assert!(ds < 1e-5 && (t32 as f64 - t).abs() < 1e-5, "{layout:?} {d}");
                }
            }
        }
    }

    #[test]
    fn layouts_put_the_axes_where_the_docs_say() {
        let at = |l: Layout, d: DVec3| {
            let (_, s, t) = l.locate(d);
            ((s * 1e6).round() / 1e6, (t * 1e6).round() / 1e6)
        };
        // Lat-long: -z at the centre, +x to its right, up at the top.
        assert_eq!(at(Layout::LatLong, -DVec3::Z), (0.5, 0.5));
        assert_eq!(at(Layout::LatLong, DVec3::X), (0.75, 0.5));
        assert_eq!(at(Layout::LatLong, DVec3::Y).1, 0.0);
        // Sphere map: +z (back at the viewer) at the centre, +y up, +x right.
        assert_eq!(at(Layout::SphereMap, DVec3::Z), (0.5, 0.5));
        let (s, t) = at(Layout::SphereMap, DVec3::Y);
        assert!(s == 0.5 && (t - (0.5 - 0.5 / 2f64.sqrt())).abs() < 1e-6);
        assert!(at(Layout::SphereMap, DVec3::X).0 > 0.5);
        // Paraboloid: +z the front half's centre, -z the back's; the halves meet at +x.
        assert_eq!(at(Layout::Paraboloid, DVec3::Z), (0.25, 0.5));
        assert_eq!(at(Layout::Paraboloid, -DVec3::Z), (0.75, 0.5));
        assert_eq!(at(Layout::Paraboloid, DVec3::X), (0.5, 0.5));
        assert_eq!(at(Layout::Paraboloid, -DVec3::X).0.rem_euclid(1.0), 0.0);
    }

    #[test]
    fn paraboloid_halves_meet_in_the_same_directions() {
        // Across the middle of the image near its horizontal centre line, and around its
        // sides, the two halves' directions are continuous.
        let l = Layout::Paraboloid;
        for v in [-0.02, 0.0, 0.02] {
            let t = 0.5 - v / 2.0;
            let (a, b) = (l.direction(0, 0.5 - 1e-9, t), l.direction(0, 0.5 + 1e-9, t));
            assert!(angle(a, b) < 1e-3, "middle {v}: {a} vs {b}");
            let (a, b) = (l.direction(0, 1e-9, t), l.direction(0, 1.0 - 1e-9, t));
            assert!(angle(a, b) < 1e-3, "sides {v}: {a} vs {b}");
        }
    }

    #[test]
    fn latlong_derivatives_are_smooth_across_the_seam() {
        // Two directions either side of the longitude seam (+z): s jumps by ~1, ds does not.
        let d = |x: f32| {
            V3::with_derivatives(
                glam::Vec3::new(x, 0.0, 1.0),
                glam::Vec3::new(0.01, 0.0, 0.0),
                glam::Vec3::ZERO,
            )
        };
        let (a, _) = Layout::LatLong.st::<Dual>(d(-1e-4)).unwrap();
        let (b, _) = Layout::LatLong.st::<Dual>(d(1e-4)).unwrap();
        assert!((a.v - b.v).abs() > 0.99);
        assert!((a.dx - b.dx).abs() < 1e-6 && a.dx.abs() > 1e-3);
        // Against a finite difference away from the seam.
        let f = |x: f32| {
            Layout::LatLong
                .st(V3::<f32>::from(glam::Vec3::new(x, 0.3, -1.0)))
                .unwrap()
                .0
        };
        let (s, _) = Layout::LatLong
            .st::<Dual>(V3::with_derivatives(
                glam::Vec3::new(0.2, 0.3, -1.0),
                glam::Vec3::X,
                glam::Vec3::ZERO,
            ))
            .unwrap();
        let fd = (f(0.2 + 1e-3) - f(0.2 - 1e-3)) / 2e-3;
        assert!((s.dx - fd).abs() < 1e-3, "{} vs {fd}", s.dx);
    }

    #[test]
    fn solid_angles_sum_to_the_sphere() {
        for layout in [Layout::Cube, Layout::LatLong, Layout::Paraboloid] {
            let (w, h) = layout.image_size(64);
            let mut sum = 0.0;
            for f in 0..layout.faces() {
                for j in 0..h {
                    for i in 0..w {
                        let (s, t) = ((i as f64 + 0.5) / w as f64, (j as f64 + 0.5) / h as f64);
                        // Only the disc of each paraboloid half covers the sphere once.
                        if layout == Layout::Paraboloid {
                            let u = if s < 0.5 {
                                4.0 * s - 1.0
                            } else {
                                4.0 * s - 3.0
                            };
                            let v = 1.0 - 2.0 * t;
                            if u * u + v * v > 1.0 {
                                continue;
                            }
                        }
                        sum += layout.texel_solid_angle(f, s, t, w, h);
                    }
                }
            }
            let want = 4.0 * std::f64::consts::PI;
            assert!((sum - want).abs() / want < 0.02, "{layout:?}: {sum}");
        }
    }

    #[test]
    fn refraction_bends_towards_the_normal_and_reflects_past_the_critical_angle() {
        let n = V3::<f32>::from(glam::Vec3::Y);
        let u = V3::<f32>::from(glam::Vec3::new(1.0, -1.0, 0.0).normalize());
        let r = refract(u, n, 1.0 / 1.5).value();
        // Snell: sin(out) = sin(45°) / 1.5.
        let sin_out = r.x / r.length();
        assert!((sin_out - (0.5f32.sqrt() / 1.5)).abs() < 1e-6 && r.y < 0.0);
        let tir = refract(u, n, 1.5).value();
        assert!((tir - glam::Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
        assert_eq!(refract(u, n, 1.0).value(), u.value());
    }
}
