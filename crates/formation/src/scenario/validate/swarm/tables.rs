//! The CSV tables a `[swarm]` names: `offsets` and `poses` (a row per
//! follower) and `edges` (a row per link), read relative to the scenario
//! file's directory, every bad row reported with its file and line
//! (docs/scenario-format.md §3).

use super::super::checker::Checker;
use super::super::topology::{follower_index, no_such_follower};
use crate::model::unicycle::Pose;
use std::path::Path;
use toml::Spanned;

/// The most problems reported for one CSV file (or one kind of clash of
/// `[swarm]`); the rest are counted.
pub(super) const SHOWN: usize = 10;

/// `swarm.offsets`: rows `x,y` (m), one per follower; header `x,y` allowed.
pub(super) fn offsets(
    c: &mut Checker,
    file: &Spanned<String>,
    base: &Path,
    n: usize,
) -> Option<Vec<[f64; 2]>> {
    per_follower(c, "swarm.offsets", file, base, n, &["x", "y"], numbers::<2>)
}

/// `swarm.poses`: rows `x,y,theta` (m, m, rad), one per follower; header
/// `x,y,theta` allowed.
pub(super) fn poses(
    c: &mut Checker,
    file: &Spanned<String>,
    base: &Path,
    n: usize,
) -> Option<Vec<Pose>> {
    per_follower(
        c,
        "swarm.poses",
        file,
        base,
        n,
        &["x", "y", "theta"],
        |row| {
            let [x, y, theta] = numbers::<3>(row)?;
            Ok(Pose::new(x, y, theta))
        },
    )
}

/// A table of `key` with a row per follower, each read by `parse`: its rows if
/// every row is good and there are `n` of them.
fn per_follower<T>(
    c: &mut Checker,
    key: &str,
    file: &Spanned<String>,
    base: &Path,
    n: usize,
    header: &[&str],
    parse: impl Fn(&csv::StringRecord) -> Result<T, String>,
) -> Option<Vec<T>> {
    let mut rows = Vec::with_capacity(n);
    let complete = read_csv(c, key, file, base, &[header], |row, _| {
        rows.push(parse(row)?);
        Ok(())
    })?;
    (complete && row_count(c, key, file, rows.len(), n)).then_some(rows)
}

/// `N` finite numbers.
fn numbers<const N: usize>(row: &csv::StringRecord) -> Result<[f64; N], String> {
    if row.len() != N {
        return Err(format!("expected {N} numbers, found {}", row.len()));
    }
    let mut out = [0.0; N];
    for (k, (slot, field)) in out.iter_mut().zip(row).enumerate() {
        *slot = number(field, k + 1)?;
    }
    Ok(out)
}

/// Field `k` (1-based) as a finite number.
fn number(field: &str, k: usize) -> Result<f64, String> {
    match field.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(x) => Err(format!("field {k}: {x} is not a finite number")),
        Err(_) => Err(format!("field {k}: {field:?} is not a number")),
    }
}

/// Field `k` (1-based) as a follower number `1…n`, returned 0-based.
fn follower(field: &str, k: usize, n: usize) -> Result<usize, String> {
    let Ok(number) = field.parse::<u64>() else {
        return Err(format!(
            "field {k}: {field:?} is not a follower number (an integer from 1)"
        ));
    };
    follower_index(number, n).ok_or_else(|| no_such_follower(number, n))
}

/// The rows of an edge table.
pub(super) struct EdgeTable {
    /// `(i, j, a_ij)`, 0-based.
    pub edges: Vec<(usize, usize, f64)>,
    /// The CSV line of each edge.
    pub lines: Vec<u64>,
    /// Whether every row was usable.
    pub complete: bool,
}

/// Reads `swarm.edges`: rows `i,j` or `i,j,w` (follower numbers `1…n`; `w`
/// defaults to `weight`).
pub(super) fn edge_table(
    c: &mut Checker,
    file: &Spanned<String>,
    base: &Path,
    n: usize,
    weight: f64,
) -> Option<EdgeTable> {
    let (mut edges, mut lines) = (Vec::new(), Vec::new());
    let headers: &[&[&str]] = &[&["i", "j"], &["i", "j", "w"]];
    let complete = read_csv(c, "swarm.edges", file, base, headers, |row, line| {
        if !(2..=3).contains(&row.len()) {
            return Err(format!(
                "expected 2 or 3 fields (i,j or i,j,w), found {}",
                row.len()
            ));
        }
        let i = follower(&row[0], 1, n)?;
        let j = follower(&row[1], 2, n)?;
        let w = match row.get(2) {
            Some(field) => match number(field, 3)? {
                w if w > 0.0 => w,
                w => return Err(format!("field 3: the weight must be positive, found {w}")),
            },
            None => weight,
        };
        edges.push((i, j, w));
        lines.push(line);
        Ok(())
    })?;
    Some(EdgeTable {
        edges,
        lines,
        complete,
    })
}

/// Whether a table of `rows` rows has one per follower (a problem if not).
fn row_count(c: &mut Checker, key: &str, file: &Spanned<String>, rows: usize, n: usize) -> bool {
    if rows != n {
        c.push(
            key,
            Some(file.span()),
            format!(
                "{}: {rows} row{}, expected {n} (one per follower)",
                file.get_ref(),
                if rows == 1 { "" } else { "s" }
            ),
        );
    }
    rows == n
}

/// Reads the CSV table `file` (relative to `base`) of `key`. Fields are
/// separated by commas and trimmed; empty lines and lines starting with `#` are
/// skipped, and so is a first row equal to one of `headers`. `row` gets each
/// other row and its line number, and keeps what it needs or says what is wrong
/// with it. Returns whether every row was good (the first [`SHOWN`] bad rows are
/// reported, the rest counted), or `None` (with a problem) if the file cannot be
/// read.
fn read_csv(
    c: &mut Checker,
    key: &str,
    file: &Spanned<String>,
    base: &Path,
    headers: &[&[&str]],
    mut row: impl FnMut(&csv::StringRecord, u64) -> Result<(), String>,
) -> Option<bool> {
    let written = file.get_ref();
    let path = base.join(written);
    let reader = match std::fs::File::open(&path) {
        Ok(f) => f,
        Err(e) => {
            c.push(
                key,
                Some(file.span()),
                format!("cannot read {}: {e}", path.display()),
            );
            return None;
        }
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let mut record = csv::StringRecord::new();
    let (mut first, mut bad) = (true, 0);
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e
                    .position()
                    .map_or(String::new(), |p| format!(":{}", p.line()));
                c.push(key, Some(file.span()), format!("{written}{line}: {e}"));
                return None;
            }
        }
        let line = record.position().map_or(0, |p| p.line());
        let header = first && headers.iter().any(|h| record.iter().eq(h.iter().copied()));
        first = false;
        if header {
            continue;
        }
        if let Err(reason) = row(&record, line) {
            bad += 1;
            if bad <= SHOWN {
                c.push(
                    key,
                    Some(file.span()),
                    format!("{written}:{line}: {reason}"),
                );
            }
        }
    }
    if bad > SHOWN {
        c.push(
            key,
            Some(file.span()),
            format!("{written}: {}", more_rows(bad - SHOWN)),
        );
    }
    Some(bad == 0)
}

/// "… and 3 more bad rows".
pub(super) fn more_rows(count: usize) -> String {
    let s = if count == 1 { "" } else { "s" };
    format!("… and {count} more bad row{s}")
}
