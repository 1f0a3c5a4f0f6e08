//! The top-level keys: the scenario's `name` and its time grid (`duration`,
//! `dt`, `sample`, `integrator`; docs/scenario-format.md §3 and §4).

use super::checker::{Checker, Rule};
use crate::dynamics::integrator::Method;
use crate::scenario::raw::{IntegratorName, RawScenario};
use toml::Spanned;

/// The integration step when `dt` is not given, s.
pub const DEFAULT_DT: f64 = 0.001;
/// The output period when `sample` is not given, s.
pub const DEFAULT_SAMPLE: f64 = 0.05;
/// The integrator when `integrator` is not given: classical Runge–Kutta 4.
pub const DEFAULT_INTEGRATOR: Method = Method::Rk4;
/// The most steps a run may take: far beyond any useful run, well inside `usize`.
const MAX_STEPS: f64 = 1e12;

/// The time grid, each value `None` where it is invalid.
pub(super) struct TimeGrid {
    /// Simulated time, s.
    pub duration: Option<f64>,
    /// Integration step, s.
    pub dt: Option<f64>,
    /// Output period, s.
    pub sample: Option<f64>,
}

/// `name`, which names the output folder; `default_name` if not given.
pub(super) fn name(c: &mut Checker, name: Option<&Spanned<String>>, default_name: &str) -> String {
    let Some(n) = name else {
        return default_name.to_owned();
    };
    let s = n.get_ref();
    let bad = s.is_empty()
        || s == "."
        || s == ".."
        || s.contains(['/', '\\'])
        || s.chars().any(char::is_control);
    if bad {
        c.push(
            "name",
            Some(n.span()),
            format!("{s:?} cannot name an output folder (no slashes, not empty)"),
        );
    }
    s.clone()
}

/// `duration`, `dt` and `sample`: each positive, `dt ≤ sample`, `sample` a whole
/// multiple of `dt`, `duration` a whole multiple of `sample`, and at most
/// [`MAX_STEPS`] steps of `dt`.
pub(super) fn time_grid(c: &mut Checker, raw: &RawScenario) -> TimeGrid {
    let duration = c.real("duration", &raw.duration, Rule::Positive);
    let dt = c.real_or("dt", raw.dt.as_ref(), Rule::Positive, DEFAULT_DT);
    let sample = c.real_or(
        "sample",
        raw.sample.as_ref(),
        Rule::Positive,
        DEFAULT_SAMPLE,
    );
    if let (Some(dt), Some(sample)) = (dt, sample) {
        let span = raw
            .sample
            .as_ref()
            .or(raw.dt.as_ref())
            .map_or(0..0, |s| s.span());
        if dt > sample {
            c.push(
                "dt",
                raw.dt.as_ref().map(|s| s.span()),
                format!("{dt} exceeds sample = {sample}"),
            );
        } else {
            c.multiple("sample", span, sample, dt, "dt");
        }
        if let Some(duration) = duration {
            c.multiple("duration", raw.duration.span(), duration, sample, "sample");
            if duration / dt > MAX_STEPS {
                c.push(
                    "duration",
                    Some(raw.duration.span()),
                    format!("{duration} s at dt = {dt} s is more than {MAX_STEPS:e} steps"),
                );
            }
        }
    }
    TimeGrid {
        duration,
        dt,
        sample,
    }
}

/// `integrator`: RK4 unless Euler is asked for.
pub(super) fn integrator(name: Option<IntegratorName>) -> Method {
    match name {
        Some(IntegratorName::Euler) => Method::Euler,
        Some(IntegratorName::Rk4) => Method::Rk4,
        None => DEFAULT_INTEGRATOR,
    }
}
