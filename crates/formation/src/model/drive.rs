//! Torque-level dynamics of a differential-drive robot (docs/method.md §1.2):
//! the reduced dynamic model of "backstepping kinematics into dynamics"
//! (Fierro & Lewis), with the centre of mass a distance `d` ahead of the axle.
//!
//! With `v` the speed of the axle's midpoint along the heading, `ω` the turn
//! rate, mass `m`, inertia `I` about the vertical axis through the centre of
//! mass, wheel radius `r`, wheel separation `W` and wheel torques `τ_R, τ_L`
//! (N·m; wheel inertia and rolling friction neglected):
//!
//! `v̇ = d·ω² + (τ_R + τ_L)/(m·r)`,
//! `ω̇ = (W/2·(τ_R − τ_L)/r − m·d·v·ω) / (I + m·d²)`.
//!
//! The kinetic energy `T = ½·m·v² + ½·(I + m·d²)·ω²` changes at the power of the
//! torques, `Ṫ = v·F + ω·M` with `F = (τ_R + τ_L)/r` and `M = W/2·(τ_R − τ_L)/r`:
//! the offset terms exchange energy between `v` and `ω` but create none.
//!
//! The computed torque ([`Drive::torques`]) inverts the model for desired
//! accelerations: `F = m·(v̇_d − d·ω²)`, `M = (I + m·d²)·ω̇_d + m·d·v·ω`,
//! `τ_R = r·(F + M/(W/2))/2`, `τ_L = r·(F − M/(W/2))/2`.

use crate::model::unicycle::Twist;

/// A differential-drive robot's mass properties, torque limit and inner
/// velocity loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Mass `m`, kg.
    pub mass: f64,
    /// Inertia `I` about the vertical axis through the centre of mass, kg·m².
    pub inertia: f64,
    /// `d`: the centre of mass's distance ahead of the wheel axle, m.
    pub com_offset: f64,
    /// The largest `|τ_R|, |τ_L|`, N·m.
    pub max_torque: f64,
    /// `K`, 1/s: the inner loop asks for `v̇_d = K·(v_c − v)`, `ω̇_d = K·(ω_c − ω)`.
    pub gain: f64,
}

/// `[τ_R, τ_L]`, N·m.
pub type Torques = [f64; 2];

impl Drive {
    /// A TurtleBot3 Burger's: 1 kg, 0.0035 kg·m², its centre of mass on the
    /// axle, 1.4 N·m a wheel, an inner loop of 10 1/s.
    pub const TURTLEBOT3_BURGER: Drive = Drive {
        mass: 1.0,
        inertia: 0.0035,
        com_offset: 0.0,
        max_torque: 1.4,
        gain: 10.0,
    };

    /// `I + m·d²`: the inertia about the axle's midpoint, kg·m².
    fn axle_inertia(&self) -> f64 {
        self.inertia + self.mass * self.com_offset * self.com_offset
    }

    /// `(v̇, ω̇)` at `(v, ω) = state` under `torques`, for wheels of radius
    /// `radius` a distance `separation` apart (m).
    #[inline]
    pub fn acceleration(
        &self,
        state: Twist,
        [right, left]: Torques,
        radius: f64,
        separation: f64,
    ) -> Twist {
        let Twist { v, omega } = state;
        let d = self.com_offset;
        Twist {
            v: d * omega * omega + (right + left) / (self.mass * radius),
            omega: (0.5 * separation * (right - left) / radius - self.mass * d * v * omega)
                / self.axle_inertia(),
        }
    }

    /// The torques that give the accelerations `desired = (v̇_d, ω̇_d)` at
    /// `state` (the model inverted), for the same wheels.
    #[inline]
    pub fn torques(&self, state: Twist, desired: Twist, radius: f64, separation: f64) -> Torques {
        let Twist { v, omega } = state;
        let d = self.com_offset;
        let force = self.mass * (desired.v - d * omega * omega);
        let moment = self.axle_inertia() * desired.omega + self.mass * d * v * omega;
        let turn = moment / (0.5 * separation);
        [0.5 * radius * (force + turn), 0.5 * radius * (force - turn)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.033;
    const W: f64 = 0.16;

    fn drive(d: f64) -> Drive {
        Drive {
            com_offset: d,
            ..Drive::TURTLEBOT3_BURGER
        }
    }

    /// The accelerations of given torque pairs, by hand, with and without
    /// offset.
    #[test]
    fn accelerations_by_hand() {
        // d = 0, τ = (0.1, 0.05): v̇ = 0.15/(1·0.033) = 4.5454… m/s²;
        // ω̇ = 0.08·0.05/0.033/0.0035 = 34.632… rad/s².
        let a = drive(0.0).acceleration(Twist { v: 0.2, omega: 1.0 }, [0.1, 0.05], R, W);
        assert!((a.v - 0.15 / 0.033).abs() < 1e-12);
        assert!((a.omega - 0.08 * 0.05 / 0.033 / 0.0035).abs() < 1e-9);
        // d = 0.02, no torque, (v, ω) = (0.2, 1): v̇ = 0.02·1 = 0.02;
        // ω̇ = −1·0.02·0.2·1/(0.0035 + 0.0004) = −0.004/0.0039.
        let a = drive(0.02).acceleration(Twist { v: 0.2, omega: 1.0 }, [0.0, 0.0], R, W);
        assert!((a.v - 0.02).abs() < 1e-15);
        assert!((a.omega + 0.004 / 0.0039).abs() < 1e-12);
    }

    /// Without torque and offset, v and ω stay constant.
    #[test]
    fn no_torque_no_offset_keeps_the_velocities() {
        for state in [
            Twist { v: 0.2, omega: 1.0 },
            Twist {
                v: -3.0,
                omega: -0.5,
            },
        ] {
            let a = drive(0.0).acceleration(state, [0.0, 0.0], R, W);
            assert_eq!((a.v, a.omega), (0.0, 0.0));
        }
    }

    /// The offset terms do no work: without torque the kinetic energy stays
    /// constant along a fine RK4 integration, while v and ω themselves change.
    #[test]
    fn offset_terms_conserve_the_kinetic_energy() {
        let dr = drive(0.03);
        let energy =
            |s: Twist| 0.5 * dr.mass * s.v * s.v + 0.5 * dr.axle_inertia() * s.omega * s.omega;
        let f = |s: Twist| dr.acceleration(s, [0.0, 0.0], R, W);
        let add = |s: Twist, a: Twist, h: f64| Twist {
            v: s.v + h * a.v,
            omega: s.omega + h * a.omega,
        };
        let mut s = Twist { v: 0.1, omega: 2.0 };
        let start = (energy(s), s);
        let h = 1e-3;
        for _ in 0..5000 {
            let k1 = f(s);
            let k2 = f(add(s, k1, 0.5 * h));
            let k3 = f(add(s, k2, 0.5 * h));
            let k4 = f(add(s, k3, h));
            s = Twist {
                v: s.v + h / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v),
                omega: s.omega + h / 6.0 * (k1.omega + 2.0 * k2.omega + 2.0 * k3.omega + k4.omega),
            };
        }
        assert!((energy(s) - start.0).abs() < 1e-10 * start.0);
        assert!((s.v - start.1.v).abs() > 0.01, "{s:?}");
    }

    /// The computed torque inverts the model, and the power balance holds.
    #[test]
    fn computed_torque_inverts_the_model() {
        for d in [0.0, 0.02, -0.05] {
            let dr = drive(d);
            let state = Twist {
                v: 0.15,
                omega: -1.3,
            };
            let want = Twist { v: 0.7, omega: 4.0 };
            let tau = dr.torques(state, want, R, W);
            let got = dr.acceleration(state, tau, R, W);
            assert!((got.v - want.v).abs() < 1e-12 && (got.omega - want.omega).abs() < 1e-12);
            // Ṫ = v·F + ω·M.
            let power =
                state.v * (tau[0] + tau[1]) / R + state.omega * 0.5 * W * (tau[0] - tau[1]) / R;
            let t_dot = dr.mass * state.v * got.v + dr.axle_inertia() * state.omega * got.omega;
            assert!((power - t_dot).abs() < 1e-12);
        }
    }
}
