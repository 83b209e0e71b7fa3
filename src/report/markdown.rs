//! `report --format markdown` (and the Rerun recording's summary): the document of
//! [`super::text`] with Markdown headings and pipe tables.

use std::fmt::Write;

use super::text::{Layout, document};
use super::view::{MapReport, Report};

struct Markdown;

impl Layout for Markdown {
    fn title(&self, o: &mut String, text: &str) {
        let _ = writeln!(o, "# {text}");
    }

    fn heading(&self, o: &mut String, text: &str) {
        let _ = writeln!(o, "\n## {text}\n");
    }

    fn table_head(&self, o: &mut String, head: &[String], _widths: &[usize]) {
        let _ = writeln!(
            o,
            "\n| {} |\n|{}|",
            head.join(" | "),
            vec!["---"; head.len()].join("|")
        );
    }

    fn table_row(&self, o: &mut String, cells: &[String], _widths: &[usize]) {
        let _ = writeln!(o, "| {} |", cells.join(" | "));
    }

    fn intervals_head(&self, o: &mut String, m: &MapReport) {
        let head = [
            format!("{} [{}]", m.x, m.x_unit),
            format!("feasible {} [{}]", m.y, m.y_unit),
            "edges".to_string(),
        ];
        self.table_head(o, &head, &[]);
    }

    fn intervals_row(&self, o: &mut String, x: f64, intervals: &str, edges: &str) {
        self.table_row(o, &[format!("{x:.4}"), intervals.into(), edges.into()], &[]);
    }

    fn code(&self, o: &mut String, lines: &[String]) {
        super::text::code_block(o, lines, true);
    }
}

/// The report as Markdown.
pub fn render(r: &Report) -> String {
    document(r, &Markdown)
}
