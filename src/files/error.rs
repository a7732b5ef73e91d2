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
        let mut from = 0;
        for key in path {
            match text[from..].find(&format!("\"{key}\"")) {
                Some(i) => from += i,
                None => return self,
            }
        }
        self.line = Some(text[..from].matches('\n').count() + 1);
        self
    }

    /// A JSON parse error of `origin`: serde's message, at its line and column.
    /// serde's message quotes the offending text whole (an unknown name of any length); it
    /// is cut at 200 characters.
    pub fn json(origin: impl Into<String>, message: String, e: &serde_json::Error) -> Self {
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
