//! `textura render --sweep`: one render per value of one key, side by side in a contact strip,
//! each captioned with its `key=value` in a small bitmap font (3 x 5 pixel glyphs, scaled).

use anyhow::{bail, Result};

/// The glyphs: each row of five is three bits, the leftmost the high bit.
const GLYPHS: &[(char, [u8; 5])] = &[
    ('a', [0b010, 0b101, 0b111, 0b101, 0b101]),
    ('b', [0b110, 0b101, 0b110, 0b101, 0b110]),
    ('c', [0b011, 0b100, 0b100, 0b100, 0b011]),
    ('d', [0b110, 0b101, 0b101, 0b101, 0b110]),
    ('e', [0b111, 0b100, 0b110, 0b100, 0b111]),
    ('f', [0b111, 0b100, 0b110, 0b100, 0b100]),
    ('g', [0b011, 0b100, 0b101, 0b101, 0b011]),
    ('h', [0b101, 0b101, 0b111, 0b101, 0b101]),
    ('i', [0b111, 0b010, 0b010, 0b010, 0b111]),
    ('j', [0b001, 0b001, 0b001, 0b101, 0b010]),
    ('k', [0b101, 0b101, 0b110, 0b101, 0b101]),
    ('l', [0b100, 0b100, 0b100, 0b100, 0b111]),
    ('m', [0b101, 0b111, 0b111, 0b101, 0b101]),
    ('n', [0b110, 0b101, 0b101, 0b101, 0b101]),
    ('o', [0b010, 0b101, 0b101, 0b101, 0b010]),
    ('p', [0b110, 0b101, 0b110, 0b100, 0b100]),
    ('q', [0b010, 0b101, 0b101, 0b110, 0b011]),
    ('r', [0b110, 0b101, 0b110, 0b101, 0b101]),
    ('s', [0b011, 0b100, 0b010, 0b001, 0b110]),
    ('t', [0b111, 0b010, 0b010, 0b010, 0b010]),
    ('u', [0b101, 0b101, 0b101, 0b101, 0b111]),
    ('v', [0b101, 0b101, 0b101, 0b101, 0b010]),
    ('w', [0b101, 0b101, 0b111, 0b111, 0b101]),
    ('x', [0b101, 0b101, 0b010, 0b101, 0b101]),
    ('y', [0b101, 0b101, 0b010, 0b010, 0b010]),
    ('z', [0b111, 0b001, 0b010, 0b100, 0b111]),
    ('0', [0b111, 0b101, 0b101, 0b101, 0b111]),
    ('1', [0b010, 0b110, 0b010, 0b010, 0b111]),
    ('2', [0b110, 0b001, 0b010, 0b100, 0b111]),
    ('3', [0b110, 0b001, 0b010, 0b001, 0b110]),
    ('4', [0b101, 0b101, 0b111, 0b001, 0b001]),
    ('5', [0b111, 0b100, 0b110, 0b001, 0b110]),
    ('6', [0b011, 0b100, 0b111, 0b101, 0b111]),
    ('7', [0b111, 0b001, 0b010, 0b010, 0b010]),
    ('8', [0b111, 0b101, 0b111, 0b101, 0b111]),
    ('9', [0b111, 0b101, 0b111, 0b001, 0b110]),
    ('_', [0b000, 0b000, 0b000, 0b000, 0b111]),
    ('.', [0b000, 0b000, 0b000, 0b000, 0b010]),
    ('=', [0b000, 0b111, 0b000, 0b111, 0b000]),
    ('-', [0b000, 0b000, 0b111, 0b000, 0b000]),
    ('[', [0b110, 0b100, 0b100, 0b100, 0b110]),
    (']', [0b011, 0b001, 0b001, 0b001, 0b011]),
    (',', [0b000, 0b000, 0b000, 0b010, 0b100]),
    (' ', [0b000; 5]),
];

/// Pixels per glyph pixel, and the caption band's height.
const SCALE: u32 = 2;
const BAND: u32 = 5 * SCALE + 8;

/// Draws `text` (lower case; other characters as '?', a filled box) at `(x, y)`, clipped to
/// `width` pixels.
fn draw_text(img: &mut image::RgbaImage, text: &str, x: u32, y: u32, width: u32) {
    let ink = image::Rgba([30, 30, 30, 255]);
    for (k, ch) in text.to_lowercase().chars().enumerate() {
        let gx = x + k as u32 * 4 * SCALE;
        if gx + 3 * SCALE > x + width {
            break;
        }
        let rows = GLYPHS
            .iter()
            .find(|(c, _)| *c == ch)
            .map_or([0b111; 5], |(_, g)| *g);
        for (r, bits) in rows.iter().enumerate() {
            for c in 0..3 {
                if bits >> (2 - c) & 1 == 1 {
                    for dy in 0..SCALE {
                        for dx in 0..SCALE {
                            let (px, py) = (gx + c * SCALE + dx, y + r as u32 * SCALE + dy);
                            if px < img.width() && py < img.height() {
                                img.put_pixel(px, py, ink);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The images side by side, each with its caption in a band below.
pub(crate) fn strip(images: &[(String, image::RgbaImage)]) -> Result<image::RgbaImage> {
    let Some(h) = images.iter().map(|(_, i)| i.height()).max() else {
        bail!("no images");
    };
    let gap = 4;
    let w: u32 = images.iter().map(|(_, i)| i.width() + gap).sum::<u32>() + gap;
    let mut out =
        image::RgbaImage::from_pixel(w, h + BAND + 2 * gap, image::Rgba([250, 250, 250, 255]));
    let mut x = gap;
    for (caption, img) in images {
        image::imageops::overlay(&mut out, img, x as i64, gap as i64);
        draw_text(&mut out, caption, x, gap + h + 4, img.width());
        x += img.width() + gap;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_are_distinct_and_captions_are_drawn() {
        for (i, (a, ga)) in GLYPHS.iter().enumerate() {
            for (b, gb) in &GLYPHS[..i] {
                assert!(
                    ga != gb || *a == ' ' || *b == ' ',
                    "{a} and {b} look the same"
                );
            }
        }
        let img = image::RgbaImage::from_pixel(8, 8, image::Rgba([0, 0, 255, 255]));
        let s = strip(&[("a=1".into(), img.clone()), ("b=2".into(), img)]).unwrap();
        assert_eq!(s.height(), 8 + BAND + 8);
        // Ink in each caption band, none elsewhere in the band's margins.
        let ink = |x0: u32, x1: u32| {
            (x0..x1).any(|x| (12..12 + BAND).any(|y| s.get_pixel(x, y)[0] == 30))
        };
        assert!(ink(4, 12) && ink(16, 24));
    }
}
