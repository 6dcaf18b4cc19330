//! Cube maps: face selection, seamless filtering across edges and corners (section 8.13.1),
//! the per-face clamp, and the level of detail of a direction.

use glam::{Vec3, Vec4};
use textura::sampler::{MagFilter, MinFilter, SamplerState};
use textura::texture::{BaseFormat, CubeFace, Encoding, Image, Texture};

fn cube_from(n: u32, f: impl Fn(usize, u32, u32) -> Vec4) -> Texture {
    let faces: [Vec<Image>; 6] =
        std::array::from_fn(|k| vec![Image::from_fn(n, n, |i, j| f(k, i, j)).unwrap()]);
    Texture::new_cube(faces, BaseFormat::Rgba, Encoding::Float32).unwrap()
}

fn state(seamless: bool) -> SamplerState {
    SamplerState {
        min_filter: MinFilter::Linear,
        mag_filter: MagFilter::Linear,
        cube_seamless: seamless,
        ..SamplerState::default()
    }
}

const COLORS: [Vec4; 6] = [
    Vec4::new(1.0, 0.0, 0.0, 1.0),
    Vec4::new(0.0, 1.0, 0.0, 1.0),
    Vec4::new(0.0, 0.0, 1.0, 1.0),
    Vec4::new(1.0, 1.0, 0.0, 1.0),
    Vec4::new(0.0, 1.0, 1.0, 1.0),
    Vec4::new(1.0, 0.0, 1.0, 1.0),
];

#[test]
fn seamless_edges_blend_two_faces_and_corners_three() {
    let tex = cube_from(8, |k, _, _| COLORS[k]);
    let b = state(true).bind(&tex).unwrap();
    // On the edge between +X and +Z, half of each.
    let c = b.sample_cube(Vec3::new(1.0, 0.0, 1.0), Vec3::ZERO, Vec3::ZERO, 0.0);
    let want = (COLORS[0] + COLORS[4]) / 2.0;
    assert!((c - want).abs().max_element() < 1e-6, "{c} vs {want}");
    // At the corner (+X, +Y, +Z): the mean of the three faces (the recommended average).
    let c = b.sample_cube(Vec3::ONE, Vec3::ZERO, Vec3::ZERO, 0.0);
    let want = (COLORS[0] + COLORS[2] + COLORS[4]) / 3.0;
    assert!((c - want).abs().max_element() < 1e-6, "{c} vs {want}");
    // Without seamless filtering each face clamps to its own edge: no blending.
    let b = state(false).bind(&tex).unwrap();
    let st = SamplerState {
        wrap_s: textura::sampler::Wrap::ClampToEdge,
        wrap_t: textura::sampler::Wrap::ClampToEdge,
        ..state(false)
    };
    let b2 = st.bind(&tex).unwrap();
    let c = b2.sample_cube(Vec3::new(1.0, 0.0, 1.0), Vec3::ZERO, Vec3::ZERO, 0.0);
    assert_eq!(c, COLORS[0], "tie goes to x, and the face keeps to itself");
    let _ = b;
}

/// A smooth function of direction painted on every face: seamless LINEAR must reproduce it
/// everywhere, edges and corners included (a wrongly oriented neighbour would not).
#[test]
fn seamless_filtering_is_continuous_across_every_edge() {
    let n = 16;
    let paint = |k: usize, i: u32, j: u32| {
        let c = |x: u32| 2.0 * (x as f32 + 0.5) / n as f32 - 1.0;
        let d = CubeFace::ALL[k].direction(c(i), c(j)).normalize();
        (d * 0.5 + 0.5).extend(1.0)
    };
    let tex = cube_from(n, paint);
    let b = state(true).bind(&tex).unwrap();
    let mut worst = 0.0f32;
    for a in 0..200 {
        for e in 0..100 {
            let (theta, phi) = (
                a as f32 / 200.0 * std::f32::consts::TAU,
                (e as f32 + 0.5) / 100.0 * std::f32::consts::PI,
            );
            let d = Vec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin());
            let c = b.sample_cube(d, Vec3::ZERO, Vec3::ZERO, 0.0);
            let want = (d.normalize() * 0.5 + 0.5).extend(1.0);
            worst = worst.max((c - want).abs().max_element());
        }
    }
    // Bilinear interpolation of a smooth field on a 16-texel face: error well under a texel.
    assert!(worst < 0.5 / n as f32, "worst error {worst}");
}

#[test]
fn cube_lod_follows_the_face_derivatives() {
    let n = 64;
    let faces: [Vec<Image>; 6] = std::array::from_fn(|_| {
        textura::texture::mipmap::generate(
            Image::filled(n, n, Vec4::ONE).unwrap(),
            Encoding::Float32,
        )
    });
    let tex = Texture::new_cube(faces, BaseFormat::Rgba, Encoding::Float32).unwrap();
    let st = SamplerState {
        min_filter: MinFilter::LinearMipmapLinear,
        ..state(true)
    };
    let b = st.bind(&tex).unwrap();
    // At the centre of +Z, a step of 2/n in x moves s by 1/n: one texel per pixel, lambda 0.
    let e = b.explain_cube(
        Vec3::Z,
        Vec3::new(2.0 / n as f32, 0.0, 0.0),
        Vec3::ZERO,
        0.0,
    );
    assert!(e.lambda.unwrap().abs() < 1e-5, "{e}");
    let e = b.explain_cube(
        Vec3::Z * 3.0,
        Vec3::new(8.0 * 3.0 / n as f32, 0.0, 0.0),
        Vec3::ZERO,
        0.0,
    );
    assert!((e.lambda.unwrap() - 2.0).abs() < 1e-5, "{e}");
}

#[test]
fn cube_faces_must_be_square_and_equal() {
    let sq = || vec![Image::filled(4, 4, Vec4::ONE).unwrap()];
    let mut faces: [Vec<Image>; 6] = std::array::from_fn(|_| sq());
    faces[3] = vec![Image::filled(4, 2, Vec4::ONE).unwrap()];
    let e = Texture::new_cube(faces, BaseFormat::Rgba, Encoding::Unorm8)
        .unwrap_err()
        .to_string();
    assert!(e.contains("-y") && e.contains("square"), "{e}");
}

/// A reflection-mapped sphere in front of a cube map, through the scene loader; `object`
/// adds keys to the sphere's object.
fn reflective_sphere(env: &str, cube: &str, object: &str) -> Vec<[u8; 4]> {
    let src = format!(
        r#"
[output]
width = 96
height = 80
[camera]
eye = [0.0, 0.4, 3.0]
center = [0.0, 0.0, 0.0]
[[texture]]
name = "room"
{cube}
[[object]]
primitive = {{ kind = "sphere", slices = 24, stacks = 12 }}
lighting = false
{object}
[[object.unit]]
texture = "room"
env = "{env}"
texgen = {{ s = {{ mode = "reflection_map" }}, t = {{ mode = "reflection_map" }}, r = {{ mode = "reflection_map" }} }}
"#
    );
    let p = textura::scene::load_str(
        &src,
        std::path::Path::new("test.toml"),
        &[],
        &textura::scene::Budget::default(),
    )
    .unwrap();
    p.render().unwrap().0.read_pixels().to_vec()
}

#[test]
fn cube_replace_writes_the_same_pixels_as_modulate_by_white() {
    // REPLACE of an RGBA cube map takes the cube lookup's RGBA8 pixels straight to the
    // framebuffer (the direct path), as MODULATE by the white primary colour does; with an
    // alpha test that passes everything, MODULATE goes through the float texel, the
    // environment and the colour sum. Bit for bit the same, seamless or not, for RGBA8
    // faces, float ones (an HDR room) and a border colour (the fixed-point, float and
    // lane-by-lane paths).
    for cube in [
        r#"layout = "cube"
procedural = { kind = "room", size = 32 }
min_filter = "linear_mipmap_linear"
seamless = true"#,
        r#"layout = "cube"
procedural = { kind = "room", size = 32 }
min_filter = "linear_mipmap_nearest"
seamless = false"#,
        r#"layout = "cube"
procedural = { kind = "room", size = 32, lamp = 6.0 }
min_filter = "linear_mipmap_linear""#,
        r#"layout = "cube"
procedural = { kind = "room", size = 32 }
seamless = false
wrap_s = "clamp_to_border"
wrap_t = "clamp_to_border"
border_color = [0.2, 0.9, 0.4, 0.7]
min_filter = "linear"
mag_filter = "nearest""#,
    ] {
        let (replace, modulate) = (
            reflective_sphere("replace", cube, ""),
            reflective_sphere(
                "modulate",
                cube,
                r#"alpha_test = { func = "always", ref = 0.0 }"#,
            ),
        );
        assert!(replace == reflective_sphere("modulate", cube, ""), "{cube}");
        let covered = replace
            .iter()
            .filter(|p| p[3] != 0 && **p != replace[0])
            .count();
        assert!(
            covered > 96 * 80 / 8,
            "{cube}: {covered} pixels on the sphere"
        );
        assert!(replace == modulate, "{cube}");
    }
}
