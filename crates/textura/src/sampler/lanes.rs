//! The data the eight-lane paths move: eight footprints in, eight results out.
//!
//! Plain value types only; the code that fills them lives in [`super::batch`] (the eight-lane
//! and batch lookups) and [`super::simd`] (the AVX2 kernels).

use glam::{Vec3, Vec4};

use super::{Footprint, MagFilter};
use crate::texture::image::{to_unorm8x4, to_unorm8x4_lanes};
use crate::texture::Image;

/// Lookups per step of the eight-lane paths.
pub(crate) const LANES: usize = 8;

/// Eight footprints in structure-of-arrays form (lane `k` of each array is footprint `k`):
/// what a rasteriser shading eight pixels at once has in its registers.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Lanes8 {
    pub(crate) s: [f32; LANES],
    pub(crate) t: [f32; LANES],
    pub(crate) ds_dx: [f32; LANES],
    pub(crate) dt_dx: [f32; LANES],
    pub(crate) ds_dy: [f32; LANES],
    pub(crate) dt_dy: [f32; LANES],
}

impl Lanes8 {
    /// The lanes of eight footprints.
    #[inline(always)]
    pub(crate) fn from_footprints(fps: &[Footprint; LANES]) -> Self {
        Lanes8 {
            s: std::array::from_fn(|k| fps[k].st.x),
            t: std::array::from_fn(|k| fps[k].st.y),
            ds_dx: std::array::from_fn(|k| fps[k].d_dx.x),
            dt_dx: std::array::from_fn(|k| fps[k].d_dx.y),
            ds_dy: std::array::from_fn(|k| fps[k].d_dy.x),
            dt_dy: std::array::from_fn(|k| fps[k].d_dy.y),
        }
    }

    /// Footprint `k`.
    #[inline(always)]
    pub(crate) fn footprint(&self, k: usize) -> Footprint {
        Footprint::new(
            self.s[k],
            self.t[k],
            self.ds_dx[k],
            self.dt_dx[k],
            self.ds_dy[k],
            self.dt_dy[k],
        )
    }
}

/// Eight cube-map lookups: each lane's direction and its window-space derivatives (what
/// [`super::BoundTexture::sample_cube`] takes), and which lanes are wanted (bit `k` for lane
/// `k`; the others are not looked up, so they may hold anything).
///
/// Component by component (`r[0]` the eight lanes' x): the face selection and projection
/// then run on whole registers of eight (a `Vec3` per lane had them gathered one lane at a
/// time, a fifth of a cube-mapped block's lookup).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Cube8 {
    /// The directions' x, y and z.
    pub(crate) r: [[f32; LANES]; 3],
    /// Their derivatives along window x.
    pub(crate) dr_dx: [[f32; LANES]; 3],
    /// Their derivatives along window y.
    pub(crate) dr_dy: [[f32; LANES]; 3],
    pub(crate) bits: u8,
}

impl Cube8 {
    /// Lane `k`'s direction and its derivatives along x and y.
    #[inline(always)]
    pub(crate) fn lane(&self, k: usize) -> (Vec3, Vec3, Vec3) {
        let v = |a: &[[f32; LANES]; 3]| Vec3::new(a[0][k], a[1][k], a[2][k]);
        (v(&self.r), v(&self.dr_dx), v(&self.dr_dy))
    }

    /// Sets lane `k`'s direction and its derivatives along x and y.
    #[inline(always)]
    pub(crate) fn set_lane(&mut self, k: usize, r: Vec3, dr_dx: Vec3, dr_dy: Vec3) {
        for (a, v) in [
            (&mut self.r, r),
            (&mut self.dr_dx, dr_dx),
            (&mut self.dr_dy, dr_dy),
        ] {
            (a[0][k], a[1][k], a[2][k]) = (v.x, v.y, v.z);
        }
    }
}

/// Eight RGBA results channel by channel: `[r, g, b, a]`, each of the eight lanes.
pub(crate) type Texels8 = [[f32; LANES]; 4];

/// Lane `k` of eight results.
#[inline(always)]
pub(crate) fn lane(c: &Texels8, k: usize) -> Vec4 {
    Vec4::new(c[0][k], c[1][k], c[2][k], c[3][k])
}

/// Where lane `k` sits in [`Rgba8Pairs`]: lanes 0, 1, 4, 5, then 2, 3, 6, 7 (a permutation
/// that is its own inverse).
pub(crate) const PAIR_ORDER: [usize; LANES] = [0, 1, 4, 5, 2, 3, 6, 7];

/// Eight RGBA8 results (GL's unorm conversion of each colour, [`to_unorm8x4`]) in
/// [`PAIR_ORDER`]: the order in which the fixed-point kernels hold their lanes, and the two
/// pixel rows of a rasteriser's block of two 2x2 quads side by side (what it writes straight
/// to the framebuffer when the texel is the fragment's colour). Each row is then one aligned
/// half of the 32-byte store, which a 16-byte load reads back without stalling.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Rgba8Pairs(pub(crate) [[u8; 4]; LANES]);

impl Rgba8Pairs {
    /// GL's unorm conversion of eight colours given channel by channel
    /// ([`to_unorm8x4_lanes`]), put in [`PAIR_ORDER`].
    #[inline(always)]
    pub(crate) fn from_lanes(c: &Texels8) -> Self {
        let p = to_unorm8x4_lanes(c);
        // Written out: `PAIR_ORDER.map` was compiled as an out-of-line call in the
        // rasteriser, which then read its result back four bytes at a time.
        Rgba8Pairs([p[0], p[1], p[4], p[5], p[2], p[3], p[6], p[7]])
    }
}

/// Where a run of lookups writes its results.
pub(crate) enum Out<'a> {
    /// Linear RGBA as `Vec4`.
    Rgba(&'a mut [Vec4]),
    /// RGBA8 texels (GL's unorm conversion of the `Vec4`).
    Rgba8(&'a mut [[u8; 4]]),
}

impl Out<'_> {
    /// The number of results it holds.
    pub(crate) fn len(&self) -> usize {
        match self {
            Out::Rgba(o) => o.len(),
            Out::Rgba8(o) => o.len(),
        }
    }

    /// The first `n` results (`n <= len`).
    pub(crate) fn take(self, n: usize) -> Self {
        match self {
            Out::Rgba(o) => Out::Rgba(&mut o[..n]),
            Out::Rgba8(o) => Out::Rgba8(&mut o[..n]),
        }
    }

    /// The same slice, borrowed again.
    pub(crate) fn reborrow(&mut self) -> Out<'_> {
        match self {
            Out::Rgba(o) => Out::Rgba(o),
            Out::Rgba8(o) => Out::Rgba8(o),
        }
    }

    /// Stores result `k`.
    #[inline(always)]
    pub(crate) fn put(&mut self, k: usize, c: Vec4) {
        match self {
            Out::Rgba(o) => o[k] = c,
            Out::Rgba8(o) => o[k] = to_unorm8x4(c),
        }
    }
}

/// What a run of lookups sharing one level of detail reads: one level with `filter`, or two
/// levels blended by `frac` (eq. 8.17).
pub(crate) struct RunLevels<'a> {
    /// The level, or the first of the two.
    pub(crate) lo: &'a Image,
    /// The second level and the blend weight, for the `*_MIPMAP_LINEAR` filters.
    pub(crate) hi: Option<(&'a Image, f32)>,
    /// The texel filter within each level.
    pub(crate) filter: MagFilter,
}
