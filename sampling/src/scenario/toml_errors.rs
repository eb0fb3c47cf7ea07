//! TOML errors as [`ScenarioError`]s with file, line and key; finding the
//! line of a dotted key; merging a cell's keys into the base.

use super::format::ScenarioError;

/// A toml error as a [`ScenarioError`]: its line from the span, its key
/// from the message where serde names one.
pub(super) fn from_toml_error(e: &toml::de::Error, text: &str, file: &str) -> ScenarioError {
    let line_of = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
    let mut line = e.span().map(|s| line_of(s.start));
    let mut message = e.message().trim().to_string();
    // A bracket or brace left open runs into the next lines, and the parser
    // stops there: report the line that opened it.
    if let Some(open) = e.span().and_then(|s| unclosed_before(text, s.start)) {
        let stopped = line.unwrap_or(0);
        line = Some(line_of(open));
        let what = &text[open..open + 1];
        message = format!(
            "the `{what}` opened here is not closed (the parser stopped at line {stopped}: {message})"
        );
    }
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
    let key =
        if key.is_empty() { line.and_then(|l| dotted_key_on_line(text, l)).unwrap_or_default() } else { key };
    // A broken table header has no key: say which header it was.
    let header = line.and_then(|l| text.lines().nth(l - 1)).map(str::trim).filter(|h| h.starts_with('['));
    if let (true, Some(header)) = (key.is_empty(), header) {
        message.push_str(&format!(" (in the table header `{header}`)"));
    }
    ScenarioError { file: file.into(), line, key, message }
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

/// The dotted key assigned on 1-based line `line`: the table header in
/// force there (`[a.b]`; none for `[[cells]]`) and the key on the line.
fn dotted_key_on_line(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let key = key_on_line(lines.get(line - 1)?)?;
    let header = lines[..line - 1].iter().rev().find_map(|l| {
        let l = l.split('#').next().unwrap_or("").trim();
        l.strip_prefix('[').and_then(|h| h.strip_suffix(']')).map(str::trim)
    });
    Some(match header {
        Some(h) if !h.starts_with('[') => format!("{h}.{key}"),
        _ => key,
    })
}

/// The table (`a.b`) in force at 1-based line `line`: the header on that
/// line or the last one above it; none at the top level or in `[[cells]]`.
fn table_at_line(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let header = lines[..line.min(lines.len())].iter().rev().find_map(|l| {
        let l = l.split('#').next().unwrap_or("").trim();
        l.strip_prefix('[').and_then(|h| h.strip_suffix(']')).map(str::trim)
    })?;
    (!header.starts_with('[')).then(|| header.to_string())
}

/// The key assigned on a line of TOML (`key = ...`), if any.
pub(super) fn key_on_line(line: &str) -> Option<String> {
    let (k, _) = line.split_once('=')?;
    let k = k.trim();
    (!k.is_empty() && !k.starts_with('#') && !k.starts_with('[')).then(|| k.to_string())
}

/// Where in `text` the value of `key` under `[table]` is written (its byte
/// range), and the value itself when it is a string: what splicing that
/// one value needs. None when the text is not TOML or has no such key.
pub fn value_span(text: &str, table: &str, key: &str) -> Option<(std::ops::Range<usize>, Option<String>)> {
    let document = toml::de::DeTable::parse(text).ok()?;
    let section = document.get_ref().get(table)?.get_ref().as_table()?;
    let value = section.get(key)?;
    Some((value.span(), value.get_ref().as_str().map(str::to_string)))
}

/// The 1-based line where the dotted key `a.b.c` is set: the line `c = ...`
/// after the header `[a.b]`, or `b.c = ...` after `[a]`, or a line opening
/// the table `[a.b.c]` itself.
pub fn line_of_key(text: &str, dotted: &str) -> Option<usize> {
    let parts: Vec<&str> = dotted.split('.').collect();
    let mut table: Vec<String> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(header) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = header
                .trim_matches(|c| c == '[' || c == ']')
                .split('.')
                .map(|s| s.trim().to_string())
                .collect();
            if table.iter().map(String::as_str).eq(parts.iter().copied()) {
                return Some(n + 1);
            }
            continue;
        }
        let Some(key) = key_on_line(line) else { continue };
        let full: Vec<String> = table
            .iter()
            .cloned()
            .chain(key.split('.').map(|s| s.trim().trim_matches('"').to_string()))
            .collect();
        if full.iter().map(String::as_str).eq(parts.iter().copied()) {
            return Some(n + 1);
        }
    }
    None
}

/// Sets every key of `overrides` in `base`, descending into tables.
pub(super) fn merge(base: &mut toml::Table, overrides: toml::Table) {
    for (key, value) in overrides {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}
