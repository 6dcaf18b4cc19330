//! The real binary on good and bad input: messages, exit codes, no half-written files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_textura"))
}

fn run(args: &[&str]) -> (i32, String, String) {
    let o = bin().args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

const QUAD: &str = r#"
[output]
width = 32
height = 32
[camera]
projection = "ortho"
near = -1.0
far = 1.0
eye = [0.0, 0.0, 0.0]
center = [0.0, 0.0, -1.0]
[[texture]]
name = "c"
procedural = { kind = "checker", size = 8, checks = 2 }
min_filter = "nearest"
mag_filter = "nearest"
[[object]]
primitive = { kind = "quad", size = 2.0 }
lighting = false
[[object.unit]]
texture = "c"
env = "replace"
"#;

fn scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Renders `text` expecting failure; returns stderr. Checks that no output is left behind.
fn fails(text: &str, set: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "s.toml", text);
    let out = dir.path().join("out.png");
    let mut args = vec!["render", s.to_str().unwrap(), "-o", out.to_str().unwrap()];
    for x in set {
        args.push("--set");
        args.push(x);
    }
    let (code, _, err) = run(&args);
    assert_eq!(code, 1, "expected failure, stderr: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "no output file after a failure");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    err
}

#[test]
fn renders_a_scene_to_png() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "s.toml", QUAD);
    let out = dir.path().join("out.png");
    let (code, _, err) = run(&[
        "render",
        s.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--set",
        "output.width=16",
    ]);
    assert_eq!(code, 0, "{err}");
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (16, 32));
    // Top-left pixel of the PNG is t = 0, s = 0 of the checker: the first colour (white).
    assert_eq!(img.get_pixel(0, 0).0, [255, 255, 255, 255]);
    assert_eq!(img.get_pixel(15, 0).0, [0, 0, 0, 255]);
    assert_eq!(img.get_pixel(0, 31).0, [0, 0, 0, 255]);
}

#[test]
fn scene_errors_name_file_line_column_and_field() {
    let e = fails(&QUAD.replace("width = 32", "widht = 32"), &[]);
    assert!(
        e.contains("s.toml:3:1: output.widht: unknown key `widht`; did you mean `width`?"),
        "{e}"
    );
    let e = fails(&QUAD.replace("lighting = false", "lighting = \"no\""), &[]);
    assert!(
        e.contains("object[0].lighting") && e.contains("s.toml:18:"),
        "{e}"
    );
    let e = fails(QUAD, &["output.width=-5"]);
    // A value --set gave is located at the --set.
    assert!(
        e.contains("output.width (from --set output.width=-5): -5 is outside 1..=16384"),
        "{e}"
    );
    let e = fails(QUAD, &["output.width=0"]);
    assert!(
        e.contains("output.width (from --set output.width=0): 0 is outside"),
        "{e}"
    );
    let e = fails(QUAD, &["output.height=100000"]);
    assert!(e.contains("100000 is outside"), "{e}");
    let e = fails(
        &QUAD.replace("texture = \"c\"", "texture = \"chekcer\""),
        &[],
    );
    assert!(
        e.contains("object[0].unit[0].texture: no texture named \"chekcer\" (textures: c)"),
        "{e}"
    );
    let e = fails(
        &QUAD.replace("env = \"replace\"", "env = \"replace\"\ntexcoord = 9"),
        &[],
    );
    assert!(
        e.contains("object[0].unit[0].texcoord: 9 is out of range"),
        "{e}"
    );
    let e = fails(&QUAD.replace("env = \"replace\"", "env = \"sepia\""), &[]);
    assert!(
        e.contains("object[0].unit[0].env: unknown value \"sepia\""),
        "{e}"
    );
    let e = fails("[output\nwidth = 3\n", &[]);
    assert!(e.contains("s.toml:1:"), "{e}");
}

#[test]
fn file_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = QUAD.replace(
        "procedural = { kind = \"checker\", size = 8, checks = 2 }",
        "image = \"nothere.png\"",
    );
    let e = fails(&missing, &[]);
    assert!(e.contains("texture[0]") && e.contains("nothere.png"), "{e}");
    // The operating system's reason is said once, not once per level of the error chain.
    assert_eq!(e.matches("os error").count(), 1, "{e}");
    // A corrupt image beside the scene.
    let s = scene(
        dir.path(),
        "s.toml",
        &QUAD.replace(
            "procedural = { kind = \"checker\", size = 8, checks = 2 }",
            "image = \"bad.png\"",
        ),
    );
    std::fs::write(dir.path().join("bad.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let (code, _, err) = run(&[
        "render",
        s.to_str().unwrap(),
        "-o",
        dir.path().join("o.png").to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("bad.png") && err.contains("cannot decode"),
        "{err}"
    );
}

#[test]
fn mesh_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("empty.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    std::fs::write(
        dir.path().join("nan.obj"),
        "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    for (file, want) in [("empty.obj", "has no faces"), ("nan.obj", "not finite")] {
        let text = QUAD.replace(
            "primitive = { kind = \"quad\", size = 2.0 }",
            &format!("mesh = \"{file}\""),
        );
        let s = scene(dir.path(), "s.toml", &text);
        let (code, _, err) = run(&[
            "render",
            s.to_str().unwrap(),
            "-o",
            dir.path().join("o.png").to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains(file) && err.contains(want) && err.contains("object[0].mesh"),
            "{err}"
        );
    }
}

fn write_f32(path: &Path, v: &[f32]) {
    std::fs::write(
        path,
        v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>(),
    )
    .unwrap();
}

#[test]
fn sample_command_reads_and_writes_records_and_explains() {
    let dir = tempfile::tempdir().unwrap();
    // A 2x1 texture: black and white.
    let png = dir.path().join("t.png");
    image::RgbaImage::from_raw(2, 1, vec![0, 0, 0, 255, 255, 255, 255, 255])
        .unwrap()
        .save(&png)
        .unwrap();
    let coords = dir.path().join("in.f32");
    // s = 0.5 sits between the texel centres 0.25 and 0.75: LINEAR gives 0.5.
    write_f32(
        &coords,
        &[0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.25, 0.5, 0.0, 0.0, 0.0, 0.0],
    );
    let out = dir.path().join("out.f32");
    let (code, stdout, err) = run(&[
        "sample",
        "--texture",
        png.to_str().unwrap(),
        "--min-filter",
        "linear",
        "--wrap-s",
        "clamp_to_edge",
        "--coords",
        coords.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--explain",
    ]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&out).unwrap();
    let v: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(v.len(), 8);
    assert!(
        (v[0] - 0.5).abs() < 1e-6 && v[3] == 1.0 && v[4] == 0.0,
        "{v:?}"
    );
    assert!(
        stdout.contains("magnification") && stdout.contains("texel (0, 0) weight 0.5"),
        "{stdout}"
    );
    // A bad record length is an error naming the file.
    write_f32(&coords, &[0.5; 5]);
    let (code, _, err) = run(&[
        "sample",
        "--texture",
        png.to_str().unwrap(),
        "--coords",
        coords.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("in.f32") && err.contains("6-float records"),
        "{err}"
    );
    // An incomplete mipmap chain warns.
    // Level 1 of a 2x1 texture must be 1x1; giving the 2x1 image again is incomplete.
    let l1 = png.clone();
    write_f32(&coords, &[0.5, 0.5, 4.0, 0.0, 0.0, 4.0]);
    let (code, _, err) = run(&[
        "sample",
        "--levels",
        &format!("{},{}", png.display(), l1.display()),
        "--min-filter",
        "linear_mipmap_linear",
        "--coords",
        coords.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert!(err.contains("warning: texture is incomplete"), "{err}");
}

#[test]
fn bench_commands_print_their_rate_last() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("t.png");
    image::RgbaImage::from_raw(2, 2, vec![255; 16])
        .unwrap()
        .save(&png)
        .unwrap();
    let coords = dir.path().join("in.f32");
    write_f32(&coords, &[0.3, 0.3, 0.1, 0.0, 0.0, 0.1].repeat(100));
    let (code, out, err) = run(&[
        "bench",
        "sample",
        "--texture",
        png.to_str().unwrap(),
        "--coords",
        coords.to_str().unwrap(),
        "--threads",
        "1",
        "--reps",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.trim_end()
            .lines()
            .last()
            .unwrap()
            .ends_with(" Msamples/s"),
        "{out}"
    );
    let s = scene(dir.path(), "s.toml", QUAD);
    let (code, out, err) = run(&[
        "bench",
        "render",
        s.to_str().unwrap(),
        "--frames",
        "2",
        "--threads",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.trim_end()
            .lines()
            .last()
            .unwrap()
            .ends_with(" ms/frame"),
        "{out}"
    );
}

#[test]
fn simd_override_takes_the_baseline_paths_with_the_same_pixels() {
    // TEXTURA_SIMD=off: the bench reports the baseline forms, and a render through every
    // kind of lookup the gallery's quad uses is byte for byte the default run's.
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path(), "s.toml", QUAD);
    let render = |simd: Option<&str>, out: &Path| {
        let mut c = bin();
        c.args(["render", s.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        c.args(["--set", "texture.0.min_filter=\"linear_mipmap_linear\""]);
        c.args(["--set", "output.width=61", "--set", "output.height=47"]);
        match simd {
            Some(v) => c.env("TEXTURA_SIMD", v),
            None => c.env_remove("TEXTURA_SIMD"),
        };
        assert!(c.status().unwrap().success());
        std::fs::read(out).unwrap()
    };
    let a = render(None, &dir.path().join("a.png"));
    let b = render(Some("off"), &dir.path().join("b.png"));
    assert_eq!(a, b, "the baseline paths change no pixel");
    let o = bin()
        .args(["bench", "render", s.to_str().unwrap(), "--frames", "1"])
        .env("TEXTURA_SIMD", "off")
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("paths: baseline (TEXTURA_SIMD=off)"), "{out}");
}

#[test]
fn info_and_mipmaps() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("t.png");
    image::RgbaImage::from_raw(5, 3, vec![128; 60])
        .unwrap()
        .save(&png)
        .unwrap();
    let (code, out, _) = run(&["info", png.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        out.contains("5x3") && out.contains("mipmap levels: 3") && out.contains("level 2: 1x1"),
        "{out}"
    );
    let levels = dir.path().join("levels");
    let (code, _, err) = run(&[
        "mipmaps",
        png.to_str().unwrap(),
        "-o",
        levels.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(image::open(levels.join("level1.png")).unwrap().width(), 2);
    let (code, _, err) = run(&["info", dir.path().join("nope.png").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("nope.png"), "{err}");
}

#[test]
fn gallery_renders_every_section() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, err) = run(&["gallery", "-o", dir.path().to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    for s in [
        "Wrap modes",
        "REPLACE",
        "Magnification",
        "Minification",
        "Environment mapping",
        "Light maps",
    ] {
        assert!(html.contains(s), "{s}");
    }
    assert!(dir.path().join("wrap_clamp_to_border.png").exists());
    assert!(dir.path().join("scenes/wrap_clamp_to_border.toml").exists());
    // Every image is opaque unless its scene asks for the framebuffer's alpha: a GL window
    // shows colour, and a web page would show its background through alpha-0 texels.
    for e in std::fs::read_dir(dir.path()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "png") {
            let scene = dir
                .path()
                .join("scenes")
                .join(p.with_extension("toml").file_name().unwrap());
            let text = std::fs::read_to_string(&scene).unwrap();
            let wants_alpha = text.contains("alpha = true");
            let img = image::open(&p).unwrap().to_rgba8();
            let opaque = img.pixels().all(|px| px[3] == 255);
            assert!(wants_alpha || opaque, "{}: not opaque", p.display());
        }
    }
}

#[test]
fn every_path_in_the_help_exists() {
    // The examples in --help name real files of the repository (scenes/...).
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut helps = vec![run(&["--help"]).1];
    for sub in ["render", "gallery", "info", "mipmaps", "sample", "uv"] {
        helps.push(run(&[sub, "--help"]).1);
    }
    for sub in ["sample", "render"] {
        helps.push(run(&["bench", sub, "--help"]).1);
    }
    let mut named = 0;
    for h in &helps {
        for word in h.split_whitespace() {
            if let Some(rest) = word.strip_prefix("scenes/") {
                let path = root
                    .join("scenes")
                    .join(rest.trim_end_matches([',', '.', ')']));
                assert!(path.exists(), "--help names {word}, which does not exist");
                named += 1;
            }
        }
    }
    assert!(named >= 2, "{named}");
}

#[test]
fn envmap_converts_between_layouts_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    // A lat-long map: top half white, bottom half dark, as a float EXR with a bright band.
    let ll = dir.path().join("sky.exr");
    let img = textura::texture::Image::from_fn(64, 32, |_, j| {
        if j < 4 {
            textura::glam::Vec4::new(5.0, 5.0, 5.0, 1.0)
        } else if j < 16 {
            textura::glam::Vec4::ONE
        } else {
            textura::glam::Vec4::new(0.1, 0.1, 0.1, 1.0)
        }
    })
    .unwrap();
    textura::texture::save_exr(&ll, &img).unwrap();
    let d = |n: &str| dir.path().join(n).to_string_lossy().into_owned();
    let ll_s = ll.to_string_lossy().into_owned();
    // To a folder of six faces, then back from it as a cross.
    let (c, out, err) = run(&[
        "envmap",
        &ll_s,
        "--from",
        "latlong",
        "--to",
        "cube",
        "--size",
        "16",
        "-o",
        &d("faces"),
    ]);
    assert_eq!(c, 0, "{err}");
    assert!(out.contains("16x16 x 6 faces"), "{out}");
    for f in ["px", "nx", "py", "ny", "pz", "nz"] {
        assert!(dir.path().join(format!("faces/{f}.exr")).is_file());
    }
    let (c, _, err) = run(&[
        "envmap",
        &d("faces"),
        "--from",
        "cube",
        "--to",
        "cube",
        "-o",
        &d("cross.exr"),
    ]);
    assert_eq!(c, 0, "{err}");
    let cross =
        textura::texture::load_image(Path::new(&d("cross.exr")), &Default::default()).unwrap();
    assert_eq!((cross.image.width(), cross.image.height()), (64, 48));
    // The +y face (row 0, column 1 of the cross) keeps the HDR band's value above 1.
    assert!(cross.image.texel(24, 8).x > 4.0);
    // Back to lat-long as 8-bit PNG: the band clamps to white, the bottom stays dark.
    let (c, _, err) = run(&[
        "envmap",
        &d("cross.exr"),
        "--from",
        "cube",
        "--to",
        "latlong",
        "--size",
        "64",
        "-o",
        &d("back.png"),
    ]);
    assert_eq!(c, 0, "{err}");
    let back =
        textura::texture::load_image(Path::new(&d("back.png")), &Default::default()).unwrap();
    assert_eq!((back.image.width(), back.image.height()), (64, 32));
    assert_eq!(back.image.texel(10, 1).x, 1.0);
    assert!(back.image.texel(10, 28).x < 0.15);
    // Bad input: one clear message, status 1, no output.
    for (args, want) in [
        (
            vec![
                "envmap",
                "missing.png",
                "--from",
                "latlong",
                "--to",
                "cube",
                "-o",
                "x.png",
            ],
            "missing.png",
        ),
        (
            vec![
                "envmap", &ll_s, "--from", "flat", "--to", "cube", "-o", "x.png",
            ],
            "unknown texture layout",
        ),
        (
            vec![
                "envmap", &ll_s, "--from", "2d", "--to", "cube", "-o", "x.png",
            ],
            "not an environment layout",
        ),
        (
            vec![
                "envmap", &ll_s, "--from", "cube", "--to", "latlong", "-o", "x.png",
            ],
            "horizontal cross",
        ),
        (
            vec![
                "envmap", &ll_s, "--from", "latlong", "--to", "latlong", "-o", &ll_s,
            ],
            "input",
        ),
    ] {
        let (c, _, err) = run(&args);
        // 1 for textura's errors, 2 for clap's usage errors; never a panic.
        assert!(c == 1 || c == 2, "{args:?}: {c} {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    assert!(!Path::new("x.png").exists());
}

#[test]
fn render_writes_exr_with_the_float_colour_buffer() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(
        dir.path(),
        "hdr.toml",
        r#"
[output]
width = 8
height = 8
background_texture = "room"
[camera]
eye = [0.0, 0.0, 0.0]
center = [0.0, 1.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 10
[[texture]]
name = "room"
layout = "latlong"
procedural = { kind = "room", size = 64, lamp = 3.0 }
min_filter = "linear"
"#,
    );
    let out = dir.path().join("o.exr");
    let (c, _, err) = run(&["render", s.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(c, 0, "{err}");
    let img = textura::texture::load_image(&out, &Default::default()).unwrap();
    assert!(
        (img.image.texel(4, 4).x - 3.0).abs() < 1e-3,
        "{}",
        img.image.texel(4, 4)
    );
}

#[test]
fn sample_looks_directions_up_through_an_environment_layout() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/room_latlong.png");
    let dirs = [
        [0.0f32, 0.0, -1.0],
        [0.7, 0.7, 0.1],
        [-0.2, -0.9, 0.3],
        [0.0, 0.1, 1.0],
    ];
    let mut recs = Vec::new();
    for d in dirs {
        recs.extend_from_slice(&d);
        recs.extend_from_slice(&[1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0]);
    }
    let coords = dir.path().join("dirs.f32");
    write_f32(&coords, &recs);
    let out = dir.path().join("out.f32");
    let (c, _, err) = run(&[
        "sample",
        "--texture",
        scenes.to_str().unwrap(),
        "--layout",
        "latlong",
        "--min-filter",
        "linear",
        "--coords",
        coords.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{err}");
    let bytes = std::fs::read(&out).unwrap();
    let got: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    // The same bilinear lookup as the library's conversions make (the layout's wraps: the
    // last direction sits on the longitude seam).
    let img = textura::texture::load_image(&scenes, &Default::default()).unwrap();
    let map = textura::environment::EnvMap::new(
        textura::environment::Layout::LatLong,
        vec![img.image],
        img.encoding,
    )
    .unwrap();
    for (k, d) in dirs.iter().enumerate() {
        let want = map
            .lookup(textura::glam::Vec3::from(*d).as_dvec3())
            .unwrap();
        for ch in 0..4 {
            assert!(
                (got[4 * k + ch] - want[ch]).abs() < 1e-6,
                "record {k}: {:?} vs {want}",
                &got[4 * k..4 * k + 4]
            );
        }
    }
}

#[test]
fn bake_writes_a_light_map_per_object() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(
        dir.path(),
        "room.toml",
        r#"
[lighting]
global_ambient = [0.0, 0.0, 0.0, 1.0]
[[light]]
position = [0.0, 1.0, 0.0, 1.0]
[[object]]
name = "floor"
primitive = { kind = "plane", size = 2.0, repeat = 4.0 }
[[object]]
name = "ball"
primitive = { kind = "sphere" }
transform = { translate = [0.0, 0.5, 0.0], scale = [0.2, 0.2, 0.2] }
"#,
    );
    let out = dir.path().join("maps");
    let (c, stdout, err) = run(&[
        "bake",
        s.to_str().unwrap(),
        "--objects",
        "floor",
        "--size",
        "32",
        "--samples",
        "4",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{err}");
    assert!(stdout.contains("Mrays/s"), "{stdout}");
    let img = textura::texture::load_image(&out.join("floor.exr"), &Default::default()).unwrap();
    assert_eq!((img.image.width(), img.image.height()), (32, 32));
    // The ball's shadow falls on the floor's middle, under the light: darker than around it.
    let (mid, side) = (img.image.texel(16, 16).x, img.image.texel(16, 4).x);
    assert!(mid < 0.5 * side, "shadow {mid} vs {side}");
    // Unknown objects and objects without light-map coordinates are refused by name.
    let (c, _, err) = run(&[
        "bake",
        s.to_str().unwrap(),
        "--objects",
        "lamp",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(c, 1);
    assert!(err.contains("no object named \"lamp\""), "{err}");
}

#[test]
fn tile_check_and_make() {
    let dir = tempfile::tempdir().unwrap();
    let grass = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/grass.png");
    let (c, out, err) = run(&["tile", "check", grass.to_str().unwrap()]);
    assert_eq!(c, 0, "{err}");
    assert!(
        out.contains("seam ratio: left/right 1.9") && out.contains("repetition"),
        "{out}"
    );
    let made = dir.path().join("g.png");
    let (c, out, err) = run(&[
        "tile",
        "make",
        grass.to_str().unwrap(),
        "--method",
        "mirror",
        "-o",
        made.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{err}");
    assert!(
        out.contains("1024x1024 by mirror, seam ratio 0.000"),
        "{out}"
    );
    let (c, _, err) = run(&[
        "tile",
        "check",
        dir.path().join("missing.png").to_str().unwrap(),
    ]);
    assert_eq!(c, 1);
    assert!(err.contains("missing.png"), "{err}");
    let (c, _, err) = run(&[
        "tile",
        "make",
        grass.to_str().unwrap(),
        "--method",
        "wave",
        "-o",
        "x.png",
    ]);
    assert_ne!(c, 0);
    assert!(err.contains("tiling method"), "{err}");
    // Quilting to another size; --size is refused for the methods that keep the input's.
    let g = grass.to_str().unwrap();
    let q = dir.path().join("q.png");
    let q = q.to_str().unwrap();
    let (c, out, err) = run(&[
        "tile", "make", g, "--method", "quilt", "--size", "300", "-o", q,
    ]);
    assert_eq!(c, 0, "{err}");
    let side: u32 = out
        .split(": ")
        .nth(1)
        .unwrap()
        .split('x')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((270..=330).contains(&side), "{out}");
    let (c, _, err) = run(&[
        "tile", "make", g, "--method", "blend", "--size", "300", "-o", q,
    ]);
    assert_ne!(c, 0);
    assert!(err.contains("--size"), "{err}");
    // The Wang atlas: 4 x 4 tiles of 256.
    let a = dir.path().join("atlas.png");
    let (c, out, err) = run(&["tile", "wang", g, "-o", a.to_str().unwrap()]);
    assert_eq!(c, 0, "{err}");
    assert!(
        out.contains("16 Wang tiles of 256x256") && out.contains("(1024x1024)"),
        "{out}"
    );
    let img = image::open(&a).unwrap();
    assert_eq!((img.width(), img.height()), (1024, 1024));
}
