//! `[estimator]`: how the followers learn the leader's state, and the gains of
//! the distributed estimator (docs/scenario-format.md §3; docs/method.md §6).

use super::checker::{Checker, Rule};
use crate::estimation::estimator::SpeedGains;
use crate::scenario::raw::{ModeName, RawEstimator};
use crate::scenario::{EstimatorSpec, Mode};

/// The mode when `estimator.mode` is not given.
pub const DEFAULT_MODE: Mode = Mode::Distributed;
/// The diagonal of `Ξ` when `estimator.xi` is not given, 1/s.
pub const DEFAULT_XI: [f64; 3] = [1.0; 3];
/// `α_v`, the speed estimator's linear gain, when `estimator.alpha` is not
/// given, 1/s.
pub const DEFAULT_ALPHA: f64 = 20.0;
/// `β_v`, the gain of the speed estimator's sign term, when `estimator.beta` is
/// not given, m/s².
pub const DEFAULT_BETA: f64 = 5.0;
/// The width of the smoothed sign when `estimator.sign_width` is not given,
/// m/s: 0, the exact sign.
pub const DEFAULT_SIGN_WIDTH: f64 = 0.0;

/// `estimator.mode`.
pub(super) fn mode(raw: Option<&RawEstimator>) -> Mode {
    match raw.and_then(|e| e.mode) {
        Some(ModeName::Global) => Mode::Global,
        Some(ModeName::Distributed) => Mode::Distributed,
        None => DEFAULT_MODE,
    }
}

/// `[estimator]`, every key optional (whether the table itself is required is
/// the driver's to say).
pub(super) fn estimator(c: &mut Checker, raw: Option<&RawEstimator>) -> Option<EstimatorSpec> {
    let xi = match raw.and_then(|e| e.xi.as_ref()) {
        Some(x) => c.array::<3>("estimator.xi", x, Rule::Positive),
        None => Some(DEFAULT_XI),
    };
    let alpha = c.real_or(
        "estimator.alpha",
        raw.and_then(|e| e.alpha.as_ref()),
        Rule::Positive,
        DEFAULT_ALPHA,
    );
    let beta = c.real_or(
        "estimator.beta",
        raw.and_then(|e| e.beta.as_ref()),
        Rule::Positive,
        DEFAULT_BETA,
    );
    let sign_width = c.real_or(
        "estimator.sign_width",
        raw.and_then(|e| e.sign_width.as_ref()),
        Rule::NonNegative,
        DEFAULT_SIGN_WIDTH,
    );
    Some(EstimatorSpec {
        mode: mode(raw),
        xi: xi?,
        speed: SpeedGains {
            alpha: alpha?,
            beta: beta?,
            sign_width: sign_width?,
        },
    })
}
