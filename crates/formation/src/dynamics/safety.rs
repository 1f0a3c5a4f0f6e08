//! The team's safety filter (docs/method.md §14): who senses whom at each step,
//! each robot's nominal and filtered command, and what the filter and the team
//! did over the run.
//!
//! The continuous closed loop filters every robot's command at the first
//! evaluation of each integration step, from the poses at the step's start, and
//! holds the filtered command over the step (the filter's guarantee is for
//! commands held over a period, docs/method.md §14.2). Sampled-data agents run
//! the same filter at their ticks, on the neighbours they sense; both record
//! the separations at the start of every integration step.
//!
//! Robots are indexed by their team number: 0 the leader, `i + 1` follower `i`.

use crate::control::safety::filter::{Filtered, SafetyFilter};
use crate::control::safety::neighbourhood::Neighbourhood;
use crate::control::safety::qp::HalfPlane;
use crate::dynamics::closed_loop::SafeCommand;
use crate::model::body::Body;
use crate::model::unicycle::{Pose, Twist};
use crate::team::parallel::{self, PerChunk, Split};

/// What the filter did to one robot over a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SafetyRecord {
    /// Samples at which the filter changed its command.
    pub changed: u64,
    /// Samples at which the program was infeasible (it braked).
    pub infeasible: u64,
    /// Samples at which the filter held it back (see [`Filtered::blocked`]).
    pub blocked: u64,
}

impl SafetyRecord {
    /// Counts one sample's outcome.
    pub fn count(&mut self, f: &Filtered) {
        self.changed += u64::from(f.changed);
        self.infeasible += u64::from(f.infeasible);
        self.blocked += u64::from(f.blocked);
    }
}

/// The separations seen over a run, at the start of every integration step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Separations {
    /// The smallest distance between two robot centres whose look-ahead points
    /// were within the sensing radius, m (∞ if none ever were).
    pub min_distance: f64,
    /// The smallest distance from a robot centre to each obstacle's edge, m.
    pub min_obstacle_clearance: Vec<f64>,
    /// The smallest distance from a robot centre to the arena's walls, m.
    pub min_boundary_clearance: Option<f64>,
    /// Steps at which two centres were closer than `distance`.
    pub violations: u64,
    /// Steps observed.
    pub steps: u64,
}

/// The filter, the team's look-ahead points, and the records.
#[derive(Debug, Clone)]
pub struct TeamSafety {
    filter: SafetyFilter,
    neighbourhood: Neighbourhood,
    /// Each robot's controller command and filtered command at its last sample.
    nominal: Vec<Twist>,
    filtered: Vec<Twist>,
    changed: Vec<bool>,
    /// Whether the filter held each robot back at its last sample.
    blocked: Vec<bool>,
    records: Vec<SafetyRecord>,
    separations: Separations,
    /// One robot's scratch per chunk of robots.
    scratch: Vec<Scratch>,
    /// Whether the next evaluation is the first of a step.
    first: bool,
}

impl TeamSafety {
    /// The filter of a team of `robots` robots.
    pub fn new(filter: SafetyFilter, robots: usize) -> Self {
        let obstacles = filter.spec().obstacles.len();
        let boundary = filter.spec().boundary.map(|_| f64::INFINITY);
        Self {
            filter,
            neighbourhood: Neighbourhood::default(),
            nominal: vec![Twist::default(); robots],
            filtered: vec![Twist::default(); robots],
            changed: vec![false; robots],
            blocked: vec![false; robots],
            records: vec![SafetyRecord::default(); robots],
            separations: Separations {
                min_distance: f64::INFINITY,
                min_obstacle_clearance: vec![f64::INFINITY; obstacles],
                min_boundary_clearance: boundary,
                violations: 0,
                steps: 0,
            },
            scratch: vec![Scratch::default(); parallel::chunks(robots).max(1)],
            first: false,
        }
    }

    /// The filter.
    pub fn filter(&self) -> &SafetyFilter {
        &self.filter
    }

    /// The next evaluation is the first of a step.
    pub fn begin_step(&mut self) {
        self.first = true;
    }

    /// Whether this evaluation is the first of its step; clears the flag.
    pub fn take_first(&mut self) -> bool {
        std::mem::take(&mut self.first)
    }

    /// The team at `poses(0…robots−1)` at the start of a step: finds who senses
    /// whom and records the separations.
    pub fn observe(&mut self, robots: usize, pose: impl Fn(usize) -> Pose) {
        let spec = self.filter.spec();
        self.neighbourhood.rebuild(
            (0..robots).map(|k| self.filter.point(&pose(k))),
            spec.sensing_radius,
        );
        let s = &mut self.separations;
        s.steps += 1;
        let mut violated = false;
        for k in 0..robots {
            let p = pose(k);
            self.neighbourhood.for_each_within(k, |j, _| {
                if j > k {
                    let d = p.distance(&pose(j));
                    s.min_distance = s.min_distance.min(d);
                    violated |= d < spec.distance;
                }
            });
            for (o, min) in spec.obstacles.iter().zip(&mut s.min_obstacle_clearance) {
                *min = min.min((p.x - o.center[0]).hypot(p.y - o.center[1]) - o.radius);
            }
            if let (Some([x0, x1, y0, y1]), Some(min)) =
                (spec.boundary, &mut s.min_boundary_clearance)
            {
                *min = min.min((p.x - x0).min(x1 - p.x).min(p.y - y0).min(y1 - p.y));
            }
        }
        s.violations += u64::from(violated);
    }

    /// The look-ahead points robot `k` senses, by the last
    /// [`observe`](Self::observe), passed to `sense` (which may add noise)
    /// and collected in `out`.
    pub fn sensed_by(&self, k: usize, mut sense: impl FnMut(usize) -> Pose, out: &mut Vec<Pose>) {
        out.clear();
        self.neighbourhood
            .for_each_within(k, |j, _| out.push(sense(j)));
    }

    /// Robot `k` at `pose` with body `body` filters its controller's `nominal`
    /// command against the true look-ahead points it senses (continuous
    /// mode); the outcome is recorded and kept as its held command.
    pub fn filter_robot(&mut self, k: usize, pose: &Pose, nominal: Twist, body: &Body) -> Twist {
        self.robots(k).filter_robot(0, pose, nominal, body)
    }

    /// Robots `first…` as a view that chunks of robots can split between them
    /// and filter in parallel ([`TeamRobots::filter_robot`]), each chunk with
    /// its own scratch.
    pub fn robots(&mut self, first: usize) -> TeamRobots<'_> {
        TeamRobots {
            filter: &self.filter,
            neighbourhood: &self.neighbourhood,
            first,
            nominal: &mut self.nominal[first..],
            filtered: &mut self.filtered[first..],
            changed: &mut self.changed[first..],
            blocked: &mut self.blocked[first..],
            records: &mut self.records[first..],
            scratch: PerChunk(&mut self.scratch),
        }
    }

    /// Records robot `k`'s sample: its controller's `nominal` command and what
    /// the filter made of it.
    pub fn record(&mut self, k: usize, nominal: Twist, f: &Filtered) {
        self.robots(k).record(0, nominal, f);
    }

    /// Robot `k`'s commands at its last sample.
    pub fn command(&self, k: usize) -> SafeCommand {
        command(&self.nominal, &self.filtered, &self.changed, k)
    }

    /// Robot `k`'s filtered command at its last sample.
    pub fn held(&self, k: usize) -> Twist {
        self.filtered[k]
    }

    /// Robot `k`'s controller command at its last sample.
    pub fn nominal(&self, k: usize) -> Twist {
        self.nominal[k]
    }

    /// Robot `k`'s record.
    pub fn record_of(&self, k: usize) -> &SafetyRecord {
        &self.records[k]
    }

    /// Adds `record` to robot `k`'s: the counts of samples filtered elsewhere,
    /// such as by a deployed robot's own agent process.
    pub fn add(&mut self, k: usize, record: SafetyRecord) {
        let r = &mut self.records[k];
        r.changed += record.changed;
        r.infeasible += record.infeasible;
        r.blocked += record.blocked;
    }

    /// The separations so far.
    pub fn separations(&self) -> &Separations {
        &self.separations
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.records.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }
}

/// Robot `k`'s commands at its last sample, from the per-robot columns.
fn command(nominal: &[Twist], filtered: &[Twist], changed: &[bool], k: usize) -> SafeCommand {
    SafeCommand {
        nominal: nominal[k],
        filtered: filtered[k],
        changed: changed[k],
    }
}

/// What one robot's filtering needs besides its inputs: the points it senses
/// and the program's constraints.
#[derive(Debug, Clone, Default)]
struct Scratch {
    sensed: Vec<[f64; 2]>,
    constraints: Vec<HalfPlane>,
}

/// The filter's state of robots `first…` (indexed from `first`), with the
/// team's look-ahead points of the last [`TeamSafety::observe`].
pub struct TeamRobots<'a> {
    filter: &'a SafetyFilter,
    neighbourhood: &'a Neighbourhood,
    /// The team number of the view's robot 0.
    first: usize,
    nominal: &'a mut [Twist],
    filtered: &'a mut [Twist],
    changed: &'a mut [bool],
    blocked: &'a mut [bool],
    records: &'a mut [SafetyRecord],
    scratch: PerChunk<'a, Scratch>,
}

impl TeamRobots<'_> {
    /// Robot `k` of the view at `pose` with body `body` filters its
    /// controller's `nominal` command against the true look-ahead points it
    /// senses; the outcome is recorded and kept as its held command.
    pub fn filter_robot(&mut self, k: usize, pose: &Pose, nominal: Twist, body: &Body) -> Twist {
        let Scratch {
            sensed,
            constraints,
        } = &mut self.scratch.0[0];
        sensed.clear();
        let neighbourhood = self.neighbourhood;
        neighbourhood.for_each_within(self.first + k, |j, _| {
            sensed.push(neighbourhood.point(j));
        });
        let f = self
            .filter
            .filter(pose, nominal, body, sensed, self.blocked[k], constraints);
        self.record(k, nominal, &f);
        f.twist
    }

    /// Records robot `k`'s sample: its controller's `nominal` command and what
    /// the filter made of it.
    pub fn record(&mut self, k: usize, nominal: Twist, f: &Filtered) {
        self.nominal[k] = nominal;
        self.filtered[k] = f.twist;
        self.changed[k] = f.changed;
        self.blocked[k] = f.blocked;
        self.records[k].count(f);
    }

    /// Robot `k`'s commands at its last sample.
    pub fn command(&self, k: usize) -> SafeCommand {
        command(self.nominal, self.filtered, self.changed, k)
    }
}

impl Split for TeamRobots<'_> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (nominal, nominal_b) = self.nominal.split_at_mut(mid);
        let (filtered, filtered_b) = self.filtered.split_at_mut(mid);
        let (changed, changed_b) = self.changed.split_at_mut(mid);
        let (blocked, blocked_b) = self.blocked.split_at_mut(mid);
        let (records, records_b) = self.records.split_at_mut(mid);
        let (scratch, scratch_b) = self.scratch.split_at(mid);
        (
            TeamRobots {
                filter: self.filter,
                neighbourhood: self.neighbourhood,
                first: self.first,
                nominal,
                filtered,
                changed,
                blocked,
                records,
                scratch,
            },
            TeamRobots {
                filter: self.filter,
                neighbourhood: self.neighbourhood,
                first: self.first + mid,
                nominal: nominal_b,
                filtered: filtered_b,
                changed: changed_b,
                blocked: blocked_b,
                records: records_b,
                scratch: scratch_b,
            },
        )
    }
}
