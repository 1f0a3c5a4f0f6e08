//! A finished run, loaded for drawing: the scenario, the summary and the time
//! series, reduced to what a figure or a replay needs.
//!
//! Both formats of `timeseries.csv` load (told apart by the header): full, with
//! every follower, and aggregate, with the team's statistics and only some
//! followers (see [`Columns`]). Per-follower data are those of the followers
//! in the file, [`RunData::follower_ids`]; an aggregate run of a large team
//! costs per row only what its selected followers do.
//!
//! Time series are downsampled for drawing without hiding peaks: the rows are cut
//! into at most [`BUCKETS`] buckets and each line keeps, per bucket, its minimum
//! and its maximum (in time order). Paths and replay frames are decimated
//! uniformly (they are smooth).

use formation::io::output::{AGGREGATE_COLUMNS, Columns, RobotSelection};
use formation::metrics::Summary;
use formation::model::angle::wrap;
use formation::model::unicycle::Pose;
use formation::scenario::{Mode, Scenario, ScenarioError};
use std::path::{Path, PathBuf};

/// Buckets per line: a line has at most twice as many points.
pub const BUCKETS: usize = 1000;
/// Points per trajectory, at most.
pub const PATH_POINTS: usize = 4000;
/// Frames of the replay, at most.
pub const FRAMES: usize = 1500;
/// Formation snapshots drawn on the trajectory figure.
pub const SNAPSHOTS: usize = 5;

/// A time series ready to draw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Line {
    /// Times, s, increasing.
    pub t: Vec<f64>,
    /// Values.
    pub v: Vec<f64>,
}

impl Line {
    /// Smallest and largest value, `None` when empty.
    pub fn range(&self) -> Option<(f64, f64)> {
        let mut it = self.v.iter().copied().filter(|x| x.is_finite());
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), x| (lo.min(x), hi.max(x))))
    }
}

/// A planar path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Path2 {
    /// m
    pub x: Vec<f64>,
    /// m
    pub y: Vec<f64>,
}

/// The whole team at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// s
    pub t: f64,
    /// The virtual reference robot.
    pub reference: Pose,
    /// The leader.
    pub leader: Pose,
    /// The followers of [`RunData::follower_ids`], in order.
    pub followers: Vec<Pose>,
    /// Their true formation points `p_0 + R(θ_0) o_i`.
    pub formation_points: Vec<[f64; 2]>,
}

/// A run loaded from its output folder.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The run's name (the scenario's).
    pub name: String,
    /// The folder it was loaded from.
    pub dir: PathBuf,
    /// The scenario file as run.
    pub scenario_toml: String,
    /// The validated scenario.
    pub scenario: Scenario,
    /// `summary.json`.
    pub summary: Summary,
    /// Number of followers `n`.
    pub followers: usize,
    /// Global-information mode (no estimator).
    pub global: bool,
    /// Undirected follower links `(i, j)`, 0-based.
    pub links: Vec<(usize, usize)>,
    /// Followers that hear the leader, 0-based.
    pub hears_leader: Vec<usize>,
    /// Number of rows of `timeseries.csv`.
    pub rows: usize,
    /// The format of `timeseries.csv`.
    pub columns: Columns,
    /// The numbers (from 1) of the followers whose columns the time series
    /// holds, in order: every follower of a full run, the selected ones of an
    /// aggregate run. Every per-follower vector below has one entry for each.
    pub follower_ids: Vec<usize>,

    /// Trajectories.
    pub reference_path: Path2,
    /// Trajectories.
    pub leader_path: Path2,
    /// Trajectories, one per follower of `follower_ids`.
    pub follower_paths: Vec<Path2>,
    /// A few instants, evenly spread, first and last included.
    pub snapshots: Vec<Frame>,
    /// The replay, evenly spread, first and last included.
    pub frames: Vec<Frame>,

    /// `v_r(t)`, `ω_r(t)`.
    pub reference_v: Line,
    /// rad/s
    pub reference_omega: Line,
    /// The leader's commands.
    pub leader_v: Line,
    /// rad/s
    pub leader_omega: Line,
    /// `‖p_0 − p_r‖`, m.
    pub leader_position_error: Line,
    /// `wrap(θ_0 − θ_r)`, rad (signed).
    pub leader_heading_error: Line,
    /// The leader's true `x_0`, `y_0`, `θ_0` (unwrapped), for the estimate figures.
    pub leader_x: Line,
    /// m
    pub leader_y: Line,
    /// rad
    pub leader_theta: Line,

    /// The commands of each follower of `follower_ids`.
    pub follower_v: Vec<Line>,
    /// rad/s
    pub follower_omega: Vec<Line>,
    /// Each follower's `ρ_i`, m.
    pub formation_error: Vec<Line>,
    /// Each follower's `wrap(θ_i − θ_0)`, rad.
    pub formation_heading_error: Vec<Line>,
    /// `E(t)`.
    pub total_error: Line,
    /// `max_i ρ_i` over the whole team, m (empty without followers).
    pub max_position_error: Line,
    /// `mean_i ρ_i` over the whole team, m (empty without followers).
    pub mean_position_error: Line,
    /// `max_i ‖(x̂_i, ŷ_i) − p_0‖` over the whole team, m (0 in global mode;
    /// empty without followers).
    pub max_estimation_position_error: Line,
    /// `max_i |wrap(θ̂_i − θ_0)|`, rad (as above).
    pub max_estimation_heading_error: Line,
    /// `max_i |v̂_i − v_0|`, m/s (as above).
    pub max_estimation_speed_error: Line,

    /// Each follower's `x̂_i`, `ŷ_i`, `θ̂_i`, `v̂_i` (empty in global mode).
    pub estimate_x: Vec<Line>,
    /// m
    pub estimate_y: Vec<Line>,
    /// rad
    pub estimate_theta: Vec<Line>,
    /// m/s
    pub estimate_v: Vec<Line>,
    /// `‖(x̂_i, ŷ_i) − p_0‖`, m (empty in global mode).
    pub estimation_position_error: Vec<Line>,
    /// `wrap(θ̂_i − θ_0)`, rad (empty in global mode).
    pub estimation_heading_error: Vec<Line>,
    /// `v̂_i − v_0`, m/s (empty in global mode).
    pub estimation_speed_error: Vec<Line>,
}

/// Why a run folder cannot be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A file is missing or unreadable.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// `scenario.toml` does not validate.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// `summary.json` or `timeseries.csv` is not what `formation run` writes.
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// Min/max-per-bucket downsampling of one line, fed row by row.
#[derive(Debug, Clone)]
struct Bucketed {
    rows: usize,
    line: Line,
    bucket: Option<usize>,
    /// `(t, v)` of the current bucket's minimum and maximum.
    low: (f64, f64),
    high: (f64, f64),
}

impl Bucketed {
    fn new(rows: usize) -> Self {
        Self {
            rows,
            line: Line::default(),
            bucket: None,
            low: (0.0, f64::INFINITY),
            high: (0.0, f64::NEG_INFINITY),
        }
    }

    fn flush(&mut self) {
        if self.bucket.is_none() {
            return;
        }
        let (a, b) = if self.low.0 <= self.high.0 {
            (self.low, self.high)
        } else {
            (self.high, self.low)
        };
        for (i, (t, v)) in [a, b].into_iter().enumerate() {
            if i == 0 || t != a.0 {
                self.line.t.push(t);
                self.line.v.push(v);
            }
        }
        self.low = (0.0, f64::INFINITY);
        self.high = (0.0, f64::NEG_INFINITY);
    }

    fn push(&mut self, row: usize, t: f64, v: f64) {
        let bucket = row * BUCKETS / self.rows.max(1);
        if self.bucket != Some(bucket) {
            self.flush();
            self.bucket = Some(bucket);
        }
        if v < self.low.1 {
            self.low = (t, v);
        }
        if v > self.high.1 {
            self.high = (t, v);
        }
    }

    fn finish(mut self) -> Line {
        self.flush();
        self.line
    }
}

/// Whether row `row` of `rows` is one of `count` evenly spread picks (the first
/// and last rows always are).
fn picked(row: usize, rows: usize, count: usize) -> bool {
    if rows <= count || row + 1 == rows {
        return true;
    }
    let every = (rows - 1).div_ceil(count.max(2) - 1);
    row.is_multiple_of(every)
}

fn read(path: &Path) -> Result<String, LoadError> {
    std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        path: path.to_owned(),
        source,
    })
}

/// Where a time series keeps what: column indices.
struct Layout {
    columns: Columns,
    /// The followers in the file, from 1.
    ids: Vec<usize>,
    /// Each one's `x` column (then `y`, `θ`, `v`, `ω`).
    robot_at: Vec<usize>,
    /// Each one's `x̂` column (then `ŷ`, `θ̂`, `v̂`).
    estimate_at: Vec<usize>,
    /// `E` (with followers).
    total_at: Option<usize>,
    /// `max_position_error` and the other team statistics (aggregate runs
    /// with followers).
    stats_at: Option<usize>,
}

impl Layout {
    /// The layout of `header` for a team of `n`: full or aggregate.
    fn of(header: &csv::StringRecord, n: usize) -> Option<Layout> {
        let columns = if header.iter().eq(formation::io::output::timeseries_header(n)
            .iter()
            .map(String::as_str))
        {
            Columns::Full
        } else {
            // The selected followers' numbers, from their `rk_x` columns.
            let robots = header
                .iter()
                .skip(11)
                .filter_map(|h| h.strip_prefix('r')?.strip_suffix("_x")?.parse().ok())
                .collect();
            let columns = Columns::for_team(n, Some(RobotSelection::List(robots))).ok()?;
            if header
                .iter()
                .ne(columns.header(n).iter().map(String::as_str))
            {
                return None;
            }
            columns
        };
        let layout = match &columns {
            Columns::Full => Layout {
                ids: (1..=n).collect(),
                robot_at: (0..n).map(|i| 11 + 5 * i).collect(),
                estimate_at: (0..n).map(|i| 11 + 5 * n + 4 * i).collect(),
                total_at: (n > 0).then_some(11 + 9 * n),
                stats_at: None,
                columns,
            },
            Columns::Aggregate { robots } => {
                let k = robots.len();
                Layout {
                    ids: robots.clone(),
                    robot_at: (0..k).map(|j| 11 + 9 * j).collect(),
                    estimate_at: (0..k).map(|j| 16 + 9 * j).collect(),
                    total_at: (n > 0).then_some(11 + 9 * k),
                    stats_at: (n > 0).then_some(12 + 9 * k),
                    columns,
                }
            }
        };
        Some(layout)
    }
}

impl RunData {
    /// Whether the time series is aggregate (only some followers in it).
    pub fn is_aggregate(&self) -> bool {
        matches!(self.columns, Columns::Aggregate { .. })
    }

    /// Loads the run in `dir`: `scenario.toml`, `summary.json` and
    /// `timeseries.csv`, as `formation run` writes them.
    pub fn load(dir: &Path) -> Result<Self, LoadError> {
        let scenario_path = dir.join("scenario.toml");
        let scenario_toml = read(&scenario_path)?;
        let stem = dir
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let scenario = Scenario::from_toml_in(
            &scenario_toml,
            &scenario_path.display().to_string(),
            &stem,
            dir,
        )?;
        let summary_path = dir.join("summary.json");
        let summary: Summary =
            serde_json::from_str(&read(&summary_path)?).map_err(|e| LoadError::Format {
                path: summary_path.clone(),
                reason: e.to_string(),
            })?;
        let n = scenario.followers.len();
        let global = scenario.estimator.mode == Mode::Global;
        let (links, hears_leader) = match &scenario.graph {
            Some(g) => (
                g.edges().map(|(i, j, _)| (i, j)).collect(),
                g.hears_leader(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        let csv_path = dir.join("timeseries.csv");
        let rows = (scenario.duration / scenario.sample).round() as usize + 1;
        let format = |reason: String| LoadError::Format {
            path: csv_path.clone(),
            reason,
        };
        let mut reader = csv::Reader::from_path(&csv_path).map_err(|e| format(e.to_string()))?;
        let header = reader.headers().map_err(|e| format(e.to_string()))?.clone();
        let layout = Layout::of(&header, n).ok_or_else(|| {
            format(format!(
                "its columns are those of neither a full nor an aggregate run of {n} followers"
            ))
        })?;
        let k = layout.ids.len();

        let offsets: Vec<[f64; 2]> = layout
            .ids
            .iter()
            .map(|&id| scenario.followers[id - 1].offset)
            .collect();
        let lines = |count: usize| vec![Bucketed::new(rows); count];
        let mut one: [Bucketed; 9] = std::array::from_fn(|_| Bucketed::new(rows));
        let mut per = [lines(k), lines(k), lines(k), lines(k)];
        let mut stats: [Bucketed; AGGREGATE_COLUMNS.len() - 1] =
            std::array::from_fn(|_| Bucketed::new(rows));
        let estimated = if global { 0 } else { k };
        let mut est = [
            lines(estimated),
            lines(estimated),
            lines(estimated),
            lines(estimated),
            lines(estimated),
            lines(estimated),
            lines(estimated),
        ];
        let mut total = Bucketed::new(rows);
        let mut reference_path = Path2::default();
        let mut leader_path = Path2::default();
        let mut follower_paths = vec![Path2::default(); k];
        let mut snapshots = Vec::new();
        let mut frames = Vec::new();
        let mut record = csv::StringRecord::new();
        let mut values = Vec::with_capacity(header.len());
        let mut row = 0;
        while reader
            .read_record(&mut record)
            .map_err(|e| format(e.to_string()))?
        {
            values.clear();
            for field in record.iter() {
                values.push(
                    field
                        .parse::<f64>()
                        .map_err(|e| format(format!("row {}: {e}", row + 1)))?,
                );
            }
            let col = |k: usize| values[k];
            let t = col(0);
            let pose = |at: usize| Pose::new(col(at), col(at + 1), col(at + 2));
            let reference = pose(1);
            let leader = pose(6);
            let follower = |j: usize| pose(layout.robot_at[j]);

            for (line, v) in one.iter_mut().zip([
                col(4),
                col(5),
                col(9),
                col(10),
                leader.distance(&reference),
                wrap(leader.theta - reference.theta),
                leader.x,
                leader.y,
                leader.theta,
            ]) {
                line.push(row, t, v);
            }
            let mut points = Vec::with_capacity(k);
            for i in 0..k {
                let p = follower(i);
                let point = leader.body_to_world(offsets[i]);
                points.push(point);
                let at = layout.robot_at[i];
                per[0][i].push(row, t, col(at + 3));
                per[1][i].push(row, t, col(at + 4));
                per[2][i].push(row, t, (p.x - point[0]).hypot(p.y - point[1]));
                per[3][i].push(row, t, wrap(p.theta - leader.theta));
                if !global {
                    let e = layout.estimate_at[i];
                    let (xh, yh, th, vh) = (col(e), col(e + 1), col(e + 2), col(e + 3));
                    for (line, v) in est.iter_mut().zip([
                        xh,
                        yh,
                        th,
                        vh,
                        (xh - leader.x).hypot(yh - leader.y),
                        wrap(th - leader.theta),
                        vh - col(9),
                    ]) {
                        line[i].push(row, t, v);
                    }
                }
            }
            if let Some(at) = layout.total_at {
                total.push(row, t, col(at));
            }
            // Read from an aggregate row, computed from a full one.
            let team = match layout.stats_at {
                Some(at) => Some(std::array::from_fn(|q| col(at + q))),
                None if k > 0 => Some(team_statistics(&values, &layout, &points, leader, global)),
                None => None,
            };
            if let Some(team) = team {
                for (line, v) in stats.iter_mut().zip(team) {
                    line.push(row, t, v);
                }
            }
            if picked(row, rows, PATH_POINTS) {
                for (path, p) in [(&mut reference_path, reference), (&mut leader_path, leader)]
                    .into_iter()
                    .chain(follower_paths.iter_mut().zip((0..k).map(follower)))
                {
                    path.x.push(p.x);
                    path.y.push(p.y);
                }
            }
            let frame = || Frame {
                t,
                reference,
                leader,
                followers: (0..k).map(follower).collect(),
                formation_points: points.clone(),
            };
            if picked(row, rows, FRAMES) {
                frames.push(frame());
            }
            if picked(row, rows, SNAPSHOTS) {
                snapshots.push(frame());
            }
            row += 1;
        }
        if row != rows {
            return Err(format(format!("{row} rows, expected {rows}")));
        }
        let finish =
            |v: Vec<Bucketed>| -> Vec<Line> { v.into_iter().map(Bucketed::finish).collect() };
        let [
            ref_v,
            ref_w,
            lead_v,
            lead_w,
            lead_pos,
            lead_head,
            lead_x,
            lead_y,
            lead_th,
        ] = one.map(Bucketed::finish);
        let [fv, fw, rho, head] = per.map(finish);
        let [ex, ey, eth, ev, epos, ehead, espeed] = est.map(finish);
        let [max_rho, mean_rho, max_est_pos, max_est_head, max_est_speed] =
            stats.map(Bucketed::finish);
        Ok(Self {
            name: scenario.name.clone(),
            dir: dir.to_owned(),
            scenario_toml,
            summary,
            followers: n,
            global,
            links,
            hears_leader,
            rows,
            columns: layout.columns,
            follower_ids: layout.ids,
            reference_path,
            leader_path,
            follower_paths,
            snapshots,
            frames,
            reference_v: ref_v,
            reference_omega: ref_w,
            leader_v: lead_v,
            leader_omega: lead_w,
            leader_position_error: lead_pos,
            leader_heading_error: lead_head,
            leader_x: lead_x,
            leader_y: lead_y,
            leader_theta: lead_th,
            follower_v: fv,
            follower_omega: fw,
            formation_error: rho,
            formation_heading_error: head,
            total_error: total.finish(),
            max_position_error: max_rho,
            mean_position_error: mean_rho,
            max_estimation_position_error: max_est_pos,
            max_estimation_heading_error: max_est_head,
            max_estimation_speed_error: max_est_speed,
            estimate_x: ex,
            estimate_y: ey,
            estimate_theta: eth,
            estimate_v: ev,
            estimation_position_error: epos,
            estimation_heading_error: ehead,
            estimation_speed_error: espeed,
            scenario,
        })
    }
}

/// The team statistics of a full row of at least one follower, whose
/// formation points are `points`, in the order of the aggregate columns after
/// `E`: `max ρ_i`, `mean ρ_i` and the largest estimation errors (0 in global
/// mode).
fn team_statistics(
    values: &[f64],
    layout: &Layout,
    points: &[[f64; 2]],
    leader: Pose,
    global: bool,
) -> [f64; 5] {
    let mut worst = [0.0f64; 4];
    let mut sum = 0.0;
    for (i, point) in points.iter().enumerate() {
        let at = layout.robot_at[i];
        let rho = (values[at] - point[0]).hypot(values[at + 1] - point[1]);
        let e = layout.estimate_at[i];
        let errors = if global {
            [rho, 0.0, 0.0, 0.0]
        } else {
            [
                rho,
                (values[e] - leader.x).hypot(values[e + 1] - leader.y),
                wrap(values[e + 2] - leader.theta).abs(),
                (values[e + 3] - values[9]).abs(),
            ]
        };
        for (w, x) in worst.iter_mut().zip(errors) {
            *w = w.max(x);
        }
        sum += rho;
    }
    let [max_rho, position, heading, speed] = worst;
    [max_rho, sum / points.len() as f64, position, heading, speed]
}
