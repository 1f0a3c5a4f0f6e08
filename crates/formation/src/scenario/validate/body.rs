//! The robots' bodies: `[robot]`, the team's, and the `robot = { ... }`
//! override of `[leader]` and of each `[[follower]]` (docs/scenario-format.md
//! §3). Each table's values are checked once, where they are written; each
//! robot's body is then built from its own table over the team's, key by key,
//! and the caps its wheels cannot reach are named as warnings.
//!
//! A problem or a warning is recorded only when a key of the table being
//! judged causes it: the team's `[robot]` is judged on its own, once, and an
//! override only for what it adds, so that a problem of `[robot]` is reported
//! once however many robots inherit it.

use super::checker::{Checker, Rule};
use crate::model::body::{Body, Saturation, Wheels};
use crate::model::drive::Drive;
use crate::scenario::bodies::number;
use crate::scenario::raw::{ModelName, RawRobot, SReal, SaturationName};
use std::ops::Range;

/// The model when `model` is given neither in `[robot]` nor in the robot's own
/// table: the ideal unicycle.
pub const DEFAULT_MODEL: ModelName = ModelName::Unicycle;
/// How a command beyond the static limits is brought within them when
/// `saturation` is not given: scaled, keeping its curvature.
pub const DEFAULT_SATURATION: Saturation = Saturation::Scale;
/// The centre of mass's distance ahead of the axle when `com_offset` is not
/// given (with the torque-level dynamics), m.
pub const DEFAULT_COM_OFFSET: f64 = 0.0;
/// The gain of the inner velocity loop when `dynamics_gain` is not given (with
/// the torque-level dynamics), 1/s.
pub const DEFAULT_DYNAMICS_GAIN: f64 = 10.0;
/// How far, relative to the wheels' limit, a cap may exceed it before it is
/// named unreachable: rounding of a cap written as the wheels' own limit is not.
const UNREACHABLE_TOLERANCE: f64 = 1e-9;

/// The real-valued keys of a body table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Key {
    WheelRadius,
    WheelSeparation,
    MaxWheelSpeed,
    MaxSpeed,
    MaxTurnRate,
    MaxAccel,
    MaxTurnAccel,
    Mass,
    Inertia,
    ComOffset,
    MaxTorque,
    DynamicsGain,
}

/// Every real-valued key, in the order of [`Key`].
const KEYS: [Key; 12] = [
    Key::WheelRadius,
    Key::WheelSeparation,
    Key::MaxWheelSpeed,
    Key::MaxSpeed,
    Key::MaxTurnRate,
    Key::MaxAccel,
    Key::MaxTurnAccel,
    Key::Mass,
    Key::Inertia,
    Key::ComOffset,
    Key::MaxTorque,
    Key::DynamicsGain,
];
/// The keys a differential drive requires.
const WHEEL_KEYS: [Key; 3] = [Key::WheelRadius, Key::WheelSeparation, Key::MaxWheelSpeed];
/// The keys of the torque-level dynamics: all or none.
const DYNAMICS_KEYS: [Key; 3] = [Key::Mass, Key::Inertia, Key::MaxTorque];
/// The optional keys that apply only with the torque-level dynamics.
const WITH_DYNAMICS: [Key; 2] = [Key::ComOffset, Key::DynamicsGain];

impl Key {
    /// Its name in the file.
    fn name(self) -> &'static str {
        match self {
            Key::WheelRadius => "wheel_radius",
            Key::WheelSeparation => "wheel_separation",
            Key::MaxWheelSpeed => "max_wheel_speed",
            Key::MaxSpeed => "max_speed",
            Key::MaxTurnRate => "max_turn_rate",
            Key::MaxAccel => "max_accel",
            Key::MaxTurnAccel => "max_turn_accel",
            Key::Mass => "mass",
            Key::Inertia => "inertia",
            Key::ComOffset => "com_offset",
            Key::MaxTorque => "max_torque",
            Key::DynamicsGain => "dynamics_gain",
        }
    }

    /// What its value must satisfy: positive, but for `com_offset` (any sign;
    /// its bound depends on `wheel_separation`, see [`body`]).
    fn rule(self) -> Rule {
        match self {
            Key::ComOffset => Rule::Finite,
            _ => Rule::Positive,
        }
    }

    /// Its value in `raw`, if given.
    fn raw(self, raw: &RawRobot) -> Option<&SReal> {
        match self {
            Key::WheelRadius => raw.wheel_radius.as_ref(),
            Key::WheelSeparation => raw.wheel_separation.as_ref(),
            Key::MaxWheelSpeed => raw.max_wheel_speed.as_ref(),
            Key::MaxSpeed => raw.max_speed.as_ref(),
            Key::MaxTurnRate => raw.max_turn_rate.as_ref(),
            Key::MaxAccel => raw.max_accel.as_ref(),
            Key::MaxTurnAccel => raw.max_turn_accel.as_ref(),
            Key::Mass => raw.mass.as_ref(),
            Key::Inertia => raw.inertia.as_ref(),
            Key::ComOffset => raw.com_offset.as_ref(),
            Key::MaxTorque => raw.max_torque.as_ref(),
            Key::DynamicsGain => raw.dynamics_gain.as_ref(),
        }
    }
}

/// One key's value as written in one table.
#[derive(Debug, Clone)]
struct Given<T> {
    /// Its key path, such as `follower[2].robot.mass`.
    key: String,
    /// Where its value is written.
    span: Range<usize>,
    /// Its value; `None` if invalid (the problem is recorded).
    value: Option<T>,
    /// Whether it is written in the table being judged, not inherited from
    /// `[robot]`.
    own: bool,
}

impl<T: Clone> Given<T> {
    /// The same value, inherited from `[robot]`.
    fn inherited(&self) -> Self {
        Self {
            own: false,
            ..self.clone()
        }
    }
}

/// The keys of one body table, or of a robot's table over the team's.
#[derive(Debug, Clone, Default)]
struct Table {
    model: Option<Given<ModelName>>,
    saturation: Option<Given<Saturation>>,
    /// Indexed by [`Key`].
    reals: [Option<Given<f64>>; KEYS.len()],
}

impl Table {
    /// The value of `key`, if given.
    fn get(&self, key: Key) -> Option<&Given<f64>> {
        self.reals[key as usize].as_ref()
    }

    /// The model, given or the default.
    fn model(&self) -> ModelName {
        self.model
            .as_ref()
            .and_then(|m| m.value)
            .unwrap_or(DEFAULT_MODEL)
    }
}

/// The team's body: `[robot]` checked and judged once.
pub(super) struct TeamBody {
    table: Table,
    /// The body of every robot without a table of its own; `None` if `[robot]`
    /// is invalid.
    pub body: Option<Body>,
}

/// `[robot]`: the ideal unicycle when it is absent.
pub(super) fn team(c: &mut Checker, raw: Option<&RawRobot>) -> TeamBody {
    let Some(raw) = raw else {
        return TeamBody {
            table: Table::default(),
            body: Some(Body::UNICYCLE),
        };
    };
    let table = table(c, "robot", raw);
    let body = body(c, &table, "robot");
    TeamBody { table, body }
}

impl TeamBody {
    /// The body of a robot whose own table, at `key` (such as `leader.robot`),
    /// is `raw`: `raw` over `[robot]` key by key, or `[robot]` alone if `raw`
    /// is not given. An own `model` other than the team's starts afresh: the
    /// robot then inherits no key of `[robot]`.
    pub fn of(&self, c: &mut Checker, key: &str, raw: Option<&RawRobot>) -> Option<Body> {
        let Some(raw) = raw else {
            return self.body;
        };
        let own = table(c, key, raw);
        let team = &self.table;
        let switched = own
            .model
            .as_ref()
            .is_some_and(|m| m.value != Some(team.model()));
        let merged = if switched {
            own
        } else {
            Table {
                model: own
                    .model
                    .or_else(|| team.model.as_ref().map(Given::inherited)),
                saturation: own
                    .saturation
                    .or_else(|| team.saturation.as_ref().map(Given::inherited)),
                reals: std::array::from_fn(|i| {
                    own.reals[i]
                        .clone()
                        .or_else(|| team.reals[i].as_ref().map(Given::inherited))
                }),
            }
        };
        body(c, &merged, key)
    }
}

/// The keys of the table at `key` (such as `robot` or `follower[2].robot`),
/// each value checked.
fn table(c: &mut Checker, key: &str, raw: &RawRobot) -> Table {
    let given = |name: &str, span: Range<usize>| (format!("{key}.{name}"), span);
    let model = raw.model.as_ref().map(|m| {
        let (key, span) = given("model", m.span());
        Given {
            key,
            span,
            value: Some(*m.get_ref()),
            own: true,
        }
    });
    let saturation = raw.saturation.as_ref().map(|s| {
        let (key, span) = given("saturation", s.span());
        let value = match s.get_ref() {
            SaturationName::Scale => Saturation::Scale,
            SaturationName::Clip => Saturation::Clip,
        };
        Given {
            key,
            span,
            value: Some(value),
            own: true,
        }
    });
    let reals = KEYS.map(|k| {
        k.raw(raw).map(|v| {
            let (key, span) = given(k.name(), v.span());
            let value = c.real(&key, v, k.rule());
            Given {
                key,
                span,
                value,
                own: true,
            }
        })
    });
    Table {
        model,
        saturation,
        reals,
    }
}

/// The key path of `name` in the table of the key path `key`:
/// `leader.robot.model` → `leader.robot.{name}`.
fn sibling(key: &str, name: &str) -> String {
    match key.rsplit_once('.') {
        Some((table, _)) => format!("{table}.{name}"),
        None => name.to_owned(),
    }
}

/// The body `t` describes, `None` if it is invalid, judged as the table at
/// `judged` (such as `leader.robot`): problems and warnings only where a key of
/// that table (`own`) causes them.
///
/// - A unicycle takes no wheel key and no dynamics key.
/// - A differential drive requires `wheel_radius`, `wheel_separation` and
///   `max_wheel_speed` (reported missing at `model`).
/// - `mass`, `inertia` and `max_torque` go together (the missing ones are
///   reported at the first given); `com_offset` and `dynamics_gain` apply only
///   with them, and `|com_offset|` must be less than `wheel_separation`.
/// - A warning for a `max_speed` or `max_turn_rate` above what the wheels allow.
fn body(c: &mut Checker, t: &Table, judged: &str) -> Option<Body> {
    let mut ok = t.reals.iter().flatten().all(|g| g.value.is_some());
    let mut problem = |c: &mut Checker, own: bool, key: &str, span: &Range<usize>, reason| {
        ok = false;
        if own {
            c.push(key, Some(span.clone()), reason);
        }
    };
    let value = |k: Key| t.get(k).and_then(|g| g.value);
    let own = |k: Key| t.get(k).is_some_and(|g| g.own);
    let (wheels, drive) = match (t.model(), &t.model) {
        (ModelName::DifferentialDrive, Some(m)) => {
            for k in WHEEL_KEYS.into_iter().filter(|&k| t.get(k).is_none()) {
                problem(
                    c,
                    m.own,
                    &sibling(&m.key, k.name()),
                    &m.span,
                    "missing: required with model = \"differential_drive\"".to_owned(),
                );
            }
            let wheels = match WHEEL_KEYS.map(value) {
                [Some(radius), Some(separation), Some(max_speed)] => Some(Wheels {
                    radius,
                    separation,
                    max_speed,
                }),
                _ => None,
            };
            (wheels, dynamics(c, t, &mut problem))
        }
        _ => {
            let reasons = [
                (&WHEEL_KEYS[..], "a unicycle has no wheels"),
                (&DYNAMICS_KEYS[..], "the torque-level dynamics drive wheels"),
                (&WITH_DYNAMICS[..], "the torque-level dynamics drive wheels"),
            ];
            for (keys, why) in reasons {
                for g in keys.iter().filter_map(|&k| t.get(k)) {
                    let reason = format!("needs model = \"differential_drive\": {why}");
                    problem(c, g.own, &g.key, &g.span, reason);
                }
            }
            (None, None)
        }
    };
    if let Some(w) = wheels {
        let caps = [
            (
                Key::MaxSpeed,
                w.top_speed(),
                "m/s",
                &[Key::WheelRadius, Key::MaxWheelSpeed][..],
            ),
            (
                Key::MaxTurnRate,
                w.top_turn_rate(),
                "rad/s",
                &WHEEL_KEYS[..],
            ),
        ];
        for (cap, top, unit, depends) in caps {
            let Some(g) = t.get(cap) else { continue };
            let Some(declared) = g.value else { continue };
            if declared <= top * (1.0 + UNREACHABLE_TOLERANCE) {
                continue;
            }
            let top = number(top);
            let key = &g.key;
            let warning = if g.own {
                format!(
                    "{key} = {declared} {unit} is unreachable: the wheels allow {top} {unit}, which is the limit that acts"
                )
            } else if depends.iter().any(|&k| own(k)) {
                format!(
                    "{key} = {declared} {unit} is unreachable with the wheels of {judged}: they allow {top} {unit}, which is the limit that acts"
                )
            } else {
                continue;
            };
            c.warnings.push(warning);
        }
    }
    if !ok {
        return None;
    }
    let body = Body {
        wheels,
        max_speed: value(Key::MaxSpeed),
        max_turn_rate: value(Key::MaxTurnRate),
        max_accel: value(Key::MaxAccel),
        max_turn_accel: value(Key::MaxTurnAccel),
        saturation: t
            .saturation
            .as_ref()
            .and_then(|s| s.value)
            .unwrap_or(DEFAULT_SATURATION),
        drive,
    };
    let judged_here = [
        Key::Mass,
        Key::ComOffset,
        Key::MaxTorque,
        Key::MaxSpeed,
        Key::MaxTurnRate,
    ]
    .into_iter()
    .chain(WHEEL_KEYS)
    .any(own);
    if let (Some(need), Some(d)) = (body.offset_torque(), body.drive)
        && need > d.max_torque
        && judged_here
    {
        c.warnings.push(format!(
            "{judged}: max_torque = {} N·m cannot hold the centre of mass's offset at full speed \
             and turn rate, which needs up to {} N·m a wheel: there the torques saturate and the \
             robot moves as they make it (docs/method.md §1.3)",
            number(d.max_torque),
            number(need)
        ));
    }
    Some(body)
}

/// The torque-level dynamics of a differential drive `t`, if its keys give
/// them; problems through `problem`.
fn dynamics(
    c: &mut Checker,
    t: &Table,
    problem: &mut impl FnMut(&mut Checker, bool, &str, &Range<usize>, String),
) -> Option<Drive> {
    let given: Vec<&Given<f64>> = DYNAMICS_KEYS.iter().filter_map(|&k| t.get(k)).collect();
    let Some(first) = given.first() else {
        for g in WITH_DYNAMICS.iter().filter_map(|&k| t.get(k)) {
            problem(
                c,
                g.own,
                &g.key,
                &g.span,
                "applies only with the torque-level dynamics (mass, inertia and max_torque)"
                    .to_owned(),
            );
        }
        return None;
    };
    if given.len() < DYNAMICS_KEYS.len() {
        let own = given.iter().any(|g| g.own);
        let names: Vec<&str> = given
            .iter()
            .map(|g| g.key.rsplit('.').next().unwrap_or(&g.key))
            .collect();
        let found = names.join(" and ");
        for k in DYNAMICS_KEYS.into_iter().filter(|&k| t.get(k).is_none()) {
            problem(
                c,
                own,
                &sibling(&first.key, k.name()),
                &first.span,
                format!(
                    "missing: the torque-level dynamics need mass, inertia and max_torque together, found only {found}"
                ),
            );
        }
        return None;
    }
    let value = |k: Key| t.get(k).and_then(|g| g.value);
    let com_offset = t.get(Key::ComOffset);
    if let (Some(g), Some(d), Some(w)) = (
        com_offset,
        value(Key::ComOffset),
        value(Key::WheelSeparation),
    ) && d.abs() >= w
    {
        let own = g.own || t.get(Key::WheelSeparation).is_some_and(|s| s.own);
        problem(
            c,
            own,
            &g.key,
            &g.span,
            format!("must be less than wheel_separation = {w} m in magnitude, found {d}"),
        );
        return None;
    }
    let [mass, inertia, max_torque] = DYNAMICS_KEYS.map(value);
    Some(Drive {
        mass: mass?,
        inertia: inertia?,
        com_offset: com_offset.map_or(Some(DEFAULT_COM_OFFSET), |g| g.value)?,
        max_torque: max_torque?,
        gain: t
            .get(Key::DynamicsGain)
            .map_or(Some(DEFAULT_DYNAMICS_GAIN), |g| g.value)?,
    })
}
