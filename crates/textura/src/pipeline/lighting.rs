//! GL's lighting equation (GL 4.6 compatibility section 12.2.1), evaluated in eye space.
//!
//! For each light `i`: `att_i * spot_i * (a_cm a_cli + (n·VP_i) d_cm d_cli + f_i (n·h_i)^s s_cm s_cli)`,
//! summed with the emission and `a_cm * a_cs` (the global ambient). With separate specular
//! colour the specular terms go to the secondary colour, which is added after texturing.

use glam::{Vec3, Vec4, Vec4Swizzles};

/// One light source (glLight). Defaults are GL's for lights other than light 0 (black
/// diffuse and specular); [`Light::white`] is GL's light 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position in eye space; `w = 0` makes the light directional (towards `xyz`).
    pub position: Vec4,
    /// Ambient intensity (default (0,0,0,1)).
    pub ambient: Vec4,
    /// Diffuse intensity.
    pub diffuse: Vec4,
    /// Specular intensity.
    pub specular: Vec4,
    /// Spot direction in eye space (default (0,0,-1)).
    pub spot_direction: Vec3,
    /// Spot exponent (default 0).
    pub spot_exponent: f32,
    /// Spot cutoff in degrees, 180 for none (default).
    pub spot_cutoff: f32,
    /// Constant attenuation k0 (default 1).
    pub constant_attenuation: f32,
    /// Linear attenuation k1 (default 0).
    pub linear_attenuation: f32,
    /// Quadratic attenuation k2 (default 0).
    pub quadratic_attenuation: f32,
}

impl Default for Light {
    fn default() -> Self {
        Light {
            position: Vec4::new(0.0, 0.0, 1.0, 0.0),
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            spot_direction: Vec3::new(0.0, 0.0, -1.0),
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            constant_attenuation: 1.0,
            linear_attenuation: 0.0,
            quadratic_attenuation: 0.0,
        }
    }
}

impl Light {
    /// From point `p` (in the light's space): the unit vector `VP` towards the light and the
    /// factor `att * spot` of section 12.2.1 (attenuation for positional lights, the spot
    /// cone and exponent), and the distance to the light (infinite for a directional one).
    #[must_use]
    #[inline]
    pub fn toward(&self, p: Vec3) -> (Vec3, f32, f32) {
        let (vp, att, dist) = if self.position.w != 0.0 {
            let d = self.position.xyz() / self.position.w - p;
            let dist = d.length();
            let att = 1.0
                / (self.constant_attenuation
                    + self.linear_attenuation * dist
                    + self.quadratic_attenuation * dist * dist);
            (d.normalize_or_zero(), att, dist)
        } else {
            (self.position.xyz().normalize_or_zero(), 1.0, f32::INFINITY)
        };
        let spot = if self.spot_cutoff == 180.0 {
            1.0
        } else {
            let c = (-vp).dot(self.spot_direction.normalize_or_zero());
            if c >= self.spot_cutoff.to_radians().cos() {
                c.max(0.0).powf(self.spot_exponent)
            } else {
                0.0
            }
        };
        (vp, att * spot, dist)
    }

    /// GL's light 0: white diffuse and specular, directional along +z.
    #[must_use]
    pub fn white() -> Self {
        Light {
            diffuse: Vec4::ONE,
            specular: Vec4::ONE,
            ..Light::default()
        }
    }
}

/// A material (glMaterial), defaults per GL.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// a_cm (default (0.2, 0.2, 0.2, 1)).
    pub ambient: Vec4,
    /// d_cm (default (0.8, 0.8, 0.8, 1)); its alpha is the lit colour's alpha.
    pub diffuse: Vec4,
    /// s_cm (default (0,0,0,1)).
    pub specular: Vec4,
    /// e_cm (default (0,0,0,1)).
    pub emission: Vec4,
    /// s_rm (default 0).
    pub shininess: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: 0.0,
        }
    }
}

/// The light model and the lights (glLightModel, glLight).
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// LIGHT_MODEL_AMBIENT a_cs (default (0.2, 0.2, 0.2, 1)).
    pub global_ambient: Vec4,
    /// LIGHT_MODEL_LOCAL_VIEWER (default false: the eye is at (0,0,inf)).
    pub local_viewer: bool,
    /// LIGHT_MODEL_COLOR_CONTROL = SEPARATE_SPECULAR_COLOR (default false).
    pub separate_specular: bool,
    /// LIGHT_MODEL_TWO_SIDE (default false). When set, back-facing polygons are lit with the
    /// back material and the normal reversed (section 12.2.1: the back colour uses `-n`);
    /// when clear, every polygon takes the front colour, as GL does.
    pub two_side: bool,
    /// The enabled lights, positions in eye space.
    pub lights: Vec<Light>,
}

impl Default for Lighting {
    fn default() -> Self {
        Lighting {
            global_ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            local_viewer: false,
            separate_specular: false,
            two_side: false,
            lights: Vec::new(),
        }
    }
}

/// The primary and secondary colour of a lit point (section 12.2.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LitColor {
    /// c_pri (clamped to [0, 1]).
    pub primary: Vec4,
    /// c_sec: the specular sum with separate specular colour, else zero.
    pub secondary: Vec4,
}

impl Lighting {
    /// Lights eye-space point `p` with unit normal `n`. (`#[inline]`: per-fragment lighting
    /// calls it for every fragment, and without the hint whether it was inlined into the
    /// rasteriser depended on which of the crate's codegen units each landed in.)
    #[must_use]
    #[inline]
    pub fn shade(&self, m: &Material, p: Vec3, n: Vec3) -> LitColor {
        let mut color = m.emission.xyz() + m.ambient.xyz() * self.global_ambient.xyz();
        let mut spec = Vec3::ZERO;
        for l in &self.lights {
            let (vp, k, _) = l.toward(p);
            let ndl = n.dot(vp);
            let mut term = m.ambient.xyz() * l.ambient.xyz()
                + ndl.max(0.0) * m.diffuse.xyz() * l.diffuse.xyz();
            if ndl > 0.0 {
                let ve = if self.local_viewer {
                    (-p).normalize_or_zero()
                } else {
                    Vec3::Z
                };
                let h = (vp + ve).normalize_or_zero();
                let nh = n.dot(h).max(0.0);
                // 0^0 = 1 in GL's equation (shininess 0 gives the full specular colour).
                let s = if m.shininess == 0.0 {
                    1.0
                } else {
                    nh.powf(m.shininess)
                };
                let st = s * m.specular.xyz() * l.specular.xyz();
                if self.separate_specular {
                    spec += k * st;
                } else {
                    term += st;
                }
            }
            color += k * term;
        }
        LitColor {
            primary: color
                .clamp(Vec3::ZERO, Vec3::ONE)
                .extend(m.diffuse.w.clamp(0.0, 1.0)),
            secondary: spec.clamp(Vec3::ZERO, Vec3::ONE).extend(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diffuse_follows_the_cosine_and_ambient_adds() {
        let lit = Lighting {
            lights: vec![Light::white()],
            ..Lighting::default()
        };
        let m = Material::default();
        // Light along +z, normal tilted 60 degrees: diffuse 0.8 * cos 60 = 0.4, plus 0.2*0.2.
        let n = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
        let c = lit.shade(&m, Vec3::new(0.0, 0.0, -5.0), n);
        assert!((c.primary.x - (0.04 + 0.4)).abs() < 1e-6, "{}", c.primary);
        assert_eq!(c.primary.w, 1.0, "alpha is the diffuse material alpha");
        // Facing away: ambient only.
        let c = lit.shade(&m, Vec3::ZERO, -Vec3::Z);
        assert!((c.primary.x - 0.04).abs() < 1e-6);
    }

    #[test]
    fn specular_highlight_and_separate_colour() {
        let m = Material {
            specular: Vec4::ONE,
            shininess: 10.0,
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ambient: Vec4::ZERO,
            ..Material::default()
        };
        let mut lit = Lighting {
            lights: vec![Light::white()],
            global_ambient: Vec4::ZERO,
            ..Lighting::default()
        };
        // n = h = +z: full specular.
        let c = lit.shade(&m, Vec3::new(0.0, 0.0, -1.0), Vec3::Z);
        assert!((c.primary.x - 1.0).abs() < 1e-6 && c.secondary.x == 0.0);
        lit.separate_specular = true;
        let c = lit.shade(&m, Vec3::new(0.0, 0.0, -1.0), Vec3::Z);
        assert!(c.primary.x.abs() < 1e-6 && (c.secondary.x - 1.0).abs() < 1e-6);
    }

    #[test]
    fn attenuation_and_spot_cutoff() {
        let l = Light {
            position: Vec4::new(0.0, 0.0, 2.0, 1.0),
            quadratic_attenuation: 1.0,
            constant_attenuation: 0.0,
            ..Light::white()
        };
        let lit = Lighting {
            lights: vec![l],
            global_ambient: Vec4::ZERO,
            ..Lighting::default()
        };
        let m = Material {
            ambient: Vec4::ZERO,
            diffuse: Vec4::ONE,
            ..Material::default()
        };
        // Distance 2: 1/4 of the diffuse.
        let c = lit.shade(&m, Vec3::ZERO, Vec3::Z);
        assert!((c.primary.x - 0.25).abs() < 1e-6);
        let spot = Light {
            position: Vec4::new(0.0, 0.0, 2.0, 1.0),
            spot_direction: Vec3::new(0.0, 0.0, -1.0),
            spot_cutoff: 10.0,
            ..Light::white()
        };
        let lit = Lighting {
            lights: vec![spot],
            global_ambient: Vec4::ZERO,
            ..Lighting::default()
        };
        assert!((lit.shade(&m, Vec3::ZERO, Vec3::Z).primary.x - 1.0).abs() < 1e-6);
        assert_eq!(
            lit.shade(&m, Vec3::new(2.0, 0.0, 0.0), Vec3::Z).primary.x,
            0.0,
            "outside the cone"
        );
    }
}
