//! Which robot: the one way every module names a robot of a team
//! (docs/method.md §1).
//!
//! Internally a follower is an index `i` into the team's arrays, `0…n−1`;
//! scenario files, messages, the simulated network and every printed text
//! number the robots `0` (the leader) and `1…n` (the followers). [`Robot`]
//! holds the index and converts to and from the number in one place.

use std::fmt;

/// A robot of a team: the virtual reference robot, the leader, or a follower.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Robot {
    /// The virtual reference robot the leader tracks; it has no number.
    Reference,
    /// The leader, number 0.
    Leader,
    /// Follower with 0-based index `i`, number `i + 1`.
    Follower(usize),
}

impl Robot {
    /// The robot numbered `number`: 0 is the leader, `k ≥ 1` follower `k`.
    ///
    /// ```
    /// use formation::model::robot::Robot;
    /// assert_eq!(Robot::numbered(0), Robot::Leader);
    /// assert_eq!(Robot::numbered(3), Robot::Follower(2));
    /// assert_eq!(Robot::Follower(2).to_string(), "follower 3");
    /// ```
    pub const fn numbered(number: usize) -> Self {
        match number {
            0 => Robot::Leader,
            k => Robot::Follower(k - 1),
        }
    }

    /// Its number: 0 for the leader, `i + 1` for follower `i`, `None` for the
    /// reference robot.
    pub const fn number(self) -> Option<usize> {
        match self {
            Robot::Reference => None,
            Robot::Leader => Some(0),
            Robot::Follower(i) => Some(i + 1),
        }
    }

    /// Its number, for a robot known to be the leader or a follower (the
    /// reference robot, which never communicates, maps to the leader's 0).
    pub const fn team_number(self) -> usize {
        match self.number() {
            Some(n) => n,
            None => 0,
        }
    }

    /// The follower index `i`, for a follower.
    pub const fn follower(self) -> Option<usize> {
        match self {
            Robot::Follower(i) => Some(i),
            _ => None,
        }
    }
}

impl fmt::Display for Robot {
    /// "the reference robot", "the leader" or "follower N" (N from 1).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Robot::Reference => f.write_str("the reference robot"),
            Robot::Leader => f.write_str("the leader"),
            Robot::Follower(i) => write!(f, "follower {}", i + 1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_names() {
        for k in 0..5 {
            assert_eq!(Robot::numbered(k).number(), Some(k));
        }
        assert_eq!(Robot::Reference.number(), None);
        assert_eq!(Robot::Follower(0).follower(), Some(0));
        assert_eq!(Robot::Leader.follower(), None);
        assert_eq!(Robot::Reference.to_string(), "the reference robot");
        assert_eq!(Robot::Leader.to_string(), "the leader");
        assert_eq!(Robot::numbered(12).to_string(), "follower 12");
    }
}
