//! Interpolation (GL 4.6 section 14.6.1): a block's barycentrics from its edge values, and
//! its attributes, perspective-correct (eq. 14.9), with window depth linear in window space
//! (eq. 14.10).

use super::raster::{Setup, LANES, LANE_DX, LANE_DY};
use super::state::MAX_UNITS;
use super::texenv::{Rgba, F8};
use super::vertex::NV;
use glam::Vec3;

/// A block of eight lanes, interpolated and ready to shade.
pub(crate) struct Block {
    /// The band indices of the block's first pixel on each of its two rows (the second one
    /// band row after the first): each lane's pixel is its row's plus its column offset
    /// ([`Block::k`]).
    pub rows: [usize; 2],
    /// Window depth.
    pub z: [f32; LANES],
    /// Attribute slots (see [`super::vertex`]), lane by lane. Only [`super::fragment::Plan::used`] are
    /// interpolated; the others stay zero, which is what they hold at every vertex of such a
    /// draw (the secondary colour without a separate specular colour, say).
    pub a: [[f32; LANES]; NV],
    /// Each texture unit's texels, written in place by its lookup (the shader's scratch,
    /// kept here so that it is neither zeroed nor copied per block; a lane the lookup skips
    /// keeps an earlier block's value and is never written out).
    pub units: [Rgba<F8>; MAX_UNITS],
}

impl Default for Block {
    fn default() -> Self {
        Block {
            rows: [0; 2],
            z: [0.0; LANES],
            a: [[0.0; LANES]; NV],
            units: [Rgba::splat_f8(0.0); MAX_UNITS],
        }
    }
}

impl Block {
    /// Lane `i`'s pixel index within the band, covered or not: its row's first pixel
    /// ([`Block::rows`], row [`super::raster::LANE_DY`]) plus its column offset
    /// ([`super::raster::LANE_DX`]). Lanes past the band's end point beyond it. (Computed
    /// where a lane-by-lane path needs it rather than stored for every block.)
    #[inline(always)]
    pub(crate) fn k(&self, i: usize) -> usize {
        self.rows[LANE_DY[i] as usize] + LANE_DX[i] as usize
    }

    /// Whether the four pixels from each of [`Block::rows`] are inside a band plane of `len`
    /// (a block over the right edge of a band's last row, or past its bottom row, is not).
    #[inline(always)]
    pub(crate) fn rows_inside(&self, len: usize) -> bool {
        self.rows[1] + 4 <= len
    }

    /// Slot `k..k+3` of lane `i`.
    #[inline(always)]
    pub(crate) fn vec3(&self, k: usize, i: usize) -> Vec3 {
        Vec3::new(self.a[k][i], self.a[k + 1][i], self.a[k + 2][i])
    }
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
    // Plain loops, not `array::from_fn`: its closures are left out of line (and the loops
    // unvectorised) when the rasteriser around them grows, as measured twice.
    let mut l = [[0f32; LANES]; 3];
    for k in 0..3 {
        for i in 0..LANES {
            l[k][i] = (e[k][i] * t.inv_area) as f32;
        }
    }
    let (mut r, mut z) = ([0f32; LANES], [0f32; LANES]);
    for i in 0..LANES {
        r[i] = 1.0 / (l[0][i] * t.inv_w[0] + l[1][i] * t.inv_w[1] + l[2][i] * t.inv_w[2]);
        z[i] = (l[0][i] * t.z[0] + l[1][i] * t.z[1] + l[2][i] * t.z[2]).clamp(0.0, 1.0);
    }
    Bary { l, r, z }
}

/// Perspective-correct attribute slots `varying` (bit `c` for slot `c`, none of them
/// constant over the triangle: the rasteriser writes those once per triangle) of a block
/// (eq. 14.9), lane by lane.
#[inline(always)]
pub(crate) fn interpolate8(t: &Setup, b: &Bary, varying: u64, out: &mut [[f32; LANES]; NV]) {
    let mut m = varying;
    while m != 0 {
        let c = m.trailing_zeros() as usize;
        m &= m - 1;
        out[c] = varying8(t, b, c);
    }
}

/// Slot `c` of a block, perspective-correct (eq. 14.9). A slot constant over the triangle is
/// its value.
#[inline(always)]
pub(crate) fn slot8(t: &Setup, b: &Bary, c: usize) -> [f32; LANES] {
    if t.constant >> c & 1 == 1 {
        return [t.flat(c); LANES];
    }
    varying8(t, b, c)
}

/// Slot `c` of a block interpolated: one vector operation chain.
#[inline(always)]
fn varying8(t: &Setup, b: &Bary, c: usize) -> [f32; LANES] {
    let (a0, a1, a2) = (t.attr(0, c), t.attr(1, c), t.attr(2, c));
    let mut v = [0f32; LANES];
    for i in 0..LANES {
        v[i] = (b.l[0][i] * a0 + b.l[1][i] * a1 + b.l[2][i] * a2) * b.r[i];
    }
    v
}

/// The quad-local fine derivatives of one value per lane: d/dx from the lane's row of its
/// quad, d/dy from its column (lanes in [`LANES`] order).
#[inline(always)]
pub(crate) fn derivs8(v: &[f32; LANES]) -> ([f32; LANES], [f32; LANES]) {
    let (mut dx, mut dy) = ([0f32; LANES], [0f32; LANES]);
    for i in 0..LANES {
        let row = (i & 4) + (i & 2);
        let col = (i & 4) + (i & 1);
        dx[i] = v[row + 1] - v[row];
        dy[i] = v[col + 2] - v[col];
    }
    (dx, dy)
}
