//! A small reader of the SVG documents linedraw writes, for tests (included with `#[path]`):
//! tags with their attributes, and path data made of absolute `M`, `L` and `Z` commands.
//! Anything else (relative or curved path commands, unterminated tags or quotes) is a test
//! failure, so that the tests also check the writer's output stays that plain.
#![allow(dead_code)]

use glam::Vec2;
use std::collections::BTreeMap;

/// The kind of a tag.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TagType {
    /// `<name ...>`
    Start,
    /// `</name>`
    End,
    /// `<name .../>`
    Empty,
}

/// One tag of a document.
#[derive(Clone, Debug)]
pub struct Tag {
    pub name: String,
    pub ty: TagType,
    pub attrs: BTreeMap<String, String>,
}

/// Every tag of `doc` in document order (the XML declaration, comments and text left out).
pub fn tags(doc: &str) -> Vec<Tag> {
    let mut out = Vec::new();
    let mut rest = doc;
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        if let Some(r) = rest.strip_prefix("!--") {
            let end = r.find("-->").expect("comment ends");
            rest = &r[end + 3..];
            continue;
        }
        if rest.starts_with('?') || rest.starts_with('!') {
            let end = rest.find('>').expect("declaration ends");
            rest = &rest[end + 1..];
            continue;
        }
        if let Some(r) = rest.strip_prefix('/') {
            let end = r.find('>').expect("end tag ends");
            out.push(Tag {
                name: r[..end].trim().to_string(),
                ty: TagType::End,
                attrs: BTreeMap::new(),
            });
            rest = &r[end + 1..];
            continue;
        }
        let name_end = rest
            .find(|c: char| c.is_whitespace() || c == '/' || c == '>')
            .expect("tag name ends");
        let name = rest[..name_end].to_string();
        rest = &rest[name_end..];
        let mut attrs = BTreeMap::new();
        let ty = loop {
            rest = rest.trim_start();
            if let Some(r) = rest.strip_prefix("/>") {
                rest = r;
                break TagType::Empty;
            }
            if let Some(r) = rest.strip_prefix('>') {
                rest = r;
                break TagType::Start;
            }
            let eq = rest.find('=').expect("attribute has a value");
            let key = rest[..eq].trim().to_string();
            assert!(
                !key.is_empty() && !key.contains(char::is_whitespace),
                "attribute name {key:?} in <{name}>"
            );
            let r = rest[eq + 1..].trim_start();
            let quote = r.chars().next().expect("attribute value");
            assert!(quote == '"' || quote == '\'', "unquoted value of {key}");
            let end = r[1..].find(quote).expect("attribute value ends");
            let value = unescape(&r[1..1 + end]);
            assert!(
                attrs.insert(key.clone(), value).is_none(),
                "attribute {key} twice in <{name}>"
            );
            rest = &r[end + 2..];
        };
        out.push(Tag { name, ty, attrs });
    }
    out
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// One element of a parsed document: tag name, attributes and the id of the enclosing group.
#[derive(Clone, Debug)]
pub struct Elem {
    pub name: String,
    pub attrs: BTreeMap<String, String>,
    pub group: Option<String>,
}

/// The root `<svg>` attributes and every other element (start or empty tags) in document
/// order, each with the id of the `<g>` it is in (`None` for groups themselves and for
/// elements outside any group). Groups do not nest in linedraw's output.
pub fn parse(doc: &str) -> (BTreeMap<String, String>, Vec<Elem>) {
    let mut root = None;
    let mut elems = Vec::new();
    let mut group: Option<String> = None;
    for t in tags(doc) {
        match (t.name.as_str(), t.ty) {
            ("svg", TagType::Start) => {
                assert!(root.is_none(), "one root");
                root = Some(t.attrs);
            }
            ("svg", _) => {}
            ("g", TagType::Start) => {
                assert!(group.is_none(), "nested group");
                group = t.attrs.get("id").cloned();
                elems.push(Elem {
                    name: "g".into(),
                    attrs: t.attrs,
                    group: None,
                });
            }
            ("g", TagType::Empty) => elems.push(Elem {
                name: "g".into(),
                attrs: t.attrs,
                group: None,
            }),
            ("g", TagType::End) => group = None,
            (_, TagType::End) => {}
            (n, _) => elems.push(Elem {
                name: n.to_string(),
                attrs: t.attrs,
                group: group.clone(),
            }),
        }
    }
    (root.expect("an <svg> root"), elems)
}

/// Ids of the groups in document order.
pub fn group_ids(elems: &[Elem]) -> Vec<String> {
    elems
        .iter()
        .filter(|e| e.name == "g")
        .map(|e| e.attrs["id"].clone())
        .collect()
}

/// The `<path>` elements of one group.
pub fn paths<'a>(elems: &'a [Elem], group: &str) -> Vec<&'a Elem> {
    elems
        .iter()
        .filter(|e| e.name == "path" && e.group.as_deref() == Some(group))
        .collect()
}

/// Absolute vertices of each subpath of path data, and whether each ends with `Z`. Accepts
/// `M`, `L` (coordinates after `M` are further line-to points, as SVG says) and `Z`, numbers
/// separated by spaces or commas; panics on anything else.
pub fn subpaths(d: &str) -> Vec<(Vec<Vec2>, bool)> {
    let mut out: Vec<(Vec<Vec2>, bool)> = Vec::new();
    let mut nums: Vec<f32> = Vec::new();
    let mut cmd: Option<char> = None;
    let flush = |cmd: Option<char>, nums: &mut Vec<f32>, out: &mut Vec<(Vec<Vec2>, bool)>| {
        let Some(c) = cmd else {
            assert!(nums.is_empty(), "numbers before a command in {d:?}");
            return;
        };
        match c {
            'M' | 'L' => {
                assert!(
                    !nums.is_empty() && nums.len().is_multiple_of(2),
                    "{c} needs coordinate pairs in {d:?}"
                );
                for (k, xy) in nums.chunks(2).enumerate() {
                    let p = Vec2::new(xy[0], xy[1]);
                    if c == 'M' && k == 0 {
                        out.push((vec![p], false));
                    } else {
                        out.last_mut().expect("L after M").0.push(p);
                    }
                }
            }
            'Z' => {
                assert!(nums.is_empty(), "Z takes no numbers in {d:?}");
                out.last_mut().expect("Z after M").1 = true;
            }
            _ => unreachable!(),
        }
        nums.clear();
    };
    for tok in d
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
    {
        let mut t = tok;
        while let Some(c) = t.chars().next().filter(|c| c.is_ascii_alphabetic()) {
            assert!(
                matches!(c, 'M' | 'L' | 'Z'),
                "unexpected path command {c:?} in {d:?}"
            );
            flush(cmd, &mut nums, &mut out);
            cmd = Some(c);
            t = &t[1..];
        }
        if !t.is_empty() {
            nums.push(
                t.parse()
                    .unwrap_or_else(|_| panic!("number {t:?} in {d:?}")),
            );
        }
    }
    flush(cmd, &mut nums, &mut out);
    out
}
