//! Parameters that may differ per follower but usually do not (a generated
//! swarm shares one controller and one `Ξ`): stored once when they are all
//! equal, so that large teams do not pay for copies.

/// One value per follower, or a single value shared by all.
#[derive(Debug, Clone, PartialEq)]
pub struct PerFollower<T> {
    values: Vec<T>,
}

impl<T: PartialEq> PerFollower<T> {
    /// The values of followers `0…n−1`, kept once if they are all equal.
    pub fn new(mut values: Vec<T>) -> Self {
        if values.windows(2).all(|w| w[0] == w[1]) {
            values.truncate(1);
            values.shrink_to_fit();
        }
        Self { values }
    }

    /// Follower `i`'s value.
    #[inline]
    pub fn get(&self, i: usize) -> &T {
        &self.values[if self.values.len() == 1 { 0 } else { i }]
    }

    /// Values stored: 1 when shared.
    pub fn stored(&self) -> usize {
        self.values.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_values_are_stored_once() {
        let shared = PerFollower::new(vec![[1.0, 2.0]; 5]);
        assert_eq!((shared.stored(), shared.get(4)), (1, &[1.0, 2.0]));
        let own = PerFollower::new(vec![1, 2, 1]);
        assert_eq!((own.stored(), *own.get(1), *own.get(2)), (3, 2, 1));
    }
}
