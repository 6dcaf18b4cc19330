//! Seamless tiling on natural textures: scikit-image's CC0 brick, grass and gravel photographs.

use std::path::Path;

use textura::texture::tiling::{make_tileable, repetition, seams, TileMethod};
use textura::texture::{load_image, LoadOptions};

fn photo(name: &str) -> textura::texture::Image {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name);
    load_image(&p, &LoadOptions::default()).unwrap().image
}

#[test]
fn the_photographs_have_seams_and_the_made_textures_do_not() {
    for name in ["brick.png", "grass.png", "gravel.png"] {
        let img = photo(name);
        let raw = seams(&img).ratio();
        assert!(raw > 2.0, "{name}: raw seam ratio {raw}");
        for m in [
            TileMethod::Blend,
            TileMethod::Mirror,
            TileMethod::Poisson,
            TileMethod::Quilt,
        ] {
            let made = make_tileable(&img, m).unwrap();
            let r = seams(&made).ratio();
            // The gradient-domain correction evens out brightness, not structure: the brick's
            // top and bottom rows cut its courses at different heights, which no step field
            // can join (1.41 where blend and mirror reach 0.68 and 0).
            let limit = if m == TileMethod::Poisson && name == "brick.png" {
                1.5
            } else {
                1.2
            };
            assert!(r <= limit, "{name} by {m:?}: seam ratio {r}");
            // Colour statistics kept: mean and standard deviation within 2%... of the range
            // the blend's cross-fade narrows the deviation most, where it averages two images.
            let stats = |i: &textura::texture::Image| {
                let v: Vec<f64> = i.texels().iter().map(|c| c.x as f64).collect();
                let mean = v.iter().sum::<f64>() / v.len() as f64;
                let sd =
                    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
                (mean, sd)
            };
            let ((m0, s0), (m1, s1)) = (stats(&img), stats(&made));
            eprintln!("{name} {m:?}: seam {r:.3}, mean {m0:.4} -> {m1:.4}, sd {s0:.4} -> {s1:.4}");
            // Quilting picks patches by how well they fit, which leans a little towards the
            // exemplar's smoother (here darker) parts: 3% for it.
            let mean_tol = if m == TileMethod::Quilt { 0.03 } else { 0.02 };
            assert!(
                (m1 - m0).abs() / m0 < mean_tol,
                "{name} by {m:?}: mean {m0} -> {m1}"
            );
            if m == TileMethod::Mirror || m == TileMethod::Poisson {
                assert!(
                    (s1 - s0).abs() / s0 < 0.02,
                    "{name} by {m:?}: sd {s0} -> {s1}"
                );
            }
        }
        assert!(repetition(&img) > 1.0);
    }
}

#[test]
fn the_tileable_key_makes_a_scene_texture_seamless() {
    // A quad showing the grass texture once, texel for texel, through REPEAT across the
    // picture's seam at its middle: the step across it against the steps beside it.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let scene = |extra: &str| {
        format!(
            r#"
[output]
width = 128
height = 64
[camera]
projection = "ortho"
left = 0.0
right = 128.0
bottom = 0.0
top = 64.0
near = -1.0
far = 1.0
eye = [0.0, 0.0, 0.0]
center = [0.0, 0.0, -1.0]
[[texture]]
name = "g"
image = "grass.png"
min_filter = "nearest"
mag_filter = "nearest"
{extra}
[[object]]
faces = "quads"
lighting = false
vertices = [
  {{ position = [0.0, 0.0, 0.0], texcoord = [0.875, 0.125] }},
  {{ position = [128.0, 0.0, 0.0], texcoord = [1.125, 0.125] }},
  {{ position = [128.0, 64.0, 0.0], texcoord = [1.125, 0.0] }},
  {{ position = [0.0, 64.0, 0.0], texcoord = [0.875, 0.0] }},
]
[[object.unit]]
texture = "g"
env = "replace"
"#
        )
    };
    let render = |extra: &str| {
        textura::scene::load_str(&scene(extra), &dir.join("t.toml"), &[], &Default::default())
            .unwrap()
            .render()
            .unwrap()
            .0
    };
    // The seam sits between columns 63 and 64 (s = 1); the ratio of the step there to the
    // steps either side, over the rows.
    let ratio = |fb: &textura::pipeline::Framebuffer| {
        let (mut seam, mut side) = (0.0, 0.0);
        for y in 0..64 {
            let px = |x: u32| fb.pixel_f32(x, y).x;
            seam += (px(64) - px(63)).abs();
            side += ((px(63) - px(62)).abs() + (px(65) - px(64)).abs()) / 2.0;
        }
        seam / side
    };
    let raw = ratio(&render(""));
    let made = ratio(&render("tileable = \"blend\""));
    assert!(raw > 1.5 && made < 1.2, "raw {raw}, blend {made}");
    let e = textura::scene::load_str(
        &scene("tileable = \"blend\"\nlayout = \"latlong\""),
        &dir.join("t.toml"),
        &[],
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("tileable"), "{e}");
}
