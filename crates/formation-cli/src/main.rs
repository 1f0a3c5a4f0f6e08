//! `formation`: run, check, compare and list formation-control scenarios, and
//! reproduce the paper.
//!
//! A thin layer over the `formation` and `formation-report` libraries: argument
//! parsing, messages and exit codes (0 success, 1 a run that failed, 2 invalid
//! input).

mod bench;
mod check;
mod compare;
#[cfg(feature = "zenoh")]
mod deploy;
mod failure;
mod input;
mod reproduce;
#[cfg(all(feature = "zenoh", feature = "mcap"))]
mod ros2_mcap;
mod run;
mod sweep;

use clap::{Parser, Subcommand};
use failure::{Failure, invalid};
use formation::io::output::RobotSelection;
use formation::scenario::overrides::Override;
use formation::scenario::presets::{self, PRESETS};
use formation::sim::benchmark::Graph;
use formation_report::figures::Format;
use input::{load_with, unknown_preset};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[global_allocator]
static ALLOCATOR: bench::Counting = bench::Counting;

/// `path` or `grid`.
fn graph(arg: &str) -> Result<Graph, String> {
    Graph::parse(arg).ok_or_else(|| format!("unknown graph {arg:?} (path, grid)"))
}

/// Distributed leader-follower formation control of unicycle robots.
///
/// With no command, runs the `paper-formation` preset into out/paper-formation/.
#[derive(Parser)]
#[command(name = "formation", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Print nothing but errors (no progress bar, no summary).
    #[arg(long, short, global = true)]
    quiet: bool,
}

/// `png,svg` and the like.
fn formats(arg: &str) -> Result<Format, String> {
    Format::parse(arg).ok_or_else(|| format!("unknown format {arg:?} (png, svg)"))
}

/// `KEY=VALUE`.
fn set(arg: &str) -> Result<Override, String> {
    Override::parse(arg).map_err(|e| e.to_string())
}

/// `all` or `1,2,17`.
fn robots(arg: &str) -> Result<RobotSelection, String> {
    arg.parse()
}

/// `formation sweep SWEEP.toml …` or `formation sweep merge DIR… --out DIR`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// The sweep file.
    #[arg(required = true)]
    sweep: Option<PathBuf>,
    /// Output folder [default: out/STEM/, STEM the sweep file's]; runs it
    /// already holds are skipped.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Runs at a time [default: the number of cores]; each run is
    /// single-threaded, and the rows are the same whatever the number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Run only the I-th of N deterministic slices of the runs (1 ≤ I ≤ N);
    /// no figures (merge the shards to draw them).
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    #[command(flatten)]
    drawing: DrawingArgs,
}

/// The figures of a sweep.
#[derive(clap::Args)]
struct DrawingArgs {
    /// Draw no figures and no report.html.
    #[arg(long)]
    no_figures: bool,
    /// Figure formats, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "png,svg", value_parser = formats)]
    formats: Vec<Format>,
}

impl DrawingArgs {
    fn drawing(self) -> sweep::Drawing {
        sweep::Drawing {
            figures: !self.no_figures,
            formats: self.formats,
        }
    }
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join the results of a sweep's shards into exactly the rows of the whole
    /// sweep (every shard must come from the same sweep file).
    Merge {
        /// The shards' output folders.
        #[arg(required = true, num_args = 1..)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Merge even if runs are missing (no figures then); by default an
        /// incomplete sweep is an error naming the missing runs.
        #[arg(long)]
        partial: bool,
        #[command(flatten)]
        drawing: DrawingArgs,
    },
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file or a preset; writes timeseries.csv, summary.json,
    /// the figures and report.html.
    Run {
        /// A scenario file (.toml) or a preset name (see `formation presets`).
        #[arg(default_value = "paper-formation")]
        scenario: String,
        /// Output folder [default: out/NAME/, NAME the scenario's name].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Draw no figures (report.html is still written, without them).
        #[arg(long)]
        no_figures: bool,
        /// Figure formats, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "png,svg", value_parser = formats)]
        formats: Vec<Format>,
        /// Run the continuous-time closed loop even if the scenario has a
        /// [network] section (which otherwise runs every robot as its own agent).
        #[arg(long)]
        continuous: bool,
        /// The followers written in full in timeseries.csv: `all`, or numbers
        /// such as `1,2,17` (with the team's statistics instead of the other
        /// followers' columns) [default: all up to 50 followers, none above].
        #[arg(long, value_name = "all|N,N,…", value_parser = robots)]
        robots: Option<RobotSelection>,
        /// Override a key of the scenario by its dotted path, followers counted
        /// from 1 (`duration=20`, `estimator.alpha=10`, `follower.2.gains=[1,1,1]`);
        /// the value is TOML, or else text. Repeatable; validated like the file.
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = set)]
        sets: Vec<Override>,
        /// Also write run.mcap, a log of the run to open in Foxglove: the
        /// robots' poses, formation points, estimates, commands and E (needs a
        /// build with `--features mcap`).
        #[arg(long)]
        mcap: bool,
    },
    /// Compare runs side by side: overlaid figures, a metrics table (Markdown and
    /// CSV) and report.html. Each RUN is a run folder, a scenario file or a preset
    /// (run first, into DIR/runs/).
    Compare {
        /// Two or more runs.
        #[arg(required = true, num_args = 2..)]
        runs: Vec<String>,
        /// Output folder [default: out/compare/].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Figure formats, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "png,svg", value_parser = formats)]
        formats: Vec<Format>,
    },
    /// Reproduce the paper: run every experiment and ablation its claims need,
    /// and write the report (DIR/reproduction.md with its figures under
    /// DIR/img/reproduction/, and DIR/report.html) with a verdict on each claim.
    Reproduce {
        /// Output folder [default: out/reproduce/].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Figure formats besides PNG (which the Markdown shows), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "png", value_parser = formats)]
        formats: Vec<Format>,
    },
    /// Run a parameter sweep (docs/sweeps.md): the product of its axes, on
    /// every core, into DIR/results.csv and results.json, with figures and
    /// report.html; or one shard of it; `formation sweep merge` joins shards.
    Sweep(SweepArgs),
    /// Validate a scenario and print the facts of its communication graph.
    Check {
        /// A scenario file (.toml) or a preset name.
        scenario: String,
        /// Override a key, as `formation run --set`.
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = set)]
        sets: Vec<Override>,
    },
    /// Measure robot-steps per second of generated swarms (RK4, distributed
    /// estimator, bioinspired followers) on path and grid graphs, with the
    /// factorization time, the peak heap per robot and the hardware floor.
    Bench {
        /// Team sizes (followers), comma-separated.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "4,100,10000,100000,1000000"
        )]
        sizes: Vec<usize>,
        /// Graphs, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "path,grid", value_parser = graph)]
        graphs: Vec<Graph>,
        /// Thread counts, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1,2")]
        threads: Vec<usize>,
        /// RK4 steps per run [default: 10^7 robot-steps, at least 100 steps].
        #[arg(long)]
        steps: Option<usize>,
        /// Runs per configuration; the median is reported.
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Skip the floor kernel.
        #[arg(long)]
        no_floor: bool,
        /// Also measure the safety filter's cost per robot-step (docs/method.md §14).
        #[arg(long)]
        safety: bool,
        /// End with the table in Markdown, as the README's performance section
        /// gives it.
        #[arg(long)]
        markdown: bool,
    },
    /// Run robots' agents in real time over Zenoh: each reads its pose on
    /// formation/TEAM/pose/ID (or, with --pose-topic, from ROS 2, ticking on
    /// its own clock) and its neighbours' messages, and publishes its estimate
    /// and its command (feature `zenoh`).
    #[cfg(feature = "zenoh")]
    Agent {
        /// A scenario file (.toml) or a preset name.
        scenario: String,
        #[command(flatten)]
        hosted: deploy::HostedArgs,
        #[command(flatten)]
        team: deploy::TeamArgs,
        #[command(flatten)]
        net: deploy::NetArgs,
        #[command(flatten)]
        ros2: deploy::Ros2Args,
        #[command(flatten)]
        poses: deploy::PoseArgs,
    },
    /// Simulate ROS 2 robot drivers: each subscribes to cmd_vel, moves its
    /// body, and publishes nav_msgs/msg/Odometry on odom, on rmw_zenoh's keys
    /// (feature `zenoh`).
    #[cfg(feature = "zenoh")]
    Robot {
        /// A scenario file (.toml) or a preset name: the robots' start poses
        /// and bodies.
        scenario: String,
        #[command(flatten)]
        hosted: deploy::HostedArgs,
        #[command(flatten)]
        net: deploy::NetArgs,
        #[command(flatten)]
        ros2: deploy::Ros2Args,
        #[command(flatten)]
        clock: deploy::ClockArgs,
        /// Odometry messages per second (of run time), per robot.
        #[arg(long, default_value_t = 50.0)]
        odom_rate: f64,
        /// Exit at this run time, s [default: run until Ctrl-C or SIGTERM].
        #[arg(long, value_name = "S")]
        until: Option<f64>,
    },
    /// Simulate the robots' bodies for agents running elsewhere: integrates
    /// every robot's kinematics at dt, RATE times faster than real time,
    /// publishes the poses, applies the commands, and writes timeseries.csv and
    /// summary.json (feature `zenoh`).
    #[cfg(feature = "zenoh")]
    World {
        /// A scenario file (.toml) or a preset name.
        scenario: String,
        /// Simulated seconds per wall-clock second.
        #[arg(long, default_value_t = 1.0)]
        rate: f64,
        /// Run time without a command after which a robot is held at zero
        /// speed, s [default: the scenario's network.silence, else 1].
        #[arg(long)]
        silence: Option<f64>,
        /// Output folder [default: out/NAME/].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Also write run.mcap, a log of the run for Foxglove (feature `mcap`).
        #[arg(long)]
        mcap: bool,
        #[command(flatten)]
        team: deploy::TeamArgs,
        #[command(flatten)]
        net: deploy::NetArgs,
    },
    /// Start the world and one agent process per robot on loopback — or, with
    /// --ros2, simulated ROS 2 robot drivers and agents on their own clocks,
    /// no world —, wait for the run to end, and stop everything (feature
    /// `zenoh`).
    #[cfg(feature = "zenoh")]
    Launch {
        /// A scenario file (.toml) or a preset name.
        scenario: String,
        /// Simulated seconds per wall-clock second.
        #[arg(long, default_value_t = 1.0)]
        rate: f64,
        /// Kill robot ROBOT's process when the run reaches T s, such as 3@20
        /// (repeatable).
        #[arg(long, value_name = "ROBOT@T")]
        kill: Vec<formation_zenoh::launch::Kill>,
        /// Output folder [default: out/NAME/]; the agents' logs go to its
        /// agents/ folder.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Also write run.mcap, a log of the run for Foxglove (feature `mcap`);
        /// with --ros2, with the Twists the robots were sent.
        #[arg(long)]
        mcap: bool,
        #[command(flatten)]
        team: deploy::TeamArgs,
        /// Also publish every robot's commands as ROS 2 Twists in this domain,
        /// robot N under the namespace /robotN.
        #[arg(long, value_name = "N")]
        ros2_domain: Option<u32>,
        #[command(flatten)]
        ros2_team: deploy::Ros2LaunchArgs,
        /// Where the world listens and the agents connect, such as
        /// tcp/127.0.0.1:7447 [default: a free loopback port].
        #[arg(long, value_name = "ENDPOINT")]
        endpoint: Option<String>,
        /// Run every process secured with the team's keys from `formation keys`.
        #[arg(long, value_name = "DIR")]
        secure: Option<PathBuf>,
    },
    /// Generate a team's keys for a secured deployment: a certificate
    /// authority, and a certificate, key and Zenoh configuration (mutual TLS,
    /// access control) for the world, the launcher and each robot (feature
    /// `zenoh`).
    #[cfg(feature = "zenoh")]
    Keys {
        /// A scenario file (.toml) or a preset name: the team.
        scenario: String,
        /// The folder to write; it must not exist or be empty.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// The team: the `formation/<TEAM>/…` key prefix [default: the scenario's name].
        #[arg(long)]
        team: Option<String>,
        /// Days the certificates are valid.
        #[arg(long, default_value_t = 365)]
        days: u32,
    },
    /// List the built-in presets, one per line.
    Presets,
    /// Print a preset's scenario file, as a starting point for your own.
    Preset {
        /// The preset's name.
        name: String,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Run {
        scenario: "paper-formation".to_owned(),
        out: None,
        no_figures: false,
        formats: vec![Format::Png, Format::Svg],
        continuous: false,
        robots: None,
        sets: Vec::new(),
        mcap: false,
    });
    match execute(command, cli.quiet) {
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

fn execute(command: Command, quiet: bool) -> Result<(), Failure> {
    let report = match command {
        Command::Run {
            scenario,
            out,
            no_figures,
            formats,
            continuous,
            robots,
            sets,
            mcap,
        } => {
            let (scenario, text) = load_with(&scenario, &sets)?;
            let options = run::Options {
                figures: !no_figures,
                formats,
                quiet,
                continuous,
                robots,
                mcap,
            };
            run::run(&scenario, &text, out, &options)?
        }
        Command::Compare { runs, out, formats } => compare::compare(&runs, out, &formats, quiet)?,
        Command::Reproduce { out, formats } => reproduce::reproduce(out, &formats, quiet)?,
        Command::Sweep(args) => match (args.merge, args.sweep) {
            (
                Some(SweepCommand::Merge {
                    dirs,
                    out,
                    partial,
                    drawing,
                }),
                _,
            ) => sweep::merge_shards(&dirs, &out, partial, &drawing.drawing(), quiet)?,
            (None, Some(file)) => sweep::sweep(
                &file,
                args.out,
                args.jobs.map(|j| j as usize),
                args.shard.as_deref(),
                &args.drawing.drawing(),
                quiet,
            )?,
            (None, None) => return Err(invalid(anyhow::anyhow!("a sweep file is required"))),
        },
        Command::Check { scenario, sets } => check::check(&load_with(&scenario, &sets)?.0),
        Command::Bench {
            sizes,
            graphs,
            threads,
            steps,
            repeats,
            no_floor,
            safety,
            markdown,
        } => {
            if let Some(bad) = sizes.iter().find(|&&n| n == 0 || n > 10_000_000) {
                return Err(invalid(anyhow::anyhow!(
                    "--sizes: {bad} followers is out of range (1 to 10000000)"
                )));
            }
            if threads.contains(&0) || steps == Some(0) || repeats == 0 {
                return Err(invalid(anyhow::anyhow!(
                    "--threads, --steps and --repeats must be at least 1"
                )));
            }
            let plan = bench::Plan {
                sizes,
                graphs,
                threads,
                steps,
                repeats,
                floor: !no_floor,
                safety,
                markdown,
            };
            let mut stdout = std::io::stdout();
            bench::bench(&plan, &mut |line| {
                if !quiet {
                    let _ = writeln!(stdout, "{line}");
                }
            })
            .map_err(|e| Failure::Run(anyhow::Error::new(e).context("the benchmark failed")))?;
            String::new()
        }
        #[cfg(feature = "zenoh")]
        Command::Agent {
            scenario,
            hosted,
            team,
            net,
            ros2,
            poses,
        } => deploy::agent(&scenario, &hosted, &team, &net, &ros2, &poses)?,
        #[cfg(feature = "zenoh")]
        Command::Robot {
            scenario,
            hosted,
            net,
            ros2,
            clock,
            odom_rate,
            until,
        } => deploy::robot(&scenario, &hosted, &net, &ros2, &clock, odom_rate, until)?,
        #[cfg(feature = "zenoh")]
        Command::World {
            scenario,
            rate,
            silence,
            out,
            mcap,
            team,
            net,
        } => deploy::world(&scenario, rate, silence, out, mcap, &team, &net, quiet)?,
        #[cfg(feature = "zenoh")]
        Command::Launch {
            scenario,
            rate,
            kill,
            out,
            mcap,
            team,
            ros2_domain,
            ros2_team,
            endpoint,
            secure,
        } => {
            let args = deploy::LaunchArgs {
                rate,
                kills: kill,
                out,
                mcap,
                ros2_domain,
                ros2_team,
                endpoint,
                secure,
            };
            deploy::launch(&scenario, args, &team, quiet)?
        }
        #[cfg(feature = "zenoh")]
        Command::Keys {
            scenario,
            out,
            team,
            days,
        } => deploy::keys(&scenario, &out, team.as_deref(), days)?,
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
    if quiet {
        return Ok(());
    }
    emit(&report)
}
