//! Overrides of a scenario's keys by dotted paths: `duration`, `estimator.alpha`, `follower.2.gains`,
//! `network.failures` — a number after an array's key picks its element,
//! counted from 1 as followers are. The overridden text is validated like any
//! file, so a key the format does not know is an error naming it.

use crate::scenario::{Problem, Scenario, ScenarioError};
use std::fmt;
use std::path::Path;
use toml::{Table, Value};
use toml_edit::{DocumentMut, Item};

/// One key set to one value.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The dotted path, e.g. `follower.2.gains`.
    pub key: String,
    /// Its new value.
    pub value: Value,
}

impl Override {
    /// `key` set to `value`.
    pub fn new(key: &str, value: impl Into<Value>) -> Self {
        Self {
            key: key.to_owned(),
            value: value.into(),
        }
    }
}

impl Override {
    /// `key=value` as given on a command line: the value as a TOML value
    /// (`20`, `0.5`, `true`, `[1, 2, 3]`, `"text"`, `{ robot = 2, at = 3.0 }`),
    /// or else, when it is not one, as the text itself (`reference.v=1+t`
    /// gives the string `"1+t"`).
    pub fn parse(arg: &str) -> Result<Self, OverrideError> {
        let (key, value) = arg
            .split_once('=')
            .ok_or_else(|| OverrideError::NoValue(arg.to_owned()))?;
        let key = key.trim();
        if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
            return Err(OverrideError::Malformed(arg.to_owned()));
        }
        let value = value.trim();
        let parsed = format!("v = {value}")
            .parse::<Table>()
            .ok()
            .and_then(|mut t| t.remove("v"));
        Ok(Self::new(
            key,
            parsed.unwrap_or_else(|| Value::String(value.to_owned())),
        ))
    }
}

/// The scenario of `text` (from `source`, its files relative to `base`) with
/// `overrides` applied, validated like a file, and the text it was validated
/// from. A problem is named by its key; its line and column are left out,
/// since they would point into the rewritten text, and the source says which
/// overrides were applied.
pub fn load(
    text: &str,
    overrides: &[Override],
    source: &str,
    default_name: &str,
    base: &Path,
) -> Result<(Scenario, String), ScenarioError> {
    let applied: Vec<String> = overrides.iter().map(Override::to_string).collect();
    let source = format!("{source} with {}", applied.join(", "));
    let text = apply(text, overrides).map_err(|e| ScenarioError {
        source: source.clone(),
        problems: vec![Problem {
            key: String::new(),
            location: None,
            reason: e.to_string(),
        }],
    })?;
    match Scenario::from_toml_in(&text, &source, default_name, base) {
        Ok(scenario) => Ok((scenario, text)),
        Err(mut e) => {
            for p in &mut e.problems {
                p.location = None;
            }
            Err(e)
        }
    }
}

impl fmt::Display for Override {
    /// `key = value`, the value as TOML writes it inline.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}", self.key, inline(&self.value))
    }
}

/// `value` as TOML writes it inline (a table as `{ k = v }`).
fn inline(value: &Value) -> String {
    match value {
        Value::Table(t) => {
            let fields: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", inline(v)))
                .collect();
            format!("{{ {} }}", fields.join(", "))
        }
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(inline).collect();
            format!("[{}]", items.join(", "))
        }
        other => other.to_string(),
    }
}

/// Why an override cannot be applied.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OverrideError {
    /// The scenario text is not TOML.
    #[error("the scenario is not TOML: {0}")]
    Syntax(String),
    /// A command-line override without `=`.
    #[error("`{0}`: expected KEY=VALUE")]
    NoValue(String),
    /// The key is empty or has an empty part.
    #[error("`{0}`: not a key (parts separated by dots, none empty)")]
    Malformed(String),
    /// A part of the path is a value, not a table.
    #[error("`{key}`: `{within}` is not a table")]
    NotATable {
        /// The whole key.
        key: String,
        /// The part that is not a table.
        within: String,
    },
    /// An array's element that is not there.
    #[error("`{key}`: `{array}` has {len} element(s), there is no number {index} (counted from 1)")]
    NoElement {
        /// The whole key.
        key: String,
        /// The array's path.
        array: String,
        /// Its length.
        len: usize,
        /// The number asked for.
        index: usize,
    },
}

/// `text` with every override applied in order, as TOML text: the rest of the
/// file as it was, comments and layout included. Tables on the way are
/// created when missing (`network.loss` adds a `[network]` table); an element
/// of an array must exist.
pub fn apply(text: &str, overrides: &[Override]) -> Result<String, OverrideError> {
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| OverrideError::Syntax(e.message().to_owned()))?;
    for o in overrides {
        set(doc.as_item_mut(), o)?;
    }
    Ok(doc.to_string())
}

/// Sets one override under `root`.
fn set(root: &mut Item, o: &Override) -> Result<(), OverrideError> {
    let parts: Vec<&str> = o.key.split('.').collect();
    if parts.iter().any(|p| p.trim().is_empty()) {
        return Err(OverrideError::Malformed(o.key.clone()));
    }
    let not_a_table = |k: usize| OverrideError::NotATable {
        key: o.key.clone(),
        within: parts[..=k].join("."),
    };
    let mut item = root;
    let mut k = 0;
    while k < parts.len() {
        let last = k + 1 == parts.len();
        if item.is_table_like() {
            let table = item.as_table_like_mut().ok_or_else(|| not_a_table(k))?;
            if last {
                table.insert(parts[k], edit_item(&o.value));
                return Ok(());
            }
            if table.get(parts[k]).is_none() {
                table.insert(parts[k], Item::Table(toml_edit::Table::new()));
            }
            item = table.get_mut(parts[k]).ok_or_else(|| not_a_table(k))?;
            k += 1;
            continue;
        }
        // An array's element, by its number from 1.
        let within = parts[..k].join(".");
        let index: usize = parts[k]
            .parse()
            .map_err(|_| not_a_table(k.saturating_sub(1)))?;
        let no_element = |len: usize| OverrideError::NoElement {
            key: o.key.clone(),
            array: within.clone(),
            len,
            index,
        };
        item = match item {
            Item::ArrayOfTables(tables) => {
                let len = tables.len();
                let table = index
                    .checked_sub(1)
                    .and_then(|i| tables.get_mut(i))
                    .ok_or_else(|| no_element(len))?;
                if last {
                    return Err(not_a_table(k));
                }
                k += 1;
                // Re-enter the loop on the element's table.
                let key = parts[k];
                if k + 1 == parts.len() {
                    table.insert(key, edit_item(&o.value));
                    return Ok(());
                }
                if table.get(key).is_none() {
                    table.insert(key, Item::Table(toml_edit::Table::new()));
                }
                table.get_mut(key).ok_or_else(|| not_a_table(k))?
            }
            Item::Value(toml_edit::Value::Array(array)) => {
                let len = array.len();
                let i = index
                    .checked_sub(1)
                    .filter(|&i| i < len)
                    .ok_or_else(|| no_element(len))?;
                if last {
                    array.replace(i, edit_value(&o.value));
                    return Ok(());
                }
                return Err(not_a_table(k));
            }
            _ => return Err(not_a_table(k.saturating_sub(1))),
        };
        k += 1;
    }
    Err(OverrideError::Malformed(o.key.clone()))
}

/// `value` as an editable item: a table as an inline table.
fn edit_item(value: &Value) -> Item {
    Item::Value(edit_value(value))
}

fn edit_value(value: &Value) -> toml_edit::Value {
    match value {
        Value::String(s) => s.as_str().into(),
        Value::Integer(i) => (*i).into(),
        Value::Float(x) => (*x).into(),
        Value::Boolean(b) => (*b).into(),
        Value::Datetime(d) => d.to_string().into(),
        Value::Array(items) => toml_edit::Value::Array(items.iter().map(edit_value).collect()),
        Value::Table(t) => {
            let mut inline = toml_edit::InlineTable::new();
            for (k, v) in t {
                inline.insert(k, edit_value(v));
            }
            toml_edit::Value::InlineTable(inline)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Override, OverrideError, apply};
    use crate::control::tracking::{Controller, Gains};
    use crate::scenario::Scenario;
    use crate::scenario::presets;
    use toml::Value;

    fn formation() -> &'static str {
        presets::find("paper-formation")
            .map(|p| p.toml)
            .unwrap_or("")
    }

    #[test]
    fn keys_reach_tables_and_followers_counted_from_one() {
        let text = apply(
            formation(),
            &[
                Override::new("duration", 20.0),
                Override::new("estimator.alpha", 10.0),
                Override::new("follower.2.gains", Value::Array(vec![1.0.into(); 3])),
                Override::new("follower.3.controller", "backstepping"),
                Override::new("network.period", 0.1),
            ],
        )
        .unwrap();
        let s = Scenario::from_toml(&text, "overridden", "x").unwrap();
        assert_eq!(s.duration, 20.0);
        assert_eq!(s.estimator.speed.alpha, 10.0);
        let paper = Gains {
            k1: 2.0,
            k2: 3.0,
            k3: 5.0,
        };
        let ones = Gains {
            k1: 1.0,
            k2: 1.0,
            k3: 1.0,
        };
        let controllers: Vec<Controller> = s.followers.iter().map(|f| f.controller).collect();
        assert_eq!(
            controllers,
            [
                Controller::Bioinspired(paper),
                Controller::Bioinspired(ones),
                Controller::Backstepping(paper)
            ]
        );
        assert_eq!(s.network.map(|n| n.period), Some(0.1));
    }

    #[test]
    fn the_rest_of_the_file_stays_as_written() {
        let text = apply(
            formation(),
            &[
                Override::new("duration", 20.0),
                Override::new("leader.pose.3", 0.5),
            ],
        )
        .unwrap();
        let (before, after): (Vec<&str>, Vec<&str>) =
            (formation().lines().collect(), text.lines().collect());
        assert_eq!(before.len(), after.len());
        let changed: Vec<(&str, &str)> = before
            .iter()
            .zip(&after)
            .filter(|(a, b)| a != b)
            .map(|(a, b)| (*a, *b))
            .collect();
        assert_eq!(changed.len(), 2, "{changed:?}");
        assert_eq!(changed[0].1, "duration = 20.0");
        assert!(
            changed[1].1.starts_with("pose = [2.0, 2.5, 0.5]"),
            "{changed:?}"
        );
        let s = Scenario::from_toml(&text, "overridden", "x").unwrap();
        assert_eq!(s.leader.pose.theta, 0.5);
    }

    #[test]
    fn a_missing_follower_and_a_path_through_a_value_are_named() {
        let four = apply(formation(), &[Override::new("follower.4.gains", 1.0)]);
        assert_eq!(
            four,
            Err(OverrideError::NoElement {
                key: "follower.4.gains".into(),
                array: "follower".into(),
                len: 3,
                index: 4
            })
        );
        let zero = apply(formation(), &[Override::new("follower.0.gains", 1.0)]);
        assert!(matches!(
            zero,
            Err(OverrideError::NoElement { index: 0, .. })
        ));
        let through = apply(formation(), &[Override::new("duration.x", 1.0)]);
        assert_eq!(
            through,
            Err(OverrideError::NotATable {
                key: "duration.x".into(),
                within: "duration".into()
            })
        );
        assert_eq!(
            apply(formation(), &[Override::new("a..b", 1.0)]),
            Err(OverrideError::Malformed("a..b".into()))
        );
    }

    #[test]
    fn an_unknown_key_is_refused_by_validation_naming_it() {
        let text = apply(formation(), &[Override::new("estimator.alpah", 1.0)]).unwrap();
        let e = Scenario::from_toml(&text, "overridden", "x").unwrap_err();
        assert!(e.to_string().contains("alpah"), "{e}");
    }

    #[test]
    fn command_line_overrides_parse_as_toml_or_else_as_text() {
        let cases = [
            ("duration=20", Value::Integer(20)),
            ("estimator.alpha = 0.5", Value::Float(0.5)),
            (
                "follower.2.gains=[1, 2, 3]",
                Value::Array(vec![1.into(), 2.into(), 3.into()]),
            ),
            ("estimator.mode=\"global\"", Value::String("global".into())),
            ("estimator.mode=global", Value::String("global".into())),
            (
                "reference.v=2.2 - 0.3*cos(t)",
                Value::String("2.2 - 0.3*cos(t)".into()),
            ),
        ];
        for (arg, value) in cases {
            let o = Override::parse(arg).unwrap();
            assert_eq!(o.value, value, "{arg}");
        }
        assert_eq!(Override::parse("duration=20").unwrap().key, "duration");
        assert_eq!(
            Override::parse("duration"),
            Err(OverrideError::NoValue("duration".into()))
        );
        for bad in ["=3", "a..b=1", ".a=1"] {
            assert!(
                matches!(Override::parse(bad), Err(OverrideError::Malformed(_))),
                "{bad}"
            );
        }
    }

    #[test]
    fn a_loaded_override_names_its_key_and_the_overrides_not_a_line() {
        let (s, text) = super::load(
            formation(),
            &[Override::new("duration", 2.0)],
            "preset paper-formation",
            "paper-formation",
            std::path::Path::new(""),
        )
        .unwrap();
        assert_eq!((s.duration, s.name.as_str()), (2.0, "paper-formation"));
        assert!(text.contains("duration = 2.0"));
        let e = super::load(
            formation(),
            &[Override::new("estimator.alpha", -1.0)],
            "preset paper-formation",
            "paper-formation",
            std::path::Path::new(""),
        )
        .unwrap_err();
        assert_eq!(
            e.source,
            "preset paper-formation with estimator.alpha = -1.0"
        );
        assert!(e.problems.iter().all(|p| p.location.is_none()), "{e}");
        assert!(e.problems.iter().any(|p| p.key == "estimator.alpha"), "{e}");
    }

    #[test]
    fn overrides_print_as_toml() {
        let o = Override::new(
            "network.failures",
            Value::Array(vec![Value::Table(
                [
                    ("robot".to_owned(), Value::Integer(2)),
                    ("at".to_owned(), Value::Float(30.0)),
                ]
                .into_iter()
                .collect(),
            )]),
        );
        assert_eq!(
            o.to_string(),
            "network.failures = [{ at = 30.0, robot = 2 }]"
        );
        assert_eq!(
            Override::new("reference.v", "1 + t").to_string(),
            "reference.v = \"1 + t\""
        );
    }
}
