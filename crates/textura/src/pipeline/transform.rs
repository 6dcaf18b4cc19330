//! The matrices GL users know: gluPerspective, glFrustum, glOrtho, gluLookAt, and the
//! viewport and depth-range transforms (GL 4.6 compatibility sections 12.1.1, 13.8.1).
//!
//! Matrices are column-major `glam::Mat4`, named destination-from-source in the code that
//! uses them (`clip_from_eye`, `eye_from_object`), so products read right to left.

use glam::{Mat4, Vec3, Vec4};

/// gluPerspective(fovy, aspect, near, far): `fovy` in degrees.
#[must_use]
pub fn perspective(fovy_degrees: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (fovy_degrees.to_radians() * 0.5).tan();
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (far + near) / (near - far), -1.0),
        Vec4::new(0.0, 0.0, 2.0 * far * near / (near - far), 0.0),
    )
}

/// glFrustum(left, right, bottom, top, near, far).
#[must_use]
pub fn frustum(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4 {
    Mat4::from_cols(
        Vec4::new(2.0 * n / (r - l), 0.0, 0.0, 0.0),
        Vec4::new(0.0, 2.0 * n / (t - b), 0.0, 0.0),
        Vec4::new(
            (r + l) / (r - l),
            (t + b) / (t - b),
            -(f + n) / (f - n),
            -1.0,
        ),
        Vec4::new(0.0, 0.0, -2.0 * f * n / (f - n), 0.0),
    )
}

/// glOrtho(left, right, bottom, top, near, far).
#[must_use]
pub fn ortho(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4 {
    Mat4::from_cols(
        Vec4::new(2.0 / (r - l), 0.0, 0.0, 0.0),
        Vec4::new(0.0, 2.0 / (t - b), 0.0, 0.0),
        Vec4::new(0.0, 0.0, -2.0 / (f - n), 0.0),
        Vec4::new(
            -(r + l) / (r - l),
            -(t + b) / (t - b),
            -(f + n) / (f - n),
            1.0,
        ),
    )
}

/// gluLookAt(eye, center, up): the view matrix (eye from world).
#[must_use]
pub fn look_at(eye: Vec3, center: Vec3, up: Vec3) -> Mat4 {
    let f = (center - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// glViewport(x, y, width, height) with glDepthRange(near, far): window from NDC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// Lower-left corner x, in pixels.
    pub x: f32,
    /// Lower-left corner y, in pixels.
    pub y: f32,
    /// Width in pixels.
    pub width: f32,
    /// Height in pixels.
    pub height: f32,
    /// glDepthRange near (default 0).
    pub depth_near: f32,
    /// glDepthRange far (default 1).
    pub depth_far: f32,
}

impl Viewport {
    /// The full `width x height` window with depth range [0, 1].
    #[must_use]
    pub fn full(width: u32, height: u32) -> Self {
        Viewport {
            x: 0.0,
            y: 0.0,
            width: width as f32,
            height: height as f32,
            depth_near: 0.0,
            depth_far: 1.0,
        }
    }

    /// Section 13.8.1: `x_w = (p_x/2)·x_d + o_x`, ..., `z_w = ((f-n)/2)·z_d + (n+f)/2`.
    #[must_use]
    pub fn to_window(&self, ndc: Vec3) -> Vec3 {
        Vec3::new(
            self.width * 0.5 * ndc.x + self.x + self.width * 0.5,
            self.height * 0.5 * ndc.y + self.y + self.height * 0.5,
            (self.depth_far - self.depth_near) * 0.5 * ndc.z
                + (self.depth_near + self.depth_far) * 0.5,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Mat4, b: Mat4) {
        for (x, y) in a.to_cols_array().iter().zip(b.to_cols_array()) {
            assert!((x - y).abs() < 1e-5, "{a} vs {b}");
        }
    }

    #[test]
    fn perspective_is_a_symmetric_frustum() {
        let (n, f) = (0.5, 80.0);
        let t = n * (30.0f32).to_radians().tan();
        close(
            perspective(60.0, 1.5, n, f),
            frustum(-1.5 * t, 1.5 * t, -t, t, n, f),
        );
        // Near plane maps to z_ndc = -1, far to +1.
        let p = perspective(60.0, 1.0, n, f);
        let near = p * Vec4::new(0.0, 0.0, -n, 1.0);
        let far = p * Vec4::new(0.0, 0.0, -f, 1.0);
        assert!((near.z / near.w + 1.0).abs() < 1e-6 && (far.z / far.w - 1.0).abs() < 1e-5);
    }

    #[test]
    fn look_at_puts_the_eye_at_the_origin_looking_down_minus_z() {
        let v = look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 2.0, -7.0), Vec3::Y);
        assert!((v * Vec4::new(1.0, 2.0, 3.0, 1.0) - Vec4::W).length() < 1e-6);
        let c = v * Vec4::new(1.0, 2.0, -7.0, 1.0);
        assert!((c - Vec4::new(0.0, 0.0, -10.0, 1.0)).length() < 1e-5);
        close(
            v,
            Mat4::look_at_rh(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 2.0, -7.0), Vec3::Y),
        );
    }

    #[test]
    fn ortho_and_viewport() {
        let o = ortho(0.0, 4.0, 0.0, 2.0, -1.0, 1.0);
        let p = o * Vec4::new(4.0, 2.0, 0.0, 1.0);
        assert!((p - Vec4::new(1.0, 1.0, 0.0, 1.0)).length() < 1e-6);
        let vp = Viewport::full(100, 50);
        assert_eq!(
            vp.to_window(Vec3::new(-1.0, -1.0, -1.0)),
            Vec3::new(0.0, 0.0, 0.0)
        );
        assert_eq!(
            vp.to_window(Vec3::new(1.0, 1.0, 1.0)),
            Vec3::new(100.0, 50.0, 1.0)
        );
    }
}
