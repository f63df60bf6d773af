//! Problems found in a scenario file, each with the key's full path, where it is (line and
//! column), the value, what is allowed and a hint; rendered for the user by `render`.

use std::ops::Range;

/// How serious a problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The scenario cannot run.
    Error,
    /// The scenario runs, but probably not as meant.
    Warning,
}

/// One problem in a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Error or warning.
    pub severity: Severity,
    /// Full key path, e.g. `materials.pe.poisson_ratio`.
    pub path: String,
    /// Byte range in the file, when known.
    pub span: Option<Range<usize>>,
    /// What is wrong: the value and what is allowed.
    pub message: String,
    /// How to fix it.
    pub hint: Option<String>,
    /// A second place in the file that the problem involves (the first of two duplicates).
    pub note: Option<Note>,
}

/// A second place in the file that a problem involves.
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    /// Byte range in the file, when known.
    pub span: Option<Range<usize>>,
    /// What is there.
    pub message: String,
}

/// Longest value echoed whole in a message, characters.
const ECHO_LIMIT: usize = 60;

/// A value as written, for a message: whole when short, else its start and its length.
pub fn echo(text: &str) -> String {
    let n = text.chars().count();
    if n <= ECHO_LIMIT {
        return text.to_string();
    }
    let start: String = text.chars().take(40).collect();
    format!("{start}... ({n} characters)")
}

/// All problems found in one file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Diagnostics {
    /// The problems, in the order found.
    pub problems: Vec<Problem>,
}

impl Diagnostics {
    /// Records an error.
    pub fn error(
        &mut self,
        path: &str,
        span: Option<Range<usize>>,
        message: impl Into<String>,
        hint: Option<String>,
    ) {
        self.push(Severity::Error, path, span, message.into(), hint);
    }

    /// Records a warning.
    pub fn warning(
        &mut self,
        path: &str,
        span: Option<Range<usize>>,
        message: impl Into<String>,
        hint: Option<String>,
    ) {
        self.push(Severity::Warning, path, span, message.into(), hint);
    }

    /// Records an error that involves a second place in the file (`note_span`, described by
    /// `note`), such as the first of two entries that may not both be given.
    pub fn error_with_note(
        &mut self,
        path: &str,
        span: Option<Range<usize>>,
        message: impl Into<String>,
        hint: Option<String>,
        note_span: Option<Range<usize>>,
        note: impl Into<String>,
    ) {
        self.push(Severity::Error, path, span, message.into(), hint);
        if let Some(last) = self.problems.last_mut() {
            last.note = Some(Note {
                span: note_span,
                message: note.into(),
            });
        }
    }

    fn push(
        &mut self,
        severity: Severity,
        path: &str,
        span: Option<Range<usize>>,
        message: String,
        hint: Option<String>,
    ) {
        self.problems.push(Problem {
            severity,
            path: path.to_string(),
            span,
            message,
            hint,
            note: None,
        });
    }

    /// Whether any problem is an error.
    pub fn has_errors(&self) -> bool {
        self.problems.iter().any(|p| p.severity == Severity::Error)
    }

    /// The problems as text, one block each: `file:line:column: error: path: message`, then the
    /// hint.
    pub fn render(&self, file: &str, source: &str) -> String {
        let mut out = String::new();
        for p in &self.problems {
            let (line, column) = p
                .span
                .as_ref()
                .map_or((1, 1), |s| line_column(source, s.start));
            let kind = match p.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            out.push_str(&format!(
                "{file}:{line}:{column}: {kind}: {}: {}\n",
                p.path, p.message
            ));
            if let Some(note) = &p.note {
                let (line, column) = note
                    .span
                    .as_ref()
                    .map_or((1, 1), |s| line_column(source, s.start));
                out.push_str(&format!("{file}:{line}:{column}: note: {}\n", note.message));
            }
            if let Some(hint) = &p.hint {
                out.push_str(&format!("    hint: {hint}\n"));
            }
        }
        out
    }
}

/// 1-based line and column (in characters) of byte `offset` in `source`.
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..source.floor_char_boundary(offset)];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The allowed name closest to `name` (edit distance at most 3, or an allowed name that starts
/// with it), for "did you mean" hints.
pub fn closest<'a>(name: &str, allowed: &[&'a str]) -> Option<&'a str> {
    allowed
        .iter()
        .map(|a| {
            let d = if a.starts_with(name) {
                1
            } else {
                edit_distance(name, a)
            };
            (d, *a)
        })
        .filter(|(d, _)| *d <= 3)
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

/// Levenshtein distance between two strings (in characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous + usize::from(ca != *cb);
            previous = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column() {
        let s = "a = 1\nbb = 2\n";
        assert_eq!(line_column(s, 0), (1, 1));
        assert_eq!(line_column(s, 6), (2, 1));
        assert_eq!(line_column(s, 11), (2, 6));
    }

    #[test]
    fn closest_names() {
        assert_eq!(
            closest("poisson", &["poisson_ratio", "density"]),
            Some("poisson_ratio")
        );
        assert_eq!(closest("colour", &["poisson_ratio", "density"]), None);
        assert_eq!(
            closest("densty", &["poisson_ratio", "density"]),
            Some("density")
        );
        assert_eq!(
            closest("shear_modulos", &["shear_modulus", "density"]),
            Some("shear_modulus")
        );
    }
}
