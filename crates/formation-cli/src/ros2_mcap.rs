//! The MCAP log of a team driven over ROS 2 (`formation launch --ros2
//! --mcap`, features `zenoh` and `mcap`): the observer's rows and the Twists
//! it saw, through [`formation_mcap::McapLog`].

use crate::failure::Failure;
use anyhow::Context;
use formation::io::output::Columns;
use formation_zenoh::observer::{ObservedRow, RunLog};
use std::path::PathBuf;

/// The MCAP log of a ROS 2 team's observer: its rows and the Twists seen.
struct McapRunLog(formation_mcap::McapLog);

impl RunLog for McapRunLog {
    fn row(&mut self, row: &ObservedRow<'_>) -> anyhow::Result<()> {
        let (reference, reference_twist) = row.reference;
        self.0.log_row(&formation_mcap::log::Row {
            t: row.t,
            reference,
            reference_twist,
            poses: &|k| row.poses[k],
            commands: &|k| row.commands[k],
            estimates: &|i| row.estimates[i],
            formation_error: row.formation_error,
        })?;
        Ok(())
    }

    fn twist(&mut self, t: f64, robot: usize, cdr: &[u8]) -> anyhow::Result<()> {
        let ns = formation_mcap::time::nanoseconds(t);
        Ok(self.0.log_twist(robot, ns, cdr)?)
    }

    fn finish(self: Box<Self>) -> anyhow::Result<PathBuf> {
        Ok(self.0.finish()?)
    }
}

/// `run.mcap` in `dir` for `scenario`'s whole team.
pub fn log(
    scenario: &formation::scenario::Scenario,
    dir: &std::path::Path,
) -> Result<Box<dyn RunLog>, Failure> {
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let log = formation_mcap::McapLog::create(dir, &offsets, &Columns::Full)
        .with_context(|| format!("cannot create {}", dir.join("run.mcap").display()))
        .map_err(Failure::Run)?;
    Ok(Box::new(McapRunLog(log)))
}
