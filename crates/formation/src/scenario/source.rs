//! Where a scenario comes from — a file, a built-in preset, or text — and
//! loading it with overrides: the rules `formation run` and the Python
//! package share, with the same messages.

use super::overrides::{self, Override};
use super::presets::{self, PRESETS};
use super::{Problem, Scenario, ScenarioError};
use std::path::{Path, PathBuf};

/// A scenario's text and how to validate it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Source {
    /// The scenario text.
    pub text: String,
    /// Names it in errors: the path, `preset NAME` or `<text>`.
    pub label: String,
    /// Its name when the text gives none: the file's stem, the preset's name,
    /// or `scenario`.
    pub default_name: String,
    /// The folder the files it names (`[swarm]` tables) are read from.
    pub base: PathBuf,
}

/// The message for a preset name that names none, listing the presets.
pub fn unknown_preset(name: &str) -> String {
    let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
    format!("no preset named {name:?} (presets: {})", names.join(", "))
}

impl Source {
    /// The scenario file at `path`; a file that cannot be read is a problem of
    /// the whole file, as [`Scenario::load`] reports it.
    pub fn file(path: &Path) -> Result<Self, ScenarioError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            source: label.clone(),
            problems: vec![Problem {
                key: String::new(),
                location: None,
                reason: format!("cannot read the file: {e}"),
            }],
        })?;
        Ok(Self {
            text,
            label,
            default_name: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            base: path.parent().unwrap_or(Path::new("")).to_owned(),
        })
    }

    /// The built-in preset `name`.
    pub fn preset(name: &str) -> Option<Self> {
        presets::find(name).map(|p| Self {
            text: p.toml.to_owned(),
            label: format!("preset {}", p.name),
            default_name: p.name.to_owned(),
            base: PathBuf::new(),
        })
    }

    /// Scenario text given as such (`<text>`, named `scenario` unless it says).
    pub fn text(text: String) -> Self {
        Self {
            text,
            label: "<text>".to_owned(),
            default_name: "scenario".to_owned(),
            base: PathBuf::new(),
        }
    }

    /// A command's argument: an existing file, or else a preset of that name;
    /// otherwise why it is neither.
    pub fn find(arg: &str) -> Result<Self, SourceError> {
        let path = Path::new(arg);
        if path.is_file() {
            return Self::file(path).map_err(SourceError::Invalid);
        }
        Self::preset(arg).ok_or_else(|| {
            SourceError::NotFound(if arg.ends_with(".toml") || arg.contains(['/', '\\']) {
                format!("cannot read {arg}: no such file")
            } else {
                format!(
                    "{arg:?} is neither a scenario file nor a preset; {}",
                    unknown_preset(arg)
                )
            })
        })
    }

    /// The scenario, validated as it is (so that its own problems keep their
    /// lines), then with `overrides` applied ([`overrides::load`]); and the
    /// text as run.
    pub fn load(&self, overrides: &[Override]) -> Result<(Scenario, String), ScenarioError> {
        let scenario =
            Scenario::from_toml_in(&self.text, &self.label, &self.default_name, &self.base)?;
        if overrides.is_empty() {
            return Ok((scenario, self.text.clone()));
        }
        overrides::load(
            &self.text,
            overrides,
            &self.label,
            &scenario.name,
            &self.base,
        )
    }
}

/// Why a command's argument names no scenario.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SourceError {
    /// Neither a file nor a preset.
    #[error("{0}")]
    NotFound(String),
    /// A file that cannot be read.
    #[error(transparent)]
    Invalid(ScenarioError),
}

#[cfg(test)]
mod tests {
    use super::{Source, SourceError};
    use crate::scenario::overrides::Override;

    #[test]
    fn presets_files_and_neither_as_the_cli_names_them() {
        let p = Source::find("paper-formation").unwrap();
        assert_eq!(
            (p.label.as_str(), p.default_name.as_str()),
            ("preset paper-formation", "paper-formation")
        );
        match Source::find("nope.toml") {
            Err(SourceError::NotFound(m)) => assert_eq!(m, "cannot read nope.toml: no such file"),
            other => panic!("{other:?}"),
        }
        match Source::find("nope") {
            Err(SourceError::NotFound(m)) => {
                assert!(m.starts_with("\"nope\" is neither a scenario file nor a preset; no preset named \"nope\" (presets: paper-leader-tracking, "), "{m}")
            }
            other => panic!("{other:?}"),
        }
        let dir = std::env::temp_dir().join(format!("formation-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("mine.toml");
        std::fs::write(&file, p.text.replace("name = \"paper-formation\"\n", "")).unwrap();
        let f = Source::find(file.to_str().unwrap()).unwrap();
        let (s, _) = f.load(&[Override::new("duration", 1.0)]).unwrap();
        assert_eq!((s.name.as_str(), s.duration), ("mine", 1.0));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_base_keeps_its_lines_and_overrides_name_their_keys() {
        let broken = Source::text("duration = -1\n".to_owned());
        let e = broken.load(&[]).unwrap_err();
        assert_eq!(e.source, "<text>");
        let p = Source::preset("paper-formation").unwrap();
        let e = p
            .load(&[Override::new("estimator.alpha", -1.0)])
            .unwrap_err();
        assert_eq!(
            e.source,
            "preset paper-formation with estimator.alpha = -1.0"
        );
        assert!(e.problems.iter().all(|p| p.location.is_none()));
    }
}
