//! A sweep's results folder (docs/sweeps.md, "Results"): `results.csv`, one
//! row per run, and `results.json`, the sweep's [`Definition`]; reading them
//! back to resume a sweep or to merge its shards.

use super::execute::{Metrics, RunResult};
use super::{Definition, Run, Sweep};
use crate::io::output::write_file;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use toml::Value;

/// The metric columns of `results.csv`, after `seed` (docs/sweeps.md): the
/// fields of [`Metrics`] in order.
pub const METRIC_COLUMNS: [&str; 10] = [
    "final_E",
    "max_E",
    "iae_E",
    "final_position_rms",
    "convergence_time",
    "min_separation",
    "final_estimation_position_error",
    "final_estimation_heading_error",
    "final_estimation_speed_error",
    "final_leader_position_error",
];

/// The results table's name in a results folder.
const CSV: &str = "results.csv";
/// The definition's name in a results folder.
const JSON: &str = "results.json";

/// A results folder that cannot be written, read, resumed or merged.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ResultsError {
    /// A file that cannot be read or written, or is not what it should be.
    #[error("{}: {reason}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A `results.csv` header that is not the sweep's.
    #[error(
        "{}: column {column} is {found}, but the sweep's column {column} is {expected}: \
         this table is not this sweep's",
        path.display()
    )]
    Header {
        /// The file.
        path: PathBuf,
        /// The first column that differs, from 1.
        column: usize,
        /// Its name in the file, in backticks (`missing` past its end).
        found: String,
        /// The sweep's, in backticks (`nothing` past its end).
        expected: String,
    },
    /// A row that cannot be read, or is not the sweep's run of its index.
    #[error("{}:{line}: {}", path.display(), in_column(column, reason))]
    Row {
        /// The file.
        path: PathBuf,
        /// The row's line in the file, from 1.
        line: u64,
        /// The column (empty for a row of the wrong length).
        column: String,
        /// Why.
        reason: String,
    },
    /// A results folder of another sweep.
    #[error(
        "{}: written by another sweep than {other}: their {field} differ",
        path.display()
    )]
    Differs {
        /// The `results.json` (of the folder) that differs.
        path: PathBuf,
        /// What it was compared with.
        other: String,
        /// What differs first, such as `axes` or `base scenario text`.
        field: String,
    },
    /// A run in two folders.
    #[error("run {index} is in both {} and {}", first.display(), second.display())]
    Duplicate {
        /// Its index.
        index: usize,
        /// The folder where it was found first.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// [`merge`] with no folders.
    #[error("there is nothing to merge: no folders were given")]
    NoFolders,
}

/// `` `column`: reason ``, or the reason alone for a whole row.
fn in_column(column: &str, reason: &str) -> String {
    if column.is_empty() {
        reason.to_owned()
    } else {
        format!("`{column}`: {reason}")
    }
}

fn file_error(path: &Path, reason: impl std::fmt::Display) -> ResultsError {
    ResultsError::File {
        path: path.to_owned(),
        reason: reason.to_string(),
    }
}

/// `results.csv`'s header for `definition`: `index`, one column per axis
/// (its key), `replicate`, `seed`, the [`METRIC_COLUMNS`], `status`, `error`.
pub fn header(definition: &Definition) -> Vec<String> {
    let mut h = vec!["index".to_owned()];
    h.extend(definition.axes.iter().map(|a| a.key.clone()));
    h.extend(["replicate".to_owned(), "seed".to_owned()]);
    h.extend(METRIC_COLUMNS.iter().map(|c| c.to_string()));
    h.extend(["status".to_owned(), "error".to_owned()]);
    h
}

/// A float as the crate writes them: the shortest text that reads back to the
/// same bits (`ryu`).
fn float(x: f64) -> String {
    ryu::Buffer::new().format(x).to_owned()
}

/// A table key as TOML writes it: bare when it can be.
fn toml_key(k: &str) -> String {
    let bare = !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        k.to_owned()
    } else {
        Value::String(k.to_owned()).to_string()
    }
}

/// An axis value as `results.csv` writes it: a float by `ryu`, an integer or
/// a boolean as TOML writes it, a string as its text, an array or a table
/// inline in TOML (tables' keys sorted, floats by `ryu`).
pub fn cell(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        other => inline(other),
    }
}

/// `value` inline in TOML, floats by `ryu`, tables' keys sorted.
fn inline(value: &Value) -> String {
    match value {
        Value::Float(x) if x.is_nan() => "nan".to_owned(),
        Value::Float(x) if x.is_infinite() => if *x > 0.0 { "inf" } else { "-inf" }.to_owned(),
        Value::Float(x) => float(*x),
        Value::Array(items) => {
            let items: Vec<String> = items.iter().map(inline).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Table(t) => {
            let mut entries: Vec<(&String, &Value)> = t.iter().collect();
            entries.sort_by(|a, b| a.0.cmp(b.0));
            let fields: Vec<String> = entries
                .iter()
                .map(|(k, v)| format!("{} = {}", toml_key(k), inline(v)))
                .collect();
            format!("{{ {} }}", fields.join(", "))
        }
        other => other.to_string(),
    }
}

/// The cells of `row`, in [`header`]'s order.
fn row_cells(row: &RunResult) -> Vec<String> {
    let mut cells = vec![row.index.to_string()];
    cells.extend(row.values.iter().map(cell));
    cells.push(row.replicate.to_string());
    cells.push(row.seed.map(|s| s.to_string()).unwrap_or_default());
    let (metrics, status, error) = match &row.outcome {
        Ok(m) => (m.cells(), "ok", ""),
        Err(e) => ([None; 10], "failed", e.as_str()),
    };
    cells.extend(metrics.iter().map(|m| m.map(float).unwrap_or_default()));
    cells.push(status.to_owned());
    cells.push(error.to_owned());
    cells
}

/// The text of `results.csv` for `rows` of `sweep` (a [`Sweep`] or its
/// [`Definition`]): the header, then the rows in index order.
pub fn results_csv(sweep: &impl AsRef<Definition>, rows: &[RunResult]) -> String {
    let definition = sweep.as_ref();
    let mut sorted: Vec<&RunResult> = rows.iter().collect();
    sorted.sort_by_key(|r| r.index);
    let mut csv = csv::Writer::from_writer(Vec::new());
    // Writing to memory cannot fail.
    let _ = csv.write_record(header(definition));
    for row in sorted {
        let _ = csv.write_record(row_cells(row));
    }
    let bytes = csv.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// Writes `dir/results.json` (the definition, pretty-printed) and then
/// `dir/results.csv` ([`results_csv`]), each whole or not at all (under a
/// temporary name, then renamed), creating `dir` if needed. Returns their
/// paths, the table's first.
pub fn write_results(
    dir: &Path,
    sweep: &impl AsRef<Definition>,
    rows: &[RunResult],
) -> Result<[PathBuf; 2], ResultsError> {
    let definition = sweep.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
    let mut json = serde_json::to_string_pretty(definition).map_err(|e| file_error(dir, e))?;
    json.push('\n');
    let json =
        write_file(dir, JSON, json.as_bytes()).map_err(|e| file_error(&dir.join(JSON), e))?;
    let csv = write_file(dir, CSV, results_csv(definition, rows).as_bytes())
        .map_err(|e| file_error(&dir.join(CSV), e))?;
    Ok([csv, json])
}

/// Reads a `results.json`.
pub fn read_definition(path: &Path) -> Result<Definition, ResultsError> {
    let text = std::fs::read_to_string(path).map_err(|e| file_error(path, e))?;
    serde_json::from_str(&text)
        .map_err(|e| file_error(path, format!("not a sweep's results.json: {e}")))
}

/// Reads a `results.csv` of `sweep` (a [`Sweep`] or its [`Definition`]),
/// refusing a header that is not the sweep's (naming the first column that
/// differs) and a row that is not the sweep's run of its index (its values,
/// replicate and seed) or that repeats an index. The rows, in index order.
pub fn read_results(
    path: &Path,
    sweep: &impl AsRef<Definition>,
) -> Result<Vec<RunResult>, ResultsError> {
    let definition = sweep.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| file_error(path, e))?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let expected = header(definition);
    let mut records = reader.records();
    let found: Vec<String> = match records.next() {
        Some(Ok(r)) => r.iter().map(str::to_owned).collect(),
        Some(Err(e)) => return Err(file_error(path, e)),
        None => Vec::new(),
    };
    let quoted = |c: Option<&String>, past: &str| c.map_or(past.to_owned(), |c| format!("`{c}`"));
    if let Some(k) = (0..expected.len().max(found.len())).find(|&k| found.get(k) != expected.get(k))
    {
        return Err(ResultsError::Header {
            path: path.to_owned(),
            column: k + 1,
            found: quoted(found.get(k), "missing"),
            expected: quoted(expected.get(k), "nothing"),
        });
    }
    let mut rows: BTreeMap<usize, (u64, RunResult)> = BTreeMap::new();
    for record in records {
        let record = record.map_err(|e| file_error(path, e))?;
        let line = record.position().map_or(0, |p| p.line());
        let row = parse_row(definition, &expected, &record).map_err(|(column, reason)| {
            ResultsError::Row {
                path: path.to_owned(),
                line,
                column,
                reason,
            }
        })?;
        if let Some((first, _)) = rows.get(&row.index) {
            return Err(ResultsError::Row {
                path: path.to_owned(),
                line,
                column: "index".to_owned(),
                reason: format!("run {} is already on line {first}", row.index),
            });
        }
        rows.insert(row.index, (line, row));
    }
    Ok(rows.into_values().map(|(_, row)| row).collect())
}

/// One row of `results.csv`, checked against the sweep's run of its index;
/// on error, the column and why.
fn parse_row(
    definition: &Definition,
    header: &[String],
    record: &csv::StringRecord,
) -> Result<RunResult, (String, String)> {
    if record.len() != header.len() {
        return Err((
            String::new(),
            format!(
                "{} cells, but the header has {} columns",
                record.len(),
                header.len()
            ),
        ));
    }
    let at = |k: usize| record.get(k).unwrap_or("");
    let fail = |k: usize, reason: String| (header[k].clone(), reason);
    let index: usize = at(0)
        .parse()
        .map_err(|_| fail(0, format!("{:?} is not a run index", at(0))))?;
    let run: Run = definition.run(index).ok_or_else(|| {
        fail(
            0,
            format!(
                "there is no run {index}: the sweep has {} runs",
                definition.run_count
            ),
        )
    })?;
    let axes = definition.axes.len();
    for (a, value) in run.values.iter().enumerate() {
        let wanted = cell(value);
        if at(1 + a) != wanted {
            return Err(fail(
                1 + a,
                format!(
                    "{:?}, but run {index} of the sweep has {wanted:?}",
                    at(1 + a)
                ),
            ));
        }
    }
    let k = 1 + axes;
    if at(k) != run.replicate.to_string() {
        return Err(fail(
            k,
            format!(
                "{:?}, but run {index} of the sweep is replicate {}",
                at(k),
                run.replicate
            ),
        ));
    }
    let seed = run.seed.map(|s| s.to_string()).unwrap_or_default();
    if at(k + 1) != seed {
        return Err(fail(
            k + 1,
            format!(
                "{:?}, but run {index} of the sweep has seed {seed:?}",
                at(k + 1)
            ),
        ));
    }
    let mut metrics = [None; 10];
    for (m, slot) in metrics.iter_mut().enumerate() {
        let c = k + 2 + m;
        *slot = match at(c) {
            "" => None,
            text => Some(
                text.parse::<f64>()
                    .map_err(|_| fail(c, format!("{text:?} is not a number")))?,
            ),
        };
    }
    let status = k + 2 + METRIC_COLUMNS.len();
    let outcome = match at(status) {
        "ok" => Ok(Metrics::from_cells(metrics).ok_or_else(|| {
            let leader = status - 1;
            fail(leader, "empty, but the run is `ok`".to_owned())
        })?),
        "failed" => Err(at(status + 1).to_owned()),
        other => {
            return Err(fail(
                status,
                format!("{other:?}: expected `ok` or `failed`"),
            ));
        }
    };
    Ok(RunResult {
        index,
        values: run.values,
        replicate: run.replicate,
        seed: run.seed,
        outcome,
    })
}

/// The first part of two definitions that differs, if any.
fn difference(a: &Definition, b: &Definition) -> Option<String> {
    let field = if a.base != b.base {
        "bases".to_owned()
    } else if a.base_toml != b.base_toml {
        "base scenarios' texts".to_owned()
    } else if a.set != b.set {
        "[set] tables".to_owned()
    } else if a.axes.len() != b.axes.len() {
        "numbers of axes".to_owned()
    } else if let Some(k) = (0..a.axes.len()).find(|&k| a.axes[k] != b.axes[k]) {
        format!("axis[{}] (keys or values)", k + 1)
    } else if a.replicates != b.replicates {
        "replicates".to_owned()
    } else if a.seed != b.seed {
        "seeds".to_owned()
    } else if a.seed_key != b.seed_key {
        "seed keys".to_owned()
    } else if a.run_count != b.run_count {
        "run counts".to_owned()
    } else {
        return None;
    };
    Some(field)
}

/// What is left of `runs` of `sweep` given its results folder `dir`: the
/// rows of `dir/results.csv` of runs in `runs` (same index, hence the same
/// values: the folder's `results.json` must be the sweep's definition), and
/// the runs of `runs` that have no row, in order. A failed run's row counts
/// as done (a run is deterministic: it would fail again). Rows of runs not in
/// `runs` (another shard's) are left out. Without `dir/results.csv`, nothing
/// is done.
pub fn pending(
    sweep: &Sweep,
    dir: &Path,
    runs: &[Run],
) -> Result<(Vec<RunResult>, Vec<Run>), ResultsError> {
    let csv = dir.join(CSV);
    if !csv.exists() {
        return Ok((Vec::new(), runs.to_vec()));
    }
    let json = dir.join(JSON);
    if !json.exists() {
        return Err(file_error(
            &json,
            format!(
                "missing, so {} cannot be told to be this sweep's",
                csv.display()
            ),
        ));
    }
    let written = read_definition(&json)?;
    if let Some(field) = difference(&written, sweep.definition()) {
        return Err(ResultsError::Differs {
            path: json,
            other: sweep.source().to_owned(),
            field,
        });
    }
    let rows = read_results(&csv, sweep)?;
    let wanted: BTreeSet<usize> = runs.iter().map(|r| r.index).collect();
    let done: Vec<RunResult> = rows
        .into_iter()
        .filter(|r| wanted.contains(&r.index))
        .collect();
    let have: BTreeSet<usize> = done.iter().map(|r| r.index).collect();
    let todo = runs
        .iter()
        .filter(|r| !have.contains(&r.index))
        .cloned()
        .collect();
    Ok((done, todo))
}

/// Merges results folders (shards of one sweep): each must hold a
/// `results.json` equal to the first folder's (else the error names the
/// folder that differs and what differs) and a `results.csv` of that sweep;
/// no run may be in two folders. The definition and every row, in index
/// order; see [`is_complete`].
pub fn merge(dirs: &[PathBuf]) -> Result<(Definition, Vec<RunResult>), ResultsError> {
    let first = dirs.first().ok_or(ResultsError::NoFolders)?;
    let definition = read_definition(&first.join(JSON))?;
    let mut found: BTreeMap<usize, (usize, RunResult)> = BTreeMap::new();
    for (d, dir) in dirs.iter().enumerate() {
        let own = read_definition(&dir.join(JSON))?;
        if let Some(field) = difference(&own, &definition) {
            return Err(ResultsError::Differs {
                path: dir.clone(),
                other: first.display().to_string(),
                field,
            });
        }
        for row in read_results(&dir.join(CSV), &definition)? {
            if let Some((earlier, _)) = found.get(&row.index) {
                return Err(ResultsError::Duplicate {
                    index: row.index,
                    first: dirs[*earlier].clone(),
                    second: dir.clone(),
                });
            }
            found.insert(row.index, (d, row));
        }
    }
    Ok((
        definition,
        found.into_values().map(|(_, row)| row).collect(),
    ))
}

/// The indices of `definition`'s runs that have no row in `rows`, in order.
pub fn missing(definition: &Definition, rows: &[RunResult]) -> Vec<usize> {
    let have: BTreeSet<usize> = rows.iter().map(|r| r.index).collect();
    (0..definition.run_count)
        .filter(|i| !have.contains(i))
        .collect()
}

/// Whether every run of `definition` has a row in `rows`.
pub fn is_complete(definition: &Definition, rows: &[RunResult]) -> bool {
    missing(definition, rows).is_empty()
}

/// The indices of `missing` in ranges, such as `3, 7-9, 12` (for messages).
pub fn ranges(missing: &[usize]) -> String {
    let mut out = String::new();
    let mut k = 0;
    while k < missing.len() {
        let start = missing[k];
        let mut end = start;
        while k + 1 < missing.len() && missing[k + 1] == end + 1 {
            k += 1;
            end = missing[k];
        }
        if !out.is_empty() {
            out.push_str(", ");
        }
        if end == start {
            let _ = write!(out, "{start}");
        } else {
            let _ = write!(out, "{start}-{end}");
        }
        k += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_written_as_toml_with_floats_by_ryu() {
        let table: toml::Table = "x = { robot = 2, at = 30.0, \"a b\" = 1e-7 }"
            .parse()
            .unwrap();
        assert_eq!(
            cell(&table["x"]),
            "{ \"a b\" = 1e-7, at = 30.0, robot = 2 }"
        );
        assert_eq!(cell(&Value::Float(5.0)), "5.0");
        assert_eq!(cell(&Value::Float(0.1 + 0.2)), "0.30000000000000004");
        assert_eq!(cell(&Value::Integer(-3)), "-3");
        assert_eq!(cell(&Value::String("backstepping".into())), "backstepping");
        assert_eq!(
            cell(&Value::Array(vec![1.0.into(), "pi/3".into()])),
            "[1.0, \"pi/3\"]"
        );
        assert_eq!(cell(&Value::Boolean(true)), "true");
    }

    #[test]
    fn missing_runs_read_as_ranges() {
        assert_eq!(ranges(&[3, 7, 8, 9, 12]), "3, 7-9, 12");
        assert_eq!(ranges(&[]), "");
        assert_eq!(ranges(&[0, 1]), "0-1");
    }
}
