//! Reading a sweep file (docs/sweeps.md): its keys checked one by one, every
//! problem collected with its key and position, then the base validated with
//! `[set]` applied and each axis value validated once on it.

use super::seeds::{self, Distribution};
use super::{Axis, Definition, reasons};
use crate::scenario::expr::Expr;
use crate::scenario::overrides::{self, Override, OverrideError};
use crate::scenario::presets::{self, PRESETS};
use crate::scenario::{Problem, Scenario, ScenarioError};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::{Spanned, Table, Value};

/// The keys of a sweep file's top level.
const TOP: [&str; 6] = ["base", "seed", "replicates", "seed_key", "set", "axis"];
/// The keys of an `[[axis]]` table.
const AXIS: [&str; 4] = ["key", "values", "linspace", "random"];
/// How an axis gives its values: exactly one of these.
const GIVEN: [&str; 3] = ["values", "linspace", "random"];
/// The keys of a `random` table.
const RANDOM: [&str; 6] = ["dist", "count", "low", "high", "mean", "std"];

/// One step of a path into the file: a table's key (its value), an array's
/// element (from 0), or, last, a table's key itself (where it is written).
#[derive(Clone, Copy)]
enum Seg<'a> {
    Key(&'a str),
    Item(usize),
    Name(&'a str),
}

use Seg::{Item, Key, Name};

/// The key path of the element at 0-based `index` of the array `key`,
/// counted from 1 as the scenario format does.
fn item(key: &str, index: usize) -> String {
    format!("{key}[{}]", index + 1)
}

/// The base scenario, found.
struct Base {
    /// As the file gives it.
    written: String,
    /// Its text.
    text: String,
    /// How errors name it: its path, or `preset NAME`.
    source: String,
    /// Where its own files are read.
    dir: PathBuf,
}

/// An axis read from the file, with where its values were given.
struct Draft {
    axis: Axis,
    /// `values`, `linspace` or `random`.
    given: &'static str,
}

/// The file being checked.
struct File<'a> {
    text: &'a str,
    spans: Option<Spanned<DeTable<'a>>>,
    problems: Vec<Problem>,
}

/// Parses and checks a sweep file; its definition and where the base's own
/// files are read, or every problem.
pub(super) fn parse(text: &str, base_dir: &Path) -> Result<(Definition, PathBuf), Vec<Problem>> {
    let root: Table = match text.parse::<Table>() {
        Ok(root) => root,
        Err(e) => {
            let mut f = File {
                text,
                spans: None,
                problems: Vec::new(),
            };
            let location = e.span().map(|s| f.location(s.start));
            f.problems.push(Problem {
                key: String::new(),
                location,
                reason: e.message().to_owned(),
            });
            return Err(f.problems);
        }
    };
    let mut f = File {
        text,
        spans: DeTable::parse(text).ok(),
        problems: Vec::new(),
    };
    f.unknown(&root, &TOP, "", &[]);
    let base = f.base(&root, base_dir);
    let seed = f.integer(&root, "seed", 0, 0);
    let replicates = f.integer(&root, "replicates", 1, 1);
    let seed_key = f.seed_key(&root);
    let set = f.set(&root);
    let drafts = f.axes(&root, seed.unwrap_or(0));
    f.conflicts(&root, replicates, seed_key.as_ref(), set.as_ref());
    let count = f.run_count(&drafts, replicates);

    let (Some(base), Some(seed), Some(replicates), Some(seed_key), Some(set), Some(run_count)) =
        (base, seed, replicates, seed_key, set, count)
    else {
        return Err(f.finish());
    };
    let drafts: Vec<Draft> = drafts.into_iter().flatten().collect();
    if !f.problems.is_empty() {
        return Err(f.finish());
    }
    let definition = Definition {
        base: base.written.clone(),
        base_toml: base.text.clone(),
        set,
        axes: drafts.iter().map(|d| d.axis.clone()).collect(),
        replicates: replicates as usize,
        seed,
        seed_key,
        run_count,
    };
    f.validate(&base, &definition, &drafts);
    if f.problems.is_empty() {
        Ok((definition, base.dir))
    } else {
        Err(f.finish())
    }
}

/// `value`'s type, with its article.
fn a(value: &Value) -> String {
    let t = value.type_str();
    let article = if t.starts_with(['a', 'i']) { "an" } else { "a" };
    format!("{article} {t}")
}

/// Whether `key` is a dotted key: parts separated by dots, none empty.
fn is_key(key: &str) -> bool {
    !key.split('.').any(|p| p.trim().is_empty())
}

/// The problems of the base file itself, each with its file, line and column.
fn located(e: &ScenarioError) -> String {
    let each: Vec<String> = e
        .problems
        .iter()
        .map(|p| {
            let mut s = e.source.clone();
            if let Some((line, column)) = p.location {
                s.push_str(&format!(":{line}:{column}"));
            }
            if p.key.is_empty() {
                format!("{s}: {}", p.reason)
            } else {
                format!("{s}: `{}`: {}", p.key, p.reason)
            }
        })
        .collect();
    each.join("; ")
}

/// The key an override error names.
fn override_key(e: &OverrideError) -> Option<&str> {
    match e {
        OverrideError::Malformed(key)
        | OverrideError::NotATable { key, .. }
        | OverrideError::NoElement { key, .. } => Some(key),
        _ => None,
    }
}

/// A scenario problem's key as a dotted override key: `follower[2].gains[3]`
/// is `follower.2.gains.3`.
fn dotted(key: &str) -> String {
    key.replace('[', ".").replace(']', "")
}

impl File<'_> {
    /// 1-based line and column of a byte offset.
    fn location(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    }

    /// The span of the deepest part of `path` the file has: the value itself,
    /// else the table it is missing from (`0..0`, line 1 column 1, for the top
    /// level).
    fn span(&self, path: &[Seg]) -> Option<Range<usize>> {
        let root = self.spans.as_ref()?;
        let mut span = 0..0;
        let mut here: Option<&Spanned<DeValue>> = None;
        for seg in path {
            let next = match (here, seg) {
                (None, Key(k)) => root.get_ref().get(*k),
                (None, Item(_)) => None,
                (Some(v), Key(k)) => v.get_ref().get(*k),
                (Some(v), Item(i)) => v.get_ref().get(*i),
                (_, Name(k)) => {
                    let table = match here {
                        None => Some(root.get_ref()),
                        Some(v) => v.get_ref().as_table(),
                    };
                    if let Some((name, _)) = table.and_then(|t| t.get_key_value(*k)) {
                        span = name.span();
                    }
                    break;
                }
            };
            match next {
                Some(v) => {
                    span = v.span();
                    here = Some(v);
                }
                None => break,
            }
        }
        Some(span)
    }

    /// Records a problem at `key`, located at `path`.
    fn push(&mut self, key: impl Into<String>, path: &[Seg], reason: impl Into<String>) {
        let location = self.span(path).map(|s| self.location(s.start));
        self.problems.push(Problem {
            key: key.into(),
            location,
            reason: reason.into(),
        });
    }

    /// The problems, in file order (those without a position last).
    fn finish(mut self) -> Vec<Problem> {
        self.problems
            .sort_by_key(|p| (p.location.is_none(), p.location.unwrap_or((0, 0))));
        self.problems
    }

    /// Refuses the keys of `table` (at `prefix`, found at `path`) that are not
    /// in `known`.
    fn unknown(&mut self, table: &Table, known: &[&str], prefix: &str, path: &[Seg]) {
        let expected: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
        for k in table.keys().filter(|k| !known.contains(&k.as_str())) {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            let mut here = path.to_vec();
            here.push(Name(k));
            self.push(
                key,
                &here,
                format!("unknown key `{k}`, expected one of {}", expected.join(", ")),
            );
        }
    }

    /// `base`: a scenario file (relative to `base_dir`) or else a preset.
    fn base(&mut self, root: &Table, base_dir: &Path) -> Option<Base> {
        let path = [Key("base")];
        let written = match root.get("base") {
            None => {
                self.push(
                    "base",
                    &[],
                    "missing: this key is required (a preset name or a scenario file)",
                );
                return None;
            }
            Some(Value::String(s)) if s.trim().is_empty() => {
                self.push("base", &path, "must not be empty");
                return None;
            }
            Some(Value::String(s)) => s.clone(),
            Some(other) => {
                self.push(
                    "base",
                    &path,
                    format!(
                        "expected a string (a preset name or a scenario file), found {}",
                        a(other)
                    ),
                );
                return None;
            }
        };
        let file = base_dir.join(&written);
        if file.is_file() {
            return match std::fs::read_to_string(&file) {
                Ok(text) => Some(Base {
                    written,
                    text,
                    source: file.display().to_string(),
                    dir: file.parent().unwrap_or(Path::new("")).to_owned(),
                }),
                Err(e) => {
                    self.push(
                        "base",
                        &path,
                        format!("cannot read {}: {e}", file.display()),
                    );
                    None
                }
            };
        }
        match presets::find(&written) {
            Some(preset) => Some(Base {
                source: format!("preset {written}"),
                written,
                text: preset.toml.to_owned(),
                dir: base_dir.to_owned(),
            }),
            None => {
                let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
                self.push(
                    "base",
                    &path,
                    format!(
                        "{written:?} is neither a scenario file (there is no {}) nor a preset \
                         (presets: {})",
                        file.display(),
                        names.join(", ")
                    ),
                );
                None
            }
        }
    }

    /// An integer key of the top level, at least `min`, `default` when absent.
    fn integer(&mut self, root: &Table, key: &str, min: i64, default: u64) -> Option<u64> {
        match root.get(key) {
            None => Some(default),
            Some(Value::Integer(k)) if *k >= min => u64::try_from(*k).ok(),
            Some(Value::Integer(k)) => {
                self.push(
                    key,
                    &[Key(key)],
                    format!("must be at least {min}, found {k}"),
                );
                None
            }
            Some(other) => {
                self.push(
                    key,
                    &[Key(key)],
                    format!("expected a plain integer, found {}", a(other)),
                );
                None
            }
        }
    }

    /// `seed_key`: absent (`Some(None)`) or a dotted key.
    fn seed_key(&mut self, root: &Table) -> Option<Option<String>> {
        let path = [Key("seed_key")];
        match root.get("seed_key") {
            None => Some(None),
            Some(Value::String(k)) if is_key(k) => Some(Some(k.clone())),
            Some(Value::String(k)) => {
                self.push(
                    "seed_key",
                    &path,
                    format!("{k:?} is not a key (parts separated by dots, none empty)"),
                );
                None
            }
            Some(other) => {
                self.push(
                    "seed_key",
                    &path,
                    format!(
                        "expected a string (a dotted scenario key), found {}",
                        a(other)
                    ),
                );
                None
            }
        }
    }

    /// `[set]`, its nested tables flattened to dotted keys.
    fn set(&mut self, root: &Table) -> Option<BTreeMap<String, Value>> {
        fn flatten(prefix: &str, table: &Table, out: &mut BTreeMap<String, Value>) {
            for (k, v) in table {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match v {
                    Value::Table(t) => flatten(&key, t, out),
                    other => {
                        out.insert(key, other.clone());
                    }
                }
            }
        }
        let mut out = BTreeMap::new();
        match root.get("set") {
            None => {}
            Some(Value::Table(t)) => flatten("", t, &mut out),
            Some(other) => {
                self.push(
                    "set",
                    &[Key("set")],
                    format!("expected a table of scenario keys, found {}", a(other)),
                );
                return None;
            }
        }
        Some(out)
    }

    /// The `[[axis]]` tables; `None` for each that has a problem.
    fn axes(&mut self, root: &Table, seed: u64) -> Vec<Option<Draft>> {
        match root.get("axis") {
            None => Vec::new(),
            Some(Value::Array(items)) => items
                .iter()
                .enumerate()
                .map(|(i, v)| match v {
                    Value::Table(t) => self.axis(i, t, seed),
                    other => {
                        self.push(
                            item("axis", i),
                            &[Key("axis"), Item(i)],
                            format!("expected a table, found {}", a(other)),
                        );
                        None
                    }
                })
                .collect(),
            Some(other) => {
                self.push(
                    "axis",
                    &[Key("axis")],
                    format!(
                        "expected an array of tables (one `[[axis]]` per axis), found {}",
                        a(other)
                    ),
                );
                vec![None]
            }
        }
    }

    /// Axis `i` (from 0).
    fn axis(&mut self, i: usize, t: &Table, seed: u64) -> Option<Draft> {
        let name = item("axis", i);
        let at = |k: &'static str| [Key("axis"), Item(i), Key(k)];
        self.unknown(t, &AXIS, &name, &[Key("axis"), Item(i)]);
        let key = match t.get("key") {
            None => {
                self.push(
                    format!("{name}.key"),
                    &[Key("axis"), Item(i)],
                    "missing: this key is required (the scenario key the axis varies)",
                );
                None
            }
            Some(Value::String(k)) if is_key(k) => Some(k.clone()),
            Some(Value::String(k)) => {
                self.push(
                    format!("{name}.key"),
                    &at("key"),
                    format!("{k:?} is not a key (parts separated by dots, none empty)"),
                );
                None
            }
            Some(other) => {
                self.push(
                    format!("{name}.key"),
                    &at("key"),
                    format!(
                        "expected a string (a dotted scenario key), found {}",
                        a(other)
                    ),
                );
                None
            }
        };
        let given: Vec<&'static str> = GIVEN
            .iter()
            .copied()
            .filter(|g| t.contains_key(*g))
            .collect();
        let values = match given[..] {
            [] => {
                self.push(
                    name.clone(),
                    &[Key("axis"), Item(i)],
                    "missing: give its values with one of `values`, `linspace` or `random`",
                );
                None
            }
            [g] => match (g, &t[g]) {
                ("values", v) => self.values(&name, i, v),
                ("linspace", v) => self.linspace(&name, i, v),
                (_, v) => self.random(&name, i, v, seed),
            },
            [first, second, ..] => {
                self.push(
                    format!("{name}.{second}"),
                    &at(second),
                    format!(
                        "give one of `values`, `linspace` or `random`, not both `{first}` and \
                         `{second}`"
                    ),
                );
                None
            }
        };
        let (key, values) = (key?, values?);
        Some(Draft {
            axis: Axis { key, values },
            given: given[0],
        })
    }

    /// `values = [...]`: at least one.
    fn values(&mut self, name: &str, i: usize, v: &Value) -> Option<Vec<Value>> {
        let path = [Key("axis"), Item(i), Key("values")];
        match v {
            Value::Array(items) if items.is_empty() => {
                self.push(
                    format!("{name}.values"),
                    &path,
                    "no values: an axis needs at least one",
                );
                None
            }
            Value::Array(items) => Some(items.clone()),
            other => {
                self.push(
                    format!("{name}.values"),
                    &path,
                    format!("expected an array of values, found {}", a(other)),
                );
                None
            }
        }
    }

    /// A real number: a TOML number, or a string holding a constant
    /// expression (docs/scenario-format.md §2); finite.
    fn real(&mut self, key: String, path: &[Seg], v: &Value) -> Option<f64> {
        let x = match v {
            Value::Integer(k) => *k as f64,
            Value::Float(x) => *x,
            Value::String(s) => match Expr::parse(s, false) {
                Ok(e) => e.constant()?,
                Err(e) => {
                    self.push(key, path, format!("cannot read expression {s:?}: {e}"));
                    return None;
                }
            },
            other => {
                self.push(
                    key,
                    path,
                    format!("expected a number or an expression, found {}", a(other)),
                );
                return None;
            }
        };
        if x.is_finite() {
            Some(x)
        } else {
            self.push(key, path, format!("{x} is not a finite number"));
            None
        }
    }

    /// A count of values: a plain integer, at least 1.
    fn count(&mut self, key: String, path: &[Seg], v: Option<&Value>) -> Option<usize> {
        match v {
            None => {
                self.push(key, path, "missing: this key is required");
                None
            }
            Some(Value::Integer(k)) if *k >= 1 => usize::try_from(*k).ok(),
            Some(Value::Integer(k)) => {
                self.push(key, path, format!("count must be at least 1, found {k}"));
                None
            }
            Some(other) => {
                self.push(
                    key,
                    path,
                    format!("expected a plain integer, found {}", a(other)),
                );
                None
            }
        }
    }

    /// `linspace = [start, stop, count]`.
    fn linspace(&mut self, name: &str, i: usize, v: &Value) -> Option<Vec<Value>> {
        let key = format!("{name}.linspace");
        let path = [Key("axis"), Item(i), Key("linspace")];
        let items = match v {
            Value::Array(items) if items.len() == 3 => items,
            Value::Array(items) => {
                self.push(
                    key,
                    &path,
                    format!(
                        "expected [start, stop, count], found {} element(s)",
                        items.len()
                    ),
                );
                return None;
            }
            other => {
                self.push(
                    key,
                    &path,
                    format!("expected [start, stop, count], found {}", a(other)),
                );
                return None;
            }
        };
        let part = |k: usize| {
            (
                item(&key, k),
                [Key("axis"), Item(i), Key("linspace"), Item(k)],
            )
        };
        let (k0, p0) = part(0);
        let (k1, p1) = part(1);
        let (k2, p2) = part(2);
        let start = self.real(k0, &p0, &items[0]);
        let stop = self.real(k1, &p1, &items[1]);
        let count = self.count(k2, &p2, Some(&items[2]));
        Some(
            seeds::linspace(start?, stop?, count?)
                .into_iter()
                .map(Value::Float)
                .collect(),
        )
    }

    /// `random = { dist = …, count = …, … }`, drawn from the sweep seed.
    fn random(&mut self, name: &str, i: usize, v: &Value, seed: u64) -> Option<Vec<Value>> {
        let key = format!("{name}.random");
        let path = [Key("axis"), Item(i), Key("random")];
        let Value::Table(t) = v else {
            self.push(
                key,
                &path,
                format!(
                    "expected a table such as {{ dist = \"uniform\", low = 0, high = 1, count = 10 }}, \
                     found {}",
                    a(v)
                ),
            );
            return None;
        };
        self.unknown(t, &RANDOM, &key, &path);
        let at = |k: &'static str| [Key("axis"), Item(i), Key("random"), Key(k)];
        let count = self.count(format!("{key}.count"), &at("count"), t.get("count"));
        let dist = match t.get("dist") {
            Some(Value::String(d)) if d == "uniform" || d == "normal" => Some(d.as_str()),
            Some(Value::String(d)) => {
                self.push(
                    format!("{key}.dist"),
                    &at("dist"),
                    format!("unknown distribution `{d}`, expected one of `uniform`, `normal`"),
                );
                None
            }
            Some(other) => {
                self.push(
                    format!("{key}.dist"),
                    &at("dist"),
                    format!(
                        "expected a string (`uniform` or `normal`), found {}",
                        a(other)
                    ),
                );
                None
            }
            None => {
                self.push(
                    format!("{key}.dist"),
                    &path,
                    "missing: this key is required (`uniform` or `normal`)",
                );
                None
            }
        };
        let dist = dist?;
        let (own, other, other_dist): ([&'static str; 2], [&str; 2], &str) = if dist == "uniform" {
            (["low", "high"], ["mean", "std"], "normal")
        } else {
            (["mean", "std"], ["low", "high"], "uniform")
        };
        for k in other.iter().filter(|k| t.contains_key(**k)) {
            self.push(
                format!("{key}.{k}"),
                &[Key("axis"), Item(i), Key("random"), Name(k)],
                format!("`{k}` is a key of dist = \"{other_dist}\", not of dist = \"{dist}\""),
            );
        }
        let [a_key, b_key] = own;
        let mut param = |k: &'static str| match t.get(k) {
            Some(v) => self.real(format!("{key}.{k}"), &at(k), v),
            None => {
                self.push(
                    format!("{key}.{k}"),
                    &path,
                    format!("missing: dist = \"{dist}\" needs `{k}`"),
                );
                None
            }
        };
        let (x, y) = (param(a_key), param(b_key));
        let (x, y) = (x?, y?);
        let distribution = if dist == "uniform" {
            if x > y {
                self.push(
                    format!("{key}.high"),
                    &at("high"),
                    format!("must not be below low = {x}, found {y}"),
                );
                return None;
            }
            Distribution::Uniform { low: x, high: y }
        } else {
            if y < 0.0 {
                self.push(
                    format!("{key}.std"),
                    &at("std"),
                    format!("must not be negative, found {y}"),
                );
                return None;
            }
            Distribution::Normal { mean: x, std: y }
        };
        let count = count?;
        Some(
            seeds::draw(seed, i, distribution, count)
                .into_iter()
                .map(Value::Float)
                .collect(),
        )
    }

    /// Duplicate axis keys; `seed_key` also set by `[set]` or an axis;
    /// replicates without `seed_key`.
    fn conflicts(
        &mut self,
        root: &Table,
        replicates: Option<u64>,
        seed_key: Option<&Option<String>>,
        set: Option<&BTreeMap<String, Value>>,
    ) {
        // The axes' keys, whether or not their values are valid.
        let keys: Vec<Option<&str>> = match root.get("axis") {
            Some(Value::Array(items)) => items
                .iter()
                .map(|axis| {
                    axis.get("key")
                        .and_then(Value::as_str)
                        .filter(|k| is_key(k))
                })
                .collect(),
            _ => Vec::new(),
        };
        for (j, key) in keys.iter().enumerate() {
            let Some(key) = key else { continue };
            if let Some(i) = keys[..j].iter().position(|e| e == &Some(*key)) {
                self.push(
                    format!("{}.key", item("axis", j)),
                    &[Key("axis"), Item(j), Key("key")],
                    format!(
                        "`{key}` is already the key of {}: give each key one axis",
                        item("axis", i)
                    ),
                );
            }
        }
        match seed_key {
            Some(Some(k)) => {
                if let Some(i) = keys.iter().position(|e| e == &Some(k.as_str())) {
                    self.push(
                        "seed_key",
                        &[Key("seed_key")],
                        format!(
                            "`{k}` is also the key of {}: the sweep writes each run's seed there",
                            item("axis", i)
                        ),
                    );
                }
                if set.is_some_and(|s| s.contains_key(k)) {
                    self.push(
                        "seed_key",
                        &[Key("seed_key")],
                        format!(
                            "`{k}` is also given by [set]: the sweep writes each run's seed there"
                        ),
                    );
                }
            }
            Some(None) => {
                if let Some(k) = replicates.filter(|&k| k > 1) {
                    self.push(
                        "replicates",
                        &[Key("replicates")],
                        format!(
                            "replicates = {k} needs `seed_key`, the scenario key each run's seed \
                             is written to (such as \"network.seed\"): without it the replicates \
                             of a grid point would be the same run"
                        ),
                    );
                }
            }
            None => {}
        }
    }

    /// The number of runs, if it can be counted.
    fn run_count(&mut self, drafts: &[Option<Draft>], replicates: Option<u64>) -> Option<usize> {
        let lengths: Option<Vec<usize>> = drafts
            .iter()
            .map(|d| d.as_ref().map(|d| d.axis.values.len()))
            .collect();
        let (replicates, lengths) = (replicates?, lengths?);
        let n = lengths
            .iter()
            .try_fold(usize::try_from(replicates).ok()?, |n, &len| {
                n.checked_mul(len)
            });
        if n.is_none() {
            self.push(
                "axis",
                &[Key("axis")],
                "the product of the axes' lengths and `replicates` is too large to count",
            );
        }
        n
    }

    /// The base, with `[set]`, with the seed, and with each axis value,
    /// validated as scenarios.
    fn validate(&mut self, base: &Base, d: &Definition, drafts: &[Draft]) {
        let check = |text: &str| Scenario::from_toml_in(text, &base.source, "sweep", &base.dir);
        if let Err(e) = check(&base.text) {
            self.push(
                "base",
                &[Key("base")],
                format!("the base scenario is invalid: {}", located(&e)),
            );
            return;
        }
        let set: Vec<Override> = d
            .set
            .iter()
            .map(|(k, v)| Override::new(k, v.clone()))
            .collect();
        let with_set = match overrides::apply(&base.text, &set) {
            Ok(text) => text,
            Err(e) => {
                let key = override_key(&e).unwrap_or("").to_owned();
                self.push_set(d, &key, format!("cannot apply it: {e}"));
                return;
            }
        };
        if let Err(e) = check(&with_set) {
            for p in &e.problems {
                let reason = if p.key.is_empty() {
                    p.reason.clone()
                } else {
                    format!("`{}`: {}", p.key, p.reason)
                };
                self.push_set(
                    d,
                    &dotted(&p.key),
                    format!("the base with [set] applied is invalid: {reason}"),
                );
            }
            return;
        }
        let prepared = match &d.seed_key {
            None => with_set,
            Some(key) => {
                let seed = Override::new(key, super::seed_value(seeds::run_seed(d.seed, 0)));
                let text = overrides::apply(&with_set, std::slice::from_ref(&seed));
                match text
                    .map_err(|e| e.to_string())
                    .and_then(|text| check(&text).map(|_| text).map_err(|e| reasons(&e)))
                {
                    Ok(text) => text,
                    Err(reason) => {
                        self.push(
                            "seed_key",
                            &[Key("seed_key")],
                            format!("the base refuses a seed there ({seed}): {reason}"),
                        );
                        return;
                    }
                }
            }
        };
        for (i, draft) in drafts.iter().enumerate() {
            self.validate_axis(i, draft, &prepared, &check);
        }
    }

    /// A problem of `[set]`, at the entry `key` (a dotted scenario key) falls
    /// under, else at `[set]` itself.
    fn push_set(&mut self, d: &Definition, key: &str, reason: String) {
        let entry = d
            .set
            .keys()
            .filter(|k| {
                key == k.as_str()
                    || key.starts_with(&format!("{k}."))
                    || k.starts_with(&format!("{key}."))
            })
            .max_by_key(|k| k.len());
        match entry {
            Some(k) if !key.is_empty() => {
                let mut path = vec![Key("set")];
                path.extend(k.split('.').map(Key));
                self.push(format!("set.{k}"), &path, reason);
            }
            _ => self.push("set", &[Key("set")], reason),
        }
    }

    /// Each value of axis `i` applied to `prepared` and validated; an axis
    /// whose values all fail alike is one problem.
    fn validate_axis(
        &mut self,
        i: usize,
        draft: &Draft,
        prepared: &str,
        check: &dyn Fn(&str) -> Result<Scenario, ScenarioError>,
    ) {
        let axis = &draft.axis;
        let failures: Vec<(usize, Override, String)> = axis
            .values
            .iter()
            .enumerate()
            .filter_map(|(j, value)| {
                let o = Override::new(&axis.key, value.clone());
                let result = overrides::apply(prepared, std::slice::from_ref(&o))
                    .map_err(|e| e.to_string())
                    .and_then(|text| check(&text).map(|_| ()).map_err(|e| reasons(&e)));
                result.err().map(|reason| (j, o, reason))
            })
            .collect();
        let name = item("axis", i);
        let n = axis.values.len();
        if n > 1 && failures.len() == n && failures.iter().all(|f| f.2 == failures[0].2) {
            self.push(
                format!("{name}.key"),
                &[Key("axis"), Item(i), Key("key")],
                format!(
                    "the base refuses every one of its {n} values: {}",
                    failures[0].2
                ),
            );
            return;
        }
        for (j, o, reason) in failures {
            if draft.given == "values" {
                self.push(
                    item(&format!("{name}.values"), j),
                    &[Key("axis"), Item(i), Key("values"), Item(j)],
                    format!("{o}: {reason}"),
                );
            } else {
                self.push(
                    format!("{name}.{}", draft.given),
                    &[Key("axis"), Item(i), Key(draft.given)],
                    format!("value {} of {n}, {o}: {reason}", j + 1),
                );
            }
        }
    }
}
