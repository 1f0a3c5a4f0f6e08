//! Documents as data: a title over headings, paragraphs, quotations, bulleted
//! lists, tables and figures, written as GitHub-flavoured Markdown (figures as
//! PNG images beside it) or as one self-contained HTML page (figures as inline
//! SVG), from the same blocks.
//!
//! Text is given plain and escaped on the way out: a `*`, `_` or `<` in a
//! [`Inline::Text`] is printed, not interpreted, in both forms. A line break in
//! inline text or a table cell is a space.

use crate::figures::SvgFigure;
use crate::report::{document_page, escape, inline_svg};
use std::collections::BTreeSet;
use std::fmt::Write as _;

/// Inline text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Inline {
    /// Plain text.
    Text(String),
    /// Code, in a monospace font.
    Code(String),
    /// Strongly emphasised text (bold).
    Strong(String),
    /// Emphasised text (italic).
    Emph(String),
    /// A hyperlink.
    Link {
        /// The text shown.
        text: String,
        /// Where it leads: a URL, a relative path, or `#id` of a heading.
        href: String,
    },
}

/// A block of a document.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Block {
    /// A section heading, under the document's title.
    Heading {
        /// 1 (a section) to 4; others are taken as the nearest of those. Level
        /// `n` is Markdown's `n + 1` hashes and HTML's `<h{n + 1}>`, the title
        /// being the only level-0 heading.
        level: u8,
        /// The HTML anchor: a non-empty run of `a-z`, `0-9` and `-`, unique in
        /// the document.
        id: String,
        /// The heading's text.
        text: String,
    },
    /// A paragraph.
    Paragraph(Vec<Inline>),
    /// A short quotation.
    Quote(Vec<Inline>),
    /// A bulleted list, one entry per item.
    List(Vec<Vec<Inline>>),
    /// A table. Rows shorter than the widest row (or the header) are padded
    /// with empty cells.
    Table {
        /// The column names.
        header: Vec<String>,
        /// Whether each column is right-aligned (numbers); missing entries are
        /// left-aligned.
        right: Vec<bool>,
        /// The cells, row by row.
        rows: Vec<Vec<String>>,
    },
    /// A figure drawn beside the document.
    Figure {
        /// The figure's file stem (a [`Chart`](crate::figures::Chart)'s name).
        name: String,
        /// Shown under the figure, and its Markdown image's alternative text.
        caption: String,
    },
}

/// A document: a title over blocks.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Document {
    /// The title: Markdown's `#` heading, HTML's `<h1>` and `<title>`.
    pub title: String,
    /// The content, in order.
    pub blocks: Vec<Block>,
}

/// Why a document cannot be written as HTML.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DocumentError {
    /// A figure block names a figure whose SVG was not given.
    #[error("no SVG was given for figure {name:?}")]
    MissingFigure {
        /// The figure's name.
        name: String,
    },
    /// A heading's id is empty or holds other characters than `a-z`, `0-9`
    /// and `-`.
    #[error("heading id {id:?} is not a non-empty run of a-z, 0-9 and '-'")]
    BadId {
        /// The id.
        id: String,
    },
    /// Two headings have the same id.
    #[error("two headings have the id {id:?}")]
    DuplicateId {
        /// The id.
        id: String,
    },
}

impl Document {
    /// The document as GitHub-flavoured Markdown: `# title`, then the blocks
    /// separated by one blank line, ending with exactly one newline; the same
    /// document gives the same bytes.
    ///
    /// A figure becomes `![caption](<image_dir>/<name>.png)` and, after a
    /// blank line, its caption in italics; an empty `image_dir` is the
    /// Markdown file's own folder. Empty paragraphs, quotations, lists and
    /// tables (without columns) are left out. Headings carry no anchor of
    /// their own: GitHub derives one from the heading's text.
    pub fn markdown(&self, image_dir: &str) -> String {
        let mut parts = vec![md_heading(0, &self.title)];
        let mut previous_list = None;
        for block in &self.blocks {
            let bullet = match (block, previous_list) {
                // Two lists in a row would merge into one: the second gets
                // the other bullet.
                (Block::List(_), Some('-')) => '*',
                _ => '-',
            };
            let Some(text) = md_block(block, image_dir, bullet) else {
                continue;
            };
            previous_list = matches!(block, Block::List(_)).then_some(bullet);
            parts.push(text);
        }
        let mut out = parts.join("\n\n");
        out.push('\n');
        out
    }

    /// The document as one self-contained HTML page (the reports' stylesheet,
    /// no script), each figure's SVG inlined from the first of `svgs` of its
    /// name. Headings have their `id`; right-aligned table columns the class
    /// `num`.
    ///
    /// A figure missing from `svgs`, or a heading id that is malformed or
    /// repeated, is an error.
    pub fn html(&self, svgs: &[SvgFigure]) -> Result<String, DocumentError> {
        check_ids(&self.blocks)?;
        let mut body = String::from("<header class=\"page-header\">\n");
        let _ = writeln!(body, "<h1>{}</h1>", escape(&self.title));
        body.push_str("</header>\n<main>\n<article class=\"card document\">\n");
        for block in &self.blocks {
            html_block(&mut body, block, svgs)?;
        }
        body.push_str("</article>\n</main>\n");
        Ok(document_page(&self.title, &body))
    }
}

/// Whether `inlines` show nothing (no link, only blank text).
fn blank(inlines: &[Inline]) -> bool {
    inlines.iter().all(|inline| match inline {
        Inline::Text(s) | Inline::Code(s) | Inline::Strong(s) | Inline::Emph(s) => {
            s.trim().is_empty()
        }
        Inline::Link { .. } => false,
    })
}

/// A heading's level, in 1..=4.
fn level(level: u8) -> usize {
    usize::from(level.clamp(1, 4))
}

// Markdown.

fn md_block(block: &Block, image_dir: &str, bullet: char) -> Option<String> {
    match block {
        Block::Heading { level: l, text, .. } => Some(md_heading(level(*l), text)),
        Block::Paragraph(inlines) if !blank(inlines) => Some(md_line(inlines)),
        Block::Quote(inlines) if !blank(inlines) => Some(format!("> {}", md_line(inlines))),
        Block::List(items) if !items.is_empty() => {
            let lines: Vec<String> = items
                .iter()
                .map(|item| {
                    let line = md_line(item);
                    if line.is_empty() {
                        bullet.to_string()
                    } else {
                        format!("{bullet} {line}")
                    }
                })
                .collect();
            Some(lines.join("\n"))
        }
        Block::Table {
            header,
            right,
            rows,
        } => md_table(header, right, rows),
        Block::Figure { name, caption } => Some(md_figure(name, caption, image_dir)),
        Block::Paragraph(_) | Block::Quote(_) | Block::List(_) => None,
    }
}

/// A heading of `level` (0 the title) as `level + 1` hashes.
fn md_heading(level: usize, text: &str) -> String {
    let hashes = "#".repeat(level + 1);
    let mut text = md_text(flatten(text).trim());
    // A trailing run of `#` would be taken as a closing sequence.
    if text.ends_with('#') {
        let at = text.trim_end_matches('#').len();
        text.insert(at, '\\');
    }
    if text.is_empty() {
        hashes
    } else {
        format!("{hashes} {text}")
    }
}

/// `inlines` on one line, trimmed, its start escaped where it would begin
/// another block.
fn md_line(inlines: &[Inline]) -> String {
    let inlines = coalesce(inlines);
    let strong_at = |k: Option<usize>| {
        k.and_then(|k| inlines.get(k))
            .is_some_and(|i| matches!(i, Inline::Strong(_)))
    };
    let mut out = String::new();
    for (k, inline) in inlines.iter().enumerate() {
        match inline {
            Inline::Text(s) => out.push_str(&md_text(&flatten(s))),
            Inline::Code(s) => out.push_str(&md_code(s)),
            Inline::Strong(s) => out.push_str(&md_delimited(s, "**")),
            // `*` against a strong's `**` would make one run of three.
            Inline::Emph(s) if strong_at(k.checked_sub(1)) || strong_at(Some(k + 1)) => {
                out.push_str(&md_delimited(s, "_"));
            }
            Inline::Emph(s) => out.push_str(&md_delimited(s, "*")),
            Inline::Link { text, href } => {
                // `!` just before would make the link an image.
                if out.ends_with('!') {
                    out.pop();
                    out.push_str("\\!");
                }
                let _ = write!(
                    out,
                    "[{}]({})",
                    md_text(&flatten(text)),
                    md_destination(href)
                );
            }
        }
    }
    escape_line_start(out.trim())
}

/// `inlines` with neighbours of the same kind (but links) joined: two code
/// spans, or two emphases, side by side would run their delimiters together.
fn coalesce(inlines: &[Inline]) -> Vec<Inline> {
    let mut out: Vec<Inline> = Vec::with_capacity(inlines.len());
    for inline in inlines {
        match (out.last_mut(), inline) {
            (Some(Inline::Text(a)), Inline::Text(b))
            | (Some(Inline::Code(a)), Inline::Code(b))
            | (Some(Inline::Strong(a)), Inline::Strong(b))
            | (Some(Inline::Emph(a)), Inline::Emph(b)) => a.push_str(b),
            _ => out.push(inline.clone()),
        }
    }
    out
}

/// Line breaks as spaces.
fn flatten(text: &str) -> String {
    text.replace("\r\n", " ").replace(['\r', '\n'], " ")
}

/// `text` with a backslash before each character that Markdown would
/// interpret inside a line: `\`, `` ` ``, `*`, `_`, `[`, `]`, `<`, `~`, and an
/// `&` that begins an entity.
fn md_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    for (i, c) in text.char_indices() {
        let special = match c {
            '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '~' => true,
            '&' => begins_entity(&text[i + 1..]),
            _ => false,
        };
        if special {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// Whether `rest`, just after an `&`, reads as the rest of an entity
/// (`amp;`, `#38;`, `#x26;`).
fn begins_entity(rest: &str) -> bool {
    let name: String = rest
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '#')
        .take(33)
        .collect();
    !name.is_empty() && name.len() <= 32 && rest[name.len()..].starts_with(';')
}

/// `line` with a backslash where its start would begin a heading, a
/// quotation, a list item or a thematic break.
fn escape_line_start(line: &str) -> String {
    let after = |n: usize| line[n..].chars().next();
    let ends_marker = |c: Option<char>| c.is_none_or(char::is_whitespace);
    let hashes = line.len() - line.trim_start_matches('#').len();
    let digits = line.len() - line.trim_start_matches(|c: char| c.is_ascii_digit()).len();
    // A heading, a quotation, a bullet, or a thematic break of `-`.
    let block_marker = ((1..=6).contains(&hashes) && ends_marker(after(hashes)))
        || line.starts_with('>')
        || ((line.starts_with('-') || line.starts_with('+')) && ends_marker(after(1)))
        || (line.starts_with('-')
            && line.chars().all(|c| c == '-' || c == ' ' || c == '\t')
            && line.matches('-').count() >= 3);
    // An ordered list's number.
    let number = (1..=9).contains(&digits)
        && matches!(after(digits), Some('.' | ')'))
        && ends_marker(after(digits + 1));
    let escape_at = if block_marker {
        Some(0)
    } else if number {
        Some(digits)
    } else {
        None
    };
    let mut out = line.to_owned();
    if let Some(at) = escape_at {
        out.insert(at, '\\');
    }
    out
}

/// A code span, its fence one backtick longer than the longest run of
/// backticks in `code`.
fn md_code(code: &str) -> String {
    let code = flatten(code);
    if code.is_empty() {
        return String::new();
    }
    let mut longest = 0;
    let mut run = 0;
    for c in code.chars() {
        run = if c == '`' { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    let fence = "`".repeat(longest + 1);
    // One space each side is stripped: pad when the code begins or ends with
    // a backtick, or has spaces on both sides.
    let pad = code.starts_with('`')
        || code.ends_with('`')
        || (code.starts_with(' ') && code.ends_with(' ') && !code.trim().is_empty());
    let space = if pad { " " } else { "" };
    format!("{fence}{space}{code}{space}{fence}")
}

/// `text` between `delimiter`s, its outer spaces outside them (a delimiter
/// next to a space would not count); blank text as it is.
fn md_delimited(text: &str, delimiter: &str) -> String {
    let flat = flatten(text);
    let core = flat.trim();
    if core.is_empty() {
        return flat;
    }
    let start = flat.len() - flat.trim_start().len();
    let end = start + core.len();
    format!(
        "{}{delimiter}{}{delimiter}{}",
        &flat[..start],
        md_text(core),
        &flat[end..]
    )
}

/// A link's destination: as it is when plain, else between `<` and `>`.
fn md_destination(href: &str) -> String {
    let plain = href
        .chars()
        .all(|c| !(c.is_whitespace() || c.is_control() || "<>()\\".contains(c)));
    if plain {
        return href.to_owned();
    }
    let mut out = String::from("<");
    for c in href.chars() {
        match c {
            '<' | '>' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            '\n' => out.push_str("%0A"),
            '\r' => out.push_str("%0D"),
            c => out.push(c),
        }
    }
    out.push('>');
    out
}

/// The number of columns of a table: of its header or its widest row.
fn columns(header: &[String], rows: &[Vec<String>]) -> usize {
    rows.iter().map(Vec::len).fold(header.len(), usize::max)
}

fn md_table(header: &[String], right: &[bool], rows: &[Vec<String>]) -> Option<String> {
    let n = columns(header, rows);
    if n == 0 {
        return None;
    }
    let row = |cells: &[String]| -> String {
        let cells: Vec<String> = (0..n)
            .map(|k| {
                let cell = cells.get(k).map_or("", String::as_str);
                md_text(flatten(cell).trim()).replace('|', "\\|")
            })
            .collect();
        format!("| {} |", cells.join(" | "))
    };
    let mut lines = vec![row(header)];
    let rule: Vec<&str> = (0..n)
        .map(|k| {
            if right.get(k).copied().unwrap_or(false) {
                "---:"
            } else {
                "---"
            }
        })
        .collect();
    lines.push(format!("| {} |", rule.join(" | ")));
    lines.extend(rows.iter().map(|cells| row(cells)));
    Some(lines.join("\n"))
}

fn md_figure(name: &str, caption: &str, image_dir: &str) -> String {
    let dir = image_dir.trim_end_matches('/');
    let path = match (dir.is_empty(), image_dir.is_empty()) {
        (false, _) => format!("{dir}/{name}.png"),
        (true, true) => format!("{name}.png"),
        // The root folder.
        (true, false) => format!("/{name}.png"),
    };
    let alt = md_text(flatten(caption).trim());
    let mut out = format!("![{alt}]({})", md_destination(&path));
    let caption = md_delimited(caption, "*");
    let caption = caption.trim();
    if !caption.is_empty() {
        let _ = write!(out, "\n\n{caption}");
    }
    out
}

// HTML.

/// Every heading id well formed and used once.
fn check_ids(blocks: &[Block]) -> Result<(), DocumentError> {
    let mut seen = BTreeSet::new();
    for block in blocks {
        let Block::Heading { id, .. } = block else {
            continue;
        };
        let well_formed = !id.is_empty()
            && id
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
        if !well_formed {
            return Err(DocumentError::BadId { id: id.clone() });
        }
        if !seen.insert(id.as_str()) {
            return Err(DocumentError::DuplicateId { id: id.clone() });
        }
    }
    Ok(())
}

fn html_inlines(inlines: &[Inline]) -> String {
    let mut out = String::new();
    for inline in inlines {
        match inline {
            Inline::Text(s) => out.push_str(&escape(s)),
            Inline::Code(s) => {
                let _ = write!(out, "<code>{}</code>", escape(s));
            }
            Inline::Strong(s) => {
                let _ = write!(out, "<strong>{}</strong>", escape(s));
            }
            Inline::Emph(s) => {
                let _ = write!(out, "<em>{}</em>", escape(s));
            }
            Inline::Link { text, href } => {
                let _ = write!(out, "<a href=\"{}\">{}</a>", escape(href), escape(text));
            }
        }
    }
    out.trim().to_owned()
}

fn html_block(out: &mut String, block: &Block, svgs: &[SvgFigure]) -> Result<(), DocumentError> {
    match block {
        Block::Heading { level: l, id, text } => {
            let h = level(*l) + 1;
            let _ = writeln!(out, "<h{h} id=\"{}\">{}</h{h}>", escape(id), escape(text));
        }
        Block::Paragraph(inlines) if !blank(inlines) => {
            let _ = writeln!(out, "<p>{}</p>", html_inlines(inlines));
        }
        Block::Quote(inlines) if !blank(inlines) => {
            let _ = writeln!(
                out,
                "<blockquote><p>{}</p></blockquote>",
                html_inlines(inlines)
            );
        }
        Block::List(items) if !items.is_empty() => {
            out.push_str("<ul>\n");
            for item in items {
                let _ = writeln!(out, "<li>{}</li>", html_inlines(item));
            }
            out.push_str("</ul>\n");
        }
        Block::Paragraph(_) | Block::Quote(_) | Block::List(_) => {}
        Block::Table {
            header,
            right,
            rows,
        } => html_table(out, header, right, rows),
        Block::Figure { name, caption } => {
            let svg = svgs
                .iter()
                .find(|s| s.name == *name)
                .ok_or_else(|| DocumentError::MissingFigure { name: name.clone() })?;
            let _ = writeln!(
                out,
                "<figure class=\"figure\">\n<div class=\"svg\">{}</div>",
                inline_svg(&svg.svg)
            );
            if !caption.trim().is_empty() {
                let _ = writeln!(out, "<figcaption>{}</figcaption>", escape(caption));
            }
            out.push_str("</figure>\n");
        }
    }
    Ok(())
}

fn html_table(out: &mut String, header: &[String], right: &[bool], rows: &[Vec<String>]) {
    let n = columns(header, rows);
    if n == 0 {
        return;
    }
    let class = |k: usize| {
        if right.get(k).copied().unwrap_or(false) {
            " class=\"num\""
        } else {
            ""
        }
    };
    let cell = |cells: &[String], k: usize| escape(cells.get(k).map_or("", String::as_str));
    out.push_str("<div class=\"wide\"><table class=\"metrics\">\n<thead><tr>");
    for k in 0..n {
        let _ = write!(
            out,
            "<th scope=\"col\"{}>{}</th>",
            class(k),
            cell(header, k)
        );
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in rows {
        out.push_str("<tr>");
        for k in 0..n {
            let _ = write!(out, "<td{}>{}</td>", class(k), cell(row, k));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table></div>\n");
}

#[cfg(test)]
mod tests {
    use super::{Block, Document, DocumentError, Inline};
    use crate::figures::SvgFigure;

    fn text(s: &str) -> Inline {
        Inline::Text(s.to_owned())
    }

    fn strings(cells: &[&str]) -> Vec<String> {
        cells.iter().map(|&s| s.to_owned()).collect()
    }

    fn every_block() -> Document {
        Document {
            title: "Reproduction report".to_owned(),
            blocks: vec![
                Block::Heading {
                    level: 1,
                    id: "summary".to_owned(),
                    text: "Summary".to_owned(),
                },
                Block::Paragraph(vec![
                    text("The run "),
                    Inline::Code("line_rk4".to_owned()),
                    text(" is "),
                    Inline::Strong("stable".to_owned()),
                    text(", "),
                    Inline::Emph("as claimed".to_owned()),
                    text(" in "),
                    Inline::Link {
                        text: "the paper".to_owned(),
                        href: "https://example.invalid/paper".to_owned(),
                    },
                    text("."),
                ]),
                Block::Quote(vec![text("E(t) converges to zero.")]),
                Block::Heading {
                    level: 2,
                    id: "results".to_owned(),
                    text: "Results".to_owned(),
                },
                Block::List(vec![
                    vec![text("first")],
                    vec![Inline::Strong("second".to_owned()), text(" item")],
                ]),
                Block::Table {
                    header: strings(&["run", "E (m)"]),
                    right: vec![false, true],
                    rows: vec![strings(&["line", "0.01"]), strings(&["circle", "0.2"])],
                },
                Block::Figure {
                    name: "convergence".to_owned(),
                    caption: "Error against step".to_owned(),
                },
            ],
        }
    }

    #[test]
    fn every_block_as_markdown() {
        let expected = "\
# Reproduction report

## Summary

The run `line_rk4` is **stable**, *as claimed* in [the paper](https://example.invalid/paper).

> E(t) converges to zero.

### Results

- first
- **second** item

| run | E (m) |
| --- | ---: |
| line | 0.01 |
| circle | 0.2 |

![Error against step](figures/convergence.png)

*Error against step*
";
        let doc = every_block();
        assert_eq!(doc.markdown("figures"), expected);
        assert_eq!(doc.markdown("figures/"), expected);
        assert_eq!(doc.markdown("figures"), doc.markdown("figures"));
    }

    #[test]
    fn markdown_escapes_what_it_would_interpret() {
        let doc = Document {
            title: "a_b *c*".to_owned(),
            blocks: vec![
                Block::Paragraph(vec![
                    text("2*3 = x_1 <b> `q` \\ [l] ~s~ &amp; R&D |"),
                    Inline::Code("a`b".to_owned()),
                    text(" "),
                    Inline::Code("``x".to_owned()),
                    Inline::Strong(" bold ".to_owned()),
                    text("!"),
                    Inline::Link {
                        text: "a]b".to_owned(),
                        href: "dir/my file (1).png".to_owned(),
                    },
                ]),
                Block::Paragraph(vec![
                    Inline::Code("a".to_owned()),
                    Inline::Code("b".to_owned()),
                    Inline::Strong("s".to_owned()),
                    Inline::Emph("e".to_owned()),
                    Inline::Emph("f".to_owned()),
                ]),
                Block::Paragraph(vec![text("# not a heading")]),
                Block::Paragraph(vec![text("2. not a list\nbut one line")]),
                Block::Quote(vec![text("- not a list")]),
                Block::List(vec![vec![text("> not a quote")], vec![]]),
                Block::List(vec![vec![text("another list")]]),
                Block::Paragraph(vec![text("  ")]),
                Block::Heading {
                    level: 9,
                    id: "deep".to_owned(),
                    text: "C #".to_owned(),
                },
                Block::Table {
                    header: strings(&["a|b"]),
                    right: Vec::new(),
                    rows: vec![strings(&["x_|`y`", "extra"])],
                },
                Block::Table {
                    header: Vec::new(),
                    right: Vec::new(),
                    rows: Vec::new(),
                },
                Block::Figure {
                    name: "f".to_owned(),
                    caption: String::new(),
                },
            ],
        };
        let expected = "\
# a\\_b \\*c\\*

2\\*3 = x\\_1 \\<b> \\`q\\` \\\\ \\[l\\] \\~s\\~ \\&amp; R&D |``a`b`` ``` ``x ``` **bold** \\![a\\]b](<dir/my file (1).png>)

`ab`**s**_ef_

\\# not a heading

2\\. not a list but one line

> \\- not a list

- \\> not a quote
-

* another list

##### C \\#

| a\\|b |  |
| --- | --- |
| x\\_\\|\\`y\\` | extra |

![](f.png)
";
        assert_eq!(doc.markdown(""), expected);
    }

    fn figure(name: &str) -> SvgFigure {
        SvgFigure {
            name: name.to_owned(),
            title: "A figure".to_owned(),
            svg: "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n\
                  <svg xmlns=\"http://www.w3.org/2000/svg\"><text>drawn</text></svg>"
                .to_owned(),
        }
    }

    #[test]
    fn every_block_as_html() {
        let mut doc = every_block();
        doc.blocks
            .push(Block::Paragraph(vec![text("<script>alert(1)</script>")]));
        let html = doc.html(&[figure("other"), figure("convergence")]).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>"), "{html}");
        assert!(html.ends_with("</html>\n"));
        assert!(html.contains("<title>Reproduction report</title>"));
        assert!(html.contains("<h1>Reproduction report</h1>"));
        assert!(html.contains("<h2 id=\"summary\">Summary</h2>"));
        assert!(html.contains("<h3 id=\"results\">Results</h3>"));
        assert!(html.contains(
            "<p>The run <code>line_rk4</code> is <strong>stable</strong>, <em>as claimed</em> \
             in <a href=\"https://example.invalid/paper\">the paper</a>.</p>"
        ));
        assert!(html.contains("<blockquote><p>E(t) converges to zero.</p></blockquote>"));
        assert!(html.contains("<li><strong>second</strong> item</li>"));
        assert!(html.contains("<table class=\"metrics\">"));
        assert!(html.contains("<th scope=\"col\" class=\"num\">E (m)</th>"));
        assert!(html.contains("<tr><td>circle</td><td class=\"num\">0.2</td></tr>"));
        assert!(html.contains(
            "<div class=\"svg\"><svg xmlns=\"http://www.w3.org/2000/svg\"><text>drawn</text></svg></div>"
        ));
        assert!(html.contains("<figcaption>Error against step</figcaption>"));
        assert!(!html.contains("<?xml"));
        assert!(html.contains("<p>&lt;script&gt;alert(1)&lt;/script&gt;</p>"));
        // No script of any kind.
        assert!(!html.contains("<script"), "{html}");
        assert!(!html.contains("script-src"));
        assert!(!html.contains("run-data"));
        assert_eq!(
            html,
            doc.html(&[figure("other"), figure("convergence")]).unwrap()
        );
    }

    #[test]
    fn a_missing_figure_is_an_error_naming_it() {
        let err = every_block().html(&[figure("other")]).unwrap_err();
        assert_eq!(
            err,
            DocumentError::MissingFigure {
                name: "convergence".to_owned()
            }
        );
        assert!(err.to_string().contains("\"convergence\""), "{err}");
    }

    #[test]
    fn heading_ids_are_checked() {
        let heading = |id: &str| Block::Heading {
            level: 1,
            id: id.to_owned(),
            text: "x".to_owned(),
        };
        for bad in ["", "Upper", "a b", "a\"b", "é"] {
            let doc = Document {
                title: String::new(),
                blocks: vec![heading(bad)],
            };
            assert_eq!(
                doc.html(&[]),
                Err(DocumentError::BadId { id: bad.to_owned() })
            );
        }
        let doc = Document {
            title: String::new(),
            blocks: vec![heading("a-1"), heading("b"), heading("a-1")],
        };
        assert_eq!(
            doc.html(&[]),
            Err(DocumentError::DuplicateId {
                id: "a-1".to_owned()
            })
        );
    }
}
