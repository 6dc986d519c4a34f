//! An XML document as its leaves: each element that holds text, with the elements above it and
//! their attributes, for the readers that pick values by path (GDAL's metadata in a TIFF,
//! EnMAP's `METADATA.XML`). Parsed by `quick-xml` (XML 1.0, W3C 2008); an element left open at the
//! end of the text (a truncated file) is an error, not a shorter document.

use quick_xml::errors::SyntaxError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};
use thiserror::Error;

/// Why a text is not a whole XML document.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum XmlError {
    /// The parser refused the text at a byte offset.
    #[error("not well-formed XML at byte {position}: {reason}")]
    Syntax { position: u64, reason: String },
    /// The text ends inside an element (the path of the open elements, joined by `/`).
    #[error("the XML ends inside <{0}> (truncated?)")]
    Unclosed(String),
    /// No element at all.
    #[error("no XML element")]
    Empty,
}

/// One element on a leaf's path.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Its name (with any prefix).
    pub name: String,
    /// Its attributes, unescaped, in the order written.
    pub attributes: Vec<(String, String)>,
}

impl Element {
    /// The value of the attribute `name`, if given.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }
}

/// An element holding text: the path from the root element to it, and its trimmed text.
#[derive(Debug, Clone, PartialEq)]
pub struct Leaf {
    /// The root element first, the text's own element last.
    pub path: Vec<Element>,
    /// The text, trimmed; entity references are kept as written (`&amp;`).
    pub text: String,
}

impl Leaf {
    /// Whether the names on the path are `names`.
    pub fn is_at(&self, names: &[&str]) -> bool {
        self.path.len() == names.len() && self.path.iter().zip(names).all(|(e, n)| e.name == *n)
    }

    /// The element the text is in.
    pub fn element(&self) -> &Element {
        self.path.last().expect("a leaf has the element that holds its text")
    }
}

/// The leaves of `xml` in document order, and the root element's name.
///
/// Example: `<a><b n="1">2</b></a>` has one leaf, `a/b` with `n = 1` and text `2`.
///
/// ```
/// use spectone::core::formats::xml_leaves::leaves;
/// let (root, found) = leaves(r#"<a><b n="1"> 2 </b></a>"#).unwrap();
/// assert_eq!((root.as_str(), found[0].text.as_str()), ("a", "2"));
/// assert!(found[0].is_at(&["a", "b"]) && found[0].element().attribute("n") == Some("1"));
/// assert!(leaves("<a><b>2</b>").is_err());
/// ```
pub fn leaves(xml: &str) -> Result<(String, Vec<Leaf>), XmlError> {
    let mut reader = Reader::from_str(xml);
    let mut open: Vec<(Element, String)> = Vec::new();
    let mut found = Vec::new();
    let mut root = None;
    loop {
        let syntax =
            |reader: &Reader<&[u8]>, reason: String| XmlError::Syntax { position: reader.error_position(), reason };
        let event = match reader.read_event() {
            Ok(event) => event,
            // Every syntax error but a bad `<!` says that the text ended inside a tag, comment or CDATA.
            Err(quick_xml::Error::Syntax(e)) if e != SyntaxError::InvalidBangMarkup => {
                return Err(XmlError::Unclosed(open_path(&open)))
            }
            Err(e) => return Err(syntax(&reader, e.to_string())),
        };
        match event {
            Event::Start(start) => {
                let element = element(&start, reader.error_position())?;
                root.get_or_insert_with(|| element.name.clone());
                open.push((element, String::new()));
            }
            Event::Empty(start) => {
                let element = element(&start, reader.error_position())?;
                root.get_or_insert(element.name);
            }
            Event::Text(text) => append(&mut open, &text.decode().map_err(|e| syntax(&reader, e.to_string()))?),
            Event::CData(text) => append(&mut open, &text.decode().map_err(|e| syntax(&reader, e.to_string()))?),
            Event::GeneralRef(entity) => {
                let name = entity.decode().map_err(|e| syntax(&reader, e.to_string()))?;
                append(&mut open, &format!("&{name};"));
            }
            Event::End(_) => {
                let text = open.last().map(|(_, t)| t.trim().to_string()).unwrap_or_default();
                if !text.is_empty() {
                    found.push(Leaf { path: open.iter().map(|(e, _)| e.clone()).collect(), text });
                }
                open.pop();
            }
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if !open.is_empty() {
        return Err(XmlError::Unclosed(open_path(&open)));
    }
    Ok((root.ok_or(XmlError::Empty)?, found))
}

/// The names of the open elements joined by `/` (`?` before the root element).
fn open_path(open: &[(Element, String)]) -> String {
    let names: Vec<&str> = open.iter().map(|(e, _)| e.name.as_str()).collect();
    if names.is_empty() {
        "?".to_string()
    } else {
        names.join("/")
    }
}

fn append(open: &mut [(Element, String)], text: &str) {
    if let Some((_, t)) = open.last_mut() {
        t.push_str(text);
    }
}

/// The element that `start` opens; a bad attribute is a syntax error at `position`.
fn element(start: &BytesStart, position: u64) -> Result<Element, XmlError> {
    let syntax = |e: &dyn std::fmt::Display| XmlError::Syntax { position, reason: e.to_string() };
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    let mut attributes = Vec::new();
    for attribute in start.attributes() {
        let attribute = attribute.map_err(|e| syntax(&e))?;
        let key = String::from_utf8_lossy(attribute.key.as_ref()).into_owned();
        let value = attribute.normalized_value(XmlVersion::Implicit1_0).map_err(|e| syntax(&e))?.into_owned();
        attributes.push((key, value));
    }
    Ok(Element { name, attributes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_leaves_keep_their_path_and_attributes() {
        let xml = r#"<?xml version="1.0"?><level_X><base><level>L2A</level></base>
            <specific><bandID number="2"><FWHMOfBand>6.5</FWHMOfBand></bandID><empty/></specific></level_X>"#;
        let (root, leaves) = leaves(xml).unwrap();
        assert_eq!(root, "level_X");
        assert_eq!(leaves.len(), 2);
        assert!(leaves[0].is_at(&["level_X", "base", "level"]) && leaves[0].text == "L2A");
        assert_eq!(leaves[1].path[2].attribute("number"), Some("2"));
    }

    #[test]
    fn truncated_and_mismatched_documents_are_refused() {
        assert_eq!(leaves("<a><b>1</b>"), Err(XmlError::Unclosed("a".to_string())));
        assert_eq!(leaves("<a><b x=\"1"), Err(XmlError::Unclosed("a".to_string())));
        assert!(matches!(leaves("<a><b>1</c></a>"), Err(XmlError::Syntax { .. })));
        assert!(matches!(leaves("<a><b x=1>1</b></a>"), Err(XmlError::Syntax { .. })));
        assert_eq!(leaves("  "), Err(XmlError::Empty));
    }
}
