//! docs/reproduction.md stays true: the report is regenerated from the runs
//! and compared with the committed file, text exactly and every number to
//! within one unit of its last printed digit (what a different libm may change).
//! Regenerate it with `cargo run --release -- reproduce --out docs`.

use formation_report::reproduction::{self, IMAGE_DIR};
use std::path::Path;

/// A piece of the document: text, or a number as printed.
#[derive(Debug, Clone, PartialEq)]
enum Token {
    Text(String),
    Number(String),
}

/// `s` split into numbers (`-12`, `0.9573`, `2.093e-4`) and the text between.
fn tokens(s: &str) -> Vec<Token> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut text = String::new();
    let mut k = 0;
    while k < b.len() {
        let starts =
            b[k].is_ascii_digit() || (b[k] == b'-' && b.get(k + 1).is_some_and(u8::is_ascii_digit));
        // A digit inside a word (`x3`, `h1`) is text.
        let in_word = k > 0 && (b[k - 1].is_ascii_alphabetic() || b[k - 1] == b'_');
        if !starts || in_word {
            let c = s[k..].chars().next().unwrap_or(' ');
            text.push(c);
            k += c.len_utf8();
            continue;
        }
        let start = k;
        k += 1;
        while k < b.len() && b[k].is_ascii_digit() {
            k += 1;
        }
        if k + 1 < b.len() && b[k] == b'.' && b[k + 1].is_ascii_digit() {
            k += 1;
            while k < b.len() && b[k].is_ascii_digit() {
                k += 1;
            }
        }
        if k + 1 < b.len() && b[k] == b'e' {
            let mut j = k + 1;
            if b[j] == b'-' {
                j += 1;
            }
            if j < b.len() && b[j].is_ascii_digit() {
                k = j;
                while k < b.len() && b[k].is_ascii_digit() {
                    k += 1;
                }
            }
        }
        if !text.is_empty() {
            out.push(Token::Text(std::mem::take(&mut text)));
        }
        out.push(Token::Number(s[start..k].to_owned()));
    }
    if !text.is_empty() {
        out.push(Token::Text(text));
    }
    out
}

/// One unit of the last digit `printed` shows: `0.9573` → 1e-4, `2.093e-4`
/// → 1e-7, `250` → 1.
fn unit(printed: &str) -> f64 {
    let (mantissa, exponent) = match printed.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (printed, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    10f64.powi(exponent - decimals)
}

/// Whether `new` is `old` to within one unit of `old`'s last digit.
fn same_number(old: &str, new: &str) -> bool {
    match (old.parse::<f64>(), new.parse::<f64>()) {
        (Ok(a), Ok(b)) => (a - b).abs() <= unit(old) * (1.0 + 1e-9),
        _ => old == new,
    }
}

#[test]
fn the_tokenizer_and_the_units_by_hand() {
    assert_eq!(
        // A hyphen after a letter joins a name, it is no minus sign.
        tokens("E(1 s) = 2.093e-4, path-30 at h1: -0.5"),
        [
            Token::Text("E(".into()),
            Token::Number("1".into()),
            Token::Text(" s) = ".into()),
            Token::Number("2.093e-4".into()),
            Token::Text(", path-".into()),
            Token::Number("30".into()),
            Token::Text(" at h1: ".into()),
            Token::Number("-0.5".into()),
        ]
    );
    assert_eq!(unit("0.9573"), 1e-4);
    assert!((unit("2.093e-4") - 1e-7).abs() < 1e-20);
    assert_eq!(unit("250"), 1.0);
    assert!(same_number("0.9573", "0.9574"));
    assert!(!same_number("0.9573", "0.9575"));
    assert!(same_number("2.093e-4", "2.094e-4"));
    assert!(!same_number("2.093e-4", "2.095e-4"));
}

#[test]
fn docs_reproduction_md_is_what_the_runs_give() {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
    let committed = std::fs::read_to_string(docs.join("reproduction.md"))
        .expect("docs/reproduction.md is in the repository");
    let report = reproduction::reproduce(2).expect("the reproduction runs");
    let regenerated = report.markdown();
    let (old, new) = (tokens(&committed), tokens(&regenerated));
    let regenerate = "regenerate it with `cargo run --release -- reproduce --out docs`";
    for (k, (a, b)) in old.iter().zip(&new).enumerate() {
        let context = || {
            let from = k.saturating_sub(6);
            new[from..(k + 2).min(new.len())]
                .iter()
                .map(|t| match t {
                    Token::Text(s) | Token::Number(s) => s.as_str(),
                })
                .collect::<String>()
        };
        match (a, b) {
            (Token::Number(x), Token::Number(y)) => assert!(
                same_number(x, y),
                "docs/reproduction.md says {x} where the runs now give {y}, in …{}…; {regenerate}",
                context()
            ),
            _ => assert_eq!(
                a,
                b,
                "docs/reproduction.md differs in …{}…; {regenerate}",
                context()
            ),
        }
    }
    assert_eq!(
        old.len(),
        new.len(),
        "docs/reproduction.md has a different length than the regenerated report; {regenerate}"
    );
    for chart in report.charts() {
        let png = docs.join(IMAGE_DIR).join(format!("{}.png", chart.name));
        assert!(png.is_file(), "{} is missing; {regenerate}", png.display());
    }
}
