//! The outputs of an independent implementation of the method, for coarse
//! versions of the four presets (dt = 0.01 s, sample = 0.5 s), reproduced to 1e-9
//! (the README's claim; metrics relative above 1):
//! every column of `timeseries.csv` (angles as wrapped differences) and every
//! metric of `summary.json` but the wall time.

use formation::io::output::{TimeseriesWriter, write_summary};
use formation::scenario::Scenario;
use formation::sim::simulation::Simulation;
use serde_json::Value;
use std::path::Path;

const TOLERANCE: f64 = 1e-9;

fn read_csv(text: &[u8]) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_reader(text);
    let header = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            r.unwrap()
                .iter()
                .map(|x| x.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// Compares two JSON documents: the same keys everywhere, numbers within the
/// tolerance (relative above 1), everything else equal.
fn compare_json(path: &str, ours: &Value, theirs: &Value, failures: &mut Vec<String>) {
    match (ours, theirs) {
        (Value::Object(a), Value::Object(b)) => {
            let (ka, kb): (Vec<_>, Vec<_>) = (a.keys().collect(), b.keys().collect());
            if ka != kb {
                failures.push(format!("{path}: keys {ka:?} != {kb:?}"));
            }
            for (k, v) in a {
                if let Some(w) = b.get(k)
                    && k != "wall_time_s"
                {
                    compare_json(&format!("{path}.{k}"), v, w, failures);
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (v, w)) in a.iter().zip(b).enumerate() {
                compare_json(&format!("{path}[{i}]"), v, w, failures);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            let (x, y) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (x - y).abs() > TOLERANCE * y.abs().max(1.0) {
                failures.push(format!("{path}: {x} != {y}"));
            }
        }
        (a, b) if a == b => {}
        (a, b) => failures.push(format!("{path}: {a} != {b}")),
    }
}

fn reproduce(name: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    let scenario = Scenario::load(&dir.join("scenario.toml")).unwrap();
    let mut csv = TimeseriesWriter::new(Vec::new(), scenario.followers.len()).unwrap();
    let summary = Simulation::new(&scenario).unwrap().run(&mut csv).unwrap();
    let ours = csv.finish().unwrap();

    let (our_header, our_rows) = read_csv(&ours);
    let (header, rows) = read_csv(&std::fs::read(dir.join("timeseries.csv")).unwrap());
    assert_eq!(our_header, header, "{name}: columns");
    assert_eq!(our_rows.len(), rows.len(), "{name}: rows");
    let mut worst = vec![0.0f64; header.len()];
    for (a, b) in our_rows.iter().zip(&rows) {
        for (c, column) in header.iter().enumerate() {
            let d = a[c] - b[c];
            let d = if column.contains("theta") { wrap(d) } else { d };
            worst[c] = worst[c].max(d.abs());
        }
    }
    let off: Vec<String> = header
        .iter()
        .zip(&worst)
        .filter(|&(_, &w)| w.is_nan() || w > TOLERANCE)
        .map(|(c, w)| format!("{c}: {w:e}"))
        .collect();
    assert!(
        off.is_empty(),
        "{name}: columns off by more than {TOLERANCE}: {off:?}"
    );

    let mut json = Vec::new();
    write_summary(&mut json, &summary).unwrap();
    let ours: Value = serde_json::from_slice(&json).unwrap();
    let theirs: Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let mut failures = Vec::new();
    compare_json("summary", &ours, &theirs, &mut failures);
    assert!(failures.is_empty(), "{name}: {failures:#?}");
}

#[test]
fn leader_tracking() {
    reproduce("paper-leader-tracking-coarse");
}

#[test]
fn formation() {
    reproduce("paper-formation-coarse");
}

#[test]
fn comparison_global() {
    reproduce("paper-comparison-global-coarse");
}

#[test]
fn comparison_distributed() {
    reproduce("paper-comparison-distributed-coarse");
}
