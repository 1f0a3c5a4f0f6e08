//! Self-contained HTML reports: one file with everything inline (CSS, script,
//! figures as inline SVG, the run data as JSON), which works opened from disk
//! and fetches nothing.
//!
//! A page has a header (the scenario's name, description and time grid), the
//! summary metrics as tables, an animated replay of the run on a `<canvas>`, the
//! figures, and the scenario file. The replay's controls have stable ids:
//! `play` (play/pause), `speed` (0.25× to 16× of simulated time),
//! `time-slider` (scrubbing, also while paused), `time-display`
//! (`t = 12.35 s`), `replay-canvas`, `legend` and, in a comparison, `run-select`.
//! The data sits in `<script type="application/json" id="run-data">` as
//! `{"palette": {...}, "runs": [...]}`; the script exposes
//! `window.formationReplay = { time(), robotPositions(), playing() }`.
//!
//! Colours follow [`REFERENCE_COLOR`], [`LEADER_COLOR`] and [`FOLLOWER_COLORS`].

mod html;
mod page;
mod replay;
mod tables;

pub use crate::numbers::format_value;
pub use crate::palette::{FOLLOWER_COLORS, LEADER_COLOR, REFERENCE_COLOR, follower_color};
pub use html::escape;
pub(crate) use html::inline_svg;
pub(crate) use page::document_page;
pub use page::{comparison_report, run_report};
