//! Two-stage mapping rendered: the texel each pixel shows is the one the S-mapping's formula
//! (in plain f64, here) selects at the point of the mesh under the pixel; the per-fragment
//! level of detail has no seam line.

use glam::{DVec3, Mat4, Vec3, Vec4};
use textura::mapping::{Frame, Mapping, Per, Space, Surface, UnitMapping, Via};
use textura::pipeline::{self, transform, DrawState, EnvMode, Framebuffer, Mesh, TextureUnit};
use textura::sampler::{MagFilter, MinFilter, SamplerState, Wrap};
use textura::scene::primitives;
use textura::texture::{BaseFormat, Encoding, Image, Texture};

const TW: u32 = 16;
const TH: u32 = 8;
const SIZE: u32 = 64;

/// A texture whose texel (i, j) is the colour (16 i + 8, 32 j + 16, 77): each texel unique.
fn coded() -> Texture {
    let img = Image::from_fn(TW, TH, |i, j| {
        Vec4::new(
            (16 * i + 8) as f32 / 255.0,
            (32 * j + 16) as f32 / 255.0,
            77.0 / 255.0,
            1.0,
        )
    })
    .unwrap()
    .encoded(Encoding::Unorm8);
    Texture::new_2d(vec![img], BaseFormat::Rgba, Encoding::Unorm8).unwrap()
}

/// Draws `mesh` under an orthographic camera on +z with one REPLACE unit mapped by `m`.
fn render(
    mesh: &Mesh,
    tex: &Texture,
    sampler: SamplerState,
    um: UnitMapping,
    model: Mat4,
) -> Framebuffer {
    let mut st = DrawState::new(SIZE, SIZE);
    st.clip_from_eye = transform::ortho(-1.25, 1.25, -1.25, 1.25, -10.0, 10.0);
    st.eye_from_object = model;
    st.world_from_object = model;
    let mut unit = TextureUnit::new(sampler.bind(tex).unwrap());
    unit.env = EnvMode::Replace;
    unit.mapping = Some(um);
    st.units.push(unit);
    let mut fb = Framebuffer::new(SIZE, SIZE).unwrap();
    fb.clear_color(Vec4::ZERO);
    pipeline::draw(&mut fb, mesh, &st).unwrap();
    fb
}

/// The object point of `mesh` (transformed by `model`) under pixel `(px, py)`'s centre, by a
/// ray along -z in f64, with its distance to the nearest edge of the hit triangle (in the
/// triangle's barycentric units); `None` if the ray misses.
fn hit(mesh: &Mesh, model: Mat4, px: u32, py: u32) -> Option<(DVec3, f64)> {
    let to_world = |x: u32| -1.25 + 2.5 * (x as f64 + 0.5) / SIZE as f64;
    let (x, y) = (to_world(px), to_world(py));
    let inv = model.as_dmat4().inverse();
    let m = model.as_dmat4();
    let mut best: Option<(f64, DVec3, f64)> = None;
    for t in &mesh.triangles {
        let [a, b, c] =
            t.map(|i| m.transform_point3(mesh.vertices[i as usize].position.as_dvec3()));
        // Barycentrics of (x, y) in the triangle's projection on the xy plane.
        let det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if det.abs() < 1e-12 {
            continue;
        }
        let l1 = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / det;
        let l2 = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
        let l0 = 1.0 - l1 - l2;
        if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
            continue;
        }
        let p = a * l0 + b * l1 + c * l2;
        if best.is_none_or(|(z, _, _)| p.z > z) {
            best = Some((p.z, inv.transform_point3(p), l0.min(l1).min(l2)));
        }
    }
    best.map(|(_, p, e)| (p, e))
}

/// The texel the formula selects (NEAREST, REPEAT) at `(s, t)`, or `None` within 0.05 texel
/// of a texel edge.
fn texel(s: f64, t: f64) -> Option<(u32, u32)> {
    if !(s.is_finite() && t.is_finite()) {
        return None;
    }
    let (u, v) = (s * TW as f64, t * TH as f64);
    let near_edge = |x: f64| {
        let f = x - x.floor();
        !(0.05..=0.95).contains(&f)
    };
    if near_edge(u) || near_edge(v) {
        return None;
    }
    Some((
        u.floor().rem_euclid(TW as f64) as u32,
        v.floor().rem_euclid(TH as f64) as u32,
    ))
}

/// Checks every pixel of a render of `mesh` against the formula `st(p)`; returns how many
/// pixels were checked.
fn check(mesh: &Mesh, surface: Surface, model: Mat4, st: impl Fn(DVec3) -> (f64, f64)) -> usize {
    let tex = coded();
    let sampler = SamplerState {
        min_filter: MinFilter::Nearest,
        mag_filter: MagFilter::Nearest,
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::Repeat,
        ..SamplerState::default()
    };
    let um = UnitMapping {
        mapping: Mapping {
            surface,
            via: Via::Centroid,
            frame: Frame::new(Vec3::ZERO, Vec3::Y, Vec3::Z).unwrap(),
            ..Mapping::default()
        },
        per: Per::Fragment,
        space: Space::Object,
    };
    let fb = render(mesh, &tex, sampler, um, model);
    let mut checked = 0;
    for py in 0..SIZE {
        for px in 0..SIZE {
            // Window row py counts from the bottom, as the ray's y does.
            let Some((p, edge)) = hit(mesh, model, px, py) else {
                continue;
            };
            if edge < 1e-3 {
                continue; // on a triangle edge: which triangle is a coin toss
            }
            let (s, t) = st(p);
            let Some((i, j)) = texel(s, t) else { continue };
            let got = fb.pixel(px, py);
            assert_eq!(
                (got[0] / 16, got[1] / 32),
                (i as u8, j as u8),
                "{surface:?}: pixel ({px}, {py}) at p = {p:?}: (s, t) = ({s}, {t})"
            );
            checked += 1;
        }
    }
    checked
}

fn tau() -> f64 {
    std::f64::consts::TAU
}

#[test]
fn a_sphere_by_centroid_shows_the_texel_of_the_formula_at_every_pixel() {
    let mesh = primitives::sphere(1.0, 32, 16);
    let model = Mat4::from_rotation_y(0.7) * Mat4::from_rotation_x(0.4);
    let n = check(&mesh, Surface::Sphere, model, |d| {
        (
            0.5 + d.x.atan2(d.z) / tau(),
            (d.y / d.length()).acos() / std::f64::consts::PI,
        )
    });
    assert!(n > 1500, "only {n} pixels checked");
}

#[test]
fn a_cylinder_by_centroid_shows_the_texel_of_the_formula_at_every_pixel() {
    let mesh = primitives::cylinder(1.0, 2.0, 32);
    let model = Mat4::from_rotation_y(2.9) * Mat4::from_rotation_x(0.3);
    // The ray from the centre meets the cylinder r = 1 at height y / |xz|; height 2.
    let n = check(&mesh, Surface::Cylinder, model, |d| {
        let h = (d.x * d.x + d.z * d.z).sqrt();
        if h < 0.25 {
            // Near the axis on a cap the ray from the centre meets the cylinder far up or
            // down (t without bound): f32 and f64 part ways there; not checked.
            return (f64::NAN, f64::NAN);
        }
        (0.5 + d.x.atan2(d.z) / tau(), 0.5 - d.y / h / 2.0)
    });
    assert!(n > 1000, "only {n} pixels checked");
}

#[test]
fn a_plane_by_centroid_shows_the_texel_of_the_formula_at_every_pixel() {
    // A square at z = 0.5 (object space) tilted about y: the ray from the centre meets the
    // plane z = 1 at
    // d / d_z, so s = 0.5 + (x / z) / 2, t = 0.5 - (y / z) / 2.
    let mut mesh = primitives::quad(1.6);
    for v in &mut mesh.vertices {
        v.position.z = 0.5;
    }
    let model = Mat4::from_rotation_y(0.3);
    let n = check(&mesh, Surface::Plane, model, |d| {
        (0.5 + d.x / d.z / 2.0, 0.5 - d.y / d.z / 2.0)
    });
    assert!(n > 800, "only {n} pixels checked");
}

#[test]
fn the_per_fragment_seam_has_no_column_from_another_level() {
    // Mipmap levels of solid colours: each pixel shows the level it sampled. The sphere's
    // s = 0/1 seam faces the camera; per fragment the level comes from the mapping's own
    // derivatives, so the seam's pixels take the level of their neighbours (a quad-difference
    // footprint across the wrap would pick a much smaller level there).
    let colours = [
        [255u8, 0, 0],
        [0, 255, 0],
        [0, 0, 255],
        [255, 255, 0],
        [0, 255, 255],
        [255, 0, 255],
        [255, 255, 255],
        [128, 128, 128],
        [64, 0, 0],
    ];
    let levels: Vec<Image> = (0..9)
        .map(|k| {
            let side = 256 >> k;
            let c = colours[k];
            Image::filled(
                side,
                side,
                Vec4::new(c[0] as f32, c[1] as f32, c[2] as f32, 255.0) / 255.0,
            )
            .unwrap()
            .encoded(Encoding::Unorm8)
        })
        .collect();
    let tex = Texture::new_2d(levels, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
    let sampler = SamplerState {
        min_filter: MinFilter::NearestMipmapNearest,
        ..SamplerState::default()
    };
    let um = UnitMapping {
        mapping: Mapping {
            surface: Surface::Sphere,
            ..Mapping::default()
        },
        per: Per::Fragment,
        space: Space::Object,
    };
    let mesh = primitives::sphere(1.0, 48, 24);
    // Turned half round: the seam (behind, at -z) faces the camera.
    let fb = render(
        &mesh,
        &tex,
        sampler,
        um,
        Mat4::from_rotation_y(std::f32::consts::PI),
    );
    let level = |x: u32, y: u32| {
        let p = fb.pixel(x, y);
        colours.iter().position(|c| c[..] == p[..3])
    };
    let mid = SIZE / 2;
    let mut rows = 0;
    for y in SIZE / 4..3 * SIZE / 4 {
        let (l, c, r) = (level(mid - 3, y), level(mid, y), level(mid + 3, y));
        let (Some(l), Some(c), Some(r)) = (l, c, r) else {
            continue;
        };
        assert!(
            c >= l.min(r) && c <= l.max(r),
            "row {y}: the seam column samples level {c} between {l} and {r}"
        );
        rows += 1;
    }
    assert!(rows > 20, "{rows}");
}
