//! The paper's experiments as built-in scenarios (docs/method.md §12).
//!
//! The same files live under `scenarios/` in the repository, as starting points
//! for users' own scenarios; a test checks that the two agree.

use crate::scenario::{Scenario, ScenarioError};

/// A built-in scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Preset {
    /// Its name, as given to `formation run NAME`.
    pub name: &'static str,
    /// What it shows, in one line.
    pub summary: &'static str,
    /// Its scenario file.
    pub toml: &'static str,
}

/// The built-in presets.
pub const PRESETS: [Preset; 9] = [
    Preset {
        name: "paper-leader-tracking",
        summary: "Sect. 5 part 1, Figs. 5-7: the bioinspired leader tracks the reference robot alone (350 s)",
        toml: include_str!("presets/paper-leader-tracking.toml"),
    },
    Preset {
        name: "paper-formation",
        summary: "Sect. 5 part 2, Figs. 8-14: three followers estimate the leader over the graph and keep a triangle (300 s)",
        toml: include_str!("presets/paper-formation.toml"),
    },
    Preset {
        name: "paper-comparison-global",
        summary: "Figs. 15-16: baseline, every backstepping follower knows the open-loop leader's state (60 s)",
        toml: include_str!("presets/paper-comparison-global.toml"),
    },
    Preset {
        name: "paper-comparison-distributed",
        summary: "Figs. 17-18: the proposed method (distributed estimator, bioinspired followers) on the same leader (60 s)",
        toml: include_str!("presets/paper-comparison-distributed.toml"),
    },
    Preset {
        name: "paper-formation-10hz",
        summary: "paper-formation with every robot as its own agent at 10 Hz, turn rates capped at 5 rad/s (300 s)",
        toml: include_str!("presets/paper-formation-10hz.toml"),
    },
    Preset {
        name: "turtlebot3-formation",
        summary: "four TurtleBot3 Burger bodies, agents at 10 Hz over a network with 30 ms latency and 10 % loss (120 s)",
        toml: include_str!("presets/turtlebot3-formation.toml"),
    },
    Preset {
        name: "formation-swap",
        summary: "eight followers swap sides of the leader's path through each other; the safety filter keeps them 0.3 m apart (60 s)",
        toml: include_str!("presets/formation-swap.toml"),
    },
    Preset {
        name: "obstacle-field",
        summary: "the paper's triangle led through six obstacles in an arena, kept clear by the safety filter, then recovering its shape (90 s)",
        toml: include_str!("presets/obstacle-field.toml"),
    },
    Preset {
        name: "robotarium-swap",
        summary: "the Robotarium's barrier example: ten GRITSbots swap places across its 3.2 m x 2 m arena, judged by its own rules (198 s)",
        toml: include_str!("presets/robotarium-swap.toml"),
    },
];

/// The preset called `name`.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

impl Preset {
    /// Its validated scenario.
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(self.toml, &format!("preset {}", self.name), self.name)
    }
}
