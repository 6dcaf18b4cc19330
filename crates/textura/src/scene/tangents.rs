//! Tangent frames of meshes, from their texture parameterisation, for bump and normal mapping.
//!
//! - [`parametric`]: Blinn's `S_u = dP/du` and `S_v = dP/dv`, per triangle from its positions
//!   and texture coordinates (the inverse of the triangle's UV Jacobian), averaged per vertex.
//!   Their lengths matter: a bump's height is in object units and `B_u` per unit of u.
//! - [`mikktspace`]: Mikkelsen's tangent space (the `bevy_mikktspace` crate, the reference
//!   algorithm), unit tangents with a handedness, as the tools that bake normal maps compute
//!   them; a vertex shared by triangles that disagree (a mirrored seam) is split.
//!
//! Texture coordinates are textura's, `t = 0` at the top of the picture. MikkTSpace is given
//! `(s, 1 - t)`, so that its bitangent points up the picture: the +y of a green-up (GL, glTF)
//! normal map.

use glam::{Vec3, Vec4};

use crate::pipeline::{Mesh, Vertex};

/// Sets every vertex's `tangent.xyz` to `dP/du` and `bitangent` to `dP/dv` of coordinate set
/// `set`: the mean over the vertex's triangles of each triangle's derivatives. Triangles whose
/// coordinates are degenerate (zero UV area) add nothing.
pub fn parametric(mesh: &mut Mesh, set: usize) {
    let n = mesh.vertices.len();
    let (mut su, mut sv, mut count) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n], vec![0u32; n]);
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| &mesh.vertices[i as usize]);
        let (e1, e2) = (b.position - a.position, c.position - a.position);
        let uv = |v: &Vertex| v.texcoords[set].truncate().truncate();
        let (d1, d2) = (uv(b) - uv(a), uv(c) - uv(a));
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.is_nan() || det.abs() <= 1e-12 {
            continue;
        }
        // [e1 e2] = [S_u S_v] [d1 d2]: invert the 2x2 UV matrix.
        let u = (e1 * d2.y - e2 * d1.y) / det;
        let v = (e2 * d1.x - e1 * d2.x) / det;
        if !(u.is_finite() && v.is_finite()) {
            continue;
        }
        for &i in t {
            su[i as usize] += u;
            sv[i as usize] += v;
            count[i as usize] += 1;
        }
    }
    for (k, v) in mesh.vertices.iter_mut().enumerate() {
        let c = count[k].max(1) as f32;
        v.tangent = (su[k] / c).extend(0.0);
        v.bitangent = sv[k] / c;
    }
}

/// Sets every vertex's `tangent` to MikkTSpace's unit tangent and handedness for coordinate
/// set `set`, splitting the vertices that triangles give different frames. Returns false (and
/// leaves the tangents zero) if the mesh has no usable parameterisation.
pub fn mikktspace(mesh: &mut Mesh, set: usize) -> bool {
    struct Geo<'a> {
        mesh: &'a Mesh,
        set: usize,
        out: Vec<Vec4>,
    }
    impl Geo<'_> {
        fn vertex(&self, face: usize, vert: usize) -> &Vertex {
            &self.mesh.vertices[self.mesh.triangles[face][vert] as usize]
        }
    }
    impl bevy_mikktspace::Geometry for Geo<'_> {
        fn num_faces(&self) -> usize {
            self.mesh.triangles.len()
        }
        fn num_vertices_of_face(&self, _: usize) -> usize {
            3
        }
        fn position(&self, face: usize, vert: usize) -> [f32; 3] {
            self.vertex(face, vert).position.to_array()
        }
        fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
            self.vertex(face, vert)
                .normal
                .normalize_or_zero()
                .to_array()
        }
        fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
            let t = self.vertex(face, vert).texcoords[self.set];
            [t.x, 1.0 - t.y]
        }
        fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
            self.out[face * 3 + vert] = Vec4::from_array(tangent);
        }
    }
    let mut g = Geo {
        mesh,
        set,
        out: vec![Vec4::ZERO; mesh.triangles.len() * 3],
    };
    if !bevy_mikktspace::generate_tangents(&mut g) {
        return false;
    }
    let corners = g.out;
    // Each corner's frame onto its vertex; a vertex already given another frame is copied.
    let mut given: Vec<Option<Vec4>> = vec![None; mesh.vertices.len()];
    for (f, tri) in mesh.triangles.iter_mut().enumerate() {
        for (k, idx) in tri.iter_mut().enumerate() {
            let t = corners[f * 3 + k];
            let i = *idx as usize;
            match given[i] {
                None => {
                    given[i] = Some(t);
                    mesh.vertices[i].tangent = t;
                }
                Some(g) if (g - t).abs().max_element() <= 1e-6 => {}
                Some(_) => {
                    let mut v = mesh.vertices[i];
                    v.tangent = t;
                    mesh.vertices.push(v);
                    given.push(Some(t));
                    *idx = (mesh.vertices.len() - 1) as u32;
                }
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    /// A quad in the xy plane, s to the right and t down (textura's picture convention), of
    /// `w x h` object units over the whole texture.
    fn quad(w: f32, h: f32) -> Mesh {
        let v = |x: f32, y: f32, s: f32, t: f32| {
            Vertex::new(Vec3::new(x, y, 0.0), Vec3::Z, Vec2::new(s, t))
        };
        Mesh {
            vertices: vec![
                v(0.0, 0.0, 0.0, 1.0),
                v(w, 0.0, 1.0, 1.0),
                v(w, h, 1.0, 0.0),
                v(0.0, h, 0.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    #[test]
    fn mikktspace_on_a_standard_mesh_matches_the_reference_corner_for_corner() {
        // The torus (seams in s and t) run through the crate directly, corner by corner, and
        // through `mikktspace`, which writes the frames onto (split) vertices.
        struct Corners<'a>(&'a Mesh, Vec<[f32; 4]>);
        impl bevy_mikktspace::Geometry for Corners<'_> {
            fn num_faces(&self) -> usize {
                self.0.triangles.len()
            }
            fn num_vertices_of_face(&self, _: usize) -> usize {
                3
            }
            fn position(&self, f: usize, v: usize) -> [f32; 3] {
                self.0.vertices[self.0.triangles[f][v] as usize]
                    .position
                    .to_array()
            }
            fn normal(&self, f: usize, v: usize) -> [f32; 3] {
                self.0.vertices[self.0.triangles[f][v] as usize]
                    .normal
                    .normalize_or_zero()
                    .to_array()
            }
            fn tex_coord(&self, f: usize, v: usize) -> [f32; 2] {
                let t = self.0.vertices[self.0.triangles[f][v] as usize].texcoords[0];
                [t.x, 1.0 - t.y]
            }
            fn set_tangent_encoded(&mut self, t: [f32; 4], f: usize, v: usize) {
                self.1[f * 3 + v] = t;
            }
        }
        let mesh = crate::scene::primitives::torus(1.0, 0.35, 24, 12);
        let mut reference = Corners(&mesh, vec![[0.0; 4]; mesh.triangles.len() * 3]);
        assert!(bevy_mikktspace::generate_tangents(&mut reference));
        let want = reference.1;
        let mut ours = mesh.clone();
        assert!(mikktspace(&mut ours, 0));
        for (f, tri) in ours.triangles.iter().enumerate() {
            for (k, &i) in tri.iter().enumerate() {
                let got = ours.vertices[i as usize].tangent;
                let w = Vec4::from_array(want[f * 3 + k]);
                assert!(
                    (got - w).abs().max_element() <= 1e-5,
                    "face {f} corner {k}: {got} vs {w}"
                );
            }
        }
    }

    #[test]
    fn parametric_derivatives_of_a_quad() {
        let mut m = quad(2.0, 3.0);
        parametric(&mut m, 0);
        for v in &m.vertices {
            assert!((v.tangent.truncate() - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-6);
            // t grows downwards: dP/dt points along -y.
            assert!((v.bitangent - Vec3::new(0.0, -3.0, 0.0)).length() < 1e-6);
        }
    }

    #[test]
    fn mikktspace_frames_and_mirrored_halves() {
        let mut m = quad(2.0, 3.0);
        assert!(mikktspace(&mut m, 0));
        for v in &m.vertices {
            // Unit tangent along +s, bitangent w N x T = +y: up the picture.
            assert!(
                (v.tangent - Vec4::new(1.0, 0.0, 0.0, 1.0)).length() < 1e-5,
                "{}",
                v.tangent
            );
        }
        // Mirror the texture on the right half: the shared vertices split, w flips.
        let v = |x: f32, y: f32, s: f32, t: f32| {
            Vertex::new(Vec3::new(x, y, 0.0), Vec3::Z, Vec2::new(s, t))
        };
        let mut m = Mesh {
            vertices: vec![
                v(0.0, 0.0, 0.0, 1.0),
                v(1.0, 0.0, 1.0, 1.0),
                v(1.0, 1.0, 1.0, 0.0),
                v(0.0, 1.0, 0.0, 0.0),
                v(2.0, 0.0, 0.0, 1.0),
                v(2.0, 1.0, 0.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]],
        };
        assert!(mikktspace(&mut m, 0));
        let ws: Vec<f32> = m
            .triangles
            .iter()
            .map(|t| m.vertices[t[0] as usize].tangent.w)
            .collect();
        assert_eq!(ws, [1.0, 1.0, -1.0, -1.0]);
        assert!(m.vertices.len() > 6, "the seam's vertices are split");
        for t in &m.triangles {
            let w = m.vertices[t[0] as usize].tangent.w;
            assert!(t.iter().all(|&i| m.vertices[i as usize].tangent.w == w));
        }
    }
}
