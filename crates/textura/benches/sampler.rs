//! Criterion benchmark of the sampler: LINEAR/REPEAT magnification and LINEAR_MIPMAP_LINEAR
//! minification of the shared benchmark texture along rotated grids (as bench/sample_vs_opencv.py).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::{Vec2, Vec4};
use textura::sampler::{Footprint, MagFilter, MinFilter, SamplerState};
use textura::texture::{procedural::Procedural, BaseFormat, Encoding, Texture};

fn grid(n: u32, step: f32, count: usize) -> Vec<Footprint> {
    let (c, s) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
    let k = step / n as f32;
    let cols = (count as f32).sqrt() as usize;
    (0..count)
        .map(|i| {
            let (x, y) = (
                (i % cols) as f32 - cols as f32 / 2.0,
                (i / cols) as f32 - cols as f32 / 2.0,
            );
            Footprint::new(
                0.5 + k * (c * x - s * y),
                0.5 + k * (s * x + c * y),
                k * c,
                k * s,
                -k * s,
                k * c,
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let img = Procedural::BenchPattern { seed: 1 }
        .generate(1024, 1024)
        .unwrap();
    let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
    let count = 1 << 18;
    let mut out = vec![Vec4::ZERO; count];
    let mut g = c.benchmark_group("sample");
    g.throughput(Throughput::Elements(count as u64));
    let mag = SamplerState {
        min_filter: MinFilter::Linear,
        mag_filter: MagFilter::Linear,
        ..SamplerState::default()
    };
    let b = mag.bind(&tex).unwrap();
    let fps = grid(1024, 0.25, count);
    g.bench_function("linear_repeat_magnify", |bn| {
        bn.iter(|| b.sample_many(&fps, 0.0, &mut out))
    });
    let tri = SamplerState {
        min_filter: MinFilter::LinearMipmapLinear,
        ..SamplerState::default()
    };
    let b = tri.bind(&tex).unwrap();
    let fps = grid(1024, 3.0, count);
    g.bench_function("linear_mipmap_linear_minify3x", |bn| {
        bn.iter(|| b.sample_many(&fps, 0.0, &mut out))
    });
    // The shared-footprint form (`sample_grad_rgba8`), as `textura bench sample` runs it.
    let mut out8 = vec![[0u8; 4]; count];
    for (name, state, step) in [
        ("grad_rgba8_linear_repeat_magnify", mag, 0.25),
        ("grad_rgba8_linear_mipmap_linear_minify3x", tri, 3.0),
    ] {
        let b = state.bind(&tex).unwrap();
        let fps = grid(1024, step, count);
        let st: Vec<Vec2> = fps.iter().map(|f| f.st).collect();
        let (dx, dy) = (fps[0].d_dx, fps[0].d_dy);
        g.bench_function(name, |bn| {
            bn.iter(|| b.sample_grad_rgba8(&st, dx, dy, 0.0, &mut out8))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
