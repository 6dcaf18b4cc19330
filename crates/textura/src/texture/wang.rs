//! Wang tiles: a texture that tiles the plane without repeating (the `wang` tiling of a
//! texture, [`super::Tiling::Wang`]).
//!
//! A Wang tile set (Cohen, Shade, Hiller and Deussen, "Wang tiles for image and texture
//! generation", SIGGRAPH 2003) gives each tile edge a colour; tiles whose shared edges have the
//! same colour join seamlessly, so a layout that picks, at every cell, a tile whose edges match
//! its neighbours' is seamless and, chosen at random, never repeats. Here each edge direction
//! has two colours, so there are 2^4 = 16 tiles, and the layout is a hash of the cell's
//! coordinates: every vertical edge gets a colour from the hash of its position, every
//! horizontal edge another, and the cell's tile is the one with those four edges
//! ([`Layout::cell`]). Any point is looked up in constant time, with no stored layout.
//!
//! **The atlas.** The 16 tiles are packed 4 x 4 into one texture as Wei arranged them
//! ("Tile-based texture mapping on graphics hardware", Graphics Hardware 2004): column `i`
//! has west edge colour `c[i]` and east `c[i+1 mod 4]` with `c = 0, 0, 1, 1`, and likewise for
//! rows, so every tile's neighbour *in the atlas* has the colour of its shared edge, and the
//! atlas itself tiles. A lookup maps `(s, t)` to its cell's tile in the atlas and samples the
//! atlas with REPEAT, its derivatives divided by 4, so level of detail, mipmaps and anisotropy
//! are GL's. A filter that reaches over a tile's border reads the atlas neighbour: a tile
//! with the same edge colour as the true neighbour.
//!
//! **The tiles**, by image quilting from the exemplar (`tiling::min_cut`): the
//! content within [`Tiles::guard`] texels of an edge is made to depend on the edge's colour
//! alone, so the atlas neighbour a filter reads there has the very texels of the layout's
//! neighbour: one corner patch shared by every corner, one strip per edge colour along the
//! edges (quilted against the corners), then each tile's interior quilted against its four
//! strips. Bilinear filtering at level 0 across any border is therefore exact (a test composes
//! a layout into one picture and compares), and mipmap levels stay exact while a level's
//! texel and its filter fit in the guard band (levels 0 to 2 for 256-texel tiles); coarser
//! levels average the atlas neighbour's interior instead, which has the same statistics.

use glam::Vec4;
use rayon::prelude::*;

use super::image::Image;
use super::procedural::lowbias32;
use super::tiling::min_cut;
use crate::error::{Error, Result};

/// Tiles per side of the atlas (16 tiles in all).
pub const ATLAS: u32 = 4;

/// The edge colours along the atlas's columns (and rows): tile `i` has `SEQ[i]` on its west
/// (north) edge and `SEQ[i + 1 mod 4]` on its east (south) edge, which covers each of the four
/// pairs once and makes atlas neighbours agree.
const SEQ: [usize; 4] = [0, 0, 1, 1];

/// The atlas column (row) of the tile with colours `[west][east]` (`[north][south]`).
const CELL: [[u32; 2]; 2] = [[0, 1], [3, 2]];

/// Where each cell of the plane takes its tile from: a hash of the cell's edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The seed of the hash (another seed, another layout).
    pub seed: u32,
}

impl Layout {
    /// The colour (0 or 1) of edge `dir` (0 vertical, 1 horizontal) at cell `(x, y)`: the
    /// vertical edge on the cell's west side, the horizontal one on its north side.
    fn edge(self, x: i64, y: i64, dir: u32) -> usize {
        let h = lowbias32(self.seed ^ dir.wrapping_mul(0x68E3_1DA4));
        let h = lowbias32(h ^ x as u32);
        let h = lowbias32(h ^ (y as u32).wrapping_mul(0x9E37_79B9));
        (h >> 31) as usize
    }

    /// The atlas cell `(column, row)` of the tile at cell `(x, y)` of the plane (cell `(x, y)`
    /// covers `s` in `[x, x + 1)`, `t` in `[y, y + 1)`; `t` grows downwards, so its north edge
    /// is at `t = y`).
    #[must_use]
    pub fn cell(self, x: i64, y: i64) -> (u32, u32) {
        let (w, e) = (self.edge(x, y, 0), self.edge(x + 1, y, 0));
        let (n, s) = (self.edge(x, y, 1), self.edge(x, y + 1, 1));
        (CELL[w][e], CELL[n][s])
    }
}

/// The sizes of a tile set built from an exemplar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tiles {
    /// A tile's edge in texels (a power of two, at most 256 and at most the exemplar's shorter
    /// side).
    pub tile: u32,
    /// The guard band: texels on either side of an edge (and around a corner) that depend on
    /// the edge's colour alone.
    pub guard: u32,
    /// The quilting patch's edge.
    pub patch: u32,
    /// The patches' overlap.
    pub overlap: u32,
}

impl Tiles {
    /// The sizes for an exemplar `w x h` (at least 32 x 32).
    pub fn for_exemplar(w: u32, h: u32) -> Result<Tiles> {
        let m = w.min(h);
        if m < 32 {
            return Err(Error::invalid(
                "image",
                format!("{w}x{h} is too small for Wang tiles (32x32 at least)"),
            ));
        }
        let tile = (1u32 << (31 - m.leading_zeros())).min(256);
        let patch = (m / 3).clamp(8, 64);
        Ok(Tiles {
            tile,
            guard: (tile / 32).max(2),
            patch,
            overlap: (patch / 6).max(2),
        })
    }
}

/// A rectangle of the atlas torus: `x0..x0 + w`, `y0..y0 + h` (coordinates wrap).
#[derive(Clone, Copy)]
struct Rect {
    x0: i64,
    y0: i64,
    w: i64,
    h: i64,
}

impl Rect {
    fn contains(&self, x: i64, y: i64, n: i64) -> bool {
        (x - self.x0).rem_euclid(n) < self.w && (y - self.y0).rem_euclid(n) < self.h
    }
}

/// The atlas being quilted: texels, which are set, and which no later patch may change.
struct Canvas<'a> {
    n: i64,
    out: Vec<Vec4>,
    done: Vec<bool>,
    fixed: Vec<bool>,
    src: &'a [Vec4],
    sw: usize,
    sh: usize,
    rng: u32,
}

impl Canvas<'_> {
    fn at(&self, x: i64, y: i64) -> usize {
        (y.rem_euclid(self.n) * self.n + x.rem_euclid(self.n)) as usize
    }

    fn next(&mut self) -> u32 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 17;
        self.rng ^= self.rng << 5;
        self.rng
    }

    /// Quilts patches (at most `p` on a side, overlapping by `o`) laid edge to edge over
    /// `cover`, writing only inside `write` and never a fixed texel; each patch is cut against
    /// what is already set along every side whose overlap band has set texels.
    fn fill(&mut self, cover: Rect, write: Rect, p: usize, o: usize) {
        // Patch origins along one axis: the first at the start, the last ending at the end.
        let starts = |len: i64| -> (Vec<i64>, usize) {
            let p = p as i64;
            if len <= p {
                return (vec![0], len as usize);
            }
            let step = p - o as i64;
            let k = (len - o as i64 + step - 1) / step;
            let mut v: Vec<i64> = (0..k - 1).map(|i| i * step).collect();
            v.push(len - p);
            (v, p as usize)
        };
        let (xs, pw) = starts(cover.w);
        let (ys, ph) = starts(cover.h);
        let d2 = |a: Vec4, b: Vec4| (a - b).truncate().length_squared();
        for &dy in &ys {
            for &dx in &xs {
                let (x0, y0) = (cover.x0 + dx, cover.y0 + dy);
                let cands: Vec<(usize, usize)> = (0..160)
                    .map(|_| {
                        (
                            self.next() as usize % (self.sw - pw + 1),
                            self.next() as usize % (self.sh - ph + 1),
                        )
                    })
                    .collect();
                let this = &*self;
                let err = |&(sx, sy): &(usize, usize)| {
                    let mut e = 0.0f32;
                    for j in 0..ph {
                        for i in 0..pw {
                            let q = this.at(x0 + i as i64, y0 + j as i64);
                            if this.done[q] {
                                e += d2(this.src[(sy + j) * this.sw + sx + i], this.out[q]);
                            }
                        }
                    }
                    e
                };
                let errs: Vec<f32> = cands.par_iter().map(err).collect();
                let best = errs.iter().cloned().fold(f32::INFINITY, f32::min);
                let ok: Vec<usize> = (0..cands.len())
                    .filter(|&c| errs[c] <= best * 1.1 + 1e-9)
                    .collect();
                let pick = self.next() as usize % ok.len();
                let (sx, sy) = cands[ok[pick]];
                let patch = |i: usize, j: usize| self.src[(sy + j) * self.sw + sx + i];
                // Keep mask: false where the texel already there wins a cut.
                let mut take = vec![true; pw * ph];
                for (vertical, far) in [(true, false), (true, true), (false, false), (false, true)]
                {
                    let (len, across) = if vertical { (ph, pw) } else { (pw, ph) };
                    let o = o.min(across);
                    let band = |a: usize| if far { across - o + a } else { a };
                    let ij = |along: usize, a: usize| {
                        if vertical {
                            (band(a), along)
                        } else {
                            (along, band(a))
                        }
                    };
                    let set = |along: usize, a: usize| {
                        let (i, j) = ij(along, a);
                        self.done[self.at(x0 + i as i64, y0 + j as i64)]
                    };
                    if !(0..len).any(|al| (0..o).any(|a| set(al, a))) {
                        continue;
                    }
                    let e = |along: usize, a: usize| {
                        let (i, j) = ij(along, a);
                        let q = self.at(x0 + i as i64, y0 + j as i64);
                        if self.done[q] {
                            d2(patch(i, j), self.out[q])
                        } else {
                            0.0
                        }
                    };
                    for (along, &a) in min_cut(len, o, e).iter().enumerate() {
                        for b in 0..o {
                            if (far && b > a) || (!far && b < a) {
                                let (i, j) = ij(along, b);
                                take[j * pw + i] = false;
                            }
                        }
                    }
                }
                for j in 0..ph {
                    for i in 0..pw {
                        let (x, y) = (x0 + i as i64, y0 + j as i64);
                        let q = self.at(x, y);
                        if write.contains(x, y, self.n)
                            && !self.fixed[q]
                            && (take[j * pw + i] || !self.done[q])
                        {
                            self.out[q] = patch(i, j);
                            self.done[q] = true;
                        }
                    }
                }
            }
        }
    }

    /// Copies `r` to the rectangle of the same size at `(x, y)` (as set texels).
    fn copy(&mut self, r: Rect, x: i64, y: i64) {
        for j in 0..r.h {
            for i in 0..r.w {
                let v = self.out[self.at(r.x0 + i, r.y0 + j)];
                let q = self.at(x + i, y + j);
                self.out[q] = v;
                self.done[q] = true;
            }
        }
    }

    /// Marks `r` as fixed.
    fn fix(&mut self, r: Rect) {
        for j in 0..r.h {
            for i in 0..r.w {
                let q = self.at(r.x0 + i, r.y0 + j);
                self.fixed[q] = true;
            }
        }
    }
}

/// The 4 x 4 atlas of the 16 Wang tiles quilted from `exemplar` (see the module's
/// introduction), `4 * tile` texels square, and its sizes. Deterministic for a seed.
pub fn atlas(exemplar: &Image, seed: u32) -> Result<(Image, Tiles)> {
    let sz = Tiles::for_exemplar(exemplar.width(), exemplar.height())?;
    let (t, g) = (sz.tile as i64, sz.guard as i64);
    let (p, o) = (sz.patch as usize, sz.overlap as usize);
    // Half the width of an edge strip: the guard, then the band the next patches cut into.
    let b = g + o as i64;
    let n = ATLAS as i64 * t;
    let src = exemplar.texels();
    let mut c = Canvas {
        n,
        out: vec![Vec4::ZERO; (n * n) as usize],
        done: vec![false; (n * n) as usize],
        fixed: vec![false; (n * n) as usize],
        src: &src,
        sw: exemplar.width() as usize,
        sh: exemplar.height() as usize,
        rng: lowbias32(seed ^ 0x3A96_D1C5) | 1,
    };
    let (sw, sh) = (c.sw, c.sh);
    let rect = |x0, y0, w, h| Rect { x0, y0, w, h };
    let crossings = || (0..ATLAS as i64).flat_map(move |j| (0..ATLAS as i64).map(move |i| (i, j)));
    // One corner patch at every crossing; its guard square is fixed.
    let (kx, ky) = (
        c.next() as usize % (sw - 2 * b as usize + 1),
        c.next() as usize % (sh - 2 * b as usize + 1),
    );
    for (i, j) in crossings() {
        for y in 0..2 * b {
            for x in 0..2 * b {
                let q = c.at(i * t - b + x, j * t - b + y);
                c.out[q] = src[(ky + y as usize) * sw + kx + x as usize];
                c.done[q] = true;
            }
        }
        c.fix(rect(i * t - g, j * t - g, 2 * g, 2 * g));
    }
    // One strip per colour of the vertical edges (quilted at the first column boundary with
    // that colour, between its corners), copied to every edge of that colour; its guard band
    // is fixed. Then the same for the horizontal edges.
    for vertical in [true, false] {
        for colour in 0..2 {
            let at = SEQ.iter().position(|&s| s == colour).unwrap_or(0) as i64 * t;
            let (cover, write) = if vertical {
                (
                    rect(at - b, b - o as i64, 2 * b, t - 2 * b + 2 * o as i64),
                    rect(at - b, g, 2 * b, t - 2 * g),
                )
            } else {
                (
                    rect(b - o as i64, at - b, t - 2 * b + 2 * o as i64, 2 * b),
                    rect(g, at - b, t - 2 * g, 2 * b),
                )
            };
            c.fill(cover, write, p, o);
            for (i, j) in crossings() {
                if SEQ[if vertical { i } else { j } as usize] != colour {
                    continue;
                }
                let (x, y) = if vertical {
                    (i * t - b, j * t + g)
                } else {
                    (i * t + g, j * t - b)
                };
                if (x, y) != (write.x0, write.y0) {
                    c.copy(write, x, y);
                }
                if vertical {
                    c.fix(rect(i * t - g, j * t + g, 2 * g, t - 2 * g));
                } else {
                    c.fix(rect(i * t + g, j * t - g, t - 2 * g, 2 * g));
                }
            }
        }
    }
    // Each tile's interior, quilted against its strips.
    for (i, j) in crossings() {
        let (x0, y0) = (i * t, j * t);
        c.fill(
            rect(
                x0 + b - o as i64,
                y0 + b - o as i64,
                t - 2 * b + 2 * o as i64,
                t - 2 * b + 2 * o as i64,
            ),
            rect(x0 + g, y0 + g, t - 2 * g, t - 2 * g),
            p,
            o,
        );
    }
    // Quilting leans towards the exemplar's smoother parts: give its histogram back. The map
    // is one per channel for every texel, so texels equal before (the guard bands) stay equal.
    let quilted = Image::new(n as u32, n as u32, c.out)?;
    Ok((super::tiling::match_histogram(&quilted, exemplar), sz))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_atlas_holds_every_tile_once_and_its_neighbours_match() {
        let mut seen = [[false; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                let (w, e, n, s) = (SEQ[i], SEQ[(i + 1) % 4], SEQ[j], SEQ[(j + 1) % 4]);
                assert_eq!((CELL[w][e], CELL[n][s]), (i as u32, j as u32));
                seen[w * 2 + e][n * 2 + s] = true;
                // The atlas neighbour east has this tile's east colour on its west.
                assert_eq!(SEQ[(i + 1) % 4], e);
            }
        }
        assert!(seen.iter().flatten().all(|&b| b));
    }

    #[test]
    fn layout_neighbours_share_their_edges() {
        let l = Layout { seed: 7 };
        let mut counts = [0usize; 16];
        for y in -20..20 {
            for x in -20..20 {
                let (i, j) = l.cell(x, y);
                let (ie, _) = l.cell(x + 1, y);
                let (_, js) = l.cell(x, y + 1);
                assert_eq!(SEQ[(i as usize + 1) % 4], SEQ[ie as usize]);
                assert_eq!(SEQ[(j as usize + 1) % 4], SEQ[js as usize]);
                counts[(j * 4 + i) as usize] += 1;
            }
        }
        // Every tile is used, roughly equally (1600 cells, 100 each on average).
        assert!(counts.iter().all(|&c| (50..160).contains(&c)), "{counts:?}");
    }

    #[test]
    fn guard_bands_depend_on_the_edge_colour_alone() {
        let ex = super::super::procedural::Procedural::Perlin {
            frequency: 6,
            octaves: 4,
            seed: 3,
        }
        .generate(64, 64)
        .unwrap();
        let (a, sz) = atlas(&ex, 1).unwrap();
        let (t, g) = (sz.tile as i64, sz.guard as i64);
        let n = 4 * t;
        let at = |x: i64, y: i64| a.texel(x.rem_euclid(n) as u32, y.rem_euclid(n) as u32);
        // Two vertical edges of colour 0 (x = 0 and x = t) and of colour 1 (2t, 3t), at every
        // row: the guard band across them is the same texels.
        for (x1, x2) in [(0, t), (2 * t, 3 * t)] {
            for y in 0..n {
                for dx in -g..g {
                    assert_eq!(at(x1 + dx, y), at(x2 + dx, (y + t) % n));
                }
            }
        }
        for (y1, y2) in [(0, t), (2 * t, 3 * t)] {
            for x in 0..n {
                for dy in -g..g {
                    assert_eq!(at(x, y1 + dy), at((x + 2 * t) % n, y2 + dy));
                }
            }
        }
    }
}
