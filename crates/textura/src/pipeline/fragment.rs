//! Fragment shading, eight lanes at a time (a block of two 2x2 quads from the rasteriser,
//! interpolated by [`super::interpolate`]):
//!
//! 1. per texture unit, the coordinates `(s/q, t/q)` of every lane and their derivatives from
//!    the lane's quad (fine derivatives, helper pixels included), sampled in one eight-lane
//!    lookup ([`crate::sampler`]'s batch path);
//! 2. then, over the eight lanes: Phong lighting, the texture environments in unit order and
//!    the colour sum, handed to the per-fragment operations ([`super::output`]).
//!
//! When the texel is the fragment's colour (one unit, REPLACE of an RGBA texture, a 1D or 2D
//! one or a cube map, no colour to add after texturing, no blending or alpha test), step 2
//! does nothing to the texel but clamp it to [0, 1] and convert it to RGBA8, and the sampler
//! can do both: [`Plan`] then asks it for RGBA8 pixels directly, which are what the
//! framebuffer takes. The pixels are the same bit for bit (the clamp and the conversion are
//! GL's either way); what is skipped is the float texel, the environment and the copies in
//! between.

use glam::{Mat3, Mat4, Vec3, Vec4};

use super::interpolate::{derivs8, Block};
use super::mapped::{self, EnvSample, SpaceXf};
use super::output::{write_block, Writes};
use super::raster::{Setup, LANES};
use super::state::{DrawState, Shading, MAX_UNITS};
use super::surface::{self, SurfaceKind, SurfacePlan};
use super::texenv::{Chan, Combine, EnvMode, EnvRun, Inputs, Rgba, F8};
use super::vertex::{
    slot_range, vec4_at, Processed, BACK_PRIMARY, BUMP_ST, EYE, NORMAL, PRIMARY, SECONDARY,
    TANGENT, TEX,
};
use crate::environment::EnvLookup;
use crate::mapping::{Per, UnitMapping};
use crate::sampler::{BoundTexture, Cube8, Lanes8, Rgba8Pairs, Sample8, SampleCube8, Texels8};
use crate::texture::{BaseFormat, Target};

/// How one texture unit reads its texels, decided once per draw.
#[derive(Clone, Copy)]
enum Lookup {
    /// Incomplete (section 16.2): the unit passes its input through.
    Off,
    /// A cube map, sampled by direction: the eight-lane cube lookup of its binding.
    Cube(SampleCube8),
    /// A 1D or 2D texture: the eight-lane lookup of its binding.
    Planar(Sample8),
    /// A 1D or 2D texture with coordinates mapped per vertex ([`Plan::maps`]): the texture
    /// matrix applies per fragment, after the seam was resolved.
    MappedVertex(Sample8),
    /// A 1D or 2D texture with coordinates mapped per fragment ([`Plan::maps`]).
    MappedFragment(Sample8),
    /// An environment texture looked up by direction ([`Plan::environments`]), the
    /// eight-lane lookup of its binding for a 2D layout.
    Environment(EnvSample),
}

/// Unit 0's lookup on the direct path ([`Plan::direct`]), into RGBA8 pixels.
#[derive(Clone, Copy)]
pub(crate) enum Direct {
    /// A 1D or 2D texture at `(s/q, t/q)`.
    Planar(Sample8<Rgba8Pairs>),
    /// A 2D texture at `(s/q, t/q)` whose binding has the fused RGBA8 REPEAT lookup
    /// (`BoundTexture::fused8`), which the AVX2 rasteriser inlines; the general lookup for
    /// the blocks it leaves.
    Fused(Sample8<Rgba8Pairs>),
    /// A cube map in direction `(s, t, r)`.
    Cube(SampleCube8<Rgba8Pairs>),
}

/// An environment unit's lookup, its space and the texture matrix's linear part (None for
/// the identity).
#[derive(Clone, Copy)]
struct EnvUnit {
    lookup: EnvLookup,
    space: SpaceXf,
    turn: Option<Mat3>,
}

/// What shading needs per draw: the units' lookups and environments, and the slots to
/// interpolate.
pub(crate) struct Plan {
    lookups: [Lookup; MAX_UNITS],
    /// Each mapped unit's mapping and space.
    maps: [Option<(UnitMapping, SpaceXf)>; MAX_UNITS],
    /// Each environment unit's lookup.
    environments: [Option<EnvUnit>; MAX_UNITS],
    /// The bump or normal map's lookup.
    surface: Option<(SurfaceKind, SurfacePlan)>,
    envs: [(EnvRun, Combine, BaseFormat); MAX_UNITS],
    /// Each unit's TEXTURE_ENV_COLOR in every lane.
    constants: [Rgba<F8>; MAX_UNITS],
    units: usize,
    phong: bool,
    /// The lookup of unit 0 as RGBA8 pixels when they are the fragment's colours (see the
    /// module's introduction): shading is then that lookup alone.
    pub direct: Option<Direct>,
    /// The attribute slots interpolated into a [`Block`] (bit `c` for slot `c`); the others
    /// are never read. (With [`Plan::direct`] the rasteriser interpolates unit 0's
    /// coordinates itself and fills no block slots.)
    pub used: u64,
}

impl Plan {
    /// The plan of `state`'s draw, whose fragments' primary colours are as `primary` says.
    pub(crate) fn new(state: &DrawState<'_>, hdr: bool, primary: Primary) -> Self {
        let units = state.units.len().min(MAX_UNITS);
        let mut lookups = [Lookup::Off; MAX_UNITS];
        let mut envs = [(EnvRun::Replace, Combine::default(), BaseFormat::Rgba); MAX_UNITS];
        for (e, unit) in envs.iter_mut().zip(&state.units) {
            let cb = match unit.env {
                EnvMode::Combine(cb) => cb,
                _ => Combine::default(),
            };
            *e = (
                EnvRun::new(&unit.env),
                cb,
                unit.texture.texture().base_format(),
            );
        }
        let mut maps = [None; MAX_UNITS];
        let mut environments = [None; MAX_UNITS];
        for (u, unit) in state.units.iter().enumerate().take(MAX_UNITS) {
            let (l, m) = (&mut lookups[u], &mut maps[u]);
            *m = unit.mapping.map(|um| (um, SpaceXf::new(um.space, state)));
            environments[u] = unit.environment.map(|e| EnvUnit {
                lookup: e,
                space: SpaceXf::new(e.space, state),
                turn: (unit.matrix != Mat4::IDENTITY).then(|| Mat3::from_mat4(unit.matrix)),
            });
            *l = match (
                unit.texture.incomplete(),
                unit.texture.texture().target(),
                unit.mapping.map(|um| um.per),
            ) {
                (Some(_), _, _) => Lookup::Off,
                (None, target, _) if unit.environment.is_some() => {
                    Lookup::Environment(if target == Target::CubeMap {
                        EnvSample::Cube(unit.texture.sample_cube8())
                    } else {
                        EnvSample::Planar(unit.texture.sample8())
                    })
                }
                (None, Target::CubeMap, _) => Lookup::Cube(unit.texture.sample_cube8()),
                (None, _, None) => Lookup::Planar(unit.texture.sample8()),
                (None, _, Some(Per::Vertex)) => Lookup::MappedVertex(unit.texture.sample8()),
                (None, _, Some(Per::Fragment)) => Lookup::MappedFragment(unit.texture.sample8()),
            };
        }
        // The texel is the colour (`texel_is_colour`) with nothing added after texturing
        // (the secondary colour is zero without SEPARATE_SPECULAR_COLOR) and no per-fragment
        // operation that reads the colour as a float.
        let direct = match (&state.units[..], lookups[0]) {
            ([unit], Lookup::Planar(_) | Lookup::Cube(_))
                if texel_is_colour(unit.env, unit.texture.texture().base_format(), primary)
                    && !hdr
                    && state.blend.is_none()
                    && state.alpha_test.is_none()
                    && !state.lighting.as_ref().is_some_and(|l| l.separate_specular) =>
            {
                Some(if matches!(lookups[0], Lookup::Cube(_)) {
                    Direct::Cube(unit.texture.sample_cube8())
                } else if let Some(rest) = unit.texture.fused8_fallback() {
                    Direct::Fused(rest)
                } else {
                    Direct::Planar(unit.texture.sample8())
                })
            }
            _ => None,
        };
        let surface = state.surface.as_ref().map(|sf| {
            (
                sf.kind,
                SurfacePlan {
                    sample: sf.texture.sample8(),
                    normal_matrix: super::vertex::normal_matrix(state),
                },
            )
        });
        // A perturbed normal is a per-fragment normal: lit per fragment.
        let phong =
            (state.shading == Shading::Phong || surface.is_some()) && state.lighting.is_some();
        // The slots shading reads (bit c for slot c): the primary colour, the units'
        // coordinates, and what lighting, per-fragment lookups and a bump or normal map need.
        // The others (the coordinates of units past the draw's, the secondary colour without
        // a separate specular colour, the back colours) keep the zero of a new Block.
        let mut used = slot_range(PRIMARY, PRIMARY + 4);
        if units > 0 {
            used |= slot_range(TEX, TEX + 4 * units);
        }
        if state.lighting.as_ref().is_some_and(|l| l.separate_specular) {
            used |= slot_range(SECONDARY, SECONDARY + 4);
        }
        let per_fragment_env = environments[..units]
            .iter()
            .any(|e| e.is_some_and(|e| e.lookup.per == Per::Fragment));
        let mapped_fragment = lookups[..units]
            .iter()
            .any(|l| matches!(l, Lookup::MappedFragment(_)));
        if phong || per_fragment_env || mapped_fragment {
            used |= slot_range(EYE, NORMAL + 3);
        }
        if surface.is_some() {
            used |= slot_range(EYE, NORMAL + 3) | slot_range(TANGENT, BUMP_ST + 2);
        }
        Plan {
            lookups,
            maps,
            environments,
            surface,
            envs,
            constants: std::array::from_fn(|u| {
                let c = state.units.get(u).map_or(Vec4::ZERO, |unit| unit.env_color);
                Rgba::from(c).splat_lanes()
            }),
            units,
            phong,
            direct,
            used,
        }
    }
}

/// What every fragment of a draw is known to have as its primary colour `Cf` (the colour
/// that reaches texture unit 0), found from the processed vertices and the lighting state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Primary {
    /// The alpha is exactly 1 in every fragment.
    pub opaque: bool,
    /// The colour is exactly (1, 1, 1, 1) in every fragment.
    pub white: bool,
}

impl Primary {
    /// What the fragments of a draw with `state` and the vertex stage's `processed`
    /// vertices have as primary colour. Per-vertex colours (unlit, or lit per vertex) reach
    /// a fragment exactly when its triangle's three vertices agree: a slot constant over a
    /// triangle is its value (the set-up's constant slots), and clipping between equal
    /// values keeps them (`a + (b - a) t`). Lit per fragment, the alpha is the material's
    /// diffuse alpha (section 12.2.1) and the colour varies.
    pub(crate) fn of(state: &DrawState<'_>, processed: &[Processed]) -> Primary {
        let per_fragment = (state.shading == Shading::Phong || state.surface.is_some())
            && state.lighting.is_some();
        if let (true, Some(l)) = (per_fragment, &state.lighting) {
            let back = state.back_material.as_ref().unwrap_or(&state.material);
            let alpha = |m: &super::lighting::Material| m.diffuse.w.clamp(0.0, 1.0) == 1.0;
            return Primary {
                opaque: alpha(&state.material) && (!l.two_side || alpha(back)),
                white: false,
            };
        }
        // Two-sided lighting per vertex: back faces take the back colours.
        let back = state.lighting.as_ref().is_some_and(|l| l.two_side);
        let colours = |v: &Processed| {
            let front = vec4_at(&v.attrs, PRIMARY);
            [
                front,
                if back {
                    vec4_at(&v.attrs, BACK_PRIMARY)
                } else {
                    front
                },
            ]
        };
        let all =
            |f: &dyn Fn(Vec4) -> bool| processed.iter().all(|v| colours(v).into_iter().all(f));
        Primary {
            opaque: all(&|c| c.w == 1.0),
            white: all(&|c| c == Vec4::ONE),
        }
    }
}

/// Whether texture environment `env` of a texture of format `fmt` (Table 16.2) gives the
/// texel itself as the colour when the fragment's colour is as `primary` says: REPLACE
/// takes the texel's colour, and its alpha where the format has one (else the fragment's,
/// which must then be 1, the alpha of the stored texel); MODULATE of a white fragment
/// multiplies by exactly 1. (Texels are stored expanded, Table 16.1: `(L, L, L, 1)`,
/// `(I, I, I, I)`, `(R, G, B, 1)`.) An ALPHA texture's colour is the fragment's.
fn texel_is_colour(env: EnvMode, fmt: BaseFormat, primary: Primary) -> bool {
    let has_alpha = matches!(
        fmt,
        BaseFormat::Rgba | BaseFormat::LuminanceAlpha | BaseFormat::Intensity
    );
    match env {
        _ if fmt == BaseFormat::Alpha => false,
        EnvMode::Replace => has_alpha || primary.opaque,
        EnvMode::Modulate => primary.white,
        _ => false,
    }
}

/// Eight `Vec4`s as the channels of eight lanes.
#[inline(always)]
fn lanes_of(v: &[Vec4; LANES]) -> Rgba<F8> {
    Rgba {
        r: F8(std::array::from_fn(|i| v[i].x)),
        g: F8(std::array::from_fn(|i| v[i].y)),
        b: F8(std::array::from_fn(|i| v[i].z)),
        a: F8(std::array::from_fn(|i| v[i].w)),
    }
}

/// Four attribute slots from `k` as the channels of eight lanes.
#[inline(always)]
fn slots_of(b: &Block, k: usize) -> Rgba<F8> {
    Rgba {
        r: F8(b.a[k]),
        g: F8(b.a[k + 1]),
        b: F8(b.a[k + 2]),
        a: F8(b.a[k + 3]),
    }
}

/// The footprints of a 2D lookup from the texture coordinates `s`, `t`, `q` of eight lanes:
/// projective texturing's `(s/q, t/q)` (chapter 8 introduction) and its fine derivatives.
/// With q = 1, the usual case, the quotients are s and t exactly: the divisions are skipped.
/// (Arrays, not a closure reading the slots: a closure would be compiled without the AVX2
/// of the rasteriser that inlines this.)
#[inline(always)]
pub(crate) fn planar(s: [f32; LANES], t: [f32; LANES], q: [f32; LANES]) -> Lanes8 {
    let (s, t) = if q == [1.0; LANES] {
        (s, t)
    } else {
        (
            std::array::from_fn(|i| s[i] / q[i]),
            std::array::from_fn(|i| t[i] / q[i]),
        )
    };
    let ((ds_dx, ds_dy), (dt_dx, dt_dy)) = (derivs8(&s), derivs8(&t));
    Lanes8 {
        s,
        t,
        ds_dx,
        dt_dx,
        ds_dy,
        dt_dy,
    }
}

/// The eight lanes of a cube-map lookup in directions `(s, t, r)` (a unit's interpolated
/// coordinates), with their quad-local derivatives; lanes `bits` are asked for.
#[inline(always)]
pub(crate) fn cube(s: &[f32; LANES], t: &[f32; LANES], r: &[f32; LANES], bits: u8) -> Cube8 {
    let d = [derivs8(s), derivs8(t), derivs8(r)];
    Cube8 {
        r: [*s, *t, *r],
        dr_dx: [d[0].0, d[1].0, d[2].0],
        dr_dy: [d[0].1, d[1].1, d[2].1],
        bits,
    }
}

/// Shades the covered lanes (`bits`, bit `i` for lane `i`) of one block with [`Plan::direct`]
/// (unit 0's lookup at its coordinates `s`, `t` and `third`: `q` for a planar texture, `r`
/// for a cube map) and writes them. The block's attribute slots are not read: the rasteriser
/// interpolates the coordinates straight from the block's barycentrics, so they never go
/// through memory between interpolation and lookup. `bits` have passed the depth test
/// already: the direct path has no alpha test, so the rasteriser tests depth before shading.
#[inline(always)]
pub(crate) fn shade_direct<U: Writes, I: Inline8>(
    state: &DrawState<'_>,
    direct: Direct,
    (s, t, third): ([f32; LANES], [f32; LANES], [f32; LANES]),
    b: &Block,
    bits: u8,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
) {
    let unit = &state.units[0];
    let mut px = Rgba8Pairs::default();
    match direct {
        Direct::Planar(sample) => {
            sample(&unit.texture, &planar(s, t, third), unit.lod_bias, &mut px)
        }
        Direct::Fused(rest) => {
            let fp = planar(s, t, third);
            // The inlined lookup's pixels in a local of their own, which no call sees: the
            // compiler keeps them in a register from the filters to the stores.
            let mut fused = Rgba8Pairs::default();
            if I::fused8(&unit.texture, &fp, unit.lod_bias, &mut fused) {
                U::store_pairs(state, b, bits, &fused, color, depth);
                return;
            }
            rest(&unit.texture, &fp, unit.lod_bias, &mut px);
        }
        Direct::Cube(sample) => sample(
            &unit.texture,
            &cube(&s, &t, &third, bits),
            unit.lod_bias,
            &mut px,
        ),
    }
    U::store_pairs(state, b, bits, &px, color, depth);
}

/// The lookups a rasteriser's form can compile into itself: [`Direct::Fused`]'s fused
/// lookup inside the AVX2 rasteriser ([`Avx2Inline`]), none in the plain one.
pub(crate) trait Inline8 {
    /// `BoundTexture::fused8` where the form can inline it: the block's eight lookups into
    /// `px`, or `false` (nothing written) for the caller to take the general lookup.
    #[inline(always)]
    fn fused8(_: &BoundTexture<'_>, _: &Lanes8, _: f32, _: &mut Rgba8Pairs) -> bool {
        false
    }
}

/// [`Inline8`] of the plain rasteriser: nothing inlined.
pub(crate) struct PlainInline;

impl Inline8 for PlainInline {}

/// [`Inline8`] of the AVX2 rasteriser: only instantiated inside it, so only run where the
/// CPU has AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
pub(crate) struct Avx2Inline;

#[cfg(target_arch = "x86_64")]
impl Inline8 for Avx2Inline {
    #[inline(always)]
    fn fused8(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32, px: &mut Rgba8Pairs) -> bool {
        // SAFETY: `Avx2Inline` is only used inside the AVX2 rasteriser, which runs only
        // where the CPU has AVX2 and FMA.
        unsafe { b.fused8(fp, unit_bias, px) }
    }
}

/// Shades the covered lanes (`bits`, bit `i` for lane `i`) of one block and writes them.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn shade_block<U: Writes>(
    state: &DrawState<'_>,
    plan: &Plan,
    flat: Option<&Setup>,
    front: bool,
    b: &mut Block,
    bits: u8,
    color: &mut [[u8; 4]],
    hdr: &mut [[f32; 4]],
    depth: &mut [f32],
    depth_tested: bool,
) {
    // The fragments' normals: perturbed by a bump or normal map, else the interpolated ones
    // (borrowed from the block, not copied: most draws never read them).
    let perturbed = match (&plan.surface, &state.surface) {
        (Some((kind, sp)), Some(sf)) => {
            let mut texels = Texels8::default();
            let (s, t) = surface::coords(b);
            (sp.sample)(&sf.texture, &planar(s, t, [1.0; LANES]), 0.0, &mut texels);
            Some(surface::perturb8(*kind, sp, b, &texels))
        }
        _ => None,
    };
    let normals: [&[f32; LANES]; 3] = match &perturbed {
        Some(n) => [&n[0], &n[1], &n[2]],
        None => [&b.a[NORMAL], &b.a[NORMAL + 1], &b.a[NORMAL + 2]],
    };
    // The units that sampled (bit u for unit u); their texels are in `b.units`.
    let mut active = 0u8;
    for u in 0..plan.units {
        let unit = &state.units[u];
        let tc = TEX + 4 * u;
        match plan.lookups[u] {
            Lookup::Off => continue,
            Lookup::Planar(sample) => {
                sample(
                    &unit.texture,
                    &planar(b.a[tc], b.a[tc + 1], b.a[tc + 3]),
                    unit.lod_bias,
                    b.units[u].texels_mut(),
                );
            }
            Lookup::MappedVertex(sample) => {
                // The texture matrix on the interpolated (s, t, 0, 1), lane by lane.
                let m = &unit.matrix;
                let c: [Vec4; LANES] = std::array::from_fn(|i| {
                    *m * Vec4::new(b.a[tc][i], b.a[tc + 1][i], b.a[tc + 2][i], b.a[tc + 3][i])
                });
                let ch = |k: usize| -> [f32; LANES] { std::array::from_fn(|i| c[i][k]) };
                sample(
                    &unit.texture,
                    &planar(ch(0), ch(1), ch(3)),
                    unit.lod_bias,
                    b.units[u].texels_mut(),
                );
            }
            Lookup::MappedFragment(sample) => {
                let Some((um, xf)) = &plan.maps[u] else {
                    continue;
                };
                let m = mapped::eval8(
                    um,
                    xf,
                    &unit.matrix,
                    [&b.a[EYE], &b.a[EYE + 1], &b.a[EYE + 2]],
                    [&b.a[NORMAL], &b.a[NORMAL + 1], &b.a[NORMAL + 2]],
                );
                if m.count == 1 {
                    sample(
                        &unit.texture,
                        &m.sets[0],
                        unit.lod_bias,
                        b.units[u].texels_mut(),
                    );
                } else {
                    // A blended box: the faces' lookups weighted lane by lane.
                    let texels = b.units[u].texels_mut();
                    *texels = Texels8::default();
                    for k in 0..m.count {
                        let mut t = Texels8::default();
                        sample(&unit.texture, &m.sets[k], unit.lod_bias, &mut t);
                        for ch in 0..4 {
                            for i in 0..LANES {
                                texels[ch][i] += m.weights[k][i] * t[ch][i];
                            }
                        }
                    }
                }
            }
            Lookup::Environment(sample) => {
                let Some(e) = &plan.environments[u] else {
                    continue;
                };
                let dirs = if e.lookup.per == Per::Fragment {
                    mapped::env_fragment8(
                        &e.lookup,
                        &e.space,
                        [&b.a[EYE], &b.a[EYE + 1], &b.a[EYE + 2]],
                        normals,
                    )
                } else {
                    let v: [Vec3; LANES] = std::array::from_fn(|i| b.vec3(tc, i));
                    mapped::duals8(&v)
                };
                mapped::env_sample8(
                    &e.lookup,
                    &unit.texture,
                    sample,
                    e.turn.as_ref(),
                    &dirs,
                    unit.lod_bias,
                    bits,
                    b.units[u].texels_mut(),
                );
            }
            Lookup::Cube(sample) => {
                // The direction (r_x, r_y, r_z) and its derivatives, per component.
                let c = cube(&b.a[tc], &b.a[tc + 1], &b.a[tc + 2], bits);
                sample(&unit.texture, &c, unit.lod_bias, b.units[u].texels_mut());
            }
        }
        active |= 1 << u;
    }
    let (primary, secondary) = match (state.lighting.as_ref().filter(|_| plan.phong), flat) {
        // Without two-sided lighting (GL's default) back faces are lit like front faces;
        // with it, with the back material and the normal reversed (12.2.1).
        (Some(l), _) => {
            let (material, sign) = if l.two_side && !front {
                (
                    state.back_material.as_ref().unwrap_or(&state.material),
                    -1.0,
                )
            } else {
                (&state.material, 1.0)
            };
            let mut pc = [Vec4::ZERO; LANES];
            let mut sc = [Vec4::ZERO; LANES];
            let mut m = bits;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                let n = sign
                    * Vec3::new(normals[0][i], normals[1][i], normals[2][i]).normalize_or_zero();
                let c = l.shade(material, b.vec3(EYE, i), n);
                (pc[i], sc[i]) = (c.primary, c.secondary);
            }
            (lanes_of(&pc), lanes_of(&sc))
        }
        // (The provoking vertex's secondary colour where the draw set it up: its other slots
        // are not the draw's, see `Setup::set_up`; unread, it is zero, as the vertex stage
        // leaves it without SEPARATE_SPECULAR_COLOR.)
        (None, Some(f)) => (
            lanes_of(&[f.flat4(PRIMARY); LANES]),
            lanes_of(
                &[if plan.used >> SECONDARY & 1 == 1 {
                    f.flat4(SECONDARY)
                } else {
                    Vec4::ZERO
                }; LANES],
            ),
        ),
        (None, None) => (slots_of(b, PRIMARY), slots_of(b, SECONDARY)),
    };
    let mut c = primary;
    for u in 0..plan.units {
        if active >> u & 1 == 1 {
            let inp = Inputs {
                previous: &c,
                primary: &primary,
                texel: &b.units[u],
                units: &b.units[..plan.units],
                active,
                constant: &plan.constants[u],
            };
            let (env, cb, fmt) = &plan.envs[u];
            // Fragment colour clamping (CLAMP_FRAGMENT_COLOR FIXED_ONLY): not for a float
            // colour buffer.
            c = env.run(cb, *fmt, &inp, hdr.is_empty());
        }
    }
    // Colour sum (section 16.3): the secondary colour is added after texturing.
    let c = Rgba {
        r: c.r + secondary.r,
        g: c.g + secondary.g,
        b: c.b + secondary.b,
        a: c.a + F8::splat(0.0),
    };
    // GL's CLAMP_FRAGMENT_COLOR FIXED_ONLY: clamped for a fixed-point colour buffer, kept
    // as it is for a float one.
    let c = if hdr.is_empty() { c.clamp01() } else { c };
    write_block::<U>(state, b, bits, c, color, hdr, depth, depth_tested);
}
