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
//! 4. Quads are shaded two at a time, as a `LANES`-lane block (a 4x2 pixel rectangle), and
//!    each quad row visits only the quads its three edges allow (`quad_span`).
//! 5. Attributes are interpolated perspective-correctly (eq. 14.9) from window-space
//!    barycentrics; depth linearly in window space (eq. 14.10).

use super::fragment::{self, Direct, Plan};
use super::interpolate::{bary8, interpolate8, slot8, Bary, Block};
use super::output;
use super::state::{CompareFunc, DrawState, Shading};
use super::transform::Viewport;
use super::vertex::{Processed, BACK_PRIMARY, BACK_SECONDARY, NV, PRIMARY, SECONDARY, TEX};

/// Sub-pixel resolution: 8 bits.
pub const SUBPIXEL: i64 = 256;

/// Eight attribute slots `8g..8g + 8` of a triangle ([`Setup::groups`]): at its three
/// vertices divided by w, then at the provoking vertex as they are (flat shading). Two cache
/// lines, so a draw's setups and reads touch only the lines of the groups it uses.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct SlotGroup {
    pub(crate) v: [[f32; 8]; 3],
    pub(crate) flat: [f32; 8],
}

/// A triangle ready to rasterise: counter-clockwise, snapped, attributes divided by w.
///
/// `repr(C)`, fields in the order the rasteriser first reads them: what every triangle needs
/// (corners, bounds, area, constant slots) in its first two cache lines, then the attribute
/// slots by groups of eight, each group's three vertices and provoking vertex together (a
/// draw reads a few groups). Left to Rust's layout, the bounds sat after the kilobyte of
/// attributes: one more cache miss per triangle; with the slots vertex by vertex, a
/// small-triangle draw's setup wrote and read 6-10 cache lines, by groups 4-6.
#[derive(Clone, Debug)]
#[repr(C)]
pub struct Setup {
    pub(crate) x: [i64; 3],
    pub(crate) y: [i64; 3],
    /// Inclusive pixel bounds.
    pub(crate) bounds: [i64; 4],
    /// `1 / area`, for the barycentrics.
    pub(crate) inv_area: f64,
    /// Bit `c` set: slot `c` has the same value at the three vertices (a constant colour,
    /// `q = 1`, an unused coordinate). Such a slot is that value at every fragment, exactly,
    /// so it is not interpolated.
    pub(crate) constant: u64,
    pub(crate) z: [f32; 3],
    pub(crate) inv_w: [f32; 3],
    /// Whether the triangle is front-facing (counter-clockwise as submitted).
    pub front: bool,
    /// The attribute slots by groups of eight: divided by clip w at the three vertices (for
    /// perspective-correct interpolation), as they are at the provoking vertex (flat
    /// shading).
    pub(crate) groups: [SlotGroup; NV / 8],
}

const _: () = assert!(std::mem::size_of::<Setup>() == 128 + NV / 8 * 128);

/// The groups of eight attribute slots (`g` for slots `8g..8g + 8`) that hold one of `slots`
/// (bit `c` for slot `c`), in order: what a triangle's setup divides by w.
#[inline(always)]
fn slot_groups(slots: u64) -> SlotGroups {
    let mut todo = 0u8;
    for g in 0..NV / 8 {
        todo |= u8::from(slots >> (8 * g) & 0xff != 0) << g;
    }
    SlotGroups(todo)
}

/// [`slot_groups`]: the groups left, bit `g` for group `g`.
#[derive(Clone, Copy)]
struct SlotGroups(u8);

impl Iterator for SlotGroups {
    type Item = usize;
    #[inline(always)]
    fn next(&mut self) -> Option<usize> {
        if self.0 == 0 {
            return None;
        }
        let g = self.0.trailing_zeros() as usize;
        self.0 &= self.0 - 1;
        Some(g)
    }
}

/// `x.round() as i64` (half away from zero, saturating) without the library call `round`
/// is on x86-64's baseline: truncate, then step by one where the fraction is a half or more
/// (`x - trunc(x)` is exact). At `|x| >= 2^52` every f64 is an integer already.
#[inline(always)]
fn round_i64(x: f64) -> i64 {
    // NaN too: `x as i64` is 0, as `NaN.round() as i64` is.
    if x.is_nan() || x.abs() >= (1u64 << 52) as f64 {
        return x as i64;
    }
    let t = x as i64;
    let f = x - t as f64;
    t + (f >= 0.5) as i64 - (f <= -0.5) as i64
}

/// A vertex in window space as a triangle's setup takes it: x and y in subpixels (rounded
/// to the nearest), depth clamped to [0, 1], and `1 / w_c`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Windowed {
    x: i64,
    y: i64,
    z: f32,
    inv_w: f32,
}

impl Windowed {
    /// The window position of `v` through viewport `vp`, or `None` where its clip
    /// coordinates are not finite or `w_c <= 0` (the setup drops such a triangle).
    #[inline]
    pub(crate) fn of(v: &Processed, vp: &Viewport) -> Option<Windowed> {
        let c = v.clip;
        if !(c.is_finite() && c.w > 0.0) {
            return None;
        }
        let iw = 1.0 / c.w;
        let win = vp.to_window(c.truncate() * iw);
        Some(Windowed {
            x: round_i64(win.x as f64 * SUBPIXEL as f64),
            y: round_i64(win.y as f64 * SUBPIXEL as f64),
            z: win.z.clamp(0.0, 1.0),
            inv_w: iw,
        })
    }
}

impl Setup {
    /// A triangle with every field zero: what [`Setup::set_up`] fills in.
    pub(crate) const ZERO: Setup = Setup {
        x: [0; 3],
        y: [0; 3],
        z: [0.0; 3],
        inv_w: [0.0; 3],
        groups: [SlotGroup {
            v: [[0.0; 8]; 3],
            flat: [0.0; 8],
        }; NV / 8],
        constant: 0,
        front: false,
        bounds: [0; 4],
        inv_area: 0.0,
    };

    /// Sets up the window-space triangle of three clipped vertices, its attribute slots
    /// `0..slots`; None if degenerate (zero area after snapping) or not finite. See
    /// `Setup::set_up`.
    #[must_use]
    pub fn new(
        v: [&Processed; 3],
        provoking: &Processed,
        vp: &Viewport,
        size: (u32, u32),
        slots: usize,
    ) -> Option<Setup> {
        let mut s = Setup::ZERO;
        let slots = if slots >= NV {
            u64::MAX
        } else {
            (1u64 << slots) - 1
        };
        s.set_up(v, provoking, vp, size, slots).then_some(s)
    }

    /// [`Setup::new`] into `self` (a draw sets its triangles up in place in their list: a
    /// setup is a kilobyte, and copying it twice per triangle was a fifth of a
    /// small-triangle mesh's frame); `false` if the triangle is degenerate or not finite.
    /// Every field is written but the attribute slots: only the groups of eight slots that
    /// hold one of `slots` (bit `c` for slot `c`) are set up (divided by w, tested for being
    /// constant); the others keep what they held (zero, or an earlier draw's values: see
    /// [`super::framebuffer::SetupList`]) and are never read by the draw (a lit mesh's small
    /// triangles spent a quarter of their frame on all 64 of them, and a third of the
    /// set-up on the 32 texture coordinates between the primary and secondary colours of
    /// an untextured draw with a separate specular colour).
    pub(crate) fn set_up(
        &mut self,
        v: [&Processed; 3],
        provoking: &Processed,
        vp: &Viewport,
        size: (u32, u32),
        slots: u64,
    ) -> bool {
        let (Some(a), Some(b), Some(c)) = (
            Windowed::of(v[0], vp),
            Windowed::of(v[1], vp),
            Windowed::of(v[2], vp),
        ) else {
            return false;
        };
        self.set_up_windowed(v, [a, b, c], provoking, size, slots)
    }

    /// [`Setup::set_up`] with the vertices' window positions `win` already formed
    /// ([`Windowed::of`]; a mesh's vertices are shared by about six triangles each, so the
    /// draw forms them once per vertex).
    #[inline]
    pub(crate) fn set_up_windowed(
        &mut self,
        v: [&Processed; 3],
        win: [Windowed; 3],
        provoking: &Processed,
        (width, height): (u32, u32),
        slots: u64,
    ) -> bool {
        let mut x = win.map(|w| w.x);
        let mut y = win.map(|w| w.y);
        let mut z = win.map(|w| w.z);
        let mut inv_w = win.map(|w| w.inv_w);
        let mut area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
        if area == 0 {
            return false;
        }
        let front = area > 0;
        // Compared bit for bit, on the attributes before the division by w: eight slots at
        // a time (a compare and a mask), only the groups set up.
        let groups = slot_groups(slots);
        let mut constant = 0u64;
        for g in groups {
            let mut m = 0u8;
            for i in 0..8 {
                let c = 8 * g + i;
                let a = v[0].attrs[c].to_bits();
                m |= u8::from((a == v[1].attrs[c].to_bits()) & (a == v[2].attrs[c].to_bits())) << i;
            }
            constant |= u64::from(m) << (8 * g);
        }
        // Counter-clockwise, so that inside is E >= 0 for all edges: a back face's vertices
        // 1 and 2 trade places.
        let order = if front { [0, 1, 2] } else { [0, 2, 1] };
        if !front {
            x.swap(1, 2);
            y.swap(1, 2);
            z.swap(1, 2);
            inv_w.swap(1, 2);
            area = -area;
        }
        let (Some(&x0), Some(&x1), Some(&y0), Some(&y1)) = (
            x.iter().min(),
            x.iter().max(),
            y.iter().min(),
            y.iter().max(),
        ) else {
            return false;
        };
        let minx = x0.div_euclid(SUBPIXEL).max(0);
        let maxx = x1.div_euclid(SUBPIXEL).min(width as i64 - 1);
        let miny = y0.div_euclid(SUBPIXEL).max(0);
        let maxy = y1.div_euclid(SUBPIXEL).min(height as i64 - 1);
        if minx > maxx || miny > maxy {
            return false;
        }
        for g in groups {
            let r = 8 * g..8 * g + 8;
            let group = &mut self.groups[g];
            for (k, &src) in order.iter().enumerate() {
                let iw = inv_w[k];
                for (a, b) in group.v[k].iter_mut().zip(&v[src].attrs[r.clone()]) {
                    *a = b * iw;
                }
            }
            group.flat.copy_from_slice(&provoking.attrs[r]);
        }
        (self.x, self.y, self.z, self.inv_w) = (x, y, z, inv_w);
        self.constant = constant;
        self.front = front;
        self.bounds = [minx, miny, maxx, maxy];
        self.inv_area = 1.0 / area as f64;
        true
    }

    /// Asks the CPU to fetch what rasterising this triangle reads first (its corners and
    /// bounds, and the attribute slots `used` of its three vertices) while the triangle
    /// before it is being shaded.
    #[inline(always)]
    pub(crate) fn prefetch(&self, used: u64) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let lo = used.trailing_zeros().min(NV as u32 - 1) as usize / 8;
            let hi = (63 - used.leading_zeros().min(63)) as usize / 8;
            let (a, b) = (&self.groups[lo], &self.groups[hi]);
            let lines: [*const i8; 6] = [
                (self as *const Setup).cast(),
                (&self.constant as *const u64).cast(),
                (&a.v[0] as *const [f32; 8]).cast(),
                (&a.v[2] as *const [f32; 8]).cast(),
                (&b.v[0] as *const [f32; 8]).cast(),
                (&b.v[2] as *const [f32; 8]).cast(),
            ];
            for p in lines {
                // SAFETY: prefetching is a hint and never faults; SSE is x86-64's baseline.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(p) };
            }
        }
    }

    /// Interpolates this triangle's attribute slots (those [`Setup::set_up`] set up for
    /// `slots`) affinely in window space (FASTEST): the attributes are taken back from their
    /// division by w, and the weights no longer divide.
    pub(crate) fn make_affine(&mut self, slots: u64) {
        for g in slot_groups(slots) {
            for (a, iw) in self.groups[g].v.iter_mut().zip(self.inv_w) {
                a.iter_mut().for_each(|x| *x /= iw);
            }
        }
        self.inv_w = [1.0; 3];
    }

    /// Makes a back-facing triangle's colours its back colours (two-sided per-vertex
    /// lighting): slots [`BACK_PRIMARY`] and [`BACK_SECONDARY`] replace [`PRIMARY`] and
    /// [`SECONDARY`] at every vertex, the provoking one included.
    pub(crate) fn use_back_colors(&mut self) {
        for (to, from) in [(PRIMARY, BACK_PRIMARY), (SECONDARY, BACK_SECONDARY)] {
            // Four slots from a multiple of four: inside one group.
            for i in 0..4 {
                let (f, t) = ((from + i) / 8, (to + i) / 8);
                let (fi, ti) = ((from + i) % 8, (to + i) % 8);
                for k in 0..3 {
                    self.groups[t].v[k][ti] = self.groups[f].v[k][fi];
                }
                self.groups[t].flat[ti] = self.groups[f].flat[fi];
            }
            let bits = (self.constant >> from) & 0xf;
            self.constant = (self.constant & !(0xf << to)) | (bits << to);
        }
    }

    /// Slot `c` at vertex `k`, divided by w.
    #[inline(always)]
    pub(crate) fn attr(&self, k: usize, c: usize) -> f32 {
        self.groups[c / 8].v[k][c % 8]
    }

    /// Slot `c` at the provoking vertex (flat shading).
    #[inline(always)]
    pub(crate) fn flat(&self, c: usize) -> f32 {
        self.groups[c / 8].flat[c % 8]
    }

    /// Slots `c..c + 4` at the provoking vertex, `c` a multiple of four (a colour).
    #[inline(always)]
    pub(crate) fn flat4(&self, c: usize) -> glam::Vec4 {
        super::vertex::vec4_at(&self.groups[c / 8].flat, c % 8)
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
#[inline(always)]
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

/// Whether a pixel with edge values `e` is covered (top-left rule for centres on an edge):
/// the rule as written, which `Walk::edge_coverage` computes eight lanes at a time.
#[cfg(test)]
pub(crate) fn covered(e: &[i64; 3], tl: &[bool; 3]) -> bool {
    (0..3).all(|k| e[k] > 0 || (e[k] == 0 && tl[k]))
}

/// The rows `y0..y1` of the framebuffer that one task owns.
pub(crate) struct Band<'a> {
    /// First row.
    pub y0: i64,
    /// One past the last row.
    pub y1: i64,
    /// Pixels per row.
    pub w: usize,
    /// The band's colour pixels, row by row.
    pub color: &'a mut [[u8; 4]],
    /// The band's float colours when the colour buffer is RGBA32F (else empty).
    pub hdr: &'a mut [[f32; 4]],
    /// The band's depths.
    pub depth: &'a mut [f32],
}

impl Band<'_> {
    /// The same rows, borrowed for one triangle.
    #[inline(always)]
    fn reborrow(&mut self) -> Band<'_> {
        Band {
            y0: self.y0,
            y1: self.y1,
            w: self.w,
            color: &mut *self.color,
            hdr: &mut *self.hdr,
            depth: &mut *self.depth,
        }
    }
}

/// Rasterises and shades triangles `tris` over one band, in order, compiled for AVX2 and FMA
/// where the CPU has them (the same operations either way: Rust never fuses a multiply and an
/// add on its own, so the pixels are identical).
pub(crate) fn rasterize(
    state: &DrawState<'_>,
    plan: &Plan,
    tris: &[&Setup],
    band: Band<'_>,
    block: &mut Block,
) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::simd() {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { rasterize_avx2(state, plan, tris, band, block) };
        return;
    }
    rasterize_list::<PlainFront>(state, plan, tris, band, block)
}

/// [`rasterize_list`] compiled for AVX2 and FMA.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn rasterize_avx2(
    state: &DrawState<'_>,
    plan: &Plan,
    tris: &[&Setup],
    band: Band<'_>,
    block: &mut Block,
) {
    rasterize_list::<Avx2Front>(state, plan, tris, band, block)
}

/// The triangles `tris` over one band, in order, in one call: a mesh's small triangles cover
/// a block or two each, and a call per triangle (the entry's prologue, its spills, the
/// draw's state read back) was a noticeable part of their cost.
#[inline(always)]
fn rasterize_list<F: Front>(
    state: &DrawState<'_>,
    plan: &Plan,
    tris: &[&Setup],
    mut band: Band<'_>,
    block: &mut Block,
) {
    for (j, &t) in tris.iter().enumerate() {
        if let Some(n) = tris.get(j + 1) {
            n.prefetch(plan.used);
        }
        rasterize_band::<F>(state, plan, t, band.reborrow(), block);
    }
}

/// The fewest blocks in a quad row for which the walk finds the row's interior blocks as an
/// interval ([`Walk::interior_span`]) rather than testing each block for being interior.
const LONG_ROW: i64 = 4;

/// What a triangle's traversal of one band keeps fixed: the pixel rectangle it may cover
/// there, the top-left rule's edges and each lane's edge offsets.
struct Walk {
    /// Inclusive pixel rectangle: the triangle's bounds within the band and the scissor box.
    x: (i64, i64),
    y: (i64, i64),
    /// Which edges are top or left edges.
    tl: [bool; 3],
    /// Each edge's change per pixel step in x.
    sx: [i64; 3],
    /// Each lane's edge offsets from its block's corner ([`lane_offsets`]).
    off: [[i64; LANES]; 3],
    /// `off` as `f64` (exact: the offsets are integers far below 2^53), converted once per
    /// triangle and band rather than once per block (AVX2 has no i64 -> f64 conversion).
    off_f: [[f64; LANES]; 3],
    /// Each edge's smallest offset over the block's lanes: a block whose corner value plus
    /// that is positive for all three edges is inside whole (no tie to break).
    off_min: [i64; 3],
    /// Whether every edge value the walk reads (at the pixels of its rectangle and of the
    /// blocks that overlap it) is below 2^30 in magnitude: then coverage and the lanes' edge
    /// values are computed in `i32` ([`Walk::off32`]): four lanes to one SSE2 compare
    /// ([`gt_mask`]), and a conversion to `f64` that AVX2 has (it has none from `i64`,
    /// whose compares LLVM had left one lane at a time). Every triangle up to
    /// about a hundred pixels across (the small triangles of tessellated meshes, whose
    /// coverage is mostly partial blocks) is small; the values are the same either way.
    small: bool,
    /// `off` as `i32`, for a small walk.
    off32: [[i32; LANES]; 3],
}

/// [`lane_offsets`] in `i32`, for a triangle whose steps fit (a small walk's).
#[inline(always)]
fn lane_offsets32(t: &Setup) -> [[i32; LANES]; 3] {
    let (sx, sy) = (t.step_x(), t.step_y());
    let mut off = [[0i32; LANES]; 3];
    for k in 0..3 {
        let (a, b) = (sx[k] as i32, sy[k] as i32);
        for i in 0..LANES {
            off[k][i] = a * LANE_DX32[0][i] + b * LANE_DY32[0][i];
        }
    }
    off
}

/// An inclusive pixel rectangle: `((x0, x1), (y0, y1))`.
type Rect = ((i64, i64), (i64, i64));

/// [`LANE_DX`] as `i32`, and negated.
const LANE_DX32: [[i32; LANES]; 2] = [[0, 1, 0, 1, 2, 3, 2, 3], [0, -1, 0, -1, -2, -3, -2, -3]];
/// [`LANE_DY`] as `i32`, and negated.
const LANE_DY32: [[i32; LANES]; 2] = [[0, 0, 1, 1, 0, 0, 1, 1], [0, 0, -1, -1, 0, 0, -1, -1]];

/// The lanes (bit `i` for lane `i`) where `a[i] > thr`. Two SSE2 compares and their sign
/// masks on x86-64 (SSE2 is part of its baseline): LLVM compiles the plain loop, which the
/// other targets run, into a compare and a shift per lane.
#[inline(always)]
fn gt_mask(a: &[i32; LANES], thr: i32) -> u8 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: two unaligned 16-byte loads of the eight lanes; SSE2 is part of x86-64.
        unsafe {
            let t = _mm_set1_epi32(thr);
            let p = a.as_ptr() as *const __m128i;
            let lo = _mm_cmpgt_epi32(_mm_loadu_si128(p), t);
            let hi = _mm_cmpgt_epi32(_mm_loadu_si128(p.add(1)), t);
            (_mm_movemask_ps(_mm_castsi128_ps(lo)) | _mm_movemask_ps(_mm_castsi128_ps(hi)) << 4)
                as u8
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut m = 0u8;
        for i in 0..LANES {
            m |= u8::from(a[i] > thr) << i;
        }
        m
    }
}

impl Walk {
    /// The pixel rectangle of `t` in rows `y0..y1` inside the scissor box (x, y inclusive),
    /// or `None` if nothing of it is there.
    #[inline(always)]
    fn rect(state: &DrawState<'_>, t: &Setup, y0: i64, y1: i64) -> Option<Rect> {
        let (mut xa, mut ya, mut xb, mut yb) = (
            t.bounds[0],
            t.bounds[1].max(y0),
            t.bounds[2],
            t.bounds[3].min(y1 - 1),
        );
        if let Some([sx, sy, sw, sh]) = state.scissor {
            xa = xa.max(sx as i64);
            ya = ya.max(sy as i64);
            xb = xb.min(sx as i64 + sw as i64 - 1);
            yb = yb.min(sy as i64 + sh as i64 - 1);
        }
        (xa <= xb && ya <= yb).then_some(((xa, xb), (ya, yb)))
    }

    /// The traversal of `t` over the rectangle `r` ([`Walk::rect`]). (Built in place, not
    /// returned in an `Option`: moving it out of one copied its half kilobyte per triangle.)
    #[inline(always)]
    fn new(t: &Setup, ((xa, xb), (ya, yb)): Rect) -> Walk {
        let off = lane_offsets(t);
        // The pixels the blocks reach (x from xa & !1 to xb + 3, y from ya & !1 to yb + 1)
        // are within 4 pixels of the corners' extents (w, h in subpixels), so an edge
        // function `dx (py - ya) - dy (px - xa)` there is at most `2 (w + 4S)(h + 4S)`.
        let ext = |c: &[i64; 3]| c.iter().max().unwrap_or(&0) - c.iter().min().unwrap_or(&0);
        let pad = 4 * SUBPIXEL;
        let small = (ext(&t.x) + pad).saturating_mul(ext(&t.y) + pad) < 1 << 29;
        Walk {
            x: (xa, xb),
            y: (ya, yb),
            tl: [t.top_left(0), t.top_left(1), t.top_left(2)],
            sx: t.step_x(),
            off,
            off_f: if small {
                [[0.0; LANES]; 3]
            } else {
                off.map(|o| o.map(|v| v as f64))
            },
            off_min: std::array::from_fn(|k| off[k].iter().copied().fold(0, i64::min)),
            small,
            off32: if small {
                lane_offsets32(t)
            } else {
                [[0; LANES]; 3]
            },
        }
    }

    /// Whether the block at pixel `(qx, qy)` whose corner has edge values `corner` lies
    /// inside the triangle and the rectangle whole: every lane covered, no tie to break.
    #[inline(always)]
    fn interior(&self, corner: &[i64; 3], qx: i64, qy: i64) -> bool {
        let ((xa, xb), (ya, yb)) = (self.x, self.y);
        (0..3).all(|k| corner[k] + self.off_min[k] > 0)
            && qx >= xa
            && qx + 3 <= xb
            && qy >= ya
            && qy < yb
    }

    /// The covered lanes (bit `i` for lane `i`) of the block at pixel `(qx, qy)` whose corner
    /// has edge values `corner`: all eight for an interior block ([`Walk::interior`]), else
    /// each lane's pixel tested by the top-left rule ([`Walk::edge_coverage`]).
    #[inline(always)]
    fn coverage(&self, corner: &[i64; 3], qx: i64, qy: i64) -> u8 {
        if self.interior(corner, qx, qy) {
            0xff
        } else {
            self.edge_coverage(corner, qx, qy)
        }
    }

    /// The quads `n` of the quad row at `qy` (counted from the quad at `qx0`, whose edge
    /// values are `e_row`) whose blocks are interior ([`Walk::interior`]), as an inclusive
    /// interval, empty when its first exceeds its last: block `n`'s corner value of edge `k`,
    /// `e_row[k] + 2 n sx[k]`, is linear in `n`, so each condition is a bound on `n` (exact
    /// integer bounds, as in [`quad_span`]). The walk tests two integers per block instead of
    /// three edges and four sides, where a row has enough blocks to pay for the divisions.
    #[inline(always)]
    fn interior_span(&self, e_row: &[i64; 3], qx0: i64, qy: i64) -> (i64, i64) {
        let ((xa, xb), (ya, yb)) = (self.x, self.y);
        if qy < ya || qy >= yb {
            return (1, 0);
        }
        // qx0 + 2n >= xa and qx0 + 2n + 3 <= xb.
        let (mut lo, mut hi) = (-(qx0 - xa).div_euclid(2), (xb - 3 - qx0).div_euclid(2));
        for k in 0..3 {
            // m + step n > 0, solved for n.
            let (m, step) = (e_row[k] + self.off_min[k], 2 * self.sx[k]);
            match step.signum() {
                1 => lo = lo.max((-m).div_euclid(step) + 1),
                -1 => hi = hi.min(-(-m).div_euclid(-step) - 1),
                _ if m <= 0 => return (1, 0),
                _ => {}
            }
        }
        (lo, hi)
    }

    /// The covered lanes of a block that need not be interior: each lane's pixel tested by
    /// the top-left rule and the rectangle.
    #[inline(always)]
    fn edge_coverage(&self, corner: &[i64; 3], qx: i64, qy: i64) -> u8 {
        let ((xa, xb), (ya, yb)) = (self.x, self.y);
        // `covered` and the rectangle test for the eight lanes, one edge (or axis) at a time
        // as plain compares over the lanes, which vectorise: `e > 0 || (e == 0 && tl)` is
        // `e > -tl` for integers, i.e. `off > -tl - corner`.
        let mut bits = 0xffu8;
        for k in 0..3 {
            let thr = -(self.tl[k] as i64) - corner[k];
            if self.small {
                bits &= gt_mask(&self.off32[k], thr as i32);
            } else {
                let mut m = 0u8;
                for i in 0..LANES {
                    m |= u8::from(self.off[k][i] > thr) << i;
                }
                bits &= m;
            }
        }
        // The rectangle lies in the framebuffer (at most `MAX_SIZE` a side), so its bounds
        // relative to the block are small: `x0 <= dx <= x1` is `dx > x0 - 1` and
        // `-dx > -x1 - 1`.
        let (x0, x1, y0, y1) = (
            (xa - qx) as i32,
            (xb - qx) as i32,
            (ya - qy) as i32,
            (yb - qy) as i32,
        );
        bits & gt_mask(&LANE_DX32[0], x0 - 1)
            & gt_mask(&LANE_DX32[1], -x1 - 1)
            & gt_mask(&LANE_DY32[0], y0 - 1)
            & gt_mask(&LANE_DY32[1], -y1 - 1)
    }

    /// Each lane's edge values as `f64`, for the barycentrics. A quad with no covered pixel
    /// borrows the other quad's lanes, so that all eight lanes lie on the surface (and usually
    /// share their mipmap levels).
    #[inline(always)]
    fn lane_edges(&self, corner: &[i64; 3], bits: u8) -> [[f64; LANES]; 3] {
        // Lane i takes the offsets of lane `from + (i & keep)`: its own (0, 7), or the same
        // lane of the covered quad (0, 3 or 4, 3). A plain loop over offsets converted once
        // per triangle and band: `array::from_fn`'s closures are left out of line when the
        // function around them grows.
        let (from, keep) = match (bits & 0x0f, bits & 0xf0) {
            (0, _) => (4, 3),
            (_, 0) => (0, 3),
            _ => (0, 7),
        };
        let mut e = [[0f64; LANES]; 3];
        if self.small {
            // Each choice with its indices known: an add, a shuffle and a convert.
            for k in 0..3 {
                let (c, o) = (corner[k] as i32, &self.off32[k]);
                match keep {
                    7 => (0..LANES).for_each(|i| e[k][i] = (c + o[i]) as f64),
                    _ if from == 0 => (0..LANES).for_each(|i| e[k][i] = (c + o[i & 3]) as f64),
                    _ => (0..LANES).for_each(|i| e[k][i] = (c + o[4 + (i & 3)]) as f64),
                }
            }
            return e;
        }
        for k in 0..3 {
            let (c, o) = (corner[k] as f64, &self.off_f[k]);
            match keep {
                7 => (0..LANES).for_each(|i| e[k][i] = c + o[i]),
                _ if from == 0 => (0..LANES).for_each(|i| e[k][i] = c + o[i & 3]),
                _ => (0..LANES).for_each(|i| e[k][i] = c + o[4 + (i & 3)]),
            }
        }
        e
    }
}

/// How a block's lanes get their barycentrics from the walk ([`Walk::lane_edges`], then
/// [`bary8`]): as plain loops, or with AVX2 intrinsics inside [`rasterize_avx2`], the same
/// operations in the same order (so the same bits). Written out because LLVM, left to
/// vectorise the plain loops inside the whole rasteriser, built the lanes' edge values one
/// scalar add at a time and reassembled them with blends and shuffles (a tenth of an
/// untextured block's instructions).
trait Front {
    /// The colour and depth writes of this form.
    type Writes: output::Writes;
    /// The lookups this form compiles into itself.
    type Inline: fragment::Inline8;

    /// The barycentrics of the block with corner edge values `corner` and covered lanes
    /// `bits`.
    fn bary(walk: &Walk, t: &Setup, corner: &[i64; 3], bits: u8) -> Bary;

    /// The lanes of block `b` whose depth passes `f` ([`output::depth_mask`]).
    #[inline(always)]
    fn depth_mask(f: CompareFunc, b: &Block, depth: &[f32]) -> u8 {
        output::depth_mask(f, b, depth)
    }
}

/// [`Front`] by the plain loops.
struct PlainFront;

impl Front for PlainFront {
    type Writes = output::PlainWrites;
    type Inline = fragment::PlainInline;

    #[inline(always)]
    fn bary(walk: &Walk, t: &Setup, corner: &[i64; 3], bits: u8) -> Bary {
        bary8(t, &walk.lane_edges(corner, bits))
    }
}

/// [`Front`] by AVX2 intrinsics: only instantiated in [`rasterize_avx2`], so only run where
/// the CPU has AVX2.
#[cfg(target_arch = "x86_64")]
struct Avx2Front;

#[cfg(target_arch = "x86_64")]
impl Front for Avx2Front {
    type Writes = output::Avx2Writes;
    type Inline = fragment::Avx2Inline;

    #[inline(always)]
    fn bary(walk: &Walk, t: &Setup, corner: &[i64; 3], bits: u8) -> Bary {
        use std::arch::x86_64::*;
        // Which lanes' offsets the eight lanes take, as in `Walk::lane_edges`: their own, or
        // the covered quad's four twice.
        let pick = match (bits & 0x0f, bits & 0xf0) {
            (0, _) => 2,
            (_, 0) => 1,
            _ => 0,
        };
        // SAFETY: `Avx2Front` is only used inside `rasterize_avx2`, which runs only where the
        // CPU has AVX2 and FMA; the loads read whole arrays of eight.
        unsafe {
            let inv_area = _mm256_set1_pd(t.inv_area);
            let mut l = [_mm256_setzero_ps(); 3];
            for (k, lk) in l.iter_mut().enumerate() {
                // The lane's edge value `e` (exact in f64), then `(e * inv_area) as f32`.
                let (lo, hi) = if walk.small {
                    let o = _mm256_loadu_si256(walk.off32[k].as_ptr().cast());
                    let o = match pick {
                        0 => o,
                        1 => _mm256_permute2x128_si256::<0x00>(o, o),
                        _ => _mm256_permute2x128_si256::<0x11>(o, o),
                    };
                    let e = _mm256_add_epi32(o, _mm256_set1_epi32(corner[k] as i32));
                    (
                        _mm256_cvtepi32_pd(_mm256_castsi256_si128(e)),
                        _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(e)),
                    )
                } else {
                    let f = walk.off_f[k].as_ptr();
                    let (a, b) = (_mm256_loadu_pd(f), _mm256_loadu_pd(f.add(4)));
                    let (a, b) = match pick {
                        0 => (a, b),
                        1 => (a, a),
                        _ => (b, b),
                    };
                    let c = _mm256_set1_pd(corner[k] as f64);
                    (_mm256_add_pd(c, a), _mm256_add_pd(c, b))
                };
                *lk = _mm256_set_m128(
                    _mm256_cvtpd_ps(_mm256_mul_pd(hi, inv_area)),
                    _mm256_cvtpd_ps(_mm256_mul_pd(lo, inv_area)),
                );
            }
            let sum = |w: &[f32; 3]| {
                let p = _mm256_add_ps(
                    _mm256_mul_ps(l[0], _mm256_set1_ps(w[0])),
                    _mm256_mul_ps(l[1], _mm256_set1_ps(w[1])),
                );
                _mm256_add_ps(p, _mm256_mul_ps(l[2], _mm256_set1_ps(w[2])))
            };
            let r = _mm256_div_ps(_mm256_set1_ps(1.0), sum(&t.inv_w));
            // f32::clamp(0, 1): NaN stays NaN, as `max(0, x)` then `min(1, x)` with x second.
            let z = _mm256_min_ps(
                _mm256_set1_ps(1.0),
                _mm256_max_ps(_mm256_setzero_ps(), sum(&t.z)),
            );
            let mut b = Bary {
                l: [[0.0; LANES]; 3],
                r: [0.0; LANES],
                z: [0.0; LANES],
            };
            for k in 0..3 {
                _mm256_storeu_ps(b.l[k].as_mut_ptr(), l[k]);
            }
            _mm256_storeu_ps(b.r.as_mut_ptr(), r);
            _mm256_storeu_ps(b.z.as_mut_ptr(), z);
            b
        }
    }

    #[inline(always)]
    fn depth_mask(f: CompareFunc, b: &Block, depth: &[f32]) -> u8 {
        use std::arch::x86_64::*;
        let [k0, k1] = b.rows;
        // SAFETY: as in `bary`; the loads read whole arrays of eight, or the four depths
        // from each row start, inside `depth` by the test.
        unsafe {
            // The block's depths in lane order from its two rows of four (lanes 0, 1, 4, 5
            // on the top row, 2, 3, 6, 7 below), two loads and two shuffles; `lanes_of`'s
            // eight stores read back by one load waited on store forwarding.
            let d = if b.rows_inside(depth.len()) {
                let (t, u) = (
                    _mm_loadu_ps(depth.as_ptr().add(k0)),
                    _mm_loadu_ps(depth.as_ptr().add(k1)),
                );
                _mm256_set_m128(_mm_movehl_ps(u, t), _mm_movelh_ps(t, u))
            } else {
                _mm256_loadu_ps(output::lanes_of(depth, b).as_ptr())
            };
            let z = _mm256_loadu_ps(b.z.as_ptr());
            // Rust's comparisons: ordered and quiet, but `!=`, which NaN passes.
            let m = match f {
                CompareFunc::Never => return 0,
                CompareFunc::Always => return 0xff,
                CompareFunc::Less => _mm256_cmp_ps::<_CMP_LT_OQ>(z, d),
                CompareFunc::Equal => _mm256_cmp_ps::<_CMP_EQ_OQ>(z, d),
                CompareFunc::LEqual => _mm256_cmp_ps::<_CMP_LE_OQ>(z, d),
                CompareFunc::Greater => _mm256_cmp_ps::<_CMP_GT_OQ>(z, d),
                CompareFunc::NotEqual => _mm256_cmp_ps::<_CMP_NEQ_UQ>(z, d),
                CompareFunc::GEqual => _mm256_cmp_ps::<_CMP_GE_OQ>(z, d),
            };
            _mm256_movemask_ps(m) as u8
        }
    }
}

/// Visits the quads of `t` inside the band two at a time (eight lanes), row of quads by row
/// of quads, and shades each block that has a covered pixel.
#[inline(always)]
fn rasterize_band<F: Front>(
    state: &DrawState<'_>,
    plan: &Plan,
    t: &Setup,
    band: Band<'_>,
    blk: &mut Block,
) {
    let Some(rect) = Walk::rect(state, t, band.y0, band.y1) else {
        return;
    };
    let walk = Walk::new(t, rect);
    let Band {
        y0,
        w,
        color,
        hdr,
        depth,
        ..
    } = band;
    if plan.direct.is_none() {
        // The slots constant over the triangle (a colour, q = 1, r = 0) are written once for
        // all its blocks; each block interpolates only the others (`shade`).
        let mut m = plan.used & t.constant;
        while m != 0 {
            let c = m.trailing_zeros() as usize;
            m &= m - 1;
            blk.a[c] = [t.flat(c); LANES];
        }
    }
    let ((xa, xb), (ya, yb)) = (walk.x, walk.y);
    // Each edge's change from one block to the next in a row (four pixels).
    let step: [i64; 3] = std::array::from_fn(|k| 4 * walk.sx[k]);
    let mut qy = ya & !1;
    while qy <= yb {
        let qx0 = xa & !1;
        let e_row = edges_at(t, qx0, qy);
        if let Some((n0, n1)) = quad_span(t, &e_row, qx0, xb) {
            // A long row's interior blocks are its span; the blocks outside it need only the
            // per-lane test. Rows of a few blocks (small triangles) test each block for being
            // interior instead: the span's divisions would cost them more than they save.
            let long = n1 - n0 >= 2 * LONG_ROW;
            let (i0, i1) = if long {
                walk.interior_span(&e_row, qx0, qy)
            } else {
                (1, 0)
            };
            // Block n's corner, `e_row + 2 n sx`, stepped by a block (two quads) at a time.
            // (A plain loop: `step_by` over an inclusive range cost ~20 instructions a block.)
            let mut corner: [i64; 3] = std::array::from_fn(|k| e_row[k] + 2 * n0 * walk.sx[k]);
            let mut n = n0;
            while n <= n1 {
                let qx = qx0 + 2 * n;
                let bits = if i0 <= n && n <= i1 {
                    0xff
                } else if long {
                    walk.edge_coverage(&corner, qx, qy)
                } else {
                    walk.coverage(&corner, qx, qy)
                };
                if bits != 0 {
                    let bary = F::bary(&walk, t, &corner, bits);
                    blk.z = bary.z;
                    let k0 = (qy - y0) as usize * w + qx as usize;
                    blk.rows = [k0, k0 + w];
                    shade::<F>(state, plan, t, &bary, bits, blk, color, hdr, depth);
                }
                n += 2;
                for k in 0..3 {
                    corner[k] += step[k];
                }
            }
        }
        qy += 2;
    }
}

/// The fragment stages of one block with covered lanes `bits`: the early depth test where
/// nothing before it can discard a fragment, then shading and the per-fragment operations
/// (the direct REPLACE path, or interpolation of the plan's slots and the general shader).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn shade<F: Front>(
    state: &DrawState<'_>,
    plan: &Plan,
    t: &Setup,
    bary: &Bary,
    mut bits: u8,
    blk: &mut Block,
    color: &mut [[u8; 4]],
    hdr: &mut [[f32; 4]],
    depth: &mut [f32],
) {
    let early_depth = state.alpha_test.is_none();
    if early_depth {
        if let Some(f) = state.depth_test {
            bits &= F::depth_mask(f, blk, depth);
            if bits == 0 {
                return;
            }
        }
    }
    if let Some(direct) = plan.direct {
        // Plan::direct excludes the alpha test, so depth was tested above.
        debug_assert!(early_depth);
        let third = match direct {
            Direct::Planar(_) | Direct::Fused(_) => TEX + 3,
            Direct::Cube(_) => TEX + 2,
        };
        let st = (
            slot8(t, bary, TEX),
            slot8(t, bary, TEX + 1),
            slot8(t, bary, third),
        );
        fragment::shade_direct::<F::Writes, F::Inline>(state, direct, st, blk, bits, color, depth);
        return;
    }
    interpolate8(t, bary, plan.used & !t.constant, &mut blk.a);
    let flat = (state.shading == Shading::Flat).then_some(t);
    fragment::shade_block::<F::Writes>(
        state,
        plan,
        flat,
        t.front,
        blk,
        bits,
        color,
        hdr,
        depth,
        early_depth,
    );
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
        Setup::new(
            [&v[0], &v[1], &v[2]],
            &v[2],
            &Viewport::full(w, h),
            (w, h),
            NV,
        )
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_depth_mask_is_each_lanes_comparison() {
        // The AVX2 front's two rows of four inside a band, its plain loops at the band's end.
        if crate::cpu::simd() {
            output::tests::depth_cases(|f, b, depth, want| {
                assert_eq!(Avx2Front::depth_mask(f, b, depth), want, "{f:?}");
            });
        }
    }

    #[test]
    fn snapping_rounds_half_away_from_zero_as_f64_round() {
        let mut next = crate::sampler::xorshift(0x0dd5_eed5);
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            0.49999999999999994,
            -2.5000001,
        ];
        xs.extend([
            4503599627370495.5,
            4503599627370497.0,
            1e300,
            -1e300,
            f64::NAN,
        ]);
        for _ in 0..100_000 {
            let v = (next() as i32) as f64 / 256.0 + (next() % 3) as f64 * 0.5;
            xs.push(v);
        }
        for x in xs {
            assert_eq!(round_i64(x), x.round() as i64, "{x}");
        }
    }

    #[test]
    fn set_up_writes_only_the_groups_of_eight_holding_a_slot_asked_for() {
        // Slots 2 and 37 asked for: groups 0..8 and 32..40 are divided by w (and the
        // provoking vertex's copied, constancy tested); every other slot keeps what the
        // setup held, and carries no constant bit. Slot 5 and 33 are constant, slot 12 is
        // too but outside the groups.
        let (w, h) = (64u32, 64u32);
        let win = [(4.0f32, 4.0f32), (60.0, 8.0), (20.0, 58.0)];
        let ws = [1.0f32, 2.0, 4.0];
        let v: [Processed; 3] = std::array::from_fn(|k| {
            let (x, y) = win[k];
            let ndc = Vec4::new(x / w as f32 * 2.0 - 1.0, y / h as f32 * 2.0 - 1.0, 0.0, 1.0);
            let attrs = std::array::from_fn(|c| match c {
                5 | 12 | 33 => 0.25,
                _ => (c * 3 + k) as f32 * 0.125,
            });
            Processed {
                clip: ndc * ws[k],
                attrs,
            }
        });
        let mut t = Setup::ZERO;
        t.groups = [SlotGroup {
            v: [[-7.0; 8]; 3],
            flat: [-7.0; 8],
        }; NV / 8];
        let asked = 1u64 << 2 | 1 << 37;
        let vp = Viewport::full(w, h);
        assert!(t.set_up([&v[0], &v[1], &v[2]], &v[2], &vp, (w, h), asked));
        let set_up = |c: usize| c < 8 || (32..40).contains(&c);
        for c in 0..NV {
            for k in 0..3 {
                let want = if set_up(c) {
                    v[k].attrs[c] * (1.0 / ws[k])
                } else {
                    -7.0
                };
                assert_eq!(t.attr(k, c), want, "slot {c} vertex {k}");
            }
            let flat = if set_up(c) { v[2].attrs[c] } else { -7.0 };
            assert_eq!(t.flat(c), flat, "slot {c}");
        }
        assert_eq!(t.constant, 1 << 5 | 1 << 33);
        // Taken back to affine: the same groups multiplied by w again, the others untouched.
        t.make_affine(asked);
        for c in 0..NV {
            for k in 0..3 {
                let want = if set_up(c) {
                    v[k].attrs[c] * (1.0 / ws[k]) / (1.0 / ws[k])
                } else {
                    -7.0
                };
                assert_eq!(t.attr(k, c), want, "affine slot {c} vertex {k}");
            }
        }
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
        let t = Setup::new(
            [&v[0], &v[1], &v[2]],
            &v[2],
            &Viewport::full(w, h),
            (w, h),
            NV,
        )
        .unwrap();
        assert_eq!(t.constant & 0b111, 0b101);
        // One block of eight pixel centres inside the triangle.
        let px: [(i64, i64); LANES] = std::array::from_fn(|i| (20 + LANE_DX[i], 20 + LANE_DY[i]));
        let e: [[f64; LANES]; 3] = std::array::from_fn(|k| {
            std::array::from_fn(|i| {
                let (x, y) = px[i];
                t.edge(k, x * SUBPIXEL + SUBPIXEL / 2, y * SUBPIXEL + SUBPIXEL / 2) as f64
            })
        });
        let bary = bary8(&t, &e);
        let mut out = [[0.0; LANES]; NV];
        for (c, o) in out.iter_mut().enumerate().take(3) {
            *o = slot8(&t, &bary, c);
        }
        // The general path interpolates only the varying slots: the same numbers.
        let mut varying = [[0.0; LANES]; NV];
        interpolate8(&t, &bary, 0b111 & !t.constant, &mut varying);
        assert_eq!(varying[1], out[1]);
        assert_eq!(out[0], [0.3; LANES]);
        assert_eq!(out[2], [1.0; LANES]);
        for i in 0..LANES {
            // Eq. 14.9 in f64, with the setup's (possibly reordered) vertices.
            let l: [f64; 3] = std::array::from_fn(|k| e[k][i] * t.inv_area);
            let num: f64 = (0..3).map(|k| l[k] * t.attr(k, 1) as f64).sum();
            let den: f64 = (0..3).map(|k| l[k] * t.inv_w[k] as f64).sum();
            assert!((out[1][i] as f64 - num / den).abs() < 1e-6, "lane {i}");
        }
    }

    /// A linear congruential stream of `f32` in `[0, m)` for seed `seed`.
    fn uniform(mut seed: u32) -> impl FnMut(f32) -> f32 {
        move |m| {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 * m
        }
    }

    #[test]
    fn quad_spans_hold_every_covered_quad_and_blocks_match_pixels() {
        // Triangles of every orientation and slope, thin slivers and ones with horizontal and
        // vertical edges: each covered pixel's quad lies in its row's span, and the lane
        // offsets give each lane the edge values of its own pixel.
        let (w, h) = (64u32, 48u32);
        let mut rnd = uniform(12345);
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

    #[test]
    fn small_and_wide_walks_cover_by_the_top_left_rule() {
        // Random triangles, a few pixels to thousands across: each block's coverage (i32
        // lanes for a small walk, i64 for a wide one) is the per-pixel rule inside the
        // rectangle, and each lane's edge values as f64 are its pixel's. Both kinds occur.
        let (w, h) = (3000u32, 2000u32);
        let mut rnd = uniform(777);
        let (mut kinds, mut ties, mut interiors) = ([0usize; 2], 0, 0);
        for n in 0..800 {
            let size = [6.0, 40.0, 130.0, 2500.0][n % 4];
            let (cx, cy) = (rnd(w as f32), rnd(h as f32));
            // Every other triangle has its corners on pixel centres, so that its edges pass
            // through pixel centres (the top-left rule's ties).
            let snap = |v: f32| if n % 8 < 4 { v } else { v.floor() + 0.5 };
            let p: [(f32, f32); 3] = std::array::from_fn(|_| {
                let (x, y) = (cx + rnd(size) - size / 2.0, cy + rnd(size) - size / 2.0);
                (snap(x), snap(y))
            });
            let Some(mut t) = setup(p, w, h) else {
                continue;
            };
            // Depths and perspective factors for the barycentrics' r and z.
            t.inv_w = std::array::from_fn(|_| 0.05 + rnd(3.0));
            // (Depths of -0.0 make -0.0 sums inside the triangle, where clamp keeps the sign.)
            t.z = std::array::from_fn(|_| if n % 5 == 0 { -0.0 } else { rnd(1.4) - 0.2 });
            let tl = [t.top_left(0), t.top_left(1), t.top_left(2)];
            // A band of 64 rows through the middle of the triangle, as the binning gives.
            let y0 = ((t.bounds[1] + t.bounds[3]) / 2) & !63;
            let Some(rect) = Walk::rect(&DrawState::new(w, h), &t, y0, y0 + 64) else {
                continue;
            };
            let walk = Walk::new(&t, rect);
            kinds[usize::from(walk.small)] += 1;
            let ((xa, xb), (ya, yb)) = rect;
            // Every block of the rectangle's columns (large triangles: a stretch of them), at
            // every quad (so at odd quad indices too).
            for qy in (ya & !1..=yb).step_by(2) {
                for qx in ((xa & !1)..=xb.min((xa & !1) + 200)).step_by(2) {
                    let corner = edges_at(&t, qx, qy);
                    let bits = walk.coverage(&corner, qx, qy);
                    // The row's interior span holds exactly the interior blocks.
                    let qx0 = xa & !1;
                    let (i0, i1) = walk.interior_span(&edges_at(&t, qx0, qy), qx0, qy);
                    let n = (qx - qx0) / 2;
                    assert_eq!(
                        (i0..=i1).contains(&n),
                        walk.interior(&corner, qx, qy),
                        "{p:?} block ({qx}, {qy})"
                    );
                    interiors += usize::from(walk.interior(&corner, qx, qy));
                    let e = walk.lane_edges(&corner, bits);
                    // The AVX2 front gives the plain loops' barycentrics bit for bit, with
                    // either quad empty too.
                    #[cfg(target_arch = "x86_64")]
                    for b in [bits, bits & 0x0f, bits & 0xf0] {
                        if b == 0 || !crate::cpu::simd() {
                            continue;
                        }
                        let (x, y) = (
                            PlainFront::bary(&walk, &t, &corner, b),
                            Avx2Front::bary(&walk, &t, &corner, b),
                        );
                        let bits_of = |v: &Bary| {
                            let mut a = v.l.concat();
                            a.extend(v.r.iter().chain(&v.z));
                            a.iter().map(|f| f.to_bits()).collect::<Vec<_>>()
                        };
                        assert_eq!(bits_of(&x), bits_of(&y), "{p:?} block ({qx}, {qy}) {b:#x}");
                    }
                    for i in 0..LANES {
                        let (px, py) = (qx + LANE_DX[i], qy + LANE_DY[i]);
                        let inside = px >= xa && px <= xb && py >= ya && py <= yb;
                        let want = inside && covered(&edges_at(&t, px, py), &tl);
                        assert_eq!(bits >> i & 1 == 1, want, "{p:?} ({px}, {py})");
                        ties += usize::from(edges_at(&t, px, py).contains(&0));
                        // A lane of a quad with nothing covered takes the other quad's.
                        let j = match (bits & 0x0f, bits & 0xf0) {
                            (0, _) => 4 + (i & 3),
                            (_, 0) => i & 3,
                            _ => i,
                        };
                        let pe = edges_at(&t, qx + LANE_DX[j], qy + LANE_DY[j]);
                        for k in 0..3 {
                            assert_eq!(e[k][i], pe[k] as f64, "{p:?} ({px}, {py}) edge {k}");
                        }
                    }
                }
            }
        }
        assert!(
            kinds[0] > 20 && kinds[1] > 20,
            "wide and small walks: {kinds:?}"
        );
        assert!(ties > 100, "{ties} pixel centres on an edge");
        assert!(interiors > 1000, "{interiors} interior blocks");
    }
}
