//! End-to-end tests of the `formation` binary: how it reports an invalid
//! scenario (docs/scenario-format.md §5; the loader's checks themselves are
//! tested in crates/formation/tests/scenario_validation.rs), the output files
//! (docs/scenario-format.md §6) and the exit statuses (0 success, 1 a run that
//! failed, 2 invalid input).
//!
//! Every scenario is derived from [`common::BASE`] by text substitution, so
//! each case differs from a known-valid file in exactly the way its label says.

#[path = "../../formation/tests/common/mod.rs"]
mod common;

use common::{
    BASE, Invalid, edit, head, in_follower, insert_after, invalid, leader_only, remove_section,
};
use serde_json::Value;
use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The built-in presets, in the order `formation presets` lists them.
const PRESETS: [&str; 9] = [
    "paper-leader-tracking",
    "paper-formation",
    "paper-comparison-global",
    "paper-comparison-distributed",
    "paper-formation-10hz",
    "turtlebot3-formation",
    "formation-swap",
    "obstacle-field",
    "robotarium-swap",
];

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// A scratch folder under the system temp dir, unique to this process and
/// test, removed when dropped (also when the test fails).
struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new(test: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("formation-cli-test-{}-{test}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create the scratch folder");
        Self { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Writes `contents` to `name` in the scratch folder; returns its path.
    fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let path = self.path(name);
        fs::write(&path, contents).expect("write a scenario file");
        path
    }

    /// Runs `formation ARGS` with the scratch folder as working directory, so a
    /// default `out/` folder could only ever appear in there.
    fn formation(&self, args: &[&str]) -> Run {
        let output = Command::new(env!("CARGO_BIN_EXE_formation"))
            .args(args)
            .current_dir(&self.dir)
            .env("RUST_BACKTRACE", "0")
            .output()
            .expect("start the formation binary");
        Run {
            args: args.join(" "),
            status: output.status.code(),
            stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.dir);
    }
}

/// What one invocation of the binary did.
struct Run {
    args: String,
    status: Option<i32>,
    stdout: String,
    stderr: String,
}

impl Run {
    /// For assertion messages; long outputs are cut.
    fn describe(&self) -> String {
        format!(
            "`formation {}` exited with {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
            cut(&self.args, 300),
            self.status,
            cut(&self.stdout, 2000),
            cut(&self.stderr, 2000)
        )
    }

    fn assert_status(&self, status: i32) -> &Self {
        assert_eq!(self.status, Some(status), "{}", self.describe());
        self
    }

    fn assert_stdout(&self, needle: &str) -> &Self {
        assert!(
            self.stdout.contains(needle),
            "stdout lacks {needle:?}\n{}",
            self.describe()
        );
        self
    }

    fn assert_stderr(&self, needle: &str) -> &Self {
        assert!(
            self.stderr.contains(needle),
            "stderr lacks {needle:?}\n{}",
            self.describe()
        );
        self
    }

    fn assert_no_panic(&self) -> &Self {
        assert!(
            !self.stderr.contains("panicked"),
            "the binary panicked\n{}",
            self.describe()
        );
        self
    }
}

fn cut(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_owned()
    } else {
        let head: String = s.chars().take(max).collect();
        format!("{head}… ({} bytes in all)", s.len())
    }
}

fn arg(p: &Path) -> &str {
    p.to_str().expect("the temp dir path is UTF-8")
}

/// Checks that `formation check` and `formation run --out` both reject the
/// case with status 2, name the file and every expected key, do not panic and
/// create no output folder. `Err` describes every way it fell short.
fn rejected(scratch: &Scratch, number: usize, case: &Invalid) -> Result<(), String> {
    let file = scratch.write(&format!("case-{number:02}.toml"), &case.text);
    let out = scratch.path(&format!("out-{number:02}"));
    let mut problems = Vec::new();
    for args in [
        vec!["check", arg(&file)],
        vec!["run", arg(&file), "--out", arg(&out)],
    ] {
        let run = scratch.formation(&args);
        let mut wrong = Vec::new();
        if run.status != Some(2) {
            wrong.push(format!("exit status {:?}, expected 2", run.status));
        }
        if !run.stderr.contains(arg(&file)) {
            wrong.push("stderr does not name the file".to_owned());
        }
        for key in case.expect {
            if !run.stderr.contains(key) {
                wrong.push(format!("stderr lacks {key:?}"));
            }
        }
        if run.stderr.contains("panicked") {
            wrong.push("panicked".to_owned());
        }
        if !wrong.is_empty() {
            problems.push(format!("{}: {}", wrong.join("; "), run.describe()));
        }
    }
    if out.exists() {
        problems.push(format!("{} was created", out.display()));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "case {number} ({}): {}",
            case.label,
            problems.join("\n")
        ))
    }
}

/// Asserts that every case is rejected as [`rejected`] checks.
fn assert_all_rejected(test: &str, cases: &[Invalid]) {
    let scratch = Scratch::new(test);
    common::assert_all_rejected(cases, |number, case| rejected(&scratch, number, case));
}

/// The header and the rows of a CSV file of numbers.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).expect("read the CSV file");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|line| {
            line.split(',')
                .map(|x| {
                    x.parse::<f64>()
                        .unwrap_or_else(|_| panic!("{x:?} is not a number"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(path).expect("read summary.json"))
        .expect("summary.json is JSON")
}

fn keys(v: &Value) -> BTreeSet<String> {
    v.as_object()
        .unwrap_or_else(|| panic!("{v} is not an object"))
        .keys()
        .cloned()
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// The files in `dir` (none if it does not exist).
fn files_in(dir: &Path) -> BTreeSet<String> {
    match fs::read_dir(dir) {
        Ok(entries) => entries
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect(),
        Err(_) => BTreeSet::new(),
    }
}

/// The summary keys (docs/scenario-format.md §6).
const TOP_KEYS: [&str; 11] = [
    "scenario",
    "duration",
    "dt",
    "steps",
    "followers",
    "leader",
    "formation",
    "estimation",
    "per_follower",
    "min_separation",
    "wall_time_s",
];
const LEADER_KEYS: [&str; 7] = [
    "final_position_error",
    "final_heading_error",
    "max_position_error",
    "peak_linear_accel",
    "peak_angular_accel",
    "initial_v",
    "initial_omega",
];
const FORMATION_KEYS: [&str; 5] = [
    "final_E",
    "max_E",
    "iae_E",
    "final_position_rms",
    "convergence_time",
];
const ESTIMATION_KEYS: [&str; 3] = [
    "final_max_position_error",
    "final_max_heading_error",
    "final_max_speed_error",
];
const FOLLOWER_KEYS: [&str; 10] = [
    "id",
    "final_position_error",
    "final_heading_error",
    "final_estimation_error",
    "peak_linear_accel",
    "peak_angular_accel",
    "initial_v",
    "initial_omega",
    "max_abs_v",
    "max_abs_omega",
];

/// Runs `formation run FILE --out DIR --no-figures`, expecting success; returns
/// the folder.
fn run_ok(scratch: &Scratch, name: &str, text: &str) -> (PathBuf, Run) {
    run_ok_with(scratch, name, text, &[])
}

/// [`run_ok`] with more arguments.
fn run_ok_with(scratch: &Scratch, name: &str, text: &str, more: &[&str]) -> (PathBuf, Run) {
    let file = scratch.write(&format!("{name}.toml"), text);
    let out = scratch.path(&format!("{name}-out"));
    let mut args = vec!["run", arg(&file), "--out", arg(&out), "--no-figures"];
    args.extend_from_slice(more);
    let run = scratch.formation(&args);
    run.assert_status(0).assert_no_panic();
    assert_eq!(
        files_in(&out),
        set(&[
            "report.html",
            "scenario.toml",
            "summary.json",
            "timeseries.csv"
        ]),
        "the output folder holds exactly the outputs and the report"
    );
    assert_eq!(
        fs::read_to_string(out.join("scenario.toml")).unwrap(),
        text,
        "the scenario as run"
    );
    (out, run)
}

#[test]
fn run_draws_the_figures_in_the_formats_asked_for() {
    let scratch = Scratch::new("run_draws_the_figures_in_the_formats_asked_for");
    let file = scratch.write("base.toml", BASE);
    let out = scratch.path("out");
    let run = scratch.formation(&["run", arg(&file), "--out", arg(&out), "--formats", "png"]);
    run.assert_status(0)
        .assert_no_panic()
        .assert_stdout("report.html");
    let files = files_in(&out);
    for stem in [
        "trajectories",
        "leader_tracking_errors",
        "leader_velocities",
        "estimates",
        "estimation_errors",
        "formation_errors",
        "speed_estimates",
        "speed_estimation_errors",
        "follower_velocities",
        "formation_error_total",
    ] {
        assert!(
            files.contains(&format!("{stem}.png")),
            "no {stem}.png in {files:?}"
        );
        assert!(
            !files.contains(&format!("{stem}.svg")),
            "{stem}.svg was not asked for"
        );
    }
    assert!(files.iter().all(|f| !f.ends_with(".partial")), "{files:?}");
    let bad = scratch.formation(&["run", arg(&file), "--out", arg(&out), "--formats", "gif"]);
    bad.assert_status(2).assert_stderr("gif");
}

#[test]
fn quiet_prints_nothing() {
    let scratch = Scratch::new("quiet_prints_nothing");
    let file = scratch.write("base.toml", BASE);
    let out = scratch.path("out");
    let run = scratch.formation(&[
        "run",
        arg(&file),
        "--out",
        arg(&out),
        "--quiet",
        "--no-figures",
    ]);
    run.assert_status(0);
    assert_eq!(run.stdout, "");
    assert_eq!(run.stderr, "");
    assert!(out.join("summary.json").is_file());
}

#[test]
fn compare_writes_the_table_and_both_runs_figures() {
    let scratch = Scratch::new("compare_writes_the_table_and_both_runs_figures");
    let file = scratch.write("base.toml", BASE);
    let global = scratch.write(
        "global.toml",
        edit(
            &edit(BASE, "name = \"base\"", "name = \"global\""),
            "mode = \"distributed\"",
            "mode = \"global\"",
        ),
    );
    let out = scratch.path("cmp");
    let run = scratch.formation(&["compare", arg(&file), arg(&global), "--out", arg(&out)]);
    run.assert_status(0)
        .assert_no_panic()
        .assert_stdout("metrics.md");
    let table = fs::read_to_string(out.join("metrics.md")).unwrap();
    assert!(
        table.contains("| metric | unit | base | global |"),
        "{table}"
    );
    let mode = table
        .lines()
        .find(|l| l.starts_with("| mode |"))
        .unwrap_or_default();
    assert!(mode.ends_with("| distributed | global |"), "{table}");
    assert_eq!(
        table.lines().count(),
        23,
        "header, rule, mode and 20 metrics:\n{table}"
    );
    let csv = fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(csv.starts_with("metric,unit,base,global"), "{csv}");
    for f in [
        "compare_formation_error_total.png",
        "compare_trajectories.svg",
        "report.html",
    ] {
        assert!(out.join(f).is_file(), "no {f}");
    }
    // Both runs were run into the comparison's folder and can be compared again.
    let again = scratch.formation(&[
        "compare",
        arg(&out.join("runs/base")),
        arg(&out.join("runs/global")),
        "--out",
        arg(&scratch.path("cmp2")),
        "--formats",
        "svg",
    ]);
    again.assert_status(0);
    let same = scratch.formation(&[
        "compare",
        arg(&file),
        arg(&file),
        "--out",
        arg(&scratch.path("cmp3")),
    ]);
    same.assert_status(2).assert_stderr("two runs are named");
}

/// Asserts the time column is 0, sample, …, duration.
fn assert_times(rows: &[Vec<f64>], count: usize, sample: f64) {
    assert_eq!(rows.len(), count, "number of data rows");
    for (k, row) in rows.iter().enumerate() {
        let t = k as f64 * sample;
        assert!(
            (row[0] - t).abs() < 1e-12,
            "row {k}: t = {}, expected {t}",
            row[0]
        );
    }
}

// ---------------------------------------------------------------------------
// 1. Invalid scenarios: exit status 2, the message, nothing written
// ---------------------------------------------------------------------------

#[test]
fn invalid_scenarios_exit_2_and_write_nothing() {
    assert_all_rejected(
        "invalid_scenarios_exit_2_and_write_nothing",
        &[
            invalid(
                "malformed TOML: an unclosed table header",
                edit(BASE, "[leader]\n", "[leader\n"),
                &[":12:"],
            ),
            invalid(
                "a value out of range: a follower gain < 0",
                in_follower(
                    BASE,
                    3,
                    "gains = [2.0, 3.0, 5.0]",
                    "gains = [-2.0, 3.0, 5.0]",
                ),
                &["`follower[3].gains[1]`"],
            ),
            invalid(
                "a graph that violates Assumption 2: follower 3 cut off",
                edit(BASE, "edges = [[1, 2], [2, 3]]", "edges = [[1, 2]]"),
                &["`topology`", "{3}", "not connected"],
            ),
        ],
    );
}

#[test]
fn every_problem_is_listed_with_its_file_line_and_column() {
    let scratch = Scratch::new("every_problem_is_listed_with_its_file_line_and_column");
    let text = edit(BASE, "dt = 0.01", "dt = inf");
    let text = in_follower(
        &text,
        2,
        "gains = [2.0, 3.0, 5.0]",
        "gains = [2.0, -3.5, 5.0]",
    );
    let text = insert_after(
        &text,
        "edges = [[1, 2], [2, 3]]",
        "edge_weights = [1.0, -2.5]",
    );
    let file = scratch.write("several.toml", &text);
    let out = scratch.path("out");
    // Lines and columns by hand: `dt = inf` is line 4, `inf` at column 6; the
    // second follower's gains are line 41, the inserted edge weights line 53.
    let expected = format!(
        "error: invalid scenario {f}: 3 problems\n\
         \x20 {f}:4:6: `dt`: inf is not a finite number\n\
         \x20 {f}:41:15: `follower[2].gains[2]`: must be positive, found -3.5\n\
         \x20 {f}:53:22: `topology.edge_weights[2]`: must be positive, found -2.5\n",
        f = arg(&file)
    );
    for args in [
        vec!["check", arg(&file)],
        vec!["run", arg(&file), "--out", arg(&out)],
    ] {
        let run = scratch.formation(&args);
        run.assert_status(2);
        assert_eq!(run.stderr, expected, "{}", run.describe());
    }
    assert!(!out.exists(), "{} was created", out.display());
}

#[test]
fn garbage_exits_2_without_a_panic() {
    let scratch = Scratch::new("garbage_exits_2_without_a_panic");
    for (name, bytes) in [
        ("binary.toml", vec![0xff, 0xfe, 0xc0, 0x80]),
        ("empty.toml", Vec::new()),
    ] {
        let file = scratch.write(name, bytes);
        scratch
            .formation(&["check", arg(&file)])
            .assert_status(2)
            .assert_no_panic()
            .assert_stderr(arg(&file));
    }
}

// ---------------------------------------------------------------------------
// 2. `formation check` output
// ---------------------------------------------------------------------------

/// The root of `f` in `[lo, hi]` by bisection (`f(lo)` and `f(hi)` differ in sign).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(f(lo) * f(hi) < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn check_prints_the_facts_of_the_graph() {
    // H for the path 1–2–3 with leader → 1, unit weights: [[2,-1,0],[-1,2,-1],[0,-1,1]],
    // characteristic polynomial λ³ − 5λ² + 6λ − 1.
    let p = |l: f64| l * l * l - 5.0 * l * l + 6.0 * l - 1.0;
    let lo = bisect(p, 0.0, 0.5);
    let hi = bisect(p, 3.0, 4.0);
    assert_eq!(format!("{lo:.6}"), "0.198062");
    assert_eq!(format!("{hi:.6}"), "3.246980");

    let scratch = Scratch::new("check_prints_the_facts_of_the_graph");
    let file = scratch.write("base.toml", BASE);
    scratch
        .formation(&["check", arg(&file)])
        .assert_status(0)
        .assert_stdout("base: valid")
        .assert_stdout("1 s at dt = 0.01 s (100 steps)")
        .assert_stdout("followers: 3")
        .assert_stdout("links: 2 (1-2, 2-3)")
        .assert_stdout("hears the leader: 1\n")
        .assert_stdout(&format!("lambda_min = {lo:.6}"))
        .assert_stdout(&format!("lambda_max = {hi:.6}"))
        .assert_stdout("Assumption 2: holds");
    assert!(
        !scratch.path("out").exists(),
        "check must not write an output folder"
    );
}

#[test]
fn check_prints_the_mode_and_the_weights() {
    let scratch = Scratch::new("check_prints_the_mode_and_the_weights");
    let text = edit(BASE, "mode = \"distributed\"", "mode = \"global\"");
    let text = insert_after(&text, "leader = [1]", "leader_weights = [2.0]");
    let text = insert_after(
        &text,
        "edges = [[1, 2], [2, 3]]",
        "edge_weights = [0.5, 3.0]",
    );
    let file = scratch.write("weights.toml", text);
    scratch
        .formation(&["check", arg(&file)])
        .assert_status(0)
        .assert_stdout("base: valid")
        .assert_stdout("followers: 3")
        .assert_stdout("mode: global information")
        .assert_stdout("links: 2 (1-2 (weight 0.5), 2-3 (weight 3))")
        .assert_stdout("hears the leader: 1 (weight 2)");
}

/// With a `[network]` section `check` prints the agents' margins at its period
/// (docs/method.md §9); at 0.1 s they are all stable, at 0.2 s the pose
/// estimators' team iteration is not, at 0.25 s no heading loop is either, and
/// it says so. Without one it prints none of it.
#[test]
fn check_prints_the_sampled_margins_and_warns_for_a_long_period() {
    let scratch = Scratch::new("check_prints_the_sampled_margins");
    let plain = scratch.formation(&["check", arg(&scratch.write("plain.toml", BASE))]);
    plain.assert_status(0);
    assert!(
        !plain.stdout.contains("sampled-data") && !plain.stdout.contains("warning"),
        "{}",
        plain.describe()
    );
    let at = |period: &str| {
        let text = format!("{BASE}\n[network]\nperiod = {period}\n");
        let file = scratch.write(&format!("sampled-{period}.toml"), text);
        scratch.formation(&["check", arg(&file)])
    };
    // By hand: d = (2, 2, 1), α = 20, ξ = 1, P = 0.1: e^{−4}, e^{−2}, e^{−0.1};
    // Euler |1 − 4| = 3, |1 − 2| = 1. v* = max of 3.25 − 0.25 cos(0.24 t) on the
    // samples t = 0, 0.1, …, 1: at t = 1.
    let v_star = 3.25 - 0.25 * 0.24f64.cos();
    let run = at("0.1");
    run.assert_status(0)
        .assert_stdout("sampled-data agents every 0.1 s")
        .assert_stdout(&format!(
            "follower 1: pose e^(-xi P) = {:.6}, speed e^(-alpha d P) = {:.6} (Euler 3.000000)",
            (-0.1f64).exp(),
            (-4.0f64).exp()
        ))
        .assert_stdout(&format!(
            "follower 3: pose e^(-xi P) = {:.6}, speed e^(-alpha d P) = {:.6} (Euler 1.000000)",
            (-0.1f64).exp(),
            (-2.0f64).exp()
        ))
        .assert_stdout("speed estimators, team iteration (I - G) + G D^-1 A: spectral radius 0.")
        .assert_stdout("pose estimators with the published rates")
        .assert_stdout(&format!("heading loops at v* = {v_star:.6} m/s"))
        .assert_stdout("    leader: spectral radius 0.")
        .assert_stdout("    follower 3: spectral radius 0.");
    assert!(!run.stdout.contains("warning"), "{}", run.describe());
    // At 0.2 s the pose estimators' iteration is not stable (ξP = 0.2), the
    // heading loops still are at this reference speed.
    let run = at("0.2");
    run.assert_status(0)
        .assert_stdout("warning: the pose estimators' team iteration is unstable at P = 0.2 s");
    assert!(
        !run.stdout.contains("warning: leader") && !run.stdout.contains("warning: follower"),
        "{}",
        run.describe()
    );
    // At 0.25 s every heading loop is past its margin, each robot named.
    let run = at("0.25");
    for robot in ["leader", "follower 1", "follower 2", "follower 3"] {
        run.assert_stdout(&format!(
            "warning: {robot}: the period 0.25 s is too long for its heading loop (spectral radius 1."
        ));
    }
}

// ---------------------------------------------------------------------------
// 3. Presets and unknown names
// ---------------------------------------------------------------------------

#[test]
fn presets_lists_every_preset() {
    let scratch = Scratch::new("presets_lists_every_preset");
    let run = scratch.formation(&["presets"]);
    run.assert_status(0);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(lines.len(), PRESETS.len(), "{}", run.describe());
    for (line, name) in lines.iter().zip(PRESETS) {
        let first = line.split_whitespace().next().unwrap_or("");
        assert_eq!(first, name, "{}", run.describe());
    }
}

#[test]
fn every_preset_prints_a_valid_scenario() {
    let scratch = Scratch::new("every_preset_prints_a_valid_scenario");
    for name in PRESETS {
        let run = scratch.formation(&["preset", name]);
        run.assert_status(0);
        let file = scratch.write(&format!("{name}.toml"), &run.stdout);
        scratch
            .formation(&["check", arg(&file)])
            .assert_status(0)
            .assert_stdout(&format!("{name}: valid"));
        // The preset by name, too.
        scratch.formation(&["check", name]).assert_status(0);
    }
    assert!(!scratch.path("out").exists());
}

#[test]
fn unknown_presets_and_missing_files_exit_2() {
    let scratch = Scratch::new("unknown_presets_and_missing_files_exit_2");
    let run = scratch.formation(&["preset", "nope"]);
    run.assert_status(2).assert_stderr("nope");
    for name in PRESETS {
        run.assert_stderr(name);
    }
    for args in [
        ["run", "nope"],
        ["run", "missing.toml"],
        ["check", "nope"],
        ["check", "missing.toml"],
    ] {
        scratch
            .formation(&args)
            .assert_status(2)
            .assert_no_panic()
            .assert_stderr(args[1]);
    }
    assert_eq!(
        files_in(&scratch.dir),
        BTreeSet::new(),
        "nothing may be written (no default out/ folder)"
    );
}

// ---------------------------------------------------------------------------
// 4. Outputs of a run
// ---------------------------------------------------------------------------

/// The time series header for three followers (docs/scenario-format.md §6),
/// by hand.
const HEADER_3: [&str; 39] = [
    "t",
    "ref_x",
    "ref_y",
    "ref_theta",
    "ref_v",
    "ref_omega", //
    "r0_x",
    "r0_y",
    "r0_theta",
    "r0_v",
    "r0_omega", //
    "r1_x",
    "r1_y",
    "r1_theta",
    "r1_v",
    "r1_omega", //
    "r2_x",
    "r2_y",
    "r2_theta",
    "r2_v",
    "r2_omega", //
    "r3_x",
    "r3_y",
    "r3_theta",
    "r3_v",
    "r3_omega", //
    "r1_xhat",
    "r1_yhat",
    "r1_thetahat",
    "r1_vhat", //
    "r2_xhat",
    "r2_yhat",
    "r2_thetahat",
    "r2_vhat", //
    "r3_xhat",
    "r3_yhat",
    "r3_thetahat",
    "r3_vhat", //
    "E",
];

#[test]
fn run_writes_the_timeseries_and_the_summary() {
    let scratch = Scratch::new("run_writes_the_timeseries_and_the_summary");
    let (out, run) = run_ok(&scratch, "base", BASE);

    let (header, rows) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(header, HEADER_3);
    assert_times(&rows, 11, 0.1);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), header.len(), "row {k} has {} fields", row.len());
        assert!(row.iter().all(|x| x.is_finite()), "row {k}: {row:?}");
    }
    // v_r(0) = 3.25 − 0.25 cos 0 = 3.
    assert_eq!(rows[0][4], 3.0, "ref_v at t = 0");

    let s = read_json(&out.join("summary.json"));
    assert_eq!(keys(&s), set(&TOP_KEYS));
    assert_eq!(keys(&s["leader"]), set(&LEADER_KEYS));
    assert_eq!(keys(&s["formation"]), set(&FORMATION_KEYS));
    assert_eq!(keys(&s["estimation"]), set(&ESTIMATION_KEYS));
    let per = s["per_follower"]
        .as_array()
        .expect("per_follower is an array");
    assert_eq!(per.len(), 3);
    for (i, f) in per.iter().enumerate() {
        assert_eq!(keys(f), set(&FOLLOWER_KEYS), "per_follower[{i}]");
        assert_eq!(f["id"], i + 1);
    }
    assert_eq!(s["scenario"], "base");
    assert_eq!(s["duration"], 1.0);
    assert_eq!(s["dt"], 0.01);
    assert_eq!(s["steps"], 100);
    assert_eq!(s["followers"], 3);
    assert!(s["min_separation"].as_f64().is_some_and(|d| d > 0.0));

    // The last row's E is the summary's final E; stdout shows it and both paths.
    let final_e = s["formation"]["final_E"]
        .as_f64()
        .expect("final_E is a number");
    let last_e = rows[10][38];
    assert!(
        (last_e - final_e).abs() <= 1e-12 * final_e.abs().max(1.0),
        "E at t = 1 is {last_e}, final_E is {final_e}"
    );
    run.assert_stdout("final E")
        .assert_stdout(&format!("{final_e:.4}"))
        .assert_stdout(&out.join("timeseries.csv").display().to_string())
        .assert_stdout(&out.join("summary.json").display().to_string());
}

#[test]
fn run_in_global_mode_has_no_estimation_summary() {
    let scratch = Scratch::new("run_in_global_mode_has_no_estimation_summary");
    let text = edit(BASE, "mode = \"distributed\"", "mode = \"global\"");
    let text = remove_section(&text, "[topology]", 1);
    let (out, _) = run_ok(&scratch, "global", &text);

    let (header, rows) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(header, HEADER_3);
    assert_times(&rows, 11, 0.1);
    // In global mode the estimate columns are the leader's true x, y, θ, v.
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in &rows {
        for i in 1..=3 {
            for (truth, estimate) in [
                ("x", "xhat"),
                ("y", "yhat"),
                ("theta", "thetahat"),
                ("v", "vhat"),
            ] {
                assert_eq!(
                    row[col(&format!("r{i}_{estimate}"))],
                    row[col(&format!("r0_{truth}"))],
                    "r{i}_{estimate} at t = {}",
                    row[0]
                );
            }
        }
    }

    let s = read_json(&out.join("summary.json"));
    let mut top = set(&TOP_KEYS);
    top.remove("estimation");
    assert_eq!(keys(&s), top);
    assert_eq!(keys(&s["formation"]), set(&FORMATION_KEYS));
    for f in s["per_follower"].as_array().expect("per_follower") {
        assert_eq!(keys(f), set(&FOLLOWER_KEYS));
        assert_eq!(f["final_estimation_error"], 0.0);
    }
}

#[test]
fn run_without_followers_has_only_the_leader() {
    let scratch = Scratch::new("run_without_followers_has_only_the_leader");
    let (out, run) = run_ok(&scratch, "alone", &leader_only());
    run.assert_stdout("leader only");

    let (header, rows) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(header, LEADING);
    assert_times(&rows, 11, 0.1);

    let s = read_json(&out.join("summary.json"));
    assert_eq!(
        keys(&s),
        set(&[
            "scenario",
            "duration",
            "dt",
            "steps",
            "followers",
            "leader",
            "min_separation",
            "wall_time_s"
        ])
    );
    assert_eq!(keys(&s["leader"]), set(&LEADER_KEYS));
    assert_eq!(s["followers"], 0);
    assert!(
        s["min_separation"].is_null(),
        "min_separation: {}",
        s["min_separation"]
    );
}

#[test]
fn the_reference_speed_follows_its_expression_of_t() {
    let scratch = Scratch::new("the_reference_speed_follows_its_expression_of_t");
    let text = edit(
        BASE,
        "v = \"3.25 - 0.25*cos(0.24*t)\"",
        "v = \"2 + 0.1*sin(t)\"",
    );
    let (out, _) = run_ok(&scratch, "sine", &text);
    let (_, rows) = read_csv(&out.join("timeseries.csv"));
    for row in &rows {
        let expected = 2.0 + 0.1 * row[0].sin();
        assert!(
            (row[4] - expected).abs() < 1e-12,
            "ref_v at t = {}: {}",
            row[0],
            row[4]
        );
    }
}

// ---------------------------------------------------------------------------
// 5. Runs that fail midway
// ---------------------------------------------------------------------------

/// The time in "… at t = <time> s …".
fn failure_time(stderr: &str) -> Option<f64> {
    let rest = &stderr[stderr.find("t = ")? + 4..];
    rest.split_whitespace().next()?.parse().ok()
}

fn assert_run_fails(test: &str, text: &str, near: f64) {
    let scratch = Scratch::new(test);
    let file = scratch.write("fails.toml", text);
    let out = scratch.path("out");
    let run = scratch.formation(&["run", arg(&file), "--out", arg(&out)]);
    run.assert_status(1)
        .assert_no_panic()
        .assert_stderr("the run diverged: ")
        .assert_stderr("not finite");
    assert!(
        ["reference", "leader", "follower"]
            .iter()
            .any(|robot| run.stderr.contains(robot)),
        "stderr names no robot\n{}",
        run.describe()
    );
    let t = failure_time(&run.stderr)
        .unwrap_or_else(|| panic!("stderr names no time\n{}", run.describe()));
    assert!(
        (t - near).abs() <= 0.1,
        "failed at t = {t}, expected near {near}"
    );
    assert_eq!(
        files_in(&out),
        BTreeSet::new(),
        "a failed run leaves nothing in {}",
        out.display()
    );
}

#[test]
fn a_run_that_blows_up_exits_1_and_writes_nothing() {
    let text = edit(BASE, "duration = 1.0", "duration = 2.0");
    let text = edit(
        &text,
        "v = \"3.25 - 0.25*cos(0.24*t)\"",
        "v = \"1/(1 - t)\"",
    );
    assert_run_fails("a_run_that_blows_up_exits_1_and_writes_nothing", &text, 1.0);
}

/// Sampled-data agents at a 0.1 s period with the paper's gains used to
/// diverge past `f64` (explicit Euler on the speed estimator, `α d P = 4`); with
/// the exact step (docs/method.md §9) the same run, its robots' turn rates
/// capped at half a radian a period, completes and writes its summary with
/// finite figures.
#[test]
fn a_formation_at_a_tenth_of_a_second_no_longer_diverges() {
    let text = edit(BASE, "duration = 1.0", "duration = 30.0");
    let text = format!(
        "{text}\n[robot]\nmax_turn_rate = 5.0\nsaturation = \"clip\"\n\n[network]\nperiod = 0.1\n"
    );
    let scratch = Scratch::new("a_formation_at_a_tenth_of_a_second");
    let file = scratch.write("tenth.toml", &text);
    let out = scratch.path("out");
    let run = scratch.formation(&["run", arg(&file), "--out", arg(&out), "--no-figures"]);
    run.assert_status(0).assert_no_panic();
    let summary: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let rms = summary["formation"]["final_position_rms"].as_f64().unwrap();
    assert!(rms.is_finite() && rms < 10.0, "{rms}\n{}", run.describe());
}

/// Follower 2 with backstepping gains `k1 = 100` integrated by explicit Euler
/// at `dt = 0.05` s: its along-track error is multiplied by `1 − k1·dt = −4`
/// every step. Every number stays finite over the 10 s (about 1e84 m at the
/// end), so only the bounds stop it: exit 1, a message that it diverged naming
/// follower 2 and the time, and no summary.json or timeseries.csv.
#[test]
fn a_run_that_diverges_while_finite_exits_1_and_writes_nothing() {
    let text = edit(
        BASE,
        "duration = 1.0\ndt = 0.01\nsample = 0.1\n",
        "duration = 10.0\ndt = 0.05\nsample = 0.05\nintegrator = \"euler\"\n",
    );
    let text = edit(&text, "mode = \"distributed\"", "mode = \"global\"");
    let text = in_follower(
        &text,
        2,
        "controller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]",
        "controller = \"backstepping\"\ngains = [100.0, 3.0, 5.0]",
    );
    let scratch = Scratch::new("a_run_that_diverges_while_finite");
    let file = scratch.write("diverges.toml", &text);
    let out = scratch.path("out");
    let run = scratch.formation(&["run", arg(&file), "--out", arg(&out)]);
    run.assert_status(1)
        .assert_no_panic()
        .assert_stderr("the run diverged: ")
        .assert_stderr(" of follower 2 is ")
        .assert_stderr("(beyond ±1e6 ");
    let t = failure_time(&run.stderr)
        .unwrap_or_else(|| panic!("stderr names no time\n{}", run.describe()));
    assert!(t > 0.0 && t < 5.0, "{}", run.describe());
    let files = files_in(&out);
    assert!(
        !files.contains("summary.json") && !files.contains("timeseries.csv"),
        "{files:?}"
    );
    assert_eq!(files, BTreeSet::new(), "a diverged run leaves nothing");
    assert!(!out.exists(), "the output folder it created is removed");
}

#[test]
fn a_run_that_fails_at_t_0_exits_1() {
    let text = edit(BASE, "v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"ln(t)\"");
    assert_run_fails("a_run_that_fails_at_t_0_exits_1", &text, 0.0);
}

// ---------------------------------------------------------------------------
// Bugs found while writing these tests
// ---------------------------------------------------------------------------

#[test]
fn check_of_a_leader_only_scenario_with_a_topology_table_does_not_panic() {
    // `formation run` accepts this very file and exits 0; `check` must too.
    let scratch = Scratch::new("check_of_a_leader_only_scenario_with_a_topology_table");
    let file = scratch.write(
        "alone.toml",
        format!("{}\n[topology]\nleader = []\n", leader_only()),
    );
    let out = scratch.path("out");
    scratch
        .formation(&["run", arg(&file), "--out", arg(&out)])
        .assert_status(0);
    scratch
        .formation(&["check", arg(&file)])
        .assert_no_panic()
        .assert_status(0)
        .assert_stdout("followers: 0");
}

#[test]
fn compare_of_the_papers_two_presets() {
    let scratch = Scratch::new("compare_of_the_papers_two_presets");
    let out = scratch.path("cmp");
    let run = scratch.formation(&[
        "compare",
        "paper-comparison-global",
        "paper-comparison-distributed",
        "--out",
        arg(&out),
    ]);
    run.assert_status(0).assert_no_panic();
    let csv = fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(
        csv.starts_with("metric,unit,paper-comparison-global,paper-comparison-distributed"),
        "{csv}"
    );
    let files = files_in(&out);
    for stem in [
        "compare_formation_error_total",
        "compare_leader_velocities",
        "compare_follower_velocities",
        "compare_trajectories",
    ] {
        for ext in ["png", "svg"] {
            assert!(files.contains(&format!("{stem}.{ext}")), "no {stem}.{ext}");
        }
    }
    // The figures name both runs.
    let svg = fs::read_to_string(out.join("compare_formation_error_total.svg")).unwrap();
    assert!(
        svg.contains("paper-comparison-global") && svg.contains("paper-comparison-distributed")
    );
    for run in ["paper-comparison-global", "paper-comparison-distributed"] {
        assert!(
            out.join("runs").join(run).join("summary.json").is_file(),
            "{run} was not run"
        );
    }
}

#[test]
fn a_network_section_runs_the_agents_unless_continuous() {
    let scenario = format!(
        "{BASE}\n[network]\nperiod = 0.02\nlatency = 0.04\nloss = 0.1\nfailures = [{{ robot = 3, at = 0.5 }}]\n"
    );
    let scratch = Scratch::new("a_network_section_runs_the_agents_unless_continuous");
    let file = scratch.write("net.toml", &scenario);
    let out = scratch.path("agents");
    let run = scratch.formation(&["run", arg(&file), "--out", arg(&out), "--no-figures"]);
    run.assert_status(0)
        .assert_no_panic()
        .assert_stdout("agents every 0.02 s")
        .assert_stdout("follower 3 at t = 0.5 s");
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["network"]["period"], 0.02);
    assert_eq!(s["network"]["failures"][0]["robot"], 3);
    assert_eq!(s["per_follower"][2]["network"]["failed_at"], 0.5);
    for key in [
        "messages_received",
        "messages_lost",
        "undecodable",
        "stale_events",
        "path_lost_at",
        "path_regained_at",
    ] {
        assert!(!s["per_follower"][0]["network"][key].is_null(), "no {key}");
    }
    let continuous = scratch.path("continuous");
    let run = scratch.formation(&[
        "run",
        arg(&file),
        "--out",
        arg(&continuous),
        "--no-figures",
        "--continuous",
    ]);
    run.assert_status(0);
    let s = read_json(&continuous.join("summary.json"));
    assert!(
        s.get("network").is_none(),
        "a continuous run has no network"
    );
    let bad = scratch.write(
        "bad.toml",
        scenario.replace("period = 0.02", "period = 0.015"),
    );
    let run = scratch.formation(&["check", arg(&bad)]);
    run.assert_status(2).assert_stderr("`network.period`");
}

// ---------------------------------------------------------------------------
// 6. Large teams: aggregate time series (--robots)
// ---------------------------------------------------------------------------

/// Follower `i`'s offset (from 1) in [`team`]: a grid 8 wide, 1.5 m apart.
fn team_offset(i: usize) -> [f64; 2] {
    let (row, column) = ((i - 1) / 8, (i - 1) % 8);
    [-1.5 * (row + 1) as f64, 1.5 * (column as f64 - 3.5)]
}

/// [`BASE`]'s reference, leader and estimator with `n` followers, each a
/// little off its formation point, over the path leader → 1, 1–2, …, (n−1)–n.
fn team(name: &str, n: usize) -> String {
    let mut text = edit(head(), "name = \"base\"", &format!("name = \"{name}\""));
    let (c, s) = (0.6f64.cos(), 0.6f64.sin());
    for i in 1..=n {
        let [ox, oy] = team_offset(i);
        let jitter = 0.1 * (i % 5) as f64;
        let x = 2.0 + ox * c - oy * s + jitter;
        let y = 2.5 + ox * s + oy * c - jitter;
        text.push_str(&format!(
            "[[follower]]\npose = [{x:?}, {y:?}, {:?}]\noffset = [{ox:?}, {oy:?}]\n\
             estimate = [1.0, -1.0, 0.5]\ncontroller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n\n",
            0.6 - jitter
        ));
    }
    let edges: Vec<String> = (1..n).map(|i| format!("[{i}, {}]", i + 1)).collect();
    text.push_str(&format!(
        "[topology]\nleader = [1]\nedges = [{}]\n",
        edges.join(", ")
    ));
    text
}

/// `t`, the reference's and the leader's columns.
const LEADING: [&str; 11] = [
    "t",
    "ref_x",
    "ref_y",
    "ref_theta",
    "ref_v",
    "ref_omega",
    "r0_x",
    "r0_y",
    "r0_theta",
    "r0_v",
    "r0_omega",
];

/// The team's statistics, last in an aggregate time series.
const TEAM_COLUMNS: [&str; 6] = [
    "E",
    "max_position_error",
    "mean_position_error",
    "max_estimation_position_error",
    "max_estimation_heading_error",
    "max_estimation_speed_error",
];

/// `wrap(a)` of docs/method.md §2.
fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a + PI).rem_euclid(TAU) - PI
}

#[test]
fn a_large_team_writes_its_statistics_and_the_robots_asked_for() {
    let scratch = Scratch::new("a_large_team_writes_its_statistics_and_the_robots_asked_for");
    let n = 60;
    let text = team("team-60", n);
    let (aggregate, run) = run_ok(&scratch, "aggregate", &text);
    let (full, _) = run_ok_with(&scratch, "full", &text, &["--robots", "all"]);
    let (third, _) = run_ok_with(&scratch, "third", &text, &["--robots", "3"]);

    // Above 50 followers the default is the aggregate format, without robots.
    let (header, rows) = read_csv(&aggregate.join("timeseries.csv"));
    let wanted: Vec<&str> = LEADING.iter().chain(&TEAM_COLUMNS).copied().collect();
    assert_eq!(header, wanted);
    assert_times(&rows, 11, 0.1);
    // `--robots all`: the full format of docs/scenario-format.md §6.
    let (full_header, full_rows) = read_csv(&full.join("timeseries.csv"));
    assert_eq!(full_header.len(), 11 + 9 * n + 1);
    assert_eq!(&full_header[..11], LEADING);
    assert_eq!(full_header[11 + 5 * 59], "r60_x");
    assert_eq!(full_header[11 + 5 * n], "r1_xhat");
    assert_eq!(full_header.last().unwrap(), "E");
    // `--robots 3`: follower 3's columns, as in the full run.
    let (third_header, third_rows) = read_csv(&third.join("timeseries.csv"));
    let r3 = [
        "r3_x",
        "r3_y",
        "r3_theta",
        "r3_v",
        "r3_omega",
        "r3_xhat",
        "r3_yhat",
        "r3_thetahat",
        "r3_vhat",
    ];
    let wanted: Vec<&str> = LEADING
        .iter()
        .chain(&r3)
        .chain(&TEAM_COLUMNS)
        .copied()
        .collect();
    assert_eq!(third_header, wanted);
    let col = |h: &[String], name: &str| h.iter().position(|c| c == name).unwrap();
    for (k, (row, full_row)) in third_rows.iter().zip(&full_rows).enumerate() {
        for name in LEADING.iter().chain(&r3).chain(&["E"]) {
            assert_eq!(
                row[col(&third_header, name)],
                full_row[col(&full_header, name)],
                "{name} at row {k}"
            );
        }
        // The statistics do not depend on the robots written.
        assert_eq!(row[20..], rows[k][11..], "row {k}");
    }

    // The statistics, recomputed from the full run's columns.
    for (k, (row, f)) in rows.iter().zip(&full_rows).enumerate() {
        let c = |name: &str| f[col(&full_header, name)];
        let (x0, y0, th0, v0) = (c("r0_x"), c("r0_y"), c("r0_theta"), c("r0_v"));
        let mut rho = Vec::new();
        let mut estimation = [0.0f64; 3];
        for i in 1..=n {
            let [ox, oy] = team_offset(i);
            let px = x0 + ox * th0.cos() - oy * th0.sin();
            let py = y0 + ox * th0.sin() + oy * th0.cos();
            let r = |q: &str| c(&format!("r{i}_{q}"));
            rho.push((r("x") - px).hypot(r("y") - py));
            let errors = [
                (r("xhat") - x0).hypot(r("yhat") - y0),
                wrap(r("thetahat") - th0).abs(),
                (r("vhat") - v0).abs(),
            ];
            for (e, x) in estimation.iter_mut().zip(errors) {
                *e = e.max(x);
            }
        }
        let max = rho.iter().copied().fold(0.0, f64::max);
        let mean = rho.iter().sum::<f64>() / n as f64;
        let [position, heading, speed] = estimation;
        let expected = [c("E"), max, mean, position, heading, speed];
        for ((name, got), want) in TEAM_COLUMNS.iter().zip(&row[11..]).zip(expected) {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{name} at row {k}: {got}, by hand {want}"
            );
        }
        assert!(max > mean && mean > 0.0, "row {k}");
    }

    // A short report: the per-follower distribution, no line per follower.
    run.assert_stdout("60 followers, distributed estimator")
        .assert_stdout("per follower")
        .assert_stdout("p99")
        .assert_stdout("final pos. error m")
        .assert_stdout("max |ω| rad/s");
    assert!(run.stdout.lines().count() < 30, "{}", run.describe());
    let s = read_json(&aggregate.join("summary.json"));
    assert_eq!(s["followers"], n);
    // Above 50 followers the summary holds distributions, not a list.
    assert!(s.get("per_follower").is_none());
    let final_error = &s["per_follower_distribution"]["final_position_error"];
    let max_final = final_error["max"].as_f64().unwrap();
    assert!(final_error["min"].as_f64().unwrap() <= final_error["p50"].as_f64().unwrap());
    assert!(final_error["p99"].as_f64().unwrap() <= max_final);
    run.assert_stdout(&format!("{max_final:.3e}"));
    let html = fs::read_to_string(aggregate.join("report.html")).unwrap();
    assert!(html.contains("id=\"metrics-follower-distribution\""));
}

#[test]
fn an_aggregate_run_draws_the_team_figures() {
    let scratch = Scratch::new("an_aggregate_run_draws_the_team_figures");
    let file = scratch.write("team.toml", team("team-60", 60));
    let out = scratch.path("out");
    let run = scratch.formation(&[
        "run",
        arg(&file),
        "--out",
        arg(&out),
        "--formats",
        "svg",
        "--robots",
        "17,2",
    ]);
    run.assert_status(0).assert_no_panic();
    let figures: BTreeSet<String> = files_in(&out)
        .into_iter()
        .filter(|f| f.ends_with(".svg"))
        .collect();
    assert_eq!(
        figures,
        set(&[
            "trajectories.svg",
            "leader_tracking_errors.svg",
            "leader_velocities.svg",
            "follower_velocities.svg",
            "formation_error_total.svg",
            "position_error_team.svg",
            "estimation_error_team.svg",
        ])
    );
    let (header, _) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(header[11], "r2_x");
    assert_eq!(header[20], "r17_x");
    let html = fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("\"robots\":[2,17]"));
}

#[test]
fn bad_robots_are_rejected_before_the_run() {
    let scratch = Scratch::new("bad_robots_are_rejected_before_the_run");
    let file = scratch.write("team.toml", team("team-60", 60));
    let out = scratch.path("out");
    for (robots, expect) in [
        (
            "61",
            "there is no follower 61: the scenario's followers are numbered 1 to 60",
        ),
        ("1,61", "there is no follower 61"),
        ("0", "robot 0 is the leader"),
        ("3,7,3", "follower 3 is listed twice"),
        ("x", "\"x\" is not a follower number"),
        ("", "\"\" is not a follower number"),
        ("1,,2", "\"\" is not a follower number"),
        ("-1", "\"-1\" is not a follower number"),
        ("2.5", "\"2.5\" is not a follower number"),
        ("all,3", "\"all\" is not a follower number"),
    ] {
        let run = scratch.formation(&[
            "run",
            arg(&file),
            "--out",
            arg(&out),
            &format!("--robots={robots}"),
        ]);
        run.assert_status(2)
            .assert_no_panic()
            .assert_stderr(expect)
            .assert_stderr("--robots");
        assert!(!out.exists(), "--robots={robots} wrote {out:?}");
    }
    let small = scratch.write("base.toml", BASE);
    scratch
        .formation(&["run", arg(&small), "--out", arg(&out), "--robots", "4"])
        .assert_status(2)
        .assert_stderr("there is no follower 4: the scenario's followers are numbered 1 to 3");
    assert!(!out.exists());
}

#[test]
fn aggregate_runs_compare() {
    let scratch = Scratch::new("aggregate_runs_compare");
    let (a, _) = run_ok(&scratch, "a", &team("team-a", 60));
    let text = edit(&team("team-b", 60), "beta = 5.0", "beta = 2.0");
    let (b, _) = run_ok_with(&scratch, "b", &text, &["--robots", "5"]);
    let out = scratch.path("cmp");
    let run = scratch.formation(&[
        "compare",
        arg(&a),
        arg(&b),
        "--out",
        arg(&out),
        "--formats",
        "svg",
    ]);
    run.assert_status(0).assert_no_panic();
    let table = fs::read_to_string(out.join("metrics.md")).unwrap();
    let worst = table
        .lines()
        .find(|l| l.starts_with("| follower max speed (worst) |"))
        .unwrap_or_default();
    assert!(!worst.contains('–'), "{table}");
    assert!(table.contains("| followers |  | 60 | 60 |"), "{table}");
    let velocities = fs::read_to_string(out.join("compare_follower_velocities.svg")).unwrap();
    assert!(velocities.contains("team-b r5"));
}

#[test]
fn bench_prints_a_line_per_configuration_and_the_floor() {
    let scratch = Scratch::new("bench_prints_a_line_per_configuration_and_the_floor");
    let run = scratch.formation(&[
        "bench",
        "--sizes",
        "30,70",
        "--graphs",
        "path,grid",
        "--threads",
        "1,2",
        "--steps",
        "5",
        "--repeats",
        "1",
        "--markdown",
    ]);
    run.assert_status(0).assert_no_panic();
    let rows: Vec<Vec<&str>> = run
        .stdout
        .lines()
        .filter(|l| l.starts_with("path ") || l.starts_with("grid "))
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 8, "{}", run.describe());
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[1], ["30", "70"][(k / 2) % 2], "{}", run.describe());
        assert_eq!(row[2], ["1", "2"][k % 2]);
        assert_eq!(row[3], "5");
    }
    // The single-thread line carries the heap per robot, the other its speed-up.
    assert!(rows[0].last().unwrap() == &"B" && rows[1].last().unwrap().ends_with('x'));
    run.assert_stdout("floor:").assert_stdout("70 followers:");
    // Each configuration against the floor of its size and thread count.
    let shares = run.stdout.lines().filter(|l| l.ends_with("% of the floor"));
    assert_eq!(shares.count(), 8, "{}", run.describe());
    // The Markdown table: a header, its rule, a row per graph and size with a
    // cell per column.
    let table: Vec<&str> = run.stdout.lines().filter(|l| l.starts_with('|')).collect();
    assert_eq!(table.len(), 2 + 4, "{}", run.describe());
    assert!(table[0].contains("| 1 thread | 2 threads | speed-up | of the floor |"));
    for row in &table[2..] {
        assert_eq!(row.matches('|').count(), 9, "{row}");
        assert!(row.contains(" % / ") && row.ends_with(" B |"), "{row}");
    }
    let bad = scratch.formation(&["bench", "--graphs", "ring"]);
    bad.assert_status(2).assert_stderr("unknown graph");
    let zero = scratch.formation(&["bench", "--sizes", "0"]);
    zero.assert_status(2).assert_stderr("out of range");
}

#[test]
fn a_swarm_run_folder_carries_its_csv_inputs() {
    let scratch = Scratch::new("a_swarm_run_folder_carries_its_csv_inputs");
    scratch.write("offsets.csv", "x,y\n-1,1\n-1,-1\n-2,0\n");
    let file = scratch.write(
        "csv-swarm.toml",
        "duration = 1.0\ndt = 0.01\nsample = 0.1\n\
         [reference]\npose = [0.0, 0.0, 0.0]\nv = 1.0\nomega = 0.0\n\
         [leader]\npose = [0.0, 0.0, 0.0]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\
         [estimator]\n\
         [swarm]\nfollowers = 3\nshape = \"csv\"\noffsets = \"offsets.csv\"\ntopology = \"path\"\n\
         controller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n",
    );
    let out = scratch.path("out");
    let run = scratch.formation(&["run", arg(&file), "--out", arg(&out), "--formats", "svg"]);
    run.assert_status(0).assert_no_panic();
    assert_eq!(
        fs::read_to_string(out.join("offsets.csv")).unwrap(),
        "x,y\n-1,1\n-1,-1\n-2,0\n"
    );
    // The folder stands on its own: its scenario loads from anywhere.
    let check = scratch.formation(&["check", arg(&out.join("scenario.toml"))]);
    check.assert_status(0).assert_stdout("followers: 3");
    assert!(out.join("report.html").exists());
}

/// `formation run` names a cap the wheels cannot reach, as `formation check`
/// does, and writes the bodies' columns and `limits`.
#[test]
fn a_run_with_bodies_warns_of_unreachable_caps_and_records_its_limits() {
    let scratch = Scratch::new("a_run_with_bodies_warns");
    let out = scratch.path("out");
    let run = scratch.formation(&[
        "run",
        "turtlebot3-formation",
        "--out",
        arg(&out),
        "--no-figures",
    ]);
    run.assert_status(0)
        .assert_no_panic()
        .assert_stderr("warning: robot.max_turn_rate = 2.84 rad/s is unreachable");
    let header = fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = header.lines().next().unwrap();
    assert!(
        header.ends_with("r3_saturated,r3_wheel_right,r3_wheel_left"),
        "{header}"
    );
    let summary: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["limits"]["robots_with_limits"], 4);
}

/// The README's comparison of `formation-swap` with and without its
/// `[safety]` section (the file's last lines): the crossing followers come
/// within 0.009 m of each other without it, 0.4768 m with it, and the safety
/// rows show the filter's run only.
#[test]
fn formation_swap_compared_without_its_safety_section() {
    let scratch = Scratch::new("formation_swap_compared_without_its_safety_section");
    let preset = scratch.formation(&["preset", "formation-swap"]);
    preset.assert_status(0);
    let cut = preset.stdout.find("# Without this section").unwrap();
    let bare = preset.stdout[..cut].replace(
        "name = \"formation-swap\"",
        "name = \"formation-swap-bare\"",
    );
    let (swap, bare) = (
        scratch.write("swap.toml", &preset.stdout),
        scratch.write("bare.toml", &bare),
    );
    let out = scratch.path("cmp");
    scratch
        .formation(&["compare", arg(&bare), arg(&swap), "--out", arg(&out)])
        .assert_status(0)
        .assert_stdout("| min separation | m | 0.009094 | 0.4768 |")
        .assert_stdout("| violations (centres < distance) | steps | – | 0 |");
}

// ---------------------------------------------------------------------------
// formation reproduce
// ---------------------------------------------------------------------------

#[test]
fn reproduce_writes_the_report_its_figures_and_the_verdicts() {
    let scratch = Scratch::new("reproduce");
    let run = scratch.formation(&["reproduce", "--out", "rep", "--formats", "png,svg"]);
    run.assert_status(0);
    let dir = scratch.path("rep");
    let markdown = fs::read_to_string(dir.join("reproduction.md")).expect("reproduction.md");
    let html = fs::read_to_string(dir.join("report.html")).expect("report.html");
    // Each verdict line on stdout is the one in the document's table.
    let verdicts: Vec<&str> = run
        .stdout
        .lines()
        .filter(|l| !l.starts_with("wrote"))
        .collect();
    assert_eq!(verdicts.len(), 10, "{}", run.describe());
    for line in verdicts {
        let (claim, verdict) = line.split_once("  ").expect("claim  verdict");
        let row = format!(
            "| {} |",
            claim.trim().replace('[', "\\[").replace(']', "\\]")
        );
        let in_table = markdown
            .lines()
            .find(|l| l.starts_with(&row))
            .unwrap_or_else(|| panic!("no row {row:?} in the table"));
        assert!(
            in_table.ends_with(&format!("| {} |", verdict.trim())),
            "{in_table}"
        );
    }
    // Every figure the Markdown shows exists, in both formats, and is inlined
    // in the page.
    let figures: Vec<&str> = markdown
        .lines()
        .filter_map(|l| l.strip_prefix("![").and_then(|l| l.split_once("](")))
        .map(|(_, rest)| rest.trim_end_matches(')'))
        .collect();
    assert_eq!(figures.len(), 9, "{markdown}");
    for f in figures {
        assert!(dir.join(f).is_file(), "{f}");
        assert!(dir.join(f.replace(".png", ".svg")).is_file(), "{f}");
    }
    assert_eq!(html.matches("<svg").count(), 9);
    assert!(html.contains("id=\"fault-tolerance\""));
}

#[test]
fn reproduce_into_a_file_fails_with_status_1_naming_it() {
    let scratch = Scratch::new("reproduce-blocked");
    scratch.write("blocked", "not a folder");
    let run = scratch.formation(&["reproduce", "--out", "blocked"]);
    run.assert_status(1);
    assert!(run.stderr.contains("blocked"), "{}", run.describe());
}

// ---------------------------------------------------------------------------
// --set
// ---------------------------------------------------------------------------

#[test]
fn set_overrides_keys_and_the_run_keeps_the_overridden_scenario() {
    let scratch = Scratch::new("set");
    let run = scratch.formation(&[
        "run",
        "paper-formation",
        "--set",
        "duration=2",
        "--set",
        "follower.2.controller=backstepping",
        "--out",
        "r",
        "--no-figures",
        "-q",
    ]);
    run.assert_status(0);
    let summary: Value =
        serde_json::from_str(&fs::read_to_string(scratch.path("r/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["duration"], 2.0);
    assert_eq!(summary["steps"], 2000);
    let toml = fs::read_to_string(scratch.path("r/scenario.toml")).unwrap();
    let controllers: Vec<&str> = toml
        .lines()
        .filter(|l| l.starts_with("controller"))
        .collect();
    assert_eq!(
        controllers,
        [
            "controller = \"bioinspired\"",
            "controller = \"bioinspired\"",
            "controller = \"backstepping\"",
            "controller = \"bioinspired\""
        ]
    );
}

#[test]
fn a_bad_set_exits_2_naming_the_key_and_writes_nothing() {
    let scratch = Scratch::new("set-bad");
    for (arg, says) in [
        ("estimator.alpah=1", "unknown field `alpah`"),
        ("follower.4.gains=[1, 1, 1]", "there is no number 4"),
        ("estimator.alpha=-1", "`estimator.alpha`: must be positive"),
        ("duration", "expected KEY=VALUE"),
    ] {
        let run = scratch.formation(&["run", "paper-formation", "--set", arg, "-q"]);
        run.assert_status(2);
        assert!(run.stderr.contains(says), "{}", run.describe());
        assert!(!scratch.path("out").exists(), "{arg} wrote something");
    }
}

// ---------------------------------------------------------------------------
// formation sweep
// ---------------------------------------------------------------------------

/// A small sweep: 3 × 2 grid points, 2 replicates each, one axis a string.
const SWEEP: &str = r#"
base = "paper-formation"
seed = 3
replicates = 2
seed_key = "network.seed"
[set]
duration = 2.0
network.period = 0.01
network.loss = 0.2
[[axis]]
key = "estimator.alpha"
values = [5.0, 10.0, 20.0]
[[axis]]
key = "follower.1.controller"
values = ["bioinspired", "backstepping"]
"#;

fn results(dir: &Path) -> (String, String) {
    let read = |f: &str| fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    (read("results.csv"), read("results.json"))
}

#[test]
fn a_sweep_gives_the_same_rows_whatever_the_jobs_and_its_shards_merge_into_them() {
    let scratch = Scratch::new("sweep");
    scratch.write("s.toml", SWEEP);
    scratch
        .formation(&[
            "sweep",
            "s.toml",
            "--out",
            "one",
            "--jobs",
            "1",
            "--no-figures",
        ])
        .assert_status(0);
    let two = scratch.formation(&["sweep", "s.toml", "--out", "two", "--jobs", "2"]);
    two.assert_status(0);
    assert!(
        two.stdout.contains("12 runs, 0 failed"),
        "{}",
        two.describe()
    );
    let (csv, json) = results(&scratch.path("one"));
    assert_eq!(results(&scratch.path("two")), (csv.clone(), json.clone()));
    assert_eq!(csv.lines().count(), 13);
    assert!(scratch.path("two/report.html").is_file());
    assert!(scratch.path("two/figures/sweep-final_E-heat.png").is_file());
    // Three shards, each its own process, merged in another order.
    for i in 1..=3 {
        let shard = format!("{i}/3");
        let out = format!("shard-{i}");
        let run = scratch.formation(&["sweep", "s.toml", "--out", &out, "--shard", &shard]);
        run.assert_status(0);
        assert!(run.stdout.contains("4 runs (shard"), "{}", run.describe());
    }
    let incomplete = scratch.formation(&["sweep", "merge", "shard-3", "shard-1", "--out", "m"]);
    incomplete.assert_status(1);
    assert!(
        incomplete.stderr.contains("missing: 1, 4, 7, 10"),
        "{}",
        incomplete.describe()
    );
    scratch
        .formation(&[
            "sweep", "merge", "shard-3", "shard-1", "shard-2", "--out", "m",
        ])
        .assert_status(0);
    assert_eq!(results(&scratch.path("m")), (csv, json));
    assert!(scratch.path("m/report.html").is_file());
}

#[test]
fn a_sweep_resumes_skipping_the_runs_it_holds() {
    let scratch = Scratch::new("sweep-resume");
    scratch.write("s.toml", SWEEP);
    scratch
        .formation(&["sweep", "s.toml", "--out", "all", "--no-figures"])
        .assert_status(0);
    scratch
        .formation(&[
            "sweep",
            "s.toml",
            "--out",
            "part",
            "--shard",
            "1/2",
            "--no-figures",
        ])
        .assert_status(0);
    // The same folder, now the whole sweep: only the other half runs.
    let rest = scratch.formation(&["sweep", "s.toml", "--out", "part", "--no-figures"]);
    rest.assert_status(0);
    assert!(rest.stdout.contains("6 ran in"), "{}", rest.describe());
    assert!(rest.stdout.contains("6 done before"), "{}", rest.describe());
    assert_eq!(
        results(&scratch.path("part")),
        results(&scratch.path("all"))
    );
}

#[test]
fn the_slurm_example_runs_a_shard_of_the_array() {
    let scratch = Scratch::new("sweep-slurm");
    scratch.write("s.toml", SWEEP);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/slurm-sweep.sbatch");
    let bin = Path::new(env!("CARGO_BIN_EXE_formation"))
        .parent()
        .expect("the binary's folder")
        .to_owned();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for task in ["1", "2"] {
        let output = Command::new("bash")
            .arg(&script)
            .args(["s.toml", "results"])
            .current_dir(&scratch.dir)
            .env("PATH", &path)
            .env("SLURM_ARRAY_TASK_ID", task)
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .env("SLURM_CPUS_PER_TASK", "2")
            .output()
            .expect("run bash");
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    scratch
        .formation(&["sweep", "s.toml", "--out", "all", "--no-figures"])
        .assert_status(0);
    scratch
        .formation(&[
            "sweep",
            "merge",
            "results/shard-1",
            "results/shard-2",
            "--out",
            "merged",
            "--no-figures",
        ])
        .assert_status(0);
    assert_eq!(
        results(&scratch.path("merged")),
        results(&scratch.path("all"))
    );
}

#[test]
fn a_bad_sweep_exits_2_naming_the_file_and_the_key() {
    let scratch = Scratch::new("sweep-bad");
    scratch.write(
        "bad.toml",
        "base = \"paper-formation\"\n[[axis]]\nkey = \"estimator.alpah\"\nvalues = [1.0]\n",
    );
    let run = scratch.formation(&["sweep", "bad.toml", "--out", "o"]);
    run.assert_status(2);
    assert!(
        run.stderr.contains("bad.toml") && run.stderr.contains("alpah"),
        "{}",
        run.describe()
    );
    scratch.write("s.toml", SWEEP);
    for shard in ["0/2", "3/2", "x"] {
        let run = scratch.formation(&["sweep", "s.toml", "--out", "o", "--shard", shard]);
        run.assert_status(2);
        assert!(run.stderr.contains("--shard"), "{}", run.describe());
    }
    assert!(!scratch.path("o").exists());
}

// ---------------------------------------------------------------------------
// MCAP logs (feature `mcap`)
// ---------------------------------------------------------------------------

/// `--mcap` writes a complete run.mcap beside timeseries.csv and lists it; a
/// run that fails midway leaves neither run.mcap nor its temporary file,
/// whether the output folder existed or not. (tests/interop/test_mcap.py
/// checks the contents with an independent reader.)
#[cfg(feature = "mcap")]
#[test]
fn mcap_writes_run_mcap_and_a_failed_run_leaves_none() {
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    let scratch = Scratch::new("mcap");
    let file = scratch.write("base.toml", BASE);
    let out = scratch.path("out");
    let run = scratch.formation(&[
        "run",
        arg(&file),
        "--out",
        arg(&out),
        "--mcap",
        "--no-figures",
    ]);
    run.assert_status(0).assert_no_panic();
    let mcap = out.join("run.mcap");
    run.assert_stdout(arg(&mcap));
    let bytes = fs::read(&mcap).unwrap();
    assert!(
        bytes.starts_with(MAGIC) && bytes.ends_with(MAGIC),
        "a complete MCAP file"
    );
    let files = files_in(&out);
    assert!(files.contains("timeseries.csv"), "{files:?}");
    assert!(!files.iter().any(|f| f.ends_with(".partial")), "{files:?}");

    let text = edit(BASE, "duration = 1.0", "duration = 2.0");
    let text = edit(
        &text,
        "v = \"3.25 - 0.25*cos(0.24*t)\"",
        "v = \"1/(1 - t)\"",
    );
    let fails = scratch.write("fails.toml", text);
    let fresh = scratch.path("fresh");
    for dir in [&fresh, &out] {
        let before = files_in(dir);
        let _ = fs::remove_file(dir.join("run.mcap"));
        let run = scratch.formation(&["run", arg(&fails), "--out", arg(dir), "--mcap"]);
        run.assert_status(1)
            .assert_no_panic()
            .assert_stderr("the run diverged: ");
        let after = files_in(dir);
        assert!(
            !after.contains("run.mcap") && !after.contains(".run.mcap.partial"),
            "{after:?}"
        );
        let mut expected = before.clone();
        expected.remove("run.mcap");
        assert_eq!(after, expected, "the failed run added nothing");
    }
    assert!(
        !fresh.exists(),
        "the folder the failed run created is removed"
    );
}

/// Without the feature `--mcap` is refused (exit 2, naming the feature) before
/// anything is written, never ignored.
#[cfg(not(feature = "mcap"))]
#[test]
fn mcap_without_the_feature_exits_2_naming_it() {
    let scratch = Scratch::new("mcap-without");
    let out = scratch.path("out");
    let run = scratch.formation(&["run", "paper-formation", "--out", arg(&out), "--mcap"]);
    run.assert_status(2)
        .assert_no_panic()
        .assert_stderr("the `mcap` feature")
        .assert_stderr("cargo build --release --features mcap");
    assert!(!out.exists(), "nothing written");
}
