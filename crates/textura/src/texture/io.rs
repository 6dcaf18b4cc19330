//! Reading texture images from files and writing them back: the one way textura loads an
//! image. Decoding goes through the `image` crate with explicit [`Limits`], so a
//! decompression bomb is refused before it is decoded.

use std::io::Write;
use std::path::{Path, PathBuf};

use glam::Vec4;

use super::format::{BaseFormat, Encoding};
use super::image::Image;
use super::srgb;
use crate::error::{Error, Result};

/// Decoding limits. The defaults refuse anything over 16384 texels on a side or 1 GiB of
/// decoded data; raise them for bigger images.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest accepted width, in texels.
    pub max_width: u32,
    /// Largest accepted height, in texels.
    pub max_height: u32,
    /// Largest allocation the decoder may make, in bytes.
    pub max_alloc: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_width: 16384,
            max_height: 16384,
            max_alloc: 1 << 30,
        }
    }
}

/// How to interpret an image file as a texture.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Treat 8-bit colour as sRGB-encoded (GL_SRGB8_ALPHA8): decoded to linear light.
    pub srgb: bool,
    /// Reverse the rows, so that the file's last (bottom) row becomes texel row 0 (t = 0),
    /// the convention of OBJ files and of glTexImage2D fed bottom-up rows.
    pub flip_y: bool,
    /// Keep only these components (GL base internal format); `None` keeps RGBA.
    pub base_format: Option<BaseFormat>,
    /// Decoding limits.
    pub limits: Limits,
}

/// An image read from a file, with the encoding its data had.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The texels (linear light).
    pub image: Image,
    /// `Float32` for HDR and EXR files, else `Unorm8` or `Srgb8` per the options.
    pub encoding: Encoding,
    /// The base format (from the options; RGBA by default).
    pub base_format: BaseFormat,
}

fn decode_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Decode {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// What an image file holds, read from its header alone (no texel is decoded).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Probe {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// The encoding [`load_image`] would give it with these options.
    pub encoding: Encoding,
}

/// Reads an image file's size and kind without decoding it (what `textura info` shows), so a
/// small file declaring a huge image costs nothing; the size is checked against the limits.
pub fn probe_image(path: &Path, opts: &LoadOptions) -> Result<Probe> {
    use image::ImageDecoder;
    let reader = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|reason| Error::Io {
            path: path.to_path_buf(),
            reason,
        })?;
    if reader.format().is_none() {
        return Err(decode_error(path, "unknown or unsupported image format"));
    }
    let decoder = reader.into_decoder().map_err(|e| decode_error(path, e))?;
    let (width, height) = decoder.dimensions();
    check_size(path, width, height, &opts.limits)?;
    let encoding = match decoder.color_type() {
        image::ColorType::Rgb32F | image::ColorType::Rgba32F => Encoding::Float32,
        _ if opts.srgb => Encoding::Srgb8,
        _ => Encoding::Unorm8,
    };
    Ok(Probe {
        width,
        height,
        encoding,
    })
}

/// The limits' sides, and the 16 bytes per texel the decoded image takes against their bytes.
fn check_size(path: &Path, w: u32, h: u32, lim: &Limits) -> Result<()> {
    if w > lim.max_width || h > lim.max_height {
        return Err(Error::Limits {
            path: path.to_path_buf(),
            width: w,
            height: h,
            limit: format!("at most {}x{}", lim.max_width, lim.max_height),
        });
    }
    if w as u64 * h as u64 * 16 > lim.max_alloc {
        return Err(Error::Limits {
            path: path.to_path_buf(),
            width: w,
            height: h,
            limit: format!("at most {} bytes of texels", lim.max_alloc),
        });
    }
    Ok(())
}

/// Loads PNG, JPEG, BMP, TGA, GIF (first frame), Radiance HDR or OpenEXR.
///
/// Errors name the path: [`Error::Io`] if it cannot be opened, [`Error::Limits`] if it is
/// over the limits, [`Error::Decode`] if it is truncated, corrupt or of an unknown format.
pub fn load_image(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    let bytes = std::fs::read(path).map_err(|reason| Error::Io {
        path: path.to_path_buf(),
        reason,
    })?;
    decode_image(&bytes, path, opts)
}

/// Decodes an image held in memory (a glTF buffer view, say); `path` names it in errors.
/// [`load_image`] reads the file and comes here: there is one decoding path.
pub fn decode_image(bytes: &[u8], path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    let open = || {
        image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|reason| Error::Io {
                path: path.to_path_buf(),
                reason,
            })
    };
    let reader = open()?;
    if reader.format().is_none() {
        return Err(decode_error(path, "unknown or unsupported image format"));
    }
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| decode_error(path, e))?;
    let lim = opts.limits;
    check_size(path, w, h, &lim)?;
    let mut reader = open()?;
    let mut il = image::Limits::default();
    il.max_image_width = Some(lim.max_width);
    il.max_image_height = Some(lim.max_height);
    il.max_alloc = Some(lim.max_alloc);
    reader.limits(il);
    let dynimg = reader.decode().map_err(|e| match e {
        image::ImageError::Limits(l) => Error::Limits {
            path: path.to_path_buf(),
            width: w,
            height: h,
            limit: l.to_string(),
        },
        e => decode_error(path, e),
    })?;
    let is_float = matches!(
        dynimg.color(),
        image::ColorType::Rgb32F | image::ColorType::Rgba32F
    );
    let base_format = opts.base_format.unwrap_or(BaseFormat::Rgba);
    let (texels, encoding): (Vec<Vec4>, Encoding) = if is_float {
        let buf = dynimg.into_rgba32f();
        (
            buf.pixels()
                .map(|p| base_format.expand(Vec4::from_array(p.0)))
                .collect(),
            Encoding::Float32,
        )
    } else {
        let buf = dynimg.into_rgba8();
        let lut = srgb::decode_table();
        let srgb = opts.srgb;
        let texels = buf
            .pixels()
            .map(|p| {
                let c = |v: u8| {
                    if srgb {
                        lut[v as usize]
                    } else {
                        v as f32 / 255.0
                    }
                };
                base_format.expand(Vec4::new(c(p[0]), c(p[1]), c(p[2]), p[3] as f32 / 255.0))
            })
            .collect();
        (
            texels,
            if srgb {
                Encoding::Srgb8
            } else {
                Encoding::Unorm8
            },
        )
    };
    let mut image = Image::new(w, h, texels)
        .map_err(|e| decode_error(path, e))?
        .encoded(encoding);
    if opts.flip_y {
        image = image.flipped_rows();
    }
    Ok(Loaded {
        image,
        encoding,
        base_format,
    })
}

/// Writes a file so that nothing is lost: the output goes to a temporary file in the same
/// folder, which is renamed over `path` only once it is complete, so a failure never leaves a
/// half-written file (nor the temporary one) behind.
///
/// - `-` writes to standard output.
/// - A symbolic link is followed: its target is replaced, the link stays.
/// - A special file (`/dev/null`, a FIFO, a terminal) is written directly, never replaced.
/// - A folder (`out/`, `.`, `/`) is an error naming it, before anything is written.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let io = |reason| Error::Io {
        path: path.to_path_buf(),
        reason,
    };
    if path.as_os_str() == "-" {
        let stdout = std::io::stdout();
        let mut w = std::io::BufWriter::new(stdout.lock());
        return write(&mut w).and_then(|()| w.flush()).map_err(io);
    }
    let ends_in_separator = path
        .as_os_str()
        .to_string_lossy()
        .ends_with(std::path::MAIN_SEPARATOR);
    if ends_in_separator {
        return Err(io(std::io::Error::other("is a folder, not a file name")));
    }
    let target = follow_links(path);
    if let Ok(meta) = std::fs::metadata(&target) {
        if meta.is_dir() {
            return Err(io(std::io::Error::other("is a folder, not a file name")));
        }
        if !meta.is_file() {
            // A device or a FIFO: write into it; renaming over it would replace it.
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(&target)
                .map_err(io)?;
            let mut w = std::io::BufWriter::new(f);
            return write(&mut w).and_then(|()| w.flush()).map_err(io);
        }
    }
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let _guard = InFlight::new(&tmp);
    let result = (|| {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        write(&mut f)?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, &target)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// The temporary files being written right now, so that an interrupted program can remove
/// them ([`remove_in_flight`]) and leave nothing behind.
static IN_FLIGHT: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Registers a temporary file for the time it is being written.
struct InFlight(PathBuf);

impl InFlight {
    fn new(p: &Path) -> Self {
        if let Ok(mut v) = IN_FLIGHT.lock() {
            v.push(p.to_path_buf());
        }
        InFlight(p.to_path_buf())
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        if let Ok(mut v) = IN_FLIGHT.lock() {
            v.retain(|p| *p != self.0);
        }
    }
}

/// Removes every temporary file being written (what a Ctrl-C handler calls before the process
/// exits), so an interrupted write leaves neither a partial output nor its temporary file.
pub fn remove_in_flight() {
    if let Ok(v) = IN_FLIGHT.lock() {
        for p in v.iter() {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// `path` with its symbolic links followed, also a dangling one (whose target is then the
/// file to create); a loop of links is left as it is (and fails to open).
fn follow_links(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => match std::fs::read_link(&p) {
                Ok(t) if t.is_absolute() => p = t,
                Ok(t) => p = p.parent().map_or(t.clone(), |d| d.join(&t)),
                Err(_) => return p,
            },
            _ => return p,
        }
    }
    p
}

/// Whether `out` names the same file as `input` (after links; a file that does not exist yet
/// is no input): an output that would overwrite what it is made from is refused.
#[must_use]
pub fn same_file(out: &Path, input: &Path) -> bool {
    match (std::fs::canonicalize(out), std::fs::canonicalize(input)) {
        (Ok(a), Ok(b)) => a == b && std::fs::metadata(&a).is_ok_and(|m| m.is_file()),
        _ => false,
    }
}

/// The 8-bit RGBA bytes of an image: linear values clamped to [0, 1] and, for
/// [`Encoding::Srgb8`], sRGB-encoded, then rounded.
#[must_use]
pub fn to_rgba8(image: &Image, encoding: Encoding) -> Vec<u8> {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let mut out = Vec::with_capacity(image.texels().len() * 4);
    for t in image.texels().iter() {
        let (r, g, b) = if encoding == Encoding::Srgb8 {
            (
                srgb::linear_to_srgb(t.x),
                srgb::linear_to_srgb(t.y),
                srgb::linear_to_srgb(t.z),
            )
        } else {
            (t.x, t.y, t.z)
        };
        out.extend_from_slice(&[q(r), q(g), q(b), q(t.w)]);
    }
    out
}

/// Encodes 8-bit RGBA rows (row 0 = top of the file) as PNG into `w`.
pub fn encode_png(w: &mut dyn Write, width: u32, height: u32, rgba: &[u8]) -> std::io::Result<()> {
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(w)
        .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
        .map_err(std::io::Error::other)
}

/// Saves an image as 8-bit PNG, row 0 first (see [`to_rgba8`] for the conversion).
pub fn save_png(path: &Path, image: &Image, encoding: Encoding) -> Result<()> {
    let bytes = to_rgba8(image, encoding);
    write_atomically(path, |w| {
        encode_png(w, image.width(), image.height(), &bytes)
    })
}

/// Saves an image as 32-bit float RGBA OpenEXR (linear values, unclamped).
pub fn save_exr(path: &Path, image: &Image) -> Result<()> {
    use image::ImageEncoder;
    let floats: Vec<f32> = image.texels().iter().flat_map(|t| t.to_array()).collect();
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    let mut buf = std::io::Cursor::new(Vec::new());
    image::codecs::openexr::OpenExrEncoder::new(&mut buf)
        .write_image(
            &bytes,
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgba32F,
        )
        .map_err(|e| Error::invalid("exr output", e.to_string()))?;
    let data = buf.into_inner();
    write_atomically(path, |w| w.write_all(&data))
}

/// Saves an image as Radiance RGBE (`.hdr`): linear RGB, unclamped (alpha is dropped).
pub fn save_hdr(path: &Path, image: &Image) -> Result<()> {
    let px: Vec<image::Rgb<f32>> = image
        .texels()
        .iter()
        .map(|t| image::Rgb([t.x.max(0.0), t.y.max(0.0), t.z.max(0.0)]))
        .collect();
    let mut data = Vec::new();
    image::codecs::hdr::HdrEncoder::new(&mut data)
        .encode(&px, image.width() as usize, image.height() as usize)
        .map_err(|e| Error::invalid("hdr output", e.to_string()))?;
    write_atomically(path, |w| w.write_all(&data))
}

/// The kinds of file an image can be saved as, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// `.png`: 8-bit RGBA, values clamped to [0, 1].
    Png,
    /// `.exr`: 32-bit float RGBA.
    Exr,
    /// `.hdr`: Radiance RGBE.
    Hdr,
}

impl FileKind {
    /// The kind `path`'s extension names (case-insensitive), if it is one textura writes.
    #[must_use]
    pub fn of(path: &Path) -> Option<FileKind> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(FileKind::Png),
            "exr" => Some(FileKind::Exr),
            "hdr" => Some(FileKind::Hdr),
            _ => None,
        }
    }
}

/// Saves an image as the kind of file its extension names (`.png`, `.exr`, `.hdr`); any
/// other extension is an error naming the path.
pub fn save_image(path: &Path, image: &Image, encoding: Encoding) -> Result<()> {
    match FileKind::of(path) {
        Some(FileKind::Png) => save_png(path, image, encoding),
        Some(FileKind::Exr) => save_exr(path, image),
        Some(FileKind::Hdr) => save_hdr(path, image),
        None => Err(Error::invalid(
            format!("output {}", path.display()),
            "needs the extension .png (8-bit), .exr or .hdr (float)",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_and_flip() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.png");
        let img =
            Image::from_fn(3, 2, |i, j| Vec4::new(i as f32 / 2.0, j as f32, 0.2, 1.0)).unwrap();
        save_png(&p, &img, Encoding::Unorm8).unwrap();
        let back = load_image(&p, &LoadOptions::default()).unwrap();
        for (a, b) in img.texels().iter().zip(back.image.texels().iter()) {
            assert!((*a - *b).abs().max_element() <= 0.5 / 255.0 + 1e-6);
        }
        let flipped = load_image(
            &p,
            &LoadOptions {
                flip_y: true,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(flipped.image.texel(0, 0), back.image.texel(0, 1));
    }

    #[test]
    fn exr_round_trip_keeps_hdr_values() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.exr");
        let img = Image::from_fn(2, 2, |i, j| {
            Vec4::new(10.0 * i as f32, 0.5, j as f32 * 3.0, 1.0)
        })
        .unwrap();
        save_exr(&p, &img).unwrap();
        let back = load_image(&p, &LoadOptions::default()).unwrap();
        assert_eq!(back.encoding, Encoding::Float32);
        assert_eq!(back.image.texels(), img.texels());
    }

    #[test]
    fn hdr_round_trip_keeps_values_above_one() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.hdr");
        let img =
            Image::from_fn(2, 1, |i, _| Vec4::new(16.0 * (i + 1) as f32, 0.5, 2.0, 1.0)).unwrap();
        save_image(&p, &img, Encoding::Float32).unwrap();
        let back = load_image(&p, &LoadOptions::default()).unwrap();
        assert_eq!(back.encoding, Encoding::Float32);
        // RGBE keeps 8 bits of mantissa per channel.
        for (a, b) in img.texels().iter().zip(back.image.texels().iter()) {
            assert!(
                ((*a - *b) / *a).truncate().abs().max_element() < 1.0 / 128.0,
                "{a} {b}"
            );
        }
        assert!(save_image(&dir.path().join("a.tif"), &img, Encoding::Float32).is_err());
    }

    #[test]
    fn errors_name_the_file_and_reason() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nope.png");
        let e = load_image(&missing, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("nope.png") && e.to_lowercase().contains("no such file"),
            "{e}"
        );

        let junk = dir.path().join("junk.png");
        std::fs::write(&junk, b"this is not an image at all").unwrap();
        let e = load_image(&junk, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("junk.png") && e.contains("cannot decode"), "{e}");

        let p = dir.path().join("big.png");
        save_png(
            &p,
            &Image::filled(64, 8, Vec4::ONE).unwrap(),
            Encoding::Unorm8,
        )
        .unwrap();
        let opts = LoadOptions {
            limits: Limits {
                max_width: 32,
                ..Limits::default()
            },
            ..Default::default()
        };
        let e = load_image(&p, &opts).unwrap_err();
        assert!(matches!(e, Error::Limits { width: 64, .. }), "{e}");

        // A truncated PNG: the header survives, the data does not.
        let bytes = std::fs::read(&p).unwrap();
        let cut = dir.path().join("cut.png");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let e = load_image(&cut, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("cut.png"), "{e}");
    }

    #[test]
    fn srgb_files_decode_to_linear() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.png");
        let img = Image::filled(1, 1, Vec4::new(0.5, 0.5, 0.5, 0.5)).unwrap();
        save_png(&p, &img, Encoding::Unorm8).unwrap(); // stores 128
        let back = load_image(
            &p,
            &LoadOptions {
                srgb: true,
                ..Default::default()
            },
        )
        .unwrap();
        let want = srgb::srgb_to_linear(128.0 / 255.0);
        assert_eq!(back.image.texel(0, 0).x, want);
        assert_eq!(
            back.image.texel(0, 0).w,
            128.0 / 255.0,
            "alpha stays linear"
        );
    }
}
