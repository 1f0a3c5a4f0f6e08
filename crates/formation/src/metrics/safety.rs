//! What the safety filter did over a run (docs/method.md §14, §10): the
//! [`SafetySummary`] of a team's [`TeamSafety`], the `safety` object of
//! `summary.json`, present only with a `[safety]` section.

use crate::dynamics::safety::TeamSafety;
use crate::metrics::summary::SafetySummary;

impl SafetySummary {
    /// The summary of `safety`.
    pub fn of(safety: &TeamSafety) -> Self {
        let f = safety.filter();
        let s = safety.separations();
        let records = (0..safety.len()).map(|k| safety.record_of(k));
        let (mut changed, mut infeasible, mut blocked, mut most) = (0, 0, 0, 0);
        for r in records {
            changed += r.changed;
            infeasible += r.infeasible;
            blocked += r.blocked;
            most = most.max(r.blocked);
        }
        Self {
            distance: f.spec().distance,
            pair_distance: f.pair_distance(),
            drift: f.drift(),
            period: f.period(),
            min_distance: s.min_distance.is_finite().then_some(s.min_distance),
            min_obstacle_clearance: s.min_obstacle_clearance.clone(),
            min_boundary_clearance: s.min_boundary_clearance,
            violations: s.violations,
            changed,
            infeasible,
            blocked_time: blocked as f64 * f.period(),
            max_blocked_time: most as f64 * f.period(),
        }
    }
}
