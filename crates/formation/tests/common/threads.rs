//! Runs on one thread and on several, and where their results differ: shared
//! by the tests that check that a run gives the same bits on any number of
//! threads (the continuous loop's in `scale.rs`, the agents' in `agents.rs`).

use formation::scenario::Scenario;
use formation::sim::simulation::Simulation;

/// Every output row's state, followers' commands and `E`, in order.
#[derive(Default)]
pub struct Rows(Vec<Vec<f64>>);

impl formation::sim::simulation::Recorder for Rows {
    fn record(
        &mut self,
        s: &formation::dynamics::closed_loop::Snapshot,
        e: f64,
    ) -> std::io::Result<()> {
        let twists = s.commands.followers.iter().flat_map(|t| [t.v, t.omega]);
        self.0
            .push(s.state.iter().copied().chain(twists).chain([e]).collect());
        Ok(())
    }
}

/// The run of `scenario`, as it asks (its agents if it has a `[network]`), on
/// a pool of `threads` threads: its rows and its summary (without the wall
/// time) as JSON.
pub fn rows_and_summary(scenario: &Scenario, threads: usize) -> (Vec<Vec<f64>>, serde_json::Value) {
    let n = scenario.followers.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        assert_eq!(formation::team::parallel::worth_it(n), threads > 1);
        let mut rows = Rows::default();
        let mut summary = Simulation::of(scenario, false)
            .unwrap()
            .run(&mut rows)
            .unwrap();
        summary.wall_time_s = 0.0;
        (rows.0, serde_json::to_value(&summary).unwrap())
    })
}

/// The first place where two JSON values differ, by its path.
pub fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> Option<String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys = x.keys().chain(y.keys().filter(|k| !x.contains_key(*k)));
            keys.map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(u, v, &format!("{path}.{k}")),
                _ => Some(format!("{path}.{k}: in one summary only")),
            })
            .find_map(|d| d)
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, &format!("{path}[{i}]"))),
        _ => (a != b).then(|| format!("{path}: {a} vs {b}")),
    }
}

/// The first component, by row and index, where two runs' rows differ in
/// their bits.
pub fn first_different_bits(a: &[Vec<f64>], b: &[Vec<f64>]) -> Option<(usize, usize)> {
    assert_eq!(a.len(), b.len(), "as many rows");
    a.iter().zip(b).enumerate().find_map(|(r, (x, y))| {
        assert_eq!(x.len(), y.len(), "row {r}: as many components");
        x.iter()
            .zip(y)
            .position(|(u, v)| u.to_bits() != v.to_bits())
            .map(|i| (r, i))
    })
}
