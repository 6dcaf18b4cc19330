//! Level of detail and level selection (GL 4.6 sections 8.14.1, 8.14.3, 8.15).

use super::{MinFilter, MAX_TEXTURE_LOD_BIAS};

/// The scale factor of a polygon fragment, eq. 8.12: the longer of the two texel-space
/// derivative vectors, `max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|)`. A NaN input counts as an
/// infinite footprint.
#[inline]
#[must_use]
pub fn rho(du_dx: f32, dv_dx: f32, du_dy: f32, dv_dy: f32) -> f32 {
    let x = du_dx * du_dx + dv_dx * dv_dx;
    let y = du_dy * du_dy + dv_dy * dv_dy;
    let m = x.max(y);
    if m.is_nan() || x.is_nan() || y.is_nan() {
        f32::INFINITY
    } else {
        m.sqrt()
    }
}

/// The coefficients of [`fast_log2`]'s polynomial (`C[0] + C[1] t + ... + C[7] t^7`).
pub(crate) const FAST_LOG2_C: [f32; 8] = [
    1.442_694_9,
    -0.721_352_76,
    0.480_924_04,
    -0.360_241_98,
    0.287_075_6,
    -0.248_821_81,
    0.234_209_85,
    -0.146_203_54,
];

/// `log2(x)` for positive finite `x`, exact at powers of two and within 2e-7 plus the f32
/// rounding of the result elsewhere: exponent from the bits, `log2(1 + t)` of the mantissa
/// `1 + t` in `[sqrt(1/2), sqrt(2))` as `t * p(t)`, with `p` a degree-7 polynomial fitted at
/// Chebyshev nodes and evaluated by Estrin's scheme (four short chains instead of one long
/// one, no division). Branch-free, so eight of them vectorise (std's `log2` is a library
/// call). 0 gives -inf; +inf and NaN give +inf.
#[inline(always)]
#[must_use]
pub fn fast_log2(x: f32) -> f32 {
    const C: [f32; 8] = FAST_LOG2_C;
    let bits = x.to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let big = m > std::f32::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let e = if big { e + 1 } else { e };
    let t = m - 1.0; // exact: m is within a factor of two of 1
    let (t2, q) = (
        t * t,
        [
            C[0] + C[1] * t,
            C[2] + C[3] * t,
            C[4] + C[5] * t,
            C[6] + C[7] * t,
        ],
    );
    let p = (q[0] + q[1] * t2) + (q[2] + q[3] * t2) * (t2 * t2);
    let r = e as f32 + t * p;
    let r = if x == 0.0 { f32::NEG_INFINITY } else { r };
    if x.is_finite() {
        r
    } else {
        f32::INFINITY
    }
}

/// The square of [`rho`], NaN taken as +inf: what [`lambda_sq`] takes.
#[inline(always)]
#[must_use]
pub fn rho_sq(du_dx: f32, dv_dx: f32, du_dy: f32, dv_dy: f32) -> f32 {
    let x = du_dx * du_dx + dv_dx * dv_dx;
    let y = du_dy * du_dy + dv_dy * dv_dy;
    let m = if x > y { x } else { y };
    if x.is_nan() || y.is_nan() {
        f32::INFINITY
    } else {
        m
    }
}

/// [`lambda`] from `rho^2`: `log2(rho) = log2(rho^2) / 2`, which spares the square root.
#[inline(always)]
#[must_use]
pub fn lambda_sq(rho_sq: f32, bias: f32, min_lod: f32, max_lod: f32) -> f32 {
    let l = 0.5 * fast_log2(rho_sq) + bias.clamp(-MAX_TEXTURE_LOD_BIAS, MAX_TEXTURE_LOD_BIAS);
    l.max(min_lod).min(max_lod)
}

/// Eqs. 8.8-8.10: `lambda = clamp(log2(rho) + clamp(bias, -MAX_BIAS, MAX_BIAS), min_lod, max_lod)`.
/// `bias` is the sum of the texture's, the texture unit's and any other bias.
#[inline]
#[must_use]
pub fn lambda(rho: f32, bias: f32, min_lod: f32, max_lod: f32) -> f32 {
    lambda_sq(rho * rho, bias, min_lod, max_lod)
}

/// Which level(s) a lookup reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Levels {
    /// Magnification (`lambda <= 0`): the base level with the mag filter.
    Magnify,
    /// Minification from one level.
    One(u32),
    /// Minification blending two levels: `(1 - f)*tau(d1) + f*tau(d2)` (eqs. 8.16, 8.17).
    Two(u32, u32, f32),
}

/// The level `*_MIPMAP_NEAREST` reads at `bl = base + lambda` (lambda > 0) with last level
/// `q`: `ceil(bl + 1/2) - 1` (the preferred rounding of eq. 8.15), or `q` beyond `q + 1/2`
/// (and for a NaN `bl`). As a float, a whole number, so that eight lanes compare it without
/// a conversion ([`select`] converts it).
#[inline(always)]
#[must_use]
pub fn nearest_mip_level(bl: f32, q: u32) -> f32 {
    // Both sides formed, then chosen: a select, which eight lanes vectorise.
    let (rounded, last) = ((bl + 0.5).ceil() - 1.0, q as f32);
    if bl <= last + 0.5 {
        rounded
    } else {
        last
    }
}

/// Section 8.14.3: the level(s) for `lambda` with filter `min`, base level `base` and last
/// level `q`. `lambda <= 0` means magnification (section 8.15).
///
/// NEAREST and LINEAR read `base`; `*_MIPMAP_NEAREST` take `ceil(base + lambda + 1/2) - 1`
/// (the preferred rounding of eq. 8.15) or `q` beyond it; `*_MIPMAP_LINEAR` blend
/// `floor(base + lambda)` and the next level by `frac(lambda)`, or take `q` alone beyond it.
#[inline(always)]
#[must_use]
pub fn select(lambda: f32, min: MinFilter, base: u32, q: u32) -> Levels {
    if lambda <= 0.0 {
        return Levels::Magnify;
    }
    let bl = base as f32 + lambda;
    match min {
        MinFilter::Nearest | MinFilter::Linear => Levels::One(base),
        MinFilter::NearestMipmapNearest | MinFilter::LinearMipmapNearest => {
            Levels::One(nearest_mip_level(bl, q) as u32)
        }
        MinFilter::NearestMipmapLinear | MinFilter::LinearMipmapLinear => {
            if bl >= q as f32 {
                Levels::One(q)
            } else {
                let d1 = bl.floor() as u32;
                Levels::Two(d1, d1 + 1, lambda.fract())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_log2_matches_std() {
        let mut worst = 0.0f64;
        let mut x = 1e-6f32;
        while x < 1e6 {
            worst = worst.max((fast_log2(x) as f64 - (x as f64).log2()).abs());
            x *= 1.0007;
        }
        assert!(worst < 3e-6, "{worst}");
        // Near 1 the result is small and its own rounding tiny: the polynomial's error shows.
        let mut near = 0.0f64;
        for k in 0..100_000 {
            let x = 0.7 + 0.7 * k as f32 / 100_000.0;
            near = near.max((fast_log2(x) as f64 - (x as f64).log2()).abs());
        }
        assert!(near < 2e-7, "{near}");
        for k in -20..20 {
            assert_eq!(fast_log2((k as f32).exp2()), k as f32);
        }
        assert_eq!(fast_log2(0.0), f32::NEG_INFINITY);
        assert_eq!(fast_log2(f32::INFINITY), f32::INFINITY);
    }

    #[test]
    fn rho_is_the_longer_derivative() {
        assert_eq!(rho(3.0, 4.0, 1.0, 0.0), 5.0);
        assert_eq!(rho(0.0, 1.0, 0.0, 2.0), 2.0);
        assert_eq!(rho(f32::NAN, 0.0, 0.0, 0.0), f32::INFINITY);
    }

    #[test]
    fn lambda_applies_bias_then_clamps() {
        assert_eq!(lambda(4.0, 0.0, -1000.0, 1000.0), 2.0);
        assert_eq!(lambda(4.0, 1.0, -1000.0, 1000.0), 3.0);
        assert_eq!(
            lambda(4.0, 100.0, -1000.0, 1000.0),
            2.0 + MAX_TEXTURE_LOD_BIAS
        );
        assert_eq!(lambda(4.0, 0.0, 0.0, 1.5), 1.5);
        assert_eq!(lambda(0.0, 0.0, -1000.0, 1000.0), -1000.0);
        assert_eq!(lambda(f32::INFINITY, 0.0, -1000.0, 1000.0), 1000.0);
    }

    #[test]
    fn level_selection_table() {
        use Levels::*;
        use MinFilter::*;
        // Preferred rounding: lambda 0.5 -> ceil(1.0) - 1 = level 0; just above -> level 1.
        assert_eq!(select(0.5, NearestMipmapNearest, 0, 10), One(0));
        assert_eq!(select(0.5001, NearestMipmapNearest, 0, 10), One(1));
        assert_eq!(select(1.49, LinearMipmapNearest, 0, 10), One(1));
        assert_eq!(select(20.0, LinearMipmapNearest, 0, 10), One(10));
        assert_eq!(select(1.25, LinearMipmapLinear, 0, 10), Two(1, 2, 0.25));
        assert_eq!(select(9.5, NearestMipmapLinear, 0, 10), Two(9, 10, 0.5));
        assert_eq!(select(10.0, NearestMipmapLinear, 0, 10), One(10));
        assert_eq!(select(1.25, LinearMipmapLinear, 2, 10), Two(3, 4, 0.25));
        assert_eq!(select(3.0, Linear, 2, 10), One(2));
        assert_eq!(select(0.0, LinearMipmapLinear, 0, 10), Magnify);
        assert_eq!(select(-3.0, Nearest, 0, 10), Magnify);
    }
}
