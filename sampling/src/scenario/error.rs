//! What is wrong with a scenario, and where: [`ScenarioError`] (file, line,
//! key), TOML's own errors made into it, and the one lookup of keys in the
//! text, from the document's spans (a key's line; the key written on a
//! line; a value's byte range for splicing).

use std::ops::Range;

use thiserror::Error;

/// A scenario that cannot be used, with where and why.
#[derive(Debug, Error, PartialEq)]
#[error("{file}{}: {key}{}{message}", line.map(|l| format!(":{l}")).unwrap_or_default(), if key.is_empty() { "" } else { ": " })]
pub struct ScenarioError {
    /// The file (or `embedded:NAME`).
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// The dotted key, e.g. `body.inertia_kg_m2`; empty for a syntax error.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// The error at `key` (its line found in `text`; an index such as
/// `cells[2]` is dropped from the key, since the line is the key's). A key
/// that is not written (one that is required, say) is placed at the line
/// of the nearest table above it that is.
pub(super) fn at_key(text: &str, file: &str, key: &str, message: impl Into<String>) -> ScenarioError {
    let base = key.split('[').next().unwrap_or(key);
    let line = std::iter::successors(Some(base), |k| k.rsplit_once('.').map(|(table, _)| table))
        .find_map(|k| line_of_key(text, k));
    ScenarioError { file: file.into(), line, key: base.into(), message: message.into() }
}

/// A toml error as a [`ScenarioError`]: its line from the span, its key
/// from the message where serde names one.
pub(super) fn from_toml_error(e: &toml::de::Error, text: &str, file: &str) -> ScenarioError {
    let mut line = e.span().map(|s| line_of(text, s.start));
    let mut message = e.message().trim().to_string();
    // A bracket or brace left open runs into the next lines, and the parser
    // stops there: report the line that opened it.
    if let Some(open) = e.span().and_then(|s| unclosed_before(text, s.start)) {
        let stopped = line.unwrap_or(0);
        line = Some(line_of(text, open));
        let what = &text[open..open + 1];
        message = format!(
            "the `{what}` opened here is not closed (the parser stopped at line {stopped}: {message})"
        );
    }
    message = in_words(&message);
    if message.contains("invalid type: map") {
        message.push_str(" (this key takes a plain value, not levels or a distribution)");
    }
    if message.contains("did not match any variant of untagged enum Number") {
        message = "expected a number or { levels = [...] }".into();
    }
    if message.contains("did not match any variant of untagged enum Choice") {
        message = "expected a direction (x, y, z, d or [mx, my, mz]) or { levels = [...] }".into();
    }
    // serde names the offending field in backticks ("unknown field `foo`",
    // "missing field `bar`"): under the table it belongs to.
    let field = message.split('`').nth(1).filter(|_| message.contains("field")).unwrap_or("");
    let key = match line.and_then(|l| table_at_line(text, l)) {
        Some(table) if !field.is_empty() => format!("{table}.{field}"),
        _ => field.to_string(),
    };
    // A wrong value's key is the one assigned on its line, under its table.
    let key = if key.is_empty() { line.and_then(|l| key_on_line(text, l)).unwrap_or_default() } else { key };
    // A key given twice: the parser says only "duplicate key", and the text
    // does not parse for the key's path to be found; read off the lines.
    let (key, mut message) = match (key.is_empty() && message.starts_with("duplicate key"), line) {
        (true, Some(l)) => duplicate(text, l).unwrap_or((key, message)),
        _ => (key, message),
    };
    // A broken table header has no key: say which header it was.
    let header = line.and_then(|l| text.lines().nth(l - 1)).map(str::trim).filter(|h| h.starts_with('['));
    if let (true, Some(header)) = (key.is_empty(), header) {
        message.push_str(&format!(" (in the table header `{header}`)"));
    }
    ScenarioError { file: file.into(), line, key, message }
}

/// The key given twice at 1-based `line` and its message, from the lines
/// alone: `key = ...` under the nearest `[table]` above, or a `[table]`
/// header itself, with the line that gave it first.
fn duplicate(text: &str, line: usize) -> Option<(String, String)> {
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let here = *lines.get(line.checked_sub(1)?)?;
    let header_of = |l: &str| l.strip_prefix('[').map(|h| h.trim_matches(['[', ']']).trim().to_string());
    if let Some(table) = header_of(here) {
        let first = lines[..line - 1].iter().position(|l| header_of(l).as_deref() == Some(table.as_str()))?;
        let message = format!("the table [{table}] is given twice (first at line {})", first + 1);
        return Some((table, message));
    }
    let name = |l: &str| l.split_once('=').map(|(k, _)| k.trim().to_string()).filter(|k| !k.starts_with('#'));
    let key = name(here)?;
    let start = lines[..line - 1].iter().rposition(|l| header_of(l).is_some()).map_or(0, |h| h + 1);
    let table = start.checked_sub(1).and_then(|h| header_of(lines[h]));
    let first = (start..line - 1).find(|&i| name(lines[i]).as_deref() == Some(key.as_str()));
    let dotted = match &table {
        Some(t) if !t.starts_with("cells") => format!("{t}.{key}"),
        _ => key.clone(),
    };
    let message = match first {
        Some(i) => format!("is given twice (first at line {})", i + 1),
        None => "is given twice".to_string(),
    };
    Some((dotted, message))
}

/// The offset of the innermost `[` or `{` of a value still open at
/// `offset`, where a later line before `offset` starts a new assignment
/// (`key = ...`): then the bracket was never closed on its own lines. None
/// where every bracket is closed, or where the error lies inside a
/// multi-line array that is still going (its own line is the right one).
fn unclosed_before(text: &str, offset: usize) -> Option<usize> {
    let head = &text[..offset.min(text.len())];
    let mut open: Vec<usize> = Vec::new();
    let mut chars = head.char_indices().peekable();
    let mut line_start = true;
    while let Some((i, c)) = chars.next() {
        match c {
            '#' => {
                while chars.peek().is_some_and(|&(_, c)| c != '\n') {
                    chars.next();
                }
            }
            '"' | '\'' => {
                // A string on one line (a scenario has no multi-line strings
                // worth tracking here); an escaped quote stays inside.
                while let Some((_, d)) = chars.next() {
                    if d == '\\' && c == '"' {
                        chars.next();
                    } else if d == c || d == '\n' {
                        break;
                    }
                }
            }
            // A table header is no value: `[a]` or `[[a]]` at a line's start.
            '[' if line_start && open.is_empty() => {
                while chars.peek().is_some_and(|&(_, c)| c != '\n') {
                    chars.next();
                }
            }
            '[' | '{' => open.push(i),
            ']' | '}' => {
                open.pop();
            }
            _ => {}
        }
        line_start = c == '\n' || (line_start && c.is_whitespace());
    }
    let innermost = *open.last()?;
    // Through the end of the line where the parser stopped.
    let end = text[head.len()..].find('\n').map_or(text.len(), |n| head.len() + n);
    let after = text[innermost..end].split_once('\n')?.1;
    let assignment = |l: &str| {
        let l = l.trim_start();
        l.split_once('=').is_some_and(|(k, _)| {
            !k.trim().is_empty() && k.trim().chars().all(|c| c.is_alphanumeric() || "_-.\"".contains(c))
        })
    };
    after.lines().any(assignment).then_some(innermost)
}

/// One key of a document: its dotted path (`cells[0].body.inertia_kg_m2`),
/// where the key and its value are written, and what the value is.
struct Entry {
    path: String,
    key: Range<usize>,
    value: Range<usize>,
    /// A table opened by a header (`[a.b]`, `[[cells]]`), whose value span
    /// is the header itself.
    header: bool,
    /// A dotted key's implicit parent (`x` of `x.y = 1`), whose value is
    /// written nowhere of its own.
    implicit: bool,
    /// The value, when it is a string.
    string: Option<String>,
}

/// Every key of `text`, in the document's own parse (TOML's spans), with
/// the parser's best recovery where the text is broken, so that even a
/// syntax error's line has its key; None where `strict` and the text is
/// not TOML.
fn entries(text: &str, strict: bool) -> Option<Vec<Entry>> {
    use toml::de::{DeTable, DeValue};
    fn walk(table: &DeTable, text: &str, path: &str, out: &mut Vec<Entry>) {
        for (k, v) in table.iter() {
            let path =
                if path.is_empty() { k.get_ref().to_string() } else { format!("{path}.{}", k.get_ref()) };
            let (key, value) = (k.span(), v.span());
            let header = matches!(v.get_ref(), DeValue::Table(_) | DeValue::Array(_))
                && text.get(value.clone()).is_some_and(|t| t.starts_with('['))
                && !text.get(key.start..value.start).is_some_and(|t| t.contains('='));
            let string = v.get_ref().as_str().map(str::to_string);
            out.push(Entry { path: path.clone(), implicit: key == value, key, value, header, string });
            match v.get_ref() {
                DeValue::Table(t) => walk(t, text, &path, out),
                DeValue::Array(items) => {
                    for (i, item) in items.iter().enumerate() {
                        if let DeValue::Table(t) = item.get_ref() {
                            let path = format!("{path}[{i}]");
                            // A table of an array of tables (`[[cells]]`): a header.
                            if text.get(item.span()).is_some_and(|t| t.starts_with("[[")) {
                                let (key, value) = (item.span(), item.span());
                                let entry = Entry {
                                    path: path.clone(),
                                    key,
                                    value,
                                    header: true,
                                    implicit: false,
                                    string: None,
                                };
                                out.push(entry);
                            }
                            walk(t, text, &path, out);
                        }
                    }
                }
                _ => {}
            }
        }
    }
    let document = if strict { DeTable::parse(text).ok()? } else { DeTable::parse_recoverable(text).0 };
    let mut out = Vec::new();
    walk(document.get_ref(), text, "", &mut out);
    out.sort_by_key(|e| e.key.start);
    Some(out)
}

/// serde's message of a value of the wrong type or range, in the user's
/// words: `invalid value: integer `-8`, expected u64` is "expected a
/// whole number, 0 or more, got -8" (the Rust type names say nothing to
/// someone writing a scenario).
fn in_words(message: &str) -> String {
    let Some((got, expected)) = message.rsplit_once(", expected ") else {
        return message.to_string();
    };
    let wanted = match expected {
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => "a whole number, 0 or more",
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => "a whole number",
        "f32" | "f64" => "a number",
        _ => return message.to_string(),
    };
    let value = got
        .strip_prefix("invalid value: ")
        .or_else(|| got.strip_prefix("invalid type: "))
        .map(|g| g.trim_end_matches(" as i128").replace('`', ""))
        .map(|g| {
            g.strip_prefix("integer ").or_else(|| g.strip_prefix("floating point ")).unwrap_or(&g).to_string()
        });
    match value {
        Some(v) => format!("expected {wanted}, got {v}"),
        None => format!("expected {wanted}"),
    }
}

/// The 1-based line of byte `offset`.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// A path as a message names it: a cell's keys as the cell writes them
/// (its overrides of the base), without `cells[i].`.
fn as_written(path: &str) -> &str {
    match path.split_once("].") {
        Some((head, rest)) if head.starts_with("cells[") => rest,
        _ => path,
    }
}

/// The dotted key assigned on 1-based line `line` (`a.b.c` for `c = ...`
/// under `[a.b]`, or `b.c = ...` under `[a]`); a cell's keys as written.
fn key_on_line(text: &str, line: usize) -> Option<String> {
    let entries = entries(text, false)?;
    let on_line = |e: &&Entry| !e.header && !e.implicit && line_of(text, e.key.start) == line;
    entries.iter().find(on_line).map(|e| as_written(&e.path).to_string())
}

/// The table in force at 1-based line `line`: the last header at or above
/// it; none at the top level or in a `[[cells]]` table (whose keys are
/// overrides, written as the base's).
fn table_at_line(text: &str, line: usize) -> Option<String> {
    let entries = entries(text, false)?;
    let header = entries
        .iter()
        .filter(|e| e.header && line_of(text, e.value.start) <= line)
        .max_by_key(|e| e.value.start)?;
    (!header.path.starts_with("cells")).then(|| header.path.clone())
}

/// Where in `text` the value of `key` under `[table]` is written (its byte
/// range), and the value itself when it is a string: what splicing that
/// one value needs. None when the text is not TOML or has no such key.
pub fn value_span(text: &str, table: &str, key: &str) -> Option<(Range<usize>, Option<String>)> {
    let path = format!("{table}.{key}");
    entries(text, true)?.into_iter().find(|e| e.path == path).map(|e| (e.value, e.string))
}

/// The 1-based line where the dotted key `a.b.c` is set: the line of
/// `c = ...` after the header `[a.b]`, or of `b.c = ...` after `[a]`, or of
/// the header `[a.b.c]` itself (the first, for an array of tables).
pub fn line_of_key(text: &str, dotted: &str) -> Option<usize> {
    let entries = entries(text, false)?;
    let key = entries
        .iter()
        .find(|e| e.path == dotted && (!e.implicit || e.header))
        .or_else(|| entries.iter().find(|e| e.path == dotted))?;
    Some(line_of(text, if key.header { key.value.start } else { key.key.start }))
}
