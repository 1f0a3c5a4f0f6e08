//! Shards: the runs cut into `n` round-robin slices, one per machine
//! (docs/sweeps.md, "Shards").

use super::Run;

/// A shard that does not exist.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// `n = 0`.
    #[error("there must be at least one shard (found {index}/0)")]
    NoShards {
        /// The shard asked for.
        index: usize,
    },
    /// `i = 0` or `i > n`.
    #[error("there is no shard {index} of {count}: shards are numbered 1 to {count}")]
    NoSuchShard {
        /// The shard asked for.
        index: usize,
        /// The number of shards.
        count: usize,
    },
    /// Not `I/N`.
    #[error("{0:?} is not a shard: give I/N, such as 2/4 for the second of four")]
    Malformed(String),
}

/// Shard `i` of `n` (`i` from 1, as `--shard 2/4` gives it): the runs at the
/// positions `p` (from 0) of `runs` with `p mod n = i − 1`, in order. For
/// the sweep's own list of runs, positions are the runs' indices, so shard
/// `i` holds the indices `i − 1, i − 1 + n, i − 1 + 2n, …`. Round robin
/// rather than blocks: neighbouring runs differ only in the last axes and
/// the replicates, so each shard gets its share of every part of the grid
/// and of the slow runs. The `n` shards are disjoint and together are
/// `runs`.
pub fn shard(runs: &[Run], i: usize, n: usize) -> Result<Vec<Run>, ShardError> {
    if n == 0 {
        return Err(ShardError::NoShards { index: i });
    }
    if i == 0 || i > n {
        return Err(ShardError::NoSuchShard { index: i, count: n });
    }
    Ok(runs.iter().skip(i - 1).step_by(n).cloned().collect())
}

/// `I/N`, as the command line gives a shard: `(I, N)`, checked as
/// [`shard`] checks them.
pub fn parse_shard(text: &str) -> Result<(usize, usize), ShardError> {
    let malformed = || ShardError::Malformed(text.to_owned());
    let (i, n) = text.split_once('/').ok_or_else(malformed)?;
    let i: usize = i.trim().parse().map_err(|_| malformed())?;
    let n: usize = n.trim().parse().map_err(|_| malformed())?;
    if n == 0 {
        return Err(ShardError::NoShards { index: i });
    }
    if i == 0 || i > n {
        return Err(ShardError::NoSuchShard { index: i, count: n });
    }
    Ok((i, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs(n: usize) -> Vec<Run> {
        (0..n)
            .map(|index| Run {
                index,
                values: Vec::new(),
                replicate: 0,
                seed: None,
            })
            .collect()
    }

    fn indices(runs: &[Run]) -> Vec<usize> {
        runs.iter().map(|r| r.index).collect()
    }

    #[test]
    fn shards_are_round_robin_by_hand() {
        let all = runs(10);
        let cut = |i| indices(&shard(&all, i, 4).unwrap());
        assert_eq!(cut(1), [0, 4, 8]);
        assert_eq!(cut(2), [1, 5, 9]);
        assert_eq!(cut(3), [2, 6]);
        assert_eq!(cut(4), [3, 7]);
        assert_eq!(indices(&shard(&all, 1, 1).unwrap()), indices(&all));
        // More shards than runs: the last ones are empty.
        assert_eq!(
            indices(&shard(&runs(2), 3, 5).unwrap()),
            Vec::<usize>::new()
        );
    }

    #[test]
    fn shards_that_do_not_exist_are_named() {
        let all = runs(3);
        assert_eq!(
            shard(&all, 0, 4),
            Err(ShardError::NoSuchShard { index: 0, count: 4 })
        );
        assert_eq!(
            shard(&all, 5, 4).unwrap_err().to_string(),
            "there is no shard 5 of 4: shards are numbered 1 to 4"
        );
        assert_eq!(shard(&all, 1, 0), Err(ShardError::NoShards { index: 1 }));
    }

    #[test]
    fn shards_parse() {
        assert_eq!(parse_shard("2/4"), Ok((2, 4)));
        assert_eq!(parse_shard(" 1 / 1 "), Ok((1, 1)));
        assert_eq!(
            parse_shard("0/4"),
            Err(ShardError::NoSuchShard { index: 0, count: 4 })
        );
        assert_eq!(parse_shard("3/0"), Err(ShardError::NoShards { index: 3 }));
        for bad in ["2", "a/4", "2/b", "-1/4", "1/2/3"] {
            assert_eq!(parse_shard(bad), Err(ShardError::Malformed(bad.into())));
        }
    }
}
