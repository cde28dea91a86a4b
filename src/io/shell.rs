//! Values written into text that another program parses: a POSIX shell (a generated job
//! script, a command printed for the user to paste) or Slurm's `#SBATCH` lines (issue 40).
//! A directory name is data, never code: every path, option value and name that pdamp puts
//! into such text goes through [`quote`] (or [`path_arg`], which calls it), and an
//! `#SBATCH --output` path through [`slurm_output`]. What cannot be carried safely is refused
//! by [`script_path`] and [`slurm_output`] before anything is written, naming the value.
//!
//! ```
//! use pdamp::io::shell::quote;
//! assert_eq!(quote("/tmp/plain-dir_1.5"), "/tmp/plain-dir_1.5");
//! assert_eq!(quote("/tmp/it's $(here)"), r#"'/tmp/it'\''s $(here)'"#);
//! ```

use std::path::Path;

/// Characters no POSIX shell treats specially anywhere in a word: a word of only these is
/// written bare, so that the common case reads as a person would type it.
fn is_plain(c: char) -> bool {
    c.is_ascii_alphanumeric() || "_./:=@%+,-".contains(c)
}

/// `s` as one POSIX sh word that the shell reads back as exactly `s`: bare when every
/// character is plain (and `s` is not empty), else in single quotes, inside which sh gives
/// every character its literal meaning except `'` itself, written `'\''` (close the quote,
/// an escaped quote, reopen). Any string without a NUL can be carried this way, a newline
/// included.
pub fn quote(s: &str) -> String {
    if !s.is_empty() && s.chars().all(is_plain) {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len() + 2);
    out.push('\'');
    for c in s.chars() {
        if c == '\'' {
            out.push_str("'\\''");
        } else {
            out.push(c);
        }
    }
    out.push('\'');
    out
}

/// A path as a command's argument, quoted; a relative path whose first character is `-` gets
/// `./` in front, so that the program does not read it as an option. For printed hints: a
/// path that is not UTF-8 is shown as `Path::display` shows it (the hint then names it only
/// approximately; the generated scripts refuse such a path instead, [`script_path`]).
pub fn path_arg(p: &Path) -> String {
    let text = p.to_string_lossy();
    if text.starts_with('-') {
        quote(&format!("./{text}"))
    } else {
        quote(&text)
    }
}

/// `p` as a word of a generated script, or the reason it cannot be one. `what` names the
/// value in the error (an option, "this binary's path"). Refused: a path that is not UTF-8
/// (the script is text; its bytes would not name the same file) and one with a line break
/// (Slurm ends an `#SBATCH` line there, and a person reading the script could not tell).
pub fn script_path(p: &Path, what: &str) -> Result<String, Unscriptable> {
    let text = p.to_str().ok_or_else(|| {
        Unscriptable::new(
            what,
            format!(
                "{what} {:?} is not valid UTF-8; a job script cannot name it: choose another name",
                p.display()
            ),
        )
    })?;
    if let Some(c) = text.chars().find(|c| *c == '\n' || *c == '\r') {
        return Err(Unscriptable::new(
            what,
            format!(
                "{what} {text:?} has a line break ({c:?}); a job script cannot carry it: choose \
                 another name"
            ),
        ));
    }
    Ok(path_arg(p))
}

/// A path that no generated script can carry (issue 36, item 3): `what` names the value (an
/// option, "this binary's path"); the message ([`std::fmt::Display`]) says why and is what
/// `pdamp` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct Unscriptable {
    pub what: String,
    pub message: String,
}

impl Unscriptable {
    fn new(what: &str, message: String) -> Unscriptable {
        Unscriptable {
            what: what.to_string(),
            message,
        }
    }
}

impl std::fmt::Display for Unscriptable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for Unscriptable {}

/// The value of `#SBATCH --output=` for the file `pattern` in directory `dir`, as Slurm's
/// batch-script parser (`sbatch`, `_get_argument`) and its file-name patterns read it:
/// - the whole value in double quotes, so that blanks and `#` (a comment outside quotes)
///   belong to it; inside them a backslash escapes the next character, so `"` is written `\"`;
/// - `%` in `dir` doubled: Slurm expands `%A`, `%a`, `%j`, … in the name, and `%%` is `%`;
///   `pattern` keeps its own `%` patterns.
///
/// Refused, with the reason, where Slurm cannot be told the name:
/// - a backslash anywhere: Slurm then turns off every `%` pattern, so all tasks would write
///   one log;
/// - `hetjob` or `packjob` in any case: an `#SBATCH` line holding either word starts the
///   next component of a heterogeneous job, whatever else the line says;
/// - what [`script_path`] refuses.
pub fn slurm_output(dir: &Path, pattern: &str) -> Result<String, Unscriptable> {
    script_path(dir, "--emit directory")?;
    let text = dir.to_string_lossy();
    if text.contains('\\') {
        return Err(Unscriptable::new(
            "--emit directory",
            format!(
                "--emit directory {text:?} has a backslash, which makes Slurm ignore the %A_%a \
                 in the task logs' names (every task would write one log): choose another name"
            ),
        ));
    }
    let lower = text.to_ascii_lowercase();
    if let Some(word) = ["hetjob", "packjob"].iter().find(|w| lower.contains(*w)) {
        return Err(Unscriptable::new(
            "--emit directory",
            format!(
                "--emit directory {text:?} contains {word:?}, which Slurm reads on an #SBATCH \
                 line as the start of a heterogeneous job's next component: choose another name"
            ),
        ));
    }
    let mut value = String::from("\"");
    for c in text.replace('%', "%%").chars() {
        if c == '"' {
            value.push('\\');
        }
        value.push(c);
    }
    value.push('/');
    value.push_str(pattern);
    value.push('"');
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_words_stay_bare_and_others_are_quoted() {
        assert_eq!(quote("a/b-c_d.e"), "a/b-c_d.e");
        assert_eq!(quote(""), "''");
        assert_eq!(quote("a b"), "'a b'");
        assert_eq!(quote("it's"), "'it'\\''s'");
        assert_eq!(path_arg(Path::new("-x")), "./-x");
        assert_eq!(path_arg(Path::new("/-x")), "/-x");
    }

    #[test]
    fn slurm_refuses_what_it_cannot_read_and_escapes_the_rest() {
        assert_eq!(
            slurm_output(Path::new("/t/a \"b\" 50%"), "slurm-%A_%a.log").unwrap(),
            r#""/t/a \"b\" 50%%/slurm-%A_%a.log""#
        );
        assert!(slurm_output(Path::new("/t/a\\b"), "x").is_err());
        assert!(slurm_output(Path::new("/t/my-HetJob"), "x").is_err());
        assert!(slurm_output(Path::new("/t/a\nb"), "x").is_err());
    }
}
