//! Errors that point at the user's input: a file, a line, a column, the
//! offending source line with a caret, and what to do about it.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A source file kept in memory so that errors can quote it.
#[derive(Debug)]
pub struct SourceFile {
    /// The path the file was read from, as given.
    pub path: PathBuf,
    /// The whole text of the file.
    pub text: String,
}

/// Byte range inside one source file.
#[derive(Debug, Clone)]
pub struct Span {
    /// The file the range lies in.
    pub file: Arc<SourceFile>,
    /// Byte offset of the first character.
    pub start: usize,
    /// Byte offset one past the last character.
    pub end: usize,
}

impl Span {
    /// 1-based line and column of the start of the span (column counted in characters).
    pub fn line_col(&self) -> (usize, usize) {
        line_col(&self.file.text, self.start)
    }
}

/// 1-based line and column (in characters) of a byte offset in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let col = text[line_start..offset].chars().count() + 1;
    (line, col)
}

/// Every error harmesh reports. `Display` gives the full user-facing text.
#[derive(Debug)]
pub enum Error {
    /// An error located in a .geo script.
    Script {
        /// Where in the script.
        span: Span,
        /// What is wrong.
        message: String,
        /// What to do about it.
        hint: Option<String>,
    },
    /// An error in an input file that is not a script (STL, MSH), with a location in words
    /// (e.g. "byte 84" or "line 12").
    Input {
        /// The input file.
        path: PathBuf,
        /// Where in the file, in words.
        location: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// Writing an output failed.
    Output {
        /// The output file.
        path: PathBuf,
        /// Why it could not be written.
        message: String,
    },
    /// Any other failure, with an optional hint.
    Other {
        /// What went wrong.
        message: String,
        /// What to do about it.
        hint: Option<String>,
    },
}

/// The result of every fallible harmesh call.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An error at `span` of a script.
    pub fn script(span: &Span, message: impl Into<String>) -> Self {
        Error::Script {
            span: span.clone(),
            message: message.into(),
            hint: None,
        }
    }

    /// An error in the input file `path`, at `location` (in words) when known.
    pub fn input(path: &Path, location: Option<String>, message: impl Into<String>) -> Self {
        Error::Input {
            path: path.to_path_buf(),
            location,
            message: message.into(),
        }
    }

    /// An error with no place in a file.
    pub fn other(message: impl Into<String>) -> Self {
        Error::Other {
            message: message.into(),
            hint: None,
        }
    }

    /// Attach (or replace) a hint telling the user what to do.
    pub fn with_hint(self, h: impl Into<String>) -> Self {
        match self {
            Error::Script { span, message, .. } => Error::Script {
                span,
                message,
                hint: Some(h.into()),
            },
            Error::Other { message, .. } => Error::Other {
                message,
                hint: Some(h.into()),
            },
            e => e,
        }
    }

    /// Give a located position to an error raised without one (e.g. by the STL
    /// reader called from a `Merge` statement): the script location is added as context.
    pub fn within_statement(self, span: &Span) -> Self {
        match self {
            Error::Script { .. } => self,
            other => Error::Script {
                span: span.clone(),
                message: other.to_string(),
                hint: None,
            },
        }
    }

    /// The bare message without location (for tests and JSON).
    pub fn message(&self) -> &str {
        match self {
            Error::Script { message, .. }
            | Error::Input { message, .. }
            | Error::Output { message, .. }
            | Error::Other { message, .. } => message,
        }
    }
}

/// A message of at most `MAX_MESSAGE` characters: a longer one (a megabyte
/// name quoted in it, say) keeps its start and end around "...".
const MAX_MESSAGE: usize = 600;

fn cut_message(m: &str) -> std::borrow::Cow<'_, str> {
    let n = m.chars().count();
    if n <= MAX_MESSAGE {
        return m.into();
    }
    let head: String = m.chars().take(MAX_MESSAGE / 2).collect();
    let tail: String = m.chars().skip(n - MAX_MESSAGE / 4).collect();
    format!("{head}...{tail}").into()
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Script {
                span,
                message,
                hint,
            } => {
                let message = cut_message(message);
                let (line, col) = span.line_col();
                writeln!(
                    f,
                    "{}:{}:{}: {}",
                    span.file.path.display(),
                    line,
                    col,
                    message
                )?;
                let src_line = span.file.text.lines().nth(line - 1).unwrap_or("");
                let (shown, caret_col) = line_window(src_line, col);
                let gutter = format!("{line}");
                writeln!(f, "{} |", " ".repeat(gutter.len()))?;
                writeln!(f, "{gutter} | {shown}")?;
                let width = span.end.saturating_sub(span.start).clamp(
                    1,
                    shown.chars().count().saturating_sub(caret_col - 1).max(1),
                );
                write!(
                    f,
                    "{} | {}{}",
                    " ".repeat(gutter.len()),
                    " ".repeat(caret_col - 1),
                    "^".repeat(width)
                )?;
                if let Some(h) = hint {
                    write!(f, "\n  = help: {}", cut_message(h))?;
                }
                Ok(())
            }
            Error::Input {
                path,
                location,
                message,
            } => match (location, cut_message(message)) {
                (Some(loc), message) => write!(f, "{}: {}: {}", path.display(), loc, message),
                (None, message) => write!(f, "{}: {}", path.display(), message),
            },
            Error::Output { path, message } => {
                write!(f, "cannot write {}: {}", path.display(), message)
            }
            Error::Other { message, hint } => {
                write!(f, "{}", cut_message(message))?;
                if let Some(h) = hint {
                    write!(f, "\n  = help: {}", cut_message(h))?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for Error {}

/// Characters of a quoted source line: a long line is cut to a window around
/// column `col` (marked with "..."), so that an error never prints a whole
/// megabyte line. Returns the text and the caret's column in it.
fn line_window(line: &str, col: usize) -> (String, usize) {
    const BEFORE: usize = 40;
    const WIDTH: usize = 100;
    let n = line.chars().count();
    if n <= WIDTH {
        return (line.to_string(), col);
    }
    let start = col
        .saturating_sub(1)
        .saturating_sub(BEFORE)
        .min(n.saturating_sub(WIDTH));
    let body: String = line.chars().skip(start).take(WIDTH).collect();
    let (lead, caret) = if start > 0 {
        ("...", col - start + 3)
    } else {
        ("", col)
    };
    let tail = if start + WIDTH < n { "..." } else { "" };
    (format!("{lead}{body}{tail}"), caret)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_line_is_quoted_as_a_window_with_the_caret_in_place() {
        let line = format!("{}X{}", "a".repeat(5000), "b".repeat(5000));
        let (shown, caret) = line_window(&line, 5001);
        assert!(shown.len() < 120, "{}", shown.len());
        assert_eq!(shown.chars().nth(caret - 1), Some('X'));
        assert!(shown.starts_with("...") && shown.ends_with("..."));
        let (short, c) = line_window("x = 1;", 3);
        assert_eq!((short.as_str(), c), ("x = 1;", 3));
    }
}
