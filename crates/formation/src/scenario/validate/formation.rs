//! `[formation]`, the followers' heading rule, and `[metrics]`, the settling
//! threshold of the formation error (docs/scenario-format.md §3).

use super::checker::{Checker, Rule};
use crate::control::formation_reference::HeadingRule;
use crate::scenario::raw::{HeadingName, RawFormation, RawMetrics};

/// The heading rule when `formation.heading` is not given: the paper's.
pub const DEFAULT_HEADING: HeadingRule = HeadingRule::Leader;
/// The threshold of the convergence time when `metrics.settle` is not given, m.
pub const DEFAULT_SETTLE: f64 = 0.1;

/// `formation.heading`.
pub(super) fn heading(raw: Option<&RawFormation>) -> HeadingRule {
    match raw.and_then(|f| f.heading) {
        Some(HeadingName::Path) => HeadingRule::Path,
        Some(HeadingName::Leader) => HeadingRule::Leader,
        None => DEFAULT_HEADING,
    }
}

/// `metrics.settle`, positive.
pub(super) fn settle(c: &mut Checker, raw: Option<&RawMetrics>) -> Option<f64> {
    c.real_or(
        "metrics.settle",
        raw.and_then(|m| m.settle.as_ref()),
        Rule::Positive,
        DEFAULT_SETTLE,
    )
}
