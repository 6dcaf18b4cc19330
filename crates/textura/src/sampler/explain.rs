//! `explain`: what the sampler did for one lookup, for students and bug reports.

use std::fmt;

use glam::{Vec3, Vec4};

use super::bound::{cube_footprint, BoundTexture, Observer, INCOMPLETE_COLOR};
use super::filter::{self, Filtered, Trace};
use super::{Footprint, MagFilter};
use crate::texture::{CubeFace, Image, Target};

/// One texel read by a lookup.
#[derive(Clone, Debug, PartialEq)]
pub struct TexelUse {
    /// The cube face it came from, if it is not the face being filtered (seamless filtering).
    pub face: Option<usize>,
    /// Wrapped column (`-1` or `width` mean the border).
    pub i: i32,
    /// Wrapped row.
    pub j: i32,
    /// Its filter weight within its level.
    pub weight: f32,
    /// Whether it was the border colour.
    pub border: bool,
}

/// One level read by a lookup.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelUse {
    /// The face (0 for 2D).
    pub face: usize,
    /// The level number.
    pub level: u32,
    /// Its weight in the mipmap blend.
    pub weight: f32,
    /// Whether this was magnification (the mag filter on the base level).
    pub magnified: bool,
    /// The texels read, with their weights.
    pub texels: Vec<TexelUse>,
}

/// The record of one lookup: scale factor, level of detail, levels and texels, result.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Explanation {
    /// Remarks (incompleteness, cube face selection).
    pub notes: Vec<String>,
    /// The scale factor rho (eq. 8.12; rho_max with anisotropy).
    pub rho: Option<f32>,
    /// lambda after bias and clamps (eqs. 8.9, 8.10).
    pub lambda: Option<f32>,
    /// Anisotropic probes (1 without anisotropy).
    pub probes: u32,
    /// Levels read, in order (repeated per probe).
    pub levels: Vec<LevelUse>,
    /// The sampled colour.
    pub color: Vec4,
}

#[derive(Default)]
pub(crate) struct Recorder {
    e: Explanation,
}

impl Recorder {
    pub(crate) fn note(&mut self, s: String) {
        self.e.notes.push(s);
    }
    pub(crate) fn finish(mut self, color: Vec4) -> Explanation {
        self.e.color = color;
        self.e
    }
}

impl Trace for Recorder {
    fn texel(&mut self, face: Option<usize>, i: i32, j: i32, weight: f32, border: bool) {
        if let Some(l) = self.e.levels.last_mut() {
            l.texels.push(TexelUse {
                face,
                i,
                j,
                weight,
                border,
            });
        }
    }
}

impl Observer for Recorder {
    fn lod(&mut self, rho: f32, lambda: f32, probes: u32) {
        self.e.rho = Some(rho);
        self.e.lambda = Some(lambda);
        self.e.probes = probes;
    }
    fn level(&mut self, face: usize, level: u32, weight: f32, magnified: bool) {
        self.e.levels.push(LevelUse {
            face,
            level,
            weight,
            magnified,
            texels: Vec::new(),
        });
    }
    fn filter2d(
        &mut self,
        b: &BoundTexture<'_>,
        f: MagFilter,
        img: &Image,
        s: f32,
        t: f32,
    ) -> Filtered {
        filter::traced(f, b.wrap.0, b.wrap.1, img, s, t, b.border, self)
    }
}

impl BoundTexture<'_> {
    /// What [`BoundTexture::sample`] does at `fp`, step by step.
    #[must_use]
    pub fn explain(&self, fp: &Footprint, unit_bias: f32) -> Explanation {
        let mut rec = Recorder::default();
        let color = match (self.incomplete(), self.texture().target()) {
            (Some(i), _) => {
                rec.note(i.to_string());
                INCOMPLETE_COLOR
            }
            (None, Target::CubeMap) => {
                rec.note("a cube map is sampled with a direction (--cube)".into());
                INCOMPLETE_COLOR
            }
            (None, _) => match self.texture().tiling() {
                Some(t) => super::tiling::explain(self, t, fp, unit_bias, &mut rec),
                None => {
                    let fp = self.planar(fp);
                    self.lookup(0, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut rec)
                }
            },
        };
        rec.finish(color)
    }

    /// What [`BoundTexture::sample_cube`] does, step by step.
    #[must_use]
    pub fn explain_cube(&self, r: Vec3, dr_dx: Vec3, dr_dy: Vec3, unit_bias: f32) -> Explanation {
        let mut rec = Recorder::default();
        let color = if let Some(i) = self.incomplete() {
            rec.note(i.to_string());
            INCOMPLETE_COLOR
        } else if self.texture().target() != Target::CubeMap {
            rec.note("not a cube map".into());
            INCOMPLETE_COLOR
        } else {
            let (face, fp) = cube_footprint(r, dr_dx, dr_dy);
            rec.note(format!(
                "direction ({}, {}, {}) selects face {} at (s, t) = ({}, {})",
                r.x,
                r.y,
                r.z,
                CubeFace::ALL[face].name(),
                fp.st.x,
                fp.st.y
            ));
            self.lookup(face, fp.st, fp.d_dx, fp.d_dy, unit_bias, &mut rec)
        };
        rec.finish(color)
    }
}

impl fmt::Display for Explanation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        if let (Some(rho), Some(lambda)) = (self.rho, self.lambda) {
            let kind = if lambda <= 0.0 {
                "magnification (lambda <= 0, section 8.15)"
            } else {
                "minification (lambda > 0)"
            };
            writeln!(f, "  rho = {rho}  lambda = {lambda}  -> {kind}")?;
            if self.probes > 1 {
                writeln!(
                    f,
                    "  anisotropic: {} probes along the major axis, lambda from rho_max / N",
                    self.probes
                )?;
            }
        }
        for l in &self.levels {
            let face = if l.face > 0 || l.texels.iter().any(|t| t.face.is_some()) {
                format!(" face {}", CubeFace::ALL[l.face].name())
            } else {
                String::new()
            };
            writeln!(
                f,
                "  level {}{face} weight {}{}",
                l.level,
                l.weight,
                if l.magnified { " (mag filter)" } else { "" }
            )?;
            for t in &l.texels {
                let from = t
                    .face
                    .map(|g| format!(" on face {}", CubeFace::ALL[g].name()))
                    .unwrap_or_default();
                let what = if t.border { " = border colour" } else { "" };
                writeln!(
                    f,
                    "    texel ({}, {}){from} weight {}{what}",
                    t.i, t.j, t.weight
                )?;
            }
        }
        writeln!(
            f,
            "  result = ({}, {}, {}, {})",
            self.color.x, self.color.y, self.color.z, self.color.w
        )
    }
}
