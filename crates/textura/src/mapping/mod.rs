//! Automatic texture coordinates by two-stage mapping (Bier and Sloan, "Two-part texture
//! mappings", IEEE CG&A 1986), as the lecture teaches it: an **S-mapping** puts the texture on a
//! simple intermediate surface (a plane, a cylinder, a sphere, a box), and an **O-mapping**
//! carries each point of the real object to a point of that surface.
//!
//! Everything is evaluated in a mapping [`Frame`]: `center`, an `axis` (the up direction of
//! the cylinder and the sphere, y) and a `front` (z), with x = y × z to the right. For a point
//! `d` of the intermediate surface in that frame, with `t = 0` at the top of the picture as
//! everywhere in textura ([`Convention::Textura`]):
//!
//! | surface | s | t |
//! |---|---|---|
//! | plane | 0.5 + x / width | 0.5 - y / height |
//! | cylinder | 0.5 + atan2(x, z) / 2π | 0.5 - y / height |
//! | sphere | 0.5 + atan2(x, z) / 2π | acos(y / \|d\|) / π |
//! | box | a plane per face, upright seen from outside, never mirrored | |
//!
//! The O-mappings ([`Via`]) find `d` from the object point `p` and its normal `n`:
//! `IntermediateNormal` (the surface point whose normal line passes through `p`),
//! `ObjectNormal` (where the line `p + λn` meets the surface), `Centroid` (where the ray from the
//! centre through `p` meets it) and `Reflection` (the reflected view ray `R = 2(N·V)N - V`, a
//! direction from the centre: environment mapping).
//!
//! The functions are generic over a [`Real`]: `f32` for a value, [`Dual`] for a value with
//! its derivatives along two directions, which is how the per-fragment lookups get the exact
//! screen-space derivatives of `(s, t)` by the chain rule through `dp/dx`, `dp/dy` (no seam line
//! where atan2 wraps: its derivative is smooth there, only its value jumps).

mod dual;

pub use dual::{Dual, Real, V3};

use glam::Vec3;

/// Where a texture unit's mapped coordinates are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Per {
    /// At every fragment, from the interpolated position and normal, with the level of
    /// detail from the mapping's own derivatives (default).
    #[default]
    Fragment,
    /// At the vertices, as texgen does, then interpolated; a triangle that straddles the
    /// seam of a periodic coordinate takes it on one side.
    Vertex,
}
crate::names::named!(Per, "evaluation point", {
    Fragment => "fragment",
    Vertex => "vertex",
});

/// Which coordinates the mapping reads positions and normals in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Space {
    /// The object's own (the texture stays on the object as it moves) (default).
    #[default]
    Object,
    /// The scene's world (the object moves under a fixed projection).
    World,
    /// The eye's (the projection follows the camera).
    Eye,
}
crate::names::named!(Space, "coordinate space", {
    Object => "object",
    World => "world",
    Eye => "eye",
});

/// A texture unit's automatic coordinates: the mapping, where it is evaluated, and in which
/// space. The generated `(s, t)` then pass through the unit's texture matrix, sampler and
/// environment like any other coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct UnitMapping {
    /// The two-stage mapping.
    pub mapping: Mapping,
    /// Per fragment or per vertex.
    pub per: Per,
    /// The space of the positions and normals it reads.
    pub space: Space,
}

impl UnitMapping {
    /// Which texture coordinate (0: s, 1: t) wraps around periodically (atan2's seam), if
    /// any: what a per-vertex triangle across the seam must take on one side.
    #[must_use]
    pub fn periodic(&self) -> Option<usize> {
        match (self.mapping.surface, self.mapping.convention) {
            (Surface::Cylinder | Surface::Sphere, Convention::Textura) => Some(0),
            (Surface::Cylinder, Convention::Lecture) => Some(0),
            (Surface::Sphere, Convention::Lecture) => Some(1),
            _ => None,
        }
    }
}

/// The intermediate surface (the S-mapping).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Surface {
    /// A plane facing `front`: the texture projected along the front axis.
    #[default]
    Plane,
    /// A cylinder around `axis`: the soup-can label.
    Cylinder,
    /// A sphere around `center`: the world map on a globe.
    Sphere,
    /// A box: each face a planar map of the whole texture.
    Box,
}
crate::names::named!(Surface, "intermediate surface", {
    Plane => "plane",
    Cylinder => "cylinder",
    Sphere => "sphere",
    Box => "box",
});

/// How an object point reaches the intermediate surface (the O-mapping), named as the
/// lecture names Bier and Sloan's four.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Via {
    /// The point of the intermediate surface whose normal line passes through `p`
    /// ("intersect the normals from intermediate surface to target surface").
    IntermediateNormal,
    /// Where the line `p + λn` meets the intermediate surface ("intersect the normals from
    /// target surface to intermediate surface"); needs the surface's size (`radius`).
    ObjectNormal,
    /// Where the ray from the centre through `p` meets it ("intersect vectors from center of
    /// target surface to intermediate") (default).
    #[default]
    Centroid,
    /// The reflected view ray `R = 2(N·V)N - V`, as a direction from the centre.
    Reflection,
}
crate::names::named!(Via, "O-mapping", {
    IntermediateNormal => "intermediate_normal",
    ObjectNormal => "object_normal",
    Centroid => "centroid",
    Reflection => "reflection",
});

/// Which parametric formulas the S-mapping uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Convention {
    /// The table in the module documentation: `s` grows to the right seen from the front,
    /// `t = 0` at the top of the picture (textura's convention for every image).
    #[default]
    Textura,
    /// The lecture's parametric surfaces: the cylinder `x = r cos 2πu, z = r sin 2πu` (so
    /// `s = u = atan2(z, x) / 2π`, from +x towards +z) with `t = v` growing upwards; the sphere
    /// with its pole on +x, `s = u` the polar angle over π and `t = v = atan2(z, y) / 2π`
    /// around x. (The lecture writes `cos(2πu)` for the polar angle too, which covers the
    /// sphere twice; textura takes `πu`, which covers it once.) `t` grows upwards as in GL's
    /// texture space, so a picture with its first row at `t = 0` appears upside down.
    Lecture,
}
crate::names::named!(Convention, "mapping convention", {
    Textura => "textura",
    Lecture => "lecture",
});

/// The mapping's frame: an origin and two directions, orthonormalised (`front` is made
/// perpendicular to `axis`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The origin (the centre of the cylinder, the sphere, the box; a point of the plane's
    /// axis).
    pub center: Vec3,
    /// x: to the right, seen from the front.
    pub x: Vec3,
    /// y: up, the cylinder's and the sphere's axis.
    pub y: Vec3,
    /// z: towards the front.
    pub z: Vec3,
}

impl Frame {
    /// The frame at `center` with up `axis` and `front`, or `None` if either is zero or they
    /// are parallel.
    #[must_use]
    pub fn new(center: Vec3, axis: Vec3, front: Vec3) -> Option<Frame> {
        let y = axis.try_normalize()?;
        let z = (front - y * front.dot(y)).try_normalize()?;
        Some(Frame {
            center,
            x: y.cross(z),
            y,
            z,
        })
    }

    /// A point in frame coordinates.
    #[inline]
    #[must_use]
    pub fn point<R: Real>(&self, p: V3<R>) -> V3<R> {
        self.vector(p.minus(V3::constant(self.center)))
    }

    /// A direction in frame coordinates.
    #[inline]
    #[must_use]
    pub fn vector<R: Real>(&self, v: V3<R>) -> V3<R> {
        V3 {
            x: v.dot_const(self.x),
            y: v.dot_const(self.y),
            z: v.dot_const(self.z),
        }
    }
}

impl Default for Frame {
    fn default() -> Self {
        Frame {
            center: Vec3::ZERO,
            x: Vec3::X,
            y: Vec3::Y,
            z: Vec3::Z,
        }
    }
}

/// A two-stage mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mapping {
    /// The intermediate surface.
    pub surface: Surface,
    /// The O-mapping.
    pub via: Via,
    /// Where the surface sits.
    pub frame: Frame,
    /// The cylinder's and the sphere's radius, the box's half-size, and the plane's distance
    /// in front of the centre (what `object_normal` and `centroid` meet) (default 1).
    pub radius: f32,
    /// The width the plane and each face of the box map over s (default 2).
    pub width: f32,
    /// The height of the plane, the box's faces and the cylinder over t (default 2).
    pub height: f32,
    /// Box only: the width of the cross-fade between faces near the box's edges, in [0, 1]
    /// (0: hard edges), as Blender's box projection blends.
    pub blend: f32,
    /// Which parametric formulas.
    pub convention: Convention,
}

impl Default for Mapping {
    fn default() -> Self {
        Mapping {
            surface: Surface::default(),
            via: Via::default(),
            frame: Frame::default(),
            radius: 1.0,
            width: 2.0,
            height: 2.0,
            blend: 0.0,
            convention: Convention::default(),
        }
    }
}

/// One set of coordinates a mapping gives, with its weight (1 but for the box's blended
/// faces, where up to three sets share the weight 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coords<R> {
    /// s.
    pub s: R,
    /// t.
    pub t: R,
    /// The weight of this lookup.
    pub weight: f32,
}

impl Mapping {
    /// The coordinates of object point `p` with normal `n`, seen from `eye` (all in the
    /// mapping's space): one set, or up to three for a blended box. `out` receives them; the
    /// count is returned. (`#[inline]`: the eight-lane path calls it per fragment, and
    /// without the hint whether it was inlined there depended on the crate's partition
    /// into codegen units.)
    #[inline]
    pub fn eval<R: Real>(&self, p: V3<R>, n: V3<R>, eye: Vec3, out: &mut [Coords<R>; 3]) -> usize {
        let f = &self.frame;
        let (pl, nl) = (f.point(p), f.vector(n));
        let one = |s, t| Coords { s, t, weight: 1.0 };
        match self.surface {
            Surface::Box => return self.box_coords(pl, nl, f.point(V3::constant(eye)), out),
            _ => {
                let d = self.surface_point(pl, nl, f.point(V3::constant(eye)));
                let (s, t) = self.s_map(d);
                out[0] = one(s, t);
            }
        }
        1
    }

    /// The coordinates at one point in f32, one pair: a blended box takes its strongest face
    /// (a vertex, or a baked UV, has one pair).
    #[must_use]
    pub fn eval_f32(&self, p: Vec3, n: Vec3, eye: Vec3) -> [f32; 2] {
        let zero = Coords {
            s: 0.0f32,
            t: 0.0,
            weight: 0.0,
        };
        let mut c = [zero; 3];
        let k = self.eval(V3::from(p), V3::from(n), eye, &mut c);
        let best =
            c[..k.max(1)]
                .iter()
                .copied()
                .fold(zero, |b, x| if x.weight > b.weight { x } else { b });
        [best.s, best.t]
    }

    /// The O-mapping onto a plane, a cylinder or a sphere: the point of the surface (or, for
    /// the sphere, any point on its ray from the centre).
    #[inline]
    fn surface_point<R: Real>(&self, p: V3<R>, n: V3<R>, eye: V3<R>) -> V3<R> {
        let r = R::from_f32(self.radius);
        match (self.via, self.surface) {
            (Via::Reflection, _) => {
                let dir = reflect(p, n, eye);
                self.ray_from_centre(dir)
            }
            (Via::Centroid, _) => self.ray_from_centre(p),
            (Via::IntermediateNormal, _) => p,
            (Via::ObjectNormal, Surface::Plane) => {
                // p + λn on z = radius.
                if n.z.value().abs() < 1e-12 {
                    return p;
                }
                let lam = (r - p.z) / n.z;
                p.plus(n.scale(lam))
            }
            (Via::ObjectNormal, Surface::Cylinder) => {
                // |(p + λn)_xz| = r: the root of smallest |λ|.
                let (a, b, c) = (
                    n.x * n.x + n.z * n.z,
                    (p.x * n.x + p.z * n.z) * R::from_f32(2.0),
                    p.x * p.x + p.z * p.z - r * r,
                );
                match nearest_root(a, b, c) {
                    Some(lam) => p.plus(n.scale(lam)),
                    None => p,
                }
            }
            (Via::ObjectNormal, _) => {
                let (a, b, c) = (n.dot(n), p.dot(n) * R::from_f32(2.0), p.dot(p) - r * r);
                match nearest_root(a, b, c) {
                    Some(lam) => p.plus(n.scale(lam)),
                    None => p,
                }
            }
        }
    }

    /// Where the ray from the centre along `dir` meets the surface.
    #[inline]
    fn ray_from_centre<R: Real>(&self, dir: V3<R>) -> V3<R> {
        let r = R::from_f32(self.radius);
        match self.surface {
            // The plane z = radius, as a slide projector at the centre throws it.
            Surface::Plane => {
                if dir.z.value() <= 1e-12 {
                    // Behind the projector: the ray never meets the plane; take the
                    // orthographic point, which is continuous with nothing but is finite.
                    return dir;
                }
                dir.scale(r / dir.z)
            }
            Surface::Cylinder => {
                let h = (dir.x * dir.x + dir.z * dir.z).sqrt();
                if h.value() < 1e-12 {
                    return dir;
                }
                dir.scale(r / h)
            }
            Surface::Sphere | Surface::Box => dir,
        }
    }

    /// The S-mapping of a plane, a cylinder or a sphere.
    #[inline]
    fn s_map<R: Real>(&self, d: V3<R>) -> (R, R) {
        let half = R::from_f32(0.5);
        let tau = R::from_f32(std::f32::consts::TAU);
        let pi = R::from_f32(std::f32::consts::PI);
        let (w, h) = (R::from_f32(self.width), R::from_f32(self.height));
        match (self.surface, self.convention) {
            (Surface::Plane, Convention::Textura) => (half + d.x / w, half - d.y / h),
            (Surface::Plane, Convention::Lecture) => (half + d.x / w, half + d.y / h),
            (Surface::Cylinder, Convention::Textura) => {
                (half + R::atan2(d.x, d.z) / tau, half - d.y / h)
            }
            (Surface::Cylinder, Convention::Lecture) => {
                (wrap01(R::atan2(d.z, d.x) / tau), half + d.y / h)
            }
            (Surface::Sphere, Convention::Textura) => {
                let len = d.length();
                let c = clamp1(d.y / len);
                (half + R::atan2(d.x, d.z) / tau, c.acos() / pi)
            }
            (Surface::Sphere, Convention::Lecture) => {
                let len = d.length();
                let c = clamp1(d.x / len);
                (c.acos() / pi, wrap01(R::atan2(d.z, d.y) / tau))
            }
            (Surface::Box, _) => (half, half),
        }
    }

    /// The box: the face (or, blended, the faces) by the dominant axis of the O-mapping's
    /// direction, each a planar map of the whole texture.
    #[inline]
    fn box_coords<R: Real>(
        &self,
        p: V3<R>,
        n: V3<R>,
        eye: V3<R>,
        out: &mut [Coords<R>; 3],
    ) -> usize {
        let r = R::from_f32(self.radius);
        // The direction that chooses the face, and the point the face maps.
        let (dir, point) = match self.via {
            Via::Centroid => (p, None),
            Via::IntermediateNormal => (p, Some(p)),
            Via::ObjectNormal => (n, None),
            Via::Reflection => (reflect(p, n, eye), None),
        };
        let dv = [dir.x.value(), dir.y.value(), dir.z.value()];
        let weights = box_weights(dv.map(f32::abs), self.blend.clamp(0.0, 1.0));
        let mut k = 0;
        for (axis, &w) in weights.iter().enumerate() {
            if w <= 0.0 {
                continue;
            }
            let sign = if dv[axis] < 0.0 { -1.0 } else { 1.0 };
            let q = match (self.via, point) {
                (_, Some(q)) => q,
                // The ray from p along n to the face's plane.
                (Via::ObjectNormal, _) => {
                    let ni = dir.get(axis);
                    if ni.value().abs() < 1e-12 {
                        p
                    } else {
                        let lam = (R::from_f32(sign) * r - p.get(axis)) / ni;
                        p.plus(n.scale(lam))
                    }
                }
                // A ray from the centre: scaled onto the face's plane.
                _ => {
                    let di = dir.get(axis);
                    if di.value().abs() < 1e-12 {
                        dir
                    } else {
                        dir.scale(r / di.abs_r())
                    }
                }
            };
            let (s, t) = self.face_st(axis, sign, q);
            if k < out.len() {
                out[k] = Coords { s, t, weight: w };
                k += 1;
            }
        }
        k
    }

    /// Face `(axis, sign)`'s planar map, upright seen from outside, not mirrored.
    #[inline]
    fn face_st<R: Real>(&self, axis: usize, sign: f32, q: V3<R>) -> (R, R) {
        let half = R::from_f32(0.5);
        let (w, h) = (R::from_f32(self.width), R::from_f32(self.height));
        let sg = R::from_f32(sign);
        // (right, up) as seen from outside the face.
        let (right, up) = match axis {
            // +x is seen from +x looking towards -x: right is -z; -x: right is +z.
            0 => (-(q.z * sg), q.y),
            // +y from above, the picture's top towards -z: right +x, up -z; -y from below.
            1 => (q.x, -(q.z * sg)),
            // +z from the front: right +x; -z from behind: right -x.
            _ => (q.x * sg, q.y),
        };
        match self.convention {
            Convention::Textura => (half + right / w, half - up / h),
            Convention::Lecture => (half + right / w, half + up / h),
        }
    }
}

/// A periodic coordinate (in [0, 1)) at the three corners of a triangle: if they span more
/// than half a period the triangle straddles the seam, and its corners below 1/2 move up one
/// period, so it interpolates across the seam on one side (with REPEAT, the same texels)
/// instead of back through the whole texture. `skip[k]` corners (on the axis, where the
/// coordinate is any value) neither decide nor move.
pub fn unwrap_periodic(c: [&mut f32; 3], skip: [bool; 3]) {
    let (lo, hi) = (0..3)
        .filter(|&k| !skip[k])
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), k| {
            (a.min(*c[k]), b.max(*c[k]))
        });
    if hi - lo > 0.5 {
        for (k, v) in c.into_iter().enumerate() {
            if !skip[k] && *v < 0.5 {
                *v += 1.0;
            }
        }
    }
}

/// `R = 2(N·V)N - V` with `V` the unit vector from `p` to `eye` and `N` the unit normal.
#[inline]
fn reflect<R: Real>(p: V3<R>, n: V3<R>, eye: V3<R>) -> V3<R> {
    let v = eye.minus(p).normalize();
    let n = n.normalize();
    n.scale(n.dot(v) * R::from_f32(2.0)).minus(v)
}

/// The root of `a λ² + b λ + c = 0` of smallest magnitude, if real.
#[inline]
fn nearest_root<R: Real>(a: R, b: R, c: R) -> Option<R> {
    if a.value().abs() < 1e-12 {
        return None;
    }
    let disc = b * b - a * c * R::from_f32(4.0);
    if disc.value() < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let two_a = a * R::from_f32(2.0);
    let (l1, l2) = ((-b + sq) / two_a, (-b - sq) / two_a);
    Some(if l1.value().abs() <= l2.value().abs() {
        l1
    } else {
        l2
    })
}

/// `x mod 1` into [0, 1) (its derivative is 1: the jump is in the value only).
#[inline]
fn wrap01<R: Real>(x: R) -> R {
    let v = x.value();
    if v < 0.0 {
        x + R::from_f32(1.0)
    } else {
        x
    }
}

/// `x` clamped to [-1, 1] (acos's domain, which rounding can leave).
#[inline]
fn clamp1<R: Real>(x: R) -> R {
    let v = x.value();
    if v > 1.0 {
        R::from_f32(1.0)
    } else if v < -1.0 {
        R::from_f32(-1.0)
    } else {
        x
    }
}

/// The weights of the box's faces on the three axes for a direction whose absolute
/// components are `a` (the face of each axis is on the side of the direction's sign): the
/// dominant axis alone with `blend = 0`; else, with the components normalised to sum 1 and
/// `limit = (1 + blend) / 2`, as Blender's box projection weighs them: a component past
/// `limit` of each pair owns its face, two faces cross-fade over `blend`, and near a corner
/// all three share.
#[inline]
fn box_weights(a: [f32; 3], blend: f32) -> [f32; 3] {
    let sum = a[0] + a[1] + a[2];
    if sum.is_nan() || sum <= 0.0 {
        return [0.0, 0.0, 1.0];
    }
    let n = a.map(|v| v / sum);
    let limit = 0.5 * (1.0 + blend);
    let owns =
        |i: usize, j: usize, k: usize| n[i] > limit * (n[i] + n[j]) && n[i] > limit * (n[i] + n[k]);
    let mut w = [0.0; 3];
    if owns(0, 1, 2) {
        w[0] = 1.0;
    } else if owns(1, 0, 2) {
        w[1] = 1.0;
    } else if owns(2, 0, 1) {
        w[2] = 1.0;
    } else if blend > 0.0 {
        let pair = |i: usize, j: usize, w: &mut [f32; 3]| {
            let x = ((n[i] / (n[i] + n[j]) - 0.5 * (1.0 - blend)) / blend).clamp(0.0, 1.0);
            w[i] = x;
            w[j] = 1.0 - x;
        };
        if n[2] < (1.0 - limit) * (n[0] + n[1]) {
            pair(0, 1, &mut w);
        } else if n[0] < (1.0 - limit) * (n[1] + n[2]) {
            pair(1, 2, &mut w);
        } else if n[1] < (1.0 - limit) * (n[0] + n[2]) {
            pair(0, 2, &mut w);
        } else {
            for i in 0..3 {
                w[i] = ((2.0 - limit) * n[i] + (limit - 1.0)) / (2.0 * limit - 1.0);
            }
        }
    } else {
        // A tie between axes with hard edges: the first of them.
        let k = if a[0] >= a[1] && a[0] >= a[2] {
            0
        } else if a[1] >= a[2] {
            1
        } else {
            2
        };
        w[k] = 1.0;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(surface: Surface, via: Via) -> Mapping {
        Mapping {
            surface,
            via,
            ..Mapping::default()
        }
    }

    /// `(s, t)` of the first coordinate set at `p` with normal `n`, eye far on +z.
    fn st(m: &Mapping, p: Vec3, n: Vec3) -> (f32, f32) {
        let mut out = [Coords {
            s: 0.0,
            t: 0.0,
            weight: 0.0,
        }; 3];
        let k = m.eval(
            V3::from(p),
            V3::from(n),
            Vec3::new(0.0, 0.0, 100.0),
            &mut out,
        );
        assert!(k >= 1);
        (out[0].s, out[0].t)
    }

    fn close(a: (f32, f32), b: (f32, f32)) {
        assert!(
            (a.0 - b.0).abs() < 1e-5 && (a.1 - b.1).abs() < 1e-5,
            "{a:?} vs {b:?}"
        );
    }

    #[test]
    fn known_points_map_to_the_formulas() {
        use Surface::*;
        let i = Via::IntermediateNormal;
        // plane: s = 0.5 + x / width, t = 0.5 - y / height.
        close(
            st(&map(Plane, i), Vec3::new(0.5, 0.25, 3.0), Vec3::Z),
            (0.75, 0.375),
        );
        // cylinder: s = 0.5 + atan2(x, z) / 2pi, t = 0.5 - y / height.
        close(
            st(&map(Cylinder, i), Vec3::new(1.0, 0.5, 0.0), Vec3::X),
            (0.75, 0.25),
        );
        close(
            st(&map(Cylinder, i), Vec3::new(0.0, 0.0, 1.0), Vec3::Z),
            (0.5, 0.5),
        );
        // sphere: t = acos(y / |d|) / pi: the north pole is t = 0, the equator 1/2.
        close(
            st(&map(Sphere, i), Vec3::new(0.0, 0.0, 1.0), Vec3::Z),
            (0.5, 0.5),
        );
        assert!(
            st(&map(Sphere, i), Vec3::new(0.0, 3.0, 0.0), Vec3::Y)
                .1
                .abs()
                < 1e-6
        );
        close(
            st(&map(Sphere, i), Vec3::new(-1.0, 0.0, 0.0), -Vec3::X),
            (0.25, 0.5),
        );
        // box: the front face is the plane's map.
        close(
            st(&map(Box, i), Vec3::new(0.5, 0.25, 1.0), Vec3::Z),
            (0.75, 0.375),
        );
        // A frame turned about y: front +x, so x_frame = y x front = -z.
        let mut m = map(Plane, i);
        m.frame = Frame::new(Vec3::new(0.0, 1.0, 0.0), Vec3::Y, Vec3::X).unwrap();
        close(st(&m, Vec3::new(5.0, 1.5, -0.5), Vec3::X), (0.75, 0.25));
    }

    #[test]
    fn on_a_centred_sphere_the_three_point_mappings_agree() {
        for p in [
            Vec3::new(1.2, 0.7, -0.4),
            Vec3::new(-0.3, -1.9, 0.2),
            Vec3::new(0.0, 0.1, 2.0),
        ] {
            let n = p.normalize();
            let m = |via| st(&map(Surface::Sphere, via), p, n);
            let c = m(Via::Centroid);
            close(m(Via::ObjectNormal), c);
            close(m(Via::IntermediateNormal), c);
        }
    }

    #[test]
    fn on_a_cylinder_intermediate_normal_keeps_the_height_and_centroid_scales_it() {
        let p = Vec3::new(2.0, 1.0, 0.0);
        let (_, t_int) = st(&map(Surface::Cylinder, Via::IntermediateNormal), p, Vec3::X);
        let (_, t_cen) = st(&map(Surface::Cylinder, Via::Centroid), p, Vec3::X);
        assert!((t_int - 0.0).abs() < 1e-6, "{t_int}"); // 0.5 - 1 / 2
        assert!((t_cen - 0.25).abs() < 1e-6, "{t_cen}"); // the ray meets r = 1 at y = 1/2
                                                         // object_normal along a horizontal normal keeps the height too.
        let (_, t_obj) = st(&map(Surface::Cylinder, Via::ObjectNormal), p, Vec3::X);
        assert!((t_obj - 0.0).abs() < 1e-6, "{t_obj}");
    }

    #[test]
    fn no_face_of_the_box_is_mirrored() {
        // On every face, "right" and "up" as s and -t, seen from outside, span the face with
        // the outward normal: (ds, -dt) keeps the orientation of the face's surface.
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                let mut f = Vec3::ZERO;
                f[axis] = sign;
                // Two tangents a, b with a x b = f.
                let a = if axis == 1 { Vec3::X } else { Vec3::Y.cross(f) };
                let b = f.cross(a);
                let m = map(Surface::Box, Via::IntermediateNormal);
                let c = f * 0.999;
                let e = 1e-3;
                let s0 = st(&m, c, f);
                let sa = st(&m, c + a * e, f);
                let sb = st(&m, c + b * e, f);
                let (ds_a, dt_a) = (sa.0 - s0.0, -(sa.1 - s0.1));
                let (ds_b, dt_b) = (sb.0 - s0.0, -(sb.1 - s0.1));
                let det = ds_a * dt_b - dt_a * ds_b;
                assert!(det > 0.0, "face {axis} {sign}: det {det}");
            }
        }
    }

    #[test]
    fn dual_derivatives_are_the_chain_rule() {
        // Against central differences of the f32 mapping, away from the seams, for every
        // surface and O-mapping: dp/dx and dp/dy are two arbitrary directions.
        let (dx, dy) = (
            Vec3::new(0.01, 0.003, -0.002),
            Vec3::new(-0.002, 0.008, 0.004),
        );
        for surface in [
            Surface::Plane,
            Surface::Cylinder,
            Surface::Sphere,
            Surface::Box,
        ] {
            for via in [
                Via::IntermediateNormal,
                Via::ObjectNormal,
                Via::Centroid,
                Via::Reflection,
            ] {
                let m = map(surface, via);
                let p = Vec3::new(0.3, 0.2, 0.8);
                let n = Vec3::new(0.2, 0.1, 1.0).normalize();
                let mut out = [Coords {
                    s: Dual::default(),
                    t: Dual::default(),
                    weight: 0.0,
                }; 3];
                let eye = Vec3::new(0.0, 0.0, 100.0);
                m.eval(
                    V3::with_derivatives(p, dx, dy),
                    V3::with_derivatives(n, Vec3::ZERO, Vec3::ZERO),
                    eye,
                    &mut out,
                );
                let h = 1e-2;
                let f = |q: Vec3| st(&m, q, n);
                let (a, b) = (f(p + dx * h), f(p - dx * h));
                let num = ((a.0 - b.0) / (2.0 * h), (a.1 - b.1) / (2.0 * h));
                let got = (out[0].s.dx, out[0].t.dx);
                assert!(
                    (num.0 - got.0).abs() < 2e-3 && (num.1 - got.1).abs() < 2e-3,
                    "{surface:?} {via:?}: {got:?} vs {num:?}"
                );
            }
        }
    }

    #[test]
    fn across_the_cylinder_seam_the_derivative_is_smooth() {
        // s jumps from ~1 to ~0 at atan2's cut (behind, -z), but ds/dx is the same on both sides.
        let m = map(Surface::Cylinder, Via::Centroid);
        let dx = Vec3::new(0.01, 0.0, 0.0);
        let mut out = [Coords {
            s: Dual::default(),
            t: Dual::default(),
            weight: 0.0,
        }; 3];
        let mut side = |x: f32| {
            m.eval(
                V3::with_derivatives(Vec3::new(x, 0.0, -1.0), dx, Vec3::ZERO),
                V3::with_derivatives(Vec3::Z, Vec3::ZERO, Vec3::ZERO),
                Vec3::Z * 100.0,
                &mut out,
            );
            (out[0].s.v, out[0].s.dx)
        };
        let (l, r) = (side(-1e-3), side(1e-3));
        assert!((l.0 - r.0).abs() > 0.99, "the value jumps: {l:?} {r:?}");
        assert!((l.1 - r.1).abs() < 1e-4 && l.1.abs() < 0.01, "{l:?} {r:?}");
    }

    #[test]
    fn the_lecture_convention_follows_its_parametric_surfaces() {
        let mut m = map(Surface::Cylinder, Via::IntermediateNormal);
        m.convention = Convention::Lecture;
        // x = r cos 2pi u, z = r sin 2pi u: +z is u = 1/4; v grows upwards.
        close(st(&m, Vec3::new(0.0, 0.5, 1.0), Vec3::Z), (0.25, 0.75));
        let mut m = map(Surface::Sphere, Via::Centroid);
        m.convention = Convention::Lecture;
        // The pole on +x: u = 0 there, 1/2 at the equator x = 0, 1 at -x.
        close(st(&m, Vec3::X, Vec3::X), (0.0, 0.0));
        close(st(&m, Vec3::new(0.0, 0.0, 1.0), Vec3::Z), (0.5, 0.25));
        // (At a pole t, the angle around x, is any value: only s is checked there.)
        assert!((st(&m, -Vec3::X, -Vec3::X).0 - 1.0).abs() < 1e-6);
    }

    #[test]
    fn box_blend_weights_sum_to_one_and_are_hard_without_blend() {
        let mut bits = crate::sampler::xorshift(99);
        let mut next = || (bits() % 10_000) as f32 / 10_000.0;
        for _ in 0..2000 {
            let a = [next(), next(), next()];
            for blend in [0.0, 0.2, 0.5, 1.0] {
                let w = box_weights(a, blend);
                let sum: f32 = w.iter().sum();
                assert!((sum - 1.0).abs() < 1e-5, "{a:?} {blend}: {w:?}");
                assert!(
                    w.iter().all(|&x| (-1e-6..=1.0 + 1e-6).contains(&x)),
                    "{w:?}"
                );
                if blend == 0.0 {
                    assert_eq!(w.iter().filter(|&&x| x == 1.0).count(), 1, "{a:?}: {w:?}");
                }
            }
        }
    }
}
