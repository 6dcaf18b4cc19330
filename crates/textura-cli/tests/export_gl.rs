//! `textura export-gl` against a real OpenGL: scenes exported as C, compiled against OSMesa
//! (Mesa's llvmpipe), run, and their frames compared with textura's by PSNR. `.ci/run`
//! installs libosmesa6-dev and a C compiler; without them these tests fail and say why.

use std::path::{Path, PathBuf};
use std::process::Command;

fn textura() -> Command {
    Command::new(env!("CARGO_BIN_EXE_textura"))
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

fn ok(c: &mut Command) -> String {
    let o = c.output().unwrap_or_else(|e| panic!("{c:?}: {e}"));
    assert!(
        o.status.success(),
        "{c:?} failed: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into()
}

/// The scene rendered by textura and by the exported program under llvmpipe: the PSNR of the
/// two frames (RGB) and the exported program's source.
fn psnr_against_gl(scene: &Path, dir: &Path, set: &[&str]) -> (f64, String) {
    let name = scene.file_stem().unwrap().to_str().unwrap();
    let c = dir.join(format!("{name}.c"));
    let exe = dir.join(name);
    let sets: Vec<String> = set
        .iter()
        .flat_map(|s| ["--set".to_string(), s.to_string()])
        .collect();
    ok(textura()
        .args([
            "export-gl",
            scene.to_str().unwrap(),
            "-o",
            c.to_str().unwrap(),
        ])
        .args(&sets));
    let cc = Command::new("cc")
        .args([
            "-O2",
            c.to_str().unwrap(),
            "-o",
            exe.to_str().unwrap(),
            "-lOSMesa",
            "-lGL",
        ])
        .output()
        .expect("a C compiler (cc) for the exported program: .ci/run installs build-essential");
    assert!(
        cc.status.success(),
        "cc {name}.c (libosmesa6-dev is needed): {}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let ppm = dir.join(format!("{name}.ppm"));
    ok(Command::new(&exe)
        .args(["1", ppm.to_str().unwrap()])
        .env("LP_NUM_THREADS", "2")
        .env("GALLIUM_DRIVER", "llvmpipe"));
    let png = dir.join(format!("{name}.png"));
    ok(textura()
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
        ])
        .args(&sets));
    let (a, (w, h)) = read_ppm(&ppm);
    let b = image::open(&png).unwrap().to_rgb8();
    assert_eq!((w, h), b.dimensions());
    let mse = a
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    };
    (psnr, std::fs::read_to_string(&c).unwrap())
}

/// A binary PPM (P6, maxval 255) as the program writes it: its RGB bytes and size.
fn read_ppm(path: &Path) -> (Vec<u8>, (u32, u32)) {
    let data = std::fs::read(path).unwrap();
    // Three header fields after the magic, each ended by one whitespace byte.
    let mut fields = Vec::new();
    let mut at = 2;
    while fields.len() < 3 {
        while data[at].is_ascii_whitespace() {
            at += 1;
        }
        let start = at;
        while !data[at].is_ascii_whitespace() {
            at += 1;
        }
        fields.push(
            std::str::from_utf8(&data[start..at])
                .unwrap()
                .parse::<u32>()
                .unwrap(),
        );
    }
    assert_eq!((&data[..2], fields[2]), (&b"P6"[..], 255));
    let (w, h) = (fields[0], fields[1]);
    let pixels = data[at + 1..].to_vec();
    assert_eq!(pixels.len(), (w * h * 3) as usize);
    (pixels, (w, h))
}

#[test]
fn exported_scenes_render_as_llvmpipe_renders_them() {
    let dir = tempfile::tempdir().unwrap();
    // One of each kind of state: the mipmapped floor, lighting, blending of two passes,
    // COMBINE, sphere-map and cube-map texgen, a 1D texture, the border, anisotropy, the
    // alpha test, an incomplete texture.
    for (scene, min_psnr, set) in [
        (
            "bench_floor.toml",
            45.0,
            &["output.width=256", "output.height=256"][..],
        ),
        ("lecture_shaded.toml", 40.0, &[][..]),
        ("lightmap_two_pass.toml", 40.0, &[][..]),
        ("combine_interpolate.toml", 40.0, &[][..]),
        ("env_sphere_map.toml", 40.0, &[][..]),
        ("env_cube_map.toml", 40.0, &[][..]),
        ("texgen_contours_1d.toml", 40.0, &[][..]),
        ("wrap_clamp_to_border.toml", 40.0, &[][..]),
        // How anisotropic filtering weighs its probes is the implementation's choice
        // (EXT_texture_filter_anisotropic): llvmpipe's is another (24 dB).
        ("floor_aniso16.toml", 22.0, &[][..]),
        ("alpha_test.toml", 35.0, &[][..]),
        ("mip_incomplete.toml", 40.0, &[][..]),
    ] {
        let (p, c) = psnr_against_gl(&scenes().join(scene), dir.path(), set);
        eprintln!("{scene}: {p:.1} dB");
        assert!(p >= min_psnr, "{scene}: PSNR {p:.1} dB against llvmpipe");
        assert!(c.contains("glDrawElements(GL_TRIANGLES"), "{scene}");
    }
}

#[test]
fn the_program_says_what_the_scene_sets() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("floor.c");
    let out = ok(textura().args([
        "export-gl",
        scenes().join("bench_floor.toml").to_str().unwrap(),
        "-o",
        c.to_str().unwrap(),
    ]));
    assert!(out.contains("1024x1024"), "{out}");
    let src = std::fs::read_to_string(&c).unwrap();
    // The 256 x 256 checker's nine levels, the trilinear filter, REPLACE.
    for level in 0..9 {
        assert!(
            src.contains(&format!(
                "glTexImage2D(GL_TEXTURE_2D, {level}, GL_RGBA8, {s}, {s}, 0",
                s = 256 >> level
            )),
            "level {level}"
        );
    }
    assert!(!src.contains("glTexImage2D(GL_TEXTURE_2D, 9,"));
    for call in [
        "GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR",
        "GL_TEXTURE_ENV_MODE, GL_REPLACE",
        "glDepthFunc(GL_LESS)",
        "OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL)",
        "ms/frame",
    ] {
        assert!(src.contains(call), "{call}");
    }
    // What fixed-function GL cannot do is refused by name, and nothing is written.
    for (scene, field) in [
        ("bump_orange_left.toml", "object[0]"),
        ("map_globe.toml", "mapping"),
        ("tile_field_grass_stochastic.toml", "tiled texture"),
        ("env_refraction.toml", "background_texture"),
    ] {
        let c = dir.path().join("refused.c");
        let o = textura()
            .args([
                "export-gl",
                scenes().join(scene).to_str().unwrap(),
                "-o",
                c.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(field), "{scene}: {err}");
        assert!(!c.exists(), "{scene}: wrote a program anyway");
    }
}
