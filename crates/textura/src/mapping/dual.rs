//! Numbers that carry their derivatives (forward-mode automatic differentiation): a mapping
//! evaluated on [`Dual`]s gives `(s, t)` and their exact derivatives along two directions
//! (the screen's x and y) by the chain rule, with no finite differences across a seam.

use std::ops::{Add, Div, Mul, Neg, Sub};

use glam::Vec3;

/// A scalar the mappings compute with: `f32`, or a [`Dual`].
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant (no derivatives).
    fn from_f32(v: f32) -> Self;
    /// The value (for decisions: which face, which root).
    fn value(self) -> f32;
    /// √x.
    fn sqrt(self) -> Self;
    /// acos(x), x in [-1, 1].
    fn acos(self) -> Self;
    /// atan2(y, x).
    fn atan2(y: Self, x: Self) -> Self;
    /// |x|.
    fn abs_r(self) -> Self;
}

impl Real for f32 {
    #[inline]
    fn from_f32(v: f32) -> Self {
        v
    }
    #[inline]
    fn value(self) -> f32 {
        self
    }
    #[inline]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline]
    fn acos(self) -> Self {
        f32::acos(self)
    }
    #[inline]
    fn atan2(y: Self, x: Self) -> Self {
        f32::atan2(y, x)
    }
    #[inline]
    fn abs_r(self) -> Self {
        self.abs()
    }
}

/// A value `v` with its derivatives `dx`, `dy` along two directions.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Dual {
    /// The value.
    pub v: f32,
    /// d/dx.
    pub dx: f32,
    /// d/dy.
    pub dy: f32,
}

impl Dual {
    /// `v` with derivatives `dx`, `dy`.
    #[must_use]
    #[inline]
    pub fn new(v: f32, dx: f32, dy: f32) -> Self {
        Dual { v, dx, dy }
    }

    /// `f(v)` with derivative `f'(v)` (the chain rule).
    #[inline]
    fn chain(self, f: f32, df: f32) -> Self {
        Dual::new(f, self.dx * df, self.dy * df)
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline]
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.dx + o.dx, self.dy + o.dy)
    }
}

impl Sub for Dual {
    type Output = Dual;
    #[inline]
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.dx - o.dx, self.dy - o.dy)
    }
}

impl Mul for Dual {
    type Output = Dual;
    #[inline]
    fn mul(self, o: Dual) -> Dual {
        Dual::new(
            self.v * o.v,
            self.dx * o.v + self.v * o.dx,
            self.dy * o.v + self.v * o.dy,
        )
    }
}

impl Div for Dual {
    type Output = Dual;
    #[inline]
    fn div(self, o: Dual) -> Dual {
        let inv = 1.0 / o.v;
        let q = self.v * inv;
        Dual::new(q, (self.dx - q * o.dx) * inv, (self.dy - q * o.dy) * inv)
    }
}

impl Neg for Dual {
    type Output = Dual;
    #[inline]
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.dx, -self.dy)
    }
}

impl Real for Dual {
    #[inline]
    fn from_f32(v: f32) -> Self {
        Dual::new(v, 0.0, 0.0)
    }
    #[inline]
    fn value(self) -> f32 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        // At 0 the derivative is infinite; the mappings only take roots of positive values
        // that they have checked, so 0 gives a zero slope rather than a NaN.
        self.chain(r, if r > 0.0 { 0.5 / r } else { 0.0 })
    }
    #[inline]
    fn acos(self) -> Self {
        let d = (1.0 - self.v * self.v).max(0.0).sqrt();
        self.chain(self.v.acos(), if d > 0.0 { -1.0 / d } else { 0.0 })
    }
    #[inline]
    fn atan2(y: Self, x: Self) -> Self {
        // d atan2(y, x) = (x dy - y dx) / (x² + y²): smooth across the branch cut.
        let r2 = x.v * x.v + y.v * y.v;
        let k = if r2 > 0.0 { 1.0 / r2 } else { 0.0 };
        Dual::new(
            y.v.atan2(x.v),
            (x.v * y.dx - y.v * x.dx) * k,
            (x.v * y.dy - y.v * x.dy) * k,
        )
    }
    #[inline]
    fn abs_r(self) -> Self {
        if self.v < 0.0 {
            -self
        } else {
            self
        }
    }
}

/// A 3-vector of [`Real`]s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<R> {
    /// x.
    pub x: R,
    /// y.
    pub y: R,
    /// z.
    pub z: R,
}

impl<R: Real> V3<R> {
    /// A constant vector.
    #[must_use]
    #[inline]
    pub fn constant(v: Vec3) -> Self {
        V3 {
            x: R::from_f32(v.x),
            y: R::from_f32(v.y),
            z: R::from_f32(v.z),
        }
    }
    /// The values.
    #[must_use]
    #[inline]
    pub fn value(self) -> Vec3 {
        Vec3::new(self.x.value(), self.y.value(), self.z.value())
    }
    /// Component `i` (0: x, 1: y, 2: z).
    #[must_use]
    #[inline]
    pub fn get(self, i: usize) -> R {
        match i {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }
    /// `self + o`.
    #[must_use]
    #[inline]
    pub fn plus(self, o: Self) -> Self {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    /// `self - o`.
    #[must_use]
    #[inline]
    pub fn minus(self, o: Self) -> Self {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    /// `self * k`.
    #[must_use]
    #[inline]
    pub fn scale(self, k: R) -> Self {
        V3 {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }
    /// `self · o`.
    #[must_use]
    #[inline]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// `self · c` for a constant `c`.
    #[must_use]
    #[inline]
    pub fn dot_const(self, c: Vec3) -> R {
        self.x * R::from_f32(c.x) + self.y * R::from_f32(c.y) + self.z * R::from_f32(c.z)
    }
    /// `|self|`.
    #[must_use]
    #[inline]
    pub fn length(self) -> R {
        self.dot(self).sqrt()
    }
    /// `self / |self|` (the zero vector stays zero).
    #[must_use]
    #[inline]
    pub fn normalize(self) -> Self {
        let l = self.length();
        if l.value() > 0.0 {
            self.scale(R::from_f32(1.0) / l)
        } else {
            self
        }
    }
}

impl V3<Dual> {
    /// A point with its derivatives along x and y.
    #[must_use]
    #[inline]
    pub fn with_derivatives(p: Vec3, dx: Vec3, dy: Vec3) -> Self {
        V3 {
            x: Dual::new(p.x, dx.x, dy.x),
            y: Dual::new(p.y, dx.y, dy.y),
            z: Dual::new(p.z, dx.z, dy.z),
        }
    }
}

impl From<Vec3> for V3<f32> {
    #[inline]
    fn from(v: Vec3) -> Self {
        V3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}
