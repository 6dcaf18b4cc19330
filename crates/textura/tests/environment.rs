//! Environment mapping through whole scenes: lookups by direction against ray-traced
//! references, per vertex against GL's texgen, the lat-long seam, the background, HDR, and
//! capture by rendering.

use std::path::Path;

use glam::{DVec3, Mat4, Vec3, Vec4};
use textura::environment::{room::room, EnvMap, Layout};
use textura::scene::{self, Budget};
use textura::texture::Encoding;

fn render(src: &str) -> textura::pipeline::Framebuffer {
    let p = scene::load_str(src, Path::new("test.toml"), &[], &Budget::default()).unwrap();
    p.render().unwrap().0
}

fn prepared(src: &str) -> scene::Prepared {
    scene::load_str(src, Path::new("test.toml"), &[], &Budget::default()).unwrap()
}

/// gluPerspective(fovy, 1, near, far) and gluLookAt, as textura builds them.
fn camera(fovy: f32, eye: Vec3, center: Vec3) -> (Mat4, Mat4) {
    (
        textura::pipeline::transform::perspective(fovy, 1.0, 0.1, 100.0),
        textura::pipeline::transform::look_at(eye, center, Vec3::Y),
    )
}

/// The world-space view ray through the centre of pixel (x, y) (y from the bottom).
fn ray(proj: Mat4, view: Mat4, n: u32, x: u32, y: u32) -> (Vec3, Vec3) {
    let inv = (proj * view).inverse();
    let ndc = |z: f32| {
        let v = inv
            * Vec4::new(
                2.0 * (x as f32 + 0.5) / n as f32 - 1.0,
                2.0 * (y as f32 + 0.5) / n as f32 - 1.0,
                z,
                1.0,
            );
        v.truncate() / v.w
    };
    let (a, b) = (ndc(-1.0), ndc(1.0));
    (a, (b - a).normalize())
}

/// The room in lat-long at 256, filtered LINEAR (no mipmaps), the same map the scene makes.
fn room_latlong() -> EnvMap {
    EnvMap::from_fn(Layout::LatLong, 256, Encoding::Unorm8, 4, |d| room(d, 1.0)).unwrap()
}

const ROOM: &str = r#"
[[texture]]
name = "room"
layout = "latlong"
procedural = { kind = "room", size = 256 }
min_filter = "linear"
"#;

#[test]
fn a_flat_mirror_reflects_the_environment_as_a_ray_tracer_sees_it() {
    let n = 96;
    let (eye, center) = (Vec3::new(0.0, 1.5, 2.5), Vec3::new(0.0, 0.0, -0.5));
    let src = format!(
        r#"
[output]
width = {n}
height = {n}
[camera]
eye = [0.0, 1.5, 2.5]
center = [0.0, 0.0, -0.5]
fovy = 60
{ROOM}
[[object]]
primitive = {{ kind = "quad" }}
transform = {{ rotate = [1.0, 0.0, 0.0, -90.0], scale = [3.0, 3.0, 1.0] }}
lighting = false
[[object.unit]]
texture = "room"
env = "replace"
"#
    );
    let fb = render(&src);
    let map = room_latlong();
    let (proj, view) = camera(60.0, eye, center);
    let (mut worst, mut sum, mut count) = (0f32, 0f32, 0);
    for y in 0..n {
        for x in 0..n {
            let (o, d) = ray(proj, view, n, x, y);
            // The mirror: the plane y = 0 within |x|, |z| < 2.9 (inside the quad's edges).
            if d.y >= 0.0 {
                continue;
            }
            let hit = o + d * (-o.y / d.y);
            if hit.x.abs() > 2.9 || hit.z.abs() > 2.9 {
                continue;
            }
            let r = DVec3::new(d.x as f64, -d.y as f64, d.z as f64);
            let want = map.lookup(r).unwrap();
            let got = fb.pixel_f32(x, y);
            let e = (got - want).truncate().abs().max_element();
            worst = worst.max(e);
            sum += e;
            count += 1;
        }
    }
    assert!(count > 4000, "{count} mirror pixels");
    // One 8-bit step: the fragment's direction is the ray's to f32 precision.
    assert!(worst <= 1.5 / 255.0, "worst {}", worst * 255.0);
    assert!(
        sum / (count as f32) < 0.35 / 255.0,
        "mean {}",
        sum / count as f32 * 255.0
    );
}

#[test]
fn the_background_is_the_environment_through_the_camera() {
    let n = 64;
    let src = format!(
        r#"
[output]
width = {n}
height = {n}
background_texture = "room"
[camera]
eye = [0.0, 0.0, 0.0]
center = [0.3, 0.2, -1.0]
fovy = 90
{ROOM}
"#
    );
    let fb = render(&src);
    let map = room_latlong();
    let (proj, view) = camera(90.0, Vec3::ZERO, Vec3::new(0.3, 0.2, -1.0));
    let mut worst = 0f32;
    for y in (0..n).step_by(3) {
        for x in (0..n).step_by(3) {
            let (_, d) = ray(proj, view, n, x, y);
            let want = map.lookup(d.as_dvec3()).unwrap();
            worst = worst.max((fb.pixel_f32(x, y) - want).truncate().abs().max_element());
        }
    }
    assert!(worst <= 1.5 / 255.0, "worst {}", worst * 255.0);
}

#[test]
fn refraction_with_equal_indices_is_the_view_ray_and_normal_lookups_follow_the_normal() {
    let scene = |extra: &str| {
        format!(
            r#"
[output]
width = 48
height = 48
[camera]
eye = [0.0, 0.0, 3.0]
{ROOM}
[[object]]
primitive = {{ kind = "sphere" }}
lighting = false
[[object.unit]]
texture = "room"
env = "replace"
{extra}
"#
        )
    };
    let a = render(&scene("direction = \"refraction\"\neta = 1.0"));
    let b = render(&scene("direction = \"view\""));
    assert_eq!(a.read_pixels(), b.read_pixels());
    // The normal at the sphere's centre, seen from +z, points at +z: the yellow wall.
    let n = render(&scene("direction = \"normal\""));
    let c = n.pixel_f32(24, 24);
    assert!(c.x > 0.8 && c.y > 0.6 && c.z < 0.3, "{c}");
}

#[test]
fn per_vertex_cube_lookups_in_eye_space_are_gls_reflection_map() {
    let scene = |unit: &str| {
        format!(
            r#"
[output]
width = 96
height = 96
[camera]
eye = [0.0, 1.0, 3.0]
[[texture]]
name = "room"
layout = "cube"
procedural = {{ kind = "room", size = 32 }}
min_filter = "linear_mipmap_linear"
[[object]]
primitive = {{ kind = "torus" }}
lighting = false
[[object.unit]]
texture = "room"
env = "replace"
{unit}
"#
        )
    };
    let ours = render(&scene("per = \"vertex\"\nspace = \"eye\""));
    let gl = render(&scene(
        "texgen = { s = { mode = \"reflection_map\" }, t = { mode = \"reflection_map\" }, r = { mode = \"reflection_map\" } }",
    ));
    let mut differ = 0;
    for (a, b) in ours.read_pixels().iter().zip(gl.read_pixels()) {
        let d = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
        assert!(d <= 1, "{a:?} vs {b:?}");
        differ += (d > 0) as usize;
    }
    // The same formula, in another order of operations: at most a rounding apart.
    assert!(differ < 96 * 96 / 50, "{differ} pixels differ");
}

/// A lat-long map that varies with latitude only (a ramp from the top to the bottom),
/// mipmapped: its coarsest level is one colour, so a lookup whose level jumps shows it.
const BANDS: &str = r#"
[[texture]]
name = "bands"
layout = "latlong"
procedural = { kind = "gradient", size = 256, vertical = true, color_a = [0.9, 0.5, 0.1, 1.0], color_b = [0.1, 0.3, 0.8, 1.0] }
min_filter = "linear_mipmap_linear"
"#;

#[test]
fn the_latlong_seam_has_no_line_with_the_analytic_footprint() {
    let scene = |footprint: &str| {
        format!(
            r#"
[output]
width = 128
height = 128
[camera]
eye = [0.03, 0.0, 3.0]
center = [0.03, 0.0, 0.0]
{BANDS}
[[object]]
primitive = {{ kind = "sphere", slices = 64, stacks = 32 }}
lighting = false
[[object.unit]]
texture = "bands"
env = "replace"
direction = "normal"
footprint = "{footprint}"
"#
        )
    };
    // Seen from +z, the normals facing the eye point along +z, the longitude seam: it runs
    // down the middle of the picture.
    let analytic = render(&scene("analytic"));
    let quad = render(&scene("quad"));
    // Any pixel against its neighbours two pixels away along the row, over the sphere
    // (the seam is where the normal's x changes sign; where it falls inside a quad,
    // GL's differences jump by the whole texture width there).
    let jump = |fb: &textura::pipeline::Framebuffer| {
        let mut worst = 0f32;
        for y in 8..120 {
            for x in 8..120 {
                let (l, c, r) = (
                    fb.pixel_f32(x - 2, y),
                    fb.pixel_f32(x, y),
                    fb.pixel_f32(x + 2, y),
                );
                // Inside the sphere only (the clear colour is black).
                if [l, c, r].iter().any(|p| p.truncate() == Vec3::ZERO) {
                    continue;
                }
                let side = (l + r) * 0.5;
                worst = worst.max((c - side).truncate().abs().max_element());
            }
        }
        worst
    };
    let (ja, jq) = (jump(&analytic), jump(&quad));
    assert!(jq > 0.1, "GL's quad differences show the seam line ({jq})");
    assert!(ja < 0.02, "the chain rule's footprint has none ({ja})");
}

#[test]
fn hdr_environments_stay_float_and_exposure_scales_the_png() {
    let src = r#"
[output]
width = 16
height = 16
background_texture = "sky"
[camera]
eye = [0.0, 0.0, 0.0]
center = [0.0, 1.0, 0.0]
up = [0.0, 0.0, -1.0]
fovy = 20
[[texture]]
name = "sky"
layout = "cube"
procedural = { kind = "room", size = 32, lamp = 8.0 }
min_filter = "linear"
"#;
    let p = prepared(src);
    assert!(p.hdr, "a float texture makes the colour buffer float");
    let (fb, _) = p.render().unwrap();
    let c = fb.pixel_f32(8, 8);
    assert!((c.x - 8.0).abs() < 1e-3, "the lamp straight up: {c}");
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("a.exr");
    fb.save(&exr, false, 1.0).unwrap();
    let back = textura::texture::load_image(&exr, &Default::default()).unwrap();
    assert!((back.image.texel(8, 8).x - 8.0).abs() < 1e-3);
    let png = dir.path().join("a.png");
    fb.save(&png, false, 0.1).unwrap();
    let back = textura::texture::load_image(&png, &Default::default()).unwrap();
    assert!((back.image.texel(8, 8).x - 0.8).abs() < 1.0 / 255.0);
    // Forced to RGBA8, the lamp clamps to 1.
    let p = scene::load_str(
        src,
        Path::new("t.toml"),
        &["output.framebuffer=\"rgba8\"".into()],
        &Budget::default(),
    )
    .unwrap();
    assert!(!p.hdr);
    assert_eq!(p.render().unwrap().0.pixel_f32(8, 8).x, 1.0);
}

#[test]
fn a_captured_cube_map_shows_the_walls_where_they_are() {
    // A mirror sphere at the centre of a box whose walls are +x red, -x green, +y white,
    // -y brown, -z blue, +z yellow, seen from +z.
    let wall = |t: &str, r: &str, c: &str| {
        format!(
            "[[object]]\nprimitive = {{ kind = \"quad\" }}\ntransform = {{ translate = {t}, rotate = {r}, scale = [4.0, 4.0, 1.0] }}\nlighting = false\ncolor = {c}\n"
        )
    };
    let mut src = String::from(
        r#"
[output]
width = 128
height = 128
[camera]
eye = [0.0, 0.0, 2.5]
fovy = 50
[[texture]]
name = "around"
capture = { position = [0.0, 0.0, 0.0], size = 32 }
min_filter = "linear"
[[object]]
name = "mirror"
primitive = { kind = "sphere", slices = 48, stacks = 24 }
lighting = false
[[object.unit]]
texture = "around"
env = "replace"
"#,
    );
    for (t, r, c) in [
        (
            "[4.0, 0.0, 0.0]",
            "[0.0, 1.0, 0.0, -90.0]",
            "[1.0, 0.0, 0.0, 1.0]",
        ),
        (
            "[-4.0, 0.0, 0.0]",
            "[0.0, 1.0, 0.0, 90.0]",
            "[0.0, 1.0, 0.0, 1.0]",
        ),
        (
            "[0.0, 4.0, 0.0]",
            "[1.0, 0.0, 0.0, 90.0]",
            "[1.0, 1.0, 1.0, 1.0]",
        ),
        (
            "[0.0, -4.0, 0.0]",
            "[1.0, 0.0, 0.0, -90.0]",
            "[0.4, 0.3, 0.2, 1.0]",
        ),
        (
            "[0.0, 0.0, -4.0]",
            "[0.0, 1.0, 0.0, 0.0]",
            "[0.0, 0.0, 1.0, 1.0]",
        ),
        (
            "[0.0, 0.0, 4.0]",
            "[0.0, 1.0, 0.0, 180.0]",
            "[1.0, 1.0, 0.0, 1.0]",
        ),
    ] {
        src.push_str(&wall(t, r, c));
    }
    let fb = render(&src);
    let px = |x, y| fb.pixel(x, y);
    // The sphere spans about 40 pixels each side of the centre (64, 64).
    assert_eq!(px(100, 64), [255, 0, 0, 255], "right: +x red");
    assert_eq!(px(28, 64), [0, 255, 0, 255], "left: -x green");
    assert_eq!(px(64, 100), [255, 255, 255, 255], "top: +y white");
    assert_eq!(px(64, 28), [102, 77, 51, 255], "bottom: -y floor");
    assert_eq!(
        px(64, 64),
        [255, 255, 0, 255],
        "centre: +z yellow, behind the camera"
    );
    assert_eq!(
        px(2, 2),
        [0, 0, 255, 255],
        "the blue wall behind the sphere"
    );
    // The same capture as a lat-long map: the same colours.
    let ll = render(&src.replace("size = 32 }", "size = 64, layout = \"latlong\" }"));
    for (x, y) in [(100, 64), (28, 64), (64, 100), (64, 64)] {
        assert_eq!(ll.pixel(x, y), fb.pixel(x, y), "({x}, {y})");
    }
    // Leaving out the red wall shows the black clear colour there instead.
    let dark = render(&src.replace("size = 32 }", "size = 32, exclude = [\"object1\"] }"));
    assert_eq!(dark.pixel(100, 64), [0, 0, 0, 255]);
}

#[test]
fn environment_keys_are_checked() {
    let bad = [
        (
            "[[texture]]\nname = \"a\"\nprocedural = { kind = \"checker\" }\n[[object]]\nprimitive = { kind = \"quad\" }\n[[object.unit]]\ntexture = \"a\"\ndirection = \"view\"\n",
            "not an environment",
        ),
        (
            "[[texture]]\nname = \"a\"\nprocedural = { kind = \"room\" }\n",
            "give the texture a layout",
        ),
        (
            "[[texture]]\nname = \"a\"\nlayout = \"latlong\"\nprocedural = { kind = \"room\", checks = 3 }\n",
            "has no effect",
        ),
        (
            "[output]\nbackground_texture = \"nope\"\n",
            "no texture named",
        ),
        (
            "[[texture]]\nname = \"a\"\ncapture = { size = 16, exclude = [\"ghost\"] }\n",
            "no object named \"ghost\"",
        ),
        (
            "[[object]]\nname = \"x\"\nprimitive = { kind = \"quad\" }\n[[object]]\nname = \"x\"\nprimitive = { kind = \"quad\" }\n",
            "used twice",
        ),
        ("[output]\nexposure = -1.0\n", "exposure"),
    ];
    for (src, want) in bad {
        let e = scene::load_str(src, Path::new("t.toml"), &[], &Budget::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{src}\n-> {e}");
    }
}
