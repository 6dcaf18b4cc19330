//! A bounding volume hierarchy over triangles, for the baker's rays: axis-aligned boxes split
//! at the median of the longest axis of their triangles' centroids, four triangles or fewer
//! a leaf; slab tests for the boxes and Möller and Trumbore's test for the triangles.
//! Written here because it is small and the baker's only need (closest hit and any hit);
//! the crates that offer one bring their own vector types.

use glam::Vec3;

/// Triangles per leaf at most.
const LEAF: usize = 4;

/// A ray's closest hit: the triangle, the distance and the barycentrics of vertices 1 and 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The triangle's index in the order given to [`Bvh::new`].
    pub triangle: usize,
    /// Distance along the ray (in units of its direction's length).
    pub t: f32,
    /// Barycentric weight of vertex 1.
    pub u: f32,
    /// Barycentric weight of vertex 2.
    pub v: f32,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    /// Leaf: first triangle (in `order`); inner: the right child (the left is next).
    start: u32,
    /// Triangles of a leaf (0 for an inner node).
    count: u32,
}

/// The hierarchy and its triangles.
#[derive(Clone, Debug)]
pub struct Bvh {
    tris: Vec<[Vec3; 3]>,
    order: Vec<u32>,
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds the hierarchy of `tris`.
    #[must_use]
    pub fn new(tris: Vec<[Vec3; 3]>) -> Self {
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let centroids: Vec<Vec3> = tris.iter().map(|t| (t[0] + t[1] + t[2]) / 3.0).collect();
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF + 1);
        if !tris.is_empty() {
            build(&tris, &centroids, &mut order, 0, &mut nodes);
        }
        Bvh { tris, order, nodes }
    }

    /// The triangles.
    #[must_use]
    pub fn triangles(&self) -> &[[Vec3; 3]] {
        &self.tris
    }

    /// The closest hit of the ray `o + t d` with `t` in `(t_min, t_max)`.
    #[must_use]
    pub fn closest(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut far = t_max;
        self.walk(o, d, t_min, &mut far, &mut |k, t, u, v| {
            best = Some(Hit {
                triangle: k,
                t,
                u,
                v,
            });
            false
        });
        best
    }

    /// Whether anything hits the ray `o + t d` with `t` in `(t_min, t_max)` (a shadow ray).
    #[must_use]
    pub fn occluded(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> bool {
        let mut far = t_max;
        let mut hit = false;
        self.walk(o, d, t_min, &mut far, &mut |_, _, _, _| {
            hit = true;
            true
        });
        hit
    }

    /// Visits the triangles hit closer than `far` (which each hit shortens), until `on_hit`
    /// returns true.
    fn walk(
        &self,
        o: Vec3,
        d: Vec3,
        t_min: f32,
        far: &mut f32,
        on_hit: &mut dyn FnMut(usize, f32, f32, f32) -> bool,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let inv = d.recip();
        let mut stack = [0u32; 64];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let idx = stack[sp];
            let n = self.nodes[idx as usize];
            if !slab(n.min, n.max, o, inv, t_min, *far) {
                continue;
            }
            if n.count > 0 {
                for &k in &self.order[n.start as usize..(n.start + n.count) as usize] {
                    if let Some((t, u, v)) = triangle(&self.tris[k as usize], o, d) {
                        if t > t_min && t < *far {
                            *far = t;
                            if on_hit(k as usize, t, u, v) {
                                return;
                            }
                        }
                    }
                }
            } else if sp + 2 <= stack.len() {
                // The left child follows its parent; the right one is stored.
                stack[sp] = n.start;
                stack[sp + 1] = idx + 1;
                sp += 2;
            }
        }
    }
}

/// Builds the subtree of `order[start..]` (all of it), returning its node index.
fn build(
    tris: &[[Vec3; 3]],
    centroids: &[Vec3],
    order: &mut [u32],
    start: usize,
    nodes: &mut Vec<Node>,
) -> u32 {
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let (mut cmin, mut cmax) = (min, max);
    for &k in order.iter() {
        for p in tris[k as usize] {
            min = min.min(p);
            max = max.max(p);
        }
        cmin = cmin.min(centroids[k as usize]);
        cmax = cmax.max(centroids[k as usize]);
    }
    let me = nodes.len() as u32;
    nodes.push(Node {
        min,
        max,
        start: start as u32,
        count: order.len() as u32,
    });
    let ext = cmax - cmin;
    if order.len() <= LEAF || ext.max_element() <= 0.0 {
        return me;
    }
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |a, b| {
        centroids[*a as usize][axis].total_cmp(&centroids[*b as usize][axis])
    });
    let (lo, hi) = order.split_at_mut(mid);
    build(tris, centroids, lo, start, nodes);
    let right = build(tris, centroids, hi, start + mid, nodes);
    nodes[me as usize].start = right;
    nodes[me as usize].count = 0;
    me
}

/// The slab test of box `[min, max]` against the ray with inverse direction `inv`.
#[inline]
fn slab(min: Vec3, max: Vec3, o: Vec3, inv: Vec3, t_min: f32, t_max: f32) -> bool {
    let t0 = (min - o) * inv;
    let t1 = (max - o) * inv;
    let near = t0.min(t1).max_element().max(t_min);
    let far = t0.max(t1).min_element().min(t_max);
    near <= far
}

/// Möller and Trumbore's ray-triangle test: `(t, u, v)` of the hit, if any (both sides).
#[inline]
fn triangle(t: &[Vec3; 3], o: Vec3, d: Vec3) -> Option<(f32, f32, f32)> {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - t[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(q) * inv, u, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A brute-force closest hit, for comparison.
    fn brute(tris: &[[Vec3; 3]], o: Vec3, d: Vec3) -> Option<(usize, f32)> {
        tris.iter()
            .enumerate()
            .filter_map(|(k, t)| triangle(t, o, d).filter(|h| h.0 > 1e-4).map(|h| (k, h.0)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    #[test]
    fn closest_hits_match_brute_force() {
        // A cloud of small triangles, pseudo-random, and rays through it.
        let mut seed = 1u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        };
        let tris: Vec<[Vec3; 3]> = (0..500)
            .map(|_| {
                let c = Vec3::new(rnd(), rnd(), rnd()) * 10.0;
                let j = |r: &mut dyn FnMut() -> f32| Vec3::new(r(), r(), r()) - 0.5;
                [c + j(&mut rnd), c + j(&mut rnd), c + j(&mut rnd)]
            })
            .collect();
        let bvh = Bvh::new(tris.clone());
        let mut hits = 0;
        for _ in 0..2000 {
            let o = Vec3::new(rnd(), rnd(), rnd()) * 12.0 - 1.0;
            let d = (Vec3::new(rnd(), rnd(), rnd()) - 0.5).normalize();
            let want = brute(&tris, o, d);
            let got = bvh.closest(o, d, 1e-4, f32::INFINITY);
            assert_eq!(got.map(|h| h.triangle), want.map(|w| w.0), "ray {o} {d}");
            if let (Some(g), Some(w)) = (got, want) {
                assert_eq!(g.t, w.1);
                assert!(bvh.occluded(o, d, 1e-4, w.1 + 1e-3));
                assert!(!bvh.occluded(o, d, 1e-4, w.1 * 0.999));
                hits += 1;
            }
        }
        assert!(hits > 200, "{hits}");
    }
}
