//! Parameter sweeps (docs/sweeps.md): one base scenario run over the product
//! of a few keys' values, each grid point `K` times with its own seed.
//!
//! A sweep file names its base (a preset or a scenario file), the overrides
//! every run gets (`[set]`) and its axes (`[[axis]]`: a key and its values,
//! given, evenly spaced or drawn from the sweep's seed). [`Sweep::parse`]
//! checks all of it at once, every value of every axis applied to the base and
//! validated as a scenario, and keeps the base's text, so that a sweep runs
//! the same anywhere.
//!
//! - [`Sweep::runs`]: the runs in their fixed order (the first axis varying
//!   slowest, then the replicates), each with its seed ([`seeds::run_seed`]);
//! - [`run`], [`run_all`]: runs them, one thread each, on `jobs` threads; a run
//!   that diverges or is invalid is a failed row, never a panic, and the rows
//!   are the same bits whatever the machine and `jobs`;
//! - [`shard`]: the `i`-th of `n` round-robin slices of the runs, for several
//!   machines;
//! - [`write_results`], [`read_results`], [`pending`], [`merge`]:
//!   `results.csv` and `results.json`, resuming an interrupted sweep and
//!   merging shards.
//!
//! ```
//! use formation::sweep::{self, Sweep};
//! use std::path::Path;
//! let text = r#"
//!     base = "paper-formation"
//!     [set]
//!     duration = 0.5
//!     [[axis]]
//!     key = "estimator.alpha"
//!     linspace = [10.0, 20.0, 2]
//! "#;
//! let sweep = Sweep::parse(text, "alpha.toml", Path::new("")).unwrap();
//! let runs = sweep.runs();
//! assert_eq!(runs.len(), 2);
//! let rows = sweep::run_all(&sweep, &runs, 2, |_| {});
//! assert!(rows.iter().all(|r| r.outcome.is_ok()));
//! ```

mod execute;
mod file;
mod results;
pub mod seeds;
mod shard;

pub use execute::{Metrics, RunResult, run, run_all};
pub use results::{
    METRIC_COLUMNS, ResultsError, cell, header, is_complete, merge, missing, pending, ranges,
    read_definition, read_results, results_csv, write_results,
};
pub use shard::{ShardError, parse_shard, shard};

use crate::scenario::Problem;
use crate::scenario::overrides::{self, Override, OverrideError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use toml::Value;

/// One axis of the grid: a scenario key and the values it takes, expanded
/// (`linspace` and `random` axes hold the numbers they gave).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The dotted scenario key, such as `estimator.alpha` or
    /// `follower.2.gains` (followers counted from 1).
    pub key: String,
    /// Its values, in order.
    #[serde(serialize_with = "canonical_values")]
    pub values: Vec<Value>,
}

/// What determines a sweep's runs and their scenarios: what `results.json`
/// holds. Two folders of results belong to the same sweep exactly when their
/// definitions are equal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    /// The base as the sweep file gives it: a preset name or a path.
    pub base: String,
    /// The base scenario's text (the preset's or the file's).
    pub base_toml: String,
    /// The overrides of every run, by dotted key (nested tables flattened).
    #[serde(serialize_with = "canonical_set")]
    pub set: BTreeMap<String, Value>,
    /// The axes, in the file's order.
    pub axes: Vec<Axis>,
    /// Runs per grid point, ≥ 1.
    pub replicates: usize,
    /// The sweep seed.
    pub seed: u64,
    /// The key each run's seed is written to, if any.
    pub seed_key: Option<String>,
    /// The number of runs: the product of the axes' lengths times `replicates`.
    #[serde(rename = "runs")]
    pub run_count: usize,
}

/// One run of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Its place in the sweep's order, from 0.
    pub index: usize,
    /// One value per axis, in the axes' order.
    pub values: Vec<Value>,
    /// Which replicate of its grid point, from 0.
    pub replicate: usize,
    /// Its seed ([`seeds::run_seed`]), written to `seed_key`; `None` without
    /// a `seed_key`.
    pub seed: Option<u64>,
}

impl Definition {
    /// Every run, in order: the product of the axes with the first axis
    /// varying slowest, and for each grid point its replicates `0…K−1`.
    /// `index = ((j₁·n₂ + j₂)·n₃ + …)·K + r` for value `j_a` (from 0) of axis
    /// `a` of `n_a` values and replicate `r`.
    pub fn runs(&self) -> Vec<Run> {
        (0..self.run_count).filter_map(|i| self.run(i)).collect()
    }

    /// Run `index`, if there is one.
    pub fn run(&self, index: usize) -> Option<Run> {
        if index >= self.run_count {
            return None;
        }
        let replicates = self.replicates.max(1);
        let replicate = index % replicates;
        let mut point = index / replicates;
        let mut values = vec![Value::Boolean(false); self.axes.len()];
        for (slot, axis) in values.iter_mut().zip(&self.axes).rev() {
            let n = axis.values.len();
            *slot = axis.values.get(point % n)?.clone();
            point /= n;
        }
        Some(Run {
            index,
            values,
            replicate,
            seed: self
                .seed_key
                .as_ref()
                .map(|_| seeds::run_seed(self.seed, index)),
        })
    }

    /// The overrides that make run `run`'s scenario from the base, in the
    /// order they are applied: `[set]`, each axis's value, then the seed.
    pub fn overrides(&self, run: &Run) -> Vec<Override> {
        let mut all: Vec<Override> = self
            .set
            .iter()
            .map(|(k, v)| Override::new(k, v.clone()))
            .collect();
        all.extend(
            self.axes
                .iter()
                .zip(&run.values)
                .map(|(axis, value)| Override::new(&axis.key, value.clone())),
        );
        if let (Some(key), Some(seed)) = (&self.seed_key, run.seed) {
            all.push(Override::new(key, seed_value(seed)));
        }
        all
    }

    /// Run `run`'s scenario text: the base with `[set]`, the axes' values and
    /// the seed applied (docs/sweeps.md).
    pub fn scenario_text(&self, run: &Run) -> Result<String, OverrideError> {
        overrides::apply(&self.base_toml, &self.overrides(run))
    }
}

impl AsRef<Definition> for Definition {
    fn as_ref(&self) -> &Definition {
        self
    }
}

/// The problems of a scenario validated from generated text, on one line:
/// each problem's key and reason (its line and column would point into that
/// text).
fn reasons(e: &crate::scenario::ScenarioError) -> String {
    let each: Vec<String> = e
        .problems
        .iter()
        .map(|p| {
            if p.key.is_empty() {
                p.reason.clone()
            } else {
                format!("`{}`: {}", p.key, p.reason)
            }
        })
        .collect();
    each.join("; ")
}

/// A seed as a TOML integer (seeds are below 2⁶³, so they fit).
fn seed_value(seed: u64) -> Value {
    Value::Integer(i64::try_from(seed).unwrap_or(i64::MAX))
}

/// A checked sweep: its [`Definition`], where it came from, and where its
/// base scenario's own files (the CSV tables of `[swarm]`) are read.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    definition: Definition,
    source: String,
    scenario_dir: PathBuf,
}

impl AsRef<Definition> for Sweep {
    fn as_ref(&self) -> &Definition {
        &self.definition
    }
}

impl Sweep {
    /// Parses and checks a sweep file's `text`: every problem at once, each
    /// with its key and position (docs/sweeps.md). `source` names the file in
    /// errors; `base_dir` is its folder, against which a base path is read.
    pub fn parse(text: &str, source: &str, base_dir: &Path) -> Result<Sweep, SweepError> {
        match file::parse(text, base_dir) {
            Ok((definition, scenario_dir)) => Ok(Sweep {
                definition,
                source: source.to_owned(),
                scenario_dir,
            }),
            Err(problems) => Err(SweepError {
                source: source.to_owned(),
                problems,
            }),
        }
    }

    /// Reads and checks a sweep file; a base path is read relative to its
    /// folder.
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SweepError {
            source: source.clone(),
            problems: vec![Problem {
                key: String::new(),
                location: None,
                reason: format!("cannot read the file: {e}"),
            }],
        })?;
        Self::parse(&text, &source, path.parent().unwrap_or(Path::new("")))
    }

    /// The sweep of a `definition` (such as a merge's), unchecked, named
    /// `source`; the base's own files, if it reads any, are read relative to
    /// `scenario_dir`.
    pub fn from_definition(definition: Definition, source: &str, scenario_dir: &Path) -> Sweep {
        Sweep {
            definition,
            source: source.to_owned(),
            scenario_dir: scenario_dir.to_owned(),
        }
    }

    /// What `results.json` records.
    pub fn definition(&self) -> &Definition {
        &self.definition
    }

    /// The sweep file's name, as given to [`parse`](Self::parse).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Where the base scenario's own files are read.
    pub fn scenario_dir(&self) -> &Path {
        &self.scenario_dir
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.definition.axes
    }

    /// The number of runs.
    pub fn run_count(&self) -> usize {
        self.definition.run_count
    }

    /// Every run, in order ([`Definition::runs`]).
    pub fn runs(&self) -> Vec<Run> {
        self.definition.runs()
    }

    /// Run `index`, if there is one.
    pub fn run(&self, index: usize) -> Option<Run> {
        self.definition.run(index)
    }

    /// Run `run`'s scenario text ([`Definition::scenario_text`]).
    pub fn scenario_text(&self, run: &Run) -> Result<String, OverrideError> {
        self.definition.scenario_text(run)
    }
}

/// A sweep file that cannot be used, with every problem found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepError {
    /// The sweep file.
    pub source: String,
    /// The problems, in file order where possible; `key` is a path such as
    /// `axis[2].values[3]` (axes and array elements counted from 1).
    pub problems: Vec<Problem>,
}

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        crate::scenario::write_problems(f, "sweep", &self.source, &self.problems)
    }
}

impl std::error::Error for SweepError {}

/// A TOML value serialized with its tables' keys sorted, so that
/// `results.json` is the same bytes whichever order the `toml` crate keeps
/// tables in.
struct Canonical<'a>(&'a Value);

impl Serialize for Canonical<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{SerializeMap, SerializeSeq};
        match self.0 {
            Value::Array(items) => {
                let mut seq = s.serialize_seq(Some(items.len()))?;
                for item in items {
                    seq.serialize_element(&Canonical(item))?;
                }
                seq.end()
            }
            Value::Table(table) => {
                let mut entries: Vec<(&String, &Value)> = table.iter().collect();
                entries.sort_by(|a, b| a.0.cmp(b.0));
                let mut map = s.serialize_map(Some(entries.len()))?;
                for (k, v) in entries {
                    map.serialize_entry(k, &Canonical(v))?;
                }
                map.end()
            }
            other => other.serialize(s),
        }
    }
}

fn canonical_values<S: serde::Serializer>(values: &[Value], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(values.iter().map(Canonical))
}

fn canonical_set<S: serde::Serializer>(
    set: &BTreeMap<String, Value>,
    s: S,
) -> Result<S::Ok, S::Error> {
    s.collect_map(set.iter().map(|(k, v)| (k, Canonical(v))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn definition(axes: &[(&str, &[f64])], replicates: usize, seed_key: bool) -> Definition {
        let axes: Vec<Axis> = axes
            .iter()
            .map(|(key, values)| Axis {
                key: (*key).to_owned(),
                values: values.iter().map(|&x| Value::Float(x)).collect(),
            })
            .collect();
        let points: usize = axes.iter().map(|a| a.values.len()).product();
        Definition {
            base: "paper-formation".into(),
            base_toml: String::new(),
            set: BTreeMap::new(),
            axes,
            replicates,
            seed: 7,
            seed_key: seed_key.then(|| "network.seed".to_owned()),
            run_count: points * replicates,
        }
    }

    #[test]
    fn the_first_axis_varies_slowest_then_the_replicates() {
        let d = definition(&[("a", &[1.0, 2.0]), ("b", &[10.0, 20.0, 30.0])], 2, true);
        let runs = d.runs();
        assert_eq!(runs.len(), 12);
        let got: Vec<(usize, f64, f64, usize)> = runs
            .iter()
            .map(|r| {
                let f = |k: usize| r.values[k].as_float().unwrap();
                (r.index, f(0), f(1), r.replicate)
            })
            .collect();
        assert_eq!(
            got,
            [
                (0, 1.0, 10.0, 0),
                (1, 1.0, 10.0, 1),
                (2, 1.0, 20.0, 0),
                (3, 1.0, 20.0, 1),
                (4, 1.0, 30.0, 0),
                (5, 1.0, 30.0, 1),
                (6, 2.0, 10.0, 0),
                (7, 2.0, 10.0, 1),
                (8, 2.0, 20.0, 0),
                (9, 2.0, 20.0, 1),
                (10, 2.0, 30.0, 0),
                (11, 2.0, 30.0, 1),
            ]
        );
        assert_eq!(runs[3].seed, Some(seeds::run_seed(7, 3)));
        assert_eq!(d.run(12), None);
    }

    #[test]
    fn without_axes_there_is_one_point_and_without_seed_key_no_seed() {
        let d = definition(&[], 3, false);
        let runs = d.runs();
        assert_eq!(runs.len(), 3);
        assert!(runs.iter().all(|r| r.values.is_empty() && r.seed.is_none()));
        assert_eq!(
            runs.iter().map(|r| r.replicate).collect::<Vec<_>>(),
            [0, 1, 2]
        );
    }

    #[test]
    fn overrides_come_in_order_set_axes_seed() {
        let mut d = definition(&[("estimator.alpha", &[5.0])], 1, true);
        d.set.insert("duration".into(), Value::Float(1.0));
        let run = d.run(0).unwrap();
        let o: Vec<String> = d.overrides(&run).iter().map(|o| o.to_string()).collect();
        assert_eq!(
            o,
            [
                "duration = 1.0".to_owned(),
                "estimator.alpha = 5.0".to_owned(),
                format!("network.seed = {}", seeds::run_seed(7, 0)),
            ]
        );
    }
}
