//! Environment maps on disk. A cube map is either a folder of six files named for GL's face
//! order (`px nx py ny pz nz`, any image extension textura reads) or one image in the
//! horizontal cross (4 x 3 faces, the unused cells transparent black):
//!
//! ```text
//!        +y
//!   -x   +z   +x   -z
//!        -y
//! ```
//!
//! The faces are stored as GL's Table 8.27 reads them (`t = 0` at the top), so the cross is
//! continuous across every edge. Every other layout is one image; the dual paraboloid keeps
//! its two halves side by side (front on the left).

use std::path::{Path, PathBuf};

use glam::Vec4;

use super::{EnvMap, Layout};
use crate::error::{Error, Result};
use crate::texture::io::{load_image, save_image, FileKind, LoadOptions};
use crate::texture::{Encoding, Image};

/// The face files' names, GL's order.
pub const FACE_NAMES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// The extensions looked for in a cube folder, in order.
const EXTENSIONS: [&str; 8] = ["png", "jpg", "jpeg", "hdr", "exr", "bmp", "tga", "gif"];

/// Where each face sits in the horizontal cross (column, row), GL's order.
const CROSS: [(u32, u32); 6] = [(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)];

/// The six face files of a cube folder: `dir/px.png` and so on (the first extension that
/// exists, from PNG, JPEG, Radiance HDR, OpenEXR, BMP, TGA, GIF).
pub fn face_files(dir: &Path) -> Result<[PathBuf; 6]> {
    let mut out: [PathBuf; 6] = Default::default();
    for (k, name) in FACE_NAMES.iter().enumerate() {
        out[k] = EXTENSIONS
            .iter()
            .map(|e| dir.join(format!("{name}.{e}")))
            .find(|p| p.is_file())
            .ok_or_else(|| {
                Error::invalid(
                    format!("cube folder {}", dir.display()),
                    format!(
                        "has no face file {name}.png (or .jpg, .hdr, .exr, ...); a cube folder holds px nx py ny pz nz"
                    ),
                )
            })?;
    }
    Ok(out)
}

/// Reads an environment map of `layout` from `path`: a cube folder or cross image for
/// `cube`, one image otherwise. The images keep their encoding (float for `.hdr`/`.exr`).
pub fn load(path: &Path, layout: Layout, opts: &LoadOptions) -> Result<EnvMap> {
    if layout == Layout::Cube {
        if path.is_dir() {
            let files = face_files(path)?;
            let loaded = files
                .iter()
                .map(|p| load_image(p, opts))
                .collect::<Result<Vec<_>>>()?;
            let enc = loaded[0].encoding;
            if let Some(k) = loaded.iter().position(|l| l.encoding != enc) {
                return Err(Error::invalid(
                    files[k].display().to_string(),
                    "differs in encoding (8-bit vs float) from px: a cube map's faces share one",
                ));
            }
            return EnvMap::new(layout, loaded.into_iter().map(|l| l.image).collect(), enc)
                .map_err(|e| Error::invalid(path.display().to_string(), e.to_string()));
        }
        let l = load_image(path, opts)?;
        let faces = split_cross(&l.image)
            .map_err(|reason| Error::invalid(path.display().to_string(), reason))?;
        return EnvMap::new(layout, faces, l.encoding);
    }
    let l = load_image(path, opts)?;
    EnvMap::new(layout, vec![l.image], l.encoding)
}

/// The six faces of a horizontal-cross image.
fn split_cross(img: &Image) -> std::result::Result<Vec<Image>, String> {
    let (w, h) = (img.width(), img.height());
    if w % 4 != 0 || h % 3 != 0 || w / 4 != h / 3 || w == 0 {
        return Err(format!(
            "is {w}x{h}; a cube map in one image is a horizontal cross of 4 x 3 square faces (or give a folder of px nx py ny pz nz)"
        ));
    }
    let n = w / 4;
    CROSS
        .iter()
        .map(|&(c, r)| img.sub_image(c * n, r * n, n, n).map_err(|e| e.to_string()))
        .collect()
}

/// The horizontal cross of a cube map's six faces.
#[must_use]
pub fn cross(map: &EnvMap) -> Image {
    let n = map.images()[0].width();
    let mut texels = vec![Vec4::ZERO; (4 * n * 3 * n) as usize];
    for (face, &(c, r)) in map.images().iter().zip(&CROSS) {
        let tx = face.texels();
        for j in 0..n {
            let row = ((r * n + j) * 4 * n + c * n) as usize;
            texels[row..row + n as usize]
                .copy_from_slice(&tx[(j * n) as usize..((j + 1) * n) as usize]);
        }
    }
    Image::new(4 * n, 3 * n, texels).expect("the cross has 4n x 3n texels")
}

/// Writes `map` to `path`: a cube map as a cross image when `path` has an image extension
/// (`.png`, `.exr`, `.hdr`), else as a folder of six files (created if missing; `.exr` faces
/// for a float map, `.png` otherwise); any other layout as one image. Each file is written
/// completely or not at all.
pub fn save(path: &Path, map: &EnvMap) -> Result<()> {
    let enc = map.encoding();
    if map.layout() == Layout::Cube && FileKind::of(path).is_none() {
        if path.exists() && !path.is_dir() {
            return Err(Error::invalid(
                path.display().to_string(),
                "exists and is not a folder: give a folder for six face files, or a .png/.exr/.hdr name for a cross",
            ));
        }
        std::fs::create_dir_all(path).map_err(|reason| Error::Io {
            path: path.to_path_buf(),
            reason,
        })?;
        let ext = if enc == Encoding::Float32 {
            "exr"
        } else {
            "png"
        };
        for (img, name) in map.images().iter().zip(FACE_NAMES) {
            save_image(&path.join(format!("{name}.{ext}")), img, enc)?;
        }
        return Ok(());
    }
    let img = if map.layout() == Layout::Cube {
        cross(map)
    } else {
        map.images()[0].clone()
    };
    save_image(path, &img, enc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_and_folder_round_trip() {
        let faces: Vec<Image> = (0..6)
            .map(|f| Image::filled(8, 8, Vec4::new(f as f32 / 5.0, 0.5, 1.0, 1.0)).unwrap())
            .collect();
        let m = EnvMap::new(Layout::Cube, faces, Encoding::Unorm8).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let x = dir.path().join("cross.png");
        save(&x, &m).unwrap();
        let folder = dir.path().join("faces");
        save(&folder, &m).unwrap();
        for p in [x, folder] {
            let back = load(&p, Layout::Cube, &LoadOptions::default()).unwrap();
            for (a, b) in m.images().iter().zip(back.images()) {
                assert_eq!(a.texels(), b.texels(), "{}", p.display());
            }
        }
        assert!(dir.path().join("faces/nz.png").is_file());
        let bad = dir.path().join("bad.png");
        crate::texture::save_png(
            &bad,
            &Image::filled(9, 3, Vec4::ONE).unwrap(),
            Encoding::Unorm8,
        )
        .unwrap();
        let e = load(&bad, Layout::Cube, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.png") && e.contains("horizontal cross"),
            "{e}"
        );
        let e = load(dir.path(), Layout::Cube, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("px.png"), "{e}");
    }

    #[test]
    fn the_cross_is_continuous_across_its_edges() {
        // Each texel coloured by its direction: neighbours in the cross that belong to
        // different faces have nearly the same colour.
        let m = EnvMap::from_fn(Layout::Cube, 16, Encoding::Float32, 1, |d| {
            (d.as_vec3() * 0.5 + 0.5).extend(1.0)
        })
        .unwrap();
        let c = cross(&m);
        let n = 16;
        let inside = |i: u32, j: u32| {
            let (col, row) = (i / n, j / n);
            CROSS.contains(&(col, row))
        };
        for j in 0..3 * n {
            for i in 0..4 * n - 1 {
                if inside(i, j) && inside(i + 1, j) {
                    let d = (c.texel(i, j) - c.texel(i + 1, j)).abs().max_element();
                    assert!(d < 0.1, "({i}, {j})");
                }
            }
        }
        for j in 0..3 * n - 1 {
            for i in 0..4 * n {
                if inside(i, j) && inside(i, j + 1) {
                    let d = (c.texel(i, j) - c.texel(i, j + 1)).abs().max_element();
                    assert!(d < 0.1, "({i}, {j})");
                }
            }
        }
    }
}
