//! The self-contained HTML page: inline CSS and SVG, no script, no network reference.
//!
//! The page is written as polyglot HTML5 (also well-formed XML: every element closed, void
//! elements self-closed, only the five XML entities), so that tests can parse it with an XML
//! parser and browsers read it as ordinary HTML.

use std::fmt::Write as _;

use super::data::{MetricsRow, Verdict, VerdictLevel};
use super::figures::Svg;

/// A whole report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// Page title and top heading, e.g. "motordiag report: run.mcap".
    pub title: String,
    /// A line under the title (the file, its duration and sample rate...), if any.
    pub subtitle: Option<String>,
    /// The verdict, shown first.
    pub verdict: Option<Verdict>,
    /// The sections, in order.
    pub sections: Vec<Section>,
}

/// A section: a heading and its content.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Section {
    /// The `<h2>` heading.
    pub heading: String,
    /// The content, in order.
    pub blocks: Vec<Block>,
}

/// One piece of a section's content. All text is escaped when rendered.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph of plain text.
    Paragraph(String),
    /// One figure with its caption.
    Figure {
        /// The figure (made by this module's renderers).
        svg: Svg,
        /// The caption under it.
        caption: String,
    },
    /// Several figures side by side (wrapping on narrow screens), e.g. one confusion matrix
    /// per classifier; each with its caption.
    FigureGrid(Vec<(Svg, String)>),
    /// Label/value pairs.
    Facts(Vec<(String, String)>),
    /// A Table-1 style metrics table; the best value of each column is bold.
    Metrics {
        /// The table caption.
        caption: String,
        /// One row per classifier.
        rows: Vec<MetricsRow>,
    },
    /// A table of text: a header row and rows of cells (the first column a label, the others
    /// numbers, right-aligned).
    Table {
        /// The table caption.
        caption: String,
        /// The column titles.
        header: Vec<String>,
        /// The rows, each as many cells as the header (a short row leaves its last cells
        /// empty).
        rows: Vec<Vec<String>>,
    },
}

/// Escapes text for HTML and XML element content and attribute values: `& < > " '`.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            other => out.push(other),
        }
    }
    out
}

const CSS: &str = "
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, Helvetica, Arial, sans-serif;
  margin: 0 auto; max-width: 1040px; padding: 24px 28px 48px; color: #1d232a;
  background: #fff; line-height: 1.45; }
header h1 { font-size: 1.7rem; margin: 0 0 4px; }
header p.subtitle { margin: 0 0 18px; color: #55606b; }
h2 { font-size: 1.3rem; margin: 34px 0 10px; padding-bottom: 4px;
  border-bottom: 1px solid #d8dde2; }
section.verdict { border-radius: 8px; padding: 14px 20px; margin: 8px 0 12px;
  border-left: 8px solid; }
section.verdict h2 { margin: 0 0 4px; border: none; font-size: 1rem;
  text-transform: uppercase; letter-spacing: 0.06em; color: #55606b; }
section.verdict p.headline { font-size: 1.6rem; font-weight: 700; margin: 0 0 8px; }
.verdict-healthy { background: #eaf6ec; border-color: #2e8b3e; }
.verdict-healthy p.headline { color: #1f6a2c; }
.verdict-fault { background: #fbeaea; border-color: #c0392b; }
.verdict-fault p.headline { color: #9d2419; }
.verdict-unknown { background: #fdf5e3; border-color: #d49a1c; }
.verdict-unknown p.headline { color: #8a5d00; }
dl.facts { display: grid; grid-template-columns: max-content 1fr; gap: 2px 18px;
  margin: 6px 0; }
dl.facts dt { color: #55606b; }
dl.facts dd { margin: 0; font-variant-numeric: tabular-nums; }
details { margin-top: 8px; }
pre { background: #f4f6f8; padding: 10px; overflow-x: auto; font-size: 0.85rem; }
figure { margin: 12px 0 22px; }
figure svg { display: block; max-width: 100%; height: auto; border: 1px solid #e3e7eb; }
figcaption { color: #55606b; font-size: 0.92rem; margin-top: 6px; }
div.grid { display: flex; flex-wrap: wrap; gap: 18px; }
div.grid figure { flex: 1 1 440px; margin: 6px 0; }
table.metrics { border-collapse: collapse; margin: 8px 0 20px;
  font-variant-numeric: tabular-nums; }
table.metrics caption { caption-side: top; text-align: left; color: #55606b;
  padding-bottom: 6px; }
table.metrics th, table.metrics td { padding: 6px 14px; border-bottom: 1px solid #e3e7eb; }
table.metrics th { text-align: left; background: #f4f6f8; }
table.metrics td.num { text-align: right; }
footer { margin-top: 40px; color: #8a949e; font-size: 0.85rem; }
";

/// The page as one self-contained HTML document (deterministic: no dates, no random ids).
pub fn render_html(report: &Report) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\" xmlns=\"http://www.w3.org/1999/xhtml\">\n");
    out.push_str("<head>\n<meta charset=\"utf-8\"/>\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n");
    let _ = writeln!(out, "<title>{}</title>", escape(&report.title));
    let _ = writeln!(out, "<style>{CSS}</style>\n</head>\n<body>");
    let _ = writeln!(out, "<header>\n<h1>{}</h1>", escape(&report.title));
    if let Some(subtitle) = &report.subtitle {
        let _ = writeln!(out, "<p class=\"subtitle\">{}</p>", escape(subtitle));
    }
    out.push_str("</header>\n");
    if let Some(verdict) = &report.verdict {
        render_verdict(&mut out, verdict);
    }
    for (i, section) in report.sections.iter().enumerate() {
        let _ = writeln!(
            out,
            "<section id=\"section-{}\">\n<h2>{}</h2>",
            i + 1,
            escape(&section.heading)
        );
        for block in &section.blocks {
            render_block(&mut out, block);
        }
        out.push_str("</section>\n");
    }
    let _ = writeln!(
        out,
        "<footer>Made by motordiag {}.</footer>\n</body>\n</html>",
        escape(env!("CARGO_PKG_VERSION"))
    );
    out
}

fn render_verdict(out: &mut String, verdict: &Verdict) {
    let class = match verdict.level {
        VerdictLevel::Healthy => "verdict-healthy",
        VerdictLevel::Fault => "verdict-fault",
        VerdictLevel::Unknown => "verdict-unknown",
    };
    let _ = writeln!(
        out,
        "<section id=\"verdict\" class=\"verdict {class}\">\n<h2>Verdict</h2>\n\
         <p class=\"headline\">{}</p>",
        escape(&verdict.headline)
    );
    render_facts(out, &verdict.facts);
    if let Some(json) = &verdict.json {
        let _ = writeln!(
            out,
            "<details>\n<summary>Machine-readable verdict (diagnose --json)</summary>\n\
             <pre id=\"verdict-json\">{}</pre>\n</details>",
            escape(json)
        );
    }
    out.push_str("</section>\n");
}

fn render_facts(out: &mut String, facts: &[(String, String)]) {
    if facts.is_empty() {
        return;
    }
    out.push_str("<dl class=\"facts\">\n");
    for (label, value) in facts {
        let _ = writeln!(out, "<dt>{}</dt><dd>{}</dd>", escape(label), escape(value));
    }
    out.push_str("</dl>\n");
}

fn render_figure(out: &mut String, svg: &Svg, caption: &str) {
    // The SVG comes from our renderers (plotters escapes its text), so it is inlined as is.
    let _ = writeln!(
        out,
        "<figure>\n{}\n<figcaption>{}</figcaption>\n</figure>",
        svg.as_str().trim_end(),
        escape(caption)
    );
}

fn render_block(out: &mut String, block: &Block) {
    match block {
        Block::Paragraph(text) => {
            let _ = writeln!(out, "<p>{}</p>", escape(text));
        }
        Block::Figure { svg, caption } => render_figure(out, svg, caption),
        Block::FigureGrid(figures) => {
            out.push_str("<div class=\"grid\">\n");
            for (svg, caption) in figures {
                render_figure(out, svg, caption);
            }
            out.push_str("</div>\n");
        }
        Block::Facts(facts) => render_facts(out, facts),
        Block::Metrics { caption, rows } => render_metrics(out, caption, rows),
        Block::Table {
            caption,
            header,
            rows,
        } => render_table(out, caption, header, rows),
    }
}

fn render_table(out: &mut String, caption: &str, header: &[String], rows: &[Vec<String>]) {
    out.push_str("<table class=\"metrics\">\n");
    let _ = writeln!(out, "<caption>{}</caption>", escape(caption));
    out.push_str("<thead><tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in rows {
        out.push_str("<tr>");
        for k in 0..header.len().max(row.len()) {
            let cell = row.get(k).map_or("", String::as_str);
            let class = if k == 0 { "" } else { " class=\"num\"" };
            let _ = write!(out, "<td{class}>{}</td>", escape(cell));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}

/// Reads one metric of a row.
type Metric = fn(&MetricsRow) -> f64;

/// Metric columns of Table 1: header and accessor.
const METRICS: [(&str, Metric); 5] = [
    ("accuracy [%]", |r| r.accuracy),
    ("precision [%]", |r| r.precision),
    ("recall [%]", |r| r.recall),
    ("F1 [%]", |r| r.f1),
    ("balanced accuracy [%]", |r| r.balanced_accuracy),
];

fn render_metrics(out: &mut String, caption: &str, rows: &[MetricsRow]) {
    out.push_str("<table class=\"metrics\">\n");
    let _ = writeln!(out, "<caption>{}</caption>", escape(caption));
    out.push_str("<thead><tr><th>classifier</th>");
    for (header, _) in METRICS {
        let _ = write!(out, "<th>{}</th>", escape(header));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    let best: Vec<f64> = METRICS
        .iter()
        .map(|(_, get)| {
            rows.iter()
                .map(get)
                .filter(|v| v.is_finite())
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    for row in rows {
        let _ = write!(out, "<tr><td>{}</td>", escape(&row.classifier));
        for ((_, get), best) in METRICS.iter().zip(&best) {
            let v = get(row);
            if !v.is_finite() {
                out.push_str("<td class=\"num\">n/a</td>");
            } else if rows.len() > 1 && v == *best {
                let _ = write!(
                    out,
                    "<td class=\"num\"><strong>{:.1}</strong></td>",
                    100.0 * v
                );
            } else {
                let _ = write!(out, "<td class=\"num\">{:.1}</td>", 100.0 * v);
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}
