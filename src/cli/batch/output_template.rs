//! `-o` as a template, so one command line names the output of every input of a batch:
//! `{stem}` (the input's file name without its extension), `{k}` (render's k), `{index}` (the
//! input's 1-based position in the whole list, `{index:4}` zero-padded to 4 digits). `{{` and
//! `}}` are literal braces. A name without braces is a plain file name.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// A parsed `-o` value.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputTemplate {
    /// What was typed, for messages.
    text: PathBuf,
    /// The pieces; `None` when the value has no braces at all (used verbatim, even non-UTF-8).
    parts: Option<Vec<Part>>,
}

/// One piece of a template.
#[derive(Debug, Clone, PartialEq)]
enum Part {
    Literal(String),
    Stem,
    K,
    /// The 1-based index, zero-padded to at least `width` digits.
    Index {
        width: usize,
    },
}

/// What a template is filled with for one input.
#[derive(Debug, Clone, Copy)]
pub struct Fields<'a> {
    /// The input's file stem (`seed` for the seed scene).
    pub stem: &'a str,
    /// k as the render uses it in names (`0.01`, `auto`); `None` for commands without a k.
    pub k: Option<&'a str>,
    /// 1-based position in the whole input list (before `--shard`).
    pub index: usize,
}

/// Why a template was refused.
#[derive(Debug, Error, PartialEq)]
pub enum TemplateError {
    /// A `{name}` that is not a placeholder.
    #[error("-o `{template}`: unknown placeholder `{{{name}}}`; the placeholders are {{stem}}, {{k}}, {{index}} and {{index:WIDTH}} (write {{{{ and }}}} for literal braces)")]
    Unknown { template: String, name: String },
    /// A `{` that is never closed, or a `}` that was never opened.
    #[error("-o `{template}`: unmatched `{brace}` (write {{{{ and }}}} for literal braces)")]
    Unmatched { template: String, brace: char },
    /// `{k}` for a command that has no k.
    #[error("-o `{template}`: {{k}} names render's k; `spectone {command}` has none")]
    NoK { template: String, command: &'static str },
}

/// Widest `{index:WIDTH}`; more digits than this is a typo.
const MAX_INDEX_WIDTH: usize = 12;

impl OutputTemplate {
    /// Parses `-o`. Values without `{` or `}` are kept verbatim.
    pub fn parse(path: &Path) -> Result<Self, TemplateError> {
        let text = path.to_path_buf();
        let Some(s) = path.to_str().filter(|s| s.contains(['{', '}'])) else {
            return Ok(Self { text, parts: None });
        };
        let template = || s.to_string();
        let mut parts = Vec::new();
        let mut literal = String::new();
        let mut chars = s.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '{' if chars.peek() == Some(&'{') => {
                    chars.next();
                    literal.push('{');
                }
                '}' if chars.peek() == Some(&'}') => {
                    chars.next();
                    literal.push('}');
                }
                '}' => return Err(TemplateError::Unmatched { template: template(), brace: '}' }),
                '{' => {
                    let mut name = String::new();
                    let closed = loop {
                        match chars.next() {
                            Some('}') => break true,
                            Some('{') | None => break false,
                            Some(c) => name.push(c),
                        }
                    };
                    if !closed {
                        return Err(TemplateError::Unmatched { template: template(), brace: '{' });
                    }
                    parts.push(Part::Literal(std::mem::take(&mut literal)));
                    parts
                        .push(placeholder(&name).ok_or_else(|| TemplateError::Unknown { template: template(), name })?);
                }
                c => literal.push(c),
            }
        }
        parts.push(Part::Literal(literal));
        parts.retain(|p| !matches!(p, Part::Literal(l) if l.is_empty()));
        Ok(Self { text, parts: Some(parts) })
    }

    /// What was typed.
    pub fn text(&self) -> String {
        self.text.display().to_string()
    }

    /// Whether it uses `{k}`.
    pub fn uses_k(&self) -> bool {
        self.parts.iter().flatten().any(|p| *p == Part::K)
    }

    /// Refuses `{k}` for `command`, which has no k.
    pub fn require_no_k(&self, command: &'static str) -> Result<(), TemplateError> {
        if self.uses_k() {
            return Err(TemplateError::NoK { template: self.text(), command });
        }
        Ok(())
    }

    /// The output path for one input.
    pub fn expand(&self, fields: Fields<'_>) -> PathBuf {
        let Some(parts) = &self.parts else { return self.text.clone() };
        let mut out = String::new();
        for part in parts {
            match part {
                Part::Literal(l) => out.push_str(l),
                Part::Stem => out.push_str(fields.stem),
                Part::K => out.push_str(fields.k.unwrap_or("k")),
                Part::Index { width } => out.push_str(&format!("{:0width$}", fields.index)),
            }
        }
        PathBuf::from(out)
    }
}

/// The placeholder a `{name}` stands for.
fn placeholder(name: &str) -> Option<Part> {
    match name {
        "stem" => Some(Part::Stem),
        "k" => Some(Part::K),
        "index" => Some(Part::Index { width: 0 }),
        _ => {
            let width = name.strip_prefix("index:")?;
            let width: usize = width.parse().ok().filter(|w| (1..=MAX_INDEX_WIDTH).contains(w))?;
            Some(Part::Index { width })
        }
    }
}

/// `{stem}` of an input: its file name without the last extension (`a.b.exr` → `a.b`; a
/// folder's own name).
pub fn stem_of(input: &Path) -> String {
    input.file_stem().map_or_else(|| input.display().to_string(), |s| s.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expand(template: &str, stem: &str, k: Option<&str>, index: usize) -> String {
        let t = OutputTemplate::parse(Path::new(template)).unwrap();
        t.expand(Fields { stem, k, index }).display().to_string()
    }

    #[test]
    fn placeholders_expand() {
        assert_eq!(expand("out/{stem}_k{k}.png", "frame", Some("0.01"), 3), "out/frame_k0.01.png");
        assert_eq!(expand("{index}-{stem}.exr", "a", None, 12), "12-a.exr");
        assert_eq!(expand("f{index:4}.png", "a", None, 7), "f0007.png");
        assert_eq!(expand("f{index:2}.png", "a", None, 12345), "f12345.png");
        assert_eq!(expand("{{{stem}}}.png", "a", None, 1), "{a}.png");
        assert_eq!(expand("{stem}{stem}", "ab", None, 1), "abab");
    }

    #[test]
    fn a_name_without_braces_is_verbatim() {
        let t = OutputTemplate::parse(Path::new("out/a.png")).unwrap();
        assert_eq!(t.parts, None);
        assert_eq!(t.expand(Fields { stem: "x", k: None, index: 9 }), PathBuf::from("out/a.png"));
        assert_eq!(expand("a{{b}}.png", "x", None, 1), "a{b}.png");
    }

    #[test]
    fn bad_templates_are_refused_with_the_placeholder() {
        let err = |s: &str| OutputTemplate::parse(Path::new(s)).unwrap_err();
        let unknown = err("out/{name}.png");
        assert_eq!(unknown, TemplateError::Unknown { template: "out/{name}.png".into(), name: "name".into() });
        assert!(unknown
            .to_string()
            .starts_with("-o `out/{name}.png`: unknown placeholder `{name}`; the placeholders are {stem}, {k}"));
        assert!(matches!(err("{index:0}"), TemplateError::Unknown { .. }));
        assert!(matches!(err("{index:x}"), TemplateError::Unknown { .. }));
        assert!(matches!(err("{Stem}"), TemplateError::Unknown { .. }));
        assert_eq!(err("out/{stem.png"), TemplateError::Unmatched { template: "out/{stem.png".into(), brace: '{' });
        assert_eq!(err("out/stem}.png"), TemplateError::Unmatched { template: "out/stem}.png".into(), brace: '}' });
        assert!(matches!(err("a{b{stem}}"), TemplateError::Unmatched { brace: '{', .. }));
    }

    #[test]
    fn k_is_refused_where_there_is_none() {
        let t = OutputTemplate::parse(Path::new("{stem}_{k}.exr")).unwrap();
        assert!(t.uses_k());
        let e = t.require_no_k("xyz").unwrap_err();
        assert_eq!(e.to_string(), "-o `{stem}_{k}.exr`: {k} names render's k; `spectone xyz` has none");
        assert!(OutputTemplate::parse(Path::new("{stem}.exr")).unwrap().require_no_k("xyz").is_ok());
    }

    #[test]
    fn stems() {
        assert_eq!(stem_of(Path::new("frames/a.0001.exr")), "a.0001");
        assert_eq!(stem_of(Path::new("bands/")), "bands");
        assert_eq!(stem_of(Path::new("seed")), "seed");
    }
}
