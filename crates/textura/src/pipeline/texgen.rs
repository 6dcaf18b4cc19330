//! Texture-coordinate generation (glTexGen; GL 4.6 compatibility section 12.1.3).

use glam::{Vec3, Vec4};

/// TEXTURE_GEN_MODE for one coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TexGen {
    /// `g = p · (x_o, y_o, z_o, w_o)`: a plane in object space.
    ObjectLinear(Vec4),
    /// `g = p · (x_e, y_e, z_e, w_e)`: a plane in eye space (textura takes the plane already in
    /// eye space, i.e. `p' = p M^-1` with the modelview that was current when it was given).
    EyeLinear(Vec4),
    /// Sphere map: `s = r_x/m + 1/2`, `t = r_y/m + 1/2`, `m = 2 sqrt(r_x² + r_y² + (r_z+1)²)`
    /// (s and t only).
    SphereMap,
    /// Reflection map: `(s, t, r) = r`, the eye-space reflection vector (s, t, r only).
    ReflectionMap,
    /// Normal map: `(s, t, r) = n_f`, the eye-space normal (s, t, r only).
    NormalMap,
}

/// Which coordinate a generator feeds (used to check GL's rules).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coord {
    /// s
    S,
    /// t
    T,
    /// r
    R,
    /// q
    Q,
}

impl TexGen {
    /// Whether GL accepts this mode for `c` (SPHERE_MAP on r or q, and REFLECTION_MAP or
    /// NORMAL_MAP on q, are errors).
    #[must_use]
    pub fn allowed_for(&self, c: Coord) -> bool {
        match self {
            TexGen::SphereMap => matches!(c, Coord::S | Coord::T),
            TexGen::ReflectionMap | TexGen::NormalMap => c != Coord::Q,
            _ => true,
        }
    }
}

/// The inputs of texgen at one vertex (or fragment).
#[derive(Clone, Copy, Debug)]
pub struct TexGenInput {
    /// Object-space position.
    pub object: Vec4,
    /// Eye-space position.
    pub eye: Vec4,
    /// Unit eye-space normal.
    pub normal: Vec3,
}

/// The eye-space reflection vector `r = u - 2 n (n·u)`, `u` the unit vector from the eye to
/// the point (section 12.1.3). This is the lecture's `R = 2(N·V)N - V` with `V = -u`.
#[must_use]
pub fn reflection(eye: Vec4, n: Vec3) -> Vec3 {
    let p = if eye.w != 0.0 {
        eye.truncate() / eye.w
    } else {
        eye.truncate()
    };
    let u = p.normalize_or_zero();
    u - 2.0 * n * n.dot(u)
}

/// The sphere-map coordinates of reflection vector `r`.
#[must_use]
pub fn sphere_map(r: Vec3) -> (f32, f32) {
    let m = 2.0 * (r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0)).sqrt();
    if m == 0.0 {
        return (0.5, 0.5);
    }
    (r.x / m + 0.5, r.y / m + 0.5)
}

/// Generates coordinate number `c` (0 = s .. 3 = q) with `mode`.
#[must_use]
pub fn generate(mode: &TexGen, c: usize, inp: &TexGenInput) -> f32 {
    match mode {
        TexGen::ObjectLinear(p) => p.dot(inp.object),
        TexGen::EyeLinear(p) => p.dot(inp.eye),
        TexGen::SphereMap => {
            let (s, t) = sphere_map(reflection(inp.eye, inp.normal));
            if c == 0 {
                s
            } else {
                t
            }
        }
        TexGen::ReflectionMap => reflection(inp.eye, inp.normal)[c.min(2)],
        TexGen::NormalMap => inp.normal[c.min(2)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_and_eye_linear_are_plane_equations() {
        let inp = TexGenInput {
            object: Vec4::new(2.0, 3.0, 4.0, 1.0),
            eye: Vec4::new(-1.0, 0.5, -3.0, 1.0),
            normal: Vec3::Z,
        };
        assert_eq!(
            generate(
                &TexGen::ObjectLinear(Vec4::new(1.0, 0.0, 0.0, 0.5)),
                0,
                &inp
            ),
            2.5
        );
        assert_eq!(
            generate(&TexGen::EyeLinear(Vec4::new(0.0, 2.0, 0.0, 0.0)), 1, &inp),
            1.0
        );
    }

    #[test]
    fn sphere_map_of_a_head_on_normal_is_the_centre() {
        // Looking down -z at a surface facing the eye: r = (0,0,1), (s,t) = (1/2, 1/2).
        let inp = TexGenInput {
            object: Vec4::W,
            eye: Vec4::new(0.0, 0.0, -5.0, 1.0),
            normal: Vec3::Z,
        };
        assert!((generate(&TexGen::SphereMap, 0, &inp) - 0.5).abs() < 1e-6);
        assert!((generate(&TexGen::SphereMap, 1, &inp) - 0.5).abs() < 1e-6);
        // A normal tilted 45 degrees towards +x reflects the view ray to +x: s = 1/2 + r_x/m.
        let n = Vec3::new(1.0, 0.0, 1.0).normalize();
        let inp = TexGenInput { normal: n, ..inp };
        let r = reflection(inp.eye, n);
        assert!((r - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-6, "{r}");
        let m = 2.0 * (1.0f32 + 1.0).sqrt();
        assert!((generate(&TexGen::SphereMap, 0, &inp) - (1.0 / m + 0.5)).abs() < 1e-6);
    }

    #[test]
    fn reflection_and_normal_maps() {
        let inp = TexGenInput {
            object: Vec4::W,
            eye: Vec4::new(0.0, 0.0, -2.0, 1.0),
            normal: Vec3::Z,
        };
        assert_eq!(generate(&TexGen::ReflectionMap, 2, &inp), 1.0);
        assert_eq!(generate(&TexGen::NormalMap, 2, &inp), 1.0);
        assert!(!TexGen::SphereMap.allowed_for(Coord::R));
        assert!(!TexGen::NormalMap.allowed_for(Coord::Q));
        assert!(TexGen::EyeLinear(Vec4::X).allowed_for(Coord::Q));
    }
}
