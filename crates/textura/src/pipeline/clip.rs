//! Clipping in homogeneous clip space (GL 4.6 section 13.7) against the six frustum planes
//! `-w <= x, y, z <= w`, so geometry behind the eye or across the near plane is cut before
//! the division by w. Attributes are interpolated linearly in clip space along each cut edge,
//! which is exact because clip space is linear in the primitive.

use glam::Vec4;

/// A vertex in clip space with its attributes.
#[derive(Clone, Copy, Debug)]
pub struct ClipVertex<const N: usize> {
    /// Clip-space position.
    pub clip: Vec4,
    /// Attributes to interpolate.
    pub attrs: [f32; N],
}

impl<const N: usize> ClipVertex<N> {
    fn lerp(&self, o: &Self, t: f32) -> Self {
        let mut attrs = self.attrs;
        for (a, b) in attrs.iter_mut().zip(o.attrs.iter()) {
            *a += (b - *a) * t;
        }
        ClipVertex {
            clip: self.clip + (o.clip - self.clip) * t,
            attrs,
        }
    }
}

/// Signed distance to each plane, `>= 0` inside: `w + x`, `w - x`, `w + y`, ...
fn dist(p: Vec4, plane: usize) -> f32 {
    match plane {
        0 => p.w + p.x,
        1 => p.w - p.x,
        2 => p.w + p.y,
        3 => p.w - p.y,
        4 => p.w + p.z,
        _ => p.w - p.z,
    }
}

/// Whether clip-space point `p` is inside the view volume (on every plane's inner side).
#[inline]
pub(crate) fn inside(p: Vec4) -> bool {
    (0..6).all(|k| dist(p, k) >= 0.0)
}

/// Clips a triangle to the view volume (Sutherland-Hodgman), returning the polygon (0 to 9
/// vertices) in order. A triangle wholly inside comes back unchanged.
pub fn clip_triangle<const N: usize>(tri: [ClipVertex<N>; 3], out: &mut Vec<ClipVertex<N>>) {
    out.clear();
    if tri.iter().all(|v| inside(v.clip)) {
        out.extend_from_slice(&tri);
        return;
    }
    let mut poly: Vec<ClipVertex<N>> = tri.to_vec();
    let mut next = Vec::with_capacity(9);
    for plane in 0..6 {
        next.clear();
        for i in 0..poly.len() {
            let a = &poly[i];
            let b = &poly[(i + 1) % poly.len()];
            let (da, db) = (dist(a.clip, plane), dist(b.clip, plane));
            if da >= 0.0 {
                next.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                next.push(a.lerp(b, da / (da - db)));
            }
        }
        std::mem::swap(&mut poly, &mut next);
        if poly.len() < 3 {
            return;
        }
    }
    out.extend_from_slice(&poly);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32, w: f32, a: f32) -> ClipVertex<1> {
        ClipVertex {
            clip: Vec4::new(x, y, z, w),
            attrs: [a],
        }
    }

    #[test]
    fn inside_triangles_pass_unchanged() {
        let mut out = Vec::new();
        clip_triangle(
            [
                v(0.0, 0.0, 0.0, 1.0, 0.0),
                v(0.5, 0.0, 0.0, 1.0, 1.0),
                v(0.0, 0.5, 0.0, 1.0, 2.0),
            ],
            &mut out,
        );
        assert_eq!(out.len(), 3);
    }

    #[test]
    fn near_plane_cut_interpolates_attributes() {
        // One vertex behind the near plane (z < -w): the cut is where z = -w.
        let mut out = Vec::new();
        clip_triangle(
            [
                v(0.0, 0.0, -3.0, 1.0, 0.0),
                v(0.0, 0.0, 0.0, 1.0, 1.0),
                v(0.5, 0.0, 0.0, 1.0, 1.0),
            ],
            &mut out,
        );
        assert_eq!(out.len(), 4);
        for p in &out {
            assert!(p.clip.z >= -p.clip.w - 1e-6);
        }
        // The cut on edge 0->1 is at t = 2/3: attribute 2/3.
        assert!(out
            .iter()
            .any(|p| (p.attrs[0] - 2.0 / 3.0).abs() < 1e-6 && p.clip.x == 0.0));
    }

    #[test]
    fn wholly_outside_gives_nothing() {
        let mut out = Vec::new();
        clip_triangle(
            [
                v(2.0, 0.0, 0.0, 1.0, 0.0),
                v(3.0, 0.0, 0.0, 1.0, 0.0),
                v(2.0, 1.0, 0.0, 1.0, 0.0),
            ],
            &mut out,
        );
        assert!(out.is_empty());
        // Behind the eye (w < 0 everywhere).
        clip_triangle(
            [
                v(0.0, 0.0, 0.5, -1.0, 0.0),
                v(0.1, 0.0, 0.5, -1.0, 0.0),
                v(0.0, 0.1, 0.5, -1.0, 0.0),
            ],
            &mut out,
        );
        assert!(out.is_empty());
    }
}
