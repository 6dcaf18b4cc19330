//! Procedural textures, each deterministic from its parameters and seed.
//!
//! All generators produce 8-bit-exact values (multiples of 1/255) except the noises, so a
//! generated texture saved as PNG and loaded back is the same texture.

use glam::Vec4;

use super::image::Image;
use crate::error::{Error, Result};

/// Chris Wellons' lowbias32 integer hash: the seeded randomness behind every generator.
#[inline]
#[must_use]
pub fn lowbias32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^= x >> 16;
    x
}

/// A procedural texture and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Procedural {
    /// The lecture's random texture: each channel of each texel uniformly random in 0..=255
    /// (alpha 255).
    Random {
        /// Seed.
        seed: u32,
    },
    /// A checkerboard of `checks x checks` squares in two colours (`a` at texel (0,0)).
    Checker {
        /// Squares per side.
        checks: u32,
        /// First colour.
        a: Vec4,
        /// Second colour.
        b: Vec4,
    },
    /// `count` stripes across `s` (vertical bands) alternating two colours.
    Stripes {
        /// Number of stripe pairs.
        count: u32,
        /// First colour.
        a: Vec4,
        /// Second colour.
        b: Vec4,
    },
    /// A linear ramp from `a` at s = 0 to `b` at s = 1 (along t if `vertical`).
    Gradient {
        /// Colour at the start.
        a: Vec4,
        /// Colour at the end.
        b: Vec4,
        /// Ramp along t instead of s.
        vertical: bool,
    },
    /// A UV test grid: `cells x cells` cells coloured by position (red grows with s, green
    /// with t), thin dark lines, and each cell's number (row-major from t = 0) drawn in it.
    UvGrid {
        /// Cells per side.
        cells: u32,
    },
    /// Running-bond bricks: `rows` courses of bricks, `mortar` the mortar width as a fraction.
    Bricks {
        /// Courses of bricks.
        rows: u32,
        /// Bricks per course.
        columns: u32,
        /// Mortar width as a fraction of a brick's height.
        mortar: f32,
        /// Brick colour.
        brick: Vec4,
        /// Mortar colour.
        mortar_color: Vec4,
        /// Seed of the per-brick shade variation.
        seed: u32,
    },
    /// Value noise: random values on a `frequency`-cell lattice, smoothly interpolated, summed
    /// over `octaves` (fractal), tileable (the lattice wraps).
    ValueNoise {
        /// Lattice cells per side of the first octave.
        frequency: u32,
        /// Number of octaves.
        octaves: u32,
        /// Seed.
        seed: u32,
    },
    /// Perlin gradient noise (Perlin 2002, quintic fade), tileable, summed over octaves.
    Perlin {
        /// Lattice cells per side of the first octave.
        frequency: u32,
        /// Number of octaves.
        octaves: u32,
        /// Seed.
        seed: u32,
    },
    /// A round light spot: colour `a` at the centre fading smoothly to `b` at `radius`
    /// (a fraction of the width), the classic light-map texture.
    Spot {
        /// Centre colour.
        a: Vec4,
        /// Colour outside the spot.
        b: Vec4,
        /// Radius as a fraction of the width.
        radius: f32,
        /// Centre (s, t).
        center: [f32; 2],
    },
    /// A height map of round pits, one per square cell of `width / cells` texels, jittered by
    /// `seed` (an orange's skin as a bump map): 1 on the surface, falling smoothly to 0 at
    /// each pit's centre. It tiles: the cells wrap around both edges.
    Dimples {
        /// Cells across the width (the rows follow from the height, cells stay square).
        cells: u32,
        /// Seed.
        seed: u32,
    },
    /// The benchmark texture of `shared/bench/common.py` (`make_texture(w, h, seed)`):
    /// seeded noise, gradients and a 16-texel checker, reproduced bit for bit.
    BenchPattern {
        /// Seed.
        seed: u32,
    },
}

/// Rounds to the nearest 8-bit value (so generated textures pack losslessly).
fn q8(v: f32) -> f32 {
    super::image::unorm8(super::image::to_unorm8(v))
}

fn unorm(v: u32) -> f32 {
    super::image::unorm8(v.min(255) as u8)
}

/// A 3x5 bitmap of each decimal digit, top row first, 3 bits a row (MSB = left).
const DIGITS: [[u8; 5]; 10] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
];

/// Most octaves of the noise generators.
pub const MAX_OCTAVES: u32 = 16;

fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

impl Procedural {
    /// Generates a `width x height` image.
    pub fn generate(&self, width: u32, height: u32) -> Result<Image> {
        if width == 0 || height == 0 {
            return Err(Error::invalid(
                "procedural size",
                format!("{width}x{height} has a zero dimension"),
            ));
        }
        let (w, h) = (width, height);
        let positive = |name: &str, v: u32| {
            if v == 0 {
                Err(Error::invalid(name, "must be at least 1"))
            } else {
                Ok(())
            }
        };
        match self {
            Procedural::Random { seed } => {
                let s = lowbias32(*seed);
                Image::from_fn(w, h, |i, j| {
                    let x = lowbias32((j.wrapping_mul(w).wrapping_add(i)) ^ s);
                    Vec4::new(
                        unorm(x & 255),
                        unorm((x >> 8) & 255),
                        unorm((x >> 16) & 255),
                        1.0,
                    )
                })
            }
            Procedural::Checker { checks, a, b } => {
                positive("checks", *checks)?;
                Image::from_fn(w, h, |i, j| {
                    let ci = i as u64 * *checks as u64 / w as u64;
                    let cj = j as u64 * *checks as u64 / h as u64;
                    if (ci + cj).is_multiple_of(2) {
                        *a
                    } else {
                        *b
                    }
                })
            }
            Procedural::Stripes { count, a, b } => {
                positive("count", *count)?;
                Image::from_fn(w, h, |i, _| {
                    if (i as u64 * 2 * *count as u64 / w as u64).is_multiple_of(2) {
                        *a
                    } else {
                        *b
                    }
                })
            }
            Procedural::Gradient { a, b, vertical } => Image::from_fn(w, h, |i, j| {
                let (k, n) = if *vertical { (j, h) } else { (i, w) };
                let f = if n > 1 {
                    k as f32 / (n - 1) as f32
                } else {
                    0.0
                };
                let c = *a + (*b - *a) * f;
                Vec4::from_array(
                    c.to_array()
                        .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() / 255.0),
                )
            }),
            Procedural::UvGrid { cells } => {
                positive("cells", *cells)?;
                let n = *cells as u64;
                Image::from_fn(w, h, |i, j| {
                    let ci = i as u64 * n / w as u64;
                    let cj = j as u64 * n / h as u64;
                    // Position inside the cell, in [0,1).
                    let fx = (i as f64 * n as f64 / w as f64) - ci as f64;
                    let fy = (j as f64 * n as f64 / h as f64) - cj as f64;
                    let cell_px = (w as f64 / n as f64).min(h as f64 / n as f64);
                    let line = 1.0 / cell_px.max(1.0);
                    if fx < line || fy < line {
                        return Vec4::new(0.1, 0.1, 0.1, 1.0).map(q8);
                    }
                    let base = Vec4::new(
                        unorm((64 + 191 * ci / n.max(1)) as u32),
                        unorm((64 + 191 * cj / n.max(1)) as u32),
                        unorm(if (ci + cj).is_multiple_of(2) {
                            200
                        } else {
                            140
                        }),
                        1.0,
                    );
                    // The cell number, drawn in a box of 0.6 x 0.4 of the cell.
                    let number = cj * n + ci;
                    let text = number.to_string();
                    let glyphs = text.len() as f64;
                    let (bx0, bx1, by0, by1) = (0.2, 0.8, 0.3, 0.7);
                    if fx >= bx0 && fx < bx1 && fy >= by0 && fy < by1 {
                        let gx = (fx - bx0) / (bx1 - bx0) * glyphs * 4.0; // 3 columns + 1 gap a glyph
                        let gy = (fy - by0) / (by1 - by0) * 5.0;
                        let g = (gx / 4.0) as usize;
                        let col = (gx as usize) % 4;
                        let row = gy as usize;
                        if col < 3 && row < 5 {
                            let d = (text.as_bytes()[g.min(text.len() - 1)] - b'0') as usize;
                            if DIGITS[d][row] >> (2 - col) & 1 == 1 {
                                return Vec4::new(1.0, 1.0, 1.0, 1.0);
                            }
                        }
                    }
                    base
                })
            }
            Procedural::Bricks {
                rows,
                columns,
                mortar,
                brick,
                mortar_color,
                seed,
            } => {
                positive("rows", *rows)?;
                positive("columns", *columns)?;
                if !(0.0..0.5).contains(mortar) {
                    return Err(Error::invalid(
                        "mortar",
                        format!("{mortar} is outside [0, 0.5)"),
                    ));
                }
                let s = lowbias32(*seed);
                Image::from_fn(w, h, |i, j| {
                    let y = (j as f32 + 0.5) / h as f32 * *rows as f32;
                    let row = y.floor() as u32;
                    let shift = if row % 2 == 1 { 0.5 } else { 0.0 };
                    let x = (i as f32 + 0.5) / w as f32 * *columns as f32 + shift;
                    let col = x.floor() as u32 % *columns;
                    let (fx, fy) = (x.fract(), y.fract());
                    let aspect = *columns as f32 / *rows as f32 * h as f32 / w as f32;
                    let mx = *mortar * 0.5 / aspect.max(1e-6);
                    if fy < *mortar * 0.5 || fy > 1.0 - *mortar * 0.5 || fx < mx || fx > 1.0 - mx {
                        return *mortar_color;
                    }
                    let shade = (lowbias32(row.wrapping_mul(7919) ^ col ^ s) & 63) as f32 / 255.0;
                    let c =
                        (*brick - Vec4::new(shade, shade, shade, 0.0)).clamp(Vec4::ZERO, Vec4::ONE);
                    c.map(q8)
                })
            }
            Procedural::ValueNoise {
                frequency,
                octaves,
                seed,
            }
            | Procedural::Perlin {
                frequency,
                octaves,
                seed,
            } => {
                positive("frequency", *frequency)?;
                positive("octaves", *octaves)?;
                if *octaves > MAX_OCTAVES {
                    return Err(Error::invalid(
                        "octaves",
                        format!("{octaves} is more than {MAX_OCTAVES} (each octave halves the amplitude: past {MAX_OCTAVES} they add nothing an RGBA8 texel can hold)"),
                    ));
                }
                let perlin = matches!(self, Procedural::Perlin { .. });
                let s = lowbias32(*seed);
                Image::from_fn(w, h, |i, j| {
                    let (x, y) = ((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
                    let mut sum = 0.0;
                    let mut amp = 0.5;
                    let mut norm = 0.0;
                    for o in 0..*octaves {
                        let f = frequency.saturating_mul(1 << o.min(16));
                        let v = if perlin {
                            perlin2(x, y, f, s ^ o) * 0.5 + 0.5
                        } else {
                            value2(x, y, f, s ^ o)
                        };
                        sum += amp * v;
                        norm += amp;
                        amp *= 0.5;
                    }
                    let v = (sum / norm).clamp(0.0, 1.0);
                    Vec4::new(v, v, v, 1.0)
                })
            }
            Procedural::Spot {
                a,
                b,
                radius,
                center,
            } => {
                if radius.is_nan() || *radius <= 0.0 {
                    return Err(Error::invalid("radius", "must be positive"));
                }
                Image::from_fn(w, h, |i, j| {
                    let (x, y) = (
                        (i as f32 + 0.5) / w as f32 - center[0],
                        (j as f32 + 0.5) / h as f32 - center[1],
                    );
                    let d = ((x * x + y * y).sqrt() / radius).min(1.0);
                    // Smoothstep falloff from the centre to the rim.
                    let k = 1.0 - d * d * (3.0 - 2.0 * d);
                    let c = *b + (*a - *b) * k;
                    c.map(q8)
                })
            }
            Procedural::Dimples { cells, seed } => {
                positive("cells", *cells)?;
                let cols = (*cells).min(w);
                let size = w as f32 / cols as f32;
                let rows = ((h as f32 / size).round() as u32).max(1);
                let cell_h = h as f32 / rows as f32;
                let jitter = |cx: u32, cy: u32, k: u32| {
                    (lowbias32(cx.wrapping_mul(0x9E37_79B9) ^ lowbias32(cy ^ seed.wrapping_add(k)))
                        >> 8) as f32
                        / (1u32 << 24) as f32
                };
                Image::from_fn(w, h, |i, j| {
                    let (x, y) = ((i as f32 + 0.5) / size, (j as f32 + 0.5) / cell_h);
                    let (cx, cy) = (x.floor() as i64, y.floor() as i64);
                    let mut v = 1.0f32;
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            let (nx, ny) = (cx + dx, cy + dy);
                            let (wx, wy) = (
                                nx.rem_euclid(cols as i64) as u32,
                                ny.rem_euclid(rows as i64) as u32,
                            );
                            let px = nx as f32 + 0.25 + 0.5 * jitter(wx, wy, 0);
                            let py = ny as f32 + 0.25 + 0.5 * jitter(wx, wy, 1);
                            let r = 0.35 + 0.2 * jitter(wx, wy, 2);
                            let d = (((x - px).powi(2) + (y - py).powi(2)).sqrt() / r).min(1.0);
                            v = v.min(d * d * (3.0 - 2.0 * d));
                        }
                    }
                    Vec4::new(v, v, v, 1.0).map(q8)
                })
            }
            Procedural::BenchPattern { seed } => {
                let hs = lowbias32(*seed);
                Image::from_fn(w, h, |x, y| {
                    let hsh = lowbias32(y.wrapping_mul(w).wrapping_add(x) ^ hs);
                    let gx = (x as u64 * 256 / w as u64) as u32;
                    let gy = (y as u64 * 256 / h as u64) as u32;
                    Vec4::new(
                        unorm(3 * gx / 4 + (hsh & 63)),
                        unorm(3 * gy / 4 + ((hsh >> 6) & 63)),
                        unorm(128 * (((x >> 4) ^ (y >> 4)) & 1) + ((hsh >> 12) & 127)),
                        unorm(128 + (((gx ^ gy) >> 1) & 127)),
                    )
                })
            }
        }
    }
}

fn lattice(ix: u32, iy: u32, f: u32, s: u32) -> u32 {
    lowbias32((ix % f).wrapping_mul(0x9E37_79B9) ^ lowbias32((iy % f) ^ s))
}

fn value2(x: f32, y: f32, f: u32, s: u32) -> f32 {
    let (px, py) = (x * f as f32, y * f as f32);
    let (ix, iy) = (px.floor() as u32, py.floor() as u32);
    let (tx, ty) = (fade(px.fract()), fade(py.fract()));
    let v = |a, b| (lattice(a, b, f, s) >> 8) as f32 / (1u32 << 24) as f32;
    let top = v(ix, iy) + (v(ix + 1, iy) - v(ix, iy)) * tx;
    let bot = v(ix, iy + 1) + (v(ix + 1, iy + 1) - v(ix, iy + 1)) * tx;
    top + (bot - top) * ty
}

fn perlin2(x: f32, y: f32, f: u32, s: u32) -> f32 {
    let (px, py) = (x * f as f32, y * f as f32);
    let (ix, iy) = (px.floor() as u32, py.floor() as u32);
    let (fx, fy) = (px.fract(), py.fract());
    // Gradient at a lattice point: one of 8 unit directions.
    let grad = |a: u32, b: u32, dx: f32, dy: f32| {
        let ang = (lattice(a, b, f, s) & 7) as f32 * std::f32::consts::FRAC_PI_4;
        ang.cos() * dx + ang.sin() * dy
    };
    let n00 = grad(ix, iy, fx, fy);
    let n10 = grad(ix + 1, iy, fx - 1.0, fy);
    let n01 = grad(ix, iy + 1, fx, fy - 1.0);
    let n11 = grad(ix + 1, iy + 1, fx - 1.0, fy - 1.0);
    let (u, v) = (fade(fx), fade(fy));
    let a = n00 + (n10 - n00) * u;
    let b = n01 + (n11 - n01) * u;
    // The range of 2D Perlin noise is [-sqrt(2)/2, sqrt(2)/2]; scale to [-1, 1].
    (a + (b - a) * v) * std::f32::consts::SQRT_2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dimples_are_pits_in_a_flat_surface_and_tile() {
        let img = Procedural::Dimples { cells: 8, seed: 3 }
            .generate(64, 32)
            .unwrap();
        let v: Vec<f32> = img.texels().iter().map(|t| t.x).collect();
        let min = v.iter().cloned().fold(1.0, f32::min);
        let flat = v.iter().filter(|&&x| x == 1.0).count();
        assert!(min < 0.05, "pit bottoms reach 0: {min}");
        assert!(flat > v.len() / 4, "most of the surface is flat");
        // Tiling: the first and last columns differ no more than neighbouring columns do.
        let diff = |a: u32, b: u32| -> f32 {
            (0..32)
                .map(|j| (img.texel(a, j).x - img.texel(b, j).x).abs())
                .sum()
        };
        let (seam, inner) = (diff(0, 63), diff(30, 31));
        assert!(seam < 3.0 * inner.max(0.5), "{seam} vs {inner}");
    }

    #[test]
    fn generators_are_deterministic_and_seeded() {
        let a = Procedural::Random { seed: 7 }.generate(16, 16).unwrap();
        let b = Procedural::Random { seed: 7 }.generate(16, 16).unwrap();
        let c = Procedural::Random { seed: 8 }.generate(16, 16).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Uniform: the mean of many channels is near 127.5/255.
        let big = Procedural::Random { seed: 1 }.generate(128, 128).unwrap();
        let mean: f32 =
            big.texels().iter().map(|t| t.x + t.y + t.z).sum::<f32>() / (3.0 * 128.0 * 128.0);
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }

    #[test]
    fn checker_has_the_right_squares() {
        let img = Procedural::Checker {
            checks: 8,
            a: Vec4::ONE,
            b: Vec4::ZERO,
        }
        .generate(256, 256)
        .unwrap();
        assert_eq!(img.texel(0, 0), Vec4::ONE);
        assert_eq!(img.texel(31, 31), Vec4::ONE);
        assert_eq!(img.texel(32, 0), Vec4::ZERO);
        assert_eq!(img.texel(32, 32), Vec4::ONE);
    }

    #[test]
    fn bench_pattern_matches_the_shared_formula() {
        // Texel (5, 3) of make_texture(16, 16, 1), worked by hand from common.py's formula.
        let img = Procedural::BenchPattern { seed: 1 }
            .generate(16, 16)
            .unwrap();
        let hsh = lowbias32((3 * 16 + 5) ^ lowbias32(1));
        let (gx, gy) = (5 * 256 / 16, 3 * 256 / 16);
        let r = 3 * gx / 4 + (hsh & 63);
        assert_eq!(img.texel(5, 3).x, r as f32 / 255.0);
        assert_eq!(
            img.texel(5, 3).w,
            (128 + (((gx ^ gy) >> 1) & 127)) as f32 / 255.0
        );
    }

    #[test]
    fn noise_tiles_seamlessly() {
        for p in [
            Procedural::ValueNoise {
                frequency: 4,
                octaves: 3,
                seed: 2,
            },
            Procedural::Perlin {
                frequency: 4,
                octaves: 3,
                seed: 2,
            },
        ] {
            let img = p.generate(64, 64).unwrap();
            // The lattice wraps, so the last column is continuous with the first.
            for j in 0..64 {
                let d = (img.texel(63, j).x - img.texel(0, j).x).abs();
                assert!(d < 0.15, "{p:?} row {j}: {d}");
            }
            assert!(img.texels().iter().all(|t| (0.0..=1.0).contains(&t.x)));
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(Procedural::Checker {
            checks: 0,
            a: Vec4::ONE,
            b: Vec4::ZERO
        }
        .generate(8, 8)
        .is_err());
        assert!(Procedural::Random { seed: 0 }.generate(0, 8).is_err());
    }
}
