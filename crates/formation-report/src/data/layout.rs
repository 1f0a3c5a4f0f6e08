//! Where a time series keeps what: the columns of `timeseries.csv`, full or
//! aggregate (docs/scenario-format.md §6), and the values of one row read
//! through them.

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
}

impl Layout {
    /// The layout of `header` for a team of `n`: full or aggregate.
    pub(super) fn of(header: &csv::StringRecord, n: usize) -> Option<Layout> {
        let columns = if header
            .iter()
            .eq(timeseries_header(n).iter().map(String::as_str))
        {
            Columns::Full
        } else {
            // The selected followers' numbers, from their `rk_x` columns.
            let robots = header
                .iter()
                .skip(FOLLOWERS)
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
            // Every follower's pose and commands, then every estimate, then E.
            Columns::Full => Layout {
                ids: (1..=n).collect(),
                robot_at: (0..n).map(|i| FOLLOWERS + ROBOT * i).collect(),
                estimate_at: (0..n)
                    .map(|i| FOLLOWERS + ROBOT * n + ESTIMATE * i)
                    .collect(),
                total_at: (n > 0).then_some(FOLLOWERS + (ROBOT + ESTIMATE) * n),
                stats_at: None,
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
                    columns,
                }
            }
        };
        Some(layout)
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

    /// The team statistics written after `E` (aggregate rows with followers):
    /// `max ρ_i`, `mean ρ_i` and the largest estimation errors.
    pub(super) fn team_statistics(&self) -> Option<[f64; AGGREGATE_COLUMNS.len() - 1]> {
        self.layout
            .stats_at
            .map(|at| std::array::from_fn(|q| self.values[at + q]))
    }
}
