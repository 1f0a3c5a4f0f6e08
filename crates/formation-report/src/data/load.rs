//! Loading a run folder: `scenario.toml`, `summary.json` and `timeseries.csv`
//! as `formation run` writes them, the rows read one by one into downsampled
//! lines, paths and frames (and, with bodies or a safety filter, their
//! columns' lines and flagged intervals).

use super::downsample::{Bucketed, FRAMES, PATH_POINTS, SNAPSHOTS, picked};
use super::layout::{Layout, LayoutError, Row};
use super::run::{BodySeries, Frame, RunData, SafetySeries};
use super::series::{Intervals, Line, Path2};
use formation::estimation::estimator::LeaderEstimate;
use formation::io::output::AGGREGATE_COLUMNS;
use formation::metrics::Summary;
use formation::metrics::formation_error::FollowerErrors;
use formation::model::angle::wrap;
use formation::model::unicycle::Heading;
use formation::scenario::{Mode, Scenario, ScenarioError};
use std::path::{Path, PathBuf};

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

fn read(path: &Path) -> Result<String, LoadError> {
    std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        path: path.to_owned(),
        source,
    })
}

impl RunData {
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
        let layout = Layout::of(&header, n).map_err(|e| {
            let columns = format!(
                "its columns are those of neither a full nor an aggregate run of {n} followers"
            );
            format(match e {
                LayoutError::Columns => columns,
                LayoutError::Bodies(reason) => {
                    format!("{columns}, followed by the robots' body columns: {reason}")
                }
                LayoutError::Safety(reason) => {
                    format!("{columns}, followed by the robots' safety columns: {reason}")
                }
            })
        })?;
        let k = layout.ids.len();
        let mut bodies: Vec<BodyLines> = layout
            .bodies
            .iter()
            .map(|b| BodyLines::new(rows, b.has_wheels(), b.has_torques()))
            .collect();
        let mut safety: Vec<SafetyLines> = layout
            .safety
            .iter()
            .map(|_| SafetyLines::new(rows))
            .collect();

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
            let r = Row::new(&values, &layout);
            let t = r.t();
            let reference = r.reference();
            let leader = r.leader();
            let heading = Heading::of(leader.theta);
            let [v_r, omega_r] = r.reference_twist();
            let [v0, omega0] = r.leader_twist();
            let followers: Vec<_> = (0..k).map(|j| r.follower(j)).collect();
            let points: Vec<[f64; 2]> = offsets
                .iter()
                .map(|&offset| leader.body_to_world_with(heading, offset))
                .collect();

            for (line, v) in one.iter_mut().zip([
                v_r,
                omega_r,
                v0,
                omega0,
                leader.distance(&reference),
                wrap(leader.theta - reference.theta),
                leader.x,
                leader.y,
                leader.theta,
            ]) {
                line.push(row, t, v);
            }
            // In global mode a follower's estimate is the leader's true state.
            let estimate = |j: usize| {
                if global {
                    LeaderEstimate {
                        pose: leader,
                        speed: v0,
                    }
                } else {
                    r.estimate(j)
                }
            };
            let errors: Vec<FollowerErrors> = (0..k)
                .map(|j| {
                    FollowerErrors::of(
                        &followers[j],
                        offsets[j],
                        &estimate(j),
                        &leader,
                        heading,
                        v0,
                    )
                })
                .collect();
            for (j, e) in errors.iter().enumerate() {
                let [v, omega] = r.follower_twist(j);
                for (line, value) in per.iter_mut().zip([v, omega, e.position, e.heading]) {
                    line[j].push(row, t, value);
                }
                if !global {
                    let hat = estimate(j);
                    // The figures draw the heading and speed errors signed.
                    for (line, value) in est.iter_mut().zip([
                        hat.pose.x,
                        hat.pose.y,
                        hat.pose.theta,
                        hat.speed,
                        e.estimate_position,
                        wrap(hat.pose.theta - leader.theta),
                        hat.speed - v0,
                    ]) {
                        line[j].push(row, t, value);
                    }
                }
            }
            if let Some(e) = r.total_error() {
                total.push(row, t, e);
            }
            for (b, lines) in bodies.iter_mut().enumerate() {
                let saturated = match r.saturated(b) {
                    0.0 => false,
                    1.0 => true,
                    other => {
                        return Err(format(format!(
                            "row {}: {} is {other}, not 0 or 1",
                            row + 1,
                            layout.bodies[b].saturated_name()
                        )));
                    }
                };
                lines.push(&r, b, row, t, saturated);
            }
            for (k, lines) in safety.iter_mut().enumerate() {
                let values = r.safety(k);
                let filtered = match values[4] {
                    0.0 => false,
                    1.0 => true,
                    other => {
                        return Err(format(format!(
                            "row {}: {} is {other}, not 0 or 1",
                            row + 1,
                            layout.safety[k].filtered_name()
                        )));
                    }
                };
                lines.push(values, row, t, filtered);
            }
            // Read from an aggregate row, computed from a full one.
            let team = match r.team_statistics() {
                Some(team) => Some(team),
                None if k > 0 => Some(team_statistics(&errors)),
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
                    .chain(follower_paths.iter_mut().zip(followers.iter().copied()))
                {
                    path.x.push(p.x);
                    path.y.push(p.y);
                }
            }
            let frame = || Frame {
                t,
                reference,
                leader,
                followers: followers.clone(),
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
        let bodies = layout
            .bodies
            .iter()
            .zip(bodies)
            .map(|(at, lines)| lines.finish(at.robot))
            .collect();
        let safety = layout
            .safety
            .iter()
            .zip(safety)
            .map(|(at, lines)| lines.finish(at.robot))
            .collect();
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
            bodies,
            safety,
            scenario,
        })
    }
}

/// One robot's body columns, being read.
struct BodyLines {
    v_cmd: Bucketed,
    omega_cmd: Bucketed,
    saturated: Intervals,
    saturated_rows: usize,
    wheels: Option<[Bucketed; 2]>,
    torques: Option<[Bucketed; 2]>,
}

impl BodyLines {
    fn new(rows: usize, wheels: bool, torques: bool) -> Self {
        let pair = || [Bucketed::new(rows), Bucketed::new(rows)];
        Self {
            v_cmd: Bucketed::new(rows),
            omega_cmd: Bucketed::new(rows),
            saturated: Intervals::default(),
            saturated_rows: 0,
            wheels: wheels.then(pair),
            torques: torques.then(pair),
        }
    }

    /// Body `b` of row `r`, row number `row` at time `t`, its flag read.
    fn push(&mut self, r: &Row<'_>, b: usize, row: usize, t: f64, saturated: bool) {
        let [v, omega] = r.command(b);
        self.v_cmd.push(row, t, v);
        self.omega_cmd.push(row, t, omega);
        self.saturated.push(t, saturated);
        self.saturated_rows += usize::from(saturated);
        for (lines, values) in [
            (&mut self.wheels, r.wheels(b)),
            (&mut self.torques, r.torques(b)),
        ] {
            if let (Some(lines), Some(values)) = (lines, values) {
                for (line, value) in lines.iter_mut().zip(values) {
                    line.push(row, t, value);
                }
            }
        }
    }

    fn finish(self, robot: usize) -> BodySeries {
        BodySeries {
            robot,
            v_cmd: self.v_cmd.finish(),
            omega_cmd: self.omega_cmd.finish(),
            saturated: self.saturated.finish(),
            saturated_rows: self.saturated_rows,
            wheels: self.wheels.map(|w| w.map(Bucketed::finish)),
            torques: self.torques.map(|w| w.map(Bucketed::finish)),
        }
    }
}

/// One robot's safety columns, being read.
struct SafetyLines {
    /// `v̂`, `ω̂`, `v`, `ω`.
    lines: [Bucketed; 4],
    filtered: Intervals,
    filtered_rows: usize,
    speed_change: f64,
}

impl SafetyLines {
    fn new(rows: usize) -> Self {
        Self {
            lines: std::array::from_fn(|_| Bucketed::new(rows)),
            filtered: Intervals::default(),
            filtered_rows: 0,
            speed_change: 0.0,
        }
    }

    /// The block's `values` of row number `row` at time `t`, its flag read.
    fn push(&mut self, values: [f64; 5], row: usize, t: f64, filtered: bool) {
        for (line, &value) in self.lines.iter_mut().zip(&values) {
            line.push(row, t, value);
        }
        self.filtered.push(t, filtered);
        self.filtered_rows += usize::from(filtered);
        let change = (values[0] - values[2]).abs();
        if change.is_finite() {
            self.speed_change += change;
        }
    }

    fn finish(self, robot: usize) -> SafetySeries {
        let [v_nominal, omega_nominal, v_safe, omega_safe] = self.lines.map(Bucketed::finish);
        SafetySeries {
            robot,
            v_nominal,
            omega_nominal,
            v_safe,
            omega_safe,
            filtered: self.filtered.finish(),
            filtered_rows: self.filtered_rows,
            speed_change: self.speed_change,
        }
    }
}

/// The team statistics of a full row from its followers' `errors` (at least
/// one), in the order of the aggregate columns after `E`: `max ρ_i`,
/// `mean ρ_i` and the largest estimation errors (0 in global mode).
fn team_statistics(errors: &[FollowerErrors]) -> [f64; AGGREGATE_COLUMNS.len() - 1] {
    let mut worst = [0.0f64; 4];
    let mut sum = 0.0;
    for e in errors {
        for (w, x) in worst.iter_mut().zip([
            e.position,
            e.estimate_position,
            e.estimate_heading,
            e.estimate_speed,
        ]) {
            *w = w.max(x);
        }
        sum += e.position;
    }
    let [max_rho, position, heading, speed] = worst;
    [max_rho, sum / errors.len() as f64, position, heading, speed]
}
