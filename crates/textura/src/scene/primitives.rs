//! Built-in meshes with normals and texture coordinates.
//!
//! Texture coordinates put `t = 0` at the top of each face (the image's first row, as
//! textura loads images by default), so a picture appears upright; `s` grows to the right
//! as seen from outside. Triangles are counter-clockwise seen from outside.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3, Vec4};

use crate::error::{Error, Result};
use crate::pipeline::{Mesh, Vertex};
use crate::scene::config::PrimitiveKind;

/// Upper bounds of the vertices and triangles a primitive of `kind` makes with these
/// parameters, known before it is made (for the scene's memory budget).
#[must_use]
pub fn estimate(kind: PrimitiveKind, slices: u32, stacks: u32, subdivisions: u32) -> (u64, u64) {
    let grid = |nu: u64, nv: u64| ((nu + 1) * (nv + 1), 2 * nu * nv);
    let (s, t, d) = (slices as u64, stacks as u64, subdivisions as u64);
    let (v, tr) = match kind {
        PrimitiveKind::Quad | PrimitiveKind::Plane => grid(1, 1),
        PrimitiveKind::Cube => (24, 12),
        PrimitiveKind::Sphere | PrimitiveKind::Torus => grid(s, t),
        PrimitiveKind::Cylinder => (3 * grid(s, 1).0, 3 * grid(s, 1).1),
        PrimitiveKind::Cone => (grid(s, 8).0 + grid(s, 1).0, grid(s, 8).1 + grid(s, 1).1),
        PrimitiveKind::Teapot => (32 * grid(d, d).0, 32 * grid(d, d).1),
    };
    (v, tr)
}

/// A `(nu+1) x (nv+1)` grid of vertices from `f(u, v) -> (position, normal, st)`, split into
/// triangles wound so that each faces the way its vertex normals point.
fn grid(nu: u32, nv: u32, f: impl Fn(f32, f32) -> (Vec3, Vec3, Vec2)) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=nv {
        for i in 0..=nu {
            let (p, n, st) = f(i as f32 / nu as f32, j as f32 / nv as f32);
            let mut v = Vertex::new(p, n, st);
            // The light-map set (1): the same coordinates, which do not overlap on a grid
            // (the plane and the cube give their own below).
            v.texcoords[1] = v.texcoords[0];
            m.vertices.push(v);
        }
    }
    let idx = |i: u32, j: u32| j * (nu + 1) + i;
    for j in 0..nv {
        for i in 0..nu {
            for t in [
                [idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)],
                [idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)],
            ] {
                push_oriented(&mut m, t);
            }
        }
    }
    m
}

/// Adds a triangle, reversed if its geometric normal opposes its vertex normals; drops it
/// if it has no area (grid poles).
fn push_oriented(m: &mut Mesh, t: [u32; 3]) {
    let [a, b, c] = t.map(|i| m.vertices[i as usize]);
    let g = (b.position - a.position).cross(c.position - a.position);
    if g.length_squared() < 1e-14 {
        return;
    }
    let n = a.normal + b.normal + c.normal;
    m.triangles.push(if g.dot(n) >= 0.0 {
        t
    } else {
        [t[0], t[2], t[1]]
    });
}

/// A `size x size` square in the z = 0 plane facing +z.
#[must_use]
pub fn quad(size: f32) -> Mesh {
    let h = size * 0.5;
    grid(1, 1, |u, v| {
        (
            Vec3::new((u - 0.5) * 2.0 * h, (0.5 - v) * 2.0 * h, 0.0),
            Vec3::Z,
            Vec2::new(u, v),
        )
    })
}

/// A `size x size` floor in the y = 0 plane facing +y, the texture repeated `repeat` times;
/// `t = 0` at the far edge (-z).
#[must_use]
pub fn plane(size: f32, repeat: f32) -> Mesh {
    let mut m = grid(1, 1, |u, v| {
        (
            Vec3::new((u - 0.5) * size, 0.0, (v - 0.5) * size),
            Vec3::Y,
            Vec2::new(u * repeat, v * repeat),
        )
    });
    // The light-map set: one copy of the plane over [0, 1].
    if repeat != 0.0 {
        for v in &mut m.vertices {
            v.texcoords[1] = (v.texcoords[0].truncate().truncate() / repeat)
                .extend(0.0)
                .extend(1.0);
        }
    }
    m
}

/// A cube of edge `size` centred at the origin; every face carries the whole texture.
#[must_use]
pub fn cube(size: f32) -> Mesh {
    let h = size * 0.5;
    let mut m = Mesh::default();
    // (normal, right, up) of each face as seen from outside.
    let faces = [
        (Vec3::X, -Vec3::Z, Vec3::Y),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, -Vec3::Z),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, -Vec3::X, Vec3::Y),
    ];
    for (k, (n, r, up)) in faces.into_iter().enumerate() {
        let mut f = grid(1, 1, |u, v| {
            (
                (n + r * (2.0 * u - 1.0) + up * (1.0 - 2.0 * v)) * h,
                n,
                Vec2::new(u, v),
            )
        });
        // The light-map set: the six faces side by side in a 3 x 2 atlas, each cell with a
        // margin so that bilinear lookups and dilation stay inside it.
        let (col, row, pad) = ((k % 3) as f32, (k / 3) as f32, 1.0 / 32.0);
        for v in &mut f.vertices {
            let st = v.texcoords[0];
            v.texcoords[1] = Vec4::new(
                (col + pad + st.x * (1.0 - 2.0 * pad)) / 3.0,
                (row + pad + st.y * (1.0 - 2.0 * pad)) / 2.0,
                0.0,
                1.0,
            );
        }
        m.append(&f);
    }
    m
}

/// A UV sphere of `radius`: `s` is longitude (0 at -z, growing eastwards), `t` runs from the
/// north pole (0) to the south pole (1).
#[must_use]
pub fn sphere(radius: f32, slices: u32, stacks: u32) -> Mesh {
    grid(slices, stacks, |u, v| {
        let (theta, phi) = (u * TAU, v * PI);
        let n = Vec3::new(
            -phi.sin() * theta.sin(),
            phi.cos(),
            -phi.sin() * theta.cos(),
        );
        (n * radius, n, Vec2::new(u, v))
    })
}

/// A capped cylinder along y, `height` tall; the side takes `s` around and `t` downwards.
#[must_use]
pub fn cylinder(radius: f32, height: f32, slices: u32) -> Mesh {
    let h = height * 0.5;
    let mut m = grid(slices, 1, |u, v| {
        let th = u * TAU;
        let n = Vec3::new(-th.sin(), 0.0, -th.cos());
        (
            Vec3::new(n.x * radius, h - v * height, n.z * radius),
            n,
            Vec2::new(u, v),
        )
    });
    for (y, n) in [(h, Vec3::Y), (-h, -Vec3::Y)] {
        m.append(&disc(radius, y, n, slices));
    }
    m
}

/// A flat disc at height `y` facing `n`, with planar texture coordinates.
fn disc(radius: f32, y: f32, n: Vec3, slices: u32) -> Mesh {
    grid(slices, 1, |u, v| {
        let th = u * TAU;
        let r = radius * (1.0 - v);
        let (x, z) = (-th.sin() * r, -th.cos() * r);
        (
            Vec3::new(x, y, z),
            n,
            Vec2::new(0.5 + x / (2.0 * radius), 0.5 + z / (2.0 * radius)),
        )
    })
}

/// A cone along y with its apex up, base `radius`, `height` tall, and a base disc.
#[must_use]
pub fn cone(radius: f32, height: f32, slices: u32) -> Mesh {
    let h = height * 0.5;
    let slope = radius / height;
    let mut m = grid(slices, 8, |u, v| {
        let th = u * TAU;
        let dir = Vec3::new(-th.sin(), 0.0, -th.cos());
        let n = (dir + Vec3::Y * slope).normalize();
        (
            Vec3::new(dir.x * radius * v, h - v * height, dir.z * radius * v),
            n,
            Vec2::new(u, v),
        )
    });
    m.append(&disc(radius, -h, -Vec3::Y, slices));
    m
}

/// A torus around y: ring radius `major`, tube radius `minor`.
#[must_use]
pub fn torus(major: f32, minor: f32, slices: u32, stacks: u32) -> Mesh {
    grid(slices, stacks, |u, v| {
        let (th, ph) = (u * TAU, v * TAU);
        let ring = Vec3::new(-th.sin(), 0.0, -th.cos());
        let n = ring * ph.cos() + Vec3::Y * ph.sin();
        (ring * major + n * minor, n, Vec2::new(u, v))
    })
}

/// Newell's teapot: 32 bicubic Bezier patches, each tessellated `subdivisions` times a side
/// with its own `(s, t)` in [0, 1]; y up, about 2 units across, resting on y = -0.79.
pub fn teapot(subdivisions: u32) -> Result<Mesh> {
    let data = include_str!("teapot.txt");
    let mut pts = Vec::new();
    let mut patches = Vec::new();
    for line in data.lines() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("v") => {
                let v: Vec<f32> = w.map(|x| x.parse().unwrap_or(f32::NAN)).collect();
                // z-up data to y-up: (x, y, z) -> (x, z, -y).
                pts.push(Vec3::new(v[0], v[2], -v[1]));
            }
            Some("p") => patches.push(
                w.map(|x| x.parse::<usize>().unwrap_or(0))
                    .collect::<Vec<_>>(),
            ),
            _ => {}
        }
    }
    if pts.len() != 306
        || patches.len() != 32
        || patches.iter().flatten().any(|&i| i == 0 || i > 306)
        || pts.iter().any(|p| !p.is_finite())
    {
        return Err(Error::invalid(
            "teapot data",
            "the built-in patch table is damaged",
        ));
    }
    let bern = |t: f32| {
        [
            (1.0 - t).powi(3),
            3.0 * t * (1.0 - t).powi(2),
            3.0 * t * t * (1.0 - t),
            t.powi(3),
        ]
    };
    let dbern = |t: f32| {
        [
            -3.0 * (1.0 - t).powi(2),
            3.0 * (1.0 - t).powi(2) - 6.0 * t * (1.0 - t),
            6.0 * t * (1.0 - t) - 3.0 * t * t,
            3.0 * t * t,
        ]
    };
    let mut mesh = Mesh::default();
    let n = subdivisions.max(1);
    for p in &patches {
        let cp: Vec<Vec3> = p
            .iter()
            .map(|&i| pts[i - 1] * 0.5 - Vec3::new(0.0, 0.79, 0.0))
            .collect();
        let eval = |u: f32, v: f32| {
            let (bu, bv, du, dv) = (bern(u), bern(v), dbern(u), dbern(v));
            let (mut pos, mut pu, mut pv) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
            for r in 0..4 {
                for c in 0..4 {
                    let q = cp[r * 4 + c];
                    pos += q * bv[r] * bu[c];
                    pu += q * bv[r] * du[c];
                    pv += q * dv[r] * bu[c];
                }
            }
            (pos, pu, pv)
        };
        let g = grid(n, n, |u, v| {
            let (pos, pu, pv) = eval(u, v);
            let mut nrm = pu.cross(pv);
            if nrm.length_squared() < 1e-10 {
                // A degenerate corner (the lid's and bottom's centre): look just inside.
                let (_, pu2, pv2) = eval(u.clamp(1e-3, 1.0 - 1e-3), v.clamp(1e-3, 1.0 - 1e-3));
                nrm = pu2.cross(pv2);
            }
            (pos, nrm.normalize_or_zero(), Vec2::new(u, v))
        });
        mesh.append(&g);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle faces outwards from the centre (for convex shapes) and has area.
    fn outward(m: &Mesh, centre: Vec3) -> f32 {
        let mut good = 0;
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.vertices[i as usize].position);
            let g = (b - a).cross(c - a);
            if g.dot((a + b + c) / 3.0 - centre) > 0.0 {
                good += 1;
            }
        }
        good as f32 / m.triangles.len() as f32
    }

    #[test]
    fn convex_primitives_face_outwards() {
        for m in [
            cube(2.0),
            sphere(1.0, 16, 8),
            cylinder(1.0, 2.0, 16),
            cone(1.0, 2.0, 16),
        ] {
            m.validate().unwrap();
            assert_eq!(outward(&m, Vec3::ZERO), 1.0);
        }
        let t = torus(1.0, 0.3, 16, 8);
        t.validate().unwrap();
        assert_eq!(t.triangles.len(), 16 * 8 * 2);
    }

    #[test]
    fn sphere_coordinates_and_normals() {
        let m = sphere(2.0, 8, 4);
        for v in &m.vertices {
            assert!((v.position.length() - 2.0).abs() < 1e-5);
            assert!((v.normal - v.position / 2.0).length() < 1e-5);
        }
        // The north pole is t = 0.
        assert!(m
            .vertices
            .iter()
            .filter(|v| v.texcoords[0].y == 0.0)
            .all(|v| v.position.y > 1.99));
    }

    #[test]
    fn plane_repeats_its_texture() {
        let m = plane(100.0, 50.0);
        let max_s = m
            .vertices
            .iter()
            .map(|v| v.texcoords[0].x)
            .fold(0.0, f32::max);
        assert_eq!(max_s, 50.0);
        assert!(m
            .vertices
            .iter()
            .all(|v| v.normal == Vec3::Y && v.position.y == 0.0));
    }

    #[test]
    fn teapot_is_closed_enough_and_faces_out() {
        let m = teapot(6).unwrap();
        m.validate().unwrap();
        assert!(m.triangles.len() > 32 * 6 * 6 * 2 - 200);
        // Most of the surface faces away from the body's axis (the lid knob and the inside
        // of the handle are not convex, so not all).
        let body_centre = Vec3::new(0.0, 0.0, 0.0);
        assert!(
            outward(&m, body_centre) > 0.75,
            "{}",
            outward(&m, body_centre)
        );
        let ymin = m
            .vertices
            .iter()
            .map(|v| v.position.y)
            .fold(f32::MAX, f32::min);
        assert!((ymin + 0.79).abs() < 1e-3, "rests on y = -0.79: {ymin}");
    }
}
