//! Grossberg's shunting neural model (SPEC §3, paper eqs. 26–30, with the
//! erratum of eq. 26: the inhibitory term is `−(D + s)·S⁻`).

/// The parameters of a shunting filter, shared by every robot of a scenario.
///
/// `s' = −A s + (B − s)·max(u, 0) − (D + s)·max(−u, 0)`
///
/// Invariant (checked by [`Shunting::new`]): `A ≥ 0`, `B > 0`, `D > 0`; a state
/// started in `[−D, B]` stays there for any input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shunting {
    a: f64,
    b: f64,
    d: f64,
}

impl Default for Shunting {
    /// `A = B = D = 1` (SPEC §3).
    fn default() -> Self {
        Self {
            a: 1.0,
            b: 1.0,
            d: 1.0,
        }
    }
}

impl Shunting {
    /// `None` unless `A ≥ 0`, `B > 0`, `D > 0` and all are finite.
    pub fn new(a: f64, b: f64, d: f64) -> Option<Self> {
        let ok = a.is_finite() && b.is_finite() && d.is_finite() && a >= 0.0 && b > 0.0 && d > 0.0;
        ok.then_some(Self { a, b, d })
    }

    /// Passive decay rate `A`.
    pub fn a(&self) -> f64 {
        self.a
    }

    /// Upper bound `B`.
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Lower bound magnitude `D` (the state stays `≥ −D`).
    pub fn d(&self) -> f64 {
        self.d
    }

    /// The rate `s'` of a filter in state `s` driven by input `u`.
    ///
    /// ```
    /// use formation::control::shunting::Shunting;
    /// let f = Shunting::new(1.0, 2.0, 3.0).unwrap();
    /// // s' = −1·0.5 + (2 − 0.5)·1 = 1
    /// assert_eq!(f.rate(0.5, 1.0), 1.0);
    /// // s' = −1·0.5 − (3 + 0.5)·2 = −7.5
    /// assert_eq!(f.rate(0.5, -2.0), -7.5);
    /// ```
    #[inline]
    pub fn rate(&self, s: f64, u: f64) -> f64 {
        let excite = u.max(0.0);
        let inhibit = (-u).max(0.0);
        -self.a * s + (self.b - s) * excite - (self.d + s) * inhibit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rate_matches_hand_values() {
        let f = Shunting::default();
        assert_eq!(f.rate(0.0, 0.0), 0.0);
        // s' = −0.25 + (1 − 0.25)·0.5 = 0.125
        assert_eq!(f.rate(0.25, 0.5), 0.125);
        // s' = −(−0.5) − (1 − 0.5)·4 = −1.5
        assert_eq!(f.rate(-0.5, -4.0), -1.5);
        // At the bounds the state cannot be pushed further out.
        assert!(f.rate(1.0, 1e9) <= 0.0);
        assert!(f.rate(-1.0, -1e9) >= 0.0);
    }

    #[test]
    fn small_inputs_settle_near_b_over_a_times_u() {
        // Equilibrium for u > 0: s = B u / (A + u) ≈ (B/A) u.
        let f = Shunting::new(2.0, 3.0, 1.0).unwrap();
        let u = 1e-4;
        let s = 3.0 * u / (2.0 + u);
        assert!(f.rate(s, u).abs() < 1e-18);
        assert!((s - 1.5 * u).abs() < 1e-8);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(Shunting::new(-1.0, 1.0, 1.0).is_none());
        assert!(Shunting::new(0.0, 0.0, 1.0).is_none());
        assert!(Shunting::new(0.0, 1.0, -1.0).is_none());
        assert!(Shunting::new(f64::NAN, 1.0, 1.0).is_none());
        assert!(Shunting::new(0.0, 1.0, 1.0).is_some());
    }

    proptest! {
        /// A state started in [−D, B] stays there under any bounded input, for an
        /// RK4 integration with a step small against the fastest rate.
        #[test]
        fn state_stays_in_bounds(
            a in 0.0f64..5.0, b in 0.1f64..5.0, d in 0.1f64..5.0,
            s0 in 0.0f64..=1.0,
            amp in 0.0f64..50.0, freq in 0.0f64..10.0, phase in 0.0f64..6.3,
        ) {
            let f = Shunting::new(a, b, d).unwrap();
            let mut s = -d + s0 * (b + d);
            let u = |t: f64| amp * (freq * t + phase).sin();
            // Fastest decay is A + |u| ≤ 55; dt·55 ≤ 0.3 keeps RK4 monotone here.
            let dt = 0.005;
            for k in 0..2000 {
                let t = k as f64 * dt;
                let k1 = f.rate(s, u(t));
                let k2 = f.rate(s + 0.5 * dt * k1, u(t + 0.5 * dt));
                let k3 = f.rate(s + 0.5 * dt * k2, u(t + 0.5 * dt));
                let k4 = f.rate(s + dt * k3, u(t + dt));
                s += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                prop_assert!(s >= -d - 1e-9 && s <= b + 1e-9, "s = {} left [{}, {}] at t = {}", s, -d, b, t);
            }
        }
    }
}
