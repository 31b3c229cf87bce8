//! The error type.

use crate::schema::SCHEMA;
use thiserror::Error;

/// Why report data could not be read, rendered or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// JSON input is not an object.
    #[error("report data must be a JSON object, found {0}")]
    NotAnObject(&'static str),
    /// JSON input is not `gough-report/1` data (`path` is like
    /// `workspace.boundary[12]`, empty for the top level).
    #[error("report data{}: {source}", at(.path))]
    Parse {
        path: String,
        #[source]
        source: serde_json::Error,
    },
    /// `schema` names another format.
    #[error("report data has schema {found:?}, this renderer understands \"{SCHEMA}\"")]
    Schema { found: String },
    /// A value that the types allow but the format does not (`path` is like
    /// `workspace.boundary[3][1]`).
    #[error("report data field `{path}`: {problem}")]
    Invalid { path: String, problem: String },
    /// Reading JSON input failed.
    #[error("cannot read report data: {0}")]
    Read(#[source] std::io::Error),
    /// Serialising the data failed.
    #[error("cannot serialise report data: {0}")]
    Json(#[from] serde_json::Error),
    /// Writing the HTML file failed.
    #[error("cannot write report to {path}: {source}{hint}")]
    Io {
        path: String,
        hint: String,
        #[source]
        source: std::io::Error,
    },
}

fn at(path: &str) -> String {
    if path.is_empty() {
        String::new()
    } else {
        format!(" field `{path}`")
    }
}

pub(crate) fn invalid(path: impl Into<String>, problem: impl Into<String>) -> ReportError {
    ReportError::Invalid {
        path: path.into(),
        problem: problem.into(),
    }
}
