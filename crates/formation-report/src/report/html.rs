//! HTML text: escaping, JSON inside a `<script>` element, and SVG inlined in a
//! page.

use serde_json::Value;

/// `text` with `&`, `<`, `>`, `"` and `'` escaped, for HTML text and attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 16);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// JSON text that cannot end, or change the parsing of, the `<script>` element
/// holding it: `</` becomes `<\/`, any other `<` becomes `\u003c` (a `<` can only
/// be inside a JSON string, where both mean `<`).
pub(super) fn script_json(value: &Value) -> String {
    let text = value.to_string();
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, chars.peek()) {
            ('<', Some('/')) => out.push_str("<\\"),
            ('<', _) => out.push_str("\\u003c"),
            (c, _) => out.push(c),
        }
    }
    out
}

/// `svg` without a leading XML declaration or doctype.
pub(crate) fn inline_svg(svg: &str) -> &str {
    let mut s = svg.trim_start();
    loop {
        let skip = if s.starts_with("<?xml") {
            s.find("?>").map(|i| i + 2)
        } else if s.starts_with("<!DOCTYPE") || s.starts_with("<!doctype") {
            s.find('>').map(|i| i + 1)
        } else {
            None
        };
        match skip {
            Some(i) => s = s[i..].trim_start(),
            None => return s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{escape, inline_svg, script_json};
    use serde_json::json;

    #[test]
    fn text_and_json_cannot_break_out() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        let s = script_json(&json!({"a": "</script><!--"}));
        assert!(!s.contains("</") && !s.contains("<!--"), "{s}");
        let back: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back["a"], "</script><!--");
    }

    #[test]
    fn svg_declarations_are_dropped() {
        assert_eq!(
            inline_svg("<?xml version=\"1.0\"?>\n<!DOCTYPE svg>\n<svg/>"),
            "<svg/>"
        );
        assert_eq!(inline_svg("<svg/>"), "<svg/>");
    }
}
