//! Seamless tiling on natural textures: scikit-image's CC0 brick, grass and gravel photographs.

use std::path::Path;

use textura::texture::tiling::{make_tileable, periodicity, repetition, seams, TileMethod};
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
            // Colour statistics kept: mean and standard deviation within 2% (the blend's
            // cross-fade and the quilts' choice of patches would narrow them by 5 to 8%: both
            // give the exemplar's histogram back).
            let ((m0, s0), (m1, s1)) = (mean_sd(&img, 0), mean_sd(&made, 0));
            eprintln!("{name} {m:?}: seam {r:.3}, mean {m0:.4} -> {m1:.4}, sd {s0:.4} -> {s1:.4}");
            assert!(
                (m1 - m0).abs() / m0 < 0.02,
                "{name} by {m:?}: mean {m0} -> {m1}"
            );
            assert!(
                (s1 - s0).abs() / s0 < 0.02,
                "{name} by {m:?}: sd {s0} -> {s1}"
            );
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

/// The texture `name` tiled by `mode` (trilinear, `aniso`), bound.
fn tiled(name: &str, mode: textura::texture::TilingMode) -> textura::texture::Texture {
    use textura::texture::{BaseFormat, Encoding, Texture};
    Texture::tiled(
        photo(name),
        BaseFormat::Rgba,
        Encoding::Unorm8,
        true,
        mode,
        0,
    )
    .unwrap()
}

/// `n x n` lookups one texel of the exemplar apart (texel for texel, level 0) from `(s0, t0)`,
/// as a picture.
fn texel_for_texel(
    tex: &textura::texture::Texture,
    n: u32,
    s0: f32,
    t0: f32,
    texel: f32,
    mag: textura::sampler::MagFilter,
) -> textura::texture::Image {
    use textura::sampler::{Footprint, MinFilter, SamplerState};
    let b = SamplerState {
        min_filter: MinFilter::LinearMipmapLinear,
        mag_filter: mag,
        ..SamplerState::default()
    }
    .bind(tex)
    .unwrap();
    textura::texture::Image::from_fn(n, n, |i, j| {
        let (s, t) = (s0 + (i as f32 + 0.5) * texel, t0 + (j as f32 + 0.5) * texel);
        b.sample(&Footprint::new(s, t, texel, 0.0, 0.0, texel), 0.0)
    })
    .unwrap()
}

fn mean_sd(img: &textura::texture::Image, c: usize) -> (f64, f64) {
    let v: Vec<f64> = img.texels().iter().map(|t| t[c] as f64).collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
    (mean, sd)
}

#[test]
fn stochastic_and_wang_keep_the_statistics_and_do_not_repeat() {
    use textura::sampler::MagFilter;
    use textura::texture::TilingMode;
    for name in ["grass.png", "gravel.png"] {
        let ex = photo(name);
        let period = ex.width();
        let texel = 1.0 / period as f32;
        // Two by two periods at `step` texels per lookup.
        let look = |mode, mag, step: f32| {
            texel_for_texel(&tiled(name, mode), 2 * period, 0.3, 0.7, texel * step, mag)
        };
        // NEAREST lookups one texel apart return texels: their statistics against the
        // exemplar's, and the repetition one period on. REPEAT: the same picture every period.
        let plain = look(TilingMode::Repeat, MagFilter::Nearest, 1.0);
        let rep = periodicity(&plain, period, period);
        assert!(rep > 0.5, "{name}: REPEAT periodicity {rep}");
        // Made tileable (no seams), it repeats just as much.
        let quilted = {
            use textura::texture::{BaseFormat, Encoding, Texture};
            let q = make_tileable(&ex, TileMethod::Quilt).unwrap();
            let tex = Texture::with_mipmaps(q.clone(), BaseFormat::Rgba, Encoding::Unorm8).unwrap();
            let img = texel_for_texel(
                &tex,
                2 * q.width(),
                0.3,
                0.7,
                1.0 / q.width() as f32,
                MagFilter::Nearest,
            );
            periodicity(&img, q.width(), q.width())
        };
        eprintln!("{name}: REPEAT periodicity {rep:.3}, made tileable by quilting {quilted:.3}");
        assert!(
            quilted > 0.5,
            "{name}: quilted REPEAT periodicity {quilted}"
        );
        // Bilinear lookups (which smooth any texture between texel centres) at a step that
        // meets every phase between texel centres: against REPEAT's at the same step.
        let plain_linear = look(TilingMode::Repeat, MagFilter::Linear, 1.137);
        for mode in [TilingMode::Stochastic, TilingMode::Wang] {
            for (mag, step, reference) in [
                (MagFilter::Nearest, 1.0, &ex),
                (MagFilter::Linear, 1.137, &plain_linear),
            ] {
                let img = look(mode, mag, step);
                for c in 0..3 {
                    let ((m0, s0), (m1, s1)) = (mean_sd(reference, c), mean_sd(&img, c));
                    eprintln!(
                        "{name} {mode:?} {mag:?} channel {c}: mean {m0:.4} -> {m1:.4}, sd {s0:.4} -> {s1:.4}"
                    );
                    assert!(
                        (m1 - m0).abs() / m0 < 0.03,
                        "{name} {mode:?} {mag:?}: mean {m0} -> {m1}"
                    );
                    // The variance (the issue's measure) within 3%.
                    assert!(
                        (s1 * s1 - s0 * s0).abs() / (s0 * s0) < 0.03,
                        "{name} {mode:?} {mag:?}: sd {s0} -> {s1}"
                    );
                }
                if mag == MagFilter::Nearest {
                    let p = periodicity(&img, period, period);
                    eprintln!("{name} {mode:?}: periodicity {p:.3} (REPEAT {rep:.3})");
                    // Wang tiles repeat their edge strips (two per direction, a seventh of a
                    // tile each) and, one time in 16, a whole tile: a small peak remains.
                    let limit = if mode == TilingMode::Stochastic {
                        0.05
                    } else {
                        0.2
                    };
                    assert!(p < limit, "{name} {mode:?}: periodicity {p}");
                }
            }
        }
    }
}

#[test]
fn minified_far_enough_a_tiled_texture_is_its_mean() {
    use textura::sampler::{Footprint, MinFilter, SamplerState};
    use textura::texture::TilingMode;
    let ex = photo("gravel.png");
    for mode in [TilingMode::Stochastic, TilingMode::Wang] {
        let tex = tiled("gravel.png", mode);
        let b = SamplerState {
            min_filter: MinFilter::LinearMipmapLinear,
            ..SamplerState::default()
        }
        .bind(&tex)
        .unwrap();
        for k in 0..50 {
            let (s, t) = (k as f32 * 1.37 - 20.0, k as f32 * 0.91 + 3.0);
            // Derivatives of 4 periods: the last level.
            let c = b.sample(&Footprint::new(s, t, 4.0, 0.0, 0.0, 4.0), 0.0);
            for ch in 0..3 {
                let m = mean_sd(&ex, ch).0;
                // The stochastic table maps the last level to the exemplar's mean (its
                // levels are averaged in float); the Wang atlas's mean is its tiles', within
                // 3% of the exemplar's.
                let tol = if mode == TilingMode::Stochastic {
                    1e-4
                } else {
                    0.03 * m
                };
                assert!(
                    (c[ch] as f64 - m).abs() <= tol + 1e-6,
                    "{mode:?}: {c} vs {m}"
                );
            }
        }
    }
}

#[test]
fn wang_filtering_reads_the_layouts_neighbours_across_tile_borders() {
    use textura::sampler::{Footprint, MagFilter, MinFilter, SamplerState, Wrap};
    use textura::texture::wang::{atlas, Layout, ATLAS};
    use textura::texture::{BaseFormat, Encoding, Image, Texture, TilingMode};
    let ex = photo("grass.png");
    let tex = tiled("grass.png", TilingMode::Wang);
    let (at, sz) = atlas(&ex, 0).unwrap();
    let t = sz.tile;
    // The layout of 6 x 6 cells, composed into one picture tile by tile.
    let layout = Layout { seed: 0 };
    let cells = ex.width() / t;
    let n = 6u32;
    let composed = Image::from_fn(n * t, n * t, |x, y| {
        let (i, j) = layout.cell((x / t) as i64, (y / t) as i64);
        at.texel(i * t + x % t, j * t + y % t)
    })
    .unwrap();
    let reference = Texture::with_mipmaps(composed, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
    let state = SamplerState {
        min_filter: MinFilter::LinearMipmapLinear,
        mag_filter: MagFilter::Linear,
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
        ..SamplerState::default()
    };
    let wang = SamplerState {
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::Repeat,
        ..state
    }
    .bind(&tex)
    .unwrap();
    let refb = state.bind(&reference).unwrap();
    // Points along every inner tile border (within half a texel of it, where bilinear reads
    // both sides) and at the corners; s in the composed picture is cell / n.
    let mut worst = 0.0f32;
    let unit = cells as f32; // cells per unit of s
    for b in 1..n {
        for k in 0..200 {
            let along = 0.3 + (n as f32 - 0.6) * k as f32 / 199.0;
            for (cx, cy) in [
                (
                    b as f32 + 0.3 / t as f32 * (k % 3) as f32 - 0.2 / t as f32,
                    along,
                ),
                (
                    along,
                    b as f32 - 0.4 / t as f32 + 0.25 / t as f32 * (k % 4) as f32,
                ),
            ] {
                let d = 1.0 / t as f32;
                let w = wang.sample(
                    &Footprint::new(
                        cx / unit,
                        cy / unit,
                        d / unit * 0.5,
                        0.0,
                        0.0,
                        d / unit * 0.5,
                    ),
                    0.0,
                );
                let r = refb.sample(
                    &Footprint::new(
                        cx / n as f32,
                        cy / n as f32,
                        d / n as f32 * 0.5,
                        0.0,
                        0.0,
                        d / n as f32 * 0.5,
                    ),
                    0.0,
                );
                worst = worst.max((w - r).abs().max_element());
            }
        }
    }
    // The same texels, filtered by the same weights: equal but for the rounding of the two
    // coordinates (a texel's neighbour from another tile would differ by tenths).
    eprintln!("bilinear across tile borders: worst difference {worst}");
    assert!(
        worst < 1e-3,
        "bilinear across tile borders differs by {worst}"
    );
    assert_eq!(ATLAS, 4);
}

#[test]
fn tiled_scenes_render_the_same_on_any_thread_count_and_refuse_what_has_no_effect() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let load =
        |src: &str| textura::scene::load_str(src, &dir.join("t.toml"), &[], &Default::default());
    for name in [
        "tile_field_grass_stochastic.toml",
        "tile_field_grass_wang.toml",
    ] {
        let src = std::fs::read_to_string(dir.join(name)).unwrap();
        let scene = load(&src).unwrap();
        let render = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| scene.render().unwrap().0.read_pixels().to_vec())
        };
        let one = render(1);
        assert_eq!(one, render(2), "{name}");
        assert_eq!(one, render(5), "{name}");
        // Not the REPEAT picture.
        let plain = load(&src.replace("tiling = ", "# tiling = ")).unwrap();
        assert_ne!(
            one,
            plain.render().unwrap().0.read_pixels().to_vec(),
            "{name}"
        );
    }
    let base = r#"
[[texture]]
name = "g"
image = "grass.png"
tiling = "stochastic"
EXTRA
[[object]]
primitive = { kind = "plane" }
[[object.unit]]
texture = "g"
"#;
    for (extra, field, why) in [
        (
            "wrap_s = \"clamp_to_edge\"",
            "texture[0].wrap_s",
            "has no effect with tiling",
        ),
        ("layout = \"latlong\"", "texture[0].tiling", "environment"),
    ] {
        let e = load(&base.replace("EXTRA", extra)).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains(why), "{extra}: {e}");
    }
    let tiny = base
        .replace(
            "image = \"grass.png\"",
            "procedural = { kind = \"checker\", size = 16 }",
        )
        .replace("stochastic", "wang");
    let e = load(&tiny.replace("EXTRA", "")).unwrap_err().to_string();
    assert!(
        e.contains("texture[0].tiling") && e.contains("32x32"),
        "{e}"
    );
}
