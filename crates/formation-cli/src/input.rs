//! What a command is given: a scenario file, or else a built-in preset.

use crate::failure::{Failure, invalid};
use formation::scenario::Scenario;
use formation::scenario::overrides::{self, Override};
use formation::scenario::presets::{self, PRESETS};
use std::path::Path;

/// The error for a preset name that names none, listing the presets.
pub fn unknown_preset(name: &str) -> anyhow::Error {
    let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
    anyhow::anyhow!("no preset named {name:?} (presets: {})", names.join(", "))
}

/// A scenario file, or else a preset of that name, with its text.
pub fn load(arg: &str) -> Result<(Scenario, String), Failure> {
    let path = Path::new(arg);
    if path.is_file() {
        return Scenario::load_with_text(path).map_err(invalid);
    }
    match presets::find(arg) {
        Some(p) => Ok((p.scenario().map_err(invalid)?, p.toml.to_owned())),
        None if arg.ends_with(".toml") || arg.contains(['/', '\\']) => {
            Err(invalid(anyhow::anyhow!("cannot read {arg}: no such file")))
        }
        None => Err(invalid(anyhow::anyhow!(
            "{arg:?} is neither a scenario file nor a preset; {}",
            unknown_preset(arg)
        ))),
    }
}

/// [`load`], then `sets` applied and the result validated like a file (the
/// base is checked first, so that its own problems keep their lines).
pub fn load_with(arg: &str, sets: &[Override]) -> Result<(Scenario, String), Failure> {
    let (scenario, text) = load(arg)?;
    if sets.is_empty() {
        return Ok((scenario, text));
    }
    let path = Path::new(arg);
    let (source, base) = if path.is_file() {
        (arg.to_owned(), path.parent().unwrap_or(Path::new("")))
    } else {
        (format!("preset {arg}"), Path::new(""))
    };
    overrides::load(&text, sets, &source, &scenario.name, base).map_err(invalid)
}
