//! Reading Mitsuba XML into an element tree that remembers, for every element, the file and
//! line it came from. `<include>` is expanded here (relative to the including file, inside the
//! scene's root folder, loops refused), so later stages see one tree.
//!
//! roxmltree gives the positions; the tree is our own so that included files can be spliced
//! in and attribute values rewritten (substitution, version upgrade) before interpretation.

use super::super::error::LoadError;
use super::super::paths::{Resolver, read_limited};
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Largest XML file read (a scene's XML, not its meshes).
pub const MAX_XML_BYTES: u64 = 64 << 20;
/// Deepest `<include>` nesting (deeper is taken for a loop the path check missed).
pub const MAX_INCLUDE_DEPTH: usize = 32;
/// Deepest element nesting accepted.
pub const MAX_ELEMENT_DEPTH: usize = 64;
/// Most elements in the whole scene.
pub const MAX_ELEMENTS: usize = 4_000_000;

/// One XML element with where it was written.
#[derive(Clone, Debug)]
pub struct Elem {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Elem>,
    pub file: Rc<PathBuf>,
    pub line: u32,
    /// Byte offset in its file (with `file`, a unique key for caches).
    pub offset: usize,
}

impl Elem {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// A key unique to this element (file and byte offset).
    pub fn key(&self) -> String {
        format!("{}@{}", self.file.display(), self.offset)
    }

    /// `file:line` for messages.
    pub fn at(&self) -> String {
        format!("{}:{}", self.file.display(), self.line)
    }

    /// An error about this element.
    pub fn err(&self, msg: impl std::fmt::Display) -> LoadError {
        LoadError::Invalid {
            file: self.file.as_ref().clone(),
            message: format!("line {}: {msg}", self.line),
        }
    }

    /// `err` with this element's file and line as what referenced a missing or unreadable
    /// file (a mesh, texture, map or include).
    pub fn referencing(&self, err: LoadError) -> LoadError {
        let by = Some(PathBuf::from(self.at()));
        match err {
            LoadError::NotFound { path, .. } => LoadError::NotFound {
                path,
                referenced_by: by,
            },
            LoadError::Io { path, source, .. } => LoadError::Io {
                path,
                referenced_by: by,
                source,
            },
            other => other,
        }
    }

    /// The plugin type (`type` attribute), or "" when absent.
    pub fn ty(&self) -> &str {
        self.attr("type").unwrap_or("")
    }
}

/// State of one read: the include stack and the element budget.
pub struct Reader {
    pub root: PathBuf,
    stack: Vec<PathBuf>,
    elements: usize,
}

impl Reader {
    pub fn new(root: PathBuf) -> Self {
        Reader {
            root,
            stack: Vec::new(),
            elements: 0,
        }
    }

    /// Read `file` from disk (its root element must be `<scene>`).
    pub fn read_file(&mut self, file: &Path, by: Option<&Elem>) -> Result<Elem, LoadError> {
        let key = file.canonicalize().unwrap_or_else(|_| file.to_path_buf());
        if let Some(pos) = self.stack.iter().position(|p| *p == key) {
            let chain: Vec<String> = self.stack[pos..]
                .iter()
                .chain(std::iter::once(&key))
                .map(|p| {
                    p.file_name()
                        .map_or(String::new(), |n| n.to_string_lossy().into())
                })
                .collect();
            let e = by.expect("the first file cannot be a loop");
            return Err(e.err(format!("include loop: {}", chain.join(" -> "))));
        }
        if self.stack.len() >= MAX_INCLUDE_DEPTH {
            let e = by.expect("depth grows through includes");
            return Err(e.err(format!("includes nest deeper than {MAX_INCLUDE_DEPTH}")));
        }
        let bytes = read_limited(file, by.map(|e| e.file.as_path()), MAX_XML_BYTES)?;
        let text = String::from_utf8(bytes)
            .map_err(|_| LoadError::invalid(file, "a Mitsuba scene must be UTF-8 text"))?;
        self.stack.push(key);
        let r = self.read_str(&text, file);
        self.stack.pop();
        r
    }

    /// Parse `text` as the file `file` and expand its includes.
    pub fn read_str(&mut self, text: &str, file: &Path) -> Result<Elem, LoadError> {
        let opts = roxmltree::ParsingOptions {
            allow_dtd: false,
            nodes_limit: MAX_ELEMENTS as u32,
            ..Default::default()
        };
        let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
            let p = e.pos();
            LoadError::invalid(
                file,
                format!("line {}: malformed XML (column {}): {e}", p.row, p.col),
            )
        })?;
        let rc = Rc::new(file.to_path_buf());
        let root = doc.root_element();
        let mut tree = self.convert(&doc, root, &rc, 0)?;
        if tree.tag != "scene" {
            return Err(tree.err(format!(
                "the root element is <{}>; a Mitsuba scene starts with <scene version=\"3.0.0\">",
                tree.tag
            )));
        }
        let resolver = Resolver {
            root: self.root.clone(),
            base: super::super::paths::parent_dir(file),
            file: file.to_path_buf(),
        };
        self.expand_includes(&mut tree, &resolver)?;
        Ok(tree)
    }

    fn convert(
        &mut self,
        doc: &roxmltree::Document,
        node: roxmltree::Node,
        file: &Rc<PathBuf>,
        depth: usize,
    ) -> Result<Elem, LoadError> {
        let line = doc.text_pos_at(node.range().start).row;
        self.elements += 1;
        if depth > MAX_ELEMENT_DEPTH || self.elements > MAX_ELEMENTS {
            return Err(LoadError::invalid(
                file.as_path(),
                format!(
                    "line {line}: elements nest deeper than {MAX_ELEMENT_DEPTH} or number more than {MAX_ELEMENTS}"
                ),
            ));
        }
        let mut e = Elem {
            tag: node.tag_name().name().to_string(),
            attrs: node
                .attributes()
                .map(|a| (a.name().to_string(), a.value().to_string()))
                .collect(),
            children: Vec::new(),
            file: file.clone(),
            line,
            offset: node.range().start,
        };
        for c in node.children().filter(|c| c.is_element()) {
            e.children.push(self.convert(doc, c, file, depth + 1)?);
        }
        Ok(e)
    }

    /// Replace every `<include filename=...>` by the children of the file it names.
    fn expand_includes(&mut self, e: &mut Elem, resolver: &Resolver) -> Result<(), LoadError> {
        let mut out = Vec::with_capacity(e.children.len());
        for mut c in std::mem::take(&mut e.children) {
            if c.tag == "include" {
                let name = c
                    .attr("filename")
                    .ok_or_else(|| c.err("<include> needs a filename"))?;
                let path = resolver.path(&name.replace('\\', "/"))?;
                let sub = self
                    .read_file(&path, Some(&c))
                    .map_err(|err| c.referencing(err))?;
                out.extend(sub.children);
            } else {
                self.expand_includes(&mut c, resolver)?;
                out.push(c);
            }
        }
        e.children = out;
        Ok(())
    }
}
