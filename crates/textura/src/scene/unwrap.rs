//! Light-map coordinates for meshes that have none (`[[object]] unwrap = true`,
//! `textura bake --unwrap`): the mesh is cut into charts of triangles whose normals stay within
//! 60° of the chart's first, each chart is flattened by projection onto the plane across its
//! mean normal, and the charts are packed into the unit square in rows, tallest first, all at
//! one scale (so texel density follows area), with a padding between them.
//!
//! A projection within a 60° cone keeps a chart's triangles from folding over each other on
//! the surfaces the baker is for (walls, boxes, furniture); a strongly curved, concave chart
//! could still overlap itself, which the chart limit does not rule out.

use std::collections::HashMap;

use glam::{Vec2, Vec3, Vec4};

use crate::pipeline::{Mesh, Vertex};

/// A vertex position rounded to a lattice, so that split vertices meet.
type Key = (i32, i32, i32);

/// The cosine of the largest angle between a chart's first normal and any of its triangles'.
const CONE: f32 = 0.5;

/// Writes coordinate set `set` of `mesh` as a non-overlapping atlas for a `size x size` map
/// with `padding` texels between charts; vertices on chart borders are split. Returns the
/// number of charts.
pub fn unwrap(mesh: &mut Mesh, set: usize, size: u32, padding: u32) -> usize {
    let tris = mesh.triangles.clone();
    let pos = |i: u32| mesh.vertices[i as usize].position;
    let normal = |t: &[u32; 3]| (pos(t[1]) - pos(t[0])).cross(pos(t[2]) - pos(t[0]));
    // Triangles sharing an edge, by position (files split vertices at UV seams).
    let key = |p: Vec3| (p * 1e5).round().as_ivec3();
    let mut edges: HashMap<(Key, Key), Vec<usize>> = HashMap::new();
    for (k, t) in tris.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (
                key(pos(t[e])).to_array(),
                key(pos(t[(e + 1) % 3])).to_array(),
            );
            let (a, b) = ((a[0], a[1], a[2]), (b[0], b[1], b[2]));
            edges
                .entry(if a < b { (a, b) } else { (b, a) })
                .or_default()
                .push(k);
        }
    }
    let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); tris.len()];
    for ts in edges.values() {
        for &a in ts {
            for &b in ts {
                if a != b {
                    neighbours[a].push(b);
                }
            }
        }
    }
    // Charts by flood fill within the normal cone.
    let mut chart = vec![usize::MAX; tris.len()];
    let mut charts: Vec<Vec<usize>> = Vec::new();
    for seed in 0..tris.len() {
        if chart[seed] != usize::MAX {
            continue;
        }
        let n0 = normal(&tris[seed]).normalize_or_zero();
        let id = charts.len();
        let mut members = vec![seed];
        chart[seed] = id;
        let mut k = 0;
        while k < members.len() {
            let t = members[k];
            k += 1;
            for &m in &neighbours[t] {
                if chart[m] == usize::MAX && normal(&tris[m]).normalize_or_zero().dot(n0) >= CONE {
                    chart[m] = id;
                    members.push(m);
                }
            }
        }
        charts.push(members);
    }
    // Flatten each chart onto the plane across its mean normal.
    struct Flat {
        corners: Vec<[Vec2; 3]>,
        min: Vec2,
        ext: Vec2,
    }
    let flats: Vec<Flat> = charts
        .iter()
        .map(|members| {
            let n = members
                .iter()
                .map(|&t| normal(&tris[t]))
                .sum::<Vec3>()
                .normalize_or(Vec3::Z);
            let (u, v) = n.any_orthonormal_pair();
            let corners: Vec<[Vec2; 3]> = members
                .iter()
                .map(|&t| tris[t].map(|i| Vec2::new(pos(i).dot(u), pos(i).dot(v))))
                .collect();
            let min = corners
                .iter()
                .flatten()
                .fold(Vec2::splat(f32::INFINITY), |a, c| a.min(*c));
            let max = corners
                .iter()
                .flatten()
                .fold(Vec2::splat(f32::NEG_INFINITY), |a, c| a.max(*c));
            Flat {
                corners,
                min,
                ext: (max - min).max(Vec2::splat(1e-6)),
            }
        })
        .collect();
    // Rows, tallest first; the largest scale at which they fit, by bisection.
    let mut order: Vec<usize> = (0..flats.len()).collect();
    order.sort_by(|&a, &b| flats[b].ext.y.total_cmp(&flats[a].ext.y));
    let pad = padding as f32 / size as f32;
    let place = |scale: f32| -> Option<Vec<Vec2>> {
        let mut at = vec![Vec2::ZERO; flats.len()];
        let (mut x, mut y, mut row_h) = (pad, pad, 0.0f32);
        for &c in &order {
            let e = flats[c].ext * scale;
            if e.x + 2.0 * pad > 1.0 {
                return None;
            }
            if x + e.x + pad > 1.0 {
                x = pad;
                y += row_h + pad;
                row_h = 0.0;
            }
            at[c] = Vec2::new(x, y);
            x += e.x + pad;
            row_h = row_h.max(e.y);
        }
        (y + row_h + pad <= 1.0).then_some(at)
    };
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    while place(hi).is_some() {
        hi *= 2.0;
        if hi > 1e12 {
            break;
        }
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if place(mid).is_some() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let scale = lo;
    let at = place(scale).unwrap_or_else(|| vec![Vec2::ZERO; flats.len()]);
    // New vertices: one per (vertex, chart).
    let mut vertices: Vec<Vertex> = Vec::with_capacity(mesh.vertices.len());
    let mut index: HashMap<(u32, usize), u32> = HashMap::new();
    let mut triangles = Vec::with_capacity(tris.len());
    for (c, members) in charts.iter().enumerate() {
        for (k, &t) in members.iter().enumerate() {
            let mut out = [0u32; 3];
            for j in 0..3 {
                let i = tris[t][j];
                let uv = at[c] + (flats[c].corners[k][j] - flats[c].min) * scale;
                out[j] = *index.entry((i, c)).or_insert_with(|| {
                    let mut v = mesh.vertices[i as usize];
                    v.texcoords[set] = Vec4::new(uv.x, uv.y, 0.0, 1.0);
                    vertices.push(v);
                    (vertices.len() - 1) as u32
                });
            }
            triangles.push((t, out));
        }
    }
    // Keep the triangles' submission order.
    triangles.sort_by_key(|(t, _)| *t);
    mesh.vertices = vertices;
    mesh.triangles = triangles.into_iter().map(|(_, t)| t).collect();
    charts.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_teapot_unwraps_into_non_overlapping_charts_inside_the_square() {
        let mut m = crate::scene::primitives::teapot(4).unwrap();
        let before = m.triangles.len();
        let charts = unwrap(&mut m, 1, 256, 2);
        assert!(charts > 4);
        assert_eq!(m.triangles.len(), before);
        // Every coordinate inside the square, and no two triangles cover one texel centre.
        let n = 256usize;
        let mut owner = vec![usize::MAX; n * n];
        let mut overlaps = 0;
        for (k, t) in m.triangles.iter().enumerate() {
            let q = t.map(|i| {
                let c = m.vertices[i as usize].texcoords[1];
                assert!((0.0..=1.0).contains(&c.x) && (0.0..=1.0).contains(&c.y));
                Vec2::new(c.x, c.y) * n as f32
            });
            let lo = q[0].min(q[1]).min(q[2]).floor().max(Vec2::ZERO);
            let hi = q[0].max(q[1]).max(q[2]).ceil().min(Vec2::splat(n as f32));
            for j in lo.y as usize..hi.y as usize {
                for i in lo.x as usize..hi.x as usize {
                    let c = Vec2::new(i as f32 + 0.5, j as f32 + 0.5);
                    let (e1, e2, d) = (q[1] - q[0], q[2] - q[0], c - q[0]);
                    let det = e1.perp_dot(e2);
                    if det.abs() < 1e-12 {
                        continue;
                    }
                    let (u, v) = (d.perp_dot(e2) / det, e1.perp_dot(d) / det);
                    if u >= 0.0 && v >= 0.0 && u + v <= 1.0 {
                        let o = &mut owner[j * n + i];
                        if *o != usize::MAX && *o != k {
                            overlaps += 1;
                        }
                        *o = k;
                    }
                }
            }
        }
        let covered = owner.iter().filter(|&&o| o != usize::MAX).count();
        assert!(covered > n * n / 5, "the charts fill the square: {covered}");
        assert!(overlaps < covered / 200, "{overlaps} texels covered twice");
    }
}
