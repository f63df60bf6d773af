//! The HTML report of a run: one self-contained file (images embedded as base64 `data:` URIs,
//! CSS inline, no external resource), viewable offline and movable. It holds a title, a table
//! of parameters (key, value, unit), a summary table (metric, value, unit, the source paper's
//! value where it gives one, a note), and sections of figures with captions and paragraphs of
//! text. A small inline script marks, once the page has loaded, how many images decoded
//! (`data-images-loaded` on the body, beside `data-images-total`), so that a headless browser
//! can check the page.

use std::fmt::{Display, Write as _};
use std::path::Path;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;

use crate::numbers::significant;
use crate::raster::{Image, PictureError};

/// A row of the parameters table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Parameter {
    /// What is set ("drum speed").
    pub key: String,
    /// Its value as printed.
    pub value: String,
    /// Its unit (empty for a pure number or a name).
    pub unit: String,
}

/// A row of the summary table.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// What is measured ("mean vane holdup").
    pub metric: String,
    /// The run's value, in `unit`.
    pub value: f64,
    /// Its unit (empty for a pure number).
    pub unit: String,
    /// The source paper's figure for the same metric, in `unit`, where it gives one, as text
    /// (a value, or a range such as "13.5-15.5").
    pub paper: Option<String>,
    /// A note (where the paper's value comes from, e.g. its figure; how the value was found).
    pub note: String,
}

/// A part of the report's body, in the order added.
#[derive(Debug, Clone, PartialEq)]
enum Block {
    Section(String),
    Paragraph(String),
    Figure { png: Vec<u8>, caption: String },
}

/// A report being assembled: add parameters, summary rows, sections, paragraphs and figures,
/// then [`Report::write`] it. Paragraphs and figures added before the first section stand under
/// the title, before the tables; the sections follow the tables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    title: String,
    parameters: Vec<Parameter>,
    summary: Vec<SummaryRow>,
    blocks: Vec<Block>,
}

impl Report {
    /// An empty report titled `title`.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Self::default()
        }
    }

    /// Adds a row to the parameters table.
    pub fn parameter(
        &mut self,
        key: impl Into<String>,
        value: impl Display,
        unit: impl Into<String>,
    ) -> &mut Self {
        self.parameters.push(Parameter {
            key: key.into(),
            value: value.to_string(),
            unit: unit.into(),
        });
        self
    }

    /// Adds a row to the summary table: `metric`, its `value` in `unit`, the source paper's
    /// value where it gives one, and a `note`.
    pub fn summary(
        &mut self,
        metric: impl Into<String>,
        value: f64,
        unit: impl Into<String>,
        paper: Option<&str>,
        note: impl Into<String>,
    ) -> &mut Self {
        self.summary.push(SummaryRow {
            metric: metric.into(),
            value,
            unit: unit.into(),
            paper: paper.map(str::to_string),
            note: note.into(),
        });
        self
    }

    /// Starts a section headed `heading`.
    pub fn section(&mut self, heading: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Section(heading.into()));
        self
    }

    /// Adds a paragraph of text (plain text: markup characters are shown as typed).
    pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Paragraph(text.into()));
        self
    }

    /// Adds a picture as a numbered figure with its caption.
    pub fn figure(
        &mut self,
        image: &Image,
        caption: impl Into<String>,
    ) -> Result<&mut Self, PictureError> {
        let png = image.encode_png()?;
        Ok(self.figure_png(png, caption))
    }

    /// Adds a PNG file's bytes as a numbered figure with its caption.
    pub fn figure_png(&mut self, png: Vec<u8>, caption: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Figure {
            png,
            caption: caption.into(),
        });
        self
    }

    /// Adds a PNG file as a numbered figure with its caption (the file's bytes are embedded;
    /// the report does not refer to the file).
    pub fn figure_file(
        &mut self,
        path: &Path,
        caption: impl Into<String>,
    ) -> Result<&mut Self, PictureError> {
        let png = std::fs::read(path).map_err(PictureError::io(path))?;
        if !png.starts_with(b"\x89PNG\r\n\x1a\n") {
            return Err(PictureError::Invalid(format!(
                "{} is not a PNG file",
                path.display()
            )));
        }
        Ok(self.figure_png(png, caption))
    }

    /// The parameters table's rows.
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// The summary table's rows.
    pub fn summary_rows(&self) -> &[SummaryRow] {
        &self.summary
    }

    /// Number of figures.
    pub fn figures(&self) -> usize {
        self.blocks
            .iter()
            .filter(|b| matches!(b, Block::Figure { .. }))
            .count()
    }

    /// The page as HTML.
    pub fn to_html(&self) -> String {
        let mut h = String::new();
        let title = escape(&self.title);
        // Writing into a String cannot fail.
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{title}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>\n"
        );
        let first_section = self
            .blocks
            .iter()
            .position(|b| matches!(b, Block::Section(_)))
            .unwrap_or(self.blocks.len());
        let mut figure = 0;
        self.blocks_html(&mut h, &self.blocks[..first_section], &mut figure);
        if !self.parameters.is_empty() {
            h.push_str(
                "<h2>Parameters</h2>\n<table class=\"parameters\">\n<thead><tr><th>parameter</th>\
                 <th>value</th><th>unit</th></tr></thead>\n<tbody>\n",
            );
            for p in &self.parameters {
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td class=\"value\">{}</td><td>{}</td></tr>",
                    escape(&p.key),
                    escape(&p.value),
                    escape(&p.unit)
                );
            }
            h.push_str("</tbody>\n</table>\n");
        }
        if !self.summary.is_empty() {
            h.push_str(
                "<h2>Summary</h2>\n<table class=\"summary\">\n<thead><tr><th>metric</th>\
                 <th>value</th><th>unit</th><th>paper</th><th>note</th></tr></thead>\n<tbody>\n",
            );
            for r in &self.summary {
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td class=\"value\">{}</td><td>{}</td>\
                     <td class=\"paper\">{}</td><td>{}</td></tr>",
                    escape(&r.metric),
                    escape(&significant(r.value, 4)),
                    escape(&r.unit),
                    r.paper.as_deref().map(escape).unwrap_or_default(),
                    escape(&r.note)
                );
            }
            h.push_str("</tbody>\n</table>\n");
        }
        self.blocks_html(&mut h, &self.blocks[first_section..], &mut figure);
        h.push_str(SCRIPT);
        h.push_str("</body>\n</html>\n");
        h
    }

    fn blocks_html(&self, h: &mut String, blocks: &[Block], figure: &mut usize) {
        for b in blocks {
            match b {
                Block::Section(heading) => {
                    let _ = writeln!(h, "<h2>{}</h2>", escape(heading));
                }
                Block::Paragraph(text) => {
                    let _ = writeln!(h, "<p>{}</p>", escape(text));
                }
                Block::Figure { png, caption } => {
                    *figure += 1;
                    let caption = escape(caption);
                    let _ = writeln!(
                        h,
                        "<figure>\n<img src=\"data:image/png;base64,{}\" alt=\"{caption}\">\n\
                         <figcaption><b>Figure {}.</b> {caption}</figcaption>\n</figure>",
                        STANDARD.encode(png),
                        *figure
                    );
                }
            }
        }
    }

    /// Writes the page to `path`.
    pub fn write(&self, path: &Path) -> Result<(), PictureError> {
        std::fs::write(path, self.to_html()).map_err(PictureError::io(path))
    }
}

/// `text` with the characters that HTML gives a meaning replaced by their entities.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The page's style: plain, readable, printable.
const STYLE: &str = "body { font-family: 'DejaVu Sans', Arial, Helvetica, sans-serif; \
color: #1a1a1a; background: #ffffff; max-width: 1100px; margin: 2em auto; padding: 0 1.5em; \
line-height: 1.45; }
h1 { font-size: 1.8em; border-bottom: 2px solid #444; padding-bottom: 0.2em; }
h2 { font-size: 1.35em; margin-top: 1.8em; border-bottom: 1px solid #bbb; }
table { border-collapse: collapse; margin: 0.8em 0; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.7em; text-align: left; vertical-align: top; }
th { background: #eeeeee; }
td.value, td.paper { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.2em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.92em; color: #333; margin-top: 0.3em; }
";

/// After the page has loaded: how many images decoded, and how many there are.
const SCRIPT: &str = "<script>
window.addEventListener('load', function () {
  var images = document.images, loaded = 0;
  for (var i = 0; i < images.length; i++) {
    if (images[i].naturalWidth > 0) { loaded++; }
  }
  document.body.dataset.imagesLoaded = String(loaded);
  document.body.dataset.imagesTotal = String(images.length);
});
</script>
";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::WHITE;

    #[test]
    fn the_page_embeds_every_image_and_every_row() {
        let mut image = Image::new(30, 20, WHITE);
        image.fill_rect(5, 5, 25, 15, [200, 30, 30]);
        let png = image.encode_png().unwrap();
        let mut r = Report::new("Run <1> & co");
        r.paragraph("An EN 15051 drum, 4 rpm.")
            .parameter("drum speed", 4, "rpm")
            .parameter("particles", 400, "")
            .summary("mean holdup", 1.23456, "g", Some("1.1"), "paper's Fig. 7")
            .summary("discharge angle", 97.0, "degree", None, "");
        r.section("Pictures")
            .figure(&image, "The drum at t = 1 s")
            .unwrap()
            .paragraph("Text between figures.")
            .figure_png(png.clone(), "Again, from bytes");
        let html = r.to_html();
        assert_eq!(r.figures(), 2);
        let uri = format!("data:image/png;base64,{}", STANDARD.encode(&png));
        assert_eq!(html.matches(&uri).count(), 2, "both figures embedded");
        assert_eq!(html.matches("<img ").count(), 2);
        for row in [
            "<tr><td>drum speed</td><td class=\"value\">4</td><td>rpm</td></tr>",
            "<tr><td>particles</td><td class=\"value\">400</td><td></td></tr>",
            "<tr><td>mean holdup</td><td class=\"value\">1.235</td><td>g</td>\
             <td class=\"paper\">1.1</td><td>paper&#39;s Fig. 7</td></tr>",
            "<tr><td>discharge angle</td><td class=\"value\">97</td><td>degree</td>\
             <td class=\"paper\"></td><td></td></tr>",
        ] {
            assert!(html.contains(row), "{row}");
        }
        assert!(html.contains("<h1>Run &lt;1&gt; &amp; co</h1>"));
        assert!(html.contains("<figcaption><b>Figure 2.</b> Again, from bytes</figcaption>"));
        // The intro stands before the tables, the section after them.
        let at = |s: &str| html.find(s).unwrap();
        assert!(at("An EN 15051") < at("<h2>Parameters") && at("<h2>Summary") < at("<h2>Pictures"));
        assert!(!html.contains("http"), "no external resource");
        assert!(html.contains("dataset.imagesLoaded") && html.contains("naturalWidth > 0"));
        let dir = std::env::temp_dir().join(format!("dustsim-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("report.html");
        r.write(&path).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), html);
        assert!(r.figure_file(&path, "not a PNG").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
