//! Invariants of the closed loop that theory predicts, on random scenarios.

use formation::control::tracking::TrackingError;
use formation::dynamics::closed_loop::Snapshot;
use formation::scenario::Scenario;
use formation::sim::simulation::{Recorder, Simulation};
use proptest::prelude::*;

/// Collects a value computed from every output row.
struct Trace<F>(F, Vec<f64>);

impl<F: FnMut(&Snapshot) -> f64> Recorder for Trace<F> {
    fn record(&mut self, s: &Snapshot, _: f64) -> std::io::Result<()> {
        let v = (self.0)(s);
        self.1.push(v);
        Ok(())
    }
}

fn trace(toml: &str, f: impl FnMut(&Snapshot) -> f64) -> Vec<f64> {
    let scenario = Scenario::from_toml(toml, "test", "test").unwrap();
    let mut t = Trace(f, Vec::new());
    Simulation::new(&scenario).unwrap().run(&mut t).unwrap();
    t.1
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// For the backstepping law, `V = ½(x̃² + ỹ²) + θ̃²/(2k3)` has
    /// `V' = −k1 x̃² − (k2/k3) θ̃² ≤ 0` (paper eqs. 13–20): it never increases along
    /// a leader-tracking run, beyond the integration error.
    #[test]
    fn backstepping_lyapunov_function_never_increases(
        x in -3.0f64..3.0, y in -3.0f64..3.0, th in -3.0f64..3.0,
        k1 in 0.2f64..3.0, k2 in 0.2f64..3.0, k3 in 0.2f64..3.0,
        v0 in 0.5f64..4.0, va in 0.0f64..0.45, vf in 0.0f64..2.0, wa in 0.0f64..2.0, wf in 0.0f64..2.0,
    ) {
        let toml = format!(
            "duration = 20.0\ndt = 0.002\nsample = 0.002\n\
             [reference]\npose = [0.0, 0.0, 0.0]\nv = \"{v0:?}*(1 + {va:?}*cos({vf:?}*t))\"\nomega = \"{wa:?}*sin({wf:?}*t)\"\n\
             [leader]\npose = [{x:?}, {y:?}, {th:?}]\ncontroller = \"backstepping\"\ngains = [{k1:?}, {k2:?}, {k3:?}]\n"
        );
        let v = trace(&toml, |s| {
            let e = TrackingError::between(&s.leader_pose(), &s.reference_pose());
            0.5 * (e.x * e.x + e.y * e.y) + e.theta * e.theta / (2.0 * k3)
        });
        prop_assert_eq!(v.len(), 10_001);
        for (k, w) in v.windows(2).enumerate() {
            prop_assert!(w[1] <= w[0] + 1e-9 * (1.0 + w[0]), "V rose from {} to {} at step {}", w[0], w[1], k);
        }
        prop_assert!(v[v.len() - 1] < v[0] || v[0] < 1e-12);
    }

    /// Theorem 1: the exact solve makes each follower's disagreement obey
    /// `e_i' = −Ξ_i e_i`, so `‖e(t)‖ ≤ ‖e(0)‖·exp(−λ_min(Ξ)·t)`. The disagreement
    /// is computed here independently, as `(H ⊗ I₃)·(ξ − 1 ⊗ ξ_0)`.
    #[test]
    fn estimation_disagreement_decays_at_least_at_the_slowest_xi_rate(
        xi in proptest::collection::vec(proptest::array::uniform3(0.3f64..3.0), 4),
        weights in proptest::array::uniform4(0.2f64..3.0),
        hat in proptest::collection::vec(proptest::array::uniform3(-1.0f64..1.0), 4),
    ) {
        let followers: String = (0..4).map(|i| format!(
            "[[follower]]\npose = [{}.0, -1.0, 0.0]\noffset = [-2.0, {}.0]\nestimate = [{:?}, {:?}, {:?}]\n\
             controller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\nxi = [{:?}, {:?}, {:?}]\n",
            i, i, 2.0 + hat[i][0], 2.5 + hat[i][1], 0.6 + 0.5 * hat[i][2], xi[i][0], xi[i][1], xi[i][2]
        )).collect();
        let toml = format!(
            "duration = 4.0\ndt = 0.005\nsample = 0.05\n\
             [reference]\npose = [0.0, 0.0, 0.0]\nv = \"2 - 0.3*cos(t)\"\nomega = \"0.4*cos(0.35*t)\"\n\
             [leader]\npose = [2.0, 2.5, 0.6]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\
             [estimator]\n{followers}\
             [topology]\nleader = [1, 4]\nleader_weights = [{:?}, 1.0]\nedges = [[1, 2], [2, 3], [3, 4]]\nedge_weights = [{:?}, {:?}, {:?}]\n",
            weights[0], weights[1], weights[2], weights[3]
        );
        let scenario = Scenario::from_toml(&toml, "test", "test").unwrap();
        let mut h = [[0.0; 4]; 4];
        for (i, j, v) in scenario.graph.as_ref().unwrap().h_lower() {
            h[i][j] = v;
            h[j][i] = v;
        }
        let slowest = xi.iter().flatten().copied().fold(f64::INFINITY, f64::min);
        let mut times = Vec::new();
        let norms = trace(&toml, |s| {
            times.push(s.t);
            let leader = s.leader_pose();
            let delta: Vec<[f64; 3]> = (0..4).map(|i| {
                let d = s.estimate(i).pose.difference(&leader);
                [d.x, d.y, d.theta]
            }).collect();
            let mut sum = 0.0;
            for row in &h {
                let mut e = [0.0; 3];
                for (hij, d) in row.iter().zip(&delta) {
                    for (ec, dc) in e.iter_mut().zip(d) {
                        *ec += hij * dc;
                    }
                }
                sum += e.iter().map(|x| x * x).sum::<f64>();
            }
            sum.sqrt()
        });
        for (t, n) in times.iter().zip(&norms) {
            let bound = norms[0] * (-slowest * t).exp();
            prop_assert!(*n <= bound * (1.0 + 1e-6) + 1e-12, "‖e‖ = {} > {} at t = {}", n, bound, t);
        }
        prop_assert!(norms[norms.len() - 1] < norms[0] * (-slowest * 3.9).exp());
    }
}
