//! Bad input as a careless or hostile user gives it, through the real binary: each class
//! of the README's reliability table is a case here, with its message and exit status.
//! Nothing may panic, hang, exhaust memory, leave a file behind or overwrite an input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_textura"))
}

/// Runs the binary in `dir`; returns the exit status, stdout and stderr.
fn run_in(dir: &Path, args: &[&str]) -> (i32, Vec<u8>, String) {
    let o = bin().current_dir(dir).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        o.stdout,
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Every file in `dir`, for "nothing left behind".
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `render s.toml -o out.png [extra]` of `scene` must fail with status 1 and a message
/// containing `want`, writing nothing.
fn refused(scene: &str, extra: &[&str], want: &str) {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "s.toml", scene);
    let before = listing(dir.path());
    let mut args = vec!["render", "s.toml", "-o", "out.png"];
    args.extend_from_slice(extra);
    let (code, _, err) = run_in(dir.path(), &args);
    assert_eq!(code, 1, "{scene}\n{err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(want), "wanted {want:?} in: {err}");
    assert_eq!(listing(dir.path()), before, "files left behind");
}

const SMALL: &str = "[output]\nwidth = 8\nheight = 8\n";

#[test]
fn scene_values_out_of_range_are_located_errors() {
    let cases = [
        ("[output]\nbackground = [1,0,1,1,\"junk\",{a=1}]\n", "output.background[4]: invalid type"),
        ("[output]\nbackground = [1,0,1,1,0]\n", "output.background: needs exactly 4 numbers, got 5"),
        ("[camera]\neye = [0.0, 0.0, 1.0, 2.0, 3.0]\n", "camera.eye: needs exactly 3 numbers, got 5"),
        ("[[object]]\nprimitive = { kind = \"quad\" }\ntransform = { rotate = [1,0,0,1,2,3] }\n", "needs exactly 4 numbers, got 6"),
        ("[camera]\naspect = 0.0\n", "camera.aspect: 0 is not a positive finite number"),
        ("[camera]\naspect = nan\n", "camera.aspect: NaN is not a positive finite number"),
        ("[camera]\nfar = inf\n", "camera.far: must be finite numbers"),
        ("[camera]\neye = [nan, 0.0, 1.0]\n", "camera.eye: must be finite numbers"),
        ("[camera]\nprojection = \"ortho\"\nleft = nan\n", "camera.left: must be finite numbers"),
        ("[[light]]\nspot_cutoff = 90.0001\n", "light[0].spot_cutoff: 90.0001 is not in 0..=90 or 180"),
        ("[[light]]\nspot_cutoff = nan\n", "light[0].spot_cutoff"),
        ("[[light]]\nspot_exponent = 129.0\n", "light[0].spot_exponent: 129 is not in 0..=128"),
        ("[[light]]\nlinear_attenuation = -1.0\n", "light[0].linear_attenuation: -1 is not a finite number >= 0"),
        ("[[light]]\nspecular = [nan, 0.0, 0.0, 1.0]\n", "light[0].specular: must be finite numbers"),
        ("[lighting]\nglobal_ambient = [inf, 0.0, 0.0, 1.0]\n", "lighting.global_ambient: must be finite"),
        ("[[object]]\nprimitive = { kind = \"quad\" }\nmaterial = { ambient = [nan, 0.0, 0.0, 1.0] }\n", "object[0].material.ambient: must be finite"),
        ("[[object]]\nprimitive = { kind = \"quad\" }\ntransform = { rotate = [nan, 0.0, 1.0, 30.0] }\n", "object[0].transform.rotate: must be finite"),
        ("[[object]]\nprimitive = { kind = \"sphere\", size = nan }\n", "object[0].primitive.size: must be finite"),
        ("[[texture]]\nname = \"t\"\nwrap_s = \"repeet\"\n", "texture[0].wrap_s: unknown value \"repeet\" (use one of: repeat,"),
    ];
    for (text, want) in cases {
        let scene = match text.strip_prefix("[output]\n") {
            Some(rest) => format!("{SMALL}{rest}"),
            None => format!("{SMALL}{text}"),
        };
        refused(&scene, &[], want);
    }
    // A bad value given by --set is located at the --set, not at a line of the rewritten text.
    refused(
        SMALL,
        &["--set", "camera.aspect=0.0"],
        "s.toml: camera.aspect (from --set camera.aspect=0.0): 0 is not a positive finite number",
    );
}

#[test]
fn what_would_exhaust_memory_or_time_is_refused_before_it_starts() {
    let cases = [
        (
            "[[object]]\nprimitive = { kind = \"sphere\", slices = 4096, stacks = 4096 }\n",
            "object[0].primitive: a sphere of 16785409 vertices and 33554432 triangles would take",
        ),
        (
            "[[object]]\nprimitive = { kind = \"torus\", slices = 4096, stacks = 4096 }\n",
            "over the memory budget of 4096 MiB (raise it with --max-memory)",
        ),
        (
            "[[texture]]\nname = \"t\"\nprocedural = { kind = \"checker\", size = 16384 }\n",
            "texture[0].procedural: a 16384x16384 texture would take",
        ),
        (
            "[[texture]]\nname = \"t\"\nprocedural = { kind = \"perlin\", octaves = 4294967295 }\n",
            "octaves: 4294967295 is more than 16",
        ),
    ];
    for (text, want) in cases {
        refused(&format!("{SMALL}{text}"), &[], want);
    }
    // The budget is the user's to raise or lower.
    refused(
        &format!(
            "{SMALL}[[texture]]\nname = \"t\"\nprocedural = {{ kind = \"checker\", size = 512 }}\n"
        ),
        &["--max-memory", "4M"],
        "over the memory budget of 4 MiB",
    );
}

#[test]
fn nested_copies_are_bounded_in_depth_and_in_total() {
    let dir = tempfile::tempdir().unwrap();
    // A scene that copies itself.
    write(
        dir.path(),
        "self.toml",
        &format!("{SMALL}[[texture]]\nname = \"c\"\ncopy = {{ scene = \"self.toml\" }}\n"),
    );
    let (code, _, err) = run_in(dir.path(), &["render", "self.toml", "-o", "o.png"]);
    assert_eq!(code, 1);
    assert!(err.contains("nest more than 4 deep"), "{err}");
    // Four levels of ten copies each would be 11,110 renders.
    let mut inner = "leaf.toml".to_string();
    write(dir.path(), "leaf.toml", SMALL);
    for level in 0..4 {
        let mut text = SMALL.to_string();
        for k in 0..10 {
            text += &format!("[[texture]]\nname = \"c{k}\"\ncopy = {{ scene = \"{inner}\" }}\n");
        }
        inner = format!("level{level}.toml");
        write(dir.path(), &inner, &text);
    }
    let (code, _, err) = run_in(dir.path(), &["render", &inner, "-o", "o.png"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("more than 64 scenes rendered for copy textures in all"),
        "{err}"
    );
    assert!(!dir.path().join("o.png").exists());
}

#[test]
fn command_line_counts_have_safe_ranges() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "s.toml", SMALL);
    for args in [
        vec!["render", "s.toml", "-o", "o.png", "--threads", "5000"],
        vec!["render", "s.toml", "-o", "o.png", "--threads", "0"],
        vec![
            "bench",
            "render",
            "s.toml",
            "--frames",
            "18446744073709551615",
        ],
        vec!["render", "s.toml", "-o", "o.png", "--max-memory", "12Q"],
    ] {
        let (code, _, err) = run_in(dir.path(), &args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("invalid value"), "{err}");
        assert!(!dir.path().join("o.png").exists());
    }
}

#[test]
fn outputs_never_destroy_inputs_folders_or_special_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "s.toml", SMALL);
    let scene_bytes = std::fs::read(d.join("s.toml")).unwrap();
    // The output is the scene itself: refused, the scene untouched.
    let (code, _, err) = run_in(d, &["render", "s.toml", "-o", "s.toml"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("refusing to write the output over an input"),
        "{err}"
    );
    assert_eq!(std::fs::read(d.join("s.toml")).unwrap(), scene_bytes);
    // ... or one of its textures.
    std::fs::write(d.join("t.png"), []).unwrap();
    image::RgbaImage::from_raw(1, 1, vec![9; 4])
        .unwrap()
        .save(d.join("t.png"))
        .unwrap();
    let tex = std::fs::read(d.join("t.png")).unwrap();
    write(
        d,
        "t.toml",
        &format!("{SMALL}[[texture]]\nname = \"t\"\nimage = \"t.png\"\n"),
    );
    let (code, _, err) = run_in(d, &["render", "t.toml", "-o", "t.png"]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(std::fs::read(d.join("t.png")).unwrap(), tex);
    // Folders are refused before anything is written, and no temporary file stays.
    let before = listing(d);
    for out in [".", "/", "sub/", d.to_str().unwrap()] {
        let (code, _, err) = run_in(d, &["render", "s.toml", "-o", out]);
        assert_eq!(code, 1, "{out}");
        assert!(err.contains("is a folder"), "{out}: {err}");
    }
    assert_eq!(listing(d), before);
    // A special file is written into, never replaced.
    let (code, _, err) = run_in(d, &["render", "s.toml", "-o", "/dev/null"]);
    assert_eq!(code, 0, "{err}");
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(!meta.is_file(), "/dev/null is still a device");
    // `-o -` writes the PNG to standard output.
    let (code, out, _) = run_in(d, &["render", "s.toml", "-o", "-"]);
    assert_eq!(code, 0);
    assert!(out.starts_with(b"\x89PNG"));
    // A link is followed: its target is written, the link stays a link.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("target.png", d.join("link.png")).unwrap();
        let (code, _, err) = run_in(d, &["render", "s.toml", "-o", "link.png"]);
        assert_eq!(code, 0, "{err}");
        assert!(std::fs::symlink_metadata(d.join("link.png"))
            .unwrap()
            .file_type()
            .is_symlink());
        assert!(std::fs::read(d.join("target.png"))
            .unwrap()
            .starts_with(b"\x89PNG"));
    }
    // `sample --out` over its own coordinates.
    std::fs::write(d.join("in.f32"), [0u8; 24]).unwrap();
    let (code, _, err) = run_in(
        d,
        &[
            "sample",
            "--texture",
            "t.png",
            "--coords",
            "in.f32",
            "--out",
            "in.f32",
        ],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("refusing"), "{err}");
    assert_eq!(std::fs::read(d.join("in.f32")).unwrap(), vec![0u8; 24]);
}

#[test]
fn info_reads_only_the_header_of_a_huge_declared_image() {
    // A 100000 x 100000 PNG header (IHDR) and nothing else: 40 GB if decoded.
    let dir = tempfile::tempdir().unwrap();
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(100000u32.to_be_bytes());
    ihdr.extend(100000u32.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    // IHDR, then one IDAT (zlib of a single zero byte), then IEND: 69 bytes in all.
    let chunk = |png: &mut Vec<u8>, body: &[u8]| {
        png.extend((body.len() as u32 - 4).to_be_bytes());
        png.extend(body);
        png.extend(crc32(body).to_be_bytes());
    };
    chunk(&mut png, &ihdr);
    chunk(&mut png, b"IDAT\x78\x9c\x63\x00\x00\x00\x01\x00\x01");
    chunk(&mut png, b"IEND");
    std::fs::write(dir.path().join("huge.png"), &png).unwrap();
    let (code, _, err) = run_in(dir.path(), &["info", "huge.png"]);
    assert_eq!(code, 1);
    assert!(err.contains("100000x100000 exceeds the limits"), "{err}");
    let (code, out, err) = run_in(
        dir.path(),
        &["info", "huge.png", "--max-image-size", "100000"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(String::from_utf8_lossy(&out).contains("huge.png: 100000x100000"));
}

/// PNG's CRC-32 of a chunk's type and data.
fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn a_mesh_file_renders_on_its_own() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "tri.obj",
        "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n",
    );
    let (code, _, err) = run_in(
        dir.path(),
        &[
            "render",
            "tri.obj",
            "-o",
            "tri.png",
            "--set",
            "output.width=64",
            "--set",
            "output.height=64",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let img = image::open(dir.path().join("tri.png")).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (64, 64));
    // Framed: the triangle covers the centre, lit by the headlight; the corners are background.
    let (c, corner) = (img.get_pixel(32, 36).0, img.get_pixel(0, 0).0);
    assert_ne!(c, corner);
    assert!(c[0] > 150, "{c:?}");
}

#[test]
fn uv_bakes_a_mapping_into_an_obj() {
    let dir = tempfile::tempdir().unwrap();
    // A ring of quads around y (a cylinder's side): the seam at -z must be split.
    let mut obj = String::new();
    let n = 12;
    for i in 0..n {
        let a = std::f32::consts::TAU * i as f32 / n as f32;
        obj += &format!(
            "v {} -1 {}\nv {} 1 {}\n",
            a.sin(),
            a.cos(),
            a.sin(),
            a.cos()
        );
    }
    for i in 0..n {
        let (a, b) = (2 * i + 1, 2 * ((i + 1) % n) + 1);
        obj += &format!("f {a} {b} {} {}\n", b + 1, a + 1);
    }
    write(dir.path(), "ring.obj", &obj);
    let (code, out, err) = run_in(
        dir.path(),
        &[
            "uv",
            "ring.obj",
            "--surface",
            "cylinder",
            "-o",
            "ring_uv.obj",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(String::from_utf8_lossy(&out).contains("ring_uv.obj: 26 vertices, 24 triangles"));
    let text = std::fs::read_to_string(dir.path().join("ring_uv.obj")).unwrap();
    let s: Vec<f32> = text
        .lines()
        .filter_map(|l| l.strip_prefix("vt "))
        .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(
        s.len(),
        26,
        "24 ring vertices and the two split at the seam"
    );
    // The formula s = 0.5 + atan2(x, z) / 2pi: the front (z = 1) is s = 1/2.
    assert!(s.iter().any(|&x| (x - 0.5).abs() < 1e-6), "{s:?}");
    // Refused: the output over the input; an unknown surface.
    let (code, _, err) = run_in(
        dir.path(),
        &["uv", "ring.obj", "--surface", "cone", "-o", "x.obj"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown intermediate surface 'cone'"), "{err}");
    let (code, _, _) = run_in(
        dir.path(),
        &["uv", "ring.obj", "--surface", "plane", "-o", "ring.obj"],
    );
    assert_eq!(code, 1);
}

#[test]
fn a_sweep_renders_one_captioned_image_per_value() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "s.toml",
        &format!("{SMALL}[[texture]]\nname = \"t\"\nprocedural = {{ kind = \"checker\", size = 8 }}\n[[object]]\nprimitive = {{ kind = \"quad\" }}\nlighting = false\n[[object.unit]]\ntexture = \"t\"\n"),
    );
    let (code, _, err) = run_in(
        dir.path(),
        &[
            "render",
            "s.toml",
            "-o",
            "strip.png",
            "--sweep",
            "texture.0.mag_filter=nearest,linear,nearest",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let img = image::open(dir.path().join("strip.png"))
        .unwrap()
        .to_rgba8();
    // Three 8-pixel images with 4-pixel gaps, and a caption band below.
    assert_eq!(img.width(), 3 * (8 + 4) + 4);
    assert!(img.height() > 8 + 10);
    // A value the key does not take is the usual located error, naming the --set.
    let (code, _, err) = run_in(
        dir.path(),
        &[
            "render",
            "s.toml",
            "-o",
            "strip2.png",
            "--sweep",
            "texture.0.mag_filter=nearest,cubic",
        ],
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("(from --set texture.0.mag_filter=cubic)")
            && err.contains("unknown value \"cubic\""),
        "{err}"
    );
    assert!(!dir.path().join("strip2.png").exists());
}

#[cfg(unix)]
#[test]
fn ctrl_c_while_writing_leaves_nothing_behind() {
    // A big output takes a while to encode: interrupt the process while its temporary file
    // exists; it must exit with 130 and leave neither the output nor the temporary file.
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "big.toml",
        "[output]\nwidth = 8192\nheight = 8192\n[[texture]]\nname = \"t\"\nprocedural = { kind = \"random\", size = 64 }\nmin_filter = \"nearest\"\nmag_filter = \"nearest\"\n[[object]]\nprimitive = { kind = \"quad\", size = 2.0 }\nlighting = false\n[[object.unit]]\ntexture = \"t\"\n",
    );
    let mut child = bin()
        .current_dir(dir.path())
        .args(["render", "big.toml", "-o", "out.png", "--threads", "2"])
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let mut seen = false;
    while start.elapsed().as_secs() < 60 {
        if listing(dir.path()).iter().any(|n| n.contains(".tmp")) {
            seen = true;
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    if !seen {
        // Too fast to catch on this machine: nothing to interrupt.
        let _ = child.wait();
        return;
    }
    let pid = child.id().to_string();
    Command::new("kill").args(["-INT", &pid]).status().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert_eq!(
        listing(dir.path()),
        vec!["big.toml".to_string()],
        "files left behind"
    );
}

#[test]
fn bump_turns_a_height_ramp_into_normals_tilted_against_it() {
    // Height rising along +u (to the right): the normal map's red (x) is below 1/2 (towards -u),
    // green (y) is 1/2, blue (z) high: the correct signs, not the lecture's step 5.
    let dir = tempfile::tempdir().unwrap();
    let ramp = image::GrayImage::from_fn(32, 8, |x, _| image::Luma([(x * 8) as u8]));
    ramp.save(dir.path().join("h.png")).unwrap();
    let (code, _, err) = run_in(
        dir.path(),
        &["bump", "h.png", "-o", "n.png", "--scale", "0.2"],
    );
    assert_eq!(code, 0, "{err}");
    let n = image::open(dir.path().join("n.png")).unwrap().to_rgba8();
    let p = n.get_pixel(16, 4).0;
    assert!(
        p[0] < 120 && (p[1] as i32 - 128).abs() <= 1 && p[2] > 200,
        "{p:?}"
    );
    let (code, _, err) = run_in(dir.path(), &["bump", "h.png", "-o", "g.png", "--gradient"]);
    assert_eq!(code, 1);
    assert!(err.contains("give a .exr name"), "{err}");
}

#[cfg(unix)]
#[test]
fn a_reader_that_stops_early_ends_the_program_without_a_panic() {
    // `bench render` prints two lines; a reader that closes the pipe after the first (as
    // `| head -1` does) must not make the second `println!` panic.
    use std::io::Read;
    use std::process::Stdio;
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/procedural_bricks.toml");
    let mut child = bin()
        .args(["bench", "render"])
        .arg(&scene)
        .args(["--frames", "2"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
    // Killed by SIGPIPE (no exit code), or done before the pipe closed.
    assert!(status.code().is_none_or(|c| c == 0), "{status:?}: {err}");
}
