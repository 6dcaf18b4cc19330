//! Triangle setup and rasterisation (GL 4.6 section 14.6).
//!
//! 1. Window coordinates are snapped to 1/256 pixel (8 sub-pixel bits) and every edge
//!    function is evaluated exactly in integers, so coverage never depends on rounding.
//! 2. A pixel is covered when its centre is inside all three edges; a centre exactly on an
//!    edge belongs to the triangle only if that edge is a *top* or *left* edge. Two triangles
//!    sharing an edge see it with opposite directions, so exactly one of them takes such a
//!    pixel: no gaps, no double hits.
//! 3. Pixels are visited in 2x2 quads aligned to even coordinates; a quad with any covered
//!    pixel is shaded whole, its uncovered pixels acting as helpers for the derivatives.
//! 4. Quads are shaded two at a time, as a [`LANES`]-lane block (a 4x2 pixel rectangle), and
//!    each quad row visits only the quads its three edges allow ([`quad_span`]).
//! 5. Attributes are interpolated perspective-correctly (eq. 14.9) from window-space
//!    barycentrics; depth linearly in window space (eq. 14.10).

use super::transform::Viewport;
use super::vertex::{Processed, BACK_PRIMARY, BACK_SECONDARY, NV, PRIMARY, SECONDARY};

/// Sub-pixel resolution: 8 bits.
pub const SUBPIXEL: i64 = 256;

/// A triangle ready to rasterise: counter-clockwise, snapped, attributes divided by w.
#[derive(Clone, Debug)]
pub struct Setup {
    pub(crate) x: [i64; 3],
    pub(crate) y: [i64; 3],
    pub(crate) z: [f32; 3],
    pub(crate) inv_w: [f32; 3],
    /// Attributes divided by clip w (for perspective-correct interpolation).
    pub(crate) attrs: [[f32; NV]; 3],
    /// The provoking vertex's attributes (flat shading).
    pub(crate) flat: [f32; NV],
    /// Bit `c` set: slot `c` has the same value at the three vertices (a constant colour,
    /// `q = 1`, an unused coordinate). Such a slot is that value at every fragment, exactly,
    /// so it is not interpolated.
    pub(crate) constant: u64,
    /// Whether the triangle is front-facing (counter-clockwise as submitted).
    pub front: bool,
    /// Inclusive pixel bounds.
    pub(crate) bounds: [i64; 4],
    /// `1 / area`, for the barycentrics.
    pub(crate) inv_area: f64,
}

impl Setup {
    /// Sets up the window-space triangle of three clipped vertices; None if degenerate
    /// (zero area after snapping) or not finite.
    #[must_use]
    pub fn new(
        v: [&Processed; 3],
        provoking: &Processed,
        vp: &Viewport,
        width: u32,
        height: u32,
    ) -> Option<Setup> {
        let mut x = [0i64; 3];
        let mut y = [0i64; 3];
        let mut z = [0f32; 3];
        let mut inv_w = [0f32; 3];
        let mut attrs = [[0f32; NV]; 3];
        for k in 0..3 {
            let c = v[k].clip;
            if !(c.is_finite() && c.w > 0.0) {
                return None;
            }
            let iw = 1.0 / c.w;
            let win = vp.to_window(c.truncate() * iw);
            x[k] = (win.x as f64 * SUBPIXEL as f64).round() as i64;
            y[k] = (win.y as f64 * SUBPIXEL as f64).round() as i64;
            z[k] = win.z.clamp(0.0, 1.0);
            inv_w[k] = iw;
            for (a, b) in attrs[k].iter_mut().zip(v[k].attrs.iter()) {
                *a = b * iw;
            }
        }
        let mut area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
        if area == 0 {
            return None;
        }
        let front = area > 0;
        // Compared bit for bit, on the attributes before the division by w.
        let same = |c: usize| {
            let a = v[0].attrs[c].to_bits();
            a == v[1].attrs[c].to_bits() && a == v[2].attrs[c].to_bits()
        };
        let constant = (0..NV).fold(0u64, |m, c| m | (u64::from(same(c)) << c));
        if !front {
            // Make it counter-clockwise so inside is E >= 0 for all edges.
            x.swap(1, 2);
            y.swap(1, 2);
            z.swap(1, 2);
            inv_w.swap(1, 2);
            attrs.swap(1, 2);
            area = -area;
        }
        let minx = (*x.iter().min()?).div_euclid(SUBPIXEL).max(0);
        let maxx = (*x.iter().max()?)
            .div_euclid(SUBPIXEL)
            .min(width as i64 - 1);
        let miny = (*y.iter().min()?).div_euclid(SUBPIXEL).max(0);
        let maxy = (*y.iter().max()?)
            .div_euclid(SUBPIXEL)
            .min(height as i64 - 1);
        if minx > maxx || miny > maxy {
            return None;
        }
        Some(Setup {
            x,
            y,
            z,
            inv_w,
            attrs,
            flat: provoking.attrs,
            constant,
            front,
            bounds: [minx, miny, maxx, maxy],
            inv_area: 1.0 / area as f64,
        })
    }

    /// Makes a back-facing triangle's colours its back colours (two-sided per-vertex
    /// lighting): slots [`BACK_PRIMARY`] and [`BACK_SECONDARY`] replace [`PRIMARY`] and
    /// [`SECONDARY`] at every vertex, the provoking one included.
    pub(crate) fn use_back_colors(&mut self) {
        for (to, from) in [(PRIMARY, BACK_PRIMARY), (SECONDARY, BACK_SECONDARY)] {
            for a in self.attrs.iter_mut().chain(std::iter::once(&mut self.flat)) {
                a.copy_within(from..from + 4, to);
            }
            let bits = (self.constant >> from) & 0xf;
            self.constant = (self.constant & !(0xf << to)) | (bits << to);
        }
    }

    /// Edge function `k` (opposite vertex `k`) at sub-pixel point `(px, py)`: twice the signed
    /// area of (a, b, p) for the edge a -> b; >= 0 inside.
    #[inline(always)]
    pub(crate) fn edge(&self, k: usize, px: i64, py: i64) -> i64 {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        (self.x[b] - self.x[a]) * (py - self.y[a]) - (self.y[b] - self.y[a]) * (px - self.x[a])
    }

    /// Whether edge `k` is a top or left edge (its centre-on-edge pixels are inside). With y up
    /// and counter-clockwise order, left edges go down (dy < 0) and top edges go left (dy = 0, dx < 0).
    #[inline(always)]
    pub(crate) fn top_left(&self, k: usize) -> bool {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let (dx, dy) = (self.x[b] - self.x[a], self.y[b] - self.y[a]);
        dy < 0 || (dy == 0 && dx < 0)
    }
}

/// The edge functions of the pixel centre `(px, py)`; step `+1` in x adds [`Setup::step_x`],
/// `+1` in y adds [`Setup::step_y`] (exact integer arithmetic).
#[inline(always)]
pub(crate) fn edges_at(t: &Setup, px: i64, py: i64) -> [i64; 3] {
    let (cx, cy) = (px * SUBPIXEL + SUBPIXEL / 2, py * SUBPIXEL + SUBPIXEL / 2);
    [t.edge(0, cx, cy), t.edge(1, cx, cy), t.edge(2, cx, cy)]
}

impl Setup {
    /// How each edge function changes when x grows by one pixel.
    #[inline(always)]
    pub(crate) fn step_x(&self) -> [i64; 3] {
        std::array::from_fn(|k| -(self.y[(k + 2) % 3] - self.y[(k + 1) % 3]) * SUBPIXEL)
    }

    /// How each edge function changes when y grows by one pixel.
    #[inline(always)]
    pub(crate) fn step_y(&self) -> [i64; 3] {
        std::array::from_fn(|k| (self.x[(k + 2) % 3] - self.x[(k + 1) % 3]) * SUBPIXEL)
    }
}

/// Lanes of a block: two 2x2 quads side by side, lanes `0..4` the quad at the block's corner
/// and `4..8` the one two pixels to its right, each quad in the order (x, y), (x+1, y),
/// (x, y+1), (x+1, y+1).
pub(crate) const LANES: usize = 8;
/// Each lane's pixel offset from the block's corner in x.
pub(crate) const LANE_DX: [i64; LANES] = [0, 1, 0, 1, 2, 3, 2, 3];
/// Each lane's pixel offset from the block's corner in y.
pub(crate) const LANE_DY: [i64; LANES] = [0, 0, 1, 1, 0, 0, 1, 1];

/// The quads of one quad row that may hold a covered pixel, as quad indices `(first, last)`
/// counted from the quad at `qx0` (whose edge values are `e_row`) and ending at or before
/// pixel column `xb`; `None` if no quad can.
///
/// Quad `n`'s largest value of edge `k` over its four pixels is linear in `n`; a quad where
/// that maximum is negative for some edge has no pixel inside, so the row's candidates are
/// the interval where all three maxima are `>= 0` (exact integer bounds).
pub(crate) fn quad_span(t: &Setup, e_row: &[i64; 3], qx0: i64, xb: i64) -> Option<(i64, i64)> {
    let (sx, sy) = (t.step_x(), t.step_y());
    let (mut lo, mut hi) = (0i64, (xb - qx0).div_euclid(2));
    for k in 0..3 {
        let m0 = e_row[k] + sx[k].max(0) + sy[k].max(0);
        let step = 2 * sx[k];
        // m0 + step * n >= 0, solved for n.
        match step.signum() {
            1 => lo = lo.max(-m0.div_euclid(step)),
            -1 => hi = hi.min(m0.div_euclid(-step)),
            _ if m0 < 0 => return None,
            _ => {}
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Each lane's edge offsets from the block's corner: `step_x * dx + step_y * dy`, exactly.
pub(crate) fn lane_offsets(t: &Setup) -> [[i64; LANES]; 3] {
    let (sx, sy) = (t.step_x(), t.step_y());
    std::array::from_fn(|k| std::array::from_fn(|i| sx[k] * LANE_DX[i] + sy[k] * LANE_DY[i]))
}

/// A block's barycentric weights, perspective factors and depths, lane by lane.
pub(crate) struct Bary {
    /// `lambda_k = e_k / (2 area)` of each lane (window space).
    pub l: [[f32; LANES]; 3],
    /// `1 / sum(lambda_k / w_k)`: turns window-space weights into perspective-correct ones.
    pub r: [f32; LANES],
    /// Window depth, clamped to [0, 1].
    pub z: [f32; LANES],
}

/// The barycentrics of a block from each lane's edge values (which may be negative for helper
/// pixels: the plane equations extrapolate). The same operations as a pixel at a time, so the
/// values are identical; the edge values are exact integers below 2^53, so as `f64` too.
#[inline(always)]
pub(crate) fn bary8(t: &Setup, e: &[[f64; LANES]; 3]) -> Bary {
    let l: [[f32; LANES]; 3] =
        std::array::from_fn(|k| std::array::from_fn(|i| (e[k][i] * t.inv_area) as f32));
    let r = std::array::from_fn(|i| {
        1.0 / (l[0][i] * t.inv_w[0] + l[1][i] * t.inv_w[1] + l[2][i] * t.inv_w[2])
    });
    let z = std::array::from_fn(|i| {
        (l[0][i] * t.z[0] + l[1][i] * t.z[1] + l[2][i] * t.z[2]).clamp(0.0, 1.0)
    });
    Bary { l, r, z }
}

/// Perspective-correct attribute slots `0..slots` of a block (eq. 14.9), lane by lane
/// ([`slot8`] each).
#[inline(always)]
pub(crate) fn interpolate8(t: &Setup, b: &Bary, slots: usize, out: &mut [[f32; LANES]; NV]) {
    for (c, o) in out.iter_mut().enumerate().take(slots) {
        *o = slot8(t, b, c);
    }
}

/// Slot `c` of a block, perspective-correct (eq. 14.9): one vector operation chain. A slot
/// constant over the triangle is its value.
#[inline(always)]
pub(crate) fn slot8(t: &Setup, b: &Bary, c: usize) -> [f32; LANES] {
    if t.constant >> c & 1 == 1 {
        return [t.flat[c]; LANES];
    }
    let (a0, a1, a2) = (t.attrs[0][c], t.attrs[1][c], t.attrs[2][c]);
    std::array::from_fn(|i| (b.l[0][i] * a0 + b.l[1][i] * a1 + b.l[2][i] * a2) * b.r[i])
}

/// Whether a pixel with edge values `e` is covered (top-left rule for centres on an edge).
#[inline(always)]
pub(crate) fn covered(e: &[i64; 3], tl: &[bool; 3]) -> bool {
    (0..3).all(|k| e[k] > 0 || (e[k] == 0 && tl[k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    /// A triangle from window-space corners (NDC through the full viewport of `w x h`).
    fn setup(p: [(f32, f32); 3], w: u32, h: u32) -> Option<Setup> {
        let v = p.map(|(x, y)| Processed {
            clip: Vec4::new(x / w as f32 * 2.0 - 1.0, y / h as f32 * 2.0 - 1.0, 0.0, 1.0),
            attrs: [0.0; NV],
        });
        Setup::new([&v[0], &v[1], &v[2]], &v[2], &Viewport::full(w, h), w, h)
    }

    #[test]
    fn constant_slots_are_exact_and_varying_slots_perspective_correct() {
        // Vertices at w = 1, 2, 4 (the same window positions as w = 1 would give): slot 0 is
        // 0.3 and slot 2 is 1 at all three, slot 1 varies. Interpolating a constant through
        // the perspective division would round it; a constant slot must come out exact.
        let (w, h) = (64u32, 64u32);
        let win = [(4.0f32, 4.0f32), (60.0, 8.0), (20.0, 58.0)];
        let ws = [1.0f32, 2.0, 4.0];
        let varying = [0.1f32, 0.7, 0.45];
        let v: [Processed; 3] = std::array::from_fn(|k| {
            let (x, y) = win[k];
            let ndc = Vec4::new(x / w as f32 * 2.0 - 1.0, y / h as f32 * 2.0 - 1.0, 0.0, 1.0);
            let mut attrs = [0.0; NV];
            (attrs[0], attrs[1], attrs[2]) = (0.3, varying[k], 1.0);
            Processed {
                clip: ndc * ws[k],
                attrs,
            }
        });
        let t = Setup::new([&v[0], &v[1], &v[2]], &v[2], &Viewport::full(w, h), w, h).unwrap();
        assert_eq!(t.constant & 0b111, 0b101);
        // One block of eight pixel centres inside the triangle.
        let px: [(i64, i64); LANES] = std::array::from_fn(|i| (20 + LANE_DX[i], 20 + LANE_DY[i]));
        let e: [[f64; LANES]; 3] = std::array::from_fn(|k| {
            std::array::from_fn(|i| {
                let (x, y) = px[i];
                t.edge(k, x * SUBPIXEL + SUBPIXEL / 2, y * SUBPIXEL + SUBPIXEL / 2) as f64
            })
        });
        let mut out = [[0.0; LANES]; NV];
        interpolate8(&t, &bary8(&t, &e), 3, &mut out);
        assert_eq!(out[0], [0.3; LANES]);
        assert_eq!(out[2], [1.0; LANES]);
        for i in 0..LANES {
            // Eq. 14.9 in f64, with the setup's (possibly reordered) vertices.
            let l: [f64; 3] = std::array::from_fn(|k| e[k][i] * t.inv_area);
            let num: f64 = (0..3).map(|k| l[k] * t.attrs[k][1] as f64).sum();
            let den: f64 = (0..3).map(|k| l[k] * t.inv_w[k] as f64).sum();
            assert!((out[1][i] as f64 - num / den).abs() < 1e-6, "lane {i}");
        }
    }

    #[test]
    fn quad_spans_hold_every_covered_quad_and_blocks_match_pixels() {
        // Triangles of every orientation and slope, thin slivers and ones with horizontal and
        // vertical edges: each covered pixel's quad lies in its row's span, and the lane
        // offsets give each lane the edge values of its own pixel.
        let (w, h) = (64u32, 48u32);
        let mut seed = 12345u32;
        let mut rnd = |m: f32| {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 * m
        };
        let mut tris: Vec<[(f32, f32); 3]> = (0..300)
            .map(|_| std::array::from_fn(|_| (rnd(70.0) - 3.0, rnd(54.0) - 3.0)))
            .collect();
        tris.push([(2.0, 2.0), (60.0, 2.0), (2.0, 40.0)]);
        tris.push([(10.5, 3.0), (10.5, 45.0), (11.0, 20.0)]);
        tris.push([(0.0, 10.0), (64.0, 10.3), (32.0, 10.6)]);
        for p in tris {
            let Some(t) = setup(p, w, h) else { continue };
            let tl = [t.top_left(0), t.top_left(1), t.top_left(2)];
            let off = lane_offsets(&t);
            let (xa, xb) = (t.bounds[0], t.bounds[2]);
            let qx0 = xa & !1;
            for qy in (t.bounds[1] & !1..=t.bounds[3]).step_by(2) {
                let e_row = edges_at(&t, qx0, qy);
                let span = quad_span(&t, &e_row, qx0, xb);
                for py in qy..qy + 2 {
                    for px in xa..=xb {
                        let e = edges_at(&t, px, py);
                        if !covered(&e, &tl) {
                            continue;
                        }
                        let n = (px - qx0) / 2;
                        let (lo, hi) = span.unwrap_or_else(|| panic!("{p:?}: row {qy} empty"));
                        assert!(
                            lo <= n && n <= hi,
                            "{p:?}: quad {n} of row {qy} not in {lo}..={hi}"
                        );
                        // The block holding this pixel: its corner and the pixel's lane.
                        let bx = qx0 + 2 * (lo + (n - lo) / 2 * 2);
                        let corner = edges_at(&t, bx, qy);
                        let lane = (0..LANES)
                            .find(|&i| bx + LANE_DX[i] == px && qy + LANE_DY[i] == py)
                            .unwrap();
                        for k in 0..3 {
                            assert_eq!(corner[k] + off[k][lane], e[k]);
                        }
                    }
                }
            }
        }
    }
}
