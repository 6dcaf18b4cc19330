//! `textura sample` and `textura bench sample`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use textura::environment::Layout;
use textura::glam::{Vec2, Vec3, Vec4};
use textura::mapping::V3;
use textura::sampler::{Footprint, MagFilter, MinFilter, SamplerState, Wrap};
use textura::texture::{load_texture, LoadOptions, Source, Texture};

/// Which texture and how to sample it (shared by `sample` and `bench sample`).
#[derive(Args, Debug)]
pub struct TextureArgs {
    /// Level 0 from this image; the other levels are generated when the min filter needs them.
    #[arg(long, group = "src")]
    texture: Option<PathBuf>,
    /// Every level, level 0 first, comma-separated.
    #[arg(long, group = "src", value_delimiter = ',')]
    levels: Option<Vec<PathBuf>>,
    /// A cube map: six faces +X,-X,+Y,-Y,+Z,-Z; records are then nine numbers (direction and its derivatives).
    #[arg(long, group = "src", value_delimiter = ',')]
    cube: Option<Vec<PathBuf>>,
    /// Treat 8-bit colour as sRGB-encoded (results are linear).
    #[arg(long)]
    srgb: bool,
    /// The --texture image is an environment map in this layout (sphere_map, latlong,
    /// paraboloid): records are then nine numbers (a direction and its derivatives), looked
    /// up through the layout's formula as a scene's unit does, with its wraps by default.
    #[arg(long, value_parser = crate::named::<Layout>, requires = "texture")]
    layout: Option<Layout>,
    /// TEXTURE_WRAP_S: repeat (default; a --layout's own otherwise), mirrored_repeat,
    /// clamp_to_edge, clamp_to_border, mirror_clamp_to_edge, clamp.
    #[arg(long, value_parser = parse_wrap)]
    wrap_s: Option<Wrap>,
    /// TEXTURE_WRAP_T.
    #[arg(long, value_parser = parse_wrap)]
    wrap_t: Option<Wrap>,
    /// TEXTURE_MIN_FILTER: nearest, linear, nearest_mipmap_nearest, linear_mipmap_nearest, nearest_mipmap_linear, linear_mipmap_linear.
    #[arg(long, default_value = "nearest_mipmap_linear", value_parser = parse_min)]
    min_filter: MinFilter,
    /// TEXTURE_MAG_FILTER: nearest or linear.
    #[arg(long, default_value = "linear", value_parser = parse_mag)]
    mag_filter: MagFilter,
    /// TEXTURE_BORDER_COLOR as R,G,B,A in [0, 1].
    #[arg(long, default_value = "0,0,0,0", value_parser = parse_color)]
    border_color: Vec4,
    /// TEXTURE_MAX_ANISOTROPY (1 = off, up to 16).
    #[arg(long, default_value_t = 1.0)]
    max_anisotropy: f32,
    /// TEXTURE_LOD_BIAS.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    lod_bias: f32,
    /// TEXTURE_MIN_LOD.
    #[arg(long, default_value_t = -1000.0, allow_hyphen_values = true)]
    min_lod: f32,
    /// TEXTURE_MAX_LOD.
    #[arg(long, default_value_t = 1000.0, allow_hyphen_values = true)]
    max_lod: f32,
    /// Turn off seamless cube-map filtering (each face then clamps with its own wrap modes).
    #[arg(long)]
    no_seamless: bool,
    /// Coordinates file: little-endian f32 records of (s, t, ds/dx, dt/dx, ds/dy, dt/dy),
    /// or for --cube and --layout (x, y, z, dx/dx, dy/dx, dz/dx, dx/dy, dy/dy, dz/dy).
    #[arg(long)]
    coords: PathBuf,
}

/// `textura sample`.
#[derive(Args, Debug)]
pub struct SampleArgs {
    #[command(flatten)]
    tex: TextureArgs,
    /// Output: four little-endian f32 (RGBA in [0, 1]) per record.
    #[arg(long)]
    out: PathBuf,
    /// Print, for each record, what the sampler did (rho, lambda, levels, texels, weights).
    #[arg(long)]
    explain: bool,
}

/// `textura bench sample`.
#[derive(Args, Debug)]
pub struct BenchSampleArgs {
    #[command(flatten)]
    tex: TextureArgs,
    /// Worker threads, 1 to 256 (default: all cores).
    #[arg(long, value_parser = crate::threads())]
    threads: Option<u16>,
    /// Timed repetitions, 1 to 100000 (the median is reported).
    #[arg(long, default_value_t = 7, value_parser = crate::count())]
    reps: u32,
    /// What each result is stored as: `rgba8` (GL's unorm conversion, what a colour buffer
    /// or `cv2.remap` of an RGBA8 texture stores) or `f32` (four floats, as `sample` writes).
    #[arg(long, default_value = "rgba8", value_parser = ["rgba8", "f32"])]
    output: String,
    /// Sample every record as its own footprint (`sample_many`). By default consecutive
    /// records whose derivatives are bit-for-bit equal are sampled as one run that shares
    /// them (`sample_grad`, the same results): an affine map's records are one run.
    #[arg(long)]
    per_record: bool,
}

/// Consecutive 2D records that share their four derivatives: `st[start..]` until the next run.
struct Run {
    start: usize,
    d_dx: Vec2,
    d_dy: Vec2,
}

/// The `(s, t)` of every record and the runs of equal derivatives (compared bit for bit).
fn runs(recs: &[f32]) -> (Vec<Vec2>, Vec<Run>) {
    let mut st = Vec::with_capacity(recs.len() / 6);
    let mut runs: Vec<Run> = Vec::new();
    let mut last = [u32::MAX; 4];
    for (k, r) in recs.chunks_exact(6).enumerate() {
        st.push(Vec2::new(r[0], r[1]));
        let d = [r[2], r[3], r[4], r[5]].map(f32::to_bits);
        if k == 0 || d != last {
            runs.push(Run {
                start: k,
                d_dx: Vec2::new(r[2], r[3]),
                d_dy: Vec2::new(r[4], r[5]),
            });
            last = d;
        }
    }
    (st, runs)
}

/// Samples records `[a, a + out.len())` run by run into `out`.
fn sample_runs<O>(
    st: &[Vec2],
    runs: &[Run],
    a: usize,
    out: &mut [O],
    grad: impl Fn(&[Vec2], Vec2, Vec2, &mut [O]),
) {
    let b = a + out.len();
    // The run containing `a`, then every run that starts before `b`.
    let first = runs.partition_point(|r| r.start <= a).saturating_sub(1);
    for (i, r) in runs.iter().enumerate().skip(first) {
        if r.start >= b {
            break;
        }
        let end = runs.get(i + 1).map_or(st.len(), |n| n.start).min(b);
        let start = r.start.max(a);
        grad(
            &st[start..end],
            r.d_dx,
            r.d_dy,
            &mut out[start - a..end - a],
        );
    }
}

fn parse_wrap(s: &str) -> Result<Wrap, String> {
    crate::named(s)
}
fn parse_min(s: &str) -> Result<MinFilter, String> {
    crate::named(s)
}
fn parse_mag(s: &str) -> Result<MagFilter, String> {
    crate::named(s)
}
pub(crate) fn parse_color(s: &str) -> Result<Vec4, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>().map_err(|e| format!("'{x}': {e}")))
        .collect::<Result<_, _>>()?;
    match v.as_slice() {
        [r, g, b, a] => Ok(Vec4::new(*r, *g, *b, *a)),
        _ => Err(format!("expected R,G,B,A (four numbers), got {}", v.len())),
    }
}

impl TextureArgs {
    fn state(&self) -> SamplerState {
        let (ws, wt) = self
            .layout
            .map_or((Wrap::Repeat, Wrap::Repeat), Layout::wrap);
        SamplerState {
            wrap_s: self.wrap_s.unwrap_or(ws),
            wrap_t: self.wrap_t.unwrap_or(wt),
            min_filter: self.min_filter,
            mag_filter: self.mag_filter,
            border_color: self.border_color,
            max_anisotropy: self.max_anisotropy,
            lod_bias: self.lod_bias,
            min_lod: self.min_lod,
            max_lod: self.max_lod,
            cube_seamless: !self.no_seamless,
            ..SamplerState::default()
        }
    }

    fn load(&self) -> Result<Texture> {
        let source = match (&self.texture, &self.levels, &self.cube) {
            (Some(p), _, _) => Source::Image(p.clone()),
            (_, Some(l), _) => Source::Levels(l.clone()),
            (_, _, Some(c)) => {
                let faces: [PathBuf; 6] = c.clone().try_into().map_err(|v: Vec<_>| {
                    anyhow::anyhow!(
                        "--cube needs six files (+X,-X,+Y,-Y,+Z,-Z), got {}",
                        v.len()
                    )
                })?;
                Source::Cube(faces)
            }
            _ => bail!("give the texture with --texture, --levels or --cube"),
        };
        let generate = self.levels.is_none() && self.min_filter.uses_mipmaps();
        Ok(load_texture(
            &source,
            &LoadOptions {
                srgb: self.srgb,
                ..LoadOptions::default()
            },
            generate,
        )?)
    }

    /// Binds the sampler state to `tex`, warning on stderr if GL would call it incomplete.
    fn bind<'t>(&self, tex: &'t Texture) -> Result<textura::sampler::BoundTexture<'t>> {
        let bound = self.state().bind(tex)?;
        if let Some(i) = bound.incomplete() {
            eprintln!("warning: {i}");
        }
        Ok(bound)
    }

    fn record_len(&self) -> usize {
        if self.cube.is_some() || self.layout.is_some() {
            9
        } else {
            6
        }
    }
}

/// Reads little-endian f32 records of `n` numbers.
fn read_records(path: &Path, n: usize) -> Result<Vec<f32>> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("{}: cannot read coordinates", path.display()))?;
    if bytes.len() % (4 * n) != 0 {
        bail!(
            "{}: {} bytes is not a whole number of {n}-float records ({} bytes each)",
            path.display(),
            bytes.len(),
            4 * n
        );
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}

fn footprints(v: &[f32]) -> Vec<Footprint> {
    v.chunks_exact(6)
        .map(|r| Footprint::new(r[0], r[1], r[2], r[3], r[4], r[5]))
        .collect()
}

fn v3(r: &[f32]) -> Vec3 {
    Vec3::new(r[0], r[1], r[2])
}

/// `textura sample`.
pub fn run(a: &SampleArgs) -> Result<()> {
    let inputs = a
        .tex
        .texture
        .iter()
        .chain(a.tex.cube.iter().flatten())
        .chain([&a.tex.coords]);
    crate::not_an_input(&a.out, inputs.map(|p| p.as_path()))?;
    let tex = a.tex.load()?;
    let bound = a.tex.bind(&tex)?;
    let n = a.tex.record_len();
    let recs = read_records(&a.tex.coords, n)?;
    let mut out = Vec::with_capacity(recs.len() / n * 16);
    for (k, r) in recs.chunks_exact(n).enumerate() {
        let (c, e) = if let Some(layout) = a.tex.layout {
            // The direction through the layout's formula, as a scene's unit looks it up.
            let d = V3::with_derivatives(v3(&r[0..3]), v3(&r[3..6]), v3(&r[6..9]));
            let f = layout.footprint(d).unwrap_or_default();
            let fp = Footprint::new(f[0], f[1], f[2], f[3], f[4], f[5]);
            (
                bound.sample(&fp, 0.0),
                a.explain.then(|| bound.explain(&fp, 0.0)),
            )
        } else if n == 9 {
            let (d, dx, dy) = (v3(&r[0..3]), v3(&r[3..6]), v3(&r[6..9]));
            (
                bound.sample_cube(d, dx, dy, 0.0),
                a.explain.then(|| bound.explain_cube(d, dx, dy, 0.0)),
            )
        } else {
            let fp = Footprint::new(r[0], r[1], r[2], r[3], r[4], r[5]);
            (
                bound.sample(&fp, 0.0),
                a.explain.then(|| bound.explain(&fp, 0.0)),
            )
        };
        if let Some(e) = e {
            println!("record {k}: {r:?}");
            if let Some(layout) = a.tex.layout {
                // The 2D lookup the direction became, as a unit with this layout makes it.
                let d = V3::with_derivatives(v3(&r[0..3]), v3(&r[3..6]), v3(&r[6..9]));
                let f = layout.footprint(d).unwrap_or_default();
                println!(
                    "  {} layout: (s, t) = ({}, {}), d/dx = ({}, {}), d/dy = ({}, {})",
                    textura::Named::name(layout),
                    f[0],
                    f[1],
                    f[2],
                    f[3],
                    f[4],
                    f[5]
                );
            }
            println!("{e}");
        }
        for ch in c.to_array() {
            out.extend_from_slice(&ch.to_le_bytes());
        }
    }
    textura::texture::io::write_atomically(&a.out, |w| w.write_all(&out))?;
    Ok(())
}

/// `textura bench sample`.
pub fn bench(a: &BenchSampleArgs) -> Result<()> {
    use rayon::prelude::*;
    let tex = a.tex.load()?;
    let bound = a.tex.bind(&tex)?;
    let mut n = a.tex.record_len();
    let mut recs = read_records(&a.tex.coords, n)?;
    if let Some(layout) = a.tex.layout {
        // Directions become the 2D footprints of the layout (before timing, like cv2's maps).
        recs = recs
            .chunks_exact(9)
            .flat_map(|r| {
                let d = V3::with_derivatives(v3(&r[0..3]), v3(&r[3..6]), v3(&r[6..9]));
                layout.footprint(d).unwrap_or_default()
            })
            .collect();
        n = 6;
    }
    let count = recs.len() / n;
    if count == 0 {
        bail!("{}: no records", a.tex.coords.display());
    }
    let pool = crate::render::pool(a.threads)?;
    let threads = pool.current_num_threads();
    // The inputs in the form each path reads (built before timing, like cv2's maps).
    let planar = n == 6;
    let fps = if planar && a.per_record {
        footprints(&recs)
    } else {
        Vec::new()
    };
    let (st, run_list) = if planar && !a.per_record {
        runs(&recs)
    } else {
        (Vec::new(), Vec::new())
    };
    let rgba8 = a.output == "rgba8";
    let mut out = vec![Vec4::ZERO; if rgba8 { 0 } else { count }];
    let mut out8 = vec![[0u8; 4]; if rgba8 { count } else { 0 }];
    const CHUNK: usize = 16384;
    let put8 = |o: &mut [[u8; 4]], c: &[Vec4]| {
        o.iter_mut()
            .zip(c)
            .for_each(|(o, c)| *o = textura::texture::image::to_unorm8x4(*c))
    };
    let mut run_once = || {
        pool.install(|| match (planar, a.per_record, rgba8) {
            (true, false, false) => out.par_chunks_mut(CHUNK).enumerate().for_each(|(k, o)| {
                sample_runs(&st, &run_list, k * CHUNK, o, |s, dx, dy, o| {
                    bound.sample_grad(s, dx, dy, 0.0, o)
                })
            }),
            (true, false, true) => out8.par_chunks_mut(CHUNK).enumerate().for_each(|(k, o)| {
                sample_runs(&st, &run_list, k * CHUNK, o, |s, dx, dy, o| {
                    bound.sample_grad_rgba8(s, dx, dy, 0.0, o)
                })
            }),
            (true, true, false) => out
                .par_chunks_mut(CHUNK)
                .zip(fps.par_chunks(CHUNK))
                .for_each(|(o, f)| bound.sample_many(f, 0.0, o)),
            (true, true, true) => out8
                .par_chunks_mut(CHUNK)
                .zip(fps.par_chunks(CHUNK))
                .for_each(|(o, f)| {
                    let mut tmp = [Vec4::ZERO; 256];
                    for (o, f) in o.chunks_mut(256).zip(f.chunks(256)) {
                        bound.sample_many(f, 0.0, &mut tmp[..f.len()]);
                        put8(o, &tmp[..f.len()]);
                    }
                }),
            (false, _, _) => {
                let cube =
                    |r: &[f32]| bound.sample_cube(v3(&r[0..3]), v3(&r[3..6]), v3(&r[6..9]), 0.0);
                if rgba8 {
                    out8.par_chunks_mut(CHUNK)
                        .zip(recs.par_chunks(CHUNK * 9))
                        .for_each(|(o, r)| {
                            for (o, r) in o.iter_mut().zip(r.chunks_exact(9)) {
                                *o = textura::texture::image::to_unorm8x4(cube(r));
                            }
                        })
                } else {
                    out.par_chunks_mut(CHUNK)
                        .zip(recs.par_chunks(CHUNK * 9))
                        .for_each(|(o, r)| {
                            for (o, r) in o.iter_mut().zip(r.chunks_exact(9)) {
                                *o = cube(r);
                            }
                        })
                }
            }
        })
    };
    run_once(); // warm-up
    let mut times = Vec::with_capacity(a.reps as usize);
    for _ in 0..a.reps {
        let t0 = Instant::now();
        run_once();
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let checksum: f64 = if rgba8 {
        out8.iter()
            .map(|c| (c[0] as u32 + c[3] as u32) as f64 / 255.0)
            .sum()
    } else {
        out.iter().map(|c| c.x as f64 + c.w as f64).sum()
    };
    let how = match (planar, a.per_record) {
        (true, false) => format!("{} runs of shared derivatives", run_list.len()),
        (true, true) => "one footprint per record".to_string(),
        (false, _) => "cube directions".to_string(),
    };
    println!(
        "samples: {count} ({how}, output {})  threads: {threads}  median: {:.3} ms  checksum: {checksum:.3}  paths: {}",
        a.output,
        median * 1e3,
        textura::cpu::describe()
    );
    println!("{:.1} Msamples/s", count as f64 / median / 1e6);
    Ok(())
}
