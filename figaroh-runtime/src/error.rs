//! The runtime's error: what went wrong, and where (file, line, key or element).

use std::fmt;

/// An error of the runtime, shown to the user on one line:
/// `file:line: message` (the parts that are known).
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    /// The file concerned, if any.
    pub file: Option<String>,
    /// 1-based line in that file, if known.
    pub line: Option<u32>,
    /// What went wrong, naming the element, key or column.
    pub message: String,
}

impl Error {
    /// An error about `file`.
    pub fn in_file(file: impl AsRef<std::path::Path>, message: impl Into<String>) -> Self {
        Error {
            file: Some(file.as_ref().display().to_string()),
            line: None,
            message: message.into(),
        }
    }

    /// An error at `line` of `file`.
    pub fn at_line(
        file: impl AsRef<std::path::Path>,
        line: u32,
        message: impl Into<String>,
    ) -> Self {
        Error {
            line: Some(line),
            ..Error::in_file(file, message)
        }
    }

    /// A YAML error of `file`: serde_yaml's message without its trailing
    /// " at line L column C", the line in front instead.
    pub fn yaml(file: impl AsRef<std::path::Path>, e: &serde_yaml::Error) -> Self {
        let msg = e.to_string();
        let msg = match msg.rfind(" at line ") {
            Some(i) => msg[..i].to_string(),
            None => msg,
        };
        match e.location() {
            Some(l) => Error::at_line(file, l.line() as u32, msg),
            None => Error::in_file(file, msg),
        }
    }

    /// An error not tied to a file.
    pub fn msg(message: impl Into<String>) -> Self {
        Error {
            file: None,
            line: None,
            message: message.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(l)) => write!(f, "{file}:{l}: {}", self.message),
            (Some(file), None) => write!(f, "{file}: {}", self.message),
            _ => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for Error {}

impl From<figaroh_codegen::ModelError> for Error {
    fn from(e: figaroh_codegen::ModelError) -> Self {
        Error {
            file: Some(e.file),
            line: e.line,
            message: e.kind.to_string(),
        }
    }
}
