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
//! table belongs to a follower only in the whole file.

use super::super::raw::RawFollower;
use serde::Deserialize;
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

/// `text` cut into its `[[follower]]` tables and the rest, if it has such
/// tables and no other header names a `follower` key; `None` otherwise, and for
/// a text whose brackets do not match (which the whole file's parser reports).
pub(super) fn split(text: &str) -> Option<Pieces<'_>> {
    // Each header's start, and whether it opens a `[[follower]]` table.
    let mut headers: Vec<(usize, bool)> = Vec::new();
    // The tokens of the header being read, but whitespace: its start and kinds.
    let mut header: Option<(usize, Vec<(TokenKind, usize, &str)>)> = None;
    let mut depth = 0usize;
    let mut line_start = true;
    for token in Source::new(text).lex() {
        let kind = token.kind();
        let span = token.span();
        if let Some((start, tokens)) = &mut header {
            match kind {
                TokenKind::Newline | TokenKind::Eof => {
                    match classify(tokens) {
                        Header::Follower => headers.push((*start, true)),
                        Header::MaybeFollower => return None,
                        Header::Other => headers.push((*start, false)),
                    }
                    header = None;
                    line_start = true;
                }
                TokenKind::Whitespace | TokenKind::Comment => {}
                _ => tokens.push((kind, span.start(), &text[span.start()..span.end()])),
            }
            continue;
        }
        match kind {
            TokenKind::Whitespace | TokenKind::Comment => {}
            TokenKind::Newline => line_start |= depth == 0,
            TokenKind::LeftSquareBracket if depth == 0 && line_start => {
                header = Some((span.start(), vec![(kind, span.start(), "[")]));
            }
            TokenKind::LeftSquareBracket | TokenKind::LeftCurlyBracket => {
                depth += 1;
                line_start = false;
            }
            TokenKind::RightSquareBracket | TokenKind::RightCurlyBracket => {
                depth = depth.checked_sub(1)?;
                line_start = false;
            }
            TokenKind::Eof => {}
            _ => line_start = false,
        }
    }
    if depth != 0 || !headers.iter().any(|&(_, follower)| follower) {
        return None;
    }
    let ends = headers.iter().skip(1).map(|&(start, _)| start);
    let mut rest = String::new();
    let mut followers = Vec::new();
    rest.push_str(&text[..headers[0].0]);
    for (&(start, follower), end) in headers.iter().zip(ends.chain([text.len()])) {
        if follower {
            followers.push(&text[start..end]);
        } else {
            rest.push_str(&text[start..end]);
        }
    }
    Some(Pieces { rest, followers })
}

/// What a header names, of `tokens`: its tokens but whitespace and comments,
/// each with its start in the text.
fn classify(tokens: &[(TokenKind, usize, &str)]) -> Header {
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

/// The follower of one `[[follower]]` table's text; `None` if the text is not
/// one valid table, whose problem the whole file's parser reports.
pub(super) fn follower(piece: &str) -> Option<RawFollower> {
    let listed: Listed = toml::from_str(piece).ok()?;
    let [follower] = <[RawFollower; 1]>::try_from(listed.follower).ok()?;
    Some(follower)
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
             [topology]\nedges = [\n[1, 2],\n]\n"
        );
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
        assert_eq!(split("[leader]\nx = 1\n"), None, "no follower table");
        assert_eq!(split("x = [1\n[[follower]]\n"), None, "an open bracket");
        assert_eq!(split("x = 1]\n[[follower]]\n"), None, "a stray bracket");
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
