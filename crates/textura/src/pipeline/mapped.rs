//! Automatic coordinates in the pipeline: where a texture unit's two-stage mapping
//! ([`crate::mapping`]) reads its positions and normals, and its evaluation at eight
//! fragments, with the exact screen derivatives of `(s, t)` (the chain rule through the quad
//! derivatives of the position and the normal, so no seam line and no pole blur).

use glam::{Mat3, Mat4, Vec3, Vec4};

use super::interpolate::derivs8;
use super::raster::LANES;
use super::state::DrawState;
use crate::environment::{EnvLookup, Footprint};
use crate::mapping::{Coords, Dual, Space, UnitMapping, V3};
use crate::sampler::{BoundTexture, Sample8, SampleCube8, Texels8};
use crate::sampler::{Cube8, Lanes8};

/// A mapping's space: how object-space vertices (per vertex) and the fragments' interpolated
/// eye-space positions and normals (per fragment: the slots every draw has) reach it, and
/// where the eye is in it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpaceXf {
    /// Object to the mapping's space.
    pub from_object: Mat4,
    /// Its normal matrix (the inverse transpose of the linear part).
    pub normal_from_object: Mat3,
    /// Eye to the mapping's space.
    pub from_eye: Mat4,
    /// Its normal matrix.
    pub normal_from_eye: Mat3,
    /// The eye in the mapping's space.
    pub eye: Vec3,
}

impl SpaceXf {
    /// The transform of `space` for `state`'s draw.
    pub(crate) fn new(space: Space, state: &DrawState<'_>) -> Self {
        let from_object = match space {
            Space::Object => Mat4::IDENTITY,
            Space::World => state.world_from_object,
            Space::Eye => state.eye_from_object,
        };
        let from_eye = from_object * state.eye_from_object.inverse();
        let normal = |m: Mat4| Mat3::from_mat4(m).inverse().transpose();
        SpaceXf {
            from_object,
            normal_from_object: normal(from_object),
            from_eye,
            normal_from_eye: normal(from_eye),
            eye: from_eye.transform_point3(Vec3::ZERO),
        }
    }
}

/// A mapping's lookups for eight fragments: up to three sets of footprints (a blended box),
/// each lane's weight per set, and how many sets are used.
pub(crate) struct Mapped8 {
    pub sets: [Lanes8; 3],
    pub weights: [[f32; LANES]; 3],
    pub count: usize,
}

/// The texture matrix applied to `(s, t, 0, 1)` of duals, with the projective division.
fn matrix_st(m: &Mat4, s: Dual, t: Dual) -> (Dual, Dual) {
    let row = |r: usize| {
        let c = |k: usize| Dual::new(m.col(k)[r], 0.0, 0.0);
        c(0) * s + c(1) * t + c(3)
    };
    let q = row(3);
    (row(0) / q, row(1) / q)
}

/// Evaluates `um` at eight fragments whose eye-space positions and normals are `p`, `n`
/// (three lanes each), in the space `xf`, through the texture matrix `matrix`.
pub(crate) fn eval8(
    um: &UnitMapping,
    xf: &SpaceXf,
    matrix: &Mat4,
    p: [&[f32; LANES]; 3],
    n: [&[f32; LANES]; 3],
) -> Mapped8 {
    let (dp, dn) = space_duals8(xf, p, n);
    let mut out = Mapped8 {
        sets: [Lanes8::default(); 3],
        weights: [[0.0; LANES]; 3],
        count: 1,
    };
    let identity = *matrix == Mat4::IDENTITY;
    for i in 0..LANES {
        let zero = Coords {
            s: Dual::default(),
            t: Dual::default(),
            weight: 0.0,
        };
        let mut c = [zero; 3];
        let k = um.mapping.eval(dp[i], dn[i], xf.eye, &mut c);
        out.count = out.count.max(k);
        for j in 0..3 {
            // A lane with fewer sets repeats its first (weight 0), so that the lanes of a set
            // stay close and share their levels.
            let cj = if j < k {
                c[j]
            } else {
                Coords {
                    weight: 0.0,
                    ..c[0]
                }
            };
            let (s, t) = if identity {
                (cj.s, cj.t)
            } else {
                matrix_st(matrix, cj.s, cj.t)
            };
            let l = &mut out.sets[j];
            (l.s[i], l.t[i]) = (s.v, t.v);
            (l.ds_dx[i], l.dt_dx[i], l.ds_dy[i], l.dt_dy[i]) = (s.dx, t.dx, s.dy, t.dy);
            out.weights[j][i] = cj.weight;
        }
    }
    out
}

/// Evaluates `um` at one vertex (object-space position `p`, normal `n`): `(s, t, 0, 1)`
/// before the texture matrix.
pub(crate) fn eval_vertex(um: &UnitMapping, xf: &SpaceXf, p: Vec3, n: Vec3) -> Vec4 {
    let [s, t] = um.mapping.eval_f32(
        xf.from_object.transform_point3(p),
        xf.normal_from_object * n,
        xf.eye,
    );
    Vec4::new(s, t, 0.0, 1.0)
}

/// The direction of environment lookup `env` at one vertex (object-space position `p`,
/// normal `n`), in its space.
pub(crate) fn env_vertex(env: &EnvLookup, xf: &SpaceXf, p: Vec3, n: Vec3) -> Vec3 {
    env.direction::<f32>(
        xf.from_object.transform_point3(p).into(),
        (xf.normal_from_object * n).into(),
        xf.eye,
    )
    .value()
}

/// The directions of environment lookup `env` at eight fragments whose eye-space positions
/// and normals are `p`, `n`, in its space `xf`, with their screen derivatives (the chain
/// rule through the quad derivatives of the position and the normal).
pub(crate) fn env_fragment8(
    env: &EnvLookup,
    xf: &SpaceXf,
    p: [&[f32; LANES]; 3],
    n: [&[f32; LANES]; 3],
) -> [V3<Dual>; LANES] {
    let (dp, dn) = space_duals8(xf, p, n);
    std::array::from_fn(|i| env.direction(dp[i], dn[i], xf.eye))
}

/// Eight fragments' eye-space positions `p` and normals `n` carried into the space `xf`,
/// lane by lane, as duals with their quad derivatives.
fn space_duals8(
    xf: &SpaceXf,
    p: [&[f32; LANES]; 3],
    n: [&[f32; LANES]; 3],
) -> ([V3<Dual>; LANES], [V3<Dual>; LANES]) {
    let ps: [Vec3; LANES] = std::array::from_fn(|i| {
        xf.from_eye
            .transform_point3(Vec3::new(p[0][i], p[1][i], p[2][i]))
    });
    let ns: [Vec3; LANES] =
        std::array::from_fn(|i| xf.normal_from_eye * Vec3::new(n[0][i], n[1][i], n[2][i]));
    (duals8(&ps), duals8(&ns))
}

/// Eight vectors as duals carrying their quad derivatives.
pub(crate) fn duals8(v: &[Vec3; LANES]) -> [V3<Dual>; LANES] {
    let comp = |k: usize| -> [f32; LANES] { std::array::from_fn(|i| v[i][k]) };
    let d: [_; 3] = std::array::from_fn(|k| derivs8(&comp(k)));
    std::array::from_fn(|i| V3 {
        x: Dual::new(v[i].x, d[0].0[i], d[0].1[i]),
        y: Dual::new(v[i].y, d[1].0[i], d[1].1[i]),
        z: Dual::new(v[i].z, d[2].0[i], d[2].1[i]),
    })
}

/// An environment unit's eight-lane lookup, chosen per draw: a cube map's (the cube layout
/// and only it has a cube-map texture, `pipeline::check` makes sure) or a 2D layout's.
#[derive(Clone, Copy)]
pub(crate) enum EnvSample {
    /// A 2D layout: its formula gives `(s, t)` for the binding's 2D lookup.
    Planar(Sample8),
    /// The cube layout: the binding's cube lookup by direction.
    Cube(SampleCube8),
}

/// Samples an environment texture in the directions `dirs` of eight fragments (with their
/// derivatives), turned by the texture matrix's linear part `turn`: a cube map by direction
/// (Table 8.27 and its derivatives, section 8.13), a 2D layout through its formula, with the
/// level of detail from the chain rule or from the quad's differences of `(s, t)` as
/// `env.footprint` says. Lanes outside `bits` are not sampled for a cube map (they are
/// helpers of a 2D lookup's derivatives only).
pub(crate) fn env_sample8(
    env: &EnvLookup,
    texture: &BoundTexture<'_>,
    sample: EnvSample,
    turn: Option<&Mat3>,
    dirs: &[V3<Dual>; LANES],
    lod_bias: f32,
    bits: u8,
    texels: &mut Texels8,
) {
    let d: [V3<Dual>; LANES] = match turn {
        None => *dirs,
        Some(m) => std::array::from_fn(|i| turn_dual(m, dirs[i])),
    };
    let sample = match sample {
        EnvSample::Planar(sample) => sample,
        EnvSample::Cube(sample) => {
            let mut c = Cube8 {
                bits,
                ..Cube8::default()
            };
            for i in 0..LANES {
                c.set_lane(
                    i,
                    d[i].value(),
                    Vec3::new(d[i].x.dx, d[i].y.dx, d[i].z.dx),
                    Vec3::new(d[i].x.dy, d[i].y.dy, d[i].z.dy),
                );
            }
            sample(texture, &c, lod_bias, texels);
            return;
        }
    };
    let mut l = Lanes8::default();
    for i in 0..LANES {
        let f = env.layout.footprint(d[i]).unwrap_or_default();
        (l.s[i], l.t[i]) = (f[0], f[1]);
        (l.ds_dx[i], l.dt_dx[i], l.ds_dy[i], l.dt_dy[i]) = (f[2], f[3], f[4], f[5]);
    }
    if env.footprint == Footprint::Quad {
        ((l.ds_dx, l.ds_dy), (l.dt_dx, l.dt_dy)) = (derivs8(&l.s), derivs8(&l.t));
    }
    sample(texture, &l, lod_bias, texels);
}

/// `m * v` for a vector of duals.
fn turn_dual(m: &Mat3, v: V3<Dual>) -> V3<Dual> {
    let row = |r: usize| {
        let c = |k: usize| Dual::new(m.col(k)[r], 0.0, 0.0);
        c(0) * v.x + c(1) * v.y + c(2) * v.z
    };
    V3 {
        x: row(0),
        y: row(1),
        z: row(2),
    }
}
