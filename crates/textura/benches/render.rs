//! Criterion benchmark of a frame: the receding textured floor of issue 3 (the plane y = 0 over
//! [-50, 50]^2, texture coordinates 0..50, a 256x256 checker of 8x8 checks, LINEAR_MIPMAP_LINEAR,
//! REPLACE, gluPerspective(60, 1, 0.1, 200), gluLookAt from (0,1,0) towards (0,0.6,-10)),
//! and whole scenes of the states issue 20 names: a lit, finely tessellated mesh of small
//! triangles, cube-map reflection by texgen on a teapot, 16x anisotropy on the floor, and the
//! stochastic tiling on a field, each as `textura bench render` times it (clear + draw).

use criterion::{criterion_group, criterion_main, Criterion};
use glam::{Vec2, Vec3, Vec4};
use textura::pipeline::{
    self, transform, DrawState, EnvMode, Framebuffer, Mesh, TextureUnit, Vertex,
};
use textura::sampler::{MinFilter, SamplerState};
use textura::texture::{procedural::Procedural, BaseFormat, Encoding, Texture};

fn bench(c: &mut Criterion) {
    let img = Procedural::Checker {
        checks: 8,
        a: Vec4::ONE,
        b: Vec4::new(0.0, 0.0, 0.0, 1.0),
    }
    .generate(256, 256)
    .unwrap();
    let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
    let v = |x: f32, z: f32, s: f32, t: f32| {
        Vertex::new(Vec3::new(x, 0.0, z), Vec3::Y, Vec2::new(s, t))
    };
    let mesh = Mesh::quad([
        v(-50.0, 50.0, 0.0, 0.0),
        v(50.0, 50.0, 50.0, 0.0),
        v(50.0, -50.0, 50.0, 50.0),
        v(-50.0, -50.0, 0.0, 50.0),
    ]);
    let mut g = c.benchmark_group("render");
    g.sample_size(20);
    for size in [512u32, 1024] {
        let mut st = DrawState::new(size, size);
        st.clip_from_eye = transform::perspective(60.0, 1.0, 0.1, 200.0);
        st.eye_from_object = transform::look_at(
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.6, -10.0),
            Vec3::Y,
        );
        let mut unit = TextureUnit::new(
            SamplerState {
                min_filter: MinFilter::LinearMipmapLinear,
                ..SamplerState::default()
            }
            .bind(&tex)
            .unwrap(),
        );
        unit.env = EnvMode::Replace;
        st.units.push(unit);
        let mut fb = Framebuffer::new(size, size).unwrap();
        g.bench_function(format!("floor_{size}"), |b| {
            b.iter(|| {
                fb.clear_color(Vec4::ZERO);
                fb.clear_depth(1.0);
                pipeline::draw(&mut fb, &mesh, &st).unwrap()
            })
        });
    }
    g.finish();
    let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut g = c.benchmark_group("scenes");
    g.sample_size(20);
    for name in [
        "lecture_shaded",
        "bench_env_texgen",
        "floor_aniso16",
        "tile_field_grass_stochastic",
    ] {
        let scene = textura::scene::load(&scenes.join(format!("{name}.toml")), &[]).unwrap();
        let (mut fb, _) = scene.render().unwrap();
        g.bench_function(name, |b| b.iter(|| scene.render_into(&mut fb).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
