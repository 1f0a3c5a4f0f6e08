//! The closed loop at scale: the sparse exact estimator against the closed form
//! of docs/method.md §6, and results that do not depend on the number of threads.

use formation::estimation::estimator::{Estimates, LeaderState, SpeedGains, TeamEstimator};
use formation::model::unicycle::{Pose, Twist};
use formation::scenario::Scenario;

#[path = "common/threads.rs"]
mod threads;
use threads::{first_difference, first_different_bits, rows_and_summary};

/// A generated swarm (the `[swarm]` section of docs/scenario-format.md) of `n` followers.
fn swarm(n: usize, shape: &str, topology: &str, extra: &str) -> Scenario {
    swarm_with(n, shape, topology, extra, "")
}

/// [`swarm`], with more `tables` after `[swarm]`.
fn swarm_with(n: usize, shape: &str, topology: &str, extra: &str, tables: &str) -> Scenario {
    let toml = format!(
        "duration = 0.2\ndt = 0.01\nsample = 0.1\n\
         [reference]\npose = [0.5, 1.0, \"pi/4\"]\nv = \"3.25 - 0.25*cos(0.24*t)\"\nomega = \"0.1*cos(0.2*t)\"\n\
         [leader]\npose = [2.0, 2.5, 0.6]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\
         [estimator]\nxi = [1.0, 2.0, 0.5]\n\
         [swarm]\nfollowers = {n}\nshape = \"{shape}\"\ntopology = \"{topology}\"\n{extra}\
         controller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n{tables}"
    );
    Scenario::from_toml(&toml, "test", "test").unwrap()
}

/// docs/method.md §6: with one Ξ for all and no wrapped difference crossing ±π, the exact
/// solve gives `ξ̇_i = ξ̇_0 − Ξ (ξ_i − ξ_0)` for every follower — an oracle that
/// does not use the factor. Some estimated headings lie more than 1.5 rad from
/// the leader's (none differ by π or more), so the estimator takes its sparse
/// solve, not that closed form (§6).
#[test]
fn the_sparse_solve_meets_the_closed_form_on_large_graphs() {
    for (n, shape, topology, extra) in [
        (10_000, "grid", "grid", ""),
        (20_000, "line", "path", ""),
        (3_000, "random", "nearest", "neighbours = 10\n"),
    ] {
        let s = swarm(n, shape, topology, extra);
        let graph = s.graph.clone().unwrap();
        let xi = [1.0, 2.0, 0.5];
        let gains = SpeedGains {
            alpha: 20.0,
            beta: 5.0,
            sign_width: 0.0,
        };
        let mut estimator = TeamEstimator::new(graph, vec![xi; n], gains);
        let wave = |i: usize, k: f64| (i as f64 * 0.37 + k).sin();
        let x: Vec<f64> = (0..n).map(|i| 2.0 + wave(i, 0.0)).collect();
        let y: Vec<f64> = (0..n).map(|i| 2.5 + wave(i, 1.0)).collect();
        let theta: Vec<f64> = (0..n).map(|i| 0.6 + 1.55 * wave(i, 2.0)).collect();
        assert!(theta.iter().any(|t| (t - 0.6).abs() > 1.5));
        let speed = vec![0.0; n];
        let estimates = Estimates {
            x: &x,
            y: &y,
            theta: &theta,
            speed: &speed,
        };
        let leader = LeaderState::new(
            Pose::new(2.0, 2.5, 0.6),
            Twist {
                v: 2.9,
                omega: -0.4,
            },
        );
        for parallel in [false, true] {
            estimator.solve(&leader, &estimates, parallel);
            for i in 0..n {
                let r = estimator.pose_rate(i);
                let expected = [
                    leader.rate.x - xi[0] * (x[i] - 2.0),
                    leader.rate.y - xi[1] * (y[i] - 2.5),
                    leader.rate.theta - xi[2] * (theta[i] - 0.6),
                ];
                for (got, want) in [r.x, r.y, r.theta].into_iter().zip(expected) {
                    assert!(
                        (got - want).abs() < 1e-8,
                        "{shape}/{topology} n = {n}, follower {}: {got} vs {want}",
                        i + 1
                    );
                }
            }
        }
    }
}

/// A team large enough to be stepped in parallel gives the same bits on one
/// thread and on two: states, commands, E at every output row, and the summary;
/// with ideal unicycles, with bodies whose limits and acceleration bounds act
/// on every robot, with those bodies and the safety filter (which needs
/// bounded bodies), and with estimates whose rates take the sparse solve; the
/// bodies' and the filter's passes, and the solve, run over chunks too.
#[test]
fn one_and_two_threads_agree_bit_for_bit() {
    let n = 2 * formation::team::parallel::PARALLEL_FROM + 123;
    let bodies = "[robot]\nmodel = \"differential_drive\"\nwheel_radius = 0.033\n\
                  wheel_separation = 0.160\nmax_wheel_speed = 6.67\nmax_speed = 0.22\n\
                  max_turn_rate = 2.84\nmax_accel = 2.5\nmax_turn_accel = 8.0\n";
    let safety = "[safety]\nfilter = \"cbf\"\ndistance = 0.1\ngamma = 100.0\nlookahead = 0.05\n\
                  sensing_radius = 1.0\n";
    let both = format!("{bodies}{safety}");
    // Estimates starting 2.1 rad from the leader's heading: the estimator
    // takes its parallel sparse solve rather than the closed form (§6).
    let far = "estimate = [2.0, 2.5, 2.7, 3.0]\n";
    for (estimate, tables) in [("", ""), ("", bodies), ("", &both), (far, "")] {
        let mut s = swarm_with(
            n,
            "grid",
            "grid",
            &format!(
                "leaders = 40\ninitial = \"jitter\"\njitter = [0.2, 0.1]\nseed = 3\n{estimate}"
            ),
            tables,
        );
        s.duration = 0.3;
        s.sample = 0.01;
        let (one, two) = (rows_and_summary(&s, 1), rows_and_summary(&s, 2));
        assert_eq!(
            first_different_bits(&one.0, &two.0),
            None,
            "the rows differ ({tables}{estimate})"
        );
        assert_eq!(
            first_difference(&one.1, &two.1, "summary"),
            None,
            "({tables}{estimate})"
        );
        let summary = one.1.to_string();
        assert!(summary.contains("per_follower_distribution"));
        // The bodies and the filter acted: their records are in the summary.
        assert_eq!(summary.contains("\"limits\""), tables.contains("[robot]"));
        assert_eq!(summary.contains("\"safety\""), tables.contains("[safety]"));
    }
}
