//! Which texels of a light map belong to which point of the object (its charts in UV set 1),
//! and the dilation of the charts' borders.
//!
//! A texel belongs to the triangle that contains its centre. Thin triangles can miss every
//! centre, so coverage is conservative: a texel whose square the triangle touches, and which
//! no triangle contains, takes the triangle's point nearest its centre. Texels outside every
//! chart are then filled from their neighbours, `margin` rings deep, so that bilinear lookups
//! at chart borders do not read black.

use glam::{Vec2, Vec3, Vec4};

use super::Target;

/// For each texel of an `n x n` light map (row 0 = t 0), the world-space point and unit
/// normal it stands for, or None outside the charts.
#[must_use]
pub fn texels(target: &Target, n: u32) -> Vec<Option<(Vec3, Vec3)>> {
    let mut out: Vec<Option<(Vec3, Vec3)>> = vec![None; (n * n) as usize];
    let mut inside = vec![false; (n * n) as usize];
    // Pass 0: texel centres inside triangles; pass 1: texels only touched (conservative).
    for pass in 0..2 {
        for (p, nn, uv) in &target.triangles {
            let q = uv.map(|c| c * n as f32);
            let lo = q[0].min(q[1]).min(q[2]).floor() - Vec2::ONE;
            let hi = q[0].max(q[1]).max(q[2]).ceil() + Vec2::ONE;
            let (i0, j0) = (lo.x.max(0.0) as u32, lo.y.max(0.0) as u32);
            let (i1, j1) = (hi.x.min(n as f32) as u32, hi.y.min(n as f32) as u32);
            for j in j0..j1 {
                for i in i0..i1 {
                    let k = (j * n + i) as usize;
                    if inside[k] || (pass == 1 && out[k].is_some()) {
                        continue;
                    }
                    let c = Vec2::new(i as f32 + 0.5, j as f32 + 0.5);
                    let Some(w) = barycentric(q, c) else { continue };
                    let is_in = w.min_element() >= 0.0;
                    let w = if is_in {
                        w
                    } else if pass == 1 {
                        match nearest(q, c) {
                            // Pulled a little inside, off the edge: a point on an edge that
                            // two walls share would send rays through the crack between them.
                            Some((w, d)) if d <= std::f32::consts::FRAC_1_SQRT_2 => {
                                w * 0.999 + Vec3::splat(0.001 / 3.0)
                            }
                            _ => continue,
                        }
                    } else {
                        continue;
                    };
                    let pos = p[0] * w.x + p[1] * w.y + p[2] * w.z;
                    let nor = (nn[0] * w.x + nn[1] * w.y + nn[2] * w.z).normalize_or_zero();
                    out[k] = Some((pos, nor));
                    inside[k] = is_in;
                }
            }
        }
    }
    out
}

/// Barycentric weights of `c` in triangle `q` (None if it has no area).
fn barycentric(q: [Vec2; 3], c: Vec2) -> Option<Vec3> {
    let (e1, e2, d) = (q[1] - q[0], q[2] - q[0], c - q[0]);
    let det = e1.perp_dot(e2);
    if det.abs() < 1e-12 {
        return None;
    }
    let (u, v) = (d.perp_dot(e2) / det, e1.perp_dot(d) / det);
    Some(Vec3::new(1.0 - u - v, u, v))
}

/// The weights of the point of triangle `q` nearest `c`, and its distance.
fn nearest(q: [Vec2; 3], c: Vec2) -> Option<(Vec3, f32)> {
    let mut best: Option<(Vec3, f32)> = None;
    for (a, b) in [(0usize, 1usize), (1, 2), (2, 0)] {
        let (pa, pb) = (q[a], q[b]);
        let ab = pb - pa;
        let l2 = ab.length_squared();
        let t = if l2 > 0.0 {
            ((c - pa).dot(ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (pa + ab * t - c).length();
        let mut w = Vec3::ZERO;
        w[a] = 1.0 - t;
        w[b] = t;
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((w, d));
        }
    }
    best
}

/// Fills texels outside the charts from their covered neighbours (the mean of the 8
/// neighbours already filled), `margin` rings deep; a ring's values come only from the
/// rings before it, so the result does not depend on the order of the texels.
pub fn dilate(texels: &mut [Vec4], covered: &[bool], n: u32, margin: u32) {
    let mut filled = covered.to_vec();
    for _ in 0..margin {
        let prev = filled.clone();
        let src = texels.to_vec();
        let mut any = false;
        for j in 0..n as i64 {
            for i in 0..n as i64 {
                let k = (j * n as i64 + i) as usize;
                if prev[k] {
                    continue;
                }
                let (mut sum, mut cnt) = (Vec4::ZERO, 0);
                for dj in -1..=1 {
                    for di in -1..=1 {
                        let (x, y) = (i + di, j + dj);
                        if x < 0 || y < 0 || x >= n as i64 || y >= n as i64 {
                            continue;
                        }
                        let m = (y * n as i64 + x) as usize;
                        if prev[m] {
                            sum += src[m];
                            cnt += 1;
                        }
                    }
                }
                if cnt > 0 {
                    texels[k] = sum / cnt as f32;
                    filled[k] = true;
                    any = true;
                }
            }
        }
        if !any {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thin_triangle_still_gets_texels_and_dilation_fills_a_margin() {
        // A sliver thinner than a texel, between texel centres.
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let nn = [Vec3::Z; 3];
        let uv = [
            Vec2::new(0.1, 0.52),
            Vec2::new(0.9, 0.52),
            Vec2::new(0.9, 0.54),
        ];
        let t = Target {
            triangles: vec![(p, nn, uv)],
        };
        let cov = texels(&t, 16);
        assert!(
            cov.iter().filter(|c| c.is_some()).count() >= 10,
            "conservative coverage"
        );
        let covered: Vec<bool> = cov.iter().map(Option::is_some).collect();
        let mut px: Vec<Vec4> = covered
            .iter()
            .map(|&c| if c { Vec4::ONE } else { Vec4::ZERO })
            .collect();
        dilate(&mut px, &covered, 16, 2);
        // Two rings above and below the sliver's row are filled with its value.
        let row = |j: u32| (2..14).all(|i| px[(j * 16 + i) as usize] == Vec4::ONE);
        assert!(row(6) && row(10), "dilated");
        assert!(px[(2 * 16 + 8) as usize] == Vec4::ZERO, "but no further");
    }
}
