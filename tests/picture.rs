//! The picture of a model (`Generated::svg`, `generated/<model>.svg`): a snapshot of
//! the biped fixture's, well-formed SVG for every fixture with every coordinate and
//! point labelled, the biped's joints, links and centres of mass where the
//! appendix's conventions put them, its arcs turning the right way, gravity down,
//! the same text on every render, `generated/` linking each picture from its
//! Markdown, and a real browser drawing it (skipped when none is installed).

#[path = "support/biped.rs"]
mod biped;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The biped fixture at a pose where every angle is non-zero and the knee and the
/// hip bend opposite ways.
const POSE: &str = "\n[picture]\npose = { th0 = 0.2, th1 = -0.6, th2 = 1.2, th3 = -0.5 }\n";

fn posed_biped() -> lagrangen::Generated {
    let text = biped::fixture_text() + POSE;
    lagrangen::generate(biped::FIXTURE, text.as_bytes())
        .unwrap_or_else(|e| panic!("the posed biped must derive:\n{e}"))
}

/// Every model fixture (not the names fixtures), derived.
fn fixtures() -> Vec<(String, lagrangen::Generated)> {
    let dir = biped::root().join("tests/fixtures");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 5,
        "the model fixtures are in {}",
        dir.display()
    );
    files
        .into_iter()
        .map(|f| {
            let rel = format!(
                "tests/fixtures/{}",
                f.file_name().unwrap().to_string_lossy()
            );
            let g = lagrangen::generate(&rel, &std::fs::read(&f).unwrap())
                .unwrap_or_else(|e| panic!("{rel} must derive:\n{e}"));
            (rel, g)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// A tiny reader of the SVG: well-formedness, and its elements with their attributes.

/// One element: its name, attributes and (for `<text>`, `<title>`) its text.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: BTreeMap<String, String>,
    text: String,
    depth: usize,
}

impl Element {
    fn num(&self, attr: &str) -> f64 {
        let v = &self.attrs[attr];
        v.parse()
            .unwrap_or_else(|_| panic!("`{attr}=\"{v}\"` of <{}> is not a number", self.name))
    }
    fn class(&self) -> &str {
        self.attrs.get("class").map_or("", String::as_str)
    }
}

/// Checks that `text` is well-formed XML as this emitter writes it (a declaration,
/// comments, one root element, balanced tags, quoted attributes, only the five
/// predefined entities, no `--` inside a comment) and returns its elements.
fn parse(text: &str) -> Result<Vec<Element>, String> {
    let mut out: Vec<Element> = Vec::new();
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut roots = 0;
    let mut rest = text;
    if let Some(after) = rest.strip_prefix("<?xml ") {
        let end = after.find("?>").ok_or("unclosed XML declaration")?;
        rest = &after[end + 2..];
    }
    let check_chars = |s: &str| -> Result<(), String> {
        if s.contains('<') {
            return Err(format!("a raw `<` in `{s}`"));
        }
        for (i, _) in s.match_indices('&') {
            let entity = &s[i..];
            if !["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                .iter()
                .any(|e| entity.starts_with(e))
            {
                return Err(format!("an unknown entity in `{s}`"));
            }
        }
        Ok(())
    };
    while !rest.is_empty() {
        let Some(lt) = rest.find('<') else {
            if !rest.trim().is_empty() {
                return Err(format!("text after the root: `{}`", rest.trim()));
            }
            break;
        };
        let between = &rest[..lt];
        check_chars(between)?;
        if open.is_empty() && !between.trim().is_empty() {
            return Err(format!("text outside the root: `{}`", between.trim()));
        }
        if let Some((name, index)) = open.last()
            && matches!(name.as_str(), "text" | "title" | "desc")
        {
            out[*index].text.push_str(between);
        }
        rest = &rest[lt..];
        if let Some(after) = rest.strip_prefix("<!--") {
            let end = after.find("-->").ok_or("unclosed comment")?;
            if after[..end].contains("--") {
                return Err("`--` inside a comment".into());
            }
            rest = &after[end + 3..];
            continue;
        }
        let gt = rest.find('>').ok_or("unclosed tag")?;
        let tag = &rest[1..gt];
        rest = &rest[gt + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            match open.pop() {
                Some((n, _)) if n == name.trim() => continue,
                other => return Err(format!("</{name}> closes {other:?}")),
            }
        }
        let (tag, empty) = match tag.strip_suffix('/') {
            Some(t) => (t, true),
            None => (tag, false),
        };
        let name_end = tag.find(char::is_whitespace).unwrap_or(tag.len());
        let name = &tag[..name_end];
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-') {
            return Err(format!("a bad element name in `<{tag}>`"));
        }
        let mut attrs = BTreeMap::new();
        let mut a = tag[name_end..].trim_start();
        while !a.is_empty() {
            let eq = a
                .find("=\"")
                .ok_or_else(|| format!("an unquoted attribute in `<{tag}>`"))?;
            let key = &a[..eq];
            if key.is_empty()
                || !key
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == ':')
            {
                return Err(format!("a bad attribute name `{key}` in `<{tag}>`"));
            }
            let value_end = a[eq + 2..].find('"').ok_or("an unclosed attribute value")?;
            let value = &a[eq + 2..eq + 2 + value_end];
            check_chars(value)?;
            if attrs.insert(key.to_string(), value.to_string()).is_some() {
                return Err(format!("attribute `{key}` twice in `<{tag}>`"));
            }
            a = a[eq + 3 + value_end..].trim_start();
        }
        if open.is_empty() {
            roots += 1;
        }
        out.push(Element {
            name: name.to_string(),
            attrs,
            text: String::new(),
            depth: open.len(),
        });
        if !empty {
            open.push((name.to_string(), out.len() - 1));
        }
    }
    if let Some((name, _)) = open.last() {
        return Err(format!("<{name}> is never closed"));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(out)
}

fn elements(svg: &str) -> Vec<Element> {
    parse(svg).unwrap_or_else(|e| panic!("the SVG is not well-formed: {e}\n{svg}"))
}

fn labels<'a>(es: &'a [Element], class: &str) -> Vec<&'a str> {
    es.iter()
        .filter(|e| e.name == "text" && e.class() == class)
        .map(|e| e.text.as_str())
        .collect()
}

#[test]
fn the_checker_refuses_what_is_not_well_formed() {
    for bad in [
        "<svg><g></svg>",
        "<svg><g></g>",
        "<svg a=1/>",
        "<svg/><svg/>",
        "<svg><text>a < b</text></svg>",
        "<svg><text>a &nbsp; b</text></svg>",
        "<!-- a -- b --><svg/>",
        "<svg a=\"1\" a=\"2\"/>",
    ] {
        assert!(parse(bad).is_err(), "accepted `{bad}`");
    }
    assert!(
        parse("<?xml version=\"1.0\"?>\n<!-- c -->\n<svg a=\"&amp;\"><t>x &lt; y</t></svg>\n")
            .is_ok()
    );
}

// ---------------------------------------------------------------------------------------------
// The snapshot, and what holds for every fixture.

#[test]
fn the_biped_fixture_draws_as_its_snapshot() {
    insta::assert_snapshot!("wheeled_biped_svg", biped::generated().svg());
    insta::assert_snapshot!("wheeled_biped_posed_svg", posed_biped().svg());
}

#[test]
fn every_fixture_draws_well_formed_svg_with_a_title() {
    for (rel, g) in fixtures() {
        let svg = g.svg();
        let es = elements(&svg);
        let root = &es[0];
        assert_eq!(root.name, "svg", "{rel}");
        assert_eq!(root.attrs["xmlns"], "http://www.w3.org/2000/svg", "{rel}");
        assert_eq!(root.attrs["version"], "1.1", "{rel}");
        let view: Vec<f64> = root.attrs["viewBox"]
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(view.len(), 4, "{rel}");
        assert!(view[2] > 100.0 && view[3] > 100.0, "{rel}: {view:?}");
        assert_eq!(
            (es[1].name.as_str(), es[1].depth),
            ("title", 1),
            "{rel}: the title comes first"
        );
        assert!(es[1].text.contains(&g.dynamics.model.title), "{rel}");
        assert!(
            svg.lines()
                .nth(1)
                .unwrap()
                .contains("@generated by lagrangen"),
            "{rel}"
        );
        // Everything drawn lies inside the view box.
        for e in &es[1..] {
            for (x, y) in [("x", "y"), ("cx", "cy"), ("x1", "y1"), ("x2", "y2")] {
                if let (Some(_), Some(_)) = (e.attrs.get(x), e.attrs.get(y)) {
                    let (x, y) = (e.num(x), e.num(y));
                    assert!(
                        x >= view[0]
                            && x <= view[0] + view[2]
                            && y >= view[1]
                            && y <= view[1] + view[3],
                        "{rel}: <{}> at ({x}, {y}) is outside the view box {view:?}",
                        e.name
                    );
                }
            }
        }
    }
}

#[test]
fn every_coordinate_and_point_is_labelled() {
    for (rel, g) in fixtures() {
        let m = &g.dynamics.model;
        let svg = g.svg();
        let es = elements(&svg);
        let coordinates = labels(&es, "coordinate-label");
        for &q in m.generalized.iter().chain(&m.prescribed) {
            let name = m.symbols.name(q);
            assert!(
                coordinates.contains(&name),
                "{rel}: coordinate `{name}` has no label (labels: {coordinates:?})"
            );
        }
        let points = labels(&es, "point-label");
        assert_eq!(points.first(), Some(&"com"), "{rel}: `com` first");
        for p in &m.points {
            assert!(
                points.contains(&p.name.as_str()),
                "{rel}: point `{}` has no label",
                p.name
            );
        }
        assert_eq!(points.len(), 1 + m.points.len(), "{rel}: {points:?}");
        let bodies = labels(&es, "body-label");
        for b in &m.bodies {
            assert!(
                bodies.contains(&b.name.as_str()),
                "{rel}: body `{}` has no label",
                b.name
            );
        }
        assert_eq!(labels(&es, "frame-label"), ["x", "y"], "{rel}");
        assert_eq!(
            es.iter().filter(|e| e.class() == "com").count(),
            m.bodies.len(),
            "{rel}: a centre of mass per body"
        );
        assert_eq!(
            es.iter().filter(|e| e.class() == "robot-com").count(),
            1,
            "{rel}"
        );
        assert_eq!(
            es.iter().filter(|e| e.class() == "point").count(),
            m.points.len(),
            "{rel}"
        );
    }
}

#[test]
fn renders_are_the_same_text_every_time() {
    for (rel, g) in fixtures() {
        let again =
            lagrangen::generate(&rel, &std::fs::read(biped::root().join(&rel)).unwrap()).unwrap();
        assert_eq!(g.svg(), again.svg(), "{rel}");
        assert_eq!(g.svg(), g.svg(), "{rel}");
    }
    assert_eq!(posed_biped().svg(), posed_biped().svg());
}

// ---------------------------------------------------------------------------------------------
// The biped's geometry against a hand computation from the appendix's conventions.

/// The posed biped's joints, link ends and centres of mass, in metres, by hand:
/// `φk = th0 + … + thk`, link k along `(−sin φk, cos φk)` from its joint.
struct Hand {
    joints: [(f64, f64); 3],
    link_ends: [(f64, f64); 3],
    coms: [(f64, f64); 3],
    robot_com: (f64, f64),
}

fn hand(g: &lagrangen::Generated) -> Hand {
    let m = &g.dynamics.model;
    let p = |name: &str| m.parameters.iter().find(|p| p.name == name).unwrap().value;
    let (th0, th1, th2, th3) = (0.2, -0.6, 1.2, -0.5);
    let phi = [th0 + th1, th0 + th1 + th2, th0 + th1 + th2 + th3];
    let step =
        |from: (f64, f64), d: f64, phi: f64| (from.0 - d * phi.sin(), from.1 + d * phi.cos());
    let axle = (0.0, 0.0);
    let knee = step(axle, p("l1"), phi[0]);
    let hip = step(knee, p("l2"), phi[1]);
    let coms = [
        step(axle, p("x1c"), phi[0]),
        step(knee, p("x2c"), phi[1]),
        step(hip, p("l3"), phi[2]),
    ];
    let masses = [p("m1"), p("m2"), p("m3")];
    let total: f64 = masses.iter().sum();
    let robot_com = (
        masses.iter().zip(&coms).map(|(m, c)| m * c.0).sum::<f64>() / total,
        masses.iter().zip(&coms).map(|(m, c)| m * c.1).sum::<f64>() / total,
    );
    Hand {
        joints: [axle, knee, hip],
        link_ends: [knee, hip, coms[2]],
        coms,
        robot_com,
    }
}

#[test]
fn the_biped_is_drawn_where_the_conventions_put_it() {
    let g = posed_biped();
    let h = hand(&g);
    let svg = g.svg();
    let es = elements(&svg);
    let circles = |class: &str| -> Vec<(f64, f64)> {
        es.iter()
            .filter(|e| e.name == "circle" && e.class() == class)
            .map(|e| (e.num("cx"), e.num("cy")))
            .collect()
    };
    let joints = circles("joint");
    assert_eq!(joints.len(), 3, "{joints:?}");
    assert_eq!(joints[0], (0.0, 0.0), "the axle is the base frame's origin");
    // The page is the model scaled, with y up: (x, y) m is (s x, −s y) px.
    let knee = h.joints[1];
    let s = joints[1].0.hypot(joints[1].1) / knee.0.hypot(knee.1);
    let page = |(x, y): (f64, f64)| (s * x, -s * y);
    let close = |drawn: (f64, f64), expected: (f64, f64), what: &str| {
        let e = page(expected);
        assert!(
            (drawn.0 - e.0).abs() < 0.05 && (drawn.1 - e.1).abs() < 0.05,
            "{what}: drawn at {drawn:?} px, the conventions put it at {e:?} px ({expected:?} m, {s} px/m)"
        );
    };
    for (k, (&drawn, &expected)) in joints.iter().zip(&h.joints).enumerate() {
        close(drawn, expected, &format!("joint {k}"));
    }
    let links: Vec<&Element> = es.iter().filter(|e| e.class() == "link").collect();
    assert_eq!(links.len(), 3);
    for (k, l) in links.iter().enumerate() {
        close(
            (l.num("x1"), l.num("y1")),
            h.joints[k],
            &format!("link {} starts at its joint", k + 1),
        );
        close(
            (l.num("x2"), l.num("y2")),
            h.link_ends[k],
            &format!(
                "link {} ends at the next joint or its centre of mass",
                k + 1
            ),
        );
    }
    for (k, (&drawn, &expected)) in circles("com").iter().zip(&h.coms).enumerate() {
        close(
            drawn,
            expected,
            &format!("the centre of mass of link {}", k + 1),
        );
    }
    close(circles("robot-com")[0], h.robot_com, "com");
}

/// An arc's start and end from its path data `M x y A r r 0 large sweep x y`.
fn arc_ends(e: &Element) -> ((f64, f64), (f64, f64), f64, &str) {
    let parts: Vec<&str> = e.attrs["d"].split(' ').collect();
    assert_eq!((parts[0], parts[3]), ("M", "A"), "{:?}", e.attrs["d"]);
    let n = |i: usize| parts[i].parse::<f64>().unwrap();
    ((n(1), n(2)), (n(9), n(10)), n(4), parts[8])
}

/// The page direction (unit vector) of a model angle from the upward vertical.
fn direction(t: f64) -> (f64, f64) {
    (-t.sin(), -t.cos())
}

#[test]
fn the_biped_arcs_run_from_the_reference_to_the_link_with_heads_at_the_positive_sense() {
    let svg = posed_biped().svg();
    let es = elements(&svg);
    let joints: Vec<(f64, f64)> = es
        .iter()
        .filter(|e| e.class() == "joint")
        .map(|e| (e.num("cx"), e.num("cy")))
        .collect();
    let heads: Vec<Vec<(f64, f64)>> = es
        .iter()
        .filter(|e| e.class() == "angle-head")
        .map(|e| {
            e.attrs["points"]
                .split(' ')
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect();
    let arcs: Vec<&Element> = es.iter().filter(|e| e.class() == "angle").collect();
    assert_eq!(
        arcs.len(),
        4,
        "th0 and th1 at the axle, th2 at the knee, th3 at the hip"
    );
    assert_eq!(heads.len(), 4);
    let (th0, th1, th2, th3) = (0.2, -0.6, 1.2, -0.5);
    let phi1 = th0 + th1;
    let phi2 = phi1 + th2;
    // (vertex, where the arc starts, where it ends, angle from start to end): drawn
    // counter-clockwise, so a negative coordinate's arc starts at the link.
    let expected = [
        (joints[1], phi1, phi2, th2),
        (joints[2], phi2 + th3, phi2, -th3),
    ];
    for (vertex, start, end, sweep) in expected {
        let arc = arcs
            .iter()
            .find(|a| {
                let (s, _, r, _) = arc_ends(a);
                ((s.0 - vertex.0).hypot(s.1 - vertex.1) - r).abs() < 0.05
            })
            .unwrap_or_else(|| panic!("no arc at {vertex:?}"));
        let (s, e, r, sweep_flag) = arc_ends(arc);
        assert_eq!(sweep_flag, "0", "counter-clockwise on the page");
        let at = |t: f64| (vertex.0 + r * direction(t).0, vertex.1 + r * direction(t).1);
        let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) < 0.05;
        assert!(
            near(s, at(start)) && near(e, at(end)),
            "arc at {vertex:?}: {s:?} → {e:?}, expected {:?} → {:?}",
            at(start),
            at(end)
        );
        assert!(sweep > 0.0);
        // Both coordinates are +1 in their link's angle, so the head points
        // counter-clockwise: its tip at the arc's end.
        assert!(
            heads.iter().any(|hd| near(hd[0], e)),
            "the arrowhead of the arc at {vertex:?} is not at its counter-clockwise end {e:?}"
        );
    }
}

#[test]
fn gravity_points_down() {
    for (rel, g) in fixtures() {
        let svg = g.svg();
        let es = elements(&svg);
        let line = es
            .iter()
            .find(|e| e.name == "line" && e.class() == "field")
            .unwrap_or_else(|| panic!("{rel}: no field arrow"));
        assert_eq!(line.num("x1"), line.num("x2"), "{rel}: vertical");
        assert!(
            line.num("y2") > line.num("y1"),
            "{rel}: drawn downwards (page y grows down)"
        );
        let head = es
            .iter()
            .find(|e| e.name == "polygon" && e.class() == "field")
            .unwrap();
        let tip_y: f64 = head.attrs["points"]
            .split(' ')
            .next()
            .unwrap()
            .split_once(',')
            .unwrap()
            .1
            .parse()
            .unwrap();
        assert!(tip_y > line.num("y2"), "{rel}: the head is below the shaft");
        let label = labels(&es, "field-label");
        let [a1, a2] = g.dynamics.model.field.unwrap();
        let m = &g.dynamics.model;
        assert_eq!(
            label,
            [format!(
                "gravity: ({}, {}) = (0, +g)",
                m.symbols.name(a1),
                m.symbols.name(a2)
            )],
            "{rel}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// generated/ and a real browser.

#[test]
fn generated_holds_every_models_picture_linked_from_its_markdown() {
    let root = biped::root();
    let rendered = lagrangen::internal::files::project::render_all(&root).unwrap();
    for m in &rendered.models {
        let find = |path: String| {
            m.outputs
                .iter()
                .find(|o| o.path == path)
                .unwrap_or_else(|| panic!("{}: no output {path}", m.model_path))
        };
        let svg = find(format!("generated/{}.svg", m.name));
        elements(&svg.contents);
        let md = find(format!("generated/{}.md", m.name));
        assert!(
            md.contents.contains(&format!("]({}.svg)", m.name)),
            "{}: the Markdown does not link its picture",
            m.model_path
        );
        assert!(md.contents.contains("## Geometry"), "{}", m.model_path);
    }
}

/// The first of the usual Chromium names found on PATH.
fn browser() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for name in [
        "chromium",
        "chromium-browser",
        "google-chrome",
        "headless_shell",
    ] {
        for dir in std::env::split_paths(&path) {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    None
}

/// A headless screenshot of `svg` (a file), `width × height` pixels; `None` if the
/// browser failed or took over a minute.
fn screenshot(
    browser: &Path,
    svg: &Path,
    png: &Path,
    width: u32,
    height: u32,
    profile: &Path,
) -> Option<()> {
    let _ = std::fs::remove_file(png);
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("--window-size={width},{height}"))
        .arg(format!("file://{}", svg.display()))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .ok()?;
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().ok()? {
            return (status.success() && png.is_file()).then_some(());
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn a_headless_browser_draws_the_picture() {
    let Some(browser) = browser() else {
        eprintln!(
            "note: skipped the browser check of the picture: no chromium, chromium-browser, \
             google-chrome or headless_shell on PATH (e.g. `apt-get install chromium`)"
        );
        return;
    };
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("picture");
    std::fs::create_dir_all(&dir).unwrap();
    let svg = posed_biped().svg();
    let root = &elements(&svg)[0];
    let (w, h) = (root.num("width") as u32, root.num("height") as u32);
    std::fs::write(dir.join("biped.svg"), &svg).unwrap();
    // The same page size with nothing drawn, to compare with.
    let blank = format!(
        "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{w}\" height=\"{h}\"><title>blank</title><rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/></svg>\n"
    );
    std::fs::write(dir.join("blank.svg"), blank).unwrap();
    let profile = dir.join("profile");
    let shot = |name: &str| {
        let png = dir.join(format!("{name}.png"));
        screenshot(
            &browser,
            &dir.join(format!("{name}.svg")),
            &png,
            w,
            h,
            &profile,
        )
        .unwrap_or_else(|| panic!("{} could not screenshot {name}.svg", browser.display()));
        std::fs::read(&png).unwrap()
    };
    let (picture, empty) = (shot("biped"), shot("blank"));
    for png in [&picture, &empty] {
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "a PNG");
        // IHDR: width and height, big-endian, at bytes 16..24.
        let size = |at: usize| u32::from_be_bytes(png[at..at + 4].try_into().unwrap());
        assert_eq!((size(16), size(20)), (w, h), "the window's size");
    }
    // A page of one colour compresses to almost nothing; the drawing does not.
    assert!(
        picture.len() > 4 * empty.len() && picture.len() > 8000,
        "the screenshot looks empty: {} bytes, a blank page {} bytes ({})",
        picture.len(),
        empty.len(),
        dir.display()
    );
    eprintln!(
        "note: {} drew the biped: {}",
        browser.display(),
        dir.join("biped.png").display()
    );
}
