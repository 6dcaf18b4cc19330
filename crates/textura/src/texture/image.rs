//! One texture image (one mipmap level of one face): a rectangle of texels.

use glam::Vec4;

use crate::error::{Error, Result};

/// A rectangle of RGBA texels, row 0 first, stored as linear-light `f32` (one [`Vec4`] per
/// texel, 16-byte aligned, so a bilinear fetch is four aligned SIMD loads).
///
/// Texel `(i, j)` is column `i` of row `j`; it covers `[i, i+1) x [j, j+1)` in texel space,
/// so its centre is at `s = (i + 0.5) / width`, `t = (j + 0.5) / height`. Row 0 is `t = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    texels: Vec<Vec4>,
}

impl Image {
    /// An image from its texels, row-major, row 0 first. Fails if the size is zero or the
    /// texel count does not match.
    pub fn new(width: u32, height: u32, texels: Vec<Vec4>) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(Error::invalid(
                "image size",
                format!("{width}x{height} has a zero dimension"),
            ));
        }
        let expected = width as usize * height as usize;
        if texels.len() != expected {
            return Err(Error::invalid(
                "image texels",
                format!(
                    "{} texels given for a {width}x{height} image ({expected} needed)",
                    texels.len()
                ),
            ));
        }
        Ok(Image {
            width,
            height,
            texels,
        })
    }

    /// An image of one colour.
    pub fn filled(width: u32, height: u32, color: Vec4) -> Result<Self> {
        Image::new(width, height, vec![color; width as usize * height as usize])
    }

    /// An image whose texel `(i, j)` is `f(i, j)`.
    pub fn from_fn(width: u32, height: u32, mut f: impl FnMut(u32, u32) -> Vec4) -> Result<Self> {
        let mut texels = Vec::with_capacity(width as usize * height as usize);
        for j in 0..height {
            for i in 0..width {
                texels.push(f(i, j));
            }
        }
        Image::new(width, height, texels)
    }

    /// Width in texels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// All texels, row-major, row 0 first.
    #[must_use]
    pub fn texels(&self) -> &[Vec4] {
        &self.texels
    }

    /// Mutable access to the texels.
    pub fn texels_mut(&mut self) -> &mut [Vec4] {
        &mut self.texels
    }

    /// The texel at column `i`, row `j`. Panics if out of range (an internal invariant:
    /// the sampler wraps indices before fetching).
    #[inline(always)]
    #[must_use]
    pub fn texel(&self, i: u32, j: u32) -> Vec4 {
        self.texels[j as usize * self.width as usize + i as usize]
    }

    /// The texel at `(i, j)`, which the caller has wrapped into range. Out-of-range indices
    /// are a bug in the caller; they panic rather than read out of bounds.
    #[inline(always)]
    pub(crate) fn texel_wrapped(&self, i: i32, j: i32) -> Vec4 {
        debug_assert!(i >= 0 && j >= 0 && (i as u32) < self.width && (j as u32) < self.height);
        let k = j as usize * self.width as usize + i as usize;
        // One bounds check on the flat index only (the wrap already placed i and j).
        self.texels[k]
    }

    /// A copy of the rectangle `[x, x+w) x [y, y+h)`. Fails if it does not fit.
    pub fn sub_image(&self, x: u32, y: u32, w: u32, h: u32) -> Result<Image> {
        if x.checked_add(w).is_none_or(|e| e > self.width)
            || y.checked_add(h).is_none_or(|e| e > self.height)
        {
            return Err(Error::invalid(
                "rectangle",
                format!(
                    "{w}x{h} at ({x},{y}) does not fit in a {}x{} image",
                    self.width, self.height
                ),
            ));
        }
        Image::from_fn(w, h, |i, j| self.texel(x + i, y + j))
    }

    /// The image with its rows in the opposite order (row 0 becomes the last row).
    #[must_use]
    pub fn flipped_rows(&self) -> Image {
        let w = self.width as usize;
        let mut texels = Vec::with_capacity(self.texels.len());
        for row in self.texels.chunks_exact(w).rev() {
            texels.extend_from_slice(row);
        }
        Image {
            width: self.width,
            height: self.height,
            texels,
        }
    }
}
