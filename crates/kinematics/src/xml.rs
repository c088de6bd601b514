//! XML read the way TinyXML2 11 (urdfdom's XML parser) reads it, into a small tree of
//! elements for the URDF reader.
//!
//! Why not an XML library: a conforming parser (roxmltree, quick-xml's namespace reader)
//! refuses much that TinyXML2 accepts and urdfdom, and so Pinocchio, loads: an attribute
//! with an undeclared namespace prefix (`drake:acceleration="2.5"`), a `&` that starts
//! no entity, `--` inside a comment, `<` inside an attribute value, a name such as
//! `a:b:c`, bytes that are not UTF-8, text after a NUL byte. TinyXML2 has no namespaces
//! at all: `xacro:include` is an element named `xacro:include`. The rules below are
//! TinyXML2's, each one pinned by a test in `tests/urdfdom_rules.rs`:
//!
//! - the text ends at its first NUL byte (urdfdom hands TinyXML2 a C string);
//! - leading whitespace, then a UTF-8 byte order mark, are skipped; whitespace is C's
//!   `isspace` (space, tab, LF, VT, FF, CR);
//! - `<?...?>` (an XML declaration or any processing instruction) is allowed only at
//!   the top level before anything else; `<!--...-->` comments, `<![CDATA[...]]>`,
//!   and `<!...>` up to the first `>` (a DOCTYPE) are skipped;
//! - a name starts with a letter, `_`, `:` or any byte >= 0x80 and goes on with those,
//!   digits, `.` and `-`; attributes need `=` and a quoted value (whitespace between
//!   attributes is optional), and may not repeat within an element;
//! - attribute values expand `&amp; &lt; &gt; &quot; &apos;` and numeric references
//!   `&#N;`/`&#xH;`; any other `&` stays as written; line ends become LF;
//! - a closing tag must match the open element (it may carry attributes, which are
//!   ignored); an element nested 499 open elements deep is refused (TinyXML2's
//!   `TINYXML2_MAX_ELEMENT_DEPTH` of 500 counts the document too);
//! - text must be followed by a `<`; several top-level elements are allowed, and a
//!   closing tag at the top level ends the document.
//!
//! The tree keeps only elements (text and comments carry nothing URDF reads), each with
//! its name as written, its attributes in order and its byte offset for line numbers.

use std::borrow::Cow;

/// TinyXML2's `TINYXML2_MAX_ELEMENT_DEPTH`: its parse depth counts the document and each
/// open element, and reaching this is an error, so at most this - 2 elements nest.
pub(crate) const MAX_DEPTH: usize = 500;

/// A parse error: where (byte offset into the text) and what, in our words.
#[derive(Debug)]
pub(crate) struct XmlError {
    pub offset: usize,
    pub message: String,
}

/// What the text held that TinyXML2 skips and a user may want to know about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Notice {
    /// The text was cut at a NUL byte at this offset (more text followed).
    CutAtNul(usize),
    /// A `<!...>` (a DOCTYPE) at this offset was skipped; its entities are not defined.
    Skipped(usize),
    /// A closing tag at the top level (this offset) ended the document early.
    StrayClose(usize),
}

struct ElementData<'t> {
    name: &'t str,
    offset: usize,
    attributes: Vec<(&'t str, Cow<'t, str>)>,
    children: Vec<usize>,
    parent: Option<usize>,
}

/// A parsed document: its top-level elements and what was skipped.
pub(crate) struct Document<'t> {
    elements: Vec<ElementData<'t>>,
    top: Vec<usize>,
    /// Parts skipped on the way, in text order.
    pub notices: Vec<Notice>,
}

/// An element of a [`Document`].
#[derive(Clone, Copy)]
pub(crate) struct Node<'a, 't> {
    doc: &'a Document<'t>,
    id: usize,
}

impl<'a, 't> Node<'a, 't> {
    fn data(&self) -> &'a ElementData<'t> {
        &self.doc.elements[self.id]
    }

    /// The name as written, prefix included (`xacro:include`).
    pub(crate) fn tag(&self) -> &'t str {
        self.data().name
    }

    /// Byte offset of the element's `<`.
    pub(crate) fn offset(&self) -> usize {
        self.data().offset
    }

    /// The value of the attribute named exactly `name`, entities expanded.
    pub(crate) fn attribute(&self, name: &str) -> Option<&'a str> {
        self.data()
            .attributes
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.as_ref())
    }

    /// The attribute names, in the order written.
    pub(crate) fn attribute_names(self) -> impl Iterator<Item = &'t str> + 'a {
        let data: &'a ElementData<'t> = &self.doc.elements[self.id];
        data.attributes.iter().map(|(n, _)| *n)
    }

    /// The child elements, in order.
    pub(crate) fn children(self) -> impl Iterator<Item = Node<'a, 't>> + 'a {
        let doc = self.doc;
        doc.elements[self.id]
            .children
            .iter()
            .map(move |&id| Node { doc, id })
    }

    /// The parent element (`None` at the top level).
    pub(crate) fn parent(&self) -> Option<Node<'a, 't>> {
        self.data().parent.map(|id| Node { doc: self.doc, id })
    }

    /// Every element below this one, in document order.
    pub(crate) fn descendants(self) -> impl Iterator<Item = Node<'a, 't>> + 'a {
        // Elements are stored in document order and a subtree is contiguous.
        let doc = self.doc;
        let end = subtree_end(doc, self.id);
        (self.id + 1..end).map(move |id| Node { doc, id })
    }
}

/// One past the last element of `id`'s subtree.
fn subtree_end(doc: &Document<'_>, mut id: usize) -> usize {
    while let Some(&last) = doc.elements[id].children.last() {
        id = last;
    }
    id + 1
}

impl<'t> Document<'t> {
    /// The top-level elements, in order.
    pub(crate) fn top_level<'a>(&'a self) -> impl Iterator<Item = Node<'a, 't>> + 'a {
        self.top.iter().map(move |&id| Node { doc: self, id })
    }
}

/// C's `isspace` in the "C" locale.
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

fn is_name_start(b: u8) -> bool {
    b >= 0x80 || b.is_ascii_alphabetic() || b == b':' || b == b'_'
}

fn is_name_char(b: u8) -> bool {
    is_name_start(b) || b.is_ascii_digit() || b == b'.' || b == b'-'
}

struct Parser<'t> {
    text: &'t str,
    b: &'t [u8],
}

impl<'t> Parser<'t> {
    fn skip_space(&self, mut p: usize) -> usize {
        while p < self.b.len() && is_space(self.b[p]) {
            p += 1;
        }
        p
    }

    fn starts(&self, p: usize, s: &str) -> bool {
        self.b[p..].starts_with(s.as_bytes())
    }

    /// Offset just past the first `end` at or after `from`.
    fn find(&self, from: usize, end: &str) -> Option<usize> {
        self.text
            .get(from..)?
            .find(end)
            .map(|i| from + i + end.len())
    }

    fn name(&self, p: usize) -> (&'t str, usize) {
        if p >= self.b.len() || !is_name_start(self.b[p]) {
            return ("", p);
        }
        let mut q = p + 1;
        while q < self.b.len() && is_name_char(self.b[q]) {
            q += 1;
        }
        // Names end at an ASCII byte (every byte >= 0x80 is a name byte): a char boundary.
        (&self.text[p..q], q)
    }
}

fn error(offset: usize, message: impl Into<String>) -> XmlError {
    XmlError {
        offset,
        message: message.into(),
    }
}

/// Parses `text` (cut at its first NUL) as TinyXML2 does.
pub(crate) fn parse(text: &str) -> Result<Document<'_>, XmlError> {
    let mut notices = Vec::new();
    let text = match text.find('\0') {
        Some(nul) => {
            if text[nul..].chars().any(|c| c != '\0' && !c.is_whitespace()) {
                notices.push(Notice::CutAtNul(nul));
            }
            &text[..nul]
        }
        None => text,
    };
    let parser = Parser {
        text,
        b: text.as_bytes(),
    };
    let b = parser.b;
    let mut doc = Document {
        elements: Vec::new(),
        top: Vec::new(),
        notices,
    };
    let mut p = parser.skip_space(0);
    if parser.starts(p, "\u{feff}") {
        p += 3;
    }
    if parser.skip_space(p) >= b.len() {
        return Err(error(p, "the text holds no XML"));
    }
    // Open elements, innermost last.
    let mut stack: Vec<usize> = Vec::new();
    // Whether every top-level node so far was a declaration.
    let mut only_declarations = true;
    loop {
        let node_start = p;
        p = parser.skip_space(p);
        if p >= b.len() {
            if let Some(&open) = stack.last() {
                let e = &doc.elements[open];
                let cut = if matches!(doc.notices.first(), Some(Notice::CutAtNul(_))) {
                    " (it stops at a NUL character: urdfdom reads up to the first one)"
                } else {
                    ""
                };
                return Err(error(
                    b.len(),
                    format!("the text ends before <{}> is closed{cut}", e.name),
                ));
            }
            break;
        }
        if parser.starts(p, "<?") {
            let end = parser
                .find(p + 2, "?>")
                .ok_or_else(|| error(p, "a '<?' that no '?>' closes"))?;
            if !stack.is_empty() || !only_declarations {
                return Err(error(
                    p,
                    "an XML declaration or processing instruction after the start \
                     (TinyXML2 allows them only before everything else)",
                ));
            }
            p = end;
            continue;
        }
        if stack.is_empty() {
            only_declarations = false;
        }
        if parser.starts(p, "<!--") {
            p = parser
                .find(p + 4, "-->")
                .ok_or_else(|| error(p, "a comment that no '-->' closes"))?;
        } else if parser.starts(p, "<![CDATA[") {
            p = parser
                .find(p + 9, "]]>")
                .ok_or_else(|| error(p, "a CDATA section that no ']]>' closes"))?;
        } else if parser.starts(p, "<!") {
            doc.notices.push(Notice::Skipped(p));
            p = parser
                .find(p + 2, ">")
                .ok_or_else(|| error(p, "a '<!' that no '>' closes"))?;
        } else if b[p] == b'<' {
            p = element(&parser, &mut doc, &mut stack, p)?;
            if p == usize::MAX {
                break; // a closing tag at the top level: TinyXML2 stops there
            }
        } else {
            // Text runs to the next '<', which must exist and not be the last byte.
            match parser.text[p..].find('<').map(|i| p + i) {
                Some(lt) if lt + 1 < b.len() => p = lt,
                _ => {
                    return Err(error(
                        node_start.max(p),
                        "text that no element follows (TinyXML2 refuses text at the end)",
                    ));
                }
            }
        }
    }
    if doc.top.is_empty() {
        return Err(error(0, "there is no XML element"));
    }
    Ok(doc)
}

/// Parses the tag at `lt`; returns the offset after it, or `usize::MAX` for a closing
/// tag at the top level.
fn element<'t>(
    parser: &Parser<'t>,
    doc: &mut Document<'t>,
    stack: &mut Vec<usize>,
    lt: usize,
) -> Result<usize, XmlError> {
    let b = parser.b;
    let mut q = parser.skip_space(lt + 1);
    let closing = q < b.len() && b[q] == b'/';
    if closing {
        q += 1;
    }
    let (name, after) = parser.name(q);
    if name.is_empty() {
        return Err(error(lt, "a '<' that starts no element name"));
    }
    q = after;
    let mut attributes: Vec<(&'t str, Cow<'t, str>)> = Vec::new();
    let self_closed = loop {
        q = parser.skip_space(q);
        if q >= b.len() {
            return Err(error(lt, format!("the text ends inside the tag <{name}>")));
        }
        if is_name_start(b[q]) {
            let at = q;
            let (attribute, after) = parser.name(q);
            q = parser.skip_space(after);
            if q >= b.len() || b[q] != b'=' {
                return Err(error(
                    at,
                    format!("attribute '{attribute}' has no '=' value"),
                ));
            }
            q = parser.skip_space(q + 1);
            let quote = match b.get(q) {
                Some(&c @ (b'"' | b'\'')) => c,
                _ => {
                    return Err(error(
                        at,
                        format!("the value of attribute '{attribute}' is not in quotes"),
                    ));
                }
            };
            let start = q + 1;
            let end = b[start..]
                .iter()
                .position(|&c| c == quote)
                .map(|i| start + i)
                .ok_or_else(|| {
                    error(
                        at,
                        format!("the value of attribute '{attribute}' is not closed"),
                    )
                })?;
            if attributes.iter().any(|(n, _)| *n == attribute) {
                return Err(error(
                    at,
                    format!("the attribute '{attribute}' appears twice"),
                ));
            }
            attributes.push((attribute, expand(&parser.text[start..end])));
            q = end + 1;
        } else if b[q] == b'>' {
            q += 1;
            break false;
        } else if parser.starts(q, "/>") {
            q += 2;
            break true;
        } else {
            let c = parser.text[q..].chars().next().unwrap_or('?');
            return Err(error(
                q,
                format!("unexpected character {c:?} in the tag <{name}>"),
            ));
        }
    };
    if closing && !self_closed {
        let Some(open) = stack.pop() else {
            doc.notices.push(Notice::StrayClose(lt));
            return Ok(usize::MAX);
        };
        let expected = doc.elements[open].name;
        if expected != name {
            return Err(error(
                lt,
                format!("closing tag </{name}> does not match the open <{expected}>"),
            ));
        }
        return Ok(q);
    }
    // `</a/>` is, to TinyXML2, an empty element `a`.
    let id = doc.elements.len();
    let parent = stack.last().copied();
    doc.elements.push(ElementData {
        name,
        offset: lt,
        attributes,
        children: Vec::new(),
        parent,
    });
    match parent {
        Some(parent) => doc.elements[parent].children.push(id),
        None => doc.top.push(id),
    }
    if !self_closed {
        stack.push(id);
        if stack.len() + 1 >= MAX_DEPTH {
            return Err(error(lt, format!("elements nested {} deep", stack.len())));
        }
    }
    Ok(q)
}

/// An attribute value as TinyXML2 returns it: line ends normalised to LF, the five
/// predefined entities and numeric character references expanded, any other `&` kept.
fn expand(raw: &str) -> Cow<'_, str> {
    if !raw.contains(['&', '\r']) {
        return Cow::Borrowed(raw);
    }
    let b = raw.as_bytes();
    let mut out = String::with_capacity(raw.len());
    let mut p = 0;
    while p < b.len() {
        match b[p] {
            b'\r' => {
                out.push('\n');
                p += if b.get(p + 1) == Some(&b'\n') { 2 } else { 1 };
            }
            b'\n' => {
                out.push('\n');
                p += if b.get(p + 1) == Some(&b'\r') { 2 } else { 1 };
            }
            b'&' if b.get(p + 1) == Some(&b'#') => match char_reference(raw, p) {
                Some((0, _)) => return Cow::Owned(out), // TinyXML2 writes a NUL: the value ends
                Some((code, next)) => {
                    out.push(char::from_u32(code).unwrap_or(char::REPLACEMENT_CHARACTER));
                    p = next;
                }
                None => {
                    out.push('&');
                    p += 1;
                }
            },
            b'&' => {
                let named = [
                    ("amp;", '&'),
                    ("lt;", '<'),
                    ("gt;", '>'),
                    ("quot;", '"'),
                    ("apos;", '\''),
                ]
                .into_iter()
                .find(|(n, _)| raw[p + 1..].starts_with(n));
                match named {
                    Some((n, c)) => {
                        out.push(c);
                        p += 1 + n.len();
                    }
                    None => {
                        out.push('&');
                        p += 1;
                    }
                }
            }
            _ => {
                let c = raw[p..].chars().next().expect("p is a char boundary");
                out.push(c);
                p += c.len_utf8();
            }
        }
    }
    Cow::Owned(out)
}

/// TinyXML2's reading of `&#...;` at `amp`: the code point and the offset after the
/// `;`, or `None` when the `&` stays as written. Its quirks are kept: the digits are
/// those between the last `#` (or `x`) before the next `;` and that `;`, so `&#x;` is
/// code point 0.
fn char_reference(raw: &str, amp: usize) -> Option<(u32, usize)> {
    const MAX_CODE_POINT: u64 = 0x10_FFFF;
    let b = raw.as_bytes();
    let (hex, first) = match b.get(amp + 2) {
        None => return None,
        Some(b'x') => (true, amp + 3),
        Some(_) => (false, amp + 2),
    };
    if first >= b.len() {
        return None;
    }
    let semicolon = first + raw[first..].find(';')?;
    let terminator = if hex { b'x' } else { b'#' };
    let (radix, mut mult, mut code) = (if hex { 16 } else { 10 }, 1u64, 0u64);
    let mut q = semicolon;
    while q > 0 && b[q - 1] != terminator {
        q -= 1;
        let digit = (b[q] as char).to_digit(radix)?;
        code += u64::from(digit) * mult;
        mult = (mult * u64::from(radix)).min(MAX_CODE_POINT);
    }
    if code > MAX_CODE_POINT {
        return None;
    }
    Some((u32::try_from(code).ok()?, semicolon + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn char_references_follow_tinyxml2() {
        assert_eq!(expand("a&#98;c"), "abc");
        assert_eq!(expand("&#x41;&#X41;"), "A&#X41;"); // only lower-case x is hex
        assert_eq!(expand("b&#xZZ;"), "b&#xZZ;"); // not digits: kept
        assert_eq!(expand("&#x1x42;"), "B"); // digits after the last 'x'
        assert_eq!(expand("ab&#x;cd"), "ab"); // code point 0 ends the value
        assert_eq!(expand("&#1114112;"), "&#1114112;"); // past U+10FFFF: kept
        assert_eq!(
            expand("&amp;&lt;&gt;&quot;&apos;&foo; & &amp"),
            "&<>\"'&foo; & &amp"
        );
        assert_eq!(expand("a\r\nb\rc\n\rd"), "a\nb\nc\nd");
    }
}
