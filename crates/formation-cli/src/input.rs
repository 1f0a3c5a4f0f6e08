//! What a command is given: a scenario file, or else a built-in preset
//! (`formation::scenario::source`, whose rules the Python package shares).

use crate::failure::{Failure, invalid};
use formation::scenario::Scenario;
use formation::scenario::overrides::Override;
use formation::scenario::source::{self, Source};

/// The error for a preset name that names none, listing the presets.
pub fn unknown_preset(name: &str) -> anyhow::Error {
    anyhow::anyhow!(source::unknown_preset(name))
}

/// A scenario file, or else a preset of that name, with its text.
pub fn load(arg: &str) -> Result<(Scenario, String), Failure> {
    load_with(arg, &[])
}

/// [`load`], then `sets` applied and the result validated like a file (the
/// base is checked first, so that its own problems keep their lines).
pub fn load_with(arg: &str, sets: &[Override]) -> Result<(Scenario, String), Failure> {
    Source::find(arg)
        .map_err(invalid)?
        .load(sets)
        .map_err(invalid)
}
