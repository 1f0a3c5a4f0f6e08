//! A finished run, loaded for drawing: the scenario, the summary and the time
//! series, reduced to what a figure or a replay needs.
//!
//! Both formats of `timeseries.csv` load (told apart by the header, `layout`):
//! full, with every follower, and aggregate, with the team's statistics and only
//! some followers (see [`Columns`](formation::io::output::Columns)).
//! Per-follower data are those of the followers in the file,
//! [`RunData::follower_ids`]; an aggregate run of a large team costs per row
//! only what its selected followers do. The followers' errors are the core's
//! ([`FollowerErrors`](formation::metrics::formation_error::FollowerErrors),
//! docs/method.md §10).
//!
//! When some robot's body is not the ideal unicycle, the time series ends with
//! the body columns of each such robot written (docs/scenario-format.md §6):
//! they load into [`RunData::bodies`], and `summary.json`'s `limits` object
//! into [`Summary::limits`](formation::metrics::Summary::limits).
//!
//! When the scenario has a `[safety]` section, every row then ends with the
//! safety columns of each robot written (the controller's command, the
//! filter's, and whether the filter changed it): they load into
//! [`RunData::safety`], and `summary.json`'s `safety` object into
//! [`Summary::safety`](formation::metrics::Summary::safety).
//!
//! Time series are downsampled for drawing without hiding peaks: the rows are cut
//! into at most [`BUCKETS`] buckets and each line keeps, per bucket, its minimum
//! and its maximum (in time order). Paths and replay frames are decimated
//! uniformly (they are smooth).

mod downsample;
mod layout;
mod load;
mod run;
mod series;

pub use downsample::{BUCKETS, FRAMES, PATH_POINTS, SNAPSHOTS};
pub use load::LoadError;
pub use run::{BodySeries, Frame, RunData, RunMode, SafetySeries, robot_name, robot_number};
pub(crate) use series::finite_bounds;
pub use series::{Interval, Line, Path2, set_intervals};
