//! A Markdown report: sections, tables and pictures, written at the end.

use std::fmt::Write as _;
use std::path::Path;

use super::ExperimentError;

/// A Markdown document under construction.
#[derive(Debug, Clone, Default)]
pub struct Report {
    text: String,
}

impl Report {
    /// A report with a title.
    pub fn new(title: &str) -> Self {
        Self {
            text: format!("# {title}\n\n"),
        }
    }

    /// A section heading.
    pub fn section(&mut self, heading: &str) {
        let _ = write!(self.text, "## {heading}\n\n");
    }

    /// A paragraph.
    pub fn paragraph(&mut self, text: &str) {
        let _ = write!(self.text, "{text}\n\n");
    }

    /// A table with a header row.
    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
        self.text += &line(header.iter().map(|h| h.to_string()).collect());
        self.text += &line(header.iter().map(|_| "---".to_string()).collect());
        for row in rows {
            self.text += &line(row.clone());
        }
        self.text.push('\n');
    }

    /// Pictures side by side (paths relative to the report).
    pub fn pictures(&mut self, pictures: &[(&str, &str)]) {
        for (caption, path) in pictures {
            let _ = write!(self.text, "![{caption}]({path}) ");
        }
        self.text += "\n\n";
    }

    /// The Markdown text.
    pub fn markdown(&self) -> &str {
        &self.text
    }

    /// Writes the report to `path`, atomically ([`crate::files::write_atomic`]).
    pub fn write(&self, path: &Path) -> Result<(), ExperimentError> {
        Ok(crate::files::write_atomic(path, |w| {
            w.write_all(self.text.as_bytes())
        })?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_has_header_rule_and_rows() {
        let mut r = Report::new("T");
        r.table(&["a", "b"], &[vec!["1".into(), "2".into()]]);
        assert!(
            r.markdown()
                .contains("| a | b |\n| --- | --- |\n| 1 | 2 |\n")
        );
    }
}
