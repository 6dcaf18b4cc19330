//! Cube-map faces and face selection (GL 4.6 section 8.13, Table 8.27).

use glam::{Vec2, Vec3};

/// A cube-map face, in GL's order (TEXTURE_CUBE_MAP_POSITIVE_X + index).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CubeFace {
    /// +X
    PositiveX,
    /// -X
    NegativeX,
    /// +Y
    PositiveY,
    /// -Y
    NegativeY,
    /// +Z
    PositiveZ,
    /// -Z
    NegativeZ,
}

/// A direction resolved to a face: the face, its `(s, t)` in [0, 1], and the pieces of
/// Table 8.27 (`s_c`, `t_c`, `m_a`) needed to differentiate `(s, t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceCoord {
    /// The selected face.
    pub face: CubeFace,
    /// `(s, t) = ((s_c/|m_a| + 1)/2, (t_c/|m_a| + 1)/2)`.
    pub st: Vec2,
    /// `(s_c, t_c)` before the division.
    pub sc_tc: Vec2,
    /// `m_a`, the major-axis component (signed).
    pub ma: f32,
}

impl CubeFace {
    /// The six faces in GL's order.
    pub const ALL: [CubeFace; 6] = [
        CubeFace::PositiveX,
        CubeFace::NegativeX,
        CubeFace::PositiveY,
        CubeFace::NegativeY,
        CubeFace::PositiveZ,
        CubeFace::NegativeZ,
    ];

    /// The face's index in GL's order (0..6).
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short name (`+x`).
    #[must_use]
    pub fn name(self) -> &'static str {
        ["+x", "-x", "+y", "-y", "+z", "-z"][self as usize]
    }

    /// Table 8.27 for this face: `(s_c, t_c, m_a)` of direction `r`.
    #[inline]
    #[must_use]
    pub fn project(self, r: Vec3) -> (f32, f32, f32) {
        match self {
            CubeFace::PositiveX => (-r.z, -r.y, r.x),
            CubeFace::NegativeX => (r.z, -r.y, r.x),
            CubeFace::PositiveY => (r.x, r.z, r.y),
            CubeFace::NegativeY => (r.x, -r.z, r.y),
            CubeFace::PositiveZ => (r.x, -r.y, r.z),
            CubeFace::NegativeZ => (-r.x, -r.y, r.z),
        }
    }

    /// The inverse of [`CubeFace::project`] for a point on the face's plane at distance 1:
    /// the direction whose `(s_c, t_c)` are the given values with `|m_a| = 1`.
    #[must_use]
    pub fn direction(self, sc: f32, tc: f32) -> Vec3 {
        match self {
            CubeFace::PositiveX => Vec3::new(1.0, -tc, -sc),
            CubeFace::NegativeX => Vec3::new(-1.0, -tc, sc),
            CubeFace::PositiveY => Vec3::new(sc, 1.0, tc),
            CubeFace::NegativeY => Vec3::new(sc, -1.0, -tc),
            CubeFace::PositiveZ => Vec3::new(sc, -tc, 1.0),
            CubeFace::NegativeZ => Vec3::new(-sc, -tc, -1.0),
        }
    }

    /// The face whose axis is the largest-magnitude component of `r`. Ties go to x, then y
    /// (the spec lets the implementation choose any deterministic rule).
    #[inline]
    #[must_use]
    pub fn major(r: Vec3) -> CubeFace {
        let a = r.abs();
        if a.x >= a.y && a.x >= a.z {
            if r.x >= 0.0 {
                CubeFace::PositiveX
            } else {
                CubeFace::NegativeX
            }
        } else if a.y >= a.z {
            if r.y >= 0.0 {
                CubeFace::PositiveY
            } else {
                CubeFace::NegativeY
            }
        } else if r.z >= 0.0 {
            CubeFace::PositiveZ
        } else {
            CubeFace::NegativeZ
        }
    }
}

/// Selects the face for direction `r` and computes its `(s, t)` (section 8.13).
/// A zero or non-finite direction selects +X at its centre.
#[inline]
#[must_use]
pub fn select(r: Vec3) -> FaceCoord {
    let r = if r.is_finite() && r != Vec3::ZERO {
        r
    } else {
        Vec3::X
    };
    let face = CubeFace::major(r);
    let (sc, tc, ma) = face.project(r);
    let inv = 1.0 / ma.abs();
    FaceCoord {
        face,
        st: Vec2::new(0.5 * (sc * inv + 1.0), 0.5 * (tc * inv + 1.0)),
        sc_tc: Vec2::new(sc, tc),
        ma,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_8_27() {
        // Each axis direction lands in the middle of its face.
        for (i, d) in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]
            .into_iter()
            .enumerate()
        {
            let fc = select(d);
            assert_eq!(fc.face, CubeFace::ALL[i]);
            assert_eq!(fc.st, Vec2::splat(0.5));
        }
        // +X face: s_c = -r_z, t_c = -r_y. Direction (1, 0.5, 0.5) -> s = 0.25, t = 0.25.
        let fc = select(Vec3::new(1.0, 0.5, 0.5));
        assert_eq!(
            (fc.face, fc.st),
            (CubeFace::PositiveX, Vec2::new(0.25, 0.25))
        );
        // -Y face: s_c = r_x, t_c = -r_z.
        let fc = select(Vec3::new(0.5, -1.0, 0.5));
        assert_eq!(
            (fc.face, fc.st),
            (CubeFace::NegativeY, Vec2::new(0.75, 0.25))
        );
        // -Z face: s_c = -r_x, t_c = -r_y.
        let fc = select(Vec3::new(0.5, 0.5, -1.0));
        assert_eq!(
            (fc.face, fc.st),
            (CubeFace::NegativeZ, Vec2::new(0.25, 0.25))
        );
    }

    #[test]
    fn direction_inverts_project() {
        for f in CubeFace::ALL {
            let d = f.direction(0.3, -0.7);
            let (sc, tc, ma) = f.project(d);
            assert_eq!((sc, tc, ma.abs()), (0.3, -0.7, 1.0));
            assert_eq!(CubeFace::major(d), f);
        }
    }
}
