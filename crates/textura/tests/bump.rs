//! Bump and normal mapping through whole scenes, against lighting computed in the test.

use std::path::Path;

use glam::{Vec3, Vec4};
use textura::scene::{self, Budget};
use textura::texture::{save_exr, Image};

fn render_in(dir: &Path, src: &str, set: &[&str]) -> textura::pipeline::Framebuffer {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let p = scene::load_str(src, &dir.join("t.toml"), &set, &Budget::default()).unwrap();
    p.render().unwrap().0
}

/// A unit square in the xy plane seen straight on, s = x and t = 1 - y (so |S_u| = |S_v| =
/// 1), lit by one directional light along (1, 0, 1) with diffuse only; `extra` adds keys to
/// the object.
fn square(extra: &str) -> String {
    format!(
        r#"
[output]
width = 64
height = 64
[camera]
projection = "ortho"
left = 0.0
right = 1.0
bottom = 0.0
top = 1.0
near = -1.0
far = 1.0
eye = [0.0, 0.0, 0.0]
center = [0.0, 0.0, -1.0]
[lighting]
global_ambient = [0.0, 0.0, 0.0, 1.0]
[[light]]
position = [1.0, 0.0, 1.0, 0.0]
[[texture]]
name = "ramp"
image = "ramp.exr"
min_filter = "linear"
[[texture]]
name = "flat"
image = "flat.exr"
min_filter = "linear"
[[texture]]
name = "flat8"
image = "flat8.png"
min_filter = "linear"
[[object]]
faces = "quads"
shading = "phong"
material = {{ ambient = [0.0, 0.0, 0.0, 1.0], diffuse = [1.0, 1.0, 1.0, 1.0] }}
vertices = [
  {{ position = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0], texcoord = [0.0, 1.0] }},
  {{ position = [1.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0], texcoord = [1.0, 1.0] }},
  {{ position = [1.0, 1.0, 0.0], normal = [0.0, 0.0, 1.0], texcoord = [1.0, 0.0] }},
  {{ position = [0.0, 1.0, 0.0], normal = [0.0, 0.0, 1.0], texcoord = [0.0, 0.0] }},
]
{extra}
"#
    )
}

/// The test's textures: a height ramp h = s (exact in float), a flat height and flat normal
/// maps in float and 8-bit.
fn textures(dir: &Path) {
    let ramp = Image::from_fn(64, 8, |i, _| Vec4::splat((i as f32 + 0.5) / 64.0)).unwrap();
    save_exr(&dir.join("ramp.exr"), &ramp).unwrap();
    let flat = Image::filled(8, 8, Vec4::new(0.5, 0.5, 1.0, 1.0)).unwrap();
    save_exr(&dir.join("flat.exr"), &flat).unwrap();
    textura::texture::save_png(
        &dir.join("flat8.png"),
        &flat,
        textura::texture::Encoding::Unorm8,
    )
    .unwrap();
}

#[test]
fn a_height_ramp_along_u_tilts_the_lit_normal_towards_minus_u() {
    let dir = tempfile::tempdir().unwrap();
    textures(dir.path());
    let a = 0.5f32;
    let lit = |n: Vec3| {
        n.normalize()
            .dot(Vec3::new(1.0, 0.0, 1.0).normalize())
            .max(0.0)
    };
    let want = lit(Vec3::new(-a, 0.0, 1.0));
    let wrong = lit(Vec3::new(a, 0.0, 1.0));
    let check = |signs: &str| {
        let fb = render_in(
            dir.path(),
            &square(&format!(
                "bump = {{ texture = \"ramp\", scale = {a}, signs = \"{signs}\" }}"
            )),
            &[],
        );
        // Away from the ramp's wrap at s = 0 and 1 (central differences across REPEAT).
        let mut worst = 0f32;
        for y in 4..60 {
            for x in 4..60 {
                worst = worst.max((fb.pixel_f32(x, y).x - want).abs());
            }
        }
        worst
    };
    let derived = check("derived");
    assert!(
        derived <= 1.0 / 255.0,
        "derived signs: off by {}",
        derived * 255.0
    );
    // The lecture's signs light the ramp as if it rose the other way: far from the analytic
    // colour (which is why the derived ones are used).
    let lecture = check("lecture");
    assert!(lecture > 0.5, "lecture signs should fail: {lecture}");
    assert!((want - wrong).abs() > 0.5);
}

#[test]
fn a_flat_height_or_flat_normal_map_gives_the_unbumped_image() {
    let dir = tempfile::tempdir().unwrap();
    textures(dir.path());
    let plain = render_in(dir.path(), &square(""), &[]);
    // A constant height (here: the flat map's red channel, 0.5 everywhere) changes nothing.
    let bumped = render_in(
        dir.path(),
        &square("bump = { texture = \"flat\", scale = 3.0 }"),
        &[],
    );
    assert_eq!(plain.read_pixels(), bumped.read_pixels());
    // A float normal map of (0.5, 0.5, 1): exactly the interpolated normal.
    let nm = render_in(
        dir.path(),
        &square("normal_map = { texture = \"flat\" }"),
        &[],
    );
    assert_eq!(plain.read_pixels(), nm.read_pixels());
    // In 8 bits 0.5 is 128/255, a hair off (0.004): within one step.
    let nm8 = render_in(
        dir.path(),
        &square("normal_map = { texture = \"flat8\" }"),
        &[],
    );
    for (a, b) in plain.read_pixels().iter().zip(nm8.read_pixels()) {
        assert!(
            a.iter().zip(b).all(|(x, y)| x.abs_diff(*y) <= 1),
            "{a:?} {b:?}"
        );
    }
}

#[test]
fn mirrored_uvs_light_both_halves_alike() {
    // Two halves of a square, the right one's texture mirrored (s runs back from 1 to 0);
    // a normal map tilted up the picture (+v, green up) and a light from +y: both halves
    // tilt towards the light, because the right half's tangent frame is left-handed (w = -1).
    let dir = tempfile::tempdir().unwrap();
    let tilt = Vec3::new(0.0, 0.4, 1.0).normalize();
    let img = Image::filled(8, 8, (tilt * 0.5 + 0.5).extend(1.0)).unwrap();
    save_exr(&dir.path().join("tilt.exr"), &img).unwrap();
    let src = r#"
[output]
width = 64
height = 32
[camera]
projection = "ortho"
left = 0.0
right = 2.0
bottom = 0.0
top = 1.0
near = -1.0
far = 1.0
eye = [0.0, 0.0, 0.0]
center = [0.0, 0.0, -1.0]
[lighting]
global_ambient = [0.0, 0.0, 0.0, 1.0]
[[light]]
position = [0.0, 1.0, 1.0, 0.0]
[[texture]]
name = "tilt"
image = "tilt.exr"
min_filter = "linear"
[[object]]
faces = "triangles"
shading = "phong"
material = { ambient = [0.0, 0.0, 0.0, 1.0], diffuse = [1.0, 1.0, 1.0, 1.0] }
normal_map = { texture = "tilt" }
vertices = [
  { position = [0.0, 0.0, 0.0], texcoord = [0.0, 1.0] },
  { position = [1.0, 0.0, 0.0], texcoord = [1.0, 1.0] },
  { position = [1.0, 1.0, 0.0], texcoord = [1.0, 0.0] },
  { position = [0.0, 0.0, 0.0], texcoord = [0.0, 1.0] },
  { position = [1.0, 1.0, 0.0], texcoord = [1.0, 0.0] },
  { position = [0.0, 1.0, 0.0], texcoord = [0.0, 0.0] },
  { position = [1.0, 0.0, 0.0], texcoord = [1.0, 1.0] },
  { position = [2.0, 0.0, 0.0], texcoord = [0.0, 1.0] },
  { position = [2.0, 1.0, 0.0], texcoord = [0.0, 0.0] },
  { position = [1.0, 0.0, 0.0], texcoord = [1.0, 1.0] },
  { position = [2.0, 1.0, 0.0], texcoord = [0.0, 0.0] },
  { position = [1.0, 1.0, 0.0], texcoord = [1.0, 0.0] },
]
"#;
    let fb = render_in(dir.path(), src, &[]);
    let want = tilt.dot(Vec3::new(0.0, 1.0, 1.0).normalize());
    for (x, y) in [(10, 16), (22, 8), (42, 16), (54, 24)] {
        let c = fb.pixel_f32(x, y).x;
        assert!((c - want).abs() <= 1.0 / 255.0, "({x}, {y}): {c} vs {want}");
    }
}

#[test]
fn minified_bumps_fade_instead_of_sparkling() {
    // A receding plane with a fine random height and a specular light: where the plane is
    // minified, the gradient's mipmaps average the slopes to zero, so no pixel there is
    // brighter than the unbumped plane's brightest; without mipmaps it sparkles.
    let dir = tempfile::tempdir().unwrap();
    let src = |min: &str, bump: bool| {
        format!(
            r#"
[output]
width = 128
height = 128
[camera]
eye = [0.0, 0.6, 3.0]
center = [0.0, 0.0, -6.0]
fovy = 60
[lighting]
global_ambient = [0.0, 0.0, 0.0, 1.0]
[[light]]
position = [0.0, 1.0, -1.5, 0.0]
specular = [1.0, 1.0, 1.0, 1.0]
[[texture]]
name = "h"
procedural = {{ kind = "random", size = 256, seed = 5 }}
min_filter = "{min}"
[[object]]
primitive = {{ kind = "plane", repeat = 8.0 }}
transform = {{ scale = [4.0, 1.0, 12.0] }}
shading = "phong"
material = {{ ambient = [0.0, 0.0, 0.0, 1.0], diffuse = [0.3, 0.3, 0.3, 1.0], specular = [1.0, 1.0, 1.0, 1.0], shininess = 20.0 }}
{}
"#,
            if bump {
                "bump = { texture = \"h\", scale = 0.002 }"
            } else {
                ""
            }
        )
    };
    let far_max = |fb: &textura::pipeline::Framebuffer| {
        // The far half of the plane (upper rows of the picture, below the horizon).
        let mut m = 0f32;
        for y in 60..80 {
            for x in 0..128 {
                m = m.max(fb.pixel_f32(x, y).x);
            }
        }
        m
    };
    let plain = far_max(&render_in(
        dir.path(),
        &src("linear_mipmap_linear", false),
        &[],
    ));
    let mipped = far_max(&render_in(
        dir.path(),
        &src("linear_mipmap_linear", true),
        &[],
    ));
    let sparkly = far_max(&render_in(dir.path(), &src("linear", true), &[]));
    assert!(
        mipped <= plain + 2.0 / 255.0,
        "mipmapped: {mipped} vs unbumped {plain}"
    );
    assert!(
        sparkly > plain + 0.1,
        "without mipmaps the far bumps sparkle: {sparkly} vs {plain}"
    );
}

#[test]
fn bump_and_normal_map_keys_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    textures(dir.path());
    let cases = [
        ("bump = { texture = \"nope\" }", "no texture named \"nope\""),
        (
            "bump = { texture = \"ramp\", texcoord = 9 }",
            "out of range",
        ),
        ("bump = { texture = \"ramp\", scale = nan }", "finite"),
        (
            "bump = { texture = \"ramp\" }\nnormal_map = { texture = \"flat\" }",
            "not both",
        ),
        (
            "normal_map = { texture = \"flat\", green = \"sideways\" }",
            "green",
        ),
        ("bump = { texture = \"ramp\", signs = \"mine\" }", "signs"),
    ];
    for (extra, want) in cases {
        let e = scene::load_str(
            &square(extra),
            &dir.path().join("t.toml"),
            &[],
            &Budget::default(),
        )
        .map(|_| ())
        .unwrap_err()
        .to_string();
        assert!(e.contains(want), "{extra}\n-> {e}");
    }
    // A lit object with a bump map but Gouraud shading says it is lit per fragment, once.
    let p = scene::load_str(
        &square("bump = { texture = \"ramp\" }").replace("shading = \"phong\"", ""),
        &dir.path().join("t.toml"),
        &[],
        &Budget::default(),
    )
    .unwrap();
    let w: Vec<String> = p.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(
        w.iter().filter(|w| w.contains("lit per fragment")).count(),
        1,
        "{w:?}"
    );
}

#[test]
fn normal_map_mipmaps_hold_unit_normals() {
    // A map of normals tilted alternately left and right: averaged, they shorten; each level
    // is renormalised.
    let img = Image::from_fn(16, 16, |i, _| {
        let n = Vec3::new(if i % 2 == 0 { 0.6 } else { -0.6 }, 0.0, 0.8);
        (n * 0.5 + 0.5).extend(1.0)
    })
    .unwrap();
    let t = textura::texture::bump::normal_map_texture(&img, textura::texture::Encoding::Float32)
        .unwrap();
    let levels = t.levels(0);
    assert_eq!(levels.len(), 5);
    for l in &levels[1..] {
        for c in l.texels().iter() {
            let n = c.truncate() * 2.0 - 1.0;
            assert!((n.length() - 1.0).abs() < 1e-5, "{n}");
        }
    }
}
