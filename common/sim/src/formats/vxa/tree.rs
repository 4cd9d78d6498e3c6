//! A small element tree of a .vxa document, built from quick-xml events, so that the importer can
//! check every element against the schema and name it (path and line) in errors.

use quick_xml::escape::resolve_predefined_entity;
use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};

use super::VxaError;

/// One XML element: name, attributes, text (character data and CDATA, concatenated and
/// trimmed), children, and the line it starts on.
#[derive(Debug, Default)]
pub(super) struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub text: String,
    pub children: Vec<Element>,
    pub line: usize,
}

impl Element {
    /// The value of attribute `key`, if present.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The children called `name`.
    pub fn children_named<'a>(&'a self, name: &str) -> impl Iterator<Item = &'a Element> + 'a {
        let name = name.to_owned();
        self.children.iter().filter(move |c| c.name == name)
    }
}

/// 1-based line of byte offset `pos` in `text`.
fn line_of(text: &str, pos: u64) -> usize {
    let pos = usize::try_from(pos).unwrap_or(usize::MAX).min(text.len());
    text.as_bytes()[..pos]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Parses `text` into its root element.
///
/// With `stop_at` (a path of element names from the root, e.g. `["VXA", "VXC", "Structure"]`),
/// reading stops when that element starts: it and everything after it are left out. That lets a
/// settings template be read even when its structure section is malformed.
pub(super) fn parse(text: &str, stop_at: Option<&[&str]>) -> Result<Element, VxaError> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    // The character data since the last markup: text runs and the references between them
    // (quick-xml reports `&amp;` and `&#38;` as events of their own).
    let mut run = String::new();
    let xml_error = |reader: &Reader<&[u8]>, message: String| VxaError::Xml {
        line: line_of(text, reader.error_position().max(reader.buffer_position())),
        message,
    };
    loop {
        let line = line_of(text, reader.buffer_position());
        let event = reader
            .read_event()
            .map_err(|e| xml_error(&reader, e.to_string()))?;
        if !matches!(event, Event::Text(_) | Event::GeneralRef(_)) {
            append_text(&mut stack, run.trim());
            run.clear();
        }
        match event {
            Event::Start(ref start) | Event::Empty(ref start) => {
                let is_empty = matches!(event, Event::Empty(_));
                let name = start.name().as_ref().to_owned();
                if let Some(stop) = stop_at {
                    let depth_matches = stack.len() + 1 == stop.len();
                    if depth_matches
                        && stack
                            .iter()
                            .map(|e| e.name.as_str())
                            .chain([name.as_str()])
                            .eq(stop.iter().copied())
                    {
                        break;
                    }
                }
                let mut element = Element {
                    name,
                    line,
                    ..Element::default()
                };
                for attr in start.attributes() {
                    let attr = attr.map_err(|e| xml_error(&reader, e.to_string()))?;
                    let key = attr.key.as_ref().to_owned();
                    let value = attr
                        .normalized_value(XmlVersion::Implicit1_0)
                        .map_err(|e| xml_error(&reader, e.to_string()))?;
                    element.attrs.push((key, value.into_owned()));
                }
                if is_empty {
                    close(&mut stack, &mut root, element, &reader, &xml_error)?;
                } else {
                    stack.push(element);
                }
            }
            Event::End(_) => {
                let element = stack
                    .pop()
                    .ok_or_else(|| xml_error(&reader, "unexpected end tag".into()))?;
                close(&mut stack, &mut root, element, &reader, &xml_error)?;
            }
            Event::Text(t) => run.push_str(&t.into_inner()),
            Event::GeneralRef(r) => {
                let resolved = if r.is_char_ref() {
                    r.resolve_char_ref()
                        .map_err(|e| xml_error(&reader, e.to_string()))?
                        .map(String::from)
                } else {
                    resolve_predefined_entity(&r).map(str::to_owned)
                };
                let text = resolved.ok_or_else(|| {
                    xml_error(
                        &reader,
                        format!("unknown entity or character reference &{};", &*r),
                    )
                })?;
                run.push_str(&text);
            }
            Event::CData(c) => append_text(&mut stack, c.into_inner().trim()),
            Event::Eof => break,
            Event::Decl(_) | Event::Comment(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    // Close whatever is still open (only after `stop_at`; otherwise the document is truncated).
    if !stack.is_empty() && stop_at.is_none() {
        let open = stack.last().map(|e| e.name.clone()).unwrap_or_default();
        return Err(VxaError::Xml {
            line: line_of(text, text.len() as u64),
            message: format!("the document ends inside <{open}>"),
        });
    }
    while let Some(element) = stack.pop() {
        close(&mut stack, &mut root, element, &reader, &xml_error)?;
    }
    root.ok_or(VxaError::Xml {
        line: 1,
        message: "the document has no root element".into(),
    })
}

fn append_text(stack: &mut [Element], s: &str) {
    if let Some(top) = stack.last_mut() {
        if !s.is_empty() {
            if !top.text.is_empty() {
                top.text.push(' ');
            }
            top.text.push_str(s);
        }
    }
}

fn close<'r>(
    stack: &mut [Element],
    root: &mut Option<Element>,
    element: Element,
    reader: &'r Reader<&'r [u8]>,
    xml_error: &impl Fn(&'r Reader<&'r [u8]>, String) -> VxaError,
) -> Result<(), VxaError> {
    match stack.last_mut() {
        Some(parent) => parent.children.push(element),
        None if root.is_none() => *root = Some(element),
        None => return Err(xml_error(reader, "more than one root element".into())),
    }
    Ok(())
}
