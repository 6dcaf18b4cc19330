//! A procedural environment: the inside of a room seen from its centre, so that every
//! layout, conversion and reflection can be judged against a scene whose directions are
//! easy to read. The walls are coloured by direction (+x red, -x green, -z blue, +z yellow),
//! the floor (-y) is a wooden checkerboard, the ceiling (+y) a pale sky with a round lamp
//! straight up; a grid of thin lines on every surface shows how a mapping bends it.
//! `lamp` is the lamp's brightness: above 1 the room is a high-dynamic-range environment.

use glam::{DVec3, Vec4};

/// The room's colour in direction `d` (any length), linear RGB.
#[must_use]
pub fn room(d: DVec3, lamp: f32) -> Vec4 {
    let a = d.abs();
    let m = a.max_element();
    if !m.is_finite() || m <= 0.0 {
        return Vec4::new(0.0, 0.0, 0.0, 1.0);
    }
    // The point on the walls of the cube [-1, 1]^3 that the ray from the centre meets.
    let p = d / m;
    // Thin grid lines every quarter of a wall.
    let line = |u: f64| {
        let f = (u * 4.0).rem_euclid(1.0);
        f.min(1.0 - f) < 0.025
    };
    let c = if a.y >= a.x && a.y >= a.z {
        if p.y > 0.0 {
            // The ceiling: a pale sky, brighter towards the lamp.
            let r2 = p.x * p.x + p.z * p.z;
            if r2 < 0.2 * 0.2 {
                return Vec4::new(lamp, lamp, lamp * 0.95, 1.0);
            }
            let k = (1.0 - r2.sqrt() / 1.5).max(0.0) as f32;
            Vec4::new(0.55 + 0.25 * k, 0.7 + 0.2 * k, 0.95, 1.0)
        } else {
            // The floor: 8 x 8 boards of two woods.
            let cell = ((p.x + 1.0) * 4.0).floor() as i64 + ((p.z + 1.0) * 4.0).floor() as i64;
            if cell.rem_euclid(2) == 0 {
                Vec4::new(0.62, 0.45, 0.28, 1.0)
            } else {
                Vec4::new(0.3, 0.2, 0.12, 1.0)
            }
        }
    } else if a.x >= a.z {
        if p.x > 0.0 {
            Vec4::new(0.85, 0.18, 0.14, 1.0)
        } else {
            Vec4::new(0.18, 0.68, 0.24, 1.0)
        }
    } else if p.z < 0.0 {
        Vec4::new(0.16, 0.3, 0.85, 1.0)
    } else {
        Vec4::new(0.92, 0.78, 0.18, 1.0)
    };
    // Grid lines on the two in-plane coordinates of the wall met, and a dark skirting board.
    let (u, v) = if a.y >= a.x && a.y >= a.z {
        (p.x, p.z)
    } else if a.x >= a.z {
        (p.z, p.y)
    } else {
        (p.x, p.y)
    };
    let skirting = !(a.y >= a.x && a.y >= a.z) && p.y < -0.85;
    if skirting {
        Vec4::new(0.12, 0.1, 0.09, 1.0)
    } else if line(u) || line(v) {
        Vec4::new(c.x * 0.55, c.y * 0.55, c.z * 0.55, 1.0)
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walls_have_their_colours() {
        let red = room(DVec3::new(1.0, 0.1, 0.13), 1.0);
        assert!(red.x > 0.8 && red.y < 0.2);
        let green = room(DVec3::new(-1.0, 0.1, 0.13), 1.0);
        assert!(green.y > 0.6 && green.x < 0.2);
        assert_eq!(room(DVec3::Y, 8.0).x, 8.0);
        assert!(room(-DVec3::Y * 3.0, 1.0).z < 0.3);
        assert_eq!(room(DVec3::ZERO, 1.0), Vec4::new(0.0, 0.0, 0.0, 1.0));
    }
}
