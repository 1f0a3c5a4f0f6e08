//! `formation run`: simulate a scenario, write its outputs, figures and report.

use crate::failure::Failure;
use anyhow::{Context, Result};
use formation::dynamics::closed_loop::Snapshot;
use formation::dynamics::integrator::Method;
use formation::io::output::{Columns, Extras, RobotSelection, RunOutput, write_file};
use formation::metrics::distribution::Distribution;
use formation::metrics::summary::{FollowerDistribution, PER_FOLLOWER_LIST_UP_TO};
use formation::metrics::{DeploymentSummary, Summary};
use formation::model::robot::Robot;
use formation::scenario::{Mode, Scenario};
use formation::sim::simulation::{Recorder, Simulation};
use formation_report::data::RunData;
use formation_report::figures::{self, Format};
use formation_report::report;
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to produce besides the time series and the summary.
pub struct Options {
    /// Draw the figures.
    pub figures: bool,
    /// In these formats.
    pub formats: Vec<Format>,
    /// No progress bar, no report on stdout.
    pub quiet: bool,
    /// The continuous-time closed loop even with a `[network]` section.
    pub continuous: bool,
    /// The followers written in full (`--robots`); `None`: all of them in
    /// small teams, none in large ones.
    pub robots: Option<RobotSelection>,
    /// Also write `run.mcap` (`--mcap`), a log of the run for Foxglove, of the
    /// robots `timeseries.csv` has columns for. Needs the `mcap` feature:
    /// without it [`run_simulation`] refuses it as invalid input.
    pub mcap: bool,
}

/// Runs below this many robot-steps finish too fast for a progress bar.
const INSTANT: usize = 1_000_000;

/// Passes rows on to the output, and to the MCAP log if there is one, while
/// moving a progress bar.
struct WithProgress<'a> {
    inner: &'a mut dyn Recorder,
    also: Option<&'a mut dyn Recorder>,
    bar: ProgressBar,
}

impl Recorder for WithProgress<'_> {
    fn record(&mut self, s: &Snapshot, formation_error: f64) -> std::io::Result<()> {
        self.bar.set_position(s.step as u64);
        self.inner.record(s, formation_error)?;
        match &mut self.also {
            Some(also) => also.record(s, formation_error),
            None => Ok(()),
        }
    }
}

/// Refuses `--mcap` in a build without the `mcap` feature, before anything
/// runs or is written.
pub fn check_mcap(mcap: bool) -> Result<(), Failure> {
    if mcap && !cfg!(feature = "mcap") {
        return Err(crate::invalid(anyhow::anyhow!(
            "--mcap needs a formation built with the `mcap` feature: \
             cargo build --release --features mcap"
        )));
    }
    Ok(())
}

fn progress_bar(scenario: &Scenario, quiet: bool) -> ProgressBar {
    let work = scenario.steps() * (scenario.followers.len() + 1);
    if quiet || work < INSTANT {
        return ProgressBar::hidden();
    }
    // Draws on stderr, and only when it is a terminal.
    let bar = ProgressBar::new(scenario.steps() as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(scenario.name.clone());
    bar
}

/// Runs a scenario into `out` (default `out/<name>/`); returns the report for
/// stdout.
pub fn run(
    scenario: &Scenario,
    text: &str,
    out: Option<PathBuf>,
    options: &Options,
) -> Result<String, Failure> {
    check_mcap(options.mcap)?;
    let dir = out_dir(scenario, out);
    if !options.quiet {
        for w in &scenario.warnings {
            eprintln!("warning: {w}");
        }
    }
    let columns = Columns::for_team(scenario.followers.len(), options.robots.clone())
        .map_err(|e| crate::invalid(anyhow::Error::new(e).context("invalid --robots")))?;
    let simulation = Simulation::of(scenario, options.continuous).map_err(crate::invalid)?;
    run_simulation(simulation, scenario, text, &dir, &columns, options)
}

/// `out`, or by default `out/<name>/`.
pub fn out_dir(scenario: &Scenario, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| Path::new("out").join(&scenario.name))
}

/// Runs `simulation` of `scenario` into `dir` with `columns`: the outputs
/// (with `run.mcap` if `options.mcap`), the figures and report.html; returns
/// the report for stdout.
pub fn run_simulation(
    simulation: Simulation,
    scenario: &Scenario,
    text: &str,
    dir: &Path,
    columns: &Columns,
    options: &Options,
) -> Result<String, Failure> {
    check_mcap(options.mcap)?;
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let existed = dir.exists();
    let bar = progress_bar(scenario, options.quiet);
    let outputs = Outputs {
        offsets: &offsets,
        columns,
        mcap: options.mcap,
    };
    let result = simulate(simulation, dir, scenario, text, &bar, &outputs);
    bar.finish_and_clear();
    if result.is_err() && !existed {
        // Only removes the folder if the failed run left it empty.
        let _ = std::fs::remove_dir(dir);
    }
    let (summary, [csv, json], mcap) = result.map_err(Failure::Run)?;
    let (figures, html) = illustrate(dir, options).map_err(Failure::Run)?;
    if options.quiet {
        return Ok(String::new());
    }
    let mut report = summary_report(scenario, &summary);
    let _ = writeln!(report, "  wrote {}", csv.display());
    let _ = writeln!(report, "        {}", json.display());
    if let Some(mcap) = mcap {
        let _ = writeln!(report, "        {} (open it in Foxglove)", mcap.display());
    }
    let _ = writeln!(report, "        {} (open it in a browser)", html.display());
    if !figures.is_empty() {
        let _ = writeln!(
            report,
            "        {} figures in {}",
            figures.len(),
            dir.display()
        );
    }
    Ok(report)
}

/// What a run writes: the followers' offsets, the time series' columns and
/// whether it writes `run.mcap`.
struct Outputs<'a> {
    offsets: &'a [[f64; 2]],
    columns: &'a Columns,
    mcap: bool,
}

/// The run's files: the time series, the summary, and `run.mcap` if asked for.
type Written = (Summary, [PathBuf; 2], Option<PathBuf>);

fn simulate(
    simulation: Simulation,
    dir: &Path,
    scenario: &Scenario,
    text: &str,
    bar: &ProgressBar,
    outputs: &Outputs,
) -> Result<Written> {
    let cannot_write = || format!("cannot write to {}", dir.display());
    let (offsets, columns) = (outputs.offsets, outputs.columns);
    let mut output = RunOutput::create(dir, offsets, columns, &Extras::of(scenario))
        .with_context(cannot_write)?;
    #[cfg(feature = "mcap")]
    let mut mcap = outputs
        .mcap
        .then(|| formation_mcap::McapLog::create(dir, offsets, columns))
        .transpose()
        .with_context(cannot_write)?;
    #[cfg(feature = "mcap")]
    let also = mcap.as_mut().map(|log| log as &mut dyn Recorder);
    #[cfg(not(feature = "mcap"))]
    let also = {
        debug_assert!(
            !outputs.mcap,
            "check_mcap refuses --mcap without the feature"
        );
        None
    };
    let mut recorder = WithProgress {
        inner: output.recorder(),
        also,
        bar: bar.clone(),
    };
    let summary = simulation.run(&mut recorder).with_context(|| {
        format!(
            "{} failed; nothing was written to {}",
            scenario.name,
            dir.display()
        )
    })?;
    #[cfg(feature = "mcap")]
    let mcap = mcap
        .map(formation_mcap::McapLog::finish)
        .transpose()
        .with_context(cannot_write)?;
    #[cfg(not(feature = "mcap"))]
    let mcap = None;
    let files = output.finish(&summary, text).with_context(cannot_write)?;
    copy_inputs(scenario, dir).with_context(cannot_write)?;
    Ok((summary, files, mcap))
}

/// Copies the CSV files a scenario reads (`[swarm]` offsets, edges, poses) next
/// to the run's `scenario.toml`, at the relative paths it names them by, so that
/// the run folder loads on its own. Absolute paths need no copy; paths that
/// climb out of the folder (`..`) are left where they are.
fn copy_inputs(scenario: &Scenario, dir: &Path) -> std::io::Result<()> {
    for input in &scenario.inputs {
        let written = Path::new(&input.written);
        let inside = written.components().all(|c| {
            matches!(
                c,
                std::path::Component::Normal(_) | std::path::Component::CurDir
            )
        });
        if written.is_absolute() || !inside {
            continue;
        }
        let target = dir.join(written);
        let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else {
            continue;
        };
        std::fs::create_dir_all(parent)?;
        let bytes = std::fs::read(&input.path)?;
        formation::io::output::write_file(parent, &name.to_string_lossy(), &bytes)?;
    }
    Ok(())
}

/// Draws the figures of the run in `dir` (unless disabled) and writes its
/// `report.html`; returns the figure files and the report's path.
fn illustrate(dir: &Path, options: &Options) -> Result<(Vec<PathBuf>, PathBuf)> {
    let run = RunData::load(dir)
        .with_context(|| format!("cannot read back the run in {}", dir.display()))?;
    let (files, svgs) = if options.figures {
        let files =
            figures::draw_run(&run, dir, &options.formats).context("cannot draw the figures")?;
        (
            files,
            figures::run_svgs(&run).context("cannot draw the figures")?,
        )
    } else {
        (Vec::new(), Vec::new())
    };
    let inline: Vec<(&str, &str)> = svgs
        .iter()
        .map(|f| (f.title.as_str(), f.svg.as_str()))
        .collect();
    let html = report::run_report(&run, &inline);
    let path = write_file(dir, "report.html", html.as_bytes())
        .with_context(|| format!("cannot write to {}", dir.display()))?;
    Ok((files, path))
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
    if let Some(n) = &r.network {
        let _ = writeln!(
            o,
            "  network                 agents every {} s; {} of {} messages delivered, {} lost",
            n.period, n.messages_delivered, n.messages_sent, n.messages_lost
        );
        for f in &n.failures {
            let _ = writeln!(
                o,
                "  failure                 {} at t = {} s",
                Robot::numbered(f.robot),
                f.at
            );
        }
        let lost: Vec<(usize, f64)> = r
            .per_follower
            .iter()
            .flatten()
            .filter_map(|f| Some((f.id, *f.network.as_ref()?.path_lost_at.first()?)))
            .collect();
        if r.followers > PER_FOLLOWER_LIST_UP_TO && !lost.is_empty() {
            let first = lost.iter().map(|&(_, t)| t).fold(f64::INFINITY, f64::min);
            let _ = writeln!(
                o,
                "  paths to the leader     {} followers lost theirs, the first at t = {first} s",
                lost.len()
            );
        } else {
            for (id, t) in lost {
                let _ = writeln!(
                    o,
                    "  follower {id}              lost its path to the leader at t = {t} s"
                );
            }
        }
    }
    if let Some(d) = &r.deployment {
        deployment_report(&mut o, d);
    }
    if r.followers > PER_FOLLOWER_LIST_UP_TO
        && let Some(d) = FollowerDistribution::of_summary(r)
    {
        distribution_table(&mut o, &d, s.estimator.mode == Mode::Distributed);
    }
    let _ = writeln!(o, "  wall time               {:.3} s", r.wall_time_s);
    o
}

/// A deployed run: its processes' timing and silences.
fn deployment_report(o: &mut String, d: &DeploymentSummary) {
    let _ = writeln!(
        o,
        "  deployment              agents every {} s at {}x real time; {} of {} periods missed",
        d.period, d.rate, d.missed_periods, d.periods
    );
    if let Some(l) = &d.command_latency {
        let _ = writeln!(
            o,
            "  command latency         median {:.3} ms, p99 {:.3} ms, max {:.3} ms ({} commands)",
            l.median_ms, l.p99_ms, l.max_ms, l.samples
        );
    }
    for f in &d.failures {
        let _ = writeln!(
            o,
            "  silent                  {} from t = {} s (held at zero speed)",
            Robot::numbered(f.robot),
            f.at
        );
    }
    let malformed: u64 = d
        .robots
        .iter()
        .map(|r| r.malformed + r.agent.as_ref().map_or(0, |a| a.malformed))
        .sum();
    if malformed + d.stray_messages > 0 {
        let _ = writeln!(
            o,
            "  malformed messages      {} dropped",
            malformed + d.stray_messages
        );
    }
}

/// The main per-follower quantities of a large team: their minimum,
/// percentiles and maximum, one line each.
fn distribution_table(o: &mut String, d: &FollowerDistribution, distributed: bool) {
    let _ = writeln!(
        o,
        "  per follower            {:>10} {:>10} {:>10} {:>10} {:>10}",
        "min", "p50", "p90", "p99", "max"
    );
    let mut rows: Vec<(&str, &Distribution)> = vec![
        ("final pos. error m", &d.final_position_error),
        ("final heading rad", &d.final_heading_error),
    ];
    if distributed {
        rows.push(("final estim. error m", &d.final_estimation_error));
    }
    rows.extend([
        ("peak lin. acc. m/s²", &d.peak_linear_accel),
        ("peak ang. acc rad/s²", &d.peak_angular_accel),
        ("max |v| m/s", &d.max_abs_v),
        ("max |ω| rad/s", &d.max_abs_omega),
    ]);
    for (name, d) in rows {
        let _ = write!(o, "    {name:<20}");
        for x in [d.min, d.p50, d.p90, d.p99, d.max] {
            let _ = write!(o, " {x:>10.3e}");
        }
        o.push('\n');
    }
}
