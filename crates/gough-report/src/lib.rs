//! Offline HTML report.
