//! Overrides of a scenario's keys by dotted paths: `duration`, `estimator.alpha`, `follower.2.gains`,
//! `network.failures` — a number after an array's key picks its element,
//! counted from 1 as followers are. The overridden text is validated like any
//! file, so a key the format does not know is an error naming it.

use std::fmt;
use toml::{Table, Value};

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

/// `text` with every override applied in order, as TOML text. Tables on the
/// way are created when missing (`network.loss` adds a `[network]` table);
/// an element of an array must exist.
pub fn apply(text: &str, overrides: &[Override]) -> Result<String, OverrideError> {
    let mut root: Table = text
        .parse()
        .map_err(|e: toml::de::Error| OverrideError::Syntax(e.message().to_owned()))?;
    for o in overrides {
        set(&mut root, o)?;
    }
    Ok(root.to_string())
}

/// Sets one override in `root`.
fn set(root: &mut Table, o: &Override) -> Result<(), OverrideError> {
    let parts: Vec<&str> = o.key.split('.').collect();
    if parts.iter().any(|p| p.trim().is_empty()) {
        return Err(OverrideError::Malformed(o.key.clone()));
    }
    let (last, path) = parts
        .split_last()
        .ok_or(OverrideError::Malformed(o.key.clone()))?;
    let mut table = root;
    let mut k = 0;
    while k < path.len() {
        let within = parts[..=k].join(".");
        let entry = table
            .entry(path[k].to_owned())
            .or_insert_with(|| Value::Table(Table::new()));
        table = match entry {
            Value::Table(t) => t,
            Value::Array(items) if k + 1 < parts.len() => {
                let number = parts[k + 1];
                let index: usize = number.parse().map_err(|_| OverrideError::NotATable {
                    key: o.key.clone(),
                    within: within.clone(),
                })?;
                let len = items.len();
                let element = index
                    .checked_sub(1)
                    .and_then(|i| items.get_mut(i))
                    .ok_or_else(|| OverrideError::NoElement {
                        key: o.key.clone(),
                        array: within.clone(),
                        len,
                        index,
                    })?;
                if k + 1 == path.len() {
                    *element = o.value.clone();
                    return Ok(());
                }
                k += 1;
                match element {
                    Value::Table(t) => t,
                    _ => {
                        return Err(OverrideError::NotATable {
                            key: o.key.clone(),
                            within: parts[..=k].join("."),
                        });
                    }
                }
            }
            _ => {
                return Err(OverrideError::NotATable {
                    key: o.key.clone(),
                    within,
                });
            }
        };
        k += 1;
    }
    table.insert((*last).to_owned(), o.value.clone());
    Ok(())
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
