//! The sampler against a deliberately plain f64 re-implementation of GL 4.6 section 8.14,
//! written here from the spec's text and nothing else: every wrap mode and filter, random
//! coordinates far outside [0,1], negative, and exactly on texel edges.

use glam::{Vec2, Vec4};
use proptest::prelude::*;
use textura::sampler::{Footprint, MagFilter, MinFilter, SamplerState, Wrap};
use textura::texture::image::to_unorm8x4;
use textura::texture::{procedural::Procedural, BaseFormat, Encoding, Image, Texture};
use textura::Named;

// ---------------------------------------------------------------- the reference, in f64

fn ref_wrap(mode: Wrap, i: i64, size: i64) -> i64 {
    let md = |a: i64, b: i64| a.rem_euclid(b);
    let mir = |a: i64| if a >= 0 { a } else { -(1 + a) };
    match mode {
        Wrap::Repeat => md(i, size),
        Wrap::MirroredRepeat => (size - 1) - mir(md(i, 2 * size) - size),
        Wrap::ClampToEdge => i.clamp(0, size - 1),
        Wrap::ClampToBorder => i.clamp(-1, size),
        Wrap::MirrorClampToEdge => mir(i).clamp(0, size - 1),
        // Legacy CLAMP: NEAREST never reaches the border after u' = clamp(u, 0, w).
        Wrap::Clamp => i.clamp(-1, size),
    }
}

fn ref_fetch(img: &Image, i: i64, j: i64, border: [f64; 4]) -> [f64; 4] {
    if i < 0 || j < 0 || i >= img.width() as i64 || j >= img.height() as i64 {
        return border;
    }
    let t = img.texel(i as u32, j as u32);
    [t.x as f64, t.y as f64, t.z as f64, t.w as f64]
}

fn ref_filter(
    img: &Image,
    linear: bool,
    ws: Wrap,
    wt: Wrap,
    s: f64,
    t: f64,
    border: [f64; 4],
) -> [f64; 4] {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let mut u = s * w;
    let mut v = t * h;
    if ws == Wrap::Clamp {
        u = u.clamp(0.0, w);
    }
    if wt == Wrap::Clamp {
        v = v.clamp(0.0, h);
    }
    let (wi, hi) = (img.width() as i64, img.height() as i64);
    if !linear {
        let i = ref_wrap(ws, u.floor() as i64, wi);
        let j = ref_wrap(wt, v.floor() as i64, hi);
        let (i, j) = if ws == Wrap::Clamp {
            (i.clamp(0, wi - 1), j)
        } else {
            (i, j)
        };
        let j = if wt == Wrap::Clamp {
            j.clamp(0, hi - 1)
        } else {
            j
        };
        return ref_fetch(img, i, j, border);
    }
    let (x, y) = (u - 0.5, v - 0.5);
    let (i0, j0) = (x.floor() as i64, y.floor() as i64);
    let (a, b) = (x - x.floor(), y - y.floor());
    let t00 = ref_fetch(img, ref_wrap(ws, i0, wi), ref_wrap(wt, j0, hi), border);
    let t10 = ref_fetch(img, ref_wrap(ws, i0 + 1, wi), ref_wrap(wt, j0, hi), border);
    let t01 = ref_fetch(img, ref_wrap(ws, i0, wi), ref_wrap(wt, j0 + 1, hi), border);
    let t11 = ref_fetch(
        img,
        ref_wrap(ws, i0 + 1, wi),
        ref_wrap(wt, j0 + 1, hi),
        border,
    );
    std::array::from_fn(|c| {
        (1.0 - a) * (1.0 - b) * t00[c]
            + a * (1.0 - b) * t10[c]
            + (1.0 - a) * b * t01[c]
            + a * b * t11[c]
    })
}

/// Returns None when lambda is within 1e-4 of a decision boundary (f32 and f64 may then
/// legitimately choose differently).
fn ref_sample(tex: &Texture, st: &SamplerState, fp: &Footprint) -> Option<[f64; 4]> {
    let levels = tex.levels(0);
    let base = &levels[0];
    let (w, h) = (base.width() as f64, base.height() as f64);
    let (ux, vx) = (fp.d_dx.x as f64 * w, fp.d_dx.y as f64 * h);
    let (uy, vy) = (fp.d_dy.x as f64 * w, fp.d_dy.y as f64 * h);
    let rho = (ux * ux + vx * vx).sqrt().max((uy * uy + vy * vy).sqrt());
    let lambda = (rho.log2() + st.lod_bias as f64).clamp(st.min_lod as f64, st.max_lod as f64);
    let near = |x: f64, k: f64| (x - k).abs() < 1e-4;
    let b = st.border_color;
    let border = [b.x as f64, b.y as f64, b.z as f64, b.w as f64];
    let (s, t) = (fp.st.x as f64, fp.st.y as f64);
    if near(lambda, 0.0) {
        return None;
    }
    if lambda <= 0.0 {
        return Some(ref_filter(
            base,
            st.mag_filter == MagFilter::Linear,
            st.wrap_s,
            st.wrap_t,
            s,
            t,
            border,
        ));
    }
    let q = (levels.len() - 1) as f64;
    let lin = matches!(
        st.min_filter,
        MinFilter::Linear | MinFilter::LinearMipmapNearest | MinFilter::LinearMipmapLinear
    );
    let at = |d: f64| ref_filter(&levels[d as usize], lin, st.wrap_s, st.wrap_t, s, t, border);
    Some(match st.min_filter {
        MinFilter::Nearest | MinFilter::Linear => at(0.0),
        MinFilter::NearestMipmapNearest | MinFilter::LinearMipmapNearest => {
            if near(lambda.fract(), 0.5) {
                return None;
            }
            if lambda <= q + 0.5 {
                at((lambda + 0.5).ceil() - 1.0)
            } else {
                at(q)
            }
        }
        _ => {
            if near(lambda, q) {
                return None;
            }
            if lambda >= q {
                at(q)
            } else {
                let d1 = lambda.floor();
                let f = lambda.fract();
                let (a, b) = (at(d1), at(d1 + 1.0));
                std::array::from_fn(|c| (1.0 - f) * a[c] + f * b[c])
            }
        }
    })
}

// ---------------------------------------------------------------- the properties

fn any_wrap() -> impl Strategy<Value = Wrap> {
    prop::sample::select(Wrap::ALL.to_vec())
}
fn any_min() -> impl Strategy<Value = MinFilter> {
    prop::sample::select(MinFilter::ALL.to_vec())
}

fn texture(w: u32, h: u32, seed: u32) -> Texture {
    let img = Procedural::Random { seed }.generate(w, h).unwrap();
    // Alpha varies too, so the border and alpha paths are exercised.
    let img = Image::from_fn(w, h, |i, j| {
        let t = img.texel(i, j);
        Vec4::new(t.x, t.y, t.z, t.x * 0.5 + 0.25)
    })
    .unwrap();
    Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap()
}

/// A coordinate: anywhere in [-40, 40], or exactly on a texel edge / centre of level 0.
fn coord(size: u32) -> impl Strategy<Value = f32> {
    prop_oneof![
        -40.0f32..40.0,
        (-3 * size as i32..4 * size as i32).prop_map(move |k| k as f32 / size as f32),
        (-3 * size as i32..4 * size as i32).prop_map(move |k| (k as f32 + 0.5) / size as f32),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn matches_the_f64_reference(
        (w, h) in (1u32..20, 1u32..20),
        seed in 0u32..1000,
        ws in any_wrap(), wt in any_wrap(), min in any_min(),
        mag_linear in any::<bool>(),
        (s, t) in (1u32..20).prop_flat_map(|n| (coord(n), coord(n))),
        scale in prop_oneof![Just(0.0f32), 0.001f32..0.05, 0.05f32..3.0],
        angle in 0.0f32..6.3,
        aspect in 0.2f32..1.0,
        bias in prop_oneof![Just(0.0f32), -2.0f32..2.0],
        border in (0.0f32..1.0, 0.0f32..1.0),
    ) {
        let tex = texture(w, h, seed);
        let state = SamplerState {
            wrap_s: ws, wrap_t: wt, min_filter: min,
            mag_filter: if mag_linear { MagFilter::Linear } else { MagFilter::Nearest },
            border_color: Vec4::new(border.0, border.1, 1.0 - border.0, border.1),
            lod_bias: bias,
            ..SamplerState::default()
        };
        let (c, sn) = (angle.cos(), angle.sin());
        let fp = Footprint::new(s, t, scale * c, scale * sn, -scale * aspect * sn, scale * aspect * c);
        let bound = state.bind(&tex).unwrap();
        prop_assert!(bound.incomplete().is_none());
        let got = bound.sample(&fp, 0.0);
        if let Some(want) = ref_sample(&tex, &state, &fp) {
            for ch in 0..4 {
                let d = (got[ch] as f64 - want[ch]).abs();
                prop_assert!(d <= 1.0 / 255.0, "channel {} got {} want {} (diff {})\n{}", ch, got[ch], want[ch], d, bound.explain(&fp, 0.0));
            }
        }
    }

    #[test]
    fn non_finite_input_never_panics(
        s in prop_oneof![Just(f32::NAN), Just(f32::INFINITY), Just(f32::NEG_INFINITY), Just(1e30f32), -1e9f32..1e9],
        d in prop_oneof![Just(f32::NAN), Just(f32::INFINITY), Just(0.0f32), Just(1e30f32)],
        ws in any_wrap(), min in any_min(), aniso in prop_oneof![Just(1.0f32), Just(16.0f32)],
    ) {
        let tex = texture(7, 5, 1);
        let state = SamplerState { wrap_s: ws, wrap_t: ws, min_filter: min, max_anisotropy: aniso, ..SamplerState::default() };
        let b = state.bind(&tex).unwrap();
        let c = b.sample(&Footprint::new(s, -s, d, 0.0, 0.0, d), 0.0);
        // Colours come from texels or the border: never NaN.
        prop_assert!(c.is_finite(), "{:?}", c);
    }
}

#[test]
fn incomplete_textures_sample_as_opaque_black() {
    let img = Image::filled(8, 8, Vec4::ONE).unwrap();
    let tex = Texture::new_2d(vec![img], BaseFormat::Rgba, Encoding::Unorm8).unwrap();
    let b = SamplerState::default().bind(&tex).unwrap();
    assert!(
        b.incomplete().is_some(),
        "the default min filter needs mipmaps"
    );
    assert_eq!(
        b.sample(&Footprint::new(0.5, 0.5, 0.0, 0.0, 0.0, 0.0), 0.0),
        Vec4::new(0.0, 0.0, 0.0, 1.0)
    );
    let linear = SamplerState {
        min_filter: MinFilter::Linear,
        ..SamplerState::default()
    };
    let b = linear.bind(&tex).unwrap();
    assert!(b.incomplete().is_none());
    assert_eq!(
        b.sample(&Footprint::new(0.5, 0.5, 0.0, 0.0, 0.0, 0.0), 0.0),
        Vec4::ONE
    );
}

#[test]
fn texel_centre_convention() {
    // Texel i of a w-wide level is centred at s = (i + 1/2)/w: LINEAR there returns it alone.
    let img = Image::from_fn(4, 1, |i, _| Vec4::splat(i as f32 / 3.0)).unwrap();
    let tex = Texture::new_2d(vec![img], BaseFormat::Rgba, Encoding::Float32).unwrap();
    let st = SamplerState {
        min_filter: MinFilter::Linear,
        wrap_s: Wrap::ClampToEdge,
        ..SamplerState::default()
    };
    let b = st.bind(&tex).unwrap();
    for i in 0..4 {
        let c = b.sample(
            &Footprint::new((i as f32 + 0.5) / 4.0, 0.5, 0.0, 0.0, 0.0, 0.0),
            0.0,
        );
        assert_eq!(c.x, i as f32 / 3.0);
    }
    // Half-way between centres 1 and 2 (s = 0.5) is their average.
    let c = b.sample(&Footprint::new(0.5, 0.5, 0.0, 0.0, 0.0, 0.0), 0.0);
    assert!((c.x - 0.5).abs() < 1e-6);
}

#[test]
fn legacy_clamp_blends_the_border_at_the_edge() {
    let img = Image::filled(4, 4, Vec4::ONE).unwrap();
    let tex = Texture::new_2d(vec![img], BaseFormat::Rgba, Encoding::Float32).unwrap();
    let mk = |w| SamplerState {
        min_filter: MinFilter::Linear,
        wrap_s: w,
        wrap_t: w,
        border_color: Vec4::ZERO,
        ..SamplerState::default()
    };
    let at = |w, s: f32, t: f32| {
        mk(w)
            .bind(&tex)
            .unwrap()
            .sample(&Footprint::new(s, t, 0.0, 0.0, 0.0, 0.0), 0.0)
    };
    // At s = 0 (and t inside), CLAMP gives half texel, half border; CLAMP_TO_EDGE the texel.
    assert_eq!(at(Wrap::Clamp, 0.0, 0.5), Vec4::splat(0.5));
    assert_eq!(at(Wrap::Clamp, -5.0, 0.5), Vec4::splat(0.5));
    assert_eq!(at(Wrap::ClampToEdge, 0.0, 0.5), Vec4::ONE);
    assert_eq!(at(Wrap::ClampToBorder, -5.0, 0.5), Vec4::ZERO);
}

#[test]
fn anisotropic_filtering_probes_along_the_major_axis() {
    // Stripes along s (period 2 texels); a footprint 8 texels long in s and 1 in t.
    let img = Image::from_fn(64, 64, |i, _| Vec4::splat((i % 2) as f32)).unwrap();
    let tex = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Float32).unwrap();
    let fp = Footprint::new(0.3, 0.3, 8.0 / 64.0, 0.0, 0.0, 1.0 / 64.0);
    let iso = SamplerState {
        min_filter: MinFilter::LinearMipmapLinear,
        ..SamplerState::default()
    };
    let aniso = SamplerState {
        max_anisotropy: 16.0,
        ..iso
    };
    let e = aniso.bind(&tex).unwrap().explain(&fp, 0.0);
    // N = min(ceil(8/1), 16) = 8 probes at lambda = log2(8/8) = 0 -> magnification of level 0.
    assert_eq!(e.probes, 8);
    assert_eq!(e.lambda, Some(0.0));
    // The result is the mean of N magnified lookups spread along ds/dx (the spec's formula).
    let mag = SamplerState {
        min_filter: MinFilter::Linear,
        ..SamplerState::default()
    }
    .bind(&tex)
    .unwrap();
    let mean: f32 = (1..=8)
        .map(|i| {
            let off = i as f32 / 9.0 - 0.5;
            mag.sample(
                &Footprint::new(0.3 + 8.0 / 64.0 * off, 0.3, 0.0, 0.0, 0.0, 0.0),
                0.0,
            )
            .x
        })
        .sum::<f32>()
        / 8.0;
    assert!((e.color.x - mean).abs() < 1e-6, "{e} vs {mean}");
    let e = iso.bind(&tex).unwrap().explain(&fp, 0.0);
    assert_eq!((e.probes, e.lambda), (1, Some(3.0)));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// The eight-lane batch path gives exactly what one-at-a-time sampling gives, on
    /// power-of-two sizes (the AVX2 kernels' REPEAT and MIRRORED_REPEAT) and others, with
    /// coordinates in [0, 3) (the f32 fast path) and around zero (the f64 path).
    #[test]
    fn batch_equals_single(
        ws in any_wrap(), wt in any_wrap(), min in any_min(), mag_linear in any::<bool>(),
        (w, h) in prop_oneof![Just((16u32, 8u32)), Just((13, 16)), Just((64, 64))],
        positive in any::<bool>(),
        s0 in -3.0f32..3.0, t0 in -3.0f32..3.0, step in 0.0001f32..0.3, angle in 0.0f32..6.3, n in 1usize..40,
    ) {
        let tex = texture(w, h, 3);
        let state = SamplerState { wrap_s: ws, wrap_t: wt, min_filter: min,
            mag_filter: if mag_linear { MagFilter::Linear } else { MagFilter::Nearest }, ..SamplerState::default() };
        let b = state.bind(&tex).unwrap();
        let (c, sn) = (angle.cos() * step, angle.sin() * step);
        let (s0, t0) = if positive { (s0.abs() + 2.0, t0.abs() + 2.0) } else { (s0, t0) };
        let fps: Vec<Footprint> = (0..n).map(|k| Footprint::new(s0 + c * k as f32, t0 + sn * k as f32, c, sn, -sn, c)).collect();
        let mut out = vec![Vec4::ZERO; n];
        b.sample_many(&fps, 0.0, &mut out);
        for (fp, o) in fps.iter().zip(&out) {
            prop_assert_eq!(b.sample(fp, 0.0).to_array().map(f32::to_bits), o.to_array().map(f32::to_bits));
        }
    }

    /// The batch path gives exactly what one-at-a-time sampling gives when the eight lanes of
    /// a batch want different levels (footprints of sizes 2^-3 to 2^5 texels in one batch,
    /// so that a batch straddles whole levels, or sizes around one texel, so that it
    /// straddles lambda = 0): the lanes are then looked up in groups that share their levels,
    /// magnified lanes with a blend's weight 0, or one by one.
    #[test]
    fn mixed_levels_batch_equals_single(
        ws in any_wrap(), wt in any_wrap(), min in any_min(), mag_linear in any::<bool>(),
        (w, h) in prop_oneof![Just((16u32, 8u32)), Just((13, 16)), Just((64, 64))],
        s0 in -3.0f32..3.0, t0 in -3.0f32..3.0, angle in 0.0f32..6.3,
        (lo, hi) in prop_oneof![Just((-3.0f32, 5.0f32)), Just((-1.0, 1.0)), Just((-0.2, 0.3))],
        us in proptest::collection::vec(0.0f32..1.0, 8..33),
        srgb in any::<bool>(),
    ) {
        // Sizes across all levels, or lambdas around 0 (magnified lanes beside minified ones).
        let scales: Vec<f32> = us.iter().map(|u| lo + (hi - lo) * u).collect();
        // RGBA8 levels filter in fixed point, sRGB ones in float.
        let tex = texture(w, h, 7);
        let tex = if srgb {
            Texture::with_mipmaps(tex.levels(0)[0].clone(), BaseFormat::Rgba, Encoding::Srgb8).unwrap()
        } else {
            tex
        };
        let state = SamplerState { wrap_s: ws, wrap_t: wt, min_filter: min,
            mag_filter: if mag_linear { MagFilter::Linear } else { MagFilter::Nearest }, ..SamplerState::default() };
        let b = state.bind(&tex).unwrap();
        let fps: Vec<Footprint> = scales.iter().enumerate().map(|(k, &e)| {
            // A footprint of 2^e texels along the larger axis, at a point that moves a little.
            let step = e.exp2() / w.max(h) as f32;
            let (c, sn) = (angle.cos() * step, angle.sin() * step);
            Footprint::new(s0 + 0.037 * k as f32, t0 - 0.021 * k as f32, c, sn, -sn, c)
        }).collect();
        let mut out = vec![Vec4::ZERO; fps.len()];
        b.sample_many(&fps, 0.0, &mut out);
        for (fp, o) in fps.iter().zip(&out) {
            prop_assert_eq!(b.sample(fp, 0.0).to_array().map(f32::to_bits), o.to_array().map(f32::to_bits));
        }
    }

    /// `sample_grad` (one shared footprint) gives exactly what `sample` gives at each
    /// coordinate, and `sample_grad_rgba8` exactly `to_unorm8x4` of that.
    #[test]
    fn shared_gradient_runs_equal_single(
        ws in any_wrap(), wt in any_wrap(), min in any_min(), mag_linear in any::<bool>(),
        (w, h) in prop_oneof![Just((16u32, 8u32)), Just((13, 16)), Just((64, 64))],
        positive in any::<bool>(),
        s0 in -3.0f32..3.0, t0 in -3.0f32..3.0, step in 0.0001f32..0.3, angle in 0.0f32..6.3,
        n in 1usize..70, bias in prop_oneof![Just(0.0f32), -2.0f32..3.0],
    ) {
        let tex = texture(w, h, 5);
        let state = SamplerState { wrap_s: ws, wrap_t: wt, min_filter: min,
            mag_filter: if mag_linear { MagFilter::Linear } else { MagFilter::Nearest }, ..SamplerState::default() };
        let b = state.bind(&tex).unwrap();
        let (c, sn) = (angle.cos() * step, angle.sin() * step);
        let (s0, t0) = if positive { (s0.abs() + 2.0, t0.abs() + 2.0) } else { (s0, t0) };
        let st: Vec<Vec2> = (0..n).map(|k| Vec2::new(s0 + c * k as f32, t0 + sn * k as f32)).collect();
        let (dx, dy) = (Vec2::new(c, sn), Vec2::new(-sn, c));
        let mut out = vec![Vec4::ZERO; n];
        let mut out8 = vec![[0u8; 4]; n];
        b.sample_grad(&st, dx, dy, bias, &mut out);
        b.sample_grad_rgba8(&st, dx, dy, bias, &mut out8);
        for k in 0..n {
            let want = b.sample(&Footprint { st: st[k], d_dx: dx, d_dy: dy }, bias);
            prop_assert_eq!(want.to_array().map(f32::to_bits), out[k].to_array().map(f32::to_bits));
            prop_assert_eq!(to_unorm8x4(want), out8[k]);
        }
    }
}
