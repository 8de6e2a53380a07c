//! The one error type of figaroh-rs, for every input a user gives (URDF, project YAML,
//! CSV records, states files, command-line values) and every crate (the compiler, the
//! macro, the runtime): where it is (file, line, element or key) and what was wrong,
//! as a [`ErrorKind`] value. Shown on one line: `file:line: element: message`.

use crate::model::ModelErrorKind;
use std::fmt;

/// What went wrong, and where (opaque, one pointer wide, so that `Result`s stay small
/// on the hot paths that return them).
#[derive(Debug, Clone, PartialEq)]
pub struct Error(Box<Inner>);

#[derive(Debug, Clone, PartialEq)]
struct Inner {
    file: Option<String>,
    line: Option<u32>,
    element: Option<String>,
    kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A file could not be read or written (the system's words).
    Io(String),
    /// Not well-formed, or not of the expected form (YAML, JSON, CSV syntax; a key
    /// of the wrong type): the parser's words.
    Syntax(String),
    /// A URDF that is not a model this project handles.
    Model(ModelErrorKind),
    /// A value, key, column or element that is not what was expected: the message
    /// says what was found and what was expected.
    Invalid(String),
    /// Something the project does not do (yet), named.
    Unsupported(String),
    /// An output file exists and would be replaced (`--force` replaces it).
    Exists,
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorKind::Io(m)
            | ErrorKind::Syntax(m)
            | ErrorKind::Invalid(m)
            | ErrorKind::Unsupported(m) => f.write_str(m),
            ErrorKind::Model(k) => k.fmt(f),
            ErrorKind::Exists => {
                f.write_str("already exists; nothing written (pass --force to replace it)")
            }
        }
    }
}

impl Error {
    /// An error of `kind`, not tied to a file.
    pub fn new(kind: ErrorKind) -> Self {
        Error(Box::new(Inner {
            file: None,
            line: None,
            element: None,
            kind,
        }))
    }

    /// An [`ErrorKind::Invalid`] error not tied to a file.
    pub fn msg(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Invalid(message.into()))
    }

    /// An [`ErrorKind::Invalid`] error about `file`.
    pub fn in_file(file: impl AsRef<std::path::Path>, message: impl Into<String>) -> Self {
        Error::msg(message).with_file(file)
    }

    /// An [`ErrorKind::Invalid`] error at `line` of `file`.
    pub fn at_line(
        file: impl AsRef<std::path::Path>,
        line: u32,
        message: impl Into<String>,
    ) -> Self {
        Error::in_file(file, message).with_line(line)
    }

    /// `file` could not be read or written.
    pub fn io(file: impl AsRef<std::path::Path>, what: &str, e: &std::io::Error) -> Self {
        Error::new(ErrorKind::Io(format!("{what}: {e}"))).with_file(file)
    }

    /// A YAML error of `file`: serde_yaml's message without its trailing
    /// " at line L column C", the line in front instead.
    pub fn yaml(file: impl AsRef<std::path::Path>, e: &serde_yaml::Error) -> Self {
        let msg = e.to_string();
        let msg = match msg.rfind(" at line ") {
            Some(i) => msg[..i].to_string(),
            None => msg,
        };
        let err = Error::new(ErrorKind::Syntax(msg)).with_file(file);
        match e.location() {
            Some(l) => err.with_line(l.line() as u32),
            None => err,
        }
    }

    /// `file` exists and would be replaced ([`ErrorKind::Exists`]).
    pub fn exists(file: impl AsRef<std::path::Path>) -> Self {
        Error::new(ErrorKind::Exists).with_file(file)
    }

    /// A URDF error of `file`.
    pub fn model(file: impl Into<String>, line: Option<u32>, kind: ModelErrorKind) -> Self {
        Error(Box::new(Inner {
            file: Some(file.into()),
            line,
            element: None,
            kind: ErrorKind::Model(kind),
        }))
    }

    /// The same error, about `file`.
    pub fn with_file(mut self, file: impl AsRef<std::path::Path>) -> Self {
        self.0.file = Some(file.as_ref().display().to_string());
        self
    }

    /// The same error, at `line` (1-based).
    pub fn with_line(mut self, line: u32) -> Self {
        self.0.line = Some(line);
        self
    }

    /// The same error, naming the element, key or column (`identification.data.rows`).
    pub fn with_element(mut self, element: impl Into<String>) -> Self {
        self.0.element = Some(element.into());
        self
    }

    /// The same error, with `context` in front of its message (`the payload record: ...`).
    pub fn context(mut self, context: &str) -> Self {
        let wrap = |m: &mut String| *m = format!("{context}: {m}");
        match &mut self.0.kind {
            ErrorKind::Io(m)
            | ErrorKind::Syntax(m)
            | ErrorKind::Invalid(m)
            | ErrorKind::Unsupported(m) => wrap(m),
            ErrorKind::Model(_) | ErrorKind::Exists => {
                self.0.element = Some(match self.0.element.take() {
                    Some(e) => format!("{context}: {e}"),
                    None => context.to_string(),
                })
            }
        }
        self
    }

    /// The file concerned, if any.
    pub fn file(&self) -> Option<&str> {
        self.0.file.as_deref()
    }

    /// 1-based line in that file, if known.
    pub fn line(&self) -> Option<u32> {
        self.0.line
    }

    /// The element, key or column concerned, if named apart from the message.
    pub fn element(&self) -> Option<&str> {
        self.0.element.as_deref()
    }

    /// What went wrong.
    pub fn kind(&self) -> &ErrorKind {
        &self.0.kind
    }

    /// The URDF problem, if this is one.
    pub fn model_kind(&self) -> Option<&ModelErrorKind> {
        match &self.0.kind {
            ErrorKind::Model(k) => Some(k),
            _ => None,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.0.file, self.0.line) {
            (Some(file), Some(l)) => write!(f, "{file}:{l}: ")?,
            (Some(file), None) => write!(f, "{file}: ")?,
            _ => {}
        }
        if let Some(e) = &self.0.element {
            write!(f, "{e}: ")?;
        }
        self.0.kind.fmt(f)
    }
}

impl std::error::Error for Error {}
