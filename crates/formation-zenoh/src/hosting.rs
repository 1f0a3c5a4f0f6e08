//! Which robots one process hosts (`--robot 3`, `--robots 1-200,205`), and
//! each one's ROS 2 namespace, from a pattern such as `/robot{robot}`.
//!
//! A process hosting many robots runs each one's agent (or simulated driver)
//! on a thread of its own, with its own keys and state, over one Zenoh session
//! (docs/deployment.md, "Many robots per process").

use anyhow::{Result, bail};
use std::collections::BTreeSet;

/// The placeholder of a namespace pattern, replaced by the robot's number.
pub const ROBOT: &str = "{robot}";

/// Robot numbers from a list of numbers and inclusive ranges: `0-4,7,10-12`.
///
/// ```
/// use formation_zenoh::hosting::robots;
/// assert_eq!(robots("1-3,7").unwrap(), vec![1, 2, 3, 7]);
/// assert!(robots("3-1").is_err() && robots("").is_err() && robots("1,1").is_err());
/// ```
pub fn robots(list: &str) -> Result<Vec<usize>> {
    let bad =
        |why: &str| anyhow::anyhow!("--robots {list:?}: {why} (write it like 1-200 or 0,2,5-9)");
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for part in list.split(',') {
        let part = part.trim();
        let (first, last) = match part.split_once('-') {
            Some((a, b)) => (a.trim(), b.trim()),
            None => (part, part),
        };
        let (Ok(first), Ok(last)) = (first.parse::<usize>(), last.parse::<usize>()) else {
            return Err(bad(&format!("{part:?} is not a robot number or a range")));
        };
        if first > last {
            return Err(bad(&format!("the range {part} runs backwards")));
        }
        for r in first..=last {
            if !seen.insert(r) {
                return Err(bad(&format!("robot {r} is listed twice")));
            }
            out.push(r);
        }
    }
    Ok(out)
}

/// A list of robots as [`robots`] reads it, ranges joined.
///
/// ```
/// use formation_zenoh::hosting::describe;
/// assert_eq!(describe(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
/// ```
pub fn describe(robots: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < robots.len() {
        let mut j = k;
        while j + 1 < robots.len() && robots[j + 1] == robots[j] + 1 {
            j += 1;
        }
        parts.push(if j == k {
            robots[k].to_string()
        } else {
            format!("{}-{}", robots[k], robots[j])
        });
        k = j + 1;
    }
    parts.join(",")
}

/// The namespace of `robot` from `pattern`: its `{robot}` replaced by the
/// robot's number (a pattern without one is the namespace itself).
///
/// ```
/// use formation_zenoh::hosting::namespace;
/// assert_eq!(namespace("/robot{robot}", 7), "/robot7");
/// assert_eq!(namespace("/tb3", 7), "/tb3");
/// ```
pub fn namespace(pattern: &str, robot: usize) -> String {
    pattern.replace(ROBOT, &robot.to_string())
}

/// Checks that `pattern` gives each of `robots` a namespace of its own: with
/// more than one robot it must contain `{robot}`.
pub fn check_pattern(pattern: &str, robots: &[usize]) -> Result<()> {
    if robots.len() > 1 && !pattern.contains(ROBOT) {
        bail!(
            "--ros2-namespace {pattern:?} would give all {} robots one namespace: write it with {ROBOT}, such as /robot{ROBOT}",
            robots.len()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_their_errors() {
        assert_eq!(robots("0").unwrap(), vec![0]);
        assert_eq!(robots(" 2 - 4 , 0 ").unwrap(), vec![2, 3, 4, 0]);
        assert_eq!(robots("1-200").unwrap().len(), 200);
        for (bad, says) in [
            ("x", "\"x\" is not"),
            ("4-2", "runs backwards"),
            ("1-3,2", "robot 2 is listed twice"),
            ("1-", "not a robot number"),
        ] {
            let e = robots(bad).unwrap_err().to_string();
            assert!(e.contains(says) && e.contains("--robots"), "{e}");
        }
    }

    #[test]
    fn a_shared_namespace_needs_the_placeholder() {
        assert!(check_pattern("/tb3", &[3]).is_ok());
        assert!(check_pattern("/r{robot}", &[1, 2]).is_ok());
        let e = check_pattern("/tb3", &[1, 2]).unwrap_err().to_string();
        assert!(e.contains("all 2 robots one namespace"), "{e}");
    }
}
