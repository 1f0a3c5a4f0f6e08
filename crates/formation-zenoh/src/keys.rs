//! The key expressions of a team: everything it says is under
//! `formation/<team>/`.
//!
//! | key | from → to | payload |
//! |---|---|---|
//! | `pose/<robot>` | world (or a robot's localization) → that robot's agent | pose message |
//! | `surroundings/<robot>` | world (or a robot's perception) → that robot's agent, with a `[safety]` section | surroundings message |
//! | `reference` | world (or a trajectory planner) → the leader's agent | reference message |
//! | `leader` | leader's agent → the followers that hear it | leader message |
//! | `est/<robot>` | follower's agent → its neighbours | follower message |
//! | `cmd/<robot>` | robot's agent → world (or the robot's driver) | command message (a safe command with a `[safety]` section) |
//! | `end` | world → every agent | end message |
//! | `report/<robot>` | agent → world, once, at the end, as a query's payload ([`crate::report`]) | [`formation::metrics::AgentReport`] as JSON |
//! | `alive/<robot>` | liveliness token: the agent is up and subscribed | – |
//! | `ready/<robot>` | liveliness token: the agent also hears its sources | – |
//! | `world/<id>` | liveliness token: the world is up; `<id>` names its session ([`crate::world_id`]) | – |
//!
//! Robots are numbered 0 (the leader) and 1…n (the followers), as in a
//! scenario's `[network]` section. Payloads are the agents' versioned codec
//! ([`formation::agent::message`]), except the report.

use std::fmt;

/// A team name: the second chunk of every key, so that several teams share one
/// Zenoh network without hearing each other.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Team(String);

/// Why a string is not a team name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "team name {0:?}: use 1 to 64 ASCII letters, digits, '-' or '_' (it becomes a chunk of every key)"
)]
pub struct BadTeam(pub String);

impl Team {
    /// A team named `name`.
    ///
    /// ```
    /// use formation_zenoh::keys::Team;
    /// assert!(Team::new("paper-formation").is_ok());
    /// assert!(Team::new("a/b").is_err());
    /// assert!(Team::new("*").is_err());
    /// ```
    pub fn new(name: &str) -> Result<Self, BadTeam> {
        let ok = (1..=64).contains(&name.len())
            && name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
        if ok {
            Ok(Self(name.to_owned()))
        } else {
            Err(BadTeam(name.to_owned()))
        }
    }

    /// `formation/<team>/<rest>`.
    fn key(&self, rest: fmt::Arguments<'_>) -> String {
        format!("formation/{}/{rest}", self.0)
    }

    /// Where `robot`'s pose is published.
    pub fn pose(&self, robot: usize) -> String {
        self.key(format_args!("pose/{robot}"))
    }

    /// Where the poses `robot` senses around it (for its safety filter) are
    /// published.
    pub fn surroundings(&self, robot: usize) -> String {
        self.key(format_args!("surroundings/{robot}"))
    }

    /// Where the reference robot is published.
    pub fn reference(&self) -> String {
        self.key(format_args!("reference"))
    }

    /// Where the leader's agent publishes its state.
    pub fn leader(&self) -> String {
        self.key(format_args!("leader"))
    }

    /// Where follower `robot`'s agent (1…n) publishes its estimate.
    pub fn estimate(&self, robot: usize) -> String {
        self.key(format_args!("est/{robot}"))
    }

    /// Where `robot`'s agent publishes its command.
    pub fn command(&self, robot: usize) -> String {
        self.key(format_args!("cmd/{robot}"))
    }

    /// Every robot's command.
    pub fn every_command(&self) -> String {
        self.key(format_args!("cmd/*"))
    }

    /// Where the world announces the end of the run.
    pub fn end(&self) -> String {
        self.key(format_args!("end"))
    }

    /// Where `robot`'s agent sends its final report.
    pub fn report(&self, robot: usize) -> String {
        self.key(format_args!("report/{robot}"))
    }

    /// Every agent's report.
    pub fn every_report(&self) -> String {
        self.key(format_args!("report/*"))
    }

    /// The world's liveliness token, naming its session `id`.
    pub fn world(&self, id: &str) -> String {
        self.key(format_args!("world/{id}"))
    }

    /// Every world's token.
    pub fn every_world(&self) -> String {
        self.key(format_args!("world/*"))
    }

    /// `robot`'s liveliness token of stage `stage` (`alive` or `ready`).
    pub fn token(&self, stage: Stage, robot: usize) -> String {
        self.key(format_args!("{}/{robot}", stage.chunk()))
    }

    /// Every robot's token of `stage`.
    pub fn every_token(&self, stage: Stage) -> String {
        self.key(format_args!("{}/*", stage.chunk()))
    }
}

impl fmt::Display for Team {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// How far an agent has come up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Its subscriptions are declared: its sources may start.
    Alive,
    /// It also sees every source it listens to: the run may start.
    Ready,
}

impl Stage {
    fn chunk(self) -> &'static str {
        match self {
            Stage::Alive => "alive",
            Stage::Ready => "ready",
        }
    }
}

/// The robot number at the end of a key such as `formation/t/cmd/3`.
pub fn robot_of(key: &str) -> Option<usize> {
    key.rsplit('/').next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_under_the_team_prefix() {
        let t = Team::new("t_1").unwrap();
        assert_eq!(t.pose(0), "formation/t_1/pose/0");
        assert_eq!(t.surroundings(2), "formation/t_1/surroundings/2");
        assert_eq!(robot_of(&t.surroundings(5)), Some(5));
        assert_eq!(t.estimate(12), "formation/t_1/est/12");
        assert_eq!(t.command(3), "formation/t_1/cmd/3");
        assert_eq!(t.every_command(), "formation/t_1/cmd/*");
        assert_eq!(t.leader(), "formation/t_1/leader");
        assert_eq!(t.reference(), "formation/t_1/reference");
        assert_eq!(t.token(Stage::Ready, 2), "formation/t_1/ready/2");
        assert_eq!(t.world("ab"), "formation/t_1/world/ab");
        assert_eq!(t.every_world(), "formation/t_1/world/*");
        assert_eq!(robot_of(&t.command(17)), Some(17));
        assert_eq!(robot_of("formation/t/cmd/x"), None);
    }

    #[test]
    fn team_names_that_would_break_a_key_are_refused() {
        for bad in ["", "a b", "a/b", "**", "$x", "é", &"x".repeat(65)] {
            assert!(Team::new(bad).is_err(), "{bad:?}");
        }
    }
}
