//! Escaping for HTML text and for inline `<script>` elements.

/// Escapes text for HTML element content and attribute values.
pub(crate) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// Makes serialised JSON safe inside `<script type="application/json">`:
/// `</` becomes `<\/` (so no `</script` closes the element) and `<!--`
/// becomes `\u003c!--` (so the parser never enters the escaped state). Both
/// only occur inside JSON strings, where the replacements mean the same.
pub(crate) fn escape_json_for_script(json: &str) -> String {
    json.replace("<!--", "\\u003c!--").replace("</", "<\\/")
}

/// Replaces every `</script` (any case) in JavaScript source by `<\/script`,
/// which means the same inside string, template and regex literals, the only
/// places it can occur in valid code.
pub(crate) fn escape_js_for_script(js: &str) -> String {
    let needle = b"</script";
    let bytes = js.as_bytes();
    let mut out = String::with_capacity(js.len());
    let mut last = 0;
    let mut i = 0;
    while i + needle.len() <= bytes.len() {
        if bytes[i] == b'<' && bytes[i..i + needle.len()].eq_ignore_ascii_case(needle) {
            out.push_str(&js[last..i]);
            out.push_str("<\\/");
            last = i + 2;
            i += needle.len();
        } else {
            i += 1;
        }
    }
    out.push_str(&js[last..]);
    out
}
