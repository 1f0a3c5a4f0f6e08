//! What every process of one deployed team must agree on: the team's name, the
//! control period and the staleness timeout — and so the safety filter, whose
//! margins rest on the period commands are held over.

use crate::keys::Team;
use anyhow::{Result, bail};
use formation::control::safety::filter::SafetyFilter;
use formation::scenario::Scenario;

/// The control period of a scenario without a `[network]` section, s.
pub const DEFAULT_PERIOD: f64 = 0.1;

/// A team's shared settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Deployment {
    /// The key prefix's team chunk.
    pub team: Team,
    /// Control period of every agent, s: the scenario's `network.period`, else
    /// [`DEFAULT_PERIOD`], unless overridden.
    pub period: f64,
    /// A source unheard for this long is stale, s: the scenario's
    /// `network.timeout`, else 5 periods.
    pub timeout: f64,
}

impl Deployment {
    /// The settings of `scenario`, with an optional team name (default: the
    /// scenario's name) and period (which must be a whole multiple of `dt`).
    pub fn of(scenario: &Scenario, team: Option<&str>, period: Option<f64>) -> Result<Self> {
        let team = Team::new(team.unwrap_or(&scenario.name))?;
        let network = scenario.network.as_ref();
        let period = period
            .or(network.map(|n| n.period))
            .unwrap_or(DEFAULT_PERIOD);
        let steps = (period / scenario.dt).round();
        let whole = steps >= 1.0 && (period - steps * scenario.dt).abs() <= 1e-9 * period;
        if !(period.is_finite() && period > 0.0 && whole) {
            bail!(
                "--period {period}: the control period must be a positive whole multiple of the scenario's dt = {} s",
                scenario.dt
            );
        }
        let timeout = match network {
            Some(n) if n.period == period => n.timeout,
            _ => 5.0 * period,
        };
        Ok(Self {
            team,
            period,
            timeout,
        })
    }

    /// Steps of `dt` per control period.
    pub fn period_steps(&self, dt: f64) -> usize {
        (self.period / dt).round() as usize
    }

    /// The safety filter of `scenario`'s `[safety]` section for commands held
    /// over this deployment's period (the scenario's own filter,
    /// [`Scenario::safety_filter`], is for its `network.period`, or `dt`
    /// without a `[network]` section); `None` without the section.
    pub fn safety_filter(&self, scenario: &Scenario) -> Option<SafetyFilter> {
        let spec = scenario.safety.clone()?;
        Some(SafetyFilter::new(spec, self.period, scenario.speed_caps()))
    }
}
