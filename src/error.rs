//! Errors a user can act on: each says what was wrong, where, and what is allowed.

use std::fmt;
use std::path::PathBuf;

/// A problem with the user's input, located as precisely as the input allows.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file (or `--set`, or `--cases`) the problem is in.
    pub source: String,
    /// Dotted key path, such as `study.duration_s`.
    pub key: Option<String>,
    /// 1-based line in the file.
    pub line: Option<usize>,
    /// 1-based column of the key on that line, with the line's text and the key's length in
    /// characters, for a caret under it.
    pub excerpt: Option<Excerpt>,
    pub message: String,
    pub help: Option<String>,
}

/// A line of the input, shown under the message with a caret at the key it is about.
#[derive(Debug, Clone, PartialEq)]
pub struct Excerpt {
    pub text: String,
    pub column: usize,
    pub width: usize,
}

impl InputError {
    pub fn new(source: impl Into<String>, message: impl Into<String>) -> Self {
        InputError {
            source: source.into(),
            key: None,
            line: None,
            excerpt: None,
            message: message.into(),
            help: None,
        }
    }
    pub fn key(mut self, key: impl Into<String>) -> Self {
        self.key = Some(key.into());
        self
    }
    pub fn line(mut self, line: Option<usize>) -> Self {
        self.line = line;
        self
    }
    /// Points at bytes `span` of `text`, the input `source` names: its line, column and a caret.
    pub fn span(mut self, text: &str, span: std::ops::Range<usize>) -> Self {
        let start = span.start.min(text.len());
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let line = &text[line_start..line_end];
        let end = span.end.clamp(start, line_end);
        self.line = Some(text[..start].matches('\n').count() + 1);
        self.excerpt = Some(Excerpt {
            text: line.trim_end_matches('\r').to_string(),
            column: text[line_start..start].chars().count() + 1,
            width: text[start..end].chars().count().max(1),
        });
        self
    }
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(e) = &self.excerpt {
                write!(f, ":{}", e.column)?;
            }
        }
        if let Some(key) = &self.key {
            write!(f, ": key `{key}`")?;
        }
        write!(f, ": {}", self.message)?;
        if let (Some(line), Some(e)) = (self.line, &self.excerpt) {
            let gutter = " ".repeat(line.to_string().len());
            write!(
                f,
                "\n{gutter} |\n{line} | {}\n{gutter} | {}{}",
                e.text,
                " ".repeat(e.column - 1),
                "^".repeat(e.width)
            )?;
        }
        if let Some(help) = &self.help {
            write!(f, "\n  help: {help}")?;
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{0}")]
    Input(Box<InputError>),
    #[error("the drivetrain model is inconsistent: {0}")]
    Model(String),
    #[error("{0}")]
    Backend(String),
    #[error("cannot write {path}: {message}")]
    Output { path: PathBuf, message: String },
    #[error("{0}")]
    Usage(String),
    /// SIGINT, SIGTERM or SIGHUP stopped a run between batches (the signal's number).
    #[error("interrupted by {}", signal_name(*.0))]
    Interrupted(i32),
}

/// The name of a signal that stops a run, for messages.
pub fn signal_name(sig: i32) -> &'static str {
    match sig {
        1 => "SIGHUP",
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(Box::new(e))
    }
}

impl Error {
    pub fn output(path: impl Into<PathBuf>, e: impl fmt::Display) -> Self {
        Error::Output {
            path: path.into(),
            message: e.to_string(),
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// Edit distance, for "did you mean" suggestions.
pub fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The candidate nearest to `word`, when it is near enough to be a plausible typo.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (levenshtein(word, c), c))
        .filter(|(d, c)| *d <= (c.len().max(word.len()) / 3).max(2))
        .min()
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_find_typos() {
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(
            nearest("durration_s", ["duration_s", "time_step_s"]),
            Some("duration_s")
        );
        assert_eq!(nearest("zzz", ["duration_s"]), None);
    }
}
