//! Bounds on what a script may ask of the interpreter, so that any script
//! ends with a result or a located error, never a stack overflow, an
//! exhausted memory or a run without end.
//!
//! - Nesting (brackets, `If`/`For` blocks) deeper than `MAX_NESTING` is refused
//!   before parsing, by a lexical scan (the parser and the interpreter recurse
//!   on nesting; the binary's main thread has the stack for this depth).
//! - An expression of more than `MAX_TERMS` operators is refused when it is
//!   read (the syntax tree of a flat chain is as deep as it is long).
//! - The interpreter stops after `MAX_STEPS` statements and loop iterations in
//!   all, and refuses a list longer than `MAX_LIST` numbers or a string longer
//!   than `MAX_STRING` bytes.
//! - `Printf` widths and precisions above `MAX_FORMAT_WIDTH` are refused.

use crate::diag::{Error, Result, SourceFile, Span};

/// Deepest nesting of brackets and blocks a script may have.
pub const MAX_NESTING: usize = 1_000;
/// Most binary operators one expression may chain.
pub const MAX_TERMS: usize = 100_000;
/// Statements and loop iterations one run may execute.
pub const MAX_STEPS: u64 = 50_000_000;
/// Longest list (numbers) a script may build: 128 MiB of f64.
pub const MAX_LIST: usize = 1 << 24;
/// Longest string (bytes) a script may build.
pub const MAX_STRING: usize = 64 << 20;
/// Largest width or precision of a `Printf` conversion.
pub const MAX_FORMAT_WIDTH: usize = 10_000;

/// Refuse a script nested deeper than `MAX_NESTING`, pointing at the place
/// where the limit is crossed. Strings and comments are skipped.
pub fn check_nesting(file: &std::sync::Arc<SourceFile>) -> Result<()> {
    let text = file.text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0usize;
    let word_at = |i: usize, w: &[u8]| {
        text[i..].starts_with(w)
            && (i == 0 || !is_word(text[i - 1]))
            && text.get(i + w.len()).is_none_or(|&c| !is_word(c))
    };
    while i < text.len() {
        let c = text[i];
        match c {
            b'"' => {
                i += 1;
                while i < text.len() && text[i] != b'"' {
                    if text[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'/' if text.get(i + 1) == Some(&b'/') => {
                while i < text.len() && text[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if text.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < text.len() && !(text[i] == b'*' && text[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            b'I' if word_at(i, b"If") => depth += 1,
            b'F' if word_at(i, b"For") => depth += 1,
            b'E' if word_at(i, b"EndIf") || word_at(i, b"EndFor") => {
                depth = depth.saturating_sub(1)
            }
            _ => {}
        }
        if depth > MAX_NESTING {
            return Err(Error::Script {
                span: Span {
                    file: file.clone(),
                    start: i,
                    end: i + 1,
                },
                message: format!("nested more than {MAX_NESTING} levels deep"),
                hint: Some(
                    "harmesh reads scripts nested up to this depth; flatten the brackets or blocks"
                        .into(),
                ),
            });
        }
        i += 1;
    }
    Ok(())
}

fn is_word(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// The interpreter's step count: statements and loop iterations.
#[derive(Debug, Default)]
pub struct Steps(u64);

impl Steps {
    /// One more step at `span`; an error once the budget is spent.
    pub fn take(&mut self, span: &Span) -> Result<()> {
        self.0 += 1;
        if self.0 > MAX_STEPS {
            return Err(Error::script(
                span,
                format!("the script ran more than {MAX_STEPS} statements and loop iterations"),
            )
            .with_hint(
                "a loop without end, or loops nested too deep: harmesh stops a script here",
            ));
        }
        Ok(())
    }
}

/// Refuse a list or a string above the interpreter's limits.
pub fn check_size(list_len: usize, string_len: usize, span: &Span) -> Result<()> {
    if list_len > MAX_LIST {
        return Err(Error::script(
            span,
            format!("a list of {list_len} numbers, more than the {MAX_LIST} a script may build"),
        ));
    }
    if string_len > MAX_STRING {
        return Err(Error::script(
            span,
            format!(
                "a string of {string_len} bytes, more than the {MAX_STRING} a script may build"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn file(text: String) -> Arc<SourceFile> {
        Arc::new(SourceFile {
            path: "t.geo".into(),
            text,
        })
    }

    #[test]
    fn nesting_up_to_the_limit_passes_and_beyond_it_is_refused_at_its_place() {
        let ok = format!(
            "x = {}1{};",
            "(".repeat(MAX_NESTING),
            ")".repeat(MAX_NESTING)
        );
        assert!(check_nesting(&file(ok)).is_ok());
        let deep = format!(
            "x = {}1{};",
            "(".repeat(MAX_NESTING + 1),
            ")".repeat(MAX_NESTING + 1)
        );
        match check_nesting(&file(deep)) {
            Err(Error::Script { span, .. }) => assert_eq!(span.start, 4 + MAX_NESTING),
            other => panic!("{other:?}"),
        }
        let blocks = format!(
            "{}x = 1;\n{}",
            "If(1)\n".repeat(MAX_NESTING + 1),
            "EndIf\n".repeat(MAX_NESTING + 1)
        );
        assert!(check_nesting(&file(blocks)).is_err());
    }

    #[test]
    fn brackets_in_strings_and_comments_do_not_count() {
        let text = format!(
            "s = \"{}\"; // {}\n/* {} */ x = (1);",
            "(".repeat(2 * MAX_NESTING),
            "{".repeat(2 * MAX_NESTING),
            "[".repeat(2 * MAX_NESTING)
        );
        assert!(check_nesting(&file(text)).is_ok());
        // words that only start like a keyword do not open a block
        let text = "Iff = 1; Form = 2; EndIfy = 3;\n".repeat(2 * MAX_NESTING);
        assert!(check_nesting(&file(text)).is_ok());
    }
}
