//! Where a time series keeps what: the columns of `timeseries.csv`, full or
//! aggregate (docs/scenario-format.md §6), followed by the body columns of the
//! robots whose body is not the ideal unicycle
//! ([`BodyColumns`](formation::io::output::BodyColumns)), then, when a safety
//! filter runs, by each written robot's safety columns
//! ([`SafetyColumns`](formation::io::output::SafetyColumns)), and the values of
//! one row read through them.

use formation::estimation::estimator::LeaderEstimate;
use formation::io::output::{AGGREGATE_COLUMNS, Columns, RobotSelection, timeseries_header};
use formation::model::unicycle::Pose;

/// The columns every row starts with: the time, then the reference robot's
/// and the leader's pose `(x, y, θ)` and commands `(v, ω)`.
const T: usize = 0;
const REFERENCE: usize = 1;
const LEADER: usize = 6;
/// A robot's `v` and `ω` columns, after its pose.
const V: usize = 3;
const OMEGA: usize = 4;
/// The first column after the leader's.
const FOLLOWERS: usize = 11;
/// Columns per follower: its pose and commands, then its estimate of the
/// leader `(x̂, ŷ, θ̂, v̂)`.
const ROBOT: usize = 5;
const ESTIMATE: usize = 4;

/// Where a time series keeps what: column indices.
pub(super) struct Layout {
    /// Full or aggregate, and which followers.
    pub(super) columns: Columns,
    /// The followers in the file, from 1.
    pub(super) ids: Vec<usize>,
    /// Each one's `x` column (then `y`, `θ`, `v`, `ω`).
    robot_at: Vec<usize>,
    /// Each one's `x̂` column (then `ŷ`, `θ̂`, `v̂`).
    estimate_at: Vec<usize>,
    /// `E` (with followers).
    total_at: Option<usize>,
    /// `max_position_error` and the other team statistics (aggregate runs
    /// with followers).
    stats_at: Option<usize>,
    /// The body columns, leader first (empty when every body is ideal).
    pub(super) bodies: Vec<BodyAt>,
    /// The safety columns, leader first (empty without a safety filter).
    pub(super) safety: Vec<SafetyAt>,
}

/// Where one robot's safety columns are: `rk_v_nominal, rk_omega_nominal,
/// rk_v_safe, rk_omega_safe, rk_filtered`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct SafetyAt {
    /// Its team number: 0 for the leader, `k` for follower `k`.
    pub(super) robot: usize,
    /// Its `rk_v_nominal` column (then the other four).
    at: usize,
}

impl SafetyAt {
    /// Its `rk_filtered` column's name.
    pub(super) fn filtered_name(&self) -> String {
        format!("r{}_filtered", self.robot)
    }
}

/// The quantities of a robot's safety columns, in order.
const SAFETY_COLUMNS: [&str; 5] = [
    "v_nominal",
    "omega_nominal",
    "v_safe",
    "omega_safe",
    "filtered",
];

/// Whether `h` is `rk_<quantity>` for some robot `k`, and which.
fn robot_column(h: &str, quantity: &str) -> Option<usize> {
    h.strip_prefix('r')
        .and_then(|s| s.strip_suffix(quantity))
        .and_then(|s| s.strip_suffix('_'))
        .and_then(|k| k.parse::<usize>().ok())
        .filter(|k| format!("r{k}_{quantity}") == h)
}

/// Where one robot's body columns are: `rk_v_cmd, rk_omega_cmd, rk_saturated`,
/// then with wheels `rk_wheel_right, rk_wheel_left`, then with torque-level
/// dynamics `rk_torque_right, rk_torque_left`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct BodyAt {
    /// Its team number: 0 for the leader, `k` for follower `k`.
    pub(super) robot: usize,
    /// Its `rk_v_cmd` column (then `rk_omega_cmd`, `rk_saturated`).
    command_at: usize,
    /// Its `rk_wheel_right` column (then `rk_wheel_left`).
    wheels_at: Option<usize>,
    /// Its `rk_torque_right` column (then `rk_torque_left`).
    torques_at: Option<usize>,
}

impl BodyAt {
    /// Whether it has wheel-speed columns.
    pub(super) fn has_wheels(&self) -> bool {
        self.wheels_at.is_some()
    }

    /// Whether it has torque columns.
    pub(super) fn has_torques(&self) -> bool {
        self.torques_at.is_some()
    }

    /// Its `rk_saturated` column's name.
    pub(super) fn saturated_name(&self) -> String {
        format!("r{}_saturated", self.robot)
    }
}

/// Why a header is not that of a time series of the team.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum LayoutError {
    /// Its first columns are those of neither a full nor an aggregate run.
    Columns,
    /// They are, but what follows is not a well-formed block of body columns.
    Bodies(String),
    /// They are, but the safety columns that follow are not well formed.
    Safety(String),
}

/// The body columns from `header[start..]` (each robot's in the order
/// [`BodyColumns`](formation::io::output::BodyColumns) writes them, robots in
/// increasing team number), up to the end or to the first safety column
/// (`rk_v_nominal`), with the index they end at; every robot must be one of
/// `written` (team numbers whose own columns the file holds).
fn body_columns(
    header: &csv::StringRecord,
    start: usize,
    written: &[usize],
) -> Result<(Vec<BodyAt>, usize), String> {
    let name = |at: usize| header.get(at);
    let mut bodies: Vec<BodyAt> = Vec::new();
    let mut at = start;
    while let Some(h) = name(at) {
        if robot_column(h, SAFETY_COLUMNS[0]).is_some() {
            break;
        }
        let robot = robot_column(h, "v_cmd").ok_or_else(|| {
            format!(
                "column {} is `{h}` where a robot's body columns should start \
                     (`rk_v_cmd, rk_omega_cmd, rk_saturated`)",
                at + 1
            )
        })?;
        in_order(
            at,
            h,
            robot,
            written,
            bodies.last().map(|b| b.robot),
            "body",
        )?;
        let expect = |at: usize, quantity: &str| {
            let wanted = format!("r{robot}_{quantity}");
            match name(at) {
                Some(h) if h == wanted => Ok(()),
                Some(h) => Err(format!("column {} is `{h}`, expected `{wanted}`", at + 1)),
                None => Err(format!(
                    "the header ends after column {at}, expected `{wanted}`"
                )),
            }
        };
        expect(at + 1, "omega_cmd")?;
        expect(at + 2, "saturated")?;
        let command_at = at;
        at += 3;
        let mut pair = |first: &str, second: &str| -> Result<Option<usize>, String> {
            if name(at) != Some(format!("r{robot}_{first}").as_str()) {
                return Ok(None);
            }
            expect(at + 1, second)?;
            at += 2;
            Ok(Some(at - 2))
        };
        let wheels_at = pair("wheel_right", "wheel_left")?;
        let torques_at = pair("torque_right", "torque_left")?;
        bodies.push(BodyAt {
            robot,
            command_at,
            wheels_at,
            torques_at,
        });
    }
    Ok((bodies, at))
}

/// Checks that the block of `what` columns starting at column `at` (header
/// `h`) of `robot` belongs to a robot whose own columns are `written`, and
/// comes after the previous block's robot `last`.
fn in_order(
    at: usize,
    h: &str,
    robot: usize,
    written: &[usize],
    last: Option<usize>,
    what: &str,
) -> Result<(), String> {
    if !written.contains(&robot) {
        return Err(format!(
            "column {} is `{h}`, but robot {robot}'s own columns are not in the file",
            at + 1
        ));
    }
    if last.is_some_and(|last| last >= robot) {
        return Err(format!(
            "column {} is `{h}`: the robots' {what} columns must come leader first, then \
             the followers in increasing order, each once",
            at + 1
        ));
    }
    Ok(())
}

/// The safety columns `header[start..]` (each written robot's five, in the
/// order [`SafetyColumns`](formation::io::output::SafetyColumns) writes them,
/// robots in increasing team number); every robot must be one of `written`.
fn safety_columns(
    header: &csv::StringRecord,
    start: usize,
    written: &[usize],
) -> Result<Vec<SafetyAt>, String> {
    let mut safety: Vec<SafetyAt> = Vec::new();
    let mut at = start;
    while let Some(h) = header.get(at) {
        let robot = robot_column(h, SAFETY_COLUMNS[0]).ok_or_else(|| {
            format!(
                "column {} is `{h}` where a robot's safety columns should start \
                 (`rk_v_nominal, rk_omega_nominal, rk_v_safe, rk_omega_safe, rk_filtered`)",
                at + 1
            )
        })?;
        in_order(
            at,
            h,
            robot,
            written,
            safety.last().map(|s| s.robot),
            "safety",
        )?;
        for (q, quantity) in SAFETY_COLUMNS.iter().enumerate().skip(1) {
            let wanted = format!("r{robot}_{quantity}");
            match header.get(at + q) {
                Some(h) if h == wanted => {}
                Some(h) => {
                    return Err(format!(
                        "column {} is `{h}`, expected `{wanted}`",
                        at + q + 1
                    ));
                }
                None => {
                    return Err(format!(
                        "the header ends after column {}, expected `{wanted}`",
                        at + q
                    ));
                }
            }
        }
        safety.push(SafetyAt { robot, at });
        at += SAFETY_COLUMNS.len();
    }
    Ok(safety)
}

impl Layout {
    /// The layout of `header` for a team of `n`: full or aggregate, then the
    /// body columns and the safety columns, if any.
    pub(super) fn of(header: &csv::StringRecord, n: usize) -> Result<Layout, LayoutError> {
        // Whether `header` starts with `expected`.
        let starts_with = |expected: &[String]| {
            header.len() >= expected.len()
                && header.iter().zip(expected).all(|(h, e)| h == e.as_str())
        };
        let full = timeseries_header(n);
        let (columns, start) = if starts_with(&full) {
            (Columns::Full, full.len())
        } else {
            // The selected followers' numbers, from their `rk_x` columns.
            let robots = header
                .iter()
                .skip(FOLLOWERS)
                .filter_map(|h| h.strip_prefix('r')?.strip_suffix("_x")?.parse().ok())
                .collect();
            let columns = Columns::for_team(n, Some(RobotSelection::List(robots)))
                .map_err(|_| LayoutError::Columns)?;
            let expected = columns.header(n);
            if !starts_with(&expected) {
                return Err(LayoutError::Columns);
            }
            (columns, expected.len())
        };
        let written: Vec<usize> = match &columns {
            Columns::Full => (0..=n).collect(),
            Columns::Aggregate { robots } => std::iter::once(0).chain(robots.clone()).collect(),
        };
        let (bodies, end) = body_columns(header, start, &written).map_err(LayoutError::Bodies)?;
        let safety = safety_columns(header, end, &written).map_err(LayoutError::Safety)?;
        let layout = match &columns {
            // Every follower's pose and commands, then every estimate, then E.
            Columns::Full => Layout {
                ids: (1..=n).collect(),
                robot_at: (0..n).map(|i| FOLLOWERS + ROBOT * i).collect(),
                estimate_at: (0..n)
                    .map(|i| FOLLOWERS + ROBOT * n + ESTIMATE * i)
                    .collect(),
                total_at: (n > 0).then_some(FOLLOWERS + (ROBOT + ESTIMATE) * n),
                stats_at: None,
                bodies,
                safety,
                columns,
            },
            // Each selected follower's pose, commands and estimate, then E and
            // the team statistics.
            Columns::Aggregate { robots } => {
                let k = robots.len();
                let at = |j: usize| FOLLOWERS + (ROBOT + ESTIMATE) * j;
                Layout {
                    ids: robots.clone(),
                    robot_at: (0..k).map(at).collect(),
                    estimate_at: (0..k).map(|j| at(j) + ROBOT).collect(),
                    total_at: (n > 0).then_some(at(k)),
                    stats_at: (n > 0).then_some(at(k) + 1),
                    bodies,
                    safety,
                    columns,
                }
            }
        };
        Ok(layout)
    }
}

/// One row of a time series, its values read by column.
#[derive(Clone, Copy)]
pub(super) struct Row<'a> {
    values: &'a [f64],
    layout: &'a Layout,
}

impl<'a> Row<'a> {
    /// The row of `values` laid out as `layout` says.
    pub(super) fn new(values: &'a [f64], layout: &'a Layout) -> Self {
        Self { values, layout }
    }

    /// s
    pub(super) fn t(&self) -> f64 {
        self.values[T]
    }

    /// The pose `(x, y, θ)` in the three columns from `at`.
    fn pose(&self, at: usize) -> Pose {
        let v = self.values;
        Pose::new(v[at], v[at + 1], v[at + 2])
    }

    /// The virtual reference robot.
    pub(super) fn reference(&self) -> Pose {
        self.pose(REFERENCE)
    }

    /// `v_r`, m/s, and `ω_r`, rad/s.
    pub(super) fn reference_twist(&self) -> [f64; 2] {
        [self.values[REFERENCE + V], self.values[REFERENCE + OMEGA]]
    }

    /// The leader.
    pub(super) fn leader(&self) -> Pose {
        self.pose(LEADER)
    }

    /// The leader's commands `v_0`, m/s, and `ω_0`, rad/s.
    pub(super) fn leader_twist(&self) -> [f64; 2] {
        [self.values[LEADER + V], self.values[LEADER + OMEGA]]
    }

    /// Follower `j` of the file (of [`Layout::ids`]).
    pub(super) fn follower(&self, j: usize) -> Pose {
        self.pose(self.layout.robot_at[j])
    }

    /// Follower `j`'s commands `v_i`, m/s, and `ω_i`, rad/s.
    pub(super) fn follower_twist(&self, j: usize) -> [f64; 2] {
        let at = self.layout.robot_at[j];
        [self.values[at + V], self.values[at + OMEGA]]
    }

    /// Follower `j`'s estimate of the leader `(x̂_i, ŷ_i, θ̂_i, v̂_i)`.
    pub(super) fn estimate(&self, j: usize) -> LeaderEstimate {
        let at = self.layout.estimate_at[j];
        LeaderEstimate {
            pose: self.pose(at),
            speed: self.values[at + 3],
        }
    }

    /// `E` (with followers).
    pub(super) fn total_error(&self) -> Option<f64> {
        self.layout.total_at.map(|at| self.values[at])
    }

    /// Body `b`'s (of [`Layout::bodies`]) command `(v, ω)`, m/s and rad/s.
    pub(super) fn command(&self, b: usize) -> [f64; 2] {
        let at = self.layout.bodies[b].command_at;
        [self.values[at], self.values[at + 1]]
    }

    /// Body `b`'s `rk_saturated` flag, as written (1 or 0).
    pub(super) fn saturated(&self, b: usize) -> f64 {
        self.values[self.layout.bodies[b].command_at + 2]
    }

    /// Body `b`'s wheel speeds `[ω_R, ω_L]`, rad/s, if it has wheels.
    pub(super) fn wheels(&self, b: usize) -> Option<[f64; 2]> {
        self.layout.bodies[b]
            .wheels_at
            .map(|at| [self.values[at], self.values[at + 1]])
    }

    /// Body `b`'s wheel torques `[τ_R, τ_L]`, N·m, if it has dynamics.
    pub(super) fn torques(&self, b: usize) -> Option<[f64; 2]> {
        self.layout.bodies[b]
            .torques_at
            .map(|at| [self.values[at], self.values[at + 1]])
    }

    /// Safety block `s`'s (of [`Layout::safety`]) values: `[v̂, ω̂, v, ω,
    /// filtered]` (the nominal command, the filtered one, the flag as written).
    pub(super) fn safety(&self, s: usize) -> [f64; 5] {
        let at = self.layout.safety[s].at;
        std::array::from_fn(|q| self.values[at + q])
    }

    /// The team statistics written after `E` (aggregate rows with followers):
    /// `max ρ_i`, `mean ρ_i` and the largest estimation errors.
    pub(super) fn team_statistics(&self) -> Option<[f64; AGGREGATE_COLUMNS.len() - 1]> {
        self.layout
            .stats_at
            .map(|at| std::array::from_fn(|q| self.values[at + q]))
    }
}
