//! A small SVG scene for [`crate::emit::picture`]: points on the page, lines,
//! circles, paths, polygons and text in layers, labels placed where they cover
//! least, and the writer of a standalone SVG 1.1 document. Numbers are written
//! with at most two decimals, so the text is the same on every machine.

use std::fmt::Write;

/// The font size of labels, in pixels.
pub(crate) const FONT: f64 = 12.0;
/// Space around everything drawn, in pixels.
const MARGIN: f64 = 16.0;

/// A point on the page, in pixels (`y` down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct P {
    pub x: f64,
    pub y: f64,
}

impl P {
    pub fn new(x: f64, y: f64) -> P {
        P { x, y }
    }
    pub fn add(self, o: P) -> P {
        P::new(self.x + o.x, self.y + o.y)
    }
    pub fn sub(self, o: P) -> P {
        P::new(self.x - o.x, self.y - o.y)
    }
    pub fn scale(self, s: f64) -> P {
        P::new(self.x * s, self.y * s)
    }
    pub fn len(self) -> f64 {
        self.x.hypot(self.y)
    }
    /// The unit vector along it (up for a zero vector).
    pub fn unit(self) -> P {
        let l = self.len();
        if l < 1e-12 {
            P::new(0.0, -1.0)
        } else {
            self.scale(1.0 / l)
        }
    }
    /// Turned a quarter counter-clockwise on the page.
    pub fn perp(self) -> P {
        P::new(self.y, -self.x)
    }
}

/// How an element is drawn: its class (what it shows) and presentation attributes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Paint {
    pub class: &'static str,
    pub attributes: &'static str,
}

/// One drawn thing.
enum Item {
    Line(P, P),
    Circle(P, f64),
    /// Path data, with points that bound it.
    Path(String, Vec<P>),
    Polygon(Vec<P>),
    /// Text centred on `at` (or starting there), with its font size.
    Text {
        at: P,
        text: String,
        size: f64,
        centred: bool,
    },
}

/// An axis-aligned box on the page.
#[derive(Clone, Copy, Debug)]
struct Rect {
    min: P,
    max: P,
}

impl Rect {
    fn around(c: P, w: f64, h: f64) -> Rect {
        Rect {
            min: P::new(c.x - w / 2.0, c.y - h / 2.0),
            max: P::new(c.x + w / 2.0, c.y + h / 2.0),
        }
    }

    fn overlaps(&self, o: &Rect) -> bool {
        self.min.x < o.max.x && o.min.x < self.max.x && self.min.y < o.max.y && o.min.y < self.max.y
    }

    fn grown(&self, by: f64) -> Rect {
        Rect {
            min: P::new(self.min.x - by, self.min.y - by),
            max: P::new(self.max.x + by, self.max.y + by),
        }
    }

    /// Whether the segment `a b` passes through the box (Liang–Barsky clipping).
    fn hits_segment(&self, a: P, b: P) -> bool {
        let d = b.sub(a);
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for (p, q) in [
            (-d.x, a.x - self.min.x),
            (d.x, self.max.x - a.x),
            (-d.y, a.y - self.min.y),
            (d.y, self.max.y - a.y),
        ] {
            if p.abs() < 1e-12 {
                if q < 0.0 {
                    return false;
                }
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
        t0 <= t1
    }

    fn hits_disc(&self, c: P, r: f64) -> bool {
        let nearest = P::new(
            c.x.clamp(self.min.x, self.max.x),
            c.y.clamp(self.min.y, self.max.y),
        );
        nearest.sub(c).len() < r
    }

    fn take(&mut self, p: P, pad: f64) {
        self.min = P::new(self.min.x.min(p.x - pad), self.min.y.min(p.y - pad));
        self.max = P::new(self.max.x.max(p.x + pad), self.max.y.max(p.y + pad));
    }
}

/// The estimated box of a text centred at `c` (DejaVu Sans is about 0.62 em wide
/// per character on average).
fn text_box(c: P, text: &str, size: f64) -> Rect {
    Rect::around(c, 0.62 * size * text.chars().count() as f64, size)
}

/// A label waiting for a place: at the first of its spots (an anchor and a unit
/// page direction from it), at least `clearance` away, where it covers least.
struct LabelRequest {
    text: String,
    paint: Paint,
    clearance: f64,
    spots: Vec<(P, P)>,
}

/// A picture being built: items in layers (drawn bottom to top, in order within
/// a layer), and what labels should not cover, each with its half width and
/// how much covering it costs.
#[derive(Default)]
pub(crate) struct Scene {
    items: Vec<(u8, Paint, Item)>,
    segments: Vec<(P, P, f64, usize)>,
    discs: Vec<(P, f64, usize)>,
    labels: Vec<Rect>,
    requests: Vec<LabelRequest>,
}

impl Scene {
    /// A line of stroke `width`; crossing a thin one costs a label less than a thick one.
    pub fn line(&mut self, layer: u8, paint: Paint, a: P, b: P, width: f64) {
        let cost = if width > 2.0 { 3 } else { 1 };
        self.segments.push((a, b, width / 2.0 + 1.0, cost));
        self.items.push((layer, paint, Item::Line(a, b)));
    }

    pub fn circle(&mut self, layer: u8, paint: Paint, c: P, r: f64) {
        self.discs.push((c, r + 1.0, 3));
        self.items.push((layer, paint, Item::Circle(c, r)));
    }

    /// A path with its data `d`, kept clear of along the polyline `outline`.
    pub fn path(&mut self, layer: u8, paint: Paint, d: String, outline: Vec<P>) {
        for w in outline.windows(2) {
            self.segments.push((w[0], w[1], 1.5, 2));
        }
        self.items.push((layer, paint, Item::Path(d, outline)));
    }

    /// A path that labels may cover (it is small, inside something they avoid),
    /// with points that bound it.
    pub fn shape(&mut self, layer: u8, paint: Paint, d: String, bounds: Vec<P>) {
        self.items.push((layer, paint, Item::Path(d, bounds)));
    }

    /// A filled polygon, which labels may cover (it is small: an arrowhead).
    pub fn polygon(&mut self, layer: u8, paint: Paint, points: Vec<P>) {
        self.items.push((layer, paint, Item::Polygon(points)));
    }

    /// An arrow from `a` to `b`: a line and a filled head 9 px long.
    pub fn arrow(&mut self, layer: u8, paint: Paint, a: P, b: P) {
        let d = b.sub(a).unit();
        let base = b.sub(d.scale(9.0));
        self.line(layer, paint, a, base, 1.5);
        let n = d.perp().scale(4.0);
        self.segments.push((base, b, 4.0, 2));
        self.polygon(layer, paint, vec![b, base.add(n), base.sub(n)]);
    }

    /// Text starting at `at` (its left end, vertically centred), placed as given.
    pub fn text(&mut self, layer: u8, paint: Paint, at: P, text: String, size: f64) {
        let item = Item::Text {
            at,
            text,
            size,
            centred: false,
        };
        self.items.push((layer, paint, item));
    }

    /// A label beside `anchor`, in the first of `directions` where there is room.
    pub fn label(
        &mut self,
        text: &str,
        paint: Paint,
        anchor: P,
        clearance: f64,
        directions: Vec<P>,
    ) {
        let spots = directions.into_iter().map(|d| (anchor, d)).collect();
        self.label_at(text, paint, clearance, spots);
    }

    /// A label at the first of `spots` where there is room; see [`Scene::place_labels`].
    pub fn label_at(&mut self, text: &str, paint: Paint, clearance: f64, spots: Vec<(P, P)>) {
        self.requests.push(LabelRequest {
            text: text.to_string(),
            paint,
            clearance,
            spots,
        });
    }

    /// What a label's box at `r` covers, weighted: another label 6, a link or a
    /// disc 3, an arc or arrowhead 2, a thin line 1.
    fn collisions(&self, r: &Rect) -> usize {
        let padded = r.grown(1.5);
        let labels = self
            .labels
            .iter()
            .filter(|l| l.grown(2.0).overlaps(r))
            .count()
            * 6;
        let segments: usize = self
            .segments
            .iter()
            .filter(|(a, b, w, _)| padded.grown(*w).hits_segment(*a, *b))
            .map(|(_, _, _, cost)| cost)
            .sum();
        let discs: usize = self
            .discs
            .iter()
            .filter(|(c, r, _)| padded.hits_disc(*c, *r))
            .map(|(_, _, cost)| cost)
            .sum();
        labels + segments + discs
    }

    /// Places every requested label, in the order asked, where it covers least
    /// near its first spots: covering a thin line costs as much as going 20 px
    /// further out or ten spots down the list.
    pub fn place_labels(&mut self) {
        for req in std::mem::take(&mut self.requests) {
            let probe = text_box(P::new(0.0, 0.0), &req.text, FONT);
            let (w, h) = (probe.max.x - probe.min.x, probe.max.y - probe.min.y);
            let mut best: Option<(f64, P)> = None;
            for extra in [0.0, 6.0, 14.0, 26.0] {
                for (i, (anchor, d)) in req.spots.iter().enumerate() {
                    let c = anchor
                        .add(d.scale(req.clearance + extra))
                        .add(P::new(d.x * w / 2.0, d.y * h / 2.0));
                    let hits = self.collisions(&text_box(c, &req.text, FONT));
                    let score = 20.0 * hits as f64 + extra + 2.0 * i as f64;
                    if best.is_none_or(|(b, _)| score < b) {
                        best = Some((score, c));
                    }
                }
            }
            let Some((_, at)) = best else { continue };
            self.labels.push(text_box(at, &req.text, FONT));
            let item = Item::Text {
                at,
                text: req.text,
                size: FONT,
                centred: true,
            };
            self.items.push((7, req.paint, item));
        }
    }

    /// The box around everything drawn so far: `(min, max)`.
    pub fn bounds(&self) -> (P, P) {
        let mut r = Rect {
            min: P::new(f64::MAX, f64::MAX),
            max: P::new(f64::MIN, f64::MIN),
        };
        for (_, _, item) in &self.items {
            match item {
                Item::Line(a, b) => {
                    r.take(*a, 3.0);
                    r.take(*b, 3.0);
                }
                Item::Circle(c, rad) => r.take(*c, rad + 1.0),
                Item::Path(_, ps) | Item::Polygon(ps) => ps.iter().for_each(|&p| r.take(p, 1.0)),
                Item::Text {
                    at,
                    text,
                    size,
                    centred,
                } => {
                    let w = 0.62 * size * text.chars().count() as f64;
                    let c = if *centred {
                        *at
                    } else {
                        at.add(P::new(w / 2.0, 0.0))
                    };
                    let t = text_box(c, text, *size);
                    r.take(t.min, 0.0);
                    r.take(t.max, 0.0);
                }
            }
        }
        (r.min, r.max)
    }

    /// The standalone SVG document: the comment lines first (after the XML
    /// declaration), a view box fitted to the drawing with a margin, a `<title>`
    /// and a `<desc>`, a white background, then the items.
    pub fn write(mut self, comments: &[String], title: &str, desc: &str) -> String {
        let (lo, hi) = self.bounds();
        let min = P::new((lo.x - MARGIN).floor(), (lo.y - MARGIN).floor());
        let (w, h) = (
            (hi.x + MARGIN).ceil() - min.x,
            (hi.y + MARGIN).ceil() - min.y,
        );
        let mut out =
            String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n");
        for line in comments {
            // `--` may not occur inside an XML comment.
            writeln!(out, "<!-- {} -->", line.replace("--", "- -")).unwrap();
        }
        writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{}\" height=\"{}\" viewBox=\"{} {} {} {}\" font-family=\"DejaVu Sans, Verdana, sans-serif\" font-size=\"{}\">",
            num(w),
            num(h),
            num(min.x),
            num(min.y),
            num(w),
            num(h),
            num(FONT)
        )
        .unwrap();
        writeln!(
            out,
            "<title>{}</title>\n<desc>{}</desc>",
            escape(title),
            escape(desc)
        )
        .unwrap();
        writeln!(
            out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
            num(min.x),
            num(min.y),
            num(w),
            num(h)
        )
        .unwrap();
        // Layers bottom to top; the sort is stable, so a layer keeps its order.
        self.items.sort_by_key(|(layer, _, _)| *layer);
        for (_, paint, item) in &self.items {
            let s = format!("class=\"{}\" {}", paint.class, paint.attributes);
            match item {
                Item::Line(a, b) => writeln!(
                    out,
                    "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" {s}/>",
                    num(a.x),
                    num(a.y),
                    num(b.x),
                    num(b.y)
                ),
                Item::Circle(c, r) => writeln!(
                    out,
                    "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {s}/>",
                    num(c.x),
                    num(c.y),
                    num(*r)
                ),
                Item::Path(d, _) => writeln!(out, "<path d=\"{d}\" {s}/>"),
                Item::Polygon(ps) => {
                    let points: Vec<String> =
                        ps.iter().map(|p| format!("{},{}", num(p.x), num(p.y))).collect();
                    writeln!(out, "<polygon points=\"{}\" {s}/>", points.join(" "))
                }
                Item::Text {
                    at,
                    text,
                    size,
                    centred,
                } => {
                    let anchor = if *centred { "middle" } else { "start" };
                    // The baseline sits 0.35 em below the centre.
                    writeln!(
                        out,
                        "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\" {s}>{}</text>",
                        num(at.x),
                        num(at.y + 0.35 * size),
                        num(*size),
                        escape(text)
                    )
                }
            }
            .unwrap();
        }
        out.push_str("</svg>\n");
        out
    }
}

/// A number for the SVG text: at most two decimals, no trailing zeros, no `-0`.
pub(crate) fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Text escaped for XML character data and attribute values.
/// Text made safe for XML content and double-quoted attribute values.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_at_most_two_decimals() {
        for (v, s) in [
            (0.0, "0"),
            (-0.001, "0"),
            (1.5, "1.5"),
            (-2.345, "-2.35"),
            (12.0, "12"),
            (0.1 + 0.2, "0.3"),
        ] {
            assert_eq!(num(v), s, "{v}");
        }
    }

    #[test]
    fn boxes_meet_segments_and_discs() {
        let r = Rect::around(P::new(0.0, 0.0), 10.0, 10.0);
        assert!(r.hits_segment(P::new(-20.0, 0.0), P::new(20.0, 0.0)));
        assert!(r.hits_segment(P::new(1.0, 1.0), P::new(2.0, 2.0)));
        assert!(!r.hits_segment(P::new(-20.0, 8.0), P::new(20.0, 8.0)));
        assert!(!r.hits_segment(P::new(6.0, -20.0), P::new(6.0, 20.0)));
        assert!(r.hits_disc(P::new(8.0, 0.0), 4.0));
        assert!(!r.hits_disc(P::new(8.0, 8.0), 4.0));
    }

    /// A label goes to the first spot where it covers nothing, never over a label
    /// placed before it.
    #[test]
    fn labels_avoid_what_is_drawn() {
        let paint = Paint {
            class: "t",
            attributes: "",
        };
        let right = P::new(1.0, 0.0);
        let mut s = Scene::default();
        s.label(
            "a",
            paint,
            P::new(0.0, 0.0),
            2.0,
            vec![right, P::new(-1.0, 0.0)],
        );
        s.line(0, paint, P::new(5.0, -20.0), P::new(5.0, 20.0), 5.0);
        s.label(
            "b",
            paint,
            P::new(0.0, 0.0),
            2.0,
            vec![right, P::new(-1.0, 0.0)],
        );
        s.place_labels();
        let text = s.write(&[], "t", "d");
        let xs: Vec<f64> = text
            .lines()
            .filter(|l| l.starts_with("<text"))
            .map(|l| l.split('"').nth(1).unwrap().parse().unwrap())
            .collect();
        assert_eq!(xs.len(), 2);
        // `a` takes its second spot, left of the line; `b` then keeps off both.
        assert!(xs[0] < 0.0, "{xs:?}");
        assert!((xs[1] - 5.0).abs() > 6.0, "{xs:?}");
        assert!((xs[0] - xs[1]).abs() > 7.5, "{xs:?}");
    }

    #[test]
    fn comments_never_hold_a_double_hyphen() {
        let text = Scene::default().write(&["a--b".to_string()], "t & <u>", "d");
        assert!(text.contains("<!-- a- -b -->"), "{text}");
        assert!(text.contains("<title>t &amp; &lt;u&gt;</title>"), "{text}");
    }
}
