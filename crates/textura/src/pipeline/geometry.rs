//! Vertices and triangle meshes: what the application submits (glBegin/glVertex, or arrays).

use glam::{Vec2, Vec3, Vec4};

use crate::error::{Error, Result};

/// Texture-coordinate sets a vertex carries (GL_TEXTURE0..3 of glMultiTexCoord).
pub const MAX_TEXCOORDS: usize = 4;

/// One vertex: object-space position, normal, colour and texture coordinates `(s, t, r, q)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// Object-space position.
    pub position: Vec3,
    /// Object-space normal (normalised after transformation, as with GL_NORMALIZE).
    pub normal: Vec3,
    /// The vertex colour (glColor), used as the primary colour when lighting is off.
    pub color: Vec4,
    /// Texture-coordinate sets; GL's default is (0, 0, 0, 1).
    pub texcoords: [Vec4; MAX_TEXCOORDS],
    /// The surface's tangent frame for bump and normal mapping (zero when there is none):
    /// for a bump map, `dP/du` in `xyz` (object units per unit of the texture coordinate);
    /// for a normal map, the unit tangent in `xyz` and the frame's handedness (±1) in `w`
    /// (MikkTSpace's, glTF's TANGENT).
    pub tangent: Vec4,
    /// For a bump map, `dP/dv` (zero otherwise: a normal map's bitangent is `w N x T`).
    pub bitangent: Vec3,
}

impl Default for Vertex {
    fn default() -> Self {
        Vertex {
            position: Vec3::ZERO,
            normal: Vec3::Z,
            color: Vec4::ONE,
            texcoords: [Vec4::W; MAX_TEXCOORDS],
            tangent: Vec4::ZERO,
            bitangent: Vec3::ZERO,
        }
    }
}

impl Vertex {
    /// A vertex with a position, a normal and texture-coordinate set 0 `(s, t)`.
    #[must_use]
    pub fn new(position: Vec3, normal: Vec3, st: Vec2) -> Self {
        let mut v = Vertex {
            position,
            normal,
            ..Vertex::default()
        };
        v.texcoords[0] = Vec4::new(st.x, st.y, 0.0, 1.0);
        v
    }
}

/// Triangles over a shared vertex array, counter-clockwise front faces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Each triangle's three vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Checks what would otherwise fail later: at least one triangle, indices in range,
    /// finite positions, normals, colours and texture coordinates.
    pub fn validate(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::invalid("mesh", "has no faces"));
        }
        let n = self.vertices.len() as u32;
        if let Some((k, t)) = self
            .triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&i| i >= n))
        {
            return Err(Error::invalid(
                format!("triangle {k}"),
                format!("index {:?} is out of range for {n} vertices", t),
            ));
        }
        for (k, v) in self.vertices.iter().enumerate() {
            if !v.position.is_finite() {
                return Err(Error::invalid(
                    format!("vertex {k}"),
                    format!("position {} is not finite", v.position),
                ));
            }
            if !(v.normal.is_finite()
                && v.color.is_finite()
                && v.texcoords.iter().all(|t| t.is_finite()))
            {
                return Err(Error::invalid(
                    format!("vertex {k}"),
                    "normal, colour or texture coordinates are not finite",
                ));
            }
        }
        Ok(())
    }

    /// A quad (two triangles) from four vertices in counter-clockwise order.
    #[must_use]
    pub fn quad(v: [Vertex; 4]) -> Self {
        Mesh {
            vertices: v.to_vec(),
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    /// A convex polygon (GL_POLYGON) from its vertices in counter-clockwise order,
    /// triangulated as a fan from the first vertex. Fewer than three vertices give no faces.
    #[must_use]
    pub fn polygon(v: &[Vertex]) -> Self {
        let n = v.len() as u32;
        Mesh {
            vertices: v.to_vec(),
            triangles: (1..n.saturating_sub(1)).map(|k| [0, k, k + 1]).collect(),
        }
    }

    /// Appends another mesh.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }
}
