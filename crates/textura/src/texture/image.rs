//! One texture image (one mipmap level of one face): a rectangle of texels.

use std::borrow::Cow;
use std::sync::LazyLock;

use glam::Vec4;

use super::format::Encoding;
use super::srgb;
use crate::error::{Error, Result};

/// How an image holds its texels: the encoding's own storage, so an 8-bit texture costs four
/// bytes a texel (a quarter of f32) and more of it stays in cache while sampling.
#[derive(Clone, Debug, PartialEq)]
enum Storage {
    /// Linear-light f32 RGBA.
    F32(Vec<Vec4>),
    /// RGBA8 unorm: `v / 255` per channel, and its quads for LINEAR under REPEAT.
    Unorm8(Vec<[u8; 4]>, Quads),
    /// sRGB8 colour with linear 8-bit alpha, and its decoded copy for the float kernels.
    Srgb8(Vec<[u8; 4]>, Decoded),
}

/// The linear-light f32 copy of an sRGB image ([`Image::stored`]), made the first time the
/// eight-lane float kernels read the image, for images of at most [`DECODED_MAX_TEXELS`]
/// texels (16 MB of copy): every texel [`Image::texel`]'s decode table gives, so filtering
/// the copy gives the same numbers. It spares three table gathers per texel read (one per
/// colour channel), and LINEAR reads a row's two float texels with one 32-byte load per lane.
type Decoded = super::Cached<Option<Box<[Vec4]>>>;

/// sRGB images above this many texels keep the table lookups (a copy of four times the size
/// is not worth it for the few frames a huge texture is sampled in).
const DECODED_MAX_TEXELS: usize = 1 << 20;

/// The decoded copy of sRGB texels `t`, or `None` above [`DECODED_MAX_TEXELS`].
#[cold]
#[inline(never)]
fn decoded_copy(t: &[[u8; 4]]) -> Option<Box<[Vec4]>> {
    #[cfg(test)]
    if NO_DECODED_COPY.get() {
        return None;
    }
    (t.len() <= DECODED_MAX_TEXELS).then(|| decode_srgb_all(t).into_boxed_slice())
}

/// The four texels LINEAR reads with its first texel at `(i, j)` under REPEAT on both axes
/// of a power-of-two image: `(i, j)`, `(i + 1, j)`, `(i, j + 1)`, `(i + 1, j + 1)`, the
/// indices wrapped (eq. 8.11's `i1 = i0 + 1`, `j1 = j0 + 1` and Table 8.28's REPEAT). Sixteen
/// bytes on a sixteen-byte boundary: one load per lane reads all four (a row's two texels
/// took one load per row, and the second row's wrap its own arithmetic).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(16))]
pub(crate) struct Quad(pub(crate) [[u8; 4]; 4]);

/// An RGBA8 image's [`Quad`] at every texel ([`Image::repeat_quads`]), made the first time a
/// sampler of the fused eight-lane lookup's kind binds the image with REPEAT
/// (`sampler::chain8`), for power-of-two images of at most [`QUADS_MAX_TEXELS`] texels (16 MB
/// of copy, four times the image).
type Quads = super::Cached<Option<Box<[Quad]>>>;

/// The largest image given [`Quad`]s: 1024 x 1024 texels.
const QUADS_MAX_TEXELS: usize = 1 << 20;

/// The [`Quad`]s of a `w` x `h` image with texels `t` (sides powers of two), or `None` above
/// [`QUADS_MAX_TEXELS`].
#[cold]
#[inline(never)]
fn quads(t: &[[u8; 4]], w: u32, h: u32) -> Option<Box<[Quad]>> {
    #[cfg(test)]
    if NO_QUADS.get() {
        return None;
    }
    if t.len() > QUADS_MAX_TEXELS {
        return None;
    }
    let (w, h) = (w as usize, h as usize);
    let mut q = Vec::with_capacity(t.len());
    for j in 0..h {
        let (row, next) = (&t[j * w..][..w], &t[(j + 1) % h * w..][..w]);
        for i in 0..w {
            let i1 = (i + 1) % w;
            q.push(Quad([row[i], row[i1], next[i], next[i1]]));
        }
    }
    Some(q.into_boxed_slice())
}

#[cfg(test)]
thread_local! {
    /// Set by tests that check the kernels' table lookups (the path of images too large for
    /// a copy): sRGB images first read on this thread while it is set make no copy.
    pub(crate) static NO_DECODED_COPY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Set by tests that check the fixed-point kernels' texel reads (the path of images too
    /// large for quads): RGBA8 images first read on this thread while it is set make none.
    pub(crate) static NO_QUADS: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// The 8-bit unorm decode, `v * (1/255)`: exact for 0 and 255, and within half an ulp of
/// `v/255` otherwise. Every 8-bit value in textura is decoded by this one function.
#[inline(always)]
#[must_use]
pub fn unorm8(v: u8) -> f32 {
    v as f32 * (1.0 / 255.0)
}

/// The 8-bit unorm encode: `round(clamp(c, 0, 1) * 255)`.
#[inline]
#[must_use]
pub fn to_unorm8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Four channels in [0, 1] to RGBA8 with GL's unorm conversion (section 2.3.5.2, round to
/// nearest): `trunc(min(max(c, 0), 1) * 255 + 1/2)`, NaN giving 0. The framebuffer and the
/// sampler's RGBA8 output both use it (the AVX2 form is `sampler::simd::store_rgba8`).
#[inline(always)]
#[must_use]
pub fn to_unorm8x4(c: Vec4) -> [u8; 4] {
    // round(clamp(c, 0, 1) * 255): the value is in [0.5, 255.5], so truncation is the rounding.
    let v = c.clamp(Vec4::ZERO, Vec4::ONE) * 255.0 + 0.5;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64. Truncate four lanes and pack them to bytes at once
        // (the per-lane `as u8` is a saturating conversion that costs far more).
        unsafe {
            let i = _mm_cvttps_epi32(v.into());
            let b = _mm_packus_epi16(_mm_packs_epi32(i, i), _mm_setzero_si128());
            (_mm_cvtsi128_si32(b) as u32).to_le_bytes()
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [v.x as u8, v.y as u8, v.z as u8, v.w as u8]
    }
}

/// [`to_unorm8x4`] of eight colours given channel by channel (`c[0]` the reds of the eight,
/// then greens, blues, alphas): the same numbers, eight texels at a time.
#[inline(always)]
#[must_use]
pub fn to_unorm8x4_lanes(c: &[[f32; 8]; 4]) -> [[u8; 4]; 8] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; the loads read 8 floats of each array, the stores
        // write the 32 bytes of `out`.
        // The operations of `to_unorm8x4` (glam's clamp is maxps then minps) on 4 lanes.
        // (Functions, not closures: closures were left out of line in the samplers' stores.)
        #[inline(always)]
        unsafe fn q(p: *const f32) -> __m128i {
            // SAFETY: the caller's pointer has 4 floats; SSE2 is part of x86-64.
            unsafe {
                let v = _mm_min_ps(
                    _mm_max_ps(_mm_loadu_ps(p), _mm_setzero_ps()),
                    _mm_set1_ps(1.0),
                );
                _mm_cvttps_epi32(_mm_add_ps(
                    _mm_mul_ps(v, _mm_set1_ps(255.0)),
                    _mm_set1_ps(0.5),
                ))
            }
        }
        #[inline(always)]
        unsafe fn ch(c: &[f32; 8]) -> __m128i {
            // SAFETY: both halves of the 8 floats; SSE2 is part of x86-64.
            unsafe { _mm_packs_epi32(q(c.as_ptr()), q(c.as_ptr().add(4))) }
        }
        unsafe {
            // Bytes r0..r7 g0..g7 and b0..b7 a0..a7, then interleaved to r0 g0 b0 a0 ...
            let (rg, ba) = (
                _mm_packus_epi16(ch(&c[0]), ch(&c[1])),
                _mm_packus_epi16(ch(&c[2]), ch(&c[3])),
            );
            let rg = _mm_unpacklo_epi8(rg, _mm_srli_si128::<8>(rg));
            let ba = _mm_unpacklo_epi8(ba, _mm_srli_si128::<8>(ba));
            let mut out = [[0u8; 4]; 8];
            let o = out.as_mut_ptr() as *mut __m128i;
            _mm_storeu_si128(o, _mm_unpacklo_epi16(rg, ba));
            _mm_storeu_si128(o.add(1), _mm_unpackhi_epi16(rg, ba));
            out
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::array::from_fn(|i| to_unorm8x4(Vec4::new(c[0][i], c[1][i], c[2][i], c[3][i])))
    }
}

static SRGB_LUT: LazyLock<[f32; 256]> = LazyLock::new(srgb::decode_table);

#[inline(always)]
fn decode_unorm(t: [u8; 4]) -> Vec4 {
    Vec4::new(t[0] as f32, t[1] as f32, t[2] as f32, t[3] as f32) * (1.0 / 255.0)
}

/// Every texel of `t` decoded ([`decode_srgb`]).
fn decode_srgb_all(t: &[[u8; 4]]) -> Vec<Vec4> {
    let lut = &*SRGB_LUT;
    t.iter().map(|&c| decode_srgb(lut, c)).collect()
}

#[inline(always)]
fn decode_srgb(lut: &[f32; 256], t: [u8; 4]) -> Vec4 {
    Vec4::new(
        lut[t[0] as usize],
        lut[t[1] as usize],
        lut[t[2] as usize],
        unorm8(t[3]),
    )
}

/// An image's texels as stored ([`Image::stored`]): RGBA8 unorm, sRGB8 colour with its
/// decode table (alpha linear), or f32.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Stored<'a> {
    /// Unorm bytes, decoded as [`unorm8`].
    Unorm8(&'a [[u8; 4]]),
    /// sRGB-encoded colour bytes and the table decoding them; alpha as [`unorm8`].
    Srgb8(&'a [[u8; 4]], &'a [f32; 256]),
    /// Linear f32.
    F32(&'a [Vec4]),
}

/// A rectangle of RGBA texels, row 0 first. Texels read back as linear-light `f32` whatever
/// the storage ([`Image::encoded`] packs 8-bit images to four bytes a texel).
///
/// Texel `(i, j)` is column `i` of row `j`; it covers `[i, i+1) x [j, j+1)` in texel space,
/// so its centre is at `s = (i + 0.5) / width`, `t = (j + 0.5) / height`. Row 0 is `t = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    storage: Storage,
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
            storage: Storage::F32(texels),
        })
    }

    /// An image from texels the caller has counted: `width, height >= 1` and
    /// `texels.len() == width * height` (checked in debug builds).
    pub(crate) fn from_texels_unchecked(width: u32, height: u32, texels: Vec<Vec4>) -> Self {
        debug_assert!(width > 0 && height > 0 && texels.len() == width as usize * height as usize);
        Image {
            width,
            height,
            storage: Storage::F32(texels),
        }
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

    /// The image stored in `encoding`: 8-bit encodings round each channel (sRGB-encoding the
    /// colour first), `Float32` keeps the values. Already so stored: returned as it is.
    #[must_use]
    pub fn encoded(self, encoding: Encoding) -> Image {
        let storage = match (encoding, self.storage) {
            (Encoding::Float32, Storage::F32(t)) => Storage::F32(t),
            (Encoding::Unorm8, Storage::Unorm8(t, q)) => Storage::Unorm8(t, q),
            (Encoding::Srgb8, Storage::Srgb8(t, d)) => Storage::Srgb8(t, d),
            (enc, st) => {
                let img = Image {
                    width: self.width,
                    height: self.height,
                    storage: st,
                };
                let t = img.texels();
                match enc {
                    Encoding::Float32 => Storage::F32(t.into_owned()),
                    Encoding::Unorm8 => Storage::Unorm8(
                        t.iter().map(|c| c.to_array().map(to_unorm8)).collect(),
                        Quads::default(),
                    ),
                    Encoding::Srgb8 => Storage::Srgb8(
                        t.iter()
                            .map(|c| {
                                [
                                    to_unorm8(srgb::linear_to_srgb(c.x)),
                                    to_unorm8(srgb::linear_to_srgb(c.y)),
                                    to_unorm8(srgb::linear_to_srgb(c.z)),
                                    to_unorm8(c.w),
                                ]
                            })
                            .collect(),
                        Decoded::default(),
                    ),
                }
            }
        };
        Image {
            width: self.width,
            height: self.height,
            storage,
        }
    }

    /// The packed texels of an RGBA8 unorm image (for the SIMD kernels).
    #[inline(always)]
    pub(crate) fn unorm8_texels(&self) -> Option<&[[u8; 4]]> {
        match &self.storage {
            Storage::Unorm8(t, _) => Some(t),
            _ => None,
        }
    }

    /// The stored texels, for the float eight-lane kernels (`sampler::float8`): as they are
    /// (with the sRGB decode table that [`Image::texel`] uses), or for an sRGB image of at
    /// most `DECODED_MAX_TEXELS` texels its decoded f32 copy, made on the first call.
    #[inline(always)]
    pub(crate) fn stored(&self) -> Stored<'_> {
        match &self.storage {
            Storage::Unorm8(t, _) => Stored::Unorm8(t),
            Storage::Srgb8(t, d) => match d.get_or_init(|| decoded_copy(t)) {
                Some(f) => Stored::F32(f),
                None => Stored::Srgb8(t, &SRGB_LUT),
            },
            Storage::F32(t) => Stored::F32(t),
        }
    }

    /// The image's [`Quad`]s, made on the first call: for an RGBA8 image with power-of-two
    /// sides of at most [`QUADS_MAX_TEXELS`] texels, else `None`.
    pub(crate) fn repeat_quads(&self) -> Option<&[Quad]> {
        let (w, h) = (self.width, self.height);
        match &self.storage {
            Storage::Unorm8(t, q) if w.is_power_of_two() && h.is_power_of_two() => {
                q.get_or_init(|| quads(t, w, h)).as_deref()
            }
            _ => None,
        }
    }

    /// The stored bytes of an 8-bit image (unorm or sRGB-encoded colour), RGBA per texel, as
    /// glTexImage2D would take them; None for a float image.
    #[must_use]
    pub fn stored_bytes(&self) -> Option<&[[u8; 4]]> {
        match &self.storage {
            Storage::Unorm8(t, _) | Storage::Srgb8(t, _) => Some(t),
            Storage::F32(_) => None,
        }
    }

    /// How the texels are stored.
    #[must_use]
    pub fn encoding(&self) -> Encoding {
        match self.storage {
            Storage::F32(_) => Encoding::Float32,
            Storage::Unorm8(..) => Encoding::Unorm8,
            Storage::Srgb8(..) => Encoding::Srgb8,
        }
    }

    /// Bytes of texel storage.
    #[must_use]
    pub fn byte_size(&self) -> usize {
        match &self.storage {
            Storage::F32(t) => t.len() * 16,
            Storage::Unorm8(t, _) | Storage::Srgb8(t, _) => t.len() * 4,
        }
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

    /// All texels as linear-light RGBA, row-major, row 0 first (borrowed when stored as f32).
    #[must_use]
    pub fn texels(&self) -> Cow<'_, [Vec4]> {
        match &self.storage {
            Storage::F32(t) => Cow::Borrowed(t),
            Storage::Unorm8(t, _) => Cow::Owned(t.iter().map(|&c| decode_unorm(c)).collect()),
            Storage::Srgb8(t, _) => Cow::Owned(decode_srgb_all(t)),
        }
    }

    /// Number of texels.
    #[must_use]
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Never true: images have at least one texel.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The texel at column `i`, row `j`. Panics if out of range (an internal invariant:
    /// the sampler wraps indices before fetching).
    #[inline(always)]
    #[must_use]
    pub fn texel(&self, i: u32, j: u32) -> Vec4 {
        self.texel_wrapped(i as i32, j as i32)
    }

    /// The texel at `(i, j)`, which the caller has wrapped into range. Out-of-range indices
    /// are a bug in the caller; they panic rather than read out of bounds.
    #[inline(always)]
    pub(crate) fn texel_wrapped(&self, i: i32, j: i32) -> Vec4 {
        debug_assert!(i >= 0 && j >= 0 && (i as u32) < self.width && (j as u32) < self.height);
        let k = j as usize * self.width as usize + i as usize;
        match &self.storage {
            Storage::Unorm8(t, _) => decode_unorm(t[k]),
            Storage::F32(t) => t[k],
            Storage::Srgb8(t, _) => decode_srgb(&SRGB_LUT, t[k]),
        }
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
        let (w, h) = (self.width as usize, self.height as usize);
        let flip = |k: usize| (h - 1 - k / w) * w + k % w;
        let storage = match &self.storage {
            Storage::F32(t) => Storage::F32((0..t.len()).map(|k| t[flip(k)]).collect()),
            Storage::Unorm8(t, _) => {
                Storage::Unorm8((0..t.len()).map(|k| t[flip(k)]).collect(), Quads::default())
            }
            Storage::Srgb8(t, _) => Storage::Srgb8(
                (0..t.len()).map(|k| t[flip(k)]).collect(),
                Decoded::default(),
            ),
        };
        Image {
            width: self.width,
            height: self.height,
            storage,
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Values that test a conversion to unorm8: edge values, out of range, signed zeros,
    /// NaN and infinities, a sweep of [0, 1], and each rounding point (k + 1/2)/255 with the
    /// floats either side of it.
    pub(crate) fn unorm8_test_values() -> Vec<f32> {
        let mut vals = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            2.0,
            f32::NAN,
            -f32::NAN,
            f32::INFINITY,
            -f32::INFINITY,
            f32::MIN_POSITIVE,
            1.0 + f32::EPSILON,
            1.0 - f32::EPSILON / 2.0,
        ];
        vals.extend((0..=2040).map(|k| k as f32 / 2040.0));
        for k in 0..255 {
            let edge = (k as f32 + 0.5) / 255.0;
            vals.extend([edge, edge.next_down(), edge.next_up()]);
        }
        vals
    }

    #[test]
    fn unorm8_lanes_equal_four_at_a_time() {
        let vals = unorm8_test_values();
        for chunk in vals.chunks(32) {
            let v = |k: usize| chunk.get(k % chunk.len()).copied().unwrap_or(0.0);
            let c: [[f32; 8]; 4] = std::array::from_fn(|ch| std::array::from_fn(|i| v(ch * 8 + i)));
            let lanes = to_unorm8x4_lanes(&c);
            for i in 0..8 {
                let one = to_unorm8x4(Vec4::new(c[0][i], c[1][i], c[2][i], c[3][i]));
                assert_eq!(lanes[i], one, "lane {i} of {c:?}");
            }
        }
    }

    #[test]
    fn packing_8bit_images_is_lossless_for_8bit_values() {
        let img = Image::from_fn(16, 16, |i, j| {
            Vec4::new(
                unorm8((i * 16 + j) as u8),
                unorm8(j as u8),
                1.0,
                unorm8(200),
            )
        })
        .unwrap();
        let packed = img.clone().encoded(Encoding::Unorm8);
        assert_eq!(packed.byte_size(), 16 * 16 * 4);
        assert_eq!(packed.texels().as_ref(), img.texels().as_ref());
        let s = img
            .clone()
            .encoded(Encoding::Srgb8)
            .encoded(Encoding::Float32);
        let back = s
            .clone()
            .encoded(Encoding::Srgb8)
            .encoded(Encoding::Float32);
        assert_eq!(s, back, "sRGB packing round-trips its own values");
        assert_eq!(unorm8(255), 1.0);
        assert_eq!(unorm8(0), 0.0);
        for v in 0..=255u8 {
            assert_eq!(to_unorm8(unorm8(v)), v);
        }
    }
}
