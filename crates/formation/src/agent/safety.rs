//! An agent's safety stage (docs/method.md §14): the team's [`SafetyFilter`]
//! with the scratch it needs, applied at each tick to the agent's command with
//! the poses it senses of the robots around it.

use crate::control::safety::filter::{Filtered, SafetyFilter};
use crate::control::safety::qp::HalfPlane;
use crate::model::body::Body;
use crate::model::unicycle::{Pose, Twist};

/// The filter, its scratch, and its last outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyStage {
    filter: SafetyFilter,
    points: Vec<[f64; 2]>,
    constraints: Vec<HalfPlane>,
    nominal: Twist,
    last: Filtered,
}

impl SafetyStage {
    /// The stage of `filter`.
    pub fn new(filter: SafetyFilter) -> Self {
        Self {
            filter,
            points: Vec::new(),
            constraints: Vec::new(),
            nominal: Twist::default(),
            last: Filtered::default(),
        }
    }

    /// The command of the robot sensed at `pose` with body `body`, for its
    /// controller's `demand`, sensing the robots at `surroundings`.
    pub fn apply(
        &mut self,
        pose: &Pose,
        demand: Twist,
        body: &Body,
        surroundings: &[Pose],
    ) -> Twist {
        self.nominal = demand;
        self.points.clear();
        self.points
            .extend(surroundings.iter().map(|p| self.filter.point(p)));
        let held_back = self.last.blocked;
        self.last = self.filter.filter(
            pose,
            demand,
            body,
            &self.points,
            held_back,
            &mut self.constraints,
        );
        self.last.twist
    }

    /// The controller's command at the last tick.
    pub fn nominal(&self) -> Twist {
        self.nominal
    }

    /// What the filter did at the last tick.
    pub fn last(&self) -> &Filtered {
        &self.last
    }

    /// The filter.
    pub fn filter(&self) -> &SafetyFilter {
        &self.filter
    }
}
