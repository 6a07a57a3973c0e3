//! Finding the line a key is written on, so that every diagnostic can point at it: from the
//! spans of the TOML parser, which knows every key (a `key = value` inside a multi-line string
//! is text, not a key, to it).

use toml::de::{DeTable, DeValue};

/// 1-based line of a byte offset.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The line that defines the dotted `path` (array elements written `name[i]`), or, when the key
/// itself is absent, the line of its nearest written ancestor. None for a text that is not TOML
/// (its parse error has its own line) or a path of which nothing is written.
pub fn key_line(text: &str, path: &str) -> Option<usize> {
    key_offset(text, path).map(|o| line_of_offset(text, o))
}

/// The byte offset of `path`'s key as `key_line` finds it.
pub fn key_offset(text: &str, path: &str) -> Option<usize> {
    key_span(text, path).map(|s| s.start)
}

/// `err` pointed at `path`'s key in `text` (line, column and caret), or left as it is where the
/// key, or anything above it, is not written.
pub fn at_key(err: crate::error::InputError, text: &str, path: &str) -> crate::error::InputError {
    match key_span(text, path) {
        Some(span) => err.span(text, span),
        None => err,
    }
}

/// The bytes of `path`'s key (or of its nearest written ancestor).
pub fn key_span(text: &str, path: &str) -> Option<std::ops::Range<usize>> {
    let doc = DeTable::parse(text).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut found = None;
    let parts = normalise(path);
    let mut i = 0;
    while i < parts.len() {
        let Some((key, value)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == parts[i])
        else {
            break;
        };
        found = Some(key.span());
        let mut value = value;
        // `name[k]`: the k-th element of an array (of tables or of values).
        while let Some(k) = parts.get(i + 1).and_then(|p| index_of(p)) {
            let DeValue::Array(items) = value.get_ref() else {
                break;
            };
            let Some(item) = items.get(k) else {
                break;
            };
            // An element of an array of tables spans from its `[[...]]` header.
            found = Some(item.span());
            value = item;
            i += 1;
        }
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ => break,
        }
        i += 1;
    }
    found
}

fn index_of(part: &str) -> Option<usize> {
    part.strip_prefix('[')?.strip_suffix(']')?.parse().ok()
}

fn split_key(k: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for c in k.trim().chars() {
        match c {
            '"' | '\'' => quoted = !quoted,
            '.' if !quoted => parts.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    parts.push(cur.trim().to_string());
    parts
}

/// `stages[1]` becomes two components, `stages` and `[1]`, so that paths compare part by part.
fn normalise(path: &str) -> Vec<String> {
    let mut out = Vec::new();
    for p in split_key(path) {
        let mut rest = p.as_str();
        while let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(rest[..i].to_string());
            }
            let end = rest[i..].find(']').map_or(rest.len(), |j| i + j + 1);
            out.push(rest[i..end].to_string());
            rest = &rest[end..];
        }
        if !rest.is_empty() {
            out.push(rest.to_string());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "[study]\nname = \"x\"\nduration_s = 3\n\n[[drivetrain.stages]]\nkind = \"a\"\n\n[[drivetrain.stages]]\nteeth_sun = 19 # c\n[turbine]\naero = { model = \"cq_table\", file = \"f\" }\n";

    #[test]
    fn finds_keys_tables_and_array_elements() {
        assert_eq!(key_line(DOC, "study.duration_s"), Some(3));
        assert_eq!(key_line(DOC, "study.missing"), Some(1));
        assert_eq!(key_line(DOC, "drivetrain.stages[1].teeth_sun"), Some(9));
        assert_eq!(key_line(DOC, "drivetrain.stages[0].kind"), Some(6));
        assert_eq!(key_line(DOC, "turbine.aero.file"), Some(11));
        assert_eq!(line_of_offset(DOC, 0), 1);
    }

    #[test]
    fn a_key_inside_a_multi_line_string_is_text() {
        // The scanner this replaced took line 3 for the key; the parser knows it is a string.
        let doc =
            "[study]\ndescription = \"\"\"\nseeds = 4\n\"\"\"\n\n[matrix]\nseeds = \"many\"\n";
        assert_eq!(key_line(doc, "matrix.seeds"), Some(7));
        let span = key_span(doc, "matrix.seeds").unwrap();
        assert_eq!(&doc[span], "seeds");
        // Array of values: the element itself.
        let doc = "[matrix]\nwind_speeds_mps = [\n  8,\n  -1,\n]\n";
        assert_eq!(key_line(doc, "matrix.wind_speeds_mps[1]"), Some(4));
    }
}
