//! Fixed-step integration of the closed loop (docs/method.md §8).
//!
//! The state is one flat vector. Step `k` starts at `t_k = k·dt`; the caller
//! evaluates the first stage `k1 = f(t_k, y_k)` itself (its commands are the ones
//! the metrics and outputs report) and the integrator completes the step.

use crate::dynamics::layout::COMPONENTS;
use crate::team::parallel::{self, for_each_chunk};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Classical Runge–Kutta 4: stages at `t`, `t + dt/2`, `t + dt/2`, `t + dt`;
    /// `y' = y + dt/6·(k1 + 2k2 + 2k3 + k4)`.
    #[default]
    Rk4,
    /// Explicit Euler: `y' = y + dt·k1`.
    Euler,
}

/// An integrator with its scratch buffers, allocated once for a state length.
#[derive(Debug, Clone)]
pub struct Integrator {
    method: Method,
    /// The state of the stage being evaluated.
    stage: Vec<f64>,
    /// The rate of the stage being evaluated.
    k: Vec<f64>,
}

impl Integrator {
    /// An integrator for states of `len` components. RK4 keeps two vectors of
    /// scratch; Euler none.
    pub fn new(method: Method, len: usize) -> Self {
        let scratch = if method == Method::Rk4 { len } else { 0 };
        Self {
            method,
            stage: vec![0.0; scratch],
            k: vec![0.0; scratch],
        }
    }

    /// Completes step `t → t + dt` of `y' = f(t, y)` given `k1 = f(t, y)`, which it
    /// uses as the accumulator `k1 + 2k2 + 2k3` (so `k1` is spent). Vector
    /// operations run over chunks in parallel for long states, elementwise, so
    /// the result does not depend on it. Allocation-free.
    pub fn complete_step(
        &mut self,
        mut f: impl FnMut(f64, &[f64], &mut [f64]),
        t: f64,
        dt: f64,
        y: &mut [f64],
        k1: &mut [f64],
    ) {
        let parallel = parallel::worth_it(y.len() / COMPONENTS);
        let n = y.len();
        match self.method {
            Method::Euler => for_each_chunk(y, n, parallel, &|r, y: &mut [f64]| {
                for (yi, ki) in y.iter_mut().zip(&k1[r]) {
                    *yi += dt * ki;
                }
            }),
            Method::Rk4 => {
                let half = 0.5 * dt;
                let Self { stage, k, .. } = self;
                // stage = y + h·k1
                for_each_chunk(&mut stage[..], n, parallel, &|r, out: &mut [f64]| {
                    for ((o, yi), ki) in out.iter_mut().zip(&y[r.clone()]).zip(&k1[r]) {
                        *o = yi + half * ki;
                    }
                });
                f(t + half, stage, k);
                stage_and_accumulate(parallel, stage, y, half, k, k1);
                f(t + half, stage, k);
                stage_and_accumulate(parallel, stage, y, dt, k, k1);
                f(t + dt, stage, k);
                let sixth = dt / 6.0;
                let k: &[f64] = k;
                // ((k1 + 2k2) + 2k3) + k4: the textbook formula's order.
                for_each_chunk((y, k1), n, parallel, &|r,
                                                       (y, acc): (
                    &mut [f64],
                    &mut [f64],
                )| {
                    for ((yi, a), k4) in y.iter_mut().zip(acc.iter()).zip(&k[r]) {
                        *yi += sixth * (a + k4);
                    }
                });
            }
        }
    }
}

/// `stage = y + h·k` and `acc += 2·k`.
fn stage_and_accumulate(
    parallel: bool,
    stage: &mut [f64],
    y: &[f64],
    h: f64,
    k: &[f64],
    acc: &mut [f64],
) {
    let n = stage.len();
    for_each_chunk((stage, acc), n, parallel, &|r,
                                                (out, acc): (
        &mut [f64],
        &mut [f64],
    )| {
        for (((o, a), yi), ki) in out.iter_mut().zip(acc).zip(&y[r.clone()]).zip(&k[r]) {
            *o = yi + h * ki;
            *a += 2.0 * ki;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn integrate(
        method: Method,
        f: impl Fn(f64, &[f64], &mut [f64]) + Copy,
        y0: f64,
        dt: f64,
        steps: usize,
    ) -> f64 {
        let mut it = Integrator::new(method, 1);
        let mut y = [y0];
        let mut k1 = [0.0];
        for k in 0..steps {
            let t = k as f64 * dt;
            f(t, &y, &mut k1);
            it.complete_step(f, t, dt, &mut y, &mut k1);
        }
        y[0]
    }

    proptest! {
        /// RK4 integrates y' = p(t) exactly for a cubic p... and so any quartic y.
        #[test]
        fn rk4_is_exact_on_cubic_rates(c in proptest::array::uniform4(-3.0f64..3.0), dt in 0.01f64..0.5) {
            let p = move |t: f64, _: &[f64], dy: &mut [f64]| dy[0] = c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t;
            let steps = 10;
            let y = integrate(Method::Rk4, p, 1.0, dt, steps);
            let t = dt * steps as f64;
            let exact = 1.0 + c[0] * t + c[1] * t * t / 2.0 + c[2] * t.powi(3) / 3.0 + c[3] * t.powi(4) / 4.0;
            prop_assert!((y - exact).abs() < 1e-10 * (1.0 + exact.abs()));
        }
    }

    #[test]
    fn convergence_orders_are_four_and_one() {
        // y' = −y, y(0) = 1, to t = 1.
        let f = |_: f64, y: &[f64], dy: &mut [f64]| dy[0] = -y[0];
        let exact = (-1f64).exp();
        let err = |m, n: usize| (integrate(m, f, 1.0, 1.0 / n as f64, n) - exact).abs();
        let rk4 = err(Method::Rk4, 10) / err(Method::Rk4, 20);
        let euler = err(Method::Euler, 100) / err(Method::Euler, 200);
        assert!((rk4 - 16.0).abs() < 1.0, "RK4 error ratio {rk4}");
        assert!((euler - 2.0).abs() < 0.05, "Euler error ratio {euler}");
    }
}
