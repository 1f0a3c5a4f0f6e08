//! Temporary faults of the simulated network (docs/method.md §15.1): outages,
//! where a robot is off the network, and partitions, where the team splits
//! into groups that do not hear each other.
//!
//! Robots are numbered as everywhere in the network: `0` the leader, `1…n` the
//! followers. Every fault holds over the half-open interval `[from, to)` of
//! run time (s).

/// Some robots off the network over `[from, to)`: all their links are down,
/// both ways — including, as in a deployment where a robot's pose and command
/// cross the network, the one its agent senses and drives it by.
#[derive(Debug, Clone, PartialEq)]
pub struct Outage {
    /// The robots cut off, by number.
    pub robots: Vec<usize>,
    /// Start, s.
    pub from: f64,
    /// End, s, `> from`.
    pub to: f64,
}

/// The team split over `[from, to)`: the links between robots of different
/// groups are down; robots of one group, and robots in no group, keep theirs.
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    /// Disjoint groups of robots, by number.
    pub groups: Vec<Vec<usize>>,
    /// Start, s.
    pub from: f64,
    /// End, s, `> from`.
    pub to: f64,
}

impl Outage {
    fn holds(&self, t: f64) -> bool {
        (self.from..self.to).contains(&t)
    }
}

impl Partition {
    fn holds(&self, t: f64) -> bool {
        (self.from..self.to).contains(&t)
    }

    /// The group `robot` is in, if any.
    fn group_of(&self, robot: usize) -> Option<usize> {
        self.groups.iter().position(|g| g.contains(&robot))
    }

    /// Whether it separates `a` from `b` (whenever it holds).
    fn separates(&self, a: usize, b: usize) -> bool {
        matches!((self.group_of(a), self.group_of(b)), (Some(x), Some(y)) if x != y)
    }
}

/// A network's schedule of temporary faults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    /// `[network] outages`.
    pub outages: Vec<Outage>,
    /// `[network] partitions`.
    pub partitions: Vec<Partition>,
}

impl Faults {
    /// Whether there is no fault at all.
    pub fn is_empty(&self) -> bool {
        self.outages.is_empty() && self.partitions.is_empty()
    }

    /// Whether `robot` is off the network at `t`.
    #[inline]
    pub fn offline(&self, robot: usize, t: f64) -> bool {
        self.outages
            .iter()
            .any(|o| o.holds(t) && o.robots.contains(&robot))
    }

    /// Whether the link between `a` and `b` (either direction) is down at `t`:
    /// one of them is off the network, or a partition separates them.
    #[inline]
    pub fn cut(&self, a: usize, b: usize, t: f64) -> bool {
        self.offline(a, t)
            || self.offline(b, t)
            || self
                .partitions
                .iter()
                .any(|p| p.holds(t) && p.separates(a, b))
    }

    /// Every fault's interval `(from, to)`, outages first, each list in order.
    pub fn intervals(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.outages
            .iter()
            .map(|o| (o.from, o.to))
            .chain(self.partitions.iter().map(|p| (p.from, p.to)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn faults() -> Faults {
        Faults {
            outages: vec![Outage {
                robots: vec![2],
                from: 1.0,
                to: 2.0,
            }],
            partitions: vec![Partition {
                groups: vec![vec![0, 1], vec![3]],
                from: 5.0,
                to: 7.5,
            }],
        }
    }

    #[test]
    fn an_outage_cuts_every_link_of_its_robots_over_its_interval_only() {
        let f = faults();
        for t in [1.0, 1.5, 1.999] {
            assert!(f.offline(2, t), "{t}");
            for other in [0, 1, 3] {
                assert!(f.cut(2, other, t) && f.cut(other, 2, t), "{t} {other}");
            }
            assert!(
                !f.cut(0, 1, t) && !f.cut(1, 3, t),
                "others keep their links"
            );
        }
        for t in [0.999, 2.0, 3.0] {
            assert!(!f.offline(2, t) && !f.cut(2, 1, t), "{t}: half-open [1, 2)");
        }
        assert!(!f.offline(1, 1.5));
    }

    #[test]
    fn a_partition_cuts_between_groups_only() {
        let f = faults();
        let t = 6.0;
        assert!(f.cut(0, 3, t) && f.cut(3, 1, t));
        assert!(!f.cut(0, 1, t), "same group");
        assert!(!f.cut(2, 0, t) && !f.cut(2, 3, t), "robot 2 is in no group");
        assert!(
            !f.offline(3, t),
            "a partition takes no robot off the network"
        );
        assert!(!f.cut(0, 3, 7.5) && !f.cut(0, 3, 4.999));
        assert_eq!(
            f.intervals().collect::<Vec<_>>(),
            vec![(1.0, 2.0), (5.0, 7.5)]
        );
        assert!(!f.is_empty() && Faults::default().is_empty());
    }
}
