//! Parameter sweeps (docs/sweeps.md): the runs' order and seeds by hand,
//! shards, rows that are the same bits whatever `jobs`, failed runs, resuming,
//! merging shards, and the errors of bad sweep files.

mod common;

use formation::scenario::Scenario;
use formation::sweep::{
    self, ResultsError, RunResult, Sweep, is_complete, merge, missing, pending, read_results,
    results_csv, shard, write_results,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use toml::Value;

/// A scratch folder holding `base.toml` (the tests' instant base: 1 s at
/// dt = 0.01 s) and `sweep.toml` with `text`; the folder and the sweep.
fn folder(name: &str, text: &str) -> (PathBuf, Sweep) {
    let dir = common::scratch("sweep", name);
    std::fs::write(dir.join("base.toml"), common::BASE).unwrap();
    std::fs::write(dir.join("sweep.toml"), text).unwrap();
    let sweep = Sweep::load(&dir.join("sweep.toml")).unwrap_or_else(|e| panic!("{e}"));
    (dir, sweep)
}

/// The base over a network: agents every 0.1 s, whose seed a sweep can set.
const NETWORKED: &str = r#"
base = "base.toml"
seed = 7
replicates = 2
seed_key = "network.seed"
[set]
network.period = 0.1
[[axis]]
key = "estimator.alpha"
linspace = [10.0, 20.0, 3]
[[axis]]
key = "network.loss"
values = [0.0, 0.25]
"#;

fn floats(values: &[Value]) -> Vec<f64> {
    values.iter().map(|v| v.as_float().unwrap()).collect()
}

fn indices(rows: &[RunResult]) -> Vec<usize> {
    rows.iter().map(|r| r.index).collect()
}

#[test]
fn runs_are_expanded_in_order_with_their_seeds_by_hand() {
    let (_, sweep) = folder("expansion", NETWORKED);
    let runs = sweep.runs();
    assert_eq!(runs.len(), 3 * 2 * 2);
    assert_eq!(sweep.run_count(), 12);
    let axes: Vec<(&str, Vec<f64>)> = sweep
        .axes()
        .iter()
        .map(|a| (a.key.as_str(), floats(&a.values)))
        .collect();
    assert_eq!(
        axes,
        [
            ("estimator.alpha", vec![10.0, 15.0, 20.0]),
            ("network.loss", vec![0.0, 0.25])
        ]
    );
    // The first axis slowest, then the second, then the replicates.
    let got: Vec<(usize, Vec<f64>, usize)> = runs
        .iter()
        .map(|r| (r.index, floats(&r.values), r.replicate))
        .collect();
    let mut want = Vec::new();
    for alpha in [10.0, 15.0, 20.0] {
        for loss in [0.0, 0.25] {
            for replicate in 0..2 {
                want.push((want.len(), vec![alpha, loss], replicate));
            }
        }
    }
    assert_eq!(got, want);
    // SplitMix64 from 7: outputs 1, 2, 3, 4 shifted right one bit
    // (computed by hand, with 64-bit wrapping arithmetic).
    let seeds: Vec<Option<u64>> = runs[..4].iter().map(|r| r.seed).collect();
    assert_eq!(
        seeds,
        [
            Some(3_595_544_800_446_187_243),
            Some(154_844_686_297_477_902),
            Some(8_308_050_873_407_804_673),
            Some(5_376_582_964_150_736_101)
        ]
    );
    // Base, then [set], then the axes, then the seed.
    let text = sweep.scenario_text(&runs[3]).unwrap();
    let s = Scenario::from_toml(&text, "run 3", "x").unwrap();
    let network = s.network.unwrap();
    assert_eq!(s.estimator.speed.alpha, 10.0);
    assert_eq!(network.period, 0.1);
    assert_eq!(network.seed, 5_376_582_964_150_736_101);
    assert_eq!(s.duration, 1.0);
}

#[test]
fn the_example_of_the_docs_is_a_sweep_of_54_runs() {
    let doc = include_str!("../../../docs/sweeps.md");
    let start = doc.find("```toml\n").unwrap() + "```toml\n".len();
    let text = &doc[start..start + doc[start..].find("```").unwrap()];
    let sweep =
        Sweep::parse(text, "docs/sweeps.md", Path::new("")).unwrap_or_else(|e| panic!("{e}"));
    let runs = sweep.runs();
    assert_eq!(runs.len(), 54);
    let last = &runs[53];
    let cells: Vec<String> = last.values.iter().map(sweep::cell).collect();
    assert_eq!(cells, ["20.0", "0.2", "[1.0, 1.0, 1.0]"]);
    assert_eq!(last.replicate, 2);
    assert_eq!(floats(&sweep.axes()[1].values), [0.0, 0.1, 0.2]);
    let s = Scenario::from_toml(&sweep.scenario_text(last).unwrap(), "run 53", "x").unwrap();
    assert_eq!((s.duration, s.estimator.speed.beta), (20.0, 5.0));
    assert_eq!(s.network.unwrap().seed, last.seed.unwrap());
}

#[test]
fn set_tables_are_dotted_keys_and_the_base_text_is_kept() {
    let text = r#"
        base = "paper-formation"
        [set]
        duration = 0.5
        follower.2.controller = "backstepping"
        [set.estimator]
        alpha = 10
        "#;
    let sweep = Sweep::parse(text, "s.toml", Path::new("/nowhere")).unwrap();
    let d = sweep.definition();
    let set: Vec<(&str, String)> = d
        .set
        .iter()
        .map(|(k, v)| (k.as_str(), v.to_string()))
        .collect();
    assert_eq!(
        set,
        [
            ("duration", "0.5".to_owned()),
            ("estimator.alpha", "10".to_owned()),
            ("follower.2.controller", "\"backstepping\"".to_owned())
        ]
    );
    let preset = formation::scenario::presets::find("paper-formation").unwrap();
    assert_eq!(d.base, "paper-formation");
    assert_eq!(d.base_toml, preset.toml);
    // No axes: one run, the base with [set].
    let runs = sweep.runs();
    assert_eq!(runs.len(), 1);
    let s = Scenario::from_toml(&sweep.scenario_text(&runs[0]).unwrap(), "run", "x").unwrap();
    assert_eq!((s.duration, s.estimator.speed.alpha), (0.5, 10.0));
    // The seed key is the sweep's alone.
    let e = Sweep::parse(
        r#"
        base = "paper-formation-10hz"
        seed_key = "network.seed"
        [set]
        network.seed = 3
        [[axis]]
        key = "network.seed"
        values = [1, 2]
        "#,
        "k.toml",
        Path::new(""),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("k.toml:3:20: `seed_key`: `network.seed` is also the key of axis[1]"),
        "{e}"
    );
    assert!(e.contains("`network.seed` is also given by [set]"), "{e}");
}

#[test]
fn shards_are_round_robin_and_together_are_every_run_once() {
    let (_, sweep) = folder("shards", NETWORKED);
    let runs = sweep.runs();
    let cut = |i| -> Vec<usize> {
        shard(&runs, i, 5)
            .unwrap()
            .iter()
            .map(|r| r.index)
            .collect()
    };
    assert_eq!(cut(1), [0, 5, 10]);
    assert_eq!(cut(2), [1, 6, 11]);
    assert_eq!(cut(3), [2, 7]);
    assert_eq!(cut(4), [3, 8]);
    assert_eq!(cut(5), [4, 9]);
    let mut all: Vec<usize> = (1..=5).flat_map(cut).collect();
    all.sort_unstable();
    assert_eq!(all, (0..12).collect::<Vec<_>>());
    assert!(shard(&runs, 0, 5).is_err());
    assert!(shard(&runs, 6, 5).is_err());
    assert!(shard(&runs, 1, 0).is_err());
}

#[test]
fn rows_are_the_same_bits_on_one_thread_or_two() {
    let (_, sweep) = folder("jobs", NETWORKED);
    let runs = sweep.runs();
    let done = AtomicUsize::new(0);
    let one = sweep::run_all(&sweep, &runs, 1, |_| {
        done.fetch_add(1, Ordering::Relaxed);
    });
    assert_eq!(done.load(Ordering::Relaxed), 12);
    let two = sweep::run_all(&sweep, &runs, 2, |_| {});
    assert_eq!(indices(&two), (0..12).collect::<Vec<_>>());
    assert!(one.iter().all(|r| r.outcome.is_ok()), "{one:?}");
    assert_eq!(results_csv(&sweep, &one), results_csv(&sweep, &two));
    // The replicates differ by their seed: with losses, their runs differ.
    let m = |k: usize| one[k].outcome.as_ref().unwrap().final_e;
    assert_eq!(m(0), m(1), "no loss: the seed changes nothing");
    assert_ne!(m(2), m(3), "losses drawn from different seeds");
    // One run alone is its row of the sweep.
    assert_eq!(sweep::run(&sweep, &runs[3]), one[3]);
}

#[test]
fn results_csv_has_its_header_and_exact_floats() {
    let (_, sweep) = folder(
        "columns",
        r#"
        base = "base.toml"
        [[axis]]
        key = "follower.2.controller"
        values = ["bioinspired", "backstepping"]
        "#,
    );
    let rows = sweep::run_all(&sweep, &sweep.runs(), 2, |_| {});
    let csv = results_csv(&sweep, &rows);
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "index,follower.2.controller,replicate,seed,final_E,max_E,iae_E,final_position_rms,\
         convergence_time,min_separation,final_estimation_position_error,\
         final_estimation_heading_error,final_estimation_speed_error,\
         final_leader_position_error,status,error"
    );
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&first[..4], ["0", "bioinspired", "0", ""]);
    let m = rows[0].outcome.as_ref().unwrap();
    assert_eq!(first[4].parse::<f64>().unwrap(), m.final_e.unwrap());
    assert_eq!(first[4], ryu::Buffer::new().format(m.final_e.unwrap()));
    // Not converged in 1 s: empty.
    assert_eq!(first[8], "");
    assert_eq!(&first[14..], ["ok", ""]);
    assert!(lines.next().unwrap().starts_with("1,backstepping,0,,"));
}

#[test]
fn a_failed_run_is_a_row_with_its_message_and_the_sweep_goes_on() {
    let (_, sweep) = folder(
        "failed",
        r#"
        base = "base.toml"
        [set]
        duration = 0.8
        [[axis]]
        key = "duration"
        values = [0.8, 1.5]
        [[axis]]
        key = "sample"
        values = [0.1, 0.4]
        [[axis]]
        key = "reference.v"
        values = ["3.0", "sqrt(1.2 - t)"]
        "#,
    );
    let rows = sweep::run_all(&sweep, &sweep.runs(), 2, |_| {});
    assert_eq!(rows.len(), 8);
    let status: Vec<&str> = rows.iter().map(|r| r.status()).collect();
    // duration 1.5 with sample 0.4 is not a whole number of samples; with
    // v = sqrt(1.2 − t) the reference's speed is NaN after 1.2 s.
    assert_eq!(
        status,
        ["ok", "ok", "ok", "ok", "ok", "failed", "failed", "failed"]
    );
    let message = |k: usize| rows[k].outcome.as_ref().unwrap_err().clone();
    assert!(
        message(5).contains("the run diverged: command v of the reference robot is not finite"),
        "{}",
        message(5)
    );
    assert!(
        message(6).contains("`duration`: 1.5 is not a whole multiple of sample = 0.4"),
        "{}",
        message(6)
    );
    assert!(!message(6).contains('\n'));
    let csv = results_csv(&sweep, &rows);
    let row6 = csv.lines().nth(7).unwrap();
    assert!(
        row6.starts_with("6,1.5,0.4,3.0,0,,,,,,,,,,,,failed,"),
        "{row6}"
    );
}

#[test]
fn a_resumed_sweep_runs_only_what_is_missing_and_ends_the_same() {
    let (dir, sweep) = folder("resume", NETWORKED);
    let runs = sweep.runs();
    let whole = sweep::run_all(&sweep, &runs, 2, |_| {});
    let expected = results_csv(&sweep, &whole);

    // Interrupted after five runs (not the first five).
    let out = dir.join("out");
    let done: Vec<RunResult> = [0, 3, 4, 9, 11].iter().map(|&k| whole[k].clone()).collect();
    write_results(&out, &sweep, &done).unwrap();
    let (kept, todo) = pending(&sweep, &out, &runs).unwrap();
    assert_eq!(indices(&kept), [0, 3, 4, 9, 11]);
    assert_eq!(kept, done);
    let todo_indices: Vec<usize> = todo.iter().map(|r| r.index).collect();
    assert_eq!(todo_indices, [1, 2, 5, 6, 7, 8, 10]);

    let ran = AtomicUsize::new(0);
    let new = sweep::run_all(&sweep, &todo, 2, |_| {
        ran.fetch_add(1, Ordering::Relaxed);
    });
    assert_eq!(ran.load(Ordering::Relaxed), 7);
    let mut all = kept;
    all.extend(new);
    write_results(&out, &sweep, &all).unwrap();
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(text, expected);
    // Nothing is left; rows read back are the rows.
    let (kept, todo) = pending(&sweep, &out, &runs).unwrap();
    assert!(todo.is_empty());
    assert_eq!(kept, whole);
    // A fresh folder: everything to do.
    let (kept, todo) = pending(&sweep, &dir.join("fresh"), &runs).unwrap();
    assert!(kept.is_empty());
    assert_eq!(todo, runs);
}

#[test]
fn a_folder_of_another_sweep_is_refused_for_resuming() {
    let (dir, sweep) = folder("other-sweep", NETWORKED);
    let other = Sweep::parse(
        &NETWORKED.replace("values = [0.0, 0.25]", "values = [0.0, 0.5]"),
        "other.toml",
        &dir,
    )
    .unwrap();
    let out = dir.join("out");
    write_results(&out, &other, &[]).unwrap();
    let e = pending(&sweep, &out, &sweep.runs()).unwrap_err();
    assert!(
        matches!(&e, ResultsError::Differs { field, .. } if field == "axis[2] (keys or values)"),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("results.json: written by another sweep"),
        "{e}"
    );
}

#[test]
fn shards_written_apart_merge_into_the_unsharded_table() {
    let (dir, sweep) = folder("merge", NETWORKED);
    let runs = sweep.runs();
    let whole = sweep::run_all(&sweep, &runs, 1, |_| {});
    let unsharded = dir.join("whole");
    write_results(&unsharded, &sweep, &whole).unwrap();

    let shards: Vec<PathBuf> = (1..=3)
        .map(|i| {
            let part = shard(&runs, i, 3).unwrap();
            let rows = sweep::run_all(&sweep, &part, 2, |_| {});
            let out = dir.join(format!("shard-{i}"));
            write_results(&out, &sweep, &rows).unwrap();
            out
        })
        .collect();
    // In any order.
    let order = [shards[2].clone(), shards[0].clone(), shards[1].clone()];
    let (definition, rows) = merge(&order).unwrap();
    assert_eq!(&definition, sweep.definition());
    assert!(is_complete(&definition, &rows));
    assert_eq!(indices(&rows), (0..12).collect::<Vec<_>>());
    let merged = dir.join("merged");
    write_results(&merged, &definition, &rows).unwrap();
    for file in ["results.csv", "results.json"] {
        assert_eq!(
            std::fs::read(merged.join(file)).unwrap(),
            std::fs::read(unsharded.join(file)).unwrap(),
            "{file}"
        );
    }

    // Two shards of three: incomplete, and which runs are missing.
    let (definition, rows) = merge(&shards[..2]).unwrap();
    assert!(!is_complete(&definition, &rows));
    assert_eq!(missing(&definition, &rows), [2, 5, 8, 11]);

    // A shard twice: its first run is named.
    let e = merge(&[shards[0].clone(), shards[1].clone(), shards[0].clone()]).unwrap_err();
    assert_eq!(
        e,
        ResultsError::Duplicate {
            index: 0,
            first: shards[0].clone(),
            second: shards[0].clone()
        }
    );
    // Another sweep's folder is named.
    let other = Sweep::parse(&NETWORKED.replace("seed = 7", "seed = 8"), "other", &dir).unwrap();
    let foreign = dir.join("foreign");
    write_results(&foreign, &other, &[]).unwrap();
    let e = merge(&[shards[0].clone(), foreign.clone()]).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: written by another sweep than {}: their seeds differ",
            foreign.display(),
            shards[0].display()
        )
    );
    assert_eq!(merge(&[]), Err(ResultsError::NoFolders));
}

#[test]
fn a_table_of_another_sweep_is_refused_naming_the_file_and_the_column() {
    let (dir, sweep) = folder("header", NETWORKED);
    let path = dir.join("results.csv");
    let rows = sweep::run_all(&sweep, &sweep.runs()[..2], 1, |_| {});
    let good = results_csv(&sweep, &rows);

    std::fs::write(&path, good.replacen("network.loss", "network.latency", 1)).unwrap();
    let e = read_results(&path, &sweep).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: column 3 is `network.latency`, but the sweep's column 3 is `network.loss`: \
             this table is not this sweep's",
            path.display()
        )
    );
    std::fs::write(&path, good.replacen(",status,error", ",status", 1)).unwrap();
    let e = read_results(&path, &sweep).unwrap_err();
    assert!(
        matches!(&e, ResultsError::Header { column: 17, found, expected, .. }
            if found == "missing" && expected == "`error`"),
        "{e}"
    );
    // A row whose values are not its index's run.
    std::fs::write(
        &path,
        good.replacen("\n1,10.0,0.0,1,", "\n1,15.0,0.0,1,", 1),
    )
    .unwrap();
    let e = read_results(&path, &sweep).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:3: `estimator.alpha`: \"15.0\", but run 1 of the sweep has \"10.0\"",
            path.display()
        )
    );
    std::fs::write(&path, good.replacen(",ok,\n", ",ok\n", 1)).unwrap();
    let e = read_results(&path, &sweep).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:2: 16 cells, but the header has 17 columns",
            path.display()
        )
    );
    std::fs::write(&path, &good).unwrap();
    assert_eq!(read_results(&path, &sweep).unwrap(), rows);
}

#[test]
fn a_bad_sweep_file_gets_every_problem_at_once_with_file_key_and_reason() {
    let text = r#"base = "base.toml"
replicates = 3
colour = "blue"
[set]
estimator.alpha = -1.0
[[axis]]
key = "estimator.beta"
values = []
[[axis]]
key = "shunting.a"
linspace = [0.0, 1.0, 0]
[[axis]]
key = "estimator.beta"
values = [1.0]
[[axis]]
key = "leader.gains"
random = { dist = "uniform", low = 2.0, count = 3, mean = 1.0 }
"#;
    let dir = common::scratch("sweep", "errors");
    std::fs::write(dir.join("base.toml"), common::BASE).unwrap();
    let e = Sweep::parse(text, "bad.toml", &dir).unwrap_err();
    let expected = "invalid sweep bad.toml: 7 problems
  bad.toml:2:14: `replicates`: replicates = 3 needs `seed_key`, the scenario key each run's seed is written to (such as \"network.seed\"): without it the replicates of a grid point would be the same run
  bad.toml:3:1: `colour`: unknown key `colour`, expected one of `base`, `seed`, `replicates`, `seed_key`, `set`, `axis`
  bad.toml:8:10: `axis[1].values`: no values: an axis needs at least one
  bad.toml:11:23: `axis[2].linspace[3]`: count must be at least 1, found 0
  bad.toml:13:7: `axis[3].key`: `estimator.beta` is already the key of axis[1]: give each key one axis
  bad.toml:17:10: `axis[4].random.high`: missing: dist = \"uniform\" needs `high`
  bad.toml:17:52: `axis[4].random.mean`: `mean` is a key of dist = \"normal\", not of dist = \"uniform\"";
    assert_eq!(e.to_string(), expected);
}

#[test]
fn values_the_base_refuses_are_named_with_their_axis_and_value() {
    let dir = common::scratch("sweep", "refused");
    std::fs::write(dir.join("base.toml"), common::BASE).unwrap();
    let parse = |text: &str| Sweep::parse(text, "s.toml", &dir).unwrap_err().to_string();

    // [set] is validated on the base, at its entry.
    let e = parse("base = \"base.toml\"\n[set]\nestimator.alpha = -1.0\n");
    assert_eq!(
        e,
        "invalid sweep s.toml: 1 problem
  s.toml:3:19: `set.estimator.alpha`: the base with [set] applied is invalid: `estimator.alpha`: must be positive, found -1"
    );
    // Each value of each axis, once, on the base with [set].
    let e = parse(
        r#"base = "base.toml"
[[axis]]
key = "estimator.alpha"
values = [5.0, -2.0, "2*pi"]
[[axis]]
key = "shunting.b"
linspace = [1.0, -1.0, 3]
[[axis]]
key = "estimator.alpah"
values = [1.0, 2.0]
[[axis]]
key = "follower.4.gains"
values = [[1.0, 1.0, 1.0]]
"#,
    );
    assert_eq!(
        e,
        "invalid sweep s.toml: 5 problems
  s.toml:4:16: `axis[1].values[2]`: estimator.alpha = -2.0: `estimator.alpha`: must be positive, found -2
  s.toml:7:12: `axis[2].linspace`: value 2 of 3, shunting.b = 0.0: `shunting.b`: must be positive, found 0
  s.toml:7:12: `axis[2].linspace`: value 3 of 3, shunting.b = -1.0: `shunting.b`: must be positive, found -1
  s.toml:9:7: `axis[3].key`: the base refuses every one of its 2 values: `estimator.alpah`: unknown field `alpah`, expected one of `mode`, `xi`, `alpha`, `beta`, `sign_width`
  s.toml:13:11: `axis[4].values[1]`: follower.4.gains = [1.0, 1.0, 1.0]: `follower.4.gains`: `follower` has 3 element(s), there is no number 4 (counted from 1)"
    );
    // A base that is neither a file nor a preset; a seed key the base refuses.
    let e = parse("base = \"nope.toml\"\n");
    assert!(
        e.contains("s.toml:1:8: `base`: \"nope.toml\" is neither a scenario file"),
        "{e}"
    );
    let e = parse("base = \"base.toml\"\nseed_key = \"network.seed\"\n");
    assert!(
        e.contains("s.toml:2:12: `seed_key`: the base refuses a seed there (network.seed = "),
        "{e}"
    );
    assert!(
        e.contains("`network.period`: missing: this key is required"),
        "{e}"
    );
    // Syntax errors stop at once, located.
    let e = parse("base = \"base.toml\"\n[[axis]\n");
    assert!(
        e.starts_with("invalid sweep s.toml: 1 problem\n  s.toml:2:"),
        "{e}"
    );
}

#[test]
fn random_axes_are_drawn_from_the_sweep_seed() {
    let text = |seed: u64| {
        format!(
            r#"
            base = "paper-formation"
            seed = {seed}
            [set]
            duration = 0.05
            [[axis]]
            key = "estimator.alpha"
            random = {{ dist = "uniform", low = 5.0, high = 25.0, count = 4 }}
            [[axis]]
            key = "estimator.beta"
            random = {{ dist = "normal", mean = 5.0, std = 0.5, count = 2 }}
            "#
        )
    };
    let parse = |seed| Sweep::parse(&text(seed), "r.toml", Path::new("")).unwrap();
    let a = parse(3);
    assert_eq!(a.run_count(), 8);
    let alpha = floats(&a.axes()[0].values);
    assert_eq!(
        alpha,
        formation::sweep::seeds::draw(
            3,
            0,
            formation::sweep::seeds::Distribution::Uniform {
                low: 5.0,
                high: 25.0
            },
            4
        )
    );
    assert!(alpha.iter().all(|x| (5.0..25.0).contains(x)));
    let beta = floats(&a.axes()[1].values);
    assert_eq!(
        beta,
        formation::sweep::seeds::draw(
            3,
            1,
            formation::sweep::seeds::Distribution::Normal {
                mean: 5.0,
                std: 0.5
            },
            2
        )
    );
    assert_eq!(parse(3), a, "the same seed draws the same values");
    assert_ne!(floats(&parse(4).axes()[0].values), alpha);
    // No seed_key: runs have no seed.
    assert!(a.runs().iter().all(|r| r.seed.is_none()));
}

#[test]
fn values_of_the_wrong_type_are_named() {
    let text = r#"base = 5
seed = 1.5
seed_key = "a..b"
set = 3
[axis]
key = "x"
"#;
    let e = Sweep::parse(text, "t.toml", Path::new(""))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "invalid sweep t.toml: 5 problems
  t.toml:1:8: `base`: expected a string (a preset name or a scenario file), found an integer
  t.toml:2:8: `seed`: expected a plain integer, found a float
  t.toml:3:12: `seed_key`: \"a..b\" is not a key (parts separated by dots, none empty)
  t.toml:4:7: `set`: expected a table of scenario keys, found an integer
  t.toml:5:1: `axis`: expected an array of tables (one `[[axis]]` per axis), found a table"
    );
    let e = Sweep::parse(
        "base = \"paper-formation\"\n[[axis]]\nkey = \"duration\"\nvalues = 1.0\nlinspace = [0, 1, 2]\n[[axis]]\nvalue = [1]\n",
        "t.toml",
        Path::new(""),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "invalid sweep t.toml: 4 problems
  t.toml:5:12: `axis[1].linspace`: give one of `values`, `linspace` or `random`, not both `values` and `linspace`
  t.toml:6:1: `axis[2].key`: missing: this key is required (the scenario key the axis varies)
  t.toml:6:1: `axis[2]`: missing: give its values with one of `values`, `linspace` or `random`
  t.toml:7:1: `axis[2].value`: unknown key `value`, expected one of `key`, `values`, `linspace`, `random`"
    );
}
