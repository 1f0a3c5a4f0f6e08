//! Output files (docs/scenario-format.md §6): `timeseries.csv`, streamed row by row, and
//! `summary.json`. Files are written under a temporary name and renamed only when
//! complete, so a failed run never leaves a half-written file under a final name.

use crate::dynamics::closed_loop::Snapshot;
use crate::metrics::Summary;
use crate::metrics::formation_error::FollowerErrors;
use crate::model::body::Body;
use crate::model::unicycle::Heading;
use crate::scenario::Scenario;
use crate::sim::simulation::Recorder;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Teams of up to this many followers get the full time series by default;
/// larger ones the aggregate columns (see [`Columns::for_team`]).
pub const FULL_COLUMNS_UP_TO: usize = 50;

/// The robot's own columns of the full time series.
const ROBOT_COLUMNS: [&str; 5] = ["x", "y", "theta", "v", "omega"];
/// A follower's estimate columns.
const ESTIMATE_COLUMNS: [&str; 4] = ["xhat", "yhat", "thetahat", "vhat"];
/// The columns of the aggregate time series after its selected robots.
pub const AGGREGATE_COLUMNS: [&str; 6] = [
    "E",
    "max_position_error",
    "mean_position_error",
    "max_estimation_position_error",
    "max_estimation_heading_error",
    "max_estimation_speed_error",
];

/// The `timeseries.csv` header for `n` followers (docs/scenario-format.md §6).
pub fn timeseries_header(n: usize) -> Vec<String> {
    let mut h = leading_columns();
    for r in 1..=n {
        robot_columns(&mut h, r, &ROBOT_COLUMNS);
    }
    for r in 1..=n {
        robot_columns(&mut h, r, &ESTIMATE_COLUMNS);
    }
    if n > 0 {
        h.push("E".to_owned());
    }
    h
}

/// `t`, the reference robot's and the leader's columns.
fn leading_columns() -> Vec<String> {
    let mut h: Vec<String> = ["t", "ref_x", "ref_y", "ref_theta", "ref_v", "ref_omega"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    robot_columns(&mut h, 0, &ROBOT_COLUMNS);
    h
}

fn robot_columns(h: &mut Vec<String>, robot: usize, quantities: &[&str]) {
    h.extend(quantities.iter().map(|q| format!("r{robot}_{q}")));
}

/// Which followers get columns of their own, as `formation run --robots`
/// gives them: `all`, or follower numbers (from 1) separated by commas.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RobotSelection {
    /// Every follower: the full time series.
    All,
    /// These followers (numbers from 1), with the aggregate columns.
    List(Vec<usize>),
}

impl std::str::FromStr for RobotSelection {
    type Err = String;

    /// `all`, or a comma-separated list of follower numbers such as `1,2,17`.
    fn from_str(s: &str) -> Result<Self, String> {
        if s.trim().eq_ignore_ascii_case("all") {
            return Ok(RobotSelection::All);
        }
        s.split(',')
            .map(|item| {
                let item = item.trim();
                item.parse::<usize>().map_err(|_| {
                    format!(
                        "{item:?} is not a follower number: give `all` or numbers from 1 \
                         separated by commas, such as 1,2,17"
                    )
                })
            })
            .collect::<Result<_, _>>()
            .map(RobotSelection::List)
    }
}

/// A robot selection that does not fit the team.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SelectionError {
    /// Follower numbers start at 1; the leader (robot 0) is always written.
    #[error(
        "robot 0 is the leader, whose columns are always written; followers are numbered from 1"
    )]
    Leader,
    /// A number above the team's size.
    #[error("there is no follower {robot}: {}", team(*.followers))]
    NoSuchFollower {
        /// The number asked for.
        robot: usize,
        /// The team's size.
        followers: usize,
    },
    /// A number given twice.
    #[error("follower {0} is listed twice")]
    Duplicate(usize),
}

fn team(followers: usize) -> String {
    match followers {
        0 => "the scenario has no followers".to_owned(),
        1 => "the scenario has one follower, number 1".to_owned(),
        n => format!("the scenario's followers are numbered 1 to {n}"),
    }
}

/// The columns of `timeseries.csv`.
///
/// - `Full` (docs/scenario-format.md §6): every robot's pose and commands, every follower's
///   estimate, and `E`.
/// - `Aggregate`: `t`, the reference robot's and the leader's columns; for each
///   selected follower `k`, in increasing order, `rk_x, rk_y, rk_theta, rk_v,
///   rk_omega, rk_xhat, rk_yhat, rk_thetahat, rk_vhat`; then (with followers)
///   [`AGGREGATE_COLUMNS`]: `E`, the largest and the mean of the position
///   errors `ρ_i = ‖p_i − (p_0 + R(θ_0) o_i)‖`, and the largest estimation
///   errors `‖(x̂_i, ŷ_i) − p_0‖`, `|wrap(θ̂_i − θ_0)|`, `|v̂_i − v_0|` (docs/method.md §10;
///   0 in global mode). Its rows have the same length whatever the team's size.
///
/// Without followers both are the same file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Columns {
    /// Every robot in full.
    Full,
    /// Team statistics, with these followers (numbers from 1, increasing)
    /// written in full.
    Aggregate {
        /// Follower numbers from 1, increasing.
        robots: Vec<usize>,
    },
}

impl Columns {
    /// The columns for a team of `followers`, given the selection asked for:
    /// none → `Full` up to [`FULL_COLUMNS_UP_TO`] followers, `Aggregate` without
    /// robots above; `All` → `Full`; `List` → `Aggregate` with those followers
    /// (sorted), each of which must be a follower's number (1 to `followers`)
    /// given once.
    pub fn for_team(
        followers: usize,
        robots: Option<RobotSelection>,
    ) -> Result<Columns, SelectionError> {
        match robots {
            None if followers <= FULL_COLUMNS_UP_TO => Ok(Columns::Full),
            None => Ok(Columns::Aggregate { robots: Vec::new() }),
            Some(RobotSelection::All) => Ok(Columns::Full),
            Some(RobotSelection::List(mut robots)) => {
                for &robot in &robots {
                    check_robot(robot, followers)?;
                }
                robots.sort_unstable();
                if let Some(w) = robots.windows(2).find(|w| w[0] == w[1]) {
                    return Err(SelectionError::Duplicate(w[0]));
                }
                Ok(Columns::Aggregate { robots })
            }
        }
    }

    /// The header for a team of `followers`.
    pub fn header(&self, followers: usize) -> Vec<String> {
        match self {
            Columns::Full => timeseries_header(followers),
            Columns::Aggregate { robots } => {
                let mut h = leading_columns();
                for &r in robots {
                    robot_columns(&mut h, r, &ROBOT_COLUMNS);
                    robot_columns(&mut h, r, &ESTIMATE_COLUMNS);
                }
                if followers > 0 {
                    h.extend(AGGREGATE_COLUMNS.iter().map(|c| c.to_string()));
                }
                h
            }
        }
    }
}

fn check_robot(robot: usize, followers: usize) -> Result<(), SelectionError> {
    match robot {
        0 => Err(SelectionError::Leader),
        r if r > followers => Err(SelectionError::NoSuchFollower { robot, followers }),
        _ => Ok(()),
    }
}

/// The columns a time series gets for each robot whose body is not the ideal
/// unicycle (docs/scenario-format.md §6), after all the others, leader first:
/// `rk_v_cmd, rk_omega_cmd` (the controller's command, beside the velocity
/// `rk_v, rk_omega` the robot moved at), `rk_saturated` (1 when a limit acted
/// over the step, else 0), and with wheels `rk_wheel_right, rk_wheel_left`
/// (rad/s), with torque-level dynamics `rk_torque_right, rk_torque_left` (N·m).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodyColumns {
    /// `(team number, wheels, torques)` of each robot written.
    robots: Vec<(usize, bool, bool)>,
}

impl BodyColumns {
    /// The body columns of the robots of `columns` (the leader and the
    /// followers written) whose body in `bodies` (by team number) is not ideal.
    pub fn of(bodies: &[Body], columns: &Columns) -> Self {
        let written = |k: usize| match columns {
            Columns::Full => true,
            Columns::Aggregate { robots } => k == 0 || robots.contains(&k),
        };
        Self {
            robots: bodies
                .iter()
                .enumerate()
                .filter(|&(k, b)| !b.is_ideal() && written(k))
                .map(|(k, b)| (k, b.wheels.is_some(), b.drive.is_some()))
                .collect(),
        }
    }

    /// Their header.
    pub fn header(&self) -> Vec<String> {
        let mut h = Vec::new();
        for &(k, wheels, torques) in &self.robots {
            robot_columns(&mut h, k, &["v_cmd", "omega_cmd", "saturated"]);
            if wheels {
                robot_columns(&mut h, k, &["wheel_right", "wheel_left"]);
            }
            if torques {
                robot_columns(&mut h, k, &["torque_right", "torque_left"]);
            }
        }
        h
    }

    fn row<W: Write>(&self, out: &mut Cells<W>, s: &Snapshot) -> io::Result<()> {
        for &(k, wheels, torques) in &self.robots {
            let a = &s.commands.actuation[k];
            out.fields(&[
                a.command.v,
                a.command.omega,
                f64::from(u8::from(a.saturated)),
            ])?;
            if wheels {
                out.fields(&a.wheels)?;
            }
            if torques {
                out.fields(&a.torques)?;
            }
        }
        Ok(())
    }
}

/// The columns a time series gets for each robot when a safety filter runs
/// (docs/scenario-format.md §6), after the [`BodyColumns`], leader first:
/// `rk_v_nominal, rk_omega_nominal` (the controller's command),
/// `rk_v_safe, rk_omega_safe` (the filter's, which the body is given) and
/// `rk_filtered` (1 when the filter changed the command at the robot's last
/// sample, else 0).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SafetyColumns {
    /// The team numbers of the robots written.
    robots: Vec<usize>,
}

impl SafetyColumns {
    /// The safety columns of the robots of `columns` in a team of `robots`
    /// robots, if a filter runs.
    pub fn of(robots: usize, columns: &Columns, filter: bool) -> Self {
        let written = |k: &usize| match columns {
            Columns::Full => true,
            Columns::Aggregate { robots } => *k == 0 || robots.contains(k),
        };
        Self {
            robots: if filter {
                (0..robots).filter(written).collect()
            } else {
                Vec::new()
            },
        }
    }

    /// Their header.
    pub fn header(&self) -> Vec<String> {
        let mut h = Vec::new();
        for &k in &self.robots {
            robot_columns(
                &mut h,
                k,
                &[
                    "v_nominal",
                    "omega_nominal",
                    "v_safe",
                    "omega_safe",
                    "filtered",
                ],
            );
        }
        h
    }

    fn row<W: Write>(&self, out: &mut Cells<W>, s: &Snapshot) -> io::Result<()> {
        for &k in &self.robots {
            let c = &s.commands.safety[k];
            out.fields(&[
                c.nominal.v,
                c.nominal.omega,
                c.filtered.v,
                c.filtered.omega,
                f64::from(u8::from(c.changed)),
            ])?;
        }
        Ok(())
    }
}

/// What a scenario's robots add to its time series: their bodies (by team
/// number, for the [`BodyColumns`]; empty for ideal unicycles) and whether a
/// safety filter runs (for the [`SafetyColumns`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Extras {
    /// Each robot's body, by team number.
    pub bodies: Vec<Body>,
    /// Whether the scenario has a `[safety]` section.
    pub safety: bool,
}

impl Extras {
    /// What `scenario`'s robots add.
    pub fn of(scenario: &Scenario) -> Self {
        Self {
            bodies: scenario.bodies().copied().collect(),
            safety: scenario.safety.is_some(),
        }
    }
}

/// The CSV writer and its number formatter.
struct Cells<W: Write> {
    csv: csv::Writer<W>,
    number: ryu::Buffer,
}

impl<W: Write> Cells<W> {
    fn fields(&mut self, xs: &[f64]) -> io::Result<()> {
        for &x in xs {
            self.csv
                .write_field(self.number.format(x))
                .map_err(io::Error::other)?;
        }
        Ok(())
    }

    fn end_row(&mut self) -> io::Result<()> {
        self.csv
            .write_record(None::<&[u8]>)
            .map_err(io::Error::other)
    }
}

/// Streams `timeseries.csv` rows to any writer, in full or aggregate
/// [`Columns`]. Writing a row allocates nothing.
pub struct TimeseriesWriter<W: Write> {
    cells: Cells<W>,
    columns: Columns,
    /// Each follower's `o_i`, for the aggregate columns.
    offsets: Vec<[f64; 2]>,
    bodies: BodyColumns,
    safety: SafetyColumns,
}

impl<W: Write> TimeseriesWriter<W> {
    /// Writes the full header (docs/scenario-format.md §6) for `followers` followers.
    pub fn new(out: W, followers: usize) -> io::Result<Self> {
        Self::start(
            out,
            Columns::Full,
            vec![[0.0; 2]; followers],
            BodyColumns::default(),
            SafetyColumns::default(),
        )
    }

    /// Writes the header of `columns` for followers with formation offsets
    /// `offsets` (in the leader's body frame, m; one per follower). Fails if
    /// a selected robot is not one of the followers.
    pub fn with_columns(out: W, offsets: &[[f64; 2]], columns: &Columns) -> io::Result<Self> {
        Self::with_extras(out, offsets, columns, &Extras::default())
    }

    /// [`with_columns`](Self::with_columns), with the [`BodyColumns`] and
    /// [`SafetyColumns`] of the robots' `extras`.
    pub fn with_extras(
        out: W,
        offsets: &[[f64; 2]],
        columns: &Columns,
        extras: &Extras,
    ) -> io::Result<Self> {
        if let Columns::Aggregate { robots } = columns {
            for &robot in robots {
                check_robot(robot, offsets.len()).map_err(io::Error::other)?;
            }
        }
        let body_columns = BodyColumns::of(&extras.bodies, columns);
        let safety = SafetyColumns::of(offsets.len() + 1, columns, extras.safety);
        Self::start(out, columns.clone(), offsets.to_vec(), body_columns, safety)
    }

    fn start(
        out: W,
        columns: Columns,
        offsets: Vec<[f64; 2]>,
        bodies: BodyColumns,
        safety: SafetyColumns,
    ) -> io::Result<Self> {
        let mut csv = csv::Writer::from_writer(out);
        let mut header = columns.header(offsets.len());
        header.extend(bodies.header());
        header.extend(safety.header());
        csv.write_record(header).map_err(io::Error::other)?;
        Ok(Self {
            cells: Cells {
                csv,
                number: ryu::Buffer::new(),
            },
            columns,
            offsets,
            bodies,
            safety,
        })
    }

    /// Flushes and returns the writer.
    pub fn finish(self) -> io::Result<W> {
        self.cells
            .csv
            .into_inner()
            .map_err(|e| io::Error::other(e.to_string()))
    }
}

/// Every follower's pose and commands, every estimate, and `E`.
fn full_row<W: Write>(out: &mut Cells<W>, s: &Snapshot, formation_error: f64) -> io::Result<()> {
    let c = s.commands;
    for i in 0..s.followers() {
        let p = s.follower_pose(i);
        let tw = c.followers[i];
        out.fields(&[p.x, p.y, p.theta, tw.v, tw.omega])?;
    }
    for i in 0..s.followers() {
        let e = s.estimate(i);
        out.fields(&[e.pose.x, e.pose.y, e.pose.theta, e.speed])?;
    }
    if s.followers() > 0 {
        out.fields(&[formation_error])?;
    }
    Ok(())
}

/// The selected followers in full, then the team's statistics: one pass over
/// the followers.
fn aggregate_row<W: Write>(
    out: &mut Cells<W>,
    s: &Snapshot,
    robots: &[usize],
    offsets: &[[f64; 2]],
    formation_error: f64,
) -> io::Result<()> {
    let c = s.commands;
    for &robot in robots {
        let i = robot - 1;
        let (p, tw, e) = (s.follower_pose(i), c.followers[i], s.estimate(i));
        out.fields(&[p.x, p.y, p.theta, tw.v, tw.omega])?;
        out.fields(&[e.pose.x, e.pose.y, e.pose.theta, e.speed])?;
    }
    if offsets.is_empty() {
        return Ok(());
    }
    let leader = s.leader_pose();
    let heading = Heading::of(leader.theta);
    let v0 = c.leader.v;
    let mut worst = [0.0f64; 4];
    let mut sum = 0.0;
    for (i, &offset) in offsets.iter().enumerate() {
        // In global mode the estimate is the leader's true state: errors 0.
        let e = FollowerErrors::of(
            &s.follower_pose(i),
            offset,
            &s.estimate(i),
            &leader,
            heading,
            v0,
        );
        let rho = e.position;
        let errors = [
            rho,
            e.estimate_position,
            e.estimate_heading,
            e.estimate_speed,
        ];
        for (w, x) in worst.iter_mut().zip(errors) {
            *w = w.max(x);
        }
        sum += rho;
    }
    let [max_rho, est_position, est_heading, est_speed] = worst;
    out.fields(&[
        formation_error,
        max_rho,
        sum / offsets.len() as f64,
        est_position,
        est_heading,
        est_speed,
    ])
}

impl<W: Write> Recorder for TimeseriesWriter<W> {
    fn record(&mut self, s: &Snapshot, formation_error: f64) -> io::Result<()> {
        let c = s.commands;
        let r = s.reference_pose();
        let l = s.leader_pose();
        let out = &mut self.cells;
        out.fields(&[s.t, r.x, r.y, r.theta, c.reference.v, c.reference.omega])?;
        out.fields(&[l.x, l.y, l.theta, c.leader.v, c.leader.omega])?;
        match &self.columns {
            Columns::Full => full_row(out, s, formation_error)?,
            Columns::Aggregate { robots } => {
                aggregate_row(out, s, robots, &self.offsets, formation_error)?
            }
        }
        self.bodies.row(out, s)?;
        self.safety.row(out, s)?;
        out.end_row()
    }
}

/// A file being written under a temporary name beside its final one; removed on
/// drop unless [`commit`](Self::commit)ted.
pub struct PendingFile {
    temporary: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl PendingFile {
    /// Creates `.<name>.partial` in `dir`, for `dir/<name>`.
    pub fn create(dir: &Path, name: &str) -> io::Result<(Self, File)> {
        let pending = Self::reserve(dir.join(format!(".{name}.partial")), dir.join(name));
        let file = File::create(&pending.temporary)?;
        Ok((pending, file))
    }

    /// `target`, to be written by the caller under `temporary` (a file beside
    /// it), for writers that open the file themselves.
    pub fn reserve(temporary: PathBuf, target: PathBuf) -> Self {
        Self {
            temporary,
            target,
            committed: false,
        }
    }

    /// Renames the file to its final name.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        std::fs::rename(&self.temporary, &self.target)?;
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Writes `dir/name` whole or not at all: under a temporary name first, renamed
/// once complete. Returns the final path.
pub fn write_file(dir: &Path, name: &str, contents: &[u8]) -> io::Result<PathBuf> {
    let (pending, mut file) = PendingFile::create(dir, name)?;
    file.write_all(contents)?;
    file.sync_all()?;
    pending.commit()
}

/// Writes `summary.json` to any writer, pretty-printed.
pub fn write_summary(out: impl Write, summary: &Summary) -> io::Result<()> {
    let mut out = out;
    serde_json::to_writer_pretty(&mut out, summary).map_err(io::Error::other)?;
    writeln!(out)
}

/// A run's output folder: the time series while it runs, then the summary; both
/// appear under their final names only once the run has finished.
pub struct RunOutput {
    timeseries: TimeseriesWriter<File>,
    pending: PendingFile,
    dir: PathBuf,
}

impl RunOutput {
    /// Creates `dir` (and its parents) and starts `timeseries.csv` there, with
    /// `columns`, for followers with formation offsets `offsets` (one per
    /// follower, in the leader's body frame, m) and the robots' `extras`.
    pub fn create(
        dir: &Path,
        offsets: &[[f64; 2]],
        columns: &Columns,
        extras: &Extras,
    ) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let (pending, file) = PendingFile::create(dir, "timeseries.csv")?;
        let timeseries = TimeseriesWriter::with_extras(file, offsets, columns, extras)?;
        Ok(Self {
            timeseries,
            pending,
            dir: dir.to_owned(),
        })
    }

    /// The recorder for the time series.
    pub fn recorder(&mut self) -> &mut dyn Recorder {
        &mut self.timeseries
    }

    /// Writes the summary and a copy of the scenario file as run
    /// (`scenario.toml`, so that the folder can be drawn or compared later), and
    /// moves all three to their final names; returns the paths of the time series
    /// and the summary.
    pub fn finish(self, summary: &Summary, scenario_toml: &str) -> io::Result<[PathBuf; 2]> {
        self.timeseries.finish()?.sync_all()?;
        let (json, file) = PendingFile::create(&self.dir, "summary.json")?;
        let mut out = BufWriter::new(file);
        write_summary(&mut out, summary)?;
        out.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        let csv = self.pending.commit()?;
        let json = json.commit()?;
        write_file(&self.dir, "scenario.toml", scenario_toml.as_bytes())?;
        Ok([csv, json])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aggregate(robots: &[usize]) -> Columns {
        Columns::Aggregate {
            robots: robots.to_vec(),
        }
    }

    #[test]
    fn small_teams_are_written_in_full_and_large_ones_in_aggregate() {
        assert_eq!(Columns::for_team(0, None), Ok(Columns::Full));
        assert_eq!(Columns::for_team(50, None), Ok(Columns::Full));
        assert_eq!(Columns::for_team(51, None), Ok(aggregate(&[])));
        let all = Some(RobotSelection::All);
        assert_eq!(Columns::for_team(10_000, all), Ok(Columns::Full));
        let list = Some(RobotSelection::List(vec![17, 1, 2]));
        assert_eq!(
            Columns::for_team(3, list.clone()),
            Err(SelectionError::NoSuchFollower {
                robot: 17,
                followers: 3,
            })
        );
        assert_eq!(Columns::for_team(20, list), Ok(aggregate(&[1, 2, 17])));
        let empty = Some(RobotSelection::List(Vec::new()));
        assert_eq!(Columns::for_team(3, empty), Ok(aggregate(&[])));
    }

    #[test]
    fn bad_selections_name_the_problem() {
        let for_team = |n, robots: &[usize]| {
            Columns::for_team(n, Some(RobotSelection::List(robots.to_vec())))
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            for_team(60, &[61]),
            "there is no follower 61: the scenario's followers are numbered 1 to 60"
        );
        assert_eq!(
            for_team(0, &[1]),
            "there is no follower 1: the scenario has no followers"
        );
        assert!(for_team(5, &[0]).contains("robot 0 is the leader"));
        assert_eq!(for_team(5, &[3, 1, 3]), "follower 3 is listed twice");
    }

    #[test]
    fn selections_parse() {
        assert_eq!("all".parse(), Ok(RobotSelection::All));
        assert_eq!("ALL".parse(), Ok(RobotSelection::All));
        assert_eq!("1,2, 17".parse(), Ok(RobotSelection::List(vec![1, 2, 17])));
        for bad in ["", "1,,2", "x", "-1", "1.5", "2,all"] {
            let err = bad.parse::<RobotSelection>().unwrap_err();
            assert!(err.contains("is not a follower number"), "{bad}: {err}");
        }
    }

    #[test]
    fn headers() {
        assert_eq!(Columns::Full.header(2), timeseries_header(2));
        assert_eq!(timeseries_header(2).len(), 11 + 5 * 2 + 4 * 2 + 1);
        assert_eq!(aggregate(&[]).header(0), timeseries_header(0));
        let h = aggregate(&[2, 7]).header(9);
        assert_eq!(h.len(), 11 + 9 * 2 + 6);
        assert_eq!(h[10], "r0_omega");
        assert_eq!(&h[11..16], ["r2_x", "r2_y", "r2_theta", "r2_v", "r2_omega"]);
        assert_eq!(&h[16..20], ["r2_xhat", "r2_yhat", "r2_thetahat", "r2_vhat"]);
        assert_eq!(h[20], "r7_x");
        assert_eq!(&h[29..], AGGREGATE_COLUMNS);
    }

    #[test]
    fn a_writer_rejects_a_robot_outside_the_team() {
        let err = TimeseriesWriter::with_columns(Vec::new(), &[[0.0; 2]; 3], &aggregate(&[4]))
            .err()
            .unwrap();
        assert!(err.to_string().contains("there is no follower 4"), "{err}");
    }
}
