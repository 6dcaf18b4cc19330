//! The framebuffer: RGBA8 colour and f32 depth, GL's row order (row 0 at the bottom).

use glam::Vec4;
use rayon::prelude::*;

use super::raster::{Setup, LANES};
use crate::error::{Error, Result};
use crate::texture::{io, BaseFormat, Encoding, Image, Texture};

/// Pixels per task when clearing (a clear is as parallel as the draw after it).
const CLEAR_CHUNK: usize = 1 << 16;

/// Largest accepted width or height.
pub const MAX_SIZE: u32 = 16384;

/// An RGBA8 colour buffer and an f32 depth buffer. Row 0 is the bottom row, as in GL's window
/// coordinates; [`Framebuffer::save_png`] writes the top row first.
#[derive(Clone, Debug)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    pub(crate) color: Vec<[u8; 4]>,
    /// The float colours of an RGBA32F colour buffer (empty for RGBA8).
    pub(crate) hdr: Vec<[f32; 4]>,
    pub(crate) depth: Vec<f32>,
    /// The triangle list that draws into this framebuffer set up into, kept from draw to
    /// draw ([`SetupList`]).
    pub(crate) setups: SetupList,
}

/// The list of set-up triangles a draw fills ([`super::draw`]), kept by its framebuffer so
/// that the next draw writes only what it sets up: a [`Setup`] is a kilobyte, of which a
/// draw writes its corners and the attribute slots it reads (a few cache lines), and a list
/// made afresh per draw had to be written whole first (zeroed: a tenth of a lit sphere's
/// frame, in memory traffic). The slots a draw does not set up keep an earlier draw's
/// values and are never read. A clone starts empty; at most [`SetupList::KEEP`]
/// triangles are kept after a draw.
#[derive(Default)]
pub(crate) struct SetupList(pub(crate) Vec<Setup>);

impl SetupList {
    /// Triangles kept between draws (16 MiB).
    pub(crate) const KEEP: usize = 1 << 14;
}

impl Clone for SetupList {
    fn clone(&self) -> Self {
        SetupList::default()
    }
}

impl std::fmt::Debug for SetupList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SetupList({} triangles)", self.0.len())
    }
}

/// Converts a colour in [0, 1] to RGBA8 (GL's unorm conversion: round to nearest); the one
/// encoder of the texture side, [`crate::texture::image::to_unorm8x4`].
pub use crate::texture::image::to_unorm8x4 as to_rgba8;

/// What a clear of the colour buffer to `c` stores (also for [`super::Clear`]).
#[inline]
pub(crate) fn clear_value_color(c: Vec4) -> [u8; 4] {
    to_rgba8(c)
}

/// What a clear of the depth buffer to `d` stores (also for [`super::Clear`]).
#[inline]
pub(crate) fn clear_value_depth(d: f32) -> f32 {
    d.clamp(0.0, 1.0)
}

/// Fills `dst` with `v`: a band's clear, before its triangles are drawn (every pixel of
/// every frame). With 32-byte stores where the CPU has AVX2: the baseline build's 16-byte
/// stores were an eighth of the receding floor's instructions at 1024².
pub(crate) fn fill<T: Copy>(dst: &mut [T], v: T) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::simd() {
        // SAFETY: `cpu::simd` found AVX2.
        unsafe { fill_avx2(dst, v) };
        return;
    }
    dst.fill(v);
}

/// [`fill`] compiled for AVX2.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn fill_avx2<T: Copy>(dst: &mut [T], v: T) {
    dst.fill(v);
}

/// Converts RGBA8 back to [0, 1].
#[inline(always)]
#[must_use]
pub fn from_rgba8(c: [u8; 4]) -> Vec4 {
    Vec4::new(c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32) / 255.0
}

/// [`from_rgba8`] of eight pixels (a block's lanes), channel by channel: the same division,
/// one vector operation per channel.
#[inline(always)]
pub(crate) fn from_rgba8_lanes(px: &[[u8; 4]; LANES]) -> [[f32; LANES]; 4] {
    let mut d = [[0f32; LANES]; 4];
    for (c, dc) in d.iter_mut().enumerate() {
        for i in 0..LANES {
            dc[i] = f32::from(px[i][c]) / 255.0;
        }
    }
    d
}

impl Framebuffer {
    /// A `width x height` framebuffer cleared to transparent black and depth 1.
    pub fn new(width: u32, height: u32) -> Result<Self> {
        if width == 0 || height == 0 || width > MAX_SIZE || height > MAX_SIZE {
            return Err(Error::invalid(
                "framebuffer size",
                format!("{width}x{height} is outside 1..={MAX_SIZE} on a side"),
            ));
        }
        let n = width as usize * height as usize;
        Ok(Framebuffer {
            width,
            height,
            color: vec![[0; 4]; n],
            hdr: Vec::new(),
            depth: vec![1.0; n],
            setups: SetupList::default(),
        })
    }

    /// A framebuffer whose colour buffer is RGBA32F (GL's float colour buffer: fragment
    /// colours are not clamped, blending is in float). Its RGBA8 plane holds the clamped
    /// conversion, so every reader of RGBA8 pixels still works.
    pub fn new_hdr(width: u32, height: u32) -> Result<Self> {
        let mut fb = Framebuffer::new(width, height)?;
        fb.hdr = vec![[0.0, 0.0, 0.0, 0.0]; fb.color.len()];
        Ok(fb)
    }

    /// Whether the colour buffer is RGBA32F.
    #[must_use]
    pub fn is_hdr(&self) -> bool {
        !self.hdr.is_empty()
    }

    /// One pixel's colour as floats (x from the left, y from the bottom): the float value of
    /// an RGBA32F buffer, the 8-bit value / 255 otherwise.
    #[must_use]
    pub fn pixel_f32(&self, x: u32, y: u32) -> Vec4 {
        let k = y as usize * self.width as usize + x as usize;
        if self.is_hdr() {
            Vec4::from_array(self.hdr[k])
        } else {
            from_rgba8(self.color[k])
        }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// glClear of the colour buffer with glClearColor `c`.
    pub fn clear_color(&mut self, c: Vec4) {
        let v = clear_value_color(c);
        self.color
            .par_chunks_mut(CLEAR_CHUNK)
            .for_each(|ch| ch.fill(v));
        self.hdr
            .par_chunks_mut(CLEAR_CHUNK)
            .for_each(|ch| ch.fill(c.to_array()));
    }

    /// glClear of the depth buffer with glClearDepth `d`.
    pub fn clear_depth(&mut self, d: f32) {
        let d = clear_value_depth(d);
        self.depth
            .par_chunks_mut(CLEAR_CHUNK)
            .for_each(|ch| ch.fill(d));
    }

    /// glReadPixels of one pixel (x from the left, y from the bottom).
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        self.color[y as usize * self.width as usize + x as usize]
    }

    /// The depth at one pixel.
    #[must_use]
    pub fn depth_at(&self, x: u32, y: u32) -> f32 {
        self.depth[y as usize * self.width as usize + x as usize]
    }

    /// glReadPixels: the colour buffer, rows bottom first.
    #[must_use]
    pub fn read_pixels(&self) -> &[[u8; 4]] {
        &self.color
    }

    /// glCopyTexImage2D (section 8.6): the rectangle `w x h` at `(x, y)` (from the bottom
    /// left) as a texture image. Row 0 of the image is the rectangle's bottom row, exactly
    /// as GL stores it, so t = 0 is the bottom.
    pub fn copy_to_image(&self, x: u32, y: u32, w: u32, h: u32) -> Result<Image> {
        let img = Image::from_fn(self.width, self.height, |i, j| self.pixel_f32(i, j))?;
        img.sub_image(x, y, w, h)
    }

    /// glCopyTexImage2D into a new texture with the given base format (RGBA8 encoding).
    pub fn copy_to_texture(
        &self,
        x: u32,
        y: u32,
        w: u32,
        h: u32,
        format: BaseFormat,
        mipmaps: bool,
    ) -> Result<Texture> {
        let img = self.copy_to_image(x, y, w, h)?;
        let img = Image::from_fn(w, h, |i, j| format.expand(img.texel(i, j)))?;
        // A float colour buffer copies into a float texture (an RGBA32F internal format).
        let enc = if self.is_hdr() {
            Encoding::Float32
        } else {
            Encoding::Unorm8
        };
        if mipmaps {
            Texture::with_mipmaps(img, format, enc)
        } else {
            Texture::new_2d(vec![img], format, enc)
        }
    }

    /// RGBA8 bytes with the top row first (image-file order).
    #[must_use]
    pub fn to_top_down_rgba(&self) -> Vec<u8> {
        let w = self.width as usize;
        let mut out = Vec::with_capacity(self.color.len() * 4);
        for row in self.color.chunks_exact(w).rev() {
            for p in row {
                out.extend_from_slice(p);
            }
        }
        out
    }

    /// The colour buffer as an image, top row first, times `exposure` (floats: an RGBA32F
    /// buffer's values, an RGBA8 buffer's / 255). Alpha is 1 unless `keep_alpha`.
    #[must_use]
    pub fn to_image(&self, exposure: f32, keep_alpha: bool) -> Image {
        Image::from_fn(self.width, self.height, |i, j| {
            let c = self.pixel_f32(i, self.height - 1 - j);
            (c.truncate() * exposure).extend(if keep_alpha { c.w } else { 1.0 })
        })
        .expect("the framebuffer's own size")
    }

    /// Writes the colour buffer as the file `path`'s extension names: `.png` (the values
    /// times `exposure`, clamped, 8-bit; exactly [`Framebuffer::save_png`] when the buffer is
    /// RGBA8 and `exposure` is 1), `.exr` or `.hdr` (floats times `exposure`, unclamped).
    pub fn save(&self, path: &std::path::Path, keep_alpha: bool, exposure: f32) -> Result<()> {
        match io::FileKind::of(path) {
            Some(io::FileKind::Png) | None if !self.is_hdr() && exposure == 1.0 => {
                self.save_png(path, keep_alpha)
            }
            Some(io::FileKind::Png) | None => {
                io::save_png(path, &self.to_image(exposure, keep_alpha), Encoding::Unorm8)
            }
            Some(_) => io::save_image(
                path,
                &self.to_image(exposure, keep_alpha),
                Encoding::Float32,
            ),
        }
    }

    /// Writes the colour buffer as PNG, top row first, through a temporary file. Opaque, as a
    /// window shows the colour buffer (its alpha is not transparency on screen), unless
    /// `keep_alpha`, which stores the buffer's alpha too.
    pub fn save_png(&self, path: &std::path::Path, keep_alpha: bool) -> Result<()> {
        let mut bytes = self.to_top_down_rgba();
        if !keep_alpha {
            bytes.chunks_exact_mut(4).for_each(|p| p[3] = 255);
        }
        io::write_atomically(path, |w| io::encode_png(w, self.width, self.height, &bytes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unorm_conversion_rounds_and_clamps() {
        for k in 0..=1020 {
            let v = k as f32 / 1020.0;
            let want = (v * 255.0).round() as u8;
            assert_eq!(to_rgba8(Vec4::splat(v)), [want; 4], "{v}");
        }
        assert_eq!(
            to_rgba8(Vec4::new(-1.0, 2.0, 0.5, 1e30)),
            [0, 255, 128, 255]
        );
    }

    #[test]
    fn sizes_are_checked() {
        assert!(Framebuffer::new(0, 10).is_err());
        assert!(Framebuffer::new(100000, 10).is_err());
        assert!(Framebuffer::new(3, 2).is_ok());
    }

    #[test]
    fn copy_keeps_gl_row_order() {
        let mut fb = Framebuffer::new(4, 4).unwrap();
        fb.color[0] = [255, 0, 0, 255]; // bottom-left
        let img = fb.copy_to_image(0, 0, 2, 2).unwrap();
        assert_eq!(img.texel(0, 0), Vec4::new(1.0, 0.0, 0.0, 1.0));
        let png = fb.to_top_down_rgba();
        assert_eq!(
            &png[12 * 4..12 * 4 + 4],
            &[255, 0, 0, 255],
            "bottom-left is the last row's first pixel in a PNG"
        );
        assert!(fb.copy_to_image(3, 3, 2, 2).is_err());
    }
}
