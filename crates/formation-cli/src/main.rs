//! `formation`: run, check and list formation-control scenarios.
//!
//! A thin layer over the `formation` library: argument parsing, messages and
//! exit codes (0 success, 1 a run that failed, 2 invalid input).

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use formation::presets::{self, PRESETS};
use formation::scenario::{Mode, Scenario};
use formation::simulation::Simulation;
use formation::{integrator::Method, metrics::Summary, output::RunOutput};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Distributed leader-follower formation control of unicycle robots.
///
/// With no command, runs the `paper-formation` preset into out/paper-formation/.
#[derive(Parser)]
#[command(name = "formation", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file or a preset; writes timeseries.csv and summary.json.
    Run {
        /// A scenario file (.toml) or a preset name (see `formation presets`).
        #[arg(default_value = "paper-formation")]
        scenario: String,
        /// Output folder [default: out/<scenario name>/].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Validate a scenario and print the facts of its communication graph.
    Check {
        /// A scenario file (.toml) or a preset name.
        scenario: String,
    },
    /// List the built-in presets, one per line.
    Presets,
    /// Print a preset's scenario file, as a starting point for your own.
    Preset {
        /// The preset's name.
        name: String,
    },
}

/// How a command failed, which decides the exit status.
enum Failure {
    /// Bad input: exit 2, nothing written.
    Invalid(anyhow::Error),
    /// A run that could not finish: exit 1.
    Run(anyhow::Error),
}

fn invalid(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Invalid(e.into())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Run {
        scenario: "paper-formation".to_owned(),
        out: None,
    });
    match execute(command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Invalid(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Writes a command's report to stdout; a reader that went away (`| head`) is
/// not an error.
fn emit(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure::Run(
            anyhow::Error::new(e).context("cannot write to stdout"),
        )),
        _ => Ok(()),
    }
}

fn execute(command: Command) -> Result<(), Failure> {
    let report = match command {
        Command::Run { scenario, out } => {
            let (scenario, text) = load(&scenario)?;
            run(&scenario, &text, out)?
        }
        Command::Check { scenario } => check(&load(&scenario)?.0),
        Command::Presets => {
            let width = PRESETS.iter().map(|p| p.name.len()).max().unwrap_or(0);
            PRESETS
                .iter()
                .map(|p| format!("{:width$}  {}\n", p.name, p.summary))
                .collect()
        }
        Command::Preset { name } => {
            let preset = presets::find(&name).ok_or_else(|| invalid(unknown_preset(&name)))?;
            preset.toml.to_owned()
        }
    };
    emit(&report)
}

fn unknown_preset(name: &str) -> anyhow::Error {
    let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
    anyhow::anyhow!("no preset named {name:?} (presets: {})", names.join(", "))
}

/// A scenario file, or else a preset of that name, with its text.
fn load(arg: &str) -> Result<(Scenario, String), Failure> {
    let path = Path::new(arg);
    if path.is_file() {
        return Scenario::load_with_text(path).map_err(invalid);
    }
    match presets::find(arg) {
        Some(p) => Ok((p.scenario().map_err(invalid)?, p.toml.to_owned())),
        None if arg.ends_with(".toml") || arg.contains(['/', '\\']) => {
            Err(invalid(anyhow::anyhow!("cannot read {arg}: no such file")))
        }
        None => Err(invalid(anyhow::anyhow!(
            "{arg:?} is neither a scenario file nor a preset; {}",
            unknown_preset(arg)
        ))),
    }
}

/// Runs a scenario into `out` (default `out/<name>/`); returns the report.
fn run(scenario: &Scenario, text: &str, out: Option<PathBuf>) -> Result<String, Failure> {
    let dir = out.unwrap_or_else(|| Path::new("out").join(&scenario.name));
    let simulation = Simulation::new(scenario).map_err(invalid)?;
    let existed = dir.exists();
    let result = write_run(simulation, &dir, scenario, text);
    if result.is_err() && !existed {
        // Only removes the folder if the failed run left it empty.
        let _ = std::fs::remove_dir(&dir);
    }
    let (summary, files) = result.map_err(Failure::Run)?;
    let mut report = summary_report(scenario, &summary);
    let _ = writeln!(report, "  wrote {}", files[0].display());
    let _ = writeln!(report, "        {}", files[1].display());
    Ok(report)
}

fn write_run(
    simulation: Simulation,
    dir: &Path,
    scenario: &Scenario,
    text: &str,
) -> Result<(Summary, [PathBuf; 2])> {
    let cannot_write = || format!("cannot write to {}", dir.display());
    let mut output = RunOutput::create(dir, scenario.followers.len()).with_context(cannot_write)?;
    let summary = simulation.run(output.recorder()).with_context(|| {
        format!(
            "{} failed; nothing was written to {}",
            scenario.name,
            dir.display()
        )
    })?;
    let files = output.finish(&summary, text).with_context(cannot_write)?;
    Ok((summary, files))
}

fn summary_report(s: &Scenario, r: &Summary) -> String {
    let mut o = String::new();
    let method = match s.integrator {
        Method::Rk4 => "RK4",
        Method::Euler => "Euler",
    };
    let plural = if r.followers == 1 { "" } else { "s" };
    let info = match (r.followers, s.estimator.mode) {
        (0, _) => "leader only".to_owned(),
        (n, Mode::Distributed) => format!("{n} follower{plural}, distributed estimator"),
        (n, Mode::Global) => format!("{n} follower{plural}, global information"),
    };
    let _ = writeln!(
        o,
        "{}: {} steps of {} s ({method}), {info}",
        r.scenario, r.steps, s.dt
    );
    let l = &r.leader;
    let _ = writeln!(
        o,
        "  leader tracking error   {:.3e} m, {:.3e} rad (max {:.4} m)",
        l.final_position_error, l.final_heading_error, l.max_position_error
    );
    if let Some(f) = &r.formation {
        let _ = writeln!(o, "  final E                 {:.4}", f.final_e);
        let _ = writeln!(o, "  final position RMS      {:.4} m", f.final_position_rms);
        let _ = match f.convergence_time {
            Some(t) => writeln!(
                o,
                "  convergence time        {t:.2} s (all within {} m from then on)",
                s.settle
            ),
            None => writeln!(
                o,
                "  convergence time        none: not all within {} m at the end",
                s.settle
            ),
        };
    }
    if let Some(e) = &r.estimation {
        let _ = writeln!(
            o,
            "  estimation error        {:.3e} m, {:.3e} rad, {:.3e} m/s (worst follower)",
            e.final_max_position_error, e.final_max_heading_error, e.final_max_speed_error
        );
    }
    let _ = writeln!(o, "  wall time               {:.3} s", r.wall_time_s);
    o
}

/// The validation report: the time grid and the facts of the graph.
fn check(s: &Scenario) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}: valid", s.name);
    let _ = writeln!(
        o,
        "  {} s at dt = {} s ({} steps), output every {} s",
        s.duration,
        s.dt,
        s.steps(),
        s.sample
    );
    let n = s.followers.len();
    let _ = writeln!(o, "  followers: {n}");
    if n == 0 {
        return o;
    }
    let mode = match s.estimator.mode {
        Mode::Distributed => "distributed estimator",
        Mode::Global => "global information (every follower knows the leader's state)",
    };
    let _ = writeln!(o, "  mode: {mode}");
    let Some(g) = &s.graph else {
        let _ = writeln!(o, "  no communication graph given");
        return o;
    };
    let links: Vec<String> = (0..n)
        .flat_map(|i| {
            g.neighbours(i)
                .iter()
                .filter(move |&&(j, _)| j > i)
                .map(move |&(j, w)| weighted(format!("{}-{}", i + 1, j + 1), w))
        })
        .collect();
    let _ = writeln!(o, "  links: {} ({})", g.links(), links.join(", "));
    let hears: Vec<String> = g
        .hears_leader()
        .iter()
        .map(|&i| weighted((i + 1).to_string(), g.leader_weight(i)))
        .collect();
    let _ = writeln!(o, "  hears the leader: {}", hears.join(", "));
    let (lo, hi) = g.eigenvalue_range();
    let _ = writeln!(
        o,
        "  H = L + diag(a_i0): lambda_min = {lo:.6}, lambda_max = {hi:.6}"
    );
    let _ = writeln!(
        o,
        "  Assumption 2: holds (the follower graph is connected and a follower hears the leader)"
    );
    o
}

fn weighted(label: String, w: f64) -> String {
    if w == 1.0 {
        label
    } else {
        format!("{label} (weight {w})")
    }
}
