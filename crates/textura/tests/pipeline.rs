//! The pipeline against values computed independently: coverage rules, perspective-correct
//! interpolation, depth, blending, texenv on real draws, clipping, and determinism.

use glam::{Mat4, Vec2, Vec3, Vec4};
use textura::pipeline::{
    self, transform, BlendFactor, CompareFunc, DrawState, EnvMode, Framebuffer, Mesh, TextureUnit,
    Vertex,
};
use textura::sampler::{MagFilter, MinFilter, SamplerState, Wrap};
use textura::texture::{procedural::Procedural, BaseFormat, Encoding, Image, Texture};

fn vtx(x: f32, y: f32, z: f32, s: f32, t: f32) -> Vertex {
    Vertex::new(Vec3::new(x, y, z), Vec3::Z, Vec2::new(s, t))
}

/// An orthographic state mapping [0, w] x [0, h] to the window.
fn pixel_state(w: u32, h: u32) -> DrawState<'static> {
    let mut st = DrawState::new(w, h);
    st.clip_from_eye = transform::ortho(0.0, w as f32, 0.0, h as f32, -1.0, 1.0);
    st
}

#[test]
fn shared_edges_have_no_gaps_and_no_double_hits() {
    // A 7x5 grid of jittered vertices over [0,64]^2, split into triangles, drawn with additive
    // blending of 0.2: every pixel centre must be covered exactly once.
    let (w, h) = (64u32, 64u32);
    let mut mesh = Mesh::default();
    let (nx, ny) = (7, 5);
    for j in 0..=ny {
        for i in 0..=nx {
            let jitter = |k: u32| ((k.wrapping_mul(2654435761) >> 16) % 97) as f32 / 97.0 - 0.5;
            let (fx, fy) = (
                i as f32 / nx as f32 * w as f32,
                j as f32 / ny as f32 * h as f32,
            );
            let inner = i > 0 && i < nx && j > 0 && j < ny;
            let (dx, dy) = if inner {
                (jitter(i * 31 + j) * 5.0, jitter(i * 7 + j * 13 + 5) * 5.0)
            } else {
                (0.0, 0.0)
            };
            mesh.vertices.push(vtx(fx + dx, fy + dy, 0.0, 0.0, 0.0));
        }
    }
    for j in 0..ny {
        for i in 0..nx {
            let k = j * (nx + 1) + i;
            let (a, b, c, d) = (k, k + 1, k + nx + 2, k + nx + 1);
            // Alternate the diagonal so edges of every slope appear.
            if (i + j) % 2 == 0 {
                mesh.triangles.push([a, b, c]);
                mesh.triangles.push([a, c, d]);
            } else {
                mesh.triangles.push([a, b, d]);
                mesh.triangles.push([b, c, d]);
            }
        }
    }
    let mut st = pixel_state(w, h);
    st.color = Some(Vec4::new(0.2, 0.2, 0.2, 0.2));
    st.depth_test = None;
    st.blend = Some((BlendFactor::One, BlendFactor::One));
    let mut fb = Framebuffer::new(w, h).unwrap();
    pipeline::draw(&mut fb, &mesh, &st).unwrap();
    for y in 0..h {
        for x in 0..w {
            assert_eq!(
                fb.pixel(x, y)[0],
                51,
                "pixel ({x},{y}) hit {} times",
                fb.pixel(x, y)[0] as f32 / 51.0
            );
        }
    }
}

#[test]
fn top_left_rule_on_an_axis_aligned_square() {
    // A square from (2,2) to (6,6): pixel centres 2.5..5.5 are inside; edges at integer
    // coordinates never pass through centres, so exactly 4x4 pixels.
    let mut st = pixel_state(8, 8);
    st.color = Some(Vec4::ONE);
    let mesh = Mesh::quad([
        vtx(2.0, 2.0, 0.0, 0.0, 0.0),
        vtx(6.0, 2.0, 0.0, 0.0, 0.0),
        vtx(6.0, 6.0, 0.0, 0.0, 0.0),
        vtx(2.0, 6.0, 0.0, 0.0, 0.0),
    ]);
    let mut fb = Framebuffer::new(8, 8).unwrap();
    pipeline::draw(&mut fb, &mesh, &st).unwrap();
    let count = (0..8)
        .flat_map(|y| (0..8).map(move |x| (x, y)))
        .filter(|&(x, y)| fb.pixel(x, y)[0] == 255)
        .count();
    assert_eq!(count, 16);
    // A square whose edges pass through centres (x from 2.5 to 5.5): the left edge x = 2.5 is
    // included, the right x = 5.5 excluded; bottom y = 2.5 excluded, top y = 5.5 included.
    let mesh = Mesh::quad([
        vtx(2.5, 2.5, 0.0, 0.0, 0.0),
        vtx(5.5, 2.5, 0.0, 0.0, 0.0),
        vtx(5.5, 5.5, 0.0, 0.0, 0.0),
        vtx(2.5, 5.5, 0.0, 0.0, 0.0),
    ]);
    let mut fb = Framebuffer::new(8, 8).unwrap();
    pipeline::draw(&mut fb, &mesh, &st).unwrap();
    assert_eq!(fb.pixel(2, 3)[0], 255, "left edge included");
    assert_eq!(fb.pixel(5, 3)[0], 0, "right edge excluded");
    assert_eq!(fb.pixel(3, 5)[0], 255, "top edge included");
    assert_eq!(fb.pixel(3, 2)[0], 0, "bottom edge excluded");
}

/// A 256-wide 1D-like ramp texture: texel i has red = i/255, so the red channel tells s.
fn ramp_texture() -> Texture {
    let img = Image::from_fn(256, 1, |i, _| Vec4::new(i as f32 / 255.0, 0.0, 0.0, 1.0)).unwrap();
    Texture::new_2d(vec![img], BaseFormat::Rgba, Encoding::Unorm8).unwrap()
}

#[test]
fn texture_coordinates_are_interpolated_perspective_correctly() {
    // A plane receding from z = -1 to z = -9 under gluPerspective; s runs 0..1 along depth.
    let tex = ramp_texture();
    let sampler = SamplerState {
        min_filter: MinFilter::Nearest,
        mag_filter: MagFilter::Nearest,
        wrap_s: Wrap::ClampToEdge,
        ..SamplerState::default()
    };
    let (w, h) = (64u32, 64u32);
    let mut st = DrawState::new(w, h);
    st.clip_from_eye = transform::perspective(90.0, 1.0, 0.5, 20.0);
    let mut unit = TextureUnit::new(sampler.bind(&tex).unwrap());
    unit.env = EnvMode::Replace;
    st.units.push(unit);
    // Floor y = -1, x in [-1, 1], z from -1 (s = 0) to -9 (s = 1).
    let mesh = Mesh::quad([
        vtx(-1.0, -1.0, -1.0, 0.0, 0.5),
        vtx(1.0, -1.0, -1.0, 0.0, 0.5),
        vtx(1.0, -1.0, -9.0, 1.0, 0.5),
        vtx(-1.0, -1.0, -9.0, 1.0, 0.5),
    ]);
    let mut fb = Framebuffer::new(w, h).unwrap();
    pipeline::draw(&mut fb, &mesh, &st).unwrap();
    // For the pixel centre (32.5, y + 0.5): the eye ray hits y = -1 at depth z = -1/ndc_y
    // (90-degree fov: ndc_y = y_e / -z_e), so s = (-z - 1)/8. Compare the texel chosen.
    let mut checked = 0;
    for y in 0..32u32 {
        let ndc_y = (y as f64 + 0.5) / h as f64 * 2.0 - 1.0;
        let depth = -1.0 / ndc_y; // -z_e
        if !(1.0..=9.0).contains(&depth) {
            continue;
        }
        let s = (depth - 1.0) / 8.0;
        let texel = (s * 256.0).floor().min(255.0);
        let got = fb.pixel(32, y)[0] as f64;
        // Allow one texel where s*256 is within 0.05 of a boundary (f32 vs f64 arithmetic).
        let frac = s * 256.0 - (s * 256.0).floor();
        let tol = if !(0.05..=0.95).contains(&frac) {
            1.0
        } else {
            0.0
        };
        assert!(
            (got - texel).abs() <= tol,
            "row {y}: texel {got}, expected {texel} (s = {s})"
        );
        checked += 1;
    }
    assert!(checked > 10, "{checked}");
}

#[test]
fn projective_coordinates_divide_by_q() {
    let tex = ramp_texture();
    let sampler = SamplerState {
        min_filter: MinFilter::Nearest,
        mag_filter: MagFilter::Nearest,
        ..SamplerState::default()
    };
    let render = |q: f32| {
        let mut st = pixel_state(32, 32);
        let mut unit = TextureUnit::new(sampler.bind(&tex).unwrap());
        unit.env = EnvMode::Replace;
        st.units.push(unit);
        let mut v = [
            vtx(0.0, 0.0, 0.0, 0.0, 0.0),
            vtx(32.0, 0.0, 0.0, 1.0, 0.0),
            vtx(32.0, 32.0, 0.0, 1.0, 1.0),
            vtx(0.0, 32.0, 0.0, 0.0, 1.0),
        ];
        for x in &mut v {
            x.texcoords[0] *= q; // (s q, t q, 0, q)
        }
        let mut fb = Framebuffer::new(32, 32).unwrap();
        pipeline::draw(&mut fb, &Mesh::quad(v), &st).unwrap();
        fb.read_pixels().to_vec()
    };
    assert_eq!(render(1.0), render(3.0));
}

#[test]
fn depth_test_keeps_the_nearer_surface_in_any_order() {
    let quad = |z: f32| {
        Mesh::quad([
            vtx(0.0, 0.0, z, 0.0, 0.0),
            vtx(8.0, 0.0, z, 0.0, 0.0),
            vtx(8.0, 8.0, z, 0.0, 0.0),
            vtx(0.0, 8.0, z, 0.0, 0.0),
        ])
    };
    for order in [[0.5f32, -0.5], [-0.5, 0.5]] {
        let mut fb = Framebuffer::new(8, 8).unwrap();
        for z in order {
            let mut st = pixel_state(8, 8);
            // glOrtho near -1 far 1: eye z = 0.5 is nearer (window depth 0.25) than -0.5.
            st.color = Some(if z > 0.0 {
                Vec4::new(1.0, 0.0, 0.0, 1.0)
            } else {
                Vec4::new(0.0, 0.0, 1.0, 1.0)
            });
            pipeline::draw(&mut fb, &quad(z), &st).unwrap();
        }
        assert_eq!(fb.pixel(4, 4), [255, 0, 0, 255]);
        assert!((fb.depth_at(4, 4) - 0.25).abs() < 1e-6);
    }
    let mut st = pixel_state(8, 8);
    st.depth_test = Some(CompareFunc::Greater);
    st.color = Some(Vec4::ONE);
    let mut fb = Framebuffer::new(8, 8).unwrap();
    pipeline::draw(&mut fb, &quad(0.0), &st).unwrap();
    assert_eq!(
        fb.pixel(4, 4),
        [0, 0, 0, 0],
        "nothing is farther than the cleared depth 1"
    );
}

#[test]
fn a_clear_fused_into_a_draw_equals_clearing_first() {
    // A 40-row framebuffer (three bands, the last one short) full of leftovers from an
    // earlier draw; a triangle drawn with `clear` must leave exactly what glClear then the
    // draw leaves, in pixels and depths, inside and outside the triangle.
    let (w, h) = (37u32, 40u32);
    let tri = Mesh {
        vertices: vec![
            vtx(3.0, 2.0, 0.5, 0.0, 0.0),
            vtx(30.0, 9.0, -0.5, 0.0, 0.0),
            vtx(12.0, 36.0, 0.0, 0.0, 0.0),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let full = Mesh::quad([
        vtx(0.0, 0.0, 0.9, 0.0, 0.0),
        vtx(w as f32, 0.0, 0.9, 0.0, 0.0),
        vtx(w as f32, h as f32, 0.9, 0.0, 0.0),
        vtx(0.0, h as f32, 0.9, 0.0, 0.0),
    ]);
    let clear = pipeline::Clear {
        color: Vec4::new(0.2, 0.4, 0.6, 1.0),
        depth: 0.75,
    };
    let mut stale = Framebuffer::new(w, h).unwrap();
    let mut st = pixel_state(w, h);
    st.color = Some(Vec4::new(1.0, 1.0, 0.0, 1.0));
    pipeline::draw(&mut stale, &full, &st).unwrap();
    st.color = Some(Vec4::new(0.0, 1.0, 0.0, 1.0));
    let mut first = stale.clone();
    first.clear_color(clear.color);
    first.clear_depth(clear.depth);
    pipeline::draw(&mut first, &tri, &st).unwrap();
    let mut fused = stale.clone();
    st.clear = Some(clear);
    pipeline::draw(&mut fused, &tri, &st).unwrap();
    assert_eq!(fused.read_pixels(), first.read_pixels());
    for y in 0..h {
        for x in 0..w {
            assert_eq!(
                fused.depth_at(x, y),
                first.depth_at(x, y),
                "depth at ({x}, {y})"
            );
        }
    }
    assert_eq!(
        fused.pixel(0, h - 1),
        [51, 102, 153, 255],
        "outside: the clear colour"
    );
    assert_eq!(
        fused.pixel(12, 12),
        [0, 255, 0, 255],
        "inside: the triangle"
    );
}

#[test]
fn alpha_blending_and_alpha_test() {
    let full = Mesh::quad([
        vtx(0.0, 0.0, 0.0, 0.0, 0.0),
        vtx(4.0, 0.0, 0.0, 0.0, 0.0),
        vtx(4.0, 4.0, 0.0, 0.0, 0.0),
        vtx(0.0, 4.0, 0.0, 0.0, 0.0),
    ]);
    let mut fb = Framebuffer::new(4, 4).unwrap();
    fb.clear_color(Vec4::new(0.0, 0.0, 1.0, 1.0));
    let mut st = pixel_state(4, 4);
    st.depth_test = None;
    st.color = Some(Vec4::new(1.0, 0.0, 0.0, 0.5));
    st.blend = Some((BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha));
    pipeline::draw(&mut fb, &full, &st).unwrap();
    // glBlendFunc applies to alpha too: 0.5 * 0.5 + 1 * 0.5 = 0.75.
    assert_eq!(fb.pixel(1, 1), [128, 0, 128, 191]);
    st.alpha_test = Some((CompareFunc::Greater, 0.6));
    st.color = Some(Vec4::new(0.0, 1.0, 0.0, 0.5));
    pipeline::draw(&mut fb, &full, &st).unwrap();
    assert_eq!(
        fb.pixel(1, 1),
        [128, 0, 128, 191],
        "alpha 0.5 fails GREATER 0.6"
    );
}

#[test]
fn modulate_multiplies_the_lit_colour_by_the_texel() {
    let img = Image::filled(4, 4, Vec4::new(0.5, 1.0, 0.25, 1.0)).unwrap();
    let tex = Texture::new_2d(vec![img], BaseFormat::Rgb, Encoding::Unorm8).unwrap();
    let sampler = SamplerState {
        min_filter: MinFilter::Linear,
        ..SamplerState::default()
    };
    let mut st = pixel_state(4, 4);
    st.color = Some(Vec4::new(0.8, 0.4, 1.0, 0.6));
    st.units.push(TextureUnit::new(sampler.bind(&tex).unwrap()));
    let mut fb = Framebuffer::new(4, 4).unwrap();
    let full = Mesh::quad([
        vtx(0.0, 0.0, 0.0, 0.0, 0.0),
        vtx(4.0, 0.0, 0.0, 1.0, 0.0),
        vtx(4.0, 4.0, 0.0, 1.0, 1.0),
        vtx(0.0, 4.0, 0.0, 0.0, 1.0),
    ]);
    pipeline::draw(&mut fb, &full, &st).unwrap();
    // Texel (128/255, 1, 64/255) as stored in RGB8: 0.8*0.50196 = 0.4016 -> 102; alpha stays 0.6.
    let px = fb.pixel(2, 2);
    assert_eq!(px, [102, 102, 64, 153]);
}

#[test]
fn incomplete_texture_disables_its_unit_with_a_warning() {
    let tex = Texture::new_2d(
        vec![Image::filled(4, 4, Vec4::ZERO).unwrap()],
        BaseFormat::Rgba,
        Encoding::Unorm8,
    )
    .unwrap();
    let mut st = pixel_state(4, 4);
    st.color = Some(Vec4::new(1.0, 1.0, 0.0, 1.0));
    st.units.push(TextureUnit::new(
        SamplerState::default().bind(&tex).unwrap(),
    ));
    let mut fb = Framebuffer::new(4, 4).unwrap();
    let full = Mesh::quad([
        vtx(0.0, 0.0, 0.0, 0.0, 0.0),
        vtx(4.0, 0.0, 0.0, 1.0, 0.0),
        vtx(4.0, 4.0, 0.0, 1.0, 1.0),
        vtx(0.0, 4.0, 0.0, 0.0, 1.0),
    ]);
    let r = pipeline::draw(&mut fb, &full, &st).unwrap();
    assert_eq!(
        fb.pixel(1, 1),
        [255, 255, 0, 255],
        "the unit passes the colour through"
    );
    assert!(
        matches!(
            &r.warnings[..],
            [textura::Warning::IncompleteTexture { unit: 0, .. }]
        ),
        "{:?}",
        r.warnings
    );
    assert!(r.warnings[0].to_string().contains("incomplete"));
}

fn floor_scene(fb: &mut Framebuffer, tex: &Texture) {
    floor_scene_with(fb, tex, EnvMode::Replace, Wrap::Repeat, |_| {});
}

/// The receding floor textured with `tex` by `env`, `wrap` in both directions; `adjust`
/// changes the state before the draw.
fn floor_scene_with(
    fb: &mut Framebuffer,
    tex: &Texture,
    env: EnvMode,
    wrap: Wrap,
    adjust: impl Fn(&mut DrawState<'_>),
) {
    let sampler = SamplerState {
        min_filter: MinFilter::LinearMipmapLinear,
        wrap_s: wrap,
        wrap_t: wrap,
        border_color: Vec4::new(0.2, 0.9, 0.4, 0.7),
        ..SamplerState::default()
    };
    let (w, h) = (fb.width(), fb.height());
    let mut st = DrawState::new(w, h);
    st.clip_from_eye = transform::perspective(60.0, w as f32 / h as f32, 0.1, 200.0);
    st.eye_from_object = transform::look_at(
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.6, -10.0),
        Vec3::Y,
    );
    let mut unit = TextureUnit::new(sampler.bind(tex).unwrap());
    unit.env = env;
    st.units.push(unit);
    adjust(&mut st);
    let mesh = Mesh::quad([
        vtx(-50.0, 0.0, 50.0, 0.0, 0.0),
        vtx(50.0, 0.0, 50.0, 50.0, 0.0),
        vtx(50.0, 0.0, -50.0, 50.0, 50.0),
        vtx(-50.0, 0.0, -50.0, 0.0, 50.0),
    ]);
    pipeline::draw(fb, &mesh, &st).unwrap();
}

#[test]
fn images_are_identical_for_any_thread_count_and_the_near_plane_is_clipped() {
    let img = Procedural::Checker {
        checks: 8,
        a: Vec4::ONE,
        b: Vec4::new(0.0, 0.0, 0.0, 1.0),
    }
    .generate(64, 64)
    .unwrap();
    let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
    let render = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut fb = Framebuffer::new(96, 80).unwrap();
        pool.install(|| floor_scene(&mut fb, &tex));
        fb
    };
    let one = render(1);
    for t in [2, 3, 7] {
        assert_eq!(one.read_pixels(), render(t).read_pixels(), "{t} threads");
    }
    // The floor extends behind the eye: the bottom row is covered (clipped, not dropped),
    // and the sky above the horizon is not.
    assert!((0..96).all(|x| one.pixel(x, 0)[3] == 255));
    assert!((0..96).all(|x| one.pixel(x, 79)[3] == 0));
    let _ = Mat4::IDENTITY;
}

/// An alpha test that passes every fragment: it changes no pixel, but it takes a draw off
/// the direct path (the texel written as the colour) onto the general shader.
fn general_path(st: &mut DrawState<'_>) {
    st.alpha_test = Some((CompareFunc::Always, 0.0));
}

#[test]
fn replace_writes_the_same_pixels_as_modulate_by_white() {
    // REPLACE of an RGBA texture takes the sampler's RGBA8 pixels straight to the framebuffer
    // (no float texel, no environment), and so does MODULATE by the default white primary
    // colour (texel * 1 = texel); the general shader computes texel * 1 in floats and
    // converts it after the colour sum. All must agree bit for bit, for the fixed-point
    // path (Unorm8), the float paths (sRGB, float, the border colour) and the lanes that
    // fall back to one lookup at a time.
    let img = Procedural::Random { seed: 11 }.generate(64, 48).unwrap();
    for enc in [Encoding::Unorm8, Encoding::Srgb8, Encoding::Float32] {
        let tex = Texture::with_mipmaps(img.clone(), BaseFormat::Rgba, enc).unwrap();
        for wrap in [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToBorder] {
            let render = |env, general: bool| {
                let mut fb = Framebuffer::new(120, 90).unwrap();
                floor_scene_with(&mut fb, &tex, env, wrap, |st| {
                    if general {
                        general_path(st);
                    }
                });
                fb.read_pixels().to_vec()
            };
            let replace = render(EnvMode::Replace, false);
            let covered = replace.iter().filter(|&&p| p != [0; 4]).count();
            assert!(
                covered > 120 * 40,
                "{enc:?} {wrap:?}: {covered} pixels covered"
            );
            for (env, general) in [
                (EnvMode::Modulate, false),
                (EnvMode::Replace, true),
                (EnvMode::Modulate, true),
            ] {
                assert!(
                    replace == render(env, general),
                    "{enc:?} {wrap:?} {env:?} general {general}"
                );
            }
        }
    }
}

#[test]
fn the_texel_as_colour_agrees_with_the_texture_environment_for_every_format() {
    // The direct path writes the texel as the colour when Table 16.2 says the result is the
    // texel: REPLACE of a format with alpha, REPLACE of one without when the fragment's
    // alpha is 1, MODULATE when the fragment is white; never for ALPHA (whose colour is the
    // fragment's). Every format, fragment colour and lighting against the general shader.
    let img = Procedural::Random { seed: 5 }.generate(32, 32).unwrap();
    let lit = |phong: bool, alpha: f32| {
        move |st: &mut DrawState<'_>| {
            st.lighting = Some(pipeline::lighting::Lighting {
                lights: vec![pipeline::lighting::Light::white()],
                ..Default::default()
            });
            st.material.diffuse.w = alpha;
            if phong {
                st.shading = pipeline::state::Shading::Phong;
            }
        }
    };
    type Adjust = Box<dyn Fn(&mut DrawState<'_>)>;
    let colour = |c: Vec4| -> Adjust { Box::new(move |st: &mut DrawState<'_>| st.color = Some(c)) };
    let fragments: Vec<(&str, Adjust)> = vec![
        ("white", colour(Vec4::ONE)),
        ("opaque tint", colour(Vec4::new(0.9, 0.5, 1.0, 1.0))),
        ("translucent white", colour(Vec4::new(1.0, 1.0, 1.0, 0.5))),
        ("lit per vertex", Box::new(lit(false, 1.0))),
        ("lit per fragment", Box::new(lit(true, 1.0))),
        ("lit translucent", Box::new(lit(true, 0.25))),
    ];
    for fmt in [
        BaseFormat::Rgba,
        BaseFormat::Rgb,
        BaseFormat::Luminance,
        BaseFormat::LuminanceAlpha,
        BaseFormat::Intensity,
        BaseFormat::Alpha,
        BaseFormat::Red,
        BaseFormat::Rg,
    ] {
        let tex = Texture::with_mipmaps(img.clone(), fmt, Encoding::Unorm8).unwrap();
        for env in [EnvMode::Replace, EnvMode::Modulate] {
            for (name, frag) in &fragments {
                let render = |general: bool| {
                    let mut fb = Framebuffer::new(64, 48).unwrap();
                    floor_scene_with(&mut fb, &tex, env, Wrap::Repeat, |st| {
                        frag(st);
                        if general {
                            general_path(st);
                        }
                    });
                    fb.read_pixels().to_vec()
                };
                let (fast, reference) = (render(false), render(true));
                assert!(
                    reference.iter().filter(|&&p| p != [0; 4]).count() > 64 * 20,
                    "{fmt:?} {env:?} {name}: the floor is drawn"
                );
                assert!(fast == reference, "{fmt:?} {env:?} {name}");
            }
        }
    }
}

#[test]
fn a_draw_after_another_reads_nothing_the_other_set_up() {
    // A framebuffer keeps its list of set-up triangles from draw to draw, and a draw sets up
    // only the attribute slots it reads: the slots past them hold the earlier draw's
    // values. After a draw that fills many slots (lit, separate specular colour, two-sided
    // back colours), draws that read fewer (flat shading, which takes the provoking
    // vertex's colours; textured; affine) must write what they write on a list of their
    // own (a clone starts with none).
    let img = Procedural::Random { seed: 3 }.generate(32, 32).unwrap();
    let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
    let lit = |st: &mut DrawState<'_>| {
        st.lighting = Some(pipeline::lighting::Lighting {
            lights: vec![pipeline::lighting::Light::white()],
            separate_specular: true,
            two_side: true,
            ..Default::default()
        });
        st.material.specular = Vec4::ONE;
        st.material.shininess = 4.0;
        st.back_material = Some(st.material);
    };
    type After = Box<dyn Fn(&mut DrawState<'_>)>;
    let afters: [(&str, After); 3] = [
        (
            "flat, unlit",
            Box::new(|st| {
                st.shading = pipeline::state::Shading::Flat;
                st.color = Some(Vec4::new(0.3, 0.6, 0.9, 1.0));
                st.depth_test = Some(CompareFunc::LEqual);
            }),
        ),
        (
            "modulate, tinted",
            Box::new(|st| {
                st.color = Some(Vec4::new(0.9, 0.5, 0.7, 1.0));
                st.depth_test = Some(CompareFunc::LEqual);
            }),
        ),
        (
            "affine",
            Box::new(|st| {
                st.perspective_correct = false;
                st.depth_test = Some(CompareFunc::LEqual);
            }),
        ),
    ];
    for (name, after) in &afters {
        let mut kept = Framebuffer::new(120, 90).unwrap();
        floor_scene_with(&mut kept, &tex, EnvMode::Modulate, Wrap::Repeat, lit);
        let mut fresh = kept.clone();
        floor_scene_with(&mut kept, &tex, EnvMode::Modulate, Wrap::Repeat, after);
        floor_scene_with(&mut fresh, &tex, EnvMode::Modulate, Wrap::Repeat, after);
        let covered = kept.read_pixels().iter().filter(|p| p[3] != 0).count();
        assert!(covered > 120 * 40, "{name}: {covered} pixels");
        assert!(kept.read_pixels() == fresh.read_pixels(), "{name}");
    }
}

#[test]
fn constant_and_varying_colours_of_triangles_sharing_a_band() {
    // The rasteriser writes a triangle's constant slots once for all its blocks and
    // interpolates only the varying ones, in one block buffer per band: triangles of one
    // band, with a colour constant, varying, then constant again, must each come out as
    // drawn alone.
    let (w, h) = (48u32, 16u32);
    let tri = |x0: f32, colors: [Vec4; 3]| {
        let mut v = [
            vtx(x0, 1.0, 0.0, 0.0, 0.0),
            vtx(x0 + 14.0, 2.0, 0.0, 0.0, 0.0),
            vtx(x0 + 3.0, 15.0, 0.0, 0.0, 0.0),
        ];
        for (v, c) in v.iter_mut().zip(colors) {
            v.color = c;
        }
        Mesh::polygon(&v)
    };
    let red = Vec4::new(0.8, 0.1, 0.2, 1.0);
    let ramp = [
        Vec4::new(1.0, 0.0, 0.0, 1.0),
        Vec4::new(0.0, 1.0, 0.0, 0.5),
        Vec4::new(0.0, 0.0, 1.0, 0.25),
    ];
    let blue = Vec4::new(0.1, 0.3, 0.9, 0.75);
    let parts = [tri(0.0, [red; 3]), tri(16.0, ramp), tri(32.0, [blue; 3])];
    let st = pixel_state(w, h);
    let mut all = Mesh::default();
    parts.iter().for_each(|p| all.append(p));
    let mut fb = Framebuffer::new(w, h).unwrap();
    pipeline::draw(&mut fb, &all, &st).unwrap();
    let mut alone = Framebuffer::new(w, h).unwrap();
    for p in &parts {
        let mut one = Framebuffer::new(w, h).unwrap();
        pipeline::draw(&mut one, p, &st).unwrap();
        pipeline::draw(&mut alone, p, &st).unwrap();
        let n = one.read_pixels().iter().filter(|px| px[3] != 0).count();
        assert!(n > 60, "{n} pixels");
    }
    assert!(fb.read_pixels() == alone.read_pixels());
    // And the values themselves: the constant triangles' pixels are their colour, the ramp's
    // vary.
    assert_eq!(fb.pixel(4, 4), [204, 26, 51, 255]);
    assert_eq!(fb.pixel(36, 4), [26, 77, 230, 191]);
    let ramp_px: std::collections::HashSet<_> = (17..30)
        .flat_map(|x| (2..14).map(move |y| (x, y)))
        .map(|(x, y)| fb.pixel(x, y))
        .filter(|px| px[3] != 0)
        .collect();
    assert!(ramp_px.len() > 30, "{} colours", ramp_px.len());
}

#[test]
fn polygons_fan_and_the_scissor_clips() {
    // A regular octagon covering the window centre, drawn with a scissor box.
    let (w, h) = (32u32, 32u32);
    let verts: Vec<Vertex> = (0..8)
        .map(|k| {
            let a = k as f32 / 8.0 * std::f32::consts::TAU;
            vtx(16.0 + 15.0 * a.cos(), 16.0 + 15.0 * a.sin(), 0.0, 0.0, 0.0)
        })
        .collect();
    let mesh = Mesh::polygon(&verts);
    assert_eq!(mesh.triangles.len(), 6);
    let mut st = pixel_state(w, h);
    st.color = Some(Vec4::ONE);
    st.scissor = Some([8, 4, 10, 6]);
    let mut fb = Framebuffer::new(w, h).unwrap();
    pipeline::draw(&mut fb, &mesh, &st).unwrap();
    for y in 0..h {
        for x in 0..w {
            let inside = (8..18).contains(&x) && (4..10).contains(&y);
            assert_eq!(fb.pixel(x, y)[0] == 255, inside, "pixel ({x},{y})");
        }
    }
}

#[test]
fn two_sided_lighting_lights_back_faces_with_the_reversed_normal() {
    use textura::pipeline::{Light, Lighting, Material, Shading};
    // A directional white light along +z and normals +z. A front face gets ambient
    // 0.2 * 0.2 plus diffuse 0.8 * (n.l = 1): 0.84 -> 214. A back face (clockwise) gets the
    // same without two-sided lighting (GL's default), and with it the reversed normal (n.l =
    // -1: ambient only, 0.04 -> 10) or, with a red-ambient back material, (0.2, 0, 0) -> 51.
    let ccw = Mesh {
        vertices: vec![
            vtx(0.0, 0.0, 0.0, 0.0, 0.0),
            vtx(8.0, 0.0, 0.0, 0.0, 0.0),
            vtx(8.0, 8.0, 0.0, 0.0, 0.0),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let cw = Mesh {
        triangles: vec![[0, 2, 1]],
        ..ccw.clone()
    };
    let red_back = Material {
        ambient: Vec4::new(1.0, 0.0, 0.0, 1.0),
        ..Material::default()
    };
    for shading in [Shading::Gouraud, Shading::Flat, Shading::Phong] {
        let cases: [(&Mesh, bool, Option<Material>, [u8; 4]); 5] = [
            (&ccw, false, None, [214, 214, 214, 255]),
            (&ccw, true, Some(red_back), [214, 214, 214, 255]),
            (&cw, false, None, [214, 214, 214, 255]),
            (&cw, true, None, [10, 10, 10, 255]),
            (&cw, true, Some(red_back), [51, 0, 0, 255]),
        ];
        for (mesh, two_side, back, want) in cases {
            let mut st = pixel_state(8, 8);
            st.shading = shading;
            st.back_material = back;
            st.lighting = Some(Lighting {
                two_side,
                lights: vec![Light::white()],
                ..Lighting::default()
            });
            let mut fb = Framebuffer::new(8, 8).unwrap();
            pipeline::draw(&mut fb, mesh, &st).unwrap();
            assert_eq!(
                fb.pixel(6, 2),
                want,
                "{shading:?} two_side {two_side} back {back:?} front {}",
                std::ptr::eq(mesh, &ccw)
            );
        }
    }
}

#[test]
fn a_draw_larger_than_one_chunk_keeps_submission_order_and_clears_once() {
    // More triangles than one set-up chunk: a red quad drawn again and again over the whole
    // window, then (in the second chunk) a small blue triangle in one corner, with a clear
    // riding on the draw. The blue must end on top, and the red must stay elsewhere (a clear
    // per chunk would erase it).
    let (w, h) = (16u32, 16u32);
    let mut mesh = Mesh::default();
    let red = |x: f32, y: f32| {
        let mut v = vtx(x, y, 0.0, 0.0, 0.0);
        v.color = Vec4::new(1.0, 0.0, 0.0, 1.0);
        v
    };
    for (x, y) in [(0.0, 0.0), (16.0, 0.0), (16.0, 16.0), (0.0, 16.0)] {
        mesh.vertices.push(red(x, y));
    }
    let n = textura::pipeline::TRIANGLE_CHUNK + 2;
    while mesh.triangles.len() < n {
        mesh.triangles.push([0, 1, 2]);
        mesh.triangles.push([0, 2, 3]);
    }
    let base = mesh.vertices.len() as u32;
    for (x, y) in [(0.0, 0.0), (6.0, 0.0), (0.0, 6.0)] {
        let mut v = vtx(x, y, 0.0, 0.0, 0.0);
        v.color = Vec4::new(0.0, 0.0, 1.0, 1.0);
        mesh.vertices.push(v);
    }
    mesh.triangles.push([base, base + 1, base + 2]);
    assert!(mesh.triangles.len() > textura::pipeline::TRIANGLE_CHUNK + 1);
    let mut st = pixel_state(w, h);
    st.depth_test = None;
    st.clear = Some(textura::pipeline::Clear {
        color: Vec4::new(0.0, 1.0, 0.0, 1.0),
        depth: 1.0,
    });
    let mut fb = Framebuffer::new(w, h).unwrap();
    let r = pipeline::draw(&mut fb, &mesh, &st).unwrap();
    assert_eq!(r.triangles, mesh.triangles.len());
    assert_eq!(
        fb.pixel(1, 1),
        [0, 0, 255, 255],
        "the last triangle is on top"
    );
    assert_eq!(
        fb.pixel(12, 12),
        [255, 0, 0, 255],
        "the first chunk's pixels stay"
    );
}

#[test]
fn parallel_set_up_keeps_submission_order_with_clipped_pieces() {
    // Over a thousand overlapping triangles of distinct colours, without a depth test (so the
    // last one drawn wins each pixel); every third reaches far outside the window, so the
    // clipper cuts it into several pieces (more triangles than a set-up run has slots). One
    // draw of them all, on 1, 2 and 3 threads, must equal drawing them one draw at a time.
    let (w, h) = (24u32, 20u32);
    // A xorshift stream of f32 in [0, m).
    let mut seed = 99u32;
    let mut rnd = |m: f32| {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        (seed >> 8) as f32 / (1u32 << 24) as f32 * m
    };
    let mut mesh = Mesh::default();
    for i in 0..1100u32 {
        let reach = if i % 3 == 0 { 80.0 } else { 24.0 };
        let color = Vec4::new(rnd(1.0), rnd(1.0), rnd(1.0), 1.0);
        for _ in 0..3 {
            let mut v = vtx(
                rnd(reach) - reach / 3.0,
                rnd(reach) - reach / 3.0,
                0.0,
                0.0,
                0.0,
            );
            v.color = color;
            mesh.vertices.push(v);
        }
        // Both windings, so neither kind is culled away by accident.
        let b = 3 * i;
        mesh.triangles.push(if i % 2 == 0 {
            [b, b + 1, b + 2]
        } else {
            [b, b + 2, b + 1]
        });
    }
    let mut st = pixel_state(w, h);
    st.depth_test = None;
    let mut one_by_one = Framebuffer::new(w, h).unwrap();
    let mut pieces = 0;
    for t in &mesh.triangles {
        let single = Mesh {
            vertices: mesh.vertices.clone(),
            triangles: vec![*t],
        };
        pieces += pipeline::draw(&mut one_by_one, &single, &st)
            .unwrap()
            .triangles;
    }
    assert!(
        pieces > mesh.triangles.len() + 100,
        "{pieces} pieces: too few clipped"
    );
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut fb = Framebuffer::new(w, h).unwrap();
        let r = pool.install(|| pipeline::draw(&mut fb, &mesh, &st).unwrap());
        assert_eq!(r.triangles, pieces, "{threads} threads");
        assert_eq!(
            fb.read_pixels(),
            one_by_one.read_pixels(),
            "{threads} threads"
        );
    }
}
