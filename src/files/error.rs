//! The one error of every loader (OBJ, MTL, scene, state and script files): where it is — the file
//! (`origin`), line and column where known — and what kind of problem it is. Displayed as
//! `origin:line:column: message`, one line, naming the file first.

use std::fmt;

#[derive(Debug, thiserror::Error)]
pub struct LoadError {
    /// The file, or a name for built-in text ("built-in demo scene (assets/scenes/demo.json)").
    pub origin: String,
    /// 1-based line, where the problem has one.
    pub line: Option<usize>,
    /// 1-based column, where the parser reports one (JSON).
    pub column: Option<usize>,
    pub kind: LoadErrorKind,
}

#[derive(Debug)]
pub enum LoadErrorKind {
    /// The file could not be opened or read.
    Io(std::io::Error),
    /// The bytes are not text the loader reads (not UTF-8).
    Encoding(String),
    /// The text does not parse: JSON syntax, a wrong field or type, an OBJ token.
    Syntax(String),
    /// A value out of range or not finite, an unknown name, an unsupported version.
    Value(String),
    /// Past a size or count limit.
    Limit(String),
    /// A referenced file that would leave the asset folder.
    Path(String),
    /// The error of a file that node `node` references (a scene's OBJ mesh).
    Node { node: String, source: Box<LoadError> },
}

impl LoadError {
    pub fn new(origin: impl Into<String>, kind: LoadErrorKind) -> Self {
        Self { origin: origin.into(), line: None, column: None, kind }
    }

    /// The same error, placed at `line`.
    pub fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }

    /// The same error, placed at the line where the JSON keys `path` first appear in order
    /// (`["camera", "near"]`: the first `"near"` after the first `"camera"`); unchanged when
    /// they do not (a default value the file left out).
    pub fn at_line_of(mut self, text: &str, path: &[&str]) -> Self {
        if let Some(line) = line_of(text, path) {
            self.line = Some(line);
        }
        self
    }

    /// The same error at the line of node `node`'s `field` in scene text `text`: after the
    /// node's name where the file gives it, else the first `field` among the nodes; unchanged
    /// when neither is there.
    pub fn at_node_field(mut self, text: &str, node: &str, field: &str) -> Self {
        let named = if node.is_empty() { None } else { line_of(text, &["nodes", node, field]) };
        let line = named.or_else(|| line_of(text, &["nodes", field]));
        self.line = line.or(self.line);
        self
    }

    /// A JSON parse error of `origin`: serde's message in the file's terms ("a number", "a
    /// list", not Rust's types), at its line and column. serde's message quotes the offending
    /// text whole (an unknown name of any length); it is cut at 200 characters.
    pub fn json(origin: impl Into<String>, message: String, e: &serde_json::Error) -> Self {
        let message = plain_json_words(strip_position(&message));
        let message = match super::truncated(&message, 200) {
            (head, true) => format!("{head}…"),
            (_, false) => message,
        };
        Self {
            origin: origin.into(),
            line: Some(e.line()),
            column: Some(e.column()),
            kind: LoadErrorKind::Syntax(message),
        }
    }

    /// [`json`](Self::json), naming the key the error is about: an unknown field itself
    /// (serde stops right after its name, before its colon), else the key whose value serde
    /// could not take, the last `"key":` of `text` before the error's position.
    pub fn json_in(origin: impl Into<String>, text: &str, e: &serde_json::Error) -> Self {
        let message = e.to_string();
        let error = Self::json(origin, message.clone(), e);
        let at = byte_offset(text, e.line(), e.column());
        let unknown = message.strip_prefix("unknown field `").and_then(|rest| rest.split_once('`')).map(|(key, _)| key);
        let key = unknown.or_else(|| {
            text[..at].rfind("\":").and_then(|end| {
                let start = text[..end].rfind('"')?;
                Some(&text[start + 1..end])
            })
        });
        match (key, error.kind) {
            (Some(key), LoadErrorKind::Syntax(message)) if e.is_data() && !key.contains(['\n', '{', '}']) => {
                Self { kind: LoadErrorKind::Syntax(format!("\"{key}\": {message}")), ..error }
            }
            (_, kind) => Self { kind, ..error },
        }
    }

    pub fn io(origin: impl Into<String>, e: std::io::Error) -> Self {
        Self::new(origin, LoadErrorKind::Io(e))
    }

    pub fn value(origin: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(origin, LoadErrorKind::Value(message.into()))
    }

    pub fn limit(origin: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(origin, LoadErrorKind::Limit(message.into()))
    }

    pub fn syntax(origin: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(origin, LoadErrorKind::Syntax(message.into()))
    }

    pub fn path(origin: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(origin, LoadErrorKind::Path(message.into()))
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        write!(f, ": {}", self.kind)
    }
}

impl fmt::Display for LoadErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadErrorKind::Io(e) => write!(f, "{e}"),
            LoadErrorKind::Encoding(m)
            | LoadErrorKind::Syntax(m)
            | LoadErrorKind::Value(m)
            | LoadErrorKind::Limit(m)
            | LoadErrorKind::Path(m) => f.write_str(m),
            LoadErrorKind::Node { node, source } => write!(f, "node {}: {source}", super::quote(node)),
        }
    }
}

/// The line (1-based) where the JSON strings `"key"` of `path` first appear in order.
fn line_of(text: &str, path: &[&str]) -> Option<usize> {
    let mut from = 0;
    for key in path {
        from += text[from..].find(&format!("\"{key}\""))?;
    }
    Some(text[..from].matches('\n').count() + 1)
}

/// serde_json's message without its trailing " at line L column C" (the error carries both).
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

/// The byte offset of 1-based `line` and `column` in `text`, clamped to its end and to a
/// character boundary.
fn byte_offset(text: &str, line: usize, column: usize) -> usize {
    let start: usize = text.split_inclusive('\n').take(line.saturating_sub(1)).map(str::len).sum();
    let mut at = (start + column).min(text.len());
    // On a character boundary (the column may fall inside a multi-byte character).
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// serde's "invalid type: string \"0.9\", expected f64" as "expected a number, found text
/// \"0.9\""; "invalid length 2, expected an array of length 3" as "a list of 2 values where 3
/// belong"; other messages unchanged.
fn plain_json_words(message: String) -> String {
    if let Some((found, expected)) = message.strip_prefix("invalid type: ").and_then(|r| r.split_once(", expected ")) {
        return format!("expected {}, found {}", expected_words(expected), found_words(found));
    }
    if let Some((got, expected)) = message.strip_prefix("invalid length ").and_then(|r| r.split_once(", expected ")) {
        let wanted = expected.rsplit(' ').next().filter(|n| n.parse::<usize>().is_ok());
        return match wanted {
            Some(n) => format!("a list of {got} values where {n} belong"),
            None => format!("a list of {got} values, expected {}", expected_words(expected)),
        };
    }
    message
}

/// What serde expected, in JSON's words.
fn expected_words(expected: &str) -> String {
    let word = match expected {
        "f32" | "f64" => "a number",
        "u8" | "u16" | "u32" | "u64" | "usize" | "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number",
        "a boolean" => "true or false",
        "a string" | "a borrowed string" => "text",
        "a sequence" => "a list",
        "a map" => "an object",
        e if e.starts_with("an array") || e.starts_with("a tuple") => "a list",
        e if e.starts_with("struct ") => "an object",
        other => return other.to_string(),
    };
    word.to_string()
}

/// What the file held instead, in JSON's words.
fn found_words(found: &str) -> String {
    let unquote = |s: &str| s.trim_matches('`').to_string();
    if let Some(text) = found.strip_prefix("string ") {
        return format!("text {text}");
    }
    if let Some(n) = found.strip_prefix("floating point ").or_else(|| found.strip_prefix("integer ")) {
        return format!("the number {}", unquote(n));
    }
    if let Some(b) = found.strip_prefix("boolean ") {
        return unquote(b);
    }
    match found {
        "map" => "an object".into(),
        "sequence" => "a list".into(),
        "unit value" | "null" => "null".into(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn displays_origin_line_column_then_the_message() {
        let e = LoadError {
            origin: "a.json".into(),
            line: Some(3),
            column: Some(7),
            kind: LoadErrorKind::Syntax("x".into()),
        };
        assert_eq!(e.to_string(), "a.json:3:7: x");
        assert_eq!(LoadError::value("m.obj", "bad").at_line(2).to_string(), "m.obj:2: bad");
        let nested = LoadError::new(
            "s.json",
            LoadErrorKind::Node { node: "n".into(), source: Box::new(LoadError::value("m.obj", "bad")) },
        );
        assert_eq!(nested.to_string(), "s.json: node \"n\": m.obj: bad");
    }
}
