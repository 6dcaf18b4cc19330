//! The sRGB transfer functions (IEC 61966-2-1; GL 4.6 section 8.24, eq. 8.18).
//!
//! sRGB-encoded 8-bit textures are decoded to linear light once, when the texture is
//! built, so that filtering and mipmap averaging happen in linear light: the spec's
//! "ideal" order (decode per texel, then filter).

/// sRGB-encoded value in [0, 1] to linear light (eq. 8.18).
///
/// In other words `c/12.92` below 0.04045 and `((c+0.055)/1.055)^2.4` above.
#[must_use]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light in [0, 1] to the sRGB encoding (the inverse of [`srgb_to_linear`]).
/// Values outside [0, 1] are clamped first.
#[must_use]
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = l.clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// The 256-entry decode table for 8-bit sRGB texels.
pub(crate) fn decode_table() -> [f32; 256] {
    let mut t = [0.0; 256];
    for (i, v) in t.iter_mut().enumerate() {
        *v = srgb_to_linear(i as f32 / 255.0);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_every_8bit_value() {
        for i in 0..=255u32 {
            let c = i as f32 / 255.0;
            let back = (linear_to_srgb(srgb_to_linear(c)) * 255.0).round() as u32;
            assert_eq!(back, i, "8-bit value {i} did not survive decode/encode");
        }
    }

    #[test]
    fn known_values() {
        // 0.5 sRGB is 0.214041 linear (from the formula in f64).
        let expect = ((0.5f64 + 0.055) / 1.055).powf(2.4) as f32;
        assert!((srgb_to_linear(0.5) - expect).abs() < 1e-6);
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(0.04) - 0.04 / 12.92).abs() < 1e-9);
    }
}
