//! The HTML and Markdown documents of the reports: a title, the question asked, a table of
//! contents, then sections (the answer first, then how it was found). One self-contained
//! file: inline SVG and CSS, no scripts, nothing fetched.

use std::fmt::Write as _;

/// `<`, `>` and `&` escaped for HTML text.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A cell that holds a number (or the no-value dash), right-aligned in HTML.
fn is_number(cell: &str) -> bool {
    cell == "–" || cell.parse::<f64>().is_ok()
}

/// A table: header and rows, rendered to HTML and Markdown alike. Text is left-aligned,
/// numbers right-aligned.
pub struct Table {
    /// Column headings.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The table as HTML, in a box that scrolls sideways rather than widen the page.
    pub fn html(&self) -> String {
        let numeric: Vec<bool> = (0..self.header.len())
            .map(|j| {
                let cells: Vec<&str> = self
                    .rows
                    .iter()
                    .filter_map(|r| r.get(j).map(String::as_str))
                    .collect();
                !cells.is_empty() && cells.iter().all(|c| is_number(c))
            })
            .collect();
        let class = |j: usize| {
            if numeric.get(j).copied().unwrap_or(false) {
                r#" class="num""#
            } else {
                ""
            }
        };
        // A table of many columns (the dynamic vehicle's four wheels) is set smaller, so that
        // it fits the page's width instead of scrolling.
        let mut out = String::from(if self.header.len() > WIDE_COLUMNS {
            r#"<div class="table"><table class="wide"><thead><tr>"#
        } else {
            r#"<div class="table"><table><thead><tr>"#
        });
        for (j, h) in self.header.iter().enumerate() {
            let _ = write!(out, "<th{}>{}</th>", class(j), escape(h));
        }
        out.push_str("</tr></thead><tbody>");
        for row in &self.rows {
            out.push_str("<tr>");
            for (j, c) in row.iter().enumerate() {
                let _ = write!(out, "<td{}>{}</td>", class(j), escape(c));
            }
            out.push_str("</tr>");
        }
        out.push_str("</tbody></table></div>\n");
        out
    }

    /// The table as Markdown.
    pub fn markdown(&self) -> String {
        let mut out = format!("| {} |\n", self.header.join(" | "));
        out.push_str(&format!("|{}\n", "---|".repeat(self.header.len())));
        for row in &self.rows {
            out.push_str(&format!("| {} |\n", row.join(" | ")));
        }
        out
    }
}

/// One section: anchor, heading, HTML body, Markdown body.
struct Section {
    id: String,
    heading: String,
    html: String,
    markdown: String,
}

/// The report being assembled.
#[derive(Default)]
pub struct Document {
    question: String,
    sections: Vec<Section>,
}

/// The anchor of a heading: lower case, words joined by `-`.
fn anchor(heading: &str) -> String {
    let mut id = String::new();
    for c in heading.chars() {
        if c.is_ascii_alphanumeric() {
            id.push(c.to_ascii_lowercase());
        } else if !id.ends_with('-') && !id.is_empty() {
            id.push('-');
        }
    }
    id.trim_end_matches('-').to_string()
}

/// Tables with more columns than this are set in the smaller `table.wide` style.
const WIDE_COLUMNS: usize = 10;

const STYLE: &str = "body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;\
color:#222;line-height:1.4}table{border-collapse:collapse;margin:0.5em 0 1.5em}\
td,th{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}\
td.num,th.num{text-align:right;font-variant-numeric:tabular-nums}td.num{white-space:nowrap}\
th{background:#f3f3f3}code,pre{background:#f5f5f5}pre{padding:6px;white-space:pre-wrap;\
overflow-wrap:anywhere}div.table{max-width:100%;overflow-x:auto}\
table.wide{font-size:0.8em}table.wide td,table.wide th{padding:2px 4px}\
svg.chart,svg.panels{max-width:100%;height:auto;display:block;margin:0.5em 0}\
h2{border-bottom:1px solid #ddd;padding-bottom:3px;margin-top:1.6em}\
p.question{font-size:1.1em;background:#f7f9fc;border-left:4px solid #1f77b4;padding:8px 12px}\
nav.toc{border:1px solid #ddd;padding:4px 16px;display:inline-block}\
nav.toc ol{margin:4px 0;padding-left:1.4em}p.caption{color:#444;font-size:0.95em}";

impl Document {
    /// A document that first states the question it answers (HTML-escaped here).
    pub fn new(question: &str) -> Self {
        Self {
            question: question.to_string(),
            sections: Vec::new(),
        }
    }

    /// Append a section.
    pub fn section(&mut self, heading: &str, html: String, markdown: String) {
        self.sections.push(Section {
            id: anchor(heading),
            heading: heading.to_string(),
            html,
            markdown,
        });
    }

    /// The HTML page: title, question, contents, sections.
    pub fn html(&self, title: &str) -> String {
        let mut out = format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
             <title>{}</title><style>{STYLE}</style></head><body>\n<h1>{}</h1>\n\
             <p class=\"question\">{}</p>\n<nav class=\"toc\"><strong>Contents</strong><ol>",
            escape(title),
            escape(title),
            escape(&self.question)
        );
        for s in &self.sections {
            let _ = write!(
                out,
                "<li><a href=\"#{}\">{}</a></li>",
                s.id,
                escape(&s.heading)
            );
        }
        out.push_str("</ol></nav>\n");
        for s in &self.sections {
            let _ = write!(
                out,
                "<section id=\"{}\"><h2>{}</h2>\n{}\n</section>\n",
                s.id,
                escape(&s.heading),
                s.html
            );
        }
        out.push_str("</body></html>\n");
        out
    }

    /// The Markdown text: title, question, contents, sections.
    pub fn markdown(&self, title: &str) -> String {
        let mut out = format!("# {title}\n\n{}\n\nContents:\n\n", self.question);
        for (i, s) in self.sections.iter().enumerate() {
            let _ = writeln!(out, "{}. [{}](#{})", i + 1, s.heading, s.id);
        }
        out.push('\n');
        for s in &self.sections {
            let _ = write!(out, "## {}\n\n{}\n", s.heading, s.markdown);
        }
        out
    }
}

/// A paragraph of plain text.
pub fn paragraph(text: &str) -> String {
    format!("<p>{}</p>\n", escape(text))
}

/// A caption under a chart or over a table.
pub fn caption(text: &str) -> String {
    format!("<p class=\"caption\">{}</p>\n", escape(text))
}

/// A command to copy, as a block.
pub fn command(text: &str) -> String {
    format!("<pre><code>{}</code></pre>\n", escape(text))
}

/// Markdown of the small kind the comparison writes (paragraphs, `- ` lists, `| ` tables,
/// `## ` headings, `**bold**`, `` `code` ``) as HTML.
pub fn from_markdown(md: &str) -> String {
    let mut out = String::new();
    let mut in_list = false;
    let mut paragraph: Vec<&str> = Vec::new();
    let flush = |out: &mut String, paragraph: &mut Vec<&str>| {
        if !paragraph.is_empty() {
            let _ = writeln!(out, "<p>{}</p>", inline(&paragraph.join(" ")));
            paragraph.clear();
        }
    };
    let mut table: Vec<Vec<String>> = Vec::new();
    for line in md.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with('|') {
            flush(&mut out, &mut paragraph);
            let cells: Vec<String> = trimmed
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect();
            if !cells.iter().all(|c| c.chars().all(|ch| ch == '-')) {
                table.push(cells);
            }
            continue;
        }
        if !table.is_empty() {
            let mut rows = std::mem::take(&mut table);
            let header = rows.remove(0);
            out.push_str(&Table { header, rows }.html());
        }
        if let Some(heading) = trimmed.strip_prefix("## ") {
            flush(&mut out, &mut paragraph);
            let _ = writeln!(out, "<h3>{}</h3>", inline(heading));
        } else if let Some(item) = trimmed.strip_prefix("- ") {
            flush(&mut out, &mut paragraph);
            if !in_list {
                out.push_str("<ul>");
                in_list = true;
            }
            let _ = write!(out, "<li>{}", inline(item));
            out.push_str("</li>");
        } else if trimmed.is_empty() {
            flush(&mut out, &mut paragraph);
            if in_list {
                out.push_str("</ul>\n");
                in_list = false;
            }
        } else if in_list && line.starts_with("  ") {
            // A continuation of the last list item.
            if out.ends_with("</li>") {
                out.truncate(out.len() - "</li>".len());
            }
            let _ = write!(out, " {}</li>", inline(trimmed));
        } else {
            if in_list {
                out.push_str("</ul>\n");
                in_list = false;
            }
            paragraph.push(trimmed);
        }
    }
    flush(&mut out, &mut paragraph);
    if !table.is_empty() {
        let header = table.remove(0);
        out.push_str(
            &Table {
                header,
                rows: table,
            }
            .html(),
        );
    }
    if in_list {
        out.push_str("</ul>\n");
    }
    out
}

/// `**bold**` and `` `code` `` in one line of text.
fn inline(text: &str) -> String {
    let escaped = escape(text);
    let mut out = String::new();
    let (mut bold, mut code) = (false, false);
    let mut rest = escaped.as_str();
    while let Some(c) = rest.chars().next() {
        if rest.starts_with("**") && !code {
            out.push_str(if bold { "</strong>" } else { "<strong>" });
            bold = !bold;
            rest = &rest[2..];
        } else if c == '`' {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = &rest[1..];
        } else {
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_right_text_left() {
        let t = Table {
            header: vec!["case".into(), "status".into()],
            rows: vec![
                vec!["1".into(), "ok".into()],
                vec!["2".into(), "failed".into()],
            ],
        };
        let html = t.html();
        assert!(
            html.contains(r#"<td class="num">1</td><td>ok</td>"#),
            "{html}"
        );
    }

    #[test]
    fn small_markdown_becomes_html() {
        let html = from_markdown("A **b** `c`.\n\n- one\n  more\n- two\n\nEnd.");
        assert_eq!(
            html,
            "<p>A <strong>b</strong> <code>c</code>.</p>\n<ul><li>one more</li><li>two</li></ul>\n<p>End.</p>\n"
        );
    }

    #[test]
    fn markdown_tables_become_tables() {
        let html = from_markdown("| a | b |\n|---|---|\n| x | 1 |\n\nafter");
        assert!(html.contains("<th>a</th>") && html.contains(r#"<td class="num">1</td>"#));
        assert!(html.ends_with("<p>after</p>\n"), "{html}");
    }

    #[test]
    fn anchors() {
        assert_eq!(anchor("The answer: best design"), "the-answer-best-design");
    }
}
