//! The robots' own sections: `[leader]`, `[shunting]` (the filter of every
//! robot on the bioinspired controller) and each `[[follower]]`
//! (docs/scenario-format.md §3).

use super::body::TeamBody;
use super::checker::{Checker, Rule};
use crate::control::shunting::Shunting;
use crate::control::tracking::{Controller, Gains};
use crate::estimation::estimator::LeaderEstimate;
use crate::model::unicycle::Pose;
use crate::scenario::raw::{
    FollowerControllerName, LeaderControllerName, RawFollower, RawLeader, RawShunting,
};
use crate::scenario::{FollowerSpec, LeaderSpec};

/// The shunting filter's passive decay `A` when `shunting.a` is not given, 1/s.
pub const DEFAULT_SHUNTING_A: f64 = 1.0;
/// The shunting filter's upper bound `B` when `shunting.b` is not given.
pub const DEFAULT_SHUNTING_B: f64 = 1.0;
/// The shunting filter's lower bound `D` when `shunting.d` is not given.
pub const DEFAULT_SHUNTING_D: f64 = 1.0;

/// `[leader]`: its pose on its own (`[swarm]` places the followers around it
/// even when the controller is invalid) and the whole leader, each `None` where
/// invalid.
pub(super) fn leader(
    c: &mut Checker,
    raw: &RawLeader,
    bodies: &TeamBody,
) -> (Option<Pose>, Option<LeaderSpec>) {
    let pose = c.pose("leader.pose", &raw.pose);
    let controller = match (raw.controller, &raw.gains) {
        (LeaderControllerName::OpenLoop, gains) => {
            // Unused, but a wrong value is still a mistake worth reporting.
            if let Some(g) = gains {
                c.gains("leader.gains", g);
            }
            Some(Controller::OpenLoop)
        }
        (name, Some(g)) => c.gains("leader.gains", g).map(|g| match name {
            LeaderControllerName::Backstepping => Controller::Backstepping(g),
            _ => Controller::Bioinspired(g),
        }),
        (_, None) => {
            c.push(
                "leader.gains",
                None,
                "missing: required unless the controller is open_loop",
            );
            None
        }
    };
    let body = bodies.of(c, "leader.robot", raw.robot.as_ref());
    let spec = (|| {
        Some(LeaderSpec {
            pose: pose?,
            controller: controller?,
            body: body?,
        })
    })();
    (pose, spec)
}

/// `[shunting]`, every key optional: `A ≥ 0`, `B > 0`, `D > 0`.
pub(super) fn shunting(c: &mut Checker, raw: Option<&RawShunting>) -> Option<Shunting> {
    let a = c.real_or(
        "shunting.a",
        raw.and_then(|s| s.a.as_ref()),
        Rule::NonNegative,
        DEFAULT_SHUNTING_A,
    );
    let b = c.real_or(
        "shunting.b",
        raw.and_then(|s| s.b.as_ref()),
        Rule::Positive,
        DEFAULT_SHUNTING_B,
    );
    let d = c.real_or(
        "shunting.d",
        raw.and_then(|s| s.d.as_ref()),
        Rule::Positive,
        DEFAULT_SHUNTING_D,
    );
    Shunting::new(a?, b?, d?)
}

/// One `[[follower]]`, its keys under `key` (such as `follower[2]`); `bodies`
/// the team's body.
pub(super) fn follower(
    c: &mut Checker,
    key: &str,
    f: &RawFollower,
    bodies: &TeamBody,
) -> Option<FollowerSpec> {
    let pose = c.pose(&format!("{key}.pose"), &f.pose);
    let offset = c.array::<2>(&format!("{key}.offset"), &f.offset, Rule::Finite);
    let estimate = match &f.estimate {
        Some(e) => c
            .reals(&format!("{key}.estimate"), e, Rule::Finite, &[3, 4])
            .map(|v| estimate(&v)),
        None => Some(LeaderEstimate::default()),
    };
    let gains = c.gains(&format!("{key}.gains"), &f.gains);
    let xi = match &f.xi {
        Some(x) => c
            .array::<3>(&format!("{key}.xi"), x, Rule::Positive)
            .map(Some),
        None => Some(None),
    };
    let body = bodies.of(c, &format!("{key}.robot"), f.robot.as_ref());
    Some(FollowerSpec {
        pose: pose?,
        offset: offset?,
        estimate: estimate?,
        controller: controller(f.controller, gains?),
        xi: xi?,
        body: body?,
    })
}

/// An initial estimate of the leader from 3 or 4 numbers: `x̂`, `ŷ`, `θ̂` and
/// `v̂`, which is 0 if not given.
pub(super) fn estimate(v: &[f64]) -> LeaderEstimate {
    LeaderEstimate {
        pose: Pose::new(v[0], v[1], v[2]),
        speed: v.get(3).copied().unwrap_or(0.0),
    }
}

/// A follower's tracking controller.
pub(super) fn controller(name: FollowerControllerName, gains: Gains) -> Controller {
    match name {
        FollowerControllerName::Bioinspired => Controller::Bioinspired(gains),
        FollowerControllerName::Backstepping => Controller::Backstepping(gains),
    }
}
