//! `kinecorr match --picture`: X* drawn as the paper's Figure 1 draws it, both graphs at rest side
//! by side, so a wrong pair is seen at a glance.
//!
//! Drawn as SVG, written here rather than through a plotting crate (a picture of points, lines
//! and labels); a `.png` name rasterises that SVG with `resvg` and the system's fonts, so both
//! formats show the same picture. Each body is drawn in its own frame (`body_frame::of_graph`: front view
//! from ahead, the body's left on the viewer's right; side view from its right, forward to the
//! right), so a description whose base faces backwards is drawn front-on too. Matched pairs share
//! a colour and a number; unmatched nodes are hollow. Labels go where they overlap no other
//! label (the first free place of a ring of candidates, with a leader line when moved off the
//! node); a label with no free place is left out and the footer counts it.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use kinecorr_correspondence::EmbodimentGraph;
use kinecorr_correspondence::body_frame;
use nalgebra::Vector3;

/// One body to draw.
pub struct Side<'a> {
    /// Its title (the description's name and file).
    pub title: String,
    pub graph: &'a EmbodimentGraph,
}

const PANEL: f64 = 460.0;
const MARGIN: f64 = 24.0;
const HEADER: f64 = 56.0;
const FOOTER: f64 = 28.0;
const FONT: f64 = 10.0;
/// Width of one character of the label font, a sans-serif's average (px).
const CHAR: f64 = 6.0;

/// Label boxes already placed in one panel.
#[derive(Default)]
struct Labels {
    boxes: Vec<[f64; 4]>,
    omitted: usize,
}

impl Labels {
    fn free(&self, b: [f64; 4], panel: [f64; 4]) -> bool {
        let inside = b[0] >= panel[0] && b[1] >= panel[1] && b[2] <= panel[2] && b[3] <= panel[3];
        inside
            && self
                .boxes
                .iter()
                .all(|o| b[2] <= o[0] || o[2] <= b[0] || b[3] <= o[1] || o[3] <= b[1])
    }

    /// Places `text` near (x, y): the first free candidate, nearest first.
    fn place(&mut self, svg: &mut String, text: &str, (x, y): (f64, f64), panel: [f64; 4]) {
        let (w, h) = (CHAR * text.len() as f64, FONT + 2.0);
        for r in [6.0, 12.0, 20.0, 32.0, 48.0, 70.0] {
            for k in 0..12 {
                let a = std::f64::consts::TAU * k as f64 / 12.0;
                let (cx, cy) = (x + r * a.cos(), y - r * a.sin());
                // Anchor the box on the side of the node it lies towards.
                let left = if a.cos() >= -1e-9 { cx } else { cx - w };
                let top = cy - h / 2.0;
                let b = [left, top, left + w, top + h];
                if self.free(b, panel) {
                    if r > 6.0 {
                        let (lx, ly) = (b[0].max(x.min(b[2])), b[1].max(y.min(b[3])));
                        let _ = writeln!(
                            svg,
                            r##"<line x1="{x:.1}" y1="{y:.1}" x2="{lx:.1}" y2="{ly:.1}" stroke="#999" stroke-width="0.5"/>"##
                        );
                    }
                    let _ = writeln!(
                        svg,
                        r#"<text x="{:.1}" y="{:.1}" font-size="{FONT}">{}</text>"#,
                        b[0],
                        b[3] - 3.0,
                        escape(text)
                    );
                    self.boxes.push(b);
                    return;
                }
            }
        }
        self.omitted += 1;
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A colour per pair, hues a golden angle apart so neighbours in the list differ.
fn colour(k: usize) -> String {
    format!("hsl({:.0},75%,42%)", (k as f64 * 137.508) % 360.0)
}

/// Draws one body in one view into `svg`; returns the number of labels left out.
fn panel(
    svg: &mut String,
    side: &Side,
    pos: &[Vector3<f64>],
    view: fn(&Vector3<f64>) -> (f64, f64),
    origin: (f64, f64),
    pair_of: &[Option<usize>],
    labelled: bool,
) -> usize {
    let pts: Vec<(f64, f64)> = pos.iter().map(view).collect();
    let (lo, hi) = pts.iter().fold(
        (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        ),
        |(lo, hi), &(h, v)| ((lo.0.min(h), lo.1.min(v)), (hi.0.max(h), hi.1.max(v))),
    );
    let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-9);
    // Labels need room: the body takes the middle 60% of the panel.
    let scale = 0.6 * (PANEL - 2.0 * MARGIN) / span;
    let centre = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let at = |(h, v): (f64, f64)| {
        (
            origin.0 + PANEL / 2.0 + scale * (h - centre.0),
            origin.1 + PANEL / 2.0 - scale * (v - centre.1),
        )
    };
    let _ = writeln!(
        svg,
        r##"<rect x="{:.1}" y="{:.1}" width="{PANEL}" height="{PANEL}" fill="none" stroke="#ddd"/>"##,
        origin.0, origin.1
    );
    for &[i, j] in &side.graph.topology.edges {
        let (a, b) = (at(pts[i]), at(pts[j]));
        let _ = writeln!(
            svg,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#888" stroke-width="1.5"/>"##,
            a.0, a.1, b.0, b.1
        );
    }
    // Unmatched first, so matched nodes are drawn over them.
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by_key(|&i| pair_of[i].is_some());
    for &i in &order {
        let (x, y) = at(pts[i]);
        let _ = match pair_of[i] {
            Some(k) => writeln!(
                svg,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="4" fill="{}" class="matched" data-pair="{k}"/>"#,
                colour(k)
            ),
            None => writeln!(
                svg,
                r##"<circle cx="{x:.1}" cy="{y:.1}" r="3.5" fill="white" stroke="#777" stroke-width="1.2" class="unmatched"/>"##
            ),
        };
    }
    if !labelled {
        return 0;
    }
    let bounds = [origin.0, origin.1, origin.0 + PANEL, origin.1 + PANEL];
    let mut labels = Labels::default();
    // Matched nodes first (they matter most), each set top to bottom.
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by(|&a, &b| {
        (pair_of[a].is_none(), -pts[a].1)
            .partial_cmp(&(pair_of[b].is_none(), -pts[b].1))
            .unwrap()
    });
    for i in order {
        let name = &side.graph.topology.names[i];
        let text = match pair_of[i] {
            Some(k) => format!("{k} {name}"),
            None => name.clone(),
        };
        labels.place(svg, &text, at(pts[i]), bounds);
    }
    labels.omitted
}

/// Writes the picture of X* (`pairs`: expert node, learner node) between two bodies at rest.
pub fn write(path: &Path, sides: [Side; 2], pairs: &[(usize, usize)], caption: &str) -> Result<()> {
    let width = 4.0 * PANEL + 5.0 * MARGIN;
    let height = HEADER + PANEL + FOOTER;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        svg,
        r#"<rect width="{width}" height="{height}" fill="white"/>"#
    );
    let mut omitted = 0;
    for (s, side) in sides.iter().enumerate() {
        let frame = body_frame::of_graph(side.graph);
        let root = side.graph.poses[0].translation.vector;
        let pos: Vec<Vector3<f64>> = side
            .graph
            .poses
            .iter()
            .map(|p| frame.rotation.inverse() * (p.translation.vector - root))
            .collect();
        let mut pair_of = vec![None; pos.len()];
        for (k, p) in pairs.iter().enumerate() {
            pair_of[if s == 0 { p.0 } else { p.1 }] = Some(k);
        }
        let x0 = MARGIN + s as f64 * 2.0 * (PANEL + MARGIN);
        let _ = writeln!(
            svg,
            r#"<text x="{x0:.1}" y="22" font-size="14" font-weight="bold">{}</text>"#,
            escape(&side.title)
        );
        for (v, (name, view)) in [
            (
                "front (its left on the right)",
                (|p: &Vector3<f64>| (p.y, p.z)) as fn(&Vector3<f64>) -> (f64, f64),
            ),
            ("side (forward to the right)", |p: &Vector3<f64>| (p.x, p.z)),
        ]
        .into_iter()
        .enumerate()
        {
            let x = x0 + v as f64 * (PANEL + MARGIN);
            let _ = writeln!(
                svg,
                r##"<text x="{x:.1}" y="{:.1}" font-size="11" fill="#555">{name}</text>"##,
                HEADER - 8.0
            );
            omitted += panel(&mut svg, side, &pos, view, (x, HEADER), &pair_of, v == 0);
        }
    }
    let mut foot = caption.to_string();
    if omitted > 0 {
        let _ = write!(foot, "; {omitted} labels left out (no free place)");
    }
    let _ = writeln!(
        svg,
        r##"<text x="{MARGIN}" y="{:.1}" font-size="11" fill="#555">{}</text>"##,
        height - 10.0,
        escape(&foot)
    );
    svg.push_str("</svg>\n");
    match Format::of(path)? {
        Format::Svg => std::fs::write(path, svg),
        Format::Png => std::fs::write(path, png(&svg)?),
    }
    .with_context(|| format!("writing the picture {}", path.display()))
}

/// What `--picture` writes, from the file's extension.
#[derive(Clone, Copy)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    pub fn of(path: &Path) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("svg") => Ok(Format::Svg),
            Some(e) if e.eq_ignore_ascii_case("png") => Ok(Format::Png),
            _ => anyhow::bail!(
                "--picture {}: the name must end in .png or .svg (the format is read from it)",
                path.display()
            ),
        }
    }
}

/// Sans-serif families tried in turn for the labels; fontdb's own default (Arial) is rarely
/// installed on Linux.
const SANS: [&str; 6] = [
    "DejaVu Sans",
    "Liberation Sans",
    "Noto Sans",
    "Arial",
    "Helvetica",
    "FreeSans",
];

/// The picture's SVG at its own size, as PNG bytes. Without any system font the labels cannot be
/// drawn: the picture is still written, and a warning says why it has no text.
fn png(svg: &str) -> Result<Vec<u8>> {
    use resvg::{tiny_skia, usvg};
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_system_fonts();
    let installed = |family: &str| {
        fonts.faces().any(|f| {
            f.families
                .iter()
                .any(|(name, _)| name.eq_ignore_ascii_case(family))
        })
    };
    let family = SANS
        .iter()
        .find(|f| installed(f))
        .map(|f| f.to_string())
        .or_else(|| {
            fonts
                .faces()
                .find_map(|f| f.families.first().map(|(n, _)| n.clone()))
        });
    match family {
        Some(family) => fonts.set_sans_serif_family(family),
        None => tracing::warn!(
            "no font found on this system (fontdb searched its standard folders): the PNG has no labels; an SVG picture keeps them"
        ),
    }
    let resolver = usvg::FontdbResolver::new(move || fonts);
    let resolvers = usvg::Resolvers {
        font: &resolver,
        ..usvg::Resolvers::default()
    };
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default(), &resolvers)
        .context("reading back the picture's SVG")?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .context("allocating the picture's pixels")?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().context("encoding the picture as PNG")
}
