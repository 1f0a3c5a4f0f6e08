//! Orientations as unit quaternions, the form Foxglove's schemas take.

use serde::Serialize;

/// A unit quaternion `x i + y j + z k + w` (Foxglove's `foxglove.Quaternion`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    /// `i` component.
    pub x: f64,
    /// `j` component.
    pub y: f64,
    /// `k` component.
    pub z: f64,
    /// Real part.
    pub w: f64,
}

impl Quaternion {
    /// The rotation by the heading `theta` (rad, counter-clockwise from the
    /// world's `x` axis) about the world's `z` axis: `(0, 0, sin θ/2, cos θ/2)`.
    /// An unwrapped heading `θ + 2π` gives the opposite quaternion, the same
    /// rotation.
    pub fn yaw(theta: f64) -> Self {
        let (sin, cos) = (0.5 * theta).sin_cos();
        Self {
            x: 0.0,
            y: 0.0,
            z: sin,
            w: cos,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_is_a_half_angle_about_z() {
        // 90° about z: (0, 0, sin 45°, cos 45°) = (0, 0, √2/2, √2/2), by hand.
        let q = Quaternion::yaw(std::f64::consts::FRAC_PI_2);
        let half = 0.5f64.sqrt();
        assert_eq!((q.x, q.y), (0.0, 0.0));
        assert!(
            (q.z - half).abs() < 1e-15 && (q.w - half).abs() < 1e-15,
            "{q:?}"
        );
        assert_eq!(
            Quaternion::yaw(0.0),
            Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0
            }
        );
        // Half a turn: (0, 0, 1, 0); it turns the x axis into −x.
        let q = Quaternion::yaw(std::f64::consts::PI);
        assert!((q.z - 1.0).abs() < 1e-15 && q.w.abs() < 1e-15, "{q:?}");
        // A whole turn more is the opposite quaternion.
        let (a, b) = (
            Quaternion::yaw(0.3),
            Quaternion::yaw(0.3 + std::f64::consts::TAU),
        );
        assert!((a.z + b.z).abs() < 1e-15 && (a.w + b.w).abs() < 1e-15);
        // Unit norm.
        let q = Quaternion::yaw(-2.0);
        assert!((q.z * q.z + q.w * q.w - 1.0).abs() < 1e-15);
    }
}
