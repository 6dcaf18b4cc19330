//! Mipmap level sizes and generation (GL 4.6 section 8.14.3 and 8.14.4).
//!
//! 1. Level `i` of a `w x h` base is `max(1, floor(w / 2^i)) x max(1, floor(h / 2^i))`,
//!    down to 1x1: `floor(log2(max(w, h))) + 1` levels in all.
//! 2. Each generated level is a box filter of the one above it. Where a dimension is even
//!    this is the recommended 2x2 average; where it is odd (`2n+1 -> n`), each destination
//!    texel covers `(2n+1)/n` source texels and every source texel is weighted by the length
//!    of its overlap with that footprint, so no texel is dropped and the mean is preserved.
//! 3. Texels are linear light already (sRGB is decoded on load), so averaging is in linear
//!    light; each generated level is then quantised to the texture's [`Encoding`], as GL
//!    stores generated levels in the internal format.

use glam::Vec4;

use super::format::Encoding;
use super::image::Image;

/// The number of levels of a full chain above a `width x height` base:
/// `floor(log2(max(width, height))) + 1` (section 8.14.3).
#[must_use]
pub fn level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// The size of level `level` of a chain whose base is `width x height`: each dimension
/// `max(1, floor(size / 2^level))`.
#[must_use]
pub fn level_size(width: u32, height: u32, level: u32) -> (u32, u32) {
    let shrink = |d: u32| d.checked_shr(level).unwrap_or(0).max(1);
    (shrink(width), shrink(height))
}

/// For each destination texel along one axis, the first source texel it overlaps and the
/// weights of the source texels it overlaps (they sum to one).
fn box_weights(src: u32, dst: u32) -> Vec<(u32, Vec<f32>)> {
    let scale = src as f64 / dst as f64;
    (0..dst)
        .map(|d| {
            let a = d as f64 * scale;
            let b = (d + 1) as f64 * scale;
            let first = a.floor() as u32;
            let last = (b.ceil() as u32).min(src);
            let w = (first..last)
                .map(|k| {
                    let lo = a.max(k as f64);
                    let hi = b.min((k + 1) as f64);
                    ((hi - lo) / scale) as f32
                })
                .collect();
            (first, w)
        })
        .collect()
}

/// The next level below `img`: half its size (rounded down, at least 1) by the weighted box
/// filter described in the module documentation, quantised to `encoding`.
#[must_use]
pub fn reduce(img: &Image, encoding: Encoding) -> Image {
    let (w, h) = level_size(img.width(), img.height(), 1);
    let wx = box_weights(img.width(), w);
    let wy = box_weights(img.height(), h);
    let mut out = Vec::with_capacity(w as usize * h as usize);
    for (y0, ky) in &wy {
        for (x0, kx) in &wx {
            let mut acc = Vec4::ZERO;
            for (dy, &fy) in ky.iter().enumerate() {
                for (dx, &fx) in kx.iter().enumerate() {
                    acc += img.texel(x0 + dx as u32, y0 + dy as u32) * (fx * fy);
                }
            }
            out.push(encoding.quantize(acc));
        }
    }
    // w, h >= 1 and out has w*h texels by construction.
    Image::from_texels_unchecked(w, h, out)
}

/// The full chain below `base`, base first, down to 1x1.
#[must_use]
pub fn generate(base: Image, encoding: Encoding) -> Vec<Image> {
    let n = level_count(base.width(), base.height());
    let mut levels = Vec::with_capacity(n as usize);
    let mut last = base;
    while levels.len() + 1 < n as usize {
        let next = reduce(&last, encoding);
        levels.push(std::mem::replace(&mut last, next));
    }
    levels.push(last);
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_sizes_follow_the_spec_for_odd_sizes() {
        // 37x10: 37,18,9,4,2,1 and 10,5,2,1,1,1 (section 8.14.3).
        let sizes: Vec<_> = (0..level_count(37, 10))
            .map(|l| level_size(37, 10, l))
            .collect();
        assert_eq!(
            sizes,
            vec![(37, 10), (18, 5), (9, 2), (4, 1), (2, 1), (1, 1)]
        );
        assert_eq!(level_count(1, 1), 1);
        assert_eq!(level_count(1024, 1), 11);
        assert_eq!(level_count(1023, 3), 10);
        assert_eq!(level_size(5, 5, 40), (1, 1));
    }

    #[test]
    fn even_reduction_is_the_2x2_average() {
        let img = Image::from_fn(4, 2, |i, j| Vec4::splat((i + 4 * j) as f32)).unwrap();
        let r = reduce(&img, Encoding::Float32);
        assert_eq!((r.width(), r.height()), (2, 1));
        // (0+1+4+5)/4 and (2+3+6+7)/4
        assert_eq!(r.texel(0, 0), Vec4::splat(2.5));
        assert_eq!(r.texel(1, 0), Vec4::splat(4.5));
    }

    #[test]
    fn odd_reduction_weights_three_texels_and_keeps_the_mean() {
        // 3 -> 1: all three texels weigh 1/3; 5 -> 2: weights (2/5, 2/5, 1/5) and (1/5, 2/5, 2/5).
        let w = box_weights(5, 2);
        assert_eq!(w[0].0, 0);
        let expect0 = [0.4, 0.4, 0.2];
        for (a, b) in w[0].1.iter().zip(expect0) {
            assert!((a - b).abs() < 1e-6);
        }
        assert_eq!(w[1].0, 2);
        let img = Image::from_fn(7, 3, |i, j| Vec4::splat((i * i + j) as f32)).unwrap();
        let r = reduce(&img, Encoding::Float32);
        assert_eq!((r.width(), r.height()), (3, 1));
        let mean = |im: &Image| {
            im.texels().iter().map(|t| t.x as f64).sum::<f64>() / im.texels().len() as f64
        };
        assert!(
            (mean(&img) - mean(&r)).abs() < 1e-4,
            "{} vs {}",
            mean(&img),
            mean(&r)
        );
    }

    #[test]
    fn srgb_levels_average_in_linear_light() {
        // Black and white sRGB texels average to linear 0.5, which sRGB-encodes as 188,
        // not the 128 a naive average of the encoded values gives.
        let img =
            Image::from_fn(2, 1, |i, _| Vec4::new(i as f32, i as f32, i as f32, 1.0)).unwrap();
        let r = reduce(&img, Encoding::Srgb8);
        let enc = (crate::texture::srgb::linear_to_srgb(r.texel(0, 0).x) * 255.0).round();
        assert_eq!(enc, 188.0);
    }

    #[test]
    fn chain_storage_is_within_four_thirds() {
        let base = Image::filled(256, 64, Vec4::ONE).unwrap();
        let chain = generate(base, Encoding::Unorm8);
        let total: usize = chain.iter().map(|l| l.len()).sum();
        assert!(total as f64 <= 256.0 * 64.0 * 4.0 / 3.0 + 16.0, "{total}");
        assert_eq!(chain.len(), 9);
    }
}
