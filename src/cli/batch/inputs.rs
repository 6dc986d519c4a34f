//! The inputs of a batch: the paths typed, then those of `--from-list FILE` (one path a line),
//! each remembering where it came from so that an error can name the list line; and `--shard
//! I/N`, which takes every N-th of them.

use std::fmt;
use std::io::Read;
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use thiserror::Error;

/// One input of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct Listed {
    /// The path (`seed` is the seed scene).
    pub path: PathBuf,
    /// Where it was named.
    pub origin: Origin,
}

/// Where an input was named.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// On the command line.
    Argument,
    /// On this line (1-based) of a `--from-list` file.
    List { list: PathBuf, line: usize },
}

impl fmt::Display for Listed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.origin {
            Origin::Argument => write!(f, "{}", self.path.display()),
            Origin::List { list, line } => write!(f, "{} ({} line {line})", self.path.display(), list.display()),
        }
    }
}

/// Why a list file gave no inputs.
#[derive(Debug, Error)]
pub enum ListError {
    /// The list could not be read.
    #[error("--from-list {}: {source}", .list.display())]
    Read { list: PathBuf, source: std::io::Error },
    /// A line is not UTF-8 text.
    #[error("--from-list {} line {line}: not UTF-8 text", .list.display())]
    NotText { list: PathBuf, line: usize },
    /// Only blank lines and comments.
    #[error("--from-list {}: no inputs (only blank lines and # comments)", .list.display())]
    Empty { list: PathBuf },
}

/// The name under which `--from-list` reads standard input.
pub const STDIN: &str = "-";

/// Reads `--from-list FILE` (`-` for standard input): one path a line, relative to the current
/// folder; blank lines and lines starting with `#` (after spaces) are skipped, spaces around a
/// path are dropped, and a Windows line end is accepted.
pub fn read_list(list: &Path) -> Result<Vec<Listed>, ListError> {
    let read_error = |source| ListError::Read { list: list.to_path_buf(), source };
    let mut bytes = Vec::new();
    if list.as_os_str() == STDIN {
        std::io::stdin().read_to_end(&mut bytes).map_err(read_error)?;
    } else {
        bytes = std::fs::read(list).map_err(read_error)?;
    }
    let mut inputs = Vec::new();
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = i + 1;
        let text =
            std::str::from_utf8(line).map_err(|_| ListError::NotText { list: list.to_path_buf(), line: line_no })?;
        let text = text.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        inputs.push(Listed {
            path: PathBuf::from(text),
            origin: Origin::List { list: list.to_path_buf(), line: line_no },
        });
    }
    if inputs.is_empty() {
        return Err(ListError::Empty { list: list.to_path_buf() });
    }
    Ok(inputs)
}

/// `--shard I/N`: the I-th of N shards (1 ≤ I ≤ N) takes the inputs at 1-based positions
/// I, I + N, I + 2N, … of the whole list, so N runs with I = 1…N take every input exactly once
/// whatever else runs where.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: NonZeroUsize,
    /// Number of shards.
    pub count: NonZeroUsize,
}

/// Why a `--shard` value was refused.
#[derive(Debug, Error, PartialEq)]
pub enum ShardError {
    /// Not `I/N` with two whole numbers.
    #[error("`{0}` is not I/N (e.g. 1/4: the first of four shards)")]
    Syntax(String),
    /// N is 0.
    #[error("`{0}`: the number of shards N must be at least 1")]
    NoShards(String),
    /// I outside 1…N.
    #[error("`{text}`: shards count from 1, so I must be 1–{count}")]
    OutOfRange { text: String, count: usize },
}

impl FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let syntax = || ShardError::Syntax(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(syntax)?;
        let number = |t: &str| t.trim().parse::<usize>().map_err(|_| syntax());
        let (i, n) = (number(i)?, number(n)?);
        let count = NonZeroUsize::new(n).ok_or_else(|| ShardError::NoShards(s.to_string()))?;
        match NonZeroUsize::new(i) {
            Some(index) if i <= n => Ok(Shard { index, count }),
            _ => Err(ShardError::OutOfRange { text: s.to_string(), count: n }),
        }
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Whether the input at 1-based `position` of the whole list is this shard's.
    pub fn takes(self, position: usize) -> bool {
        position % self.count.get() == self.index.get() % self.count.get()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_list() {
        let shards: Vec<Shard> = ["1/3", "2/3", "3/3"].iter().map(|s| s.parse().unwrap()).collect();
        for position in 1..=10 {
            assert_eq!(shards.iter().filter(|s| s.takes(position)).count(), 1, "position {position}");
        }
        let first: Vec<usize> = (1..=10).filter(|&p| shards[0].takes(p)).collect();
        assert_eq!(first, [1, 4, 7, 10]);
        let one: Shard = "1/1".parse().unwrap();
        assert!((1..5).all(|p| one.takes(p)));
        assert_eq!(shards[1].to_string(), "2/3");
    }

    #[test]
    fn bad_shards_are_refused() {
        let err = |s: &str| s.parse::<Shard>().unwrap_err();
        assert_eq!(err("0/4"), ShardError::OutOfRange { text: "0/4".into(), count: 4 });
        assert_eq!(err("5/4").to_string(), "`5/4`: shards count from 1, so I must be 1–4");
        assert_eq!(err("1/0"), ShardError::NoShards("1/0".into()));
        for bad in ["", "1", "1/", "/2", "a/2", "1/2/3", "-1/2", "1.5/2"] {
            assert_eq!(err(bad), ShardError::Syntax(bad.into()), "{bad}");
        }
    }

    #[test]
    fn lists_skip_blanks_and_comments_and_remember_lines() {
        let dir = tempfile::tempdir().unwrap();
        let list = dir.path().join("list.txt");
        std::fs::write(&list, "# frames\na.exr\n\n   \n  b c.exr  \r\n  # old.exr\nd.exr").unwrap();
        let inputs = read_list(&list).unwrap();
        let lines: Vec<(String, usize)> = inputs
            .iter()
            .map(|l| match &l.origin {
                Origin::List { line, .. } => (l.path.display().to_string(), *line),
                Origin::Argument => unreachable!(),
            })
            .collect();
        assert_eq!(lines, [("a.exr".into(), 2), ("b c.exr".into(), 5), ("d.exr".into(), 7)]);
        assert_eq!(inputs[1].to_string(), format!("b c.exr ({} line 5)", list.display()));
    }

    #[test]
    fn list_errors_name_the_list_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("none.txt");
        assert!(read_list(&missing)
            .unwrap_err()
            .to_string()
            .starts_with(&format!("--from-list {}: ", missing.display())));
        let empty = dir.path().join("empty.txt");
        std::fs::write(&empty, "# nothing\n\n").unwrap();
        assert!(matches!(read_list(&empty), Err(ListError::Empty { .. })));
        let binary = dir.path().join("bin.txt");
        std::fs::write(&binary, b"a.exr\nb\xff.exr\n").unwrap();
        assert_eq!(
            read_list(&binary).unwrap_err().to_string(),
            format!("--from-list {} line 2: not UTF-8 text", binary.display())
        );
    }
}
