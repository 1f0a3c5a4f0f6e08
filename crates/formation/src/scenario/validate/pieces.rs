//! Reading a scenario file in pieces: its `[[follower]]` tables one at a time,
//! apart from the rest of the file, so that a listing of many followers is
//! never held as one document tree.
//!
//! The top-level table headers are found with the TOML lexer that `toml` is
//! built on: a `[` that starts a line outside any array or inline table opens a
//! header, which runs to the end of its line. Each `[[follower]]` table runs
//! from its header to the next header; the rest of the file, those tables cut
//! out, is a TOML document of its own with the same tables and keys as the
//! whole file but the followers. A file some other header of which names a
//! `follower` key (`[follower.robot]`, a quoted key) is not cut, as such a
//! table belongs to a follower only in the whole file; nor is one whose top
//! level has a `follower` key (`follower = []`), which the whole file's parser
//! rejects beside `[[follower]]` tables. The arrays of `[topology]`, an element
//! per follower or edge, are cut out too and read in chunks.

use super::super::raw::{RawFollower, RawTopology};
use rayon::prelude::*;
use serde::Deserialize;
use toml::Spanned;
use toml_parser::Source;
use toml_parser::lexer::TokenKind;

/// A scenario text cut into its `[[follower]]` tables and the rest.
#[derive(Debug, PartialEq)]
pub(super) struct Pieces<'a> {
    /// The text without the `[[follower]]` tables, the other parts in file
    /// order.
    pub rest: String,
    /// Each `[[follower]]` table's text, its header included, in file order.
    pub followers: Vec<&'a str>,
    /// The arrays of `[topology]`, in file order.
    pub arrays: Vec<Array<'a>>,
}

/// What a table header names.
#[derive(Clone, Copy, PartialEq)]
enum Header {
    /// Exactly `[[follower]]` (spaces aside).
    Follower,
    /// A key of `follower` other than `[[follower]]`, or a quoted key that may
    /// be one.
    MaybeFollower,
    /// Any other table.
    Other,
}

/// A token of a header: its kind, its start in the text and its text.
type HeaderToken<'a> = (TokenKind, usize, &'a str);

/// How many elements of a `[topology]` array are read at once.
const CHUNK: usize = 1024;

/// The keys of `[topology]` whose arrays are read in chunks: those with an
/// element per follower or per edge.
const ARRAYS: [&str; 4] = ["leader", "leader_weights", "edges", "edge_weights"];

/// An array of `[topology]`, cut out of the rest (which keeps `KEY = []`) and
/// read in chunks.
#[derive(Debug, PartialEq)]
pub(super) struct Array<'a> {
    /// Its key, one of [`ARRAYS`].
    pub key: &'a str,
    /// How many elements it has.
    pub len: usize,
    /// Its elements, [`CHUNK`] at a time: each chunk the text between two of
    /// its commas or brackets.
    pub chunks: Vec<&'a str>,
}

/// Where a line at the top level of a table is, for a `KEY = [`.
#[derive(Clone, Copy, PartialEq)]
enum Line<'a> {
    /// At its start.
    Start,
    /// After a key.
    Key(&'a str),
    /// After `KEY =`.
    Equals(&'a str),
    /// Anywhere else.
    Other,
}

/// An array of `[topology]` being read: its key, where its elements start and
/// the current chunk starts, how many elements so far, and whether one was seen
/// since the last comma.
struct Reading<'a> {
    key: &'a str,
    start: usize,
    chunk: usize,
    len: usize,
    element: bool,
    chunks: Vec<&'a str>,
}

/// `text` cut into its `[[follower]]` tables, the arrays of `[topology]` and
/// the rest, if it has such tables and no other header names a `follower`
/// key; `None` otherwise, and for a text whose brackets or commas are out of
/// place (which the whole file's parser reports).
pub(super) fn split(text: &str) -> Option<Pieces<'_>> {
    // Each header's start, and whether it opens a `[[follower]]` table.
    let mut headers: Vec<(usize, bool)> = Vec::new();
    // The tokens of the header being read, but whitespace: its start and kinds.
    let mut header: Option<(usize, Vec<HeaderToken>)> = None;
    let mut in_topology = false;
    let mut arrays = Vec::new();
    // Where each array's elements are in the text.
    let mut elements = Vec::new();
    let mut reading: Option<Reading> = None;
    let mut depth = 0usize;
    let mut line = Line::Start;
    for token in Source::new(text).lex() {
        let kind = token.kind();
        let (start, end) = (token.span().start(), token.span().end());
        if let Some((at, tokens)) = &mut header {
            match kind {
                TokenKind::Newline | TokenKind::Eof => {
                    let named = classify(tokens);
                    if named == Header::MaybeFollower {
                        return None;
                    }
                    headers.push((*at, named == Header::Follower));
                    in_topology = matches!(
                        tokens.as_slice(),
                        [
                            (TokenKind::LeftSquareBracket, ..),
                            (TokenKind::Atom, _, "topology"),
                            (TokenKind::RightSquareBracket, ..)
                        ]
                    );
                    header = None;
                    line = Line::Start;
                }
                TokenKind::Whitespace | TokenKind::Comment => {}
                _ => tokens.push((kind, start, &text[start..end])),
            }
            continue;
        }
        if let Some(r) = &mut reading {
            match kind {
                TokenKind::Whitespace | TokenKind::Comment | TokenKind::Newline => {}
                TokenKind::Comma if depth == 1 => {
                    if !r.element {
                        return None;
                    }
                    r.len += 1;
                    r.element = false;
                    if r.len.is_multiple_of(CHUNK) {
                        r.chunks.push(&text[r.chunk..start]);
                        r.chunk = end;
                    }
                }
                TokenKind::RightSquareBracket if depth == 1 => {
                    r.len += usize::from(r.element);
                    r.chunks.push(&text[r.chunk..start]);
                    elements.push(r.start..start);
                    let r = reading.take()?;
                    arrays.push(Array {
                        key: r.key,
                        len: r.len,
                        chunks: r.chunks,
                    });
                }
                _ => r.element = true,
            }
        }
        match kind {
            TokenKind::Whitespace | TokenKind::Comment => {}
            TokenKind::Newline if depth == 0 => line = Line::Start,
            TokenKind::LeftSquareBracket if depth == 0 && line == Line::Start => {
                header = Some((start, vec![(kind, start, "[")]));
            }
            TokenKind::LeftSquareBracket | TokenKind::LeftCurlyBracket => {
                if let (Line::Equals(key), TokenKind::LeftSquareBracket) = (line, kind)
                    && depth == 0
                    && in_topology
                    && ARRAYS.contains(&key)
                {
                    reading = Some(Reading {
                        key,
                        start: end,
                        chunk: end,
                        len: 0,
                        element: false,
                        chunks: Vec::new(),
                    });
                }
                depth += 1;
                line = Line::Other;
            }
            TokenKind::RightSquareBracket | TokenKind::RightCurlyBracket => {
                depth = depth.checked_sub(1)?;
                line = Line::Other;
            }
            // A `follower` key of the top level (or a quoted key, which may be one)
            // besides `[[follower]]` tables: the whole file's parser judges.
            TokenKind::Atom | TokenKind::BasicString | TokenKind::LiteralString
                if line == Line::Start
                    && headers.is_empty()
                    && (kind != TokenKind::Atom || &text[start..end] == "follower") =>
            {
                return None;
            }
            TokenKind::Atom if line == Line::Start => line = Line::Key(&text[start..end]),
            TokenKind::Equals => {
                line = match line {
                    Line::Key(key) => Line::Equals(key),
                    _ => Line::Other,
                }
            }
            TokenKind::Eof | TokenKind::Newline => {}
            _ => line = Line::Other,
        }
    }
    if depth != 0 || !headers.iter().any(|&(_, follower)| follower) {
        return None;
    }
    let ends = headers.iter().skip(1).map(|&(start, _)| start);
    let mut followers = Vec::new();
    // What the rest leaves out, in file order.
    let mut cuts = elements;
    for (&(start, follower), end) in headers.iter().zip(ends.chain([text.len()])) {
        if follower {
            followers.push(&text[start..end]);
            cuts.push(start..end);
        }
    }
    cuts.sort_by_key(|cut| cut.start);
    let mut rest = String::new();
    let mut from = 0;
    for cut in cuts {
        rest.push_str(&text[from..cut.start]);
        from = cut.end;
    }
    rest.push_str(&text[from..]);
    Some(Pieces {
        rest,
        followers,
        arrays,
    })
}

/// What a header names, of `tokens`: its tokens but whitespace and comments,
/// each with its start in the text.
fn classify(tokens: &[HeaderToken]) -> Header {
    use TokenKind::RightSquareBracket as Close;
    use TokenKind::{Atom, BasicString, LeftSquareBracket as Open, LiteralString};
    match tokens {
        // `[[` and `]]` each written without a space, as TOML requires.
        [
            (Open, a, _),
            (Open, b, _),
            (Atom, _, "follower"),
            (Close, c, _),
            (Close, d, _),
        ] if b - a == 1 && d - c == 1 => Header::Follower,
        _ => match tokens.iter().find(|&&(kind, ..)| kind != Open) {
            Some((Atom, _, "follower") | (BasicString | LiteralString, ..)) => {
                Header::MaybeFollower
            }
            _ => Header::Other,
        },
    }
}

/// A `[[follower]]` table on its own, as [`split`] cuts it out.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Listed {
    /// The one table.
    follower: Vec<RawFollower>,
}

/// How many `[[follower]]` tables [`followers`] reads at once.
pub(super) const BLOCK: usize = 1024;

/// The followers of `texts`, each a `[[follower]]` table's text, in order:
/// read in parallel (on rayon's threads), at most [`BLOCK`] at a time so that
/// few are held before they are checked.
pub(super) fn followers(texts: &[&str]) -> Vec<Option<RawFollower>> {
    texts.par_iter().map(|text| follower(text)).collect()
}

/// The follower of one `[[follower]]` table's text; `None` if the text is not
/// one valid table, whose problem the whole file's parser reports.
pub(super) fn follower(piece: &str) -> Option<RawFollower> {
    let listed: Listed = toml::from_str(piece).ok()?;
    let [follower] = <[RawFollower; 1]>::try_from(listed.follower).ok()?;
    Some(follower)
}

/// Puts the elements of `arrays` into `topology`, whose arrays are empty as
/// the rest has them, each array's chunks read in parallel; `None` if a chunk
/// is not valid TOML of the array's type or `[topology]` is missing.
pub(super) fn fill(topology: &mut Option<Spanned<RawTopology>>, arrays: &[Array]) -> Option<()> {
    if arrays.is_empty() {
        return Some(());
    }
    let t = topology.as_mut()?.get_mut();
    for array in arrays {
        let parts: Vec<Option<RawTopology>> = array
            .chunks
            .par_iter()
            .map(|chunk| toml::from_str(&format!("{} = [{chunk}]", array.key)).ok())
            .collect();
        for part in parts {
            let part = part?;
            match array.key {
                "leader" => extend(&mut t.leader, part.leader, array.len),
                "leader_weights" => extend(&mut t.leader_weights, part.leader_weights, array.len),
                "edges" => extend(&mut t.edges, part.edges, array.len),
                _ => extend(&mut t.edge_weights, part.edge_weights, array.len),
            }?;
        }
    }
    Some(())
}

/// Appends the elements of `part` to `into`, which has room made for `len` in
/// all.
fn extend<T>(
    into: &mut Option<Spanned<Vec<T>>>,
    part: Option<Spanned<Vec<T>>>,
    len: usize,
) -> Option<()> {
    let into = into.as_mut()?.get_mut();
    into.reserve_exact(len.saturating_sub(into.len()));
    into.extend(part?.into_inner());
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Follower tables between the others, a multi-line array whose lines
    /// start with `[`, and brackets inside strings and comments.
    const TEXT: &str = "duration = 1.0 # [[follower]]\n\
        [leader]\npose = [0, 0, 0]\n\
        [[follower]]\npose = [\n  [1, 2],\n]\nname = \"[[follower]]\"\n\
        [[ follower ]] # follower 2\ngains = { k = [1] }\n\
        [topology]\nedges = [\n[1, 2],\n]\n";

    #[test]
    fn follower_tables_are_cut_at_the_next_header() {
        let pieces = split(TEXT).expect("the text has follower tables");
        assert_eq!(
            pieces.followers,
            [
                "[[follower]]\npose = [\n  [1, 2],\n]\nname = \"[[follower]]\"\n",
                "[[ follower ]] # follower 2\ngains = { k = [1] }\n",
            ]
        );
        assert_eq!(
            pieces.rest,
            "duration = 1.0 # [[follower]]\n[leader]\npose = [0, 0, 0]\n\
             [topology]\nedges = []\n"
        );
        let edges = Array {
            key: "edges",
            len: 1,
            chunks: vec!["\n[1, 2],\n"],
        };
        assert_eq!(pieces.arrays, [edges]);
    }

    #[test]
    fn texts_whose_tables_belong_to_followers_are_not_cut() {
        for header in [
            "[follower.robot]",
            "[follower]",
            "[[follower.robot]]",
            "[\"x\"]",
            "[ [follower] ]",
        ] {
            let text = format!("[[follower]]\npose = [1]\n{header}\nx = 1\n");
            assert_eq!(split(&text), None, "{header}");
        }
        for root in ["follower = []", "follower.pose = [1]", "\"follower\" = []"] {
            let text = format!("{root}\n[[follower]]\npose = [1]\n");
            assert_eq!(split(&text), None, "{root}");
        }
        assert_eq!(split("[leader]\nx = 1\n"), None, "no follower table");
        assert_eq!(split("x = [1\n[[follower]]\n"), None, "an open bracket");
        assert_eq!(split("x = 1]\n[[follower]]\n"), None, "a stray bracket");
    }

    #[test]
    fn long_arrays_of_the_topology_are_read_in_chunks() {
        let n = 2 * CHUNK + 5;
        let edges: Vec<String> = (1..n).map(|k| format!("[{k}, {}]", k + 1)).collect();
        let weights = vec!["0.5"; n - 1].join(", ");
        let text = format!(
            "[[follower]]\n[topology] # graph\nleader = [1]\nedges = [{}]\n\
             edge_weights = [\n{weights},\n]\n[network]\nedges = [1]\n",
            edges.join(", ")
        );
        let pieces = split(&text).expect("the text has follower tables");
        assert_eq!(
            pieces.rest,
            "[topology] # graph\nleader = []\nedges = []\nedge_weights = []\n\
             [network]\nedges = [1]\n"
        );
        let lens: Vec<(&str, usize, usize)> = pieces
            .arrays
            .iter()
            .map(|a| (a.key, a.len, a.chunks.len()))
            .collect();
        assert_eq!(
            lens,
            [
                ("leader", 1, 1),
                ("edges", n - 1, 3),
                ("edge_weights", n - 1, 3)
            ]
        );
        let mut topology = Some(Spanned::new(
            0..0,
            RawTopology {
                leader: Some(Spanned::new(0..0, Vec::new())),
                leader_weights: None,
                edges: Some(Spanned::new(0..0, Vec::new())),
                edge_weights: Some(Spanned::new(0..0, Vec::new())),
            },
        ));
        fill(&mut topology, &pieces.arrays).expect("valid chunks");
        let t = topology.expect("kept").into_inner();
        let edges = t.edges.expect("kept").into_inner();
        assert_eq!(edges.len(), n - 1);
        for (k, edge) in edges.iter().enumerate() {
            let numbers: Vec<i64> = edge.get_ref().iter().map(|x| *x.get_ref()).collect();
            assert_eq!(numbers, [k as i64 + 1, k as i64 + 2]);
        }
        assert_eq!(t.edge_weights.expect("kept").into_inner().len(), n - 1);
        assert_eq!(t.leader.expect("kept").into_inner().len(), 1);
    }

    #[test]
    fn an_array_with_an_empty_element_is_not_cut() {
        let edges = vec!["[1, 2]"; CHUNK - 1].join(", ");
        assert_eq!(
            split(&format!(
                "[[follower]]\n[topology]\nedges = [{edges}, , [1, 2]]\n"
            )),
            None
        );
        assert_eq!(
            split("[[follower]]\n[topology]\nedges = [, [1, 2]]\n"),
            None
        );
    }

    #[test]
    fn a_follower_table_is_read_on_its_own() {
        let table = "[[follower]]\npose = [1, 2, 3]\noffset = [0, 1]\n\
                     controller = \"bioinspired\"\ngains = [1, 2, 3]\n";
        let f = follower(table).expect("a valid table");
        assert_eq!(f.pose.get_ref().len(), 3);
        assert_eq!(f.offset.get_ref().len(), 2);
        assert!(follower(&format!("{table}speed = 1\n")).is_none());
        assert!(follower(&format!("{table}[[follower]]\n")).is_none());
    }
}
