//! The one base scenario of the scenario tests (of this crate and of the
//! `formation` binary), and the text edits that derive every case from it, so
//! that each case differs from a known-valid file in exactly the way its label
//! says.
//!
//! Each test crate that includes this module uses some of its helpers only.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// `paper-formation` (crates/formation/src/scenario/presets/paper-formation.toml)
/// made instant: 1 s at dt = 0.01 s, a row every 0.1 s; its lines are the
/// preset's. Three followers, follower 1 hears the leader, edges 1–2 and 2–3.
/// Tests depend on its line numbers.
pub const BASE: &str = include_str!("base.toml");

/// `text` with its only occurrence of `from` replaced by `to`.
pub fn edit(text: &str, from: &str, to: &str) -> String {
    let count = text.matches(from).count();
    assert_eq!(count, 1, "{from:?} occurs {count} times, expected once");
    text.replacen(from, to, 1)
}

/// `text` with the first `from` inside the section that starts at the `nth`
/// (1-based) occurrence of the header line `header` replaced by `to`.
pub fn edit_in(text: &str, header: &str, nth: usize, from: &str, to: &str) -> String {
    let (start, end) = section(text, header, nth);
    let at = text[start..end]
        .find(from)
        .unwrap_or_else(|| panic!("{from:?} is not in section {nth} of {header}"));
    let at = start + at;
    format!("{}{to}{}", &text[..at], &text[at + from.len()..])
}

/// `edit_in` for the `i`-th `[[follower]]`.
pub fn in_follower(text: &str, i: usize, from: &str, to: &str) -> String {
    edit_in(text, "[[follower]]", i, from, to)
}

/// Byte range of the section whose header line is the `nth` `header`: from the
/// header to the next line that starts a table, or the end.
pub fn section(text: &str, header: &str, nth: usize) -> (usize, usize) {
    let line = format!("{header}\n");
    let mut starts = text
        .match_indices(&line)
        .filter(|(i, _)| *i == 0 || text.as_bytes()[i - 1] == b'\n');
    let (start, _) = starts
        .nth(nth - 1)
        .unwrap_or_else(|| panic!("no section {nth} of {header}"));
    let body = start + line.len();
    let end = text[body..]
        .find("\n[")
        .map_or(text.len(), |i| body + i + 1);
    (start, end)
}

/// `text` without the `nth` section headed `header` (its header included).
pub fn remove_section(text: &str, header: &str, nth: usize) -> String {
    let (start, end) = section(text, header, nth);
    format!("{}{}", &text[..start], &text[end..])
}

/// `text` with the line `after` followed by `line`.
pub fn insert_after(text: &str, after: &str, line: &str) -> String {
    edit(text, &format!("{after}\n"), &format!("{after}\n{line}\n"))
}

/// [`BASE`] with neither followers, nor estimator, nor topology.
pub fn leader_only() -> String {
    let mut text = remove_section(BASE, "[estimator]", 1);
    while text.contains("[[follower]]") {
        text = remove_section(&text, "[[follower]]", 1);
    }
    remove_section(&text, "[topology]", 1)
}

/// [`BASE`] up to its first follower: the time grid, the reference, the leader,
/// the shunting filter and the estimator, in distributed mode.
pub fn head() -> &'static str {
    &BASE[..BASE.find("[[follower]]").expect("BASE has followers")]
}

/// 1-based line and column (in characters) of the only occurrence of `needle`.
pub fn line_col(text: &str, needle: &str) -> (usize, usize) {
    let count = text.matches(needle).count();
    assert_eq!(count, 1, "{needle:?} occurs {count} times, expected once");
    let offset = text.find(needle).unwrap();
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// One invalid scenario: its text and what its message must mention besides
/// the file.
pub struct Invalid {
    pub label: &'static str,
    pub text: String,
    pub expect: &'static [&'static str],
}

pub fn invalid(label: &'static str, text: String, expect: &'static [&'static str]) -> Invalid {
    Invalid {
        label,
        text,
        expect,
    }
}

/// Asserts that `rejected` accepts the rejection of every case (numbered from
/// 1); reports all failing cases at once.
pub fn assert_all_rejected(
    cases: &[Invalid],
    rejected: impl Fn(usize, &Invalid) -> Result<(), String>,
) {
    let failures: Vec<String> = cases
        .iter()
        .enumerate()
        .filter_map(|(i, case)| rejected(i + 1, case).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases were not rejected as expected:\n\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
}

/// A fresh directory `name` for the files of one test of the test file
/// `test_file`, under Cargo's directory for test scratch files.
pub fn scratch(test_file: &str, name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(test_file)
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
