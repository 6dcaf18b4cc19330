//! The light-map baker against analytic irradiance, shadows and the white furnace.

use std::path::Path;

use glam::{Vec2, Vec3};
use textura::bake::Settings;
use textura::scene::{self, Budget};

fn prepared(src: &str) -> scene::Prepared {
    scene::load_str(src, Path::new("bake.toml"), &[], &Budget::default()).unwrap()
}

fn bake(p: &scene::Prepared, name: &str, set: Settings) -> textura::bake::Baked {
    p.bake(&[name.to_string()], &set, &|_| {})
        .unwrap()
        .remove(0)
        .1
}

/// A 2 x 2 floor in the xz plane (y = 0) whose light-map coordinates are its texture's:
/// s along +x, t along +z, from (-1, -1) to (1, 1).
const FLOOR: &str = r#"
[[object]]
name = "floor"
faces = "quads"
vertices = [
  { position = [-1.0, 0.0, -1.0], normal = [0.0, 1.0, 0.0], texcoord1 = [0.0, 0.0] },
  { position = [-1.0, 0.0, 1.0], normal = [0.0, 1.0, 0.0], texcoord1 = [0.0, 1.0] },
  { position = [1.0, 0.0, 1.0], normal = [0.0, 1.0, 0.0], texcoord1 = [1.0, 1.0] },
  { position = [1.0, 0.0, -1.0], normal = [0.0, 1.0, 0.0], texcoord1 = [1.0, 0.0] },
]
"#;

/// The world point of texel (i, j) of an n x n map of the floor.
fn floor_point(i: u32, j: u32, n: u32) -> Vec3 {
    let s = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
    Vec3::new(2.0 * s.x - 1.0, 0.0, 2.0 * s.y - 1.0)
}

const LIGHT: Vec3 = Vec3::new(0.3, 1.5, -0.2);

fn point_light(extra: &str) -> String {
    format!(
        r#"
[lighting]
global_ambient = [0.0, 0.0, 0.0, 1.0]
[[light]]
position = [{}, {}, {}, 1.0]
diffuse = [2.0, 2.0, 2.0, 1.0]
constant_attenuation = 0.0
quadratic_attenuation = 1.0
{FLOOR}
{extra}
"#,
        LIGHT.x, LIGHT.y, LIGHT.z
    )
}

#[test]
fn a_point_light_gives_i_cos_theta_over_r_squared() {
    let p = prepared(&point_light(""));
    let n = 32;
    let b = bake(
        &p,
        "floor",
        Settings {
            size: n,
            samples: 0,
            bounces: 0,
            ..Settings::default()
        },
    );
    let mut worst = 0f32;
    for j in 0..n {
        for i in 0..n {
            let q = floor_point(i, j, n);
            let d = LIGHT - q;
            // GL's attenuation 1 / (k0 + k1 r + k2 r^2) with k2 = 1: I cos(theta) / r^2.
            let want = 2.0 * d.normalize().y / d.length_squared();
            let got = b.image.texel(i, j).x;
            worst = worst.max((got - want).abs() / want);
        }
    }
    assert!(worst < 0.002, "relative error {worst}");
}

#[test]
fn an_occluder_casts_the_analytic_shadow() {
    // A 0.6 x 0.6 square at height 0.75 under the light: its shadow on the floor is the
    // square projected from the light, scaled by 1.5 / (1.5 - 0.75) = 2 about the light's foot.
    let occluder = r#"
[[object]]
name = "card"
faces = "quads"
vertices = [
  { position = [-0.3, 0.75, -0.3], normal = [0.0, -1.0, 0.0] },
  { position = [0.3, 0.75, -0.3], normal = [0.0, -1.0, 0.0] },
  { position = [0.3, 0.75, 0.3], normal = [0.0, -1.0, 0.0] },
  { position = [-0.3, 0.75, 0.3], normal = [0.0, -1.0, 0.0] },
]
"#;
    let p = prepared(&point_light(occluder));
    let n = 64;
    let b = bake(
        &p,
        "floor",
        Settings {
            size: n,
            samples: 0,
            bounces: 0,
            ..Settings::default()
        },
    );
    let foot = Vec3::new(LIGHT.x, 0.0, LIGHT.z);
    let texel = 2.0 / n as f32;
    let (mut dark, mut lit) = (0, 0);
    for j in 0..n {
        for i in 0..n {
            let q = floor_point(i, j, n);
            // The point's preimage on the card's plane, towards the light.
            let c = foot + (q - foot) * 0.5;
            let inside = (c.x.abs()).max(c.z.abs()) - 0.3; // < 0 inside the card
            let margin = inside / 0.5; // in floor units
            let v = b.image.texel(i, j).x;
            if margin < -texel {
                assert_eq!(v, 0.0, "texel ({i}, {j}) is in the shadow");
                dark += 1;
            } else if margin > texel {
                assert!(v > 0.0, "texel ({i}, {j}) is lit");
                lit += 1;
            }
        }
    }
    assert!(dark > 300 && lit > 2000, "{dark} dark, {lit} lit");
}

#[test]
fn a_white_furnace_converges_to_e_over_one_minus_rho() {
    // Inside a closed box of albedo 0.5 that emits 0.2 everywhere, with no lights (six
    // walls facing in, their light-map coordinates a 3 x 2 atlas): the radiosity is
    // E / (1 - rho) = 0.4, which the bounces converge to.
    let mut src = String::from("[lighting]\nglobal_ambient = [0.0, 0.0, 0.0, 1.0]\n[[object]]\nname = \"box\"\nfaces = \"quads\"\nmaterial = { diffuse = [0.5, 0.5, 0.5, 1.0], emission = [0.2, 0.2, 0.2, 1.0] }\nvertices = [\n");
    for (k, (n, r, u)) in [
        (Vec3::X, Vec3::Z, Vec3::Y),
        (-Vec3::X, -Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::Z),
        (-Vec3::Y, Vec3::X, -Vec3::Z),
        (Vec3::Z, -Vec3::X, Vec3::Y),
        (-Vec3::Z, Vec3::X, Vec3::Y),
    ]
    .into_iter()
    .enumerate()
    {
        // The wall at +n, facing in (-n); counter-clockwise seen from inside.
        let (col, row) = ((k % 3) as f32, (k / 3) as f32);
        for (a, b) in [(-1.0f32, -1.0f32), (-1.0, 1.0), (1.0, 1.0), (1.0, -1.0)] {
            let p = n + r * a + u * b;
            let st = (
                (col + 0.05 + 0.9 * (a + 1.0) / 2.0) / 3.0,
                (row + 0.05 + 0.9 * (b + 1.0) / 2.0) / 2.0,
            );
            src.push_str(&format!(
                "  {{ position = [{}, {}, {}], normal = [{}, {}, {}], texcoord1 = [{}, {}] }},\n",
                p.x, p.y, p.z, -n.x, -n.y, -n.z, st.0, st.1
            ));
        }
    }
    src.push_str("]\n");
    let src = src.as_str();
    let p = prepared(src);
    let b = bake(
        &p,
        "box",
        Settings {
            size: 48,
            samples: 4,
            bounces: 16,
            ..Settings::default()
        },
    );
    let want = 0.2 / (1.0 - 0.5) * (1.0 - 0.5f32.powi(16));
    let mut worst = 0f32;
    for (k, c) in b.covered.iter().enumerate() {
        if *c {
            let v = b.image.texels()[k].x;
            worst = worst.max((v - want).abs() / want);
        }
    }
    assert!(worst < 0.01, "relative error {worst}");
    assert!((want - 0.4).abs() / 0.4 < 1e-4);
}

#[test]
fn dilation_leaves_no_bilinear_lookup_reading_outside_the_charts() {
    // The cube's atlas has six charts with gaps; with a margin, every neighbour a bilinear
    // lookup at a covered texel can read holds a value from a chart (the ambient here).
    let src = r#"
[lighting]
global_ambient = [0.3, 0.3, 0.3, 1.0]
[[object]]
name = "box"
primitive = { kind = "cube" }
"#;
    let p = prepared(src);
    let n = 64;
    let b = bake(
        &p,
        "box",
        Settings {
            size: n,
            samples: 0,
            bounces: 0,
            margin: 2,
            ..Settings::default()
        },
    );
    for j in 0..n as i64 {
        for i in 0..n as i64 {
            if !b.covered[(j * n as i64 + i) as usize] {
                continue;
            }
            for (di, dj) in [
                (-1, -1),
                (-1, 0),
                (-1, 1),
                (0, -1),
                (0, 1),
                (1, -1),
                (1, 0),
                (1, 1),
            ] {
                let (x, y) = (
                    (i + di).clamp(0, n as i64 - 1),
                    (j + dj).clamp(0, n as i64 - 1),
                );
                let v = b.image.texel(x as u32, y as u32).x;
                assert!(
                    (v - 0.3).abs() < 1e-6,
                    "({x}, {y}) next to ({i}, {j}) is {v}"
                );
            }
        }
    }
}

#[test]
fn the_same_bake_for_any_thread_count() {
    let src = format!("{}\n[[object]]\nname = \"ball\"\nprimitive = {{ kind = \"sphere\" }}\ntransform = {{ translate = [0.0, 0.5, 0.0], scale = [0.3, 0.3, 0.3] }}\n", point_light(""));
    let p = prepared(&src);
    let set = Settings {
        size: 32,
        samples: 8,
        bounces: 2,
        ..Settings::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| bake(&p, "floor", set))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.image.texels(), b.image.texels());
    assert!(a.rays > 32 * 32 * 8);
}

#[test]
fn bake_on_load_is_cached_by_what_it_depends_on() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wall.toml");
    let src = format!(
        "{}\n[[texture]]\nname = \"lm\"\nbake = {{ objects = [\"floor\"], size = 16, samples = 0, bounces = 0 }}\nmin_filter = \"linear\"\n[[object.unit]]\ntexture = \"lm\"\ntexcoord = 1\n",
        point_light("")
    );
    let load = |set: &[String]| scene::load_str(&src, &path, set, &Budget::default()).unwrap();
    let first = load(&[]).render().unwrap().0;
    let cache = dir.path().join(".textura-cache");
    let files = || std::fs::read_dir(&cache).map(|d| d.count()).unwrap_or(0);
    assert_eq!(files(), 1, "the bake is cached next to the scene");
    let second = load(&[]).render().unwrap().0;
    assert_eq!(
        first.read_pixels(),
        second.read_pixels(),
        "the cached map is the baked one"
    );
    // Another light is another bake, under another name.
    let _ = load(&["light.0.position=[0.0, 1.0, 0.0, 1.0]".into()]);
    assert_eq!(files(), 2);
}

#[test]
fn modulating_by_the_light_map_reproduces_gls_per_fragment_lighting() {
    // A floor under a point light with attenuation, seen from above: lit per fragment by GL's
    // equation (diffuse white, ambient 1 under a global ambient), and unlit with its baked light
    // map MODULATEd: the same picture to within what bilinear filtering of a 128 x 128 map adds.
    let lit = r#"
[output]
width = 96
height = 96
[camera]
projection = "ortho"
near = -5.0
far = 5.0
eye = [0.0, 2.0, 0.0]
center = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
[lighting]
global_ambient = [0.1, 0.1, 0.1, 1.0]
[[light]]
position = [0.3, 1.2, -0.2, 1.0]
diffuse = [0.8, 0.8, 0.8, 1.0]
ambient = [0.05, 0.05, 0.05, 1.0]
linear_attenuation = 0.5
[[object]]
name = "floor"
primitive = { kind = "plane", size = 2.0 }
shading = "phong"
material = { diffuse = [1.0, 1.0, 1.0, 1.0], ambient = [1.0, 1.0, 1.0, 1.0] }
"#;
    let baked = format!(
        "{}\n[[texture]]\nname = \"lm\"\nbake = {{ objects = [\"floor\"], size = 128, samples = 0, bounces = 0, cache = false }}\nmin_filter = \"linear\"\n",
        lit.replace("shading = \"phong\"", "lighting = false")
    ) + "[[object.unit]]\ntexture = \"lm\"\ntexcoord = 1\nenv = \"modulate\"\n";
    let (a, b) = (
        prepared(lit).render().unwrap().0,
        prepared(&baked).render().unwrap().0,
    );
    let mut worst = 0f32;
    for y in 2..94 {
        for x in 2..94 {
            worst = worst.max(
                (a.pixel_f32(x, y) - b.pixel_f32(x, y))
                    .truncate()
                    .abs()
                    .max_element(),
            );
        }
    }
    assert!(worst <= 2.0 / 255.0, "worst {}", worst * 255.0);
    // And the picture is not trivially flat: the light's pool against a corner.
    let (c, k) = (a.pixel_f32(55, 45).x, a.pixel_f32(2, 93).x);
    assert!(c > 0.5 && c - k > 0.2, "{c} {k}");
}
