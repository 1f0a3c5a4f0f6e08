//! Grossberg's shunting neural model (docs/method.md §4, paper eqs. 26–30, with the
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
    /// `A = B = D = 1` (docs/method.md §4).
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

    /// The state `s` stepped exactly (eq. 26) over `dt` with its
    /// input `u` held constant.
    ///
    /// With `u` fixed the equation is linear,
    /// `s' = −(A + |u|)·s + (B·max(u, 0) − D·max(−u, 0))`, so
    /// `s(dt) = s∞ + (s − s∞)·exp(−(A + |u|)·dt)` with
    /// `s∞ = (B·max(u, 0) − D·max(−u, 0)) / (A + |u|)`; the state is constant when
    /// `A + |u| = 0`. `s∞ ∈ [−D, B]` and the step is a convex combination of `s`
    /// and `s∞`, so a state in `[−D, B]` stays there for any input and period
    /// (infinite ones included).
    pub fn step(&self, s: f64, u: f64, dt: f64) -> f64 {
        let rate = self.a + u.abs();
        if !(rate > 0.0 && dt > 0.0) {
            return s;
        }
        // |u| / (A + |u|) ∈ [0, 1], written so that no product overflows.
        let share = if rate.is_finite() {
            u.abs() / rate
        } else {
            1.0
        };
        let target = if u > 0.0 {
            self.b * share
        } else if u < 0.0 {
            -self.d * share
        } else {
            0.0
        };
        target + (s - target) * (-rate * dt).exp()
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

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// `ds/dt = rate(s, u)` by RK4 with `steps` steps.
    fn rk4(sh: &Shunting, mut s: f64, u: f64, dt: f64, steps: usize) -> f64 {
        let h = dt / steps as f64;
        for _ in 0..steps {
            let k1 = sh.rate(s, u);
            let k2 = sh.rate(s + 0.5 * h * k1, u);
            let k3 = sh.rate(s + 0.5 * h * k2, u);
            let k4 = sh.rate(s + h * k3, u);
            s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        s
    }

    #[test]
    fn exact_shunting_step_matches_fine_rk4() {
        let filters = [
            Shunting::default(),
            Shunting::new(0.0, 2.0, 0.5).unwrap(),
            Shunting::new(3.0, 0.5, 4.0).unwrap(),
        ];
        let mut checked = 0;
        for sh in &filters {
            for s in [-0.4, 0.0, 0.3] {
                for u in [-7.0, -0.3, 0.0, 1e-3, 0.8, 5.0] {
                    for dt in [1e-3, 0.01, 0.1, 1.5] {
                        let exact = sh.step(s, u, dt);
                        let fine = rk4(sh, s, u, dt, 20_000);
                        assert!(
                            close(exact, fine, 1e-9),
                            "{sh:?} s={s} u={u} dt={dt}: {exact} vs {fine}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 3 * 3 * 6 * 4);
        // No decay, no input: constant.
        let still = Shunting::new(0.0, 1.0, 1.0).unwrap();
        assert_eq!(still.step(0.25, 0.0, 10.0), 0.25);
    }

    #[test]
    fn exact_shunting_step_stays_in_bounds_for_any_input_and_period() {
        let sh = Shunting::new(0.5, 2.0, 3.0).unwrap();
        let inputs = [
            1e3,
            -1e3,
            1e12,
            -1e12,
            1e300,
            -1e300,
            f64::MAX,
            -f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for s in [-3.0, -1.0, 0.0, 2.0] {
            for u in inputs {
                for dt in [1e-6, 0.01, 1.0, 1e9, f64::MAX] {
                    let next = sh.step(s, u, dt);
                    assert!((-3.0..=2.0).contains(&next), "s={s} u={u} dt={dt}: {next}");
                }
            }
        }
        // A huge input over a long period saturates at the bound.
        assert!(close(sh.step(0.0, 1e300, 1.0), 2.0, 1e-15));
        assert!(close(sh.step(0.0, -1e300, 1.0), -3.0, 1e-15));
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
