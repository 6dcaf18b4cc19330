//! What each fuzz target does with its input, shared by the fuzz targets and by the test
//! suite's replay of the corpora (`crates/textura/tests/fuzz_replay.rs`). Every function
//! must return (an error is fine); a panic, a hang or a huge allocation is a bug.

use std::path::{Path, PathBuf};

use textura::scene::{self, Budget};

/// A small budget: the fuzzer explores behaviour, not big renders (under the sanitizer a
/// 100,000-triangle teapot takes over the 10 s timeout, in a release build 0.15 s).
fn budget() -> Budget {
    Budget {
        max_bytes: 8 << 20,
        max_copies: 4,
    }
}

/// A folder of this process's own for the files the loaders need.
fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("textura-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&d);
    d
}

/// Scene text: parsed, built and rendered.
pub fn scene(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = scratch().join("fuzz.toml");
    if let Ok(p) = scene::load_str(text, &path, &[], &budget()) {
        let _ = p.render();
    }
}

/// Writes `data` to a scratch file named `name`.
fn file(name: &str, data: &[u8]) -> Option<PathBuf> {
    let p = scratch().join(name);
    std::fs::write(&p, data).ok().map(|()| p)
}

/// An OBJ file (no MTL beside it).
pub fn obj(data: &[u8]) {
    if let Some(p) = file("fuzz.obj", data) {
        let _ = scene::meshes::load_obj(&p, true);
    }
}

/// A glTF file (JSON or GLB).
pub fn gltf(data: &[u8]) {
    if let Some(p) = file("fuzz.gltf", data) {
        let _ = scene::meshes::load_gltf(&p);
    }
}

/// An image file of any supported format, decoded within limits of 2048 a side and 64 MiB:
/// the decoders' paths are the same for any size, and under the sanitizer a 16133 x 255 JPEG
/// (4 million texels) takes over the 10 s timeout, in a release build 0.3 s.
pub fn image(data: &[u8]) {
    let opts = textura::texture::LoadOptions {
        limits: textura::texture::Limits {
            max_width: 2048,
            max_height: 2048,
            max_alloc: 64 << 20,
        },
        ..textura::texture::LoadOptions::default()
    };
    let _ = textura::texture::decode_image(data, Path::new("fuzz-image"), &opts);
}
