//! The projected robot as model-file text, through the front end's writer: a
//! header saying where the file came from and how the plane maps to the model,
//! the coordinates, every number as a named parameter, the field, and the robot
//! as a `[chain]` or as explicit `[[body]]` tables, each under the URDF line of
//! its link.

use super::bodies::Body;
use super::chain::Chain;
use super::names::identifier;
use super::options::{Field, Options};
use super::projection::Projected;
use super::spatial::{Axes, axis_name};
use super::urdf::Robot;
use crate::front::diag::SourceFile;
use crate::front::writer::ModelWriter;

/// The model file's text.
pub(super) fn model_file(
    source: &SourceFile,
    robot: &Robot,
    options: &Options,
    command: &str,
    p: &Projected,
    chain: &Result<Chain, String>,
) -> String {
    let mut w = ModelWriter::new();
    header(&mut w, source, options, command, p, chain);
    w.blank();
    top_level(&mut w, source, robot, options);
    w.blank();
    let prescribed = sections(&mut w, options, p);
    inputs(&mut w, options, &prescribed);
    w.blank();
    match chain {
        Ok(chain) => write_chain(&mut w, source, robot, chain, &p.bodies),
        Err(_) => write_bodies(&mut w, source, robot, &p.bodies),
    }
    w.finish()
}

/// The comments at the top: the import command, the projection's conventions,
/// the field, and what was left out or why the robot is not a chain.
fn header(
    w: &mut ModelWriter,
    source: &SourceFile,
    options: &Options,
    command: &str,
    p: &Projected,
    chain: &Result<Chain, String>,
) {
    let ax = Axes::of(options.plane);
    let [u, v] = ax.letters;
    let plane = options.plane.name();
    let n = axis_name(ax.n);
    w.comment(&format!(
        "Imported from {} by `{command}`.\n\
         Do not edit the numbers here: change the URDF and import again.\n\
         \n\
         Projection: the URDF's {plane} plane. Its {u} axis is the model's x and its {v} axis the\n\
         model's y (\"up\"); the plane's normal is {n} ({u} × {v}). Angles are measured from the model's\n\
         upward vertical ({v}), counter-clockwise positive as seen with {u} to the right and {v} up, i.e.\n\
         turning about {n}: a joint whose URDF axis is {n} adds its coordinate to the link's\n\
         angle, one whose axis is the opposite subtracts it. Each coordinate is its URDF joint's\n\
         position, under the joint's name. A link's axis at angle 0 points along {v}.",
        source.path
    ));
    w.comment(&match options.field {
        Field::None => "No field: gravity is not in the plane (or ignored).".to_string(),
        Field::Gravity => format!(
            "The field (a1, a2) is gravity only: a1 = 0, a2 = +g (+9.81: gravity points along -{v})."
        ),
        Field::Base => format!(
            "The field (a1, a2) is the base's acceleration minus gravity: a1 = the base's {u} acceleration,\n\
             a2 = its {v} acceleration + g (+9.81 at rest: gravity points along -{v})."
        ),
    });
    for s in &p.skipped {
        w.comment(&format!("Not a body: {s}."));
    }
    if let Err(why) = chain {
        w.comment(&format!("Written as explicit bodies, not a chain: {why}."));
    }
}

/// `name`, `title` and `notes`. Quotation marks in the URDF's names become
/// apostrophes, as the importer has always written them (the writer would escape
/// them; this keeps files imported before byte for byte the same).
fn top_level(w: &mut ModelWriter, source: &SourceFile, robot: &Robot, options: &Options) {
    let ax = Axes::of(options.plane);
    let [u, v] = ax.letters;
    let plane = options.plane.name();
    w.string("name", &identifier(&robot.name));
    w.string(
        "title",
        &format!(
            "{} (imported from URDF, {plane} plane)",
            robot.name.replace('"', "'")
        ),
    );
    w.text(
        "notes",
        &format!(
            "Imported from {}: the URDF's {plane} plane, {u} to the right and {v} up; angles from the\n\
             upward vertical ({v}), counter-clockwise positive (about {}).",
            source.path.replace('"', "'"),
            axis_name(ax.n)
        ),
    );
}

/// `[coordinates]`, `[parameters]` and `[field]`; returns the prescribed coordinates.
fn sections<'p>(w: &mut ModelWriter, options: &Options, p: &'p Projected) -> Vec<&'p String> {
    let names = p.coordinates.iter().map(|(c, _)| c);
    let prescribed: Vec<&String> = names
        .clone()
        .filter(|c| options.prescribed.iter().any(|x| identifier(x) == **c))
        .collect();
    let generalized: Vec<&String> = names.filter(|c| !prescribed.contains(c)).collect();
    w.table("coordinates");
    w.strings("generalized", &generalized);
    if !prescribed.is_empty() {
        w.strings("prescribed", &prescribed);
    }
    w.blank();
    w.table("parameters");
    for par in &p.parameters {
        w.parameter(
            &par.name,
            par.value,
            par.unit,
            &par.description.replace('"', "'"),
        );
    }
    w.blank();
    if options.field != Field::None {
        w.table("field");
        w.strings("components", &["a1", "a2"]);
        w.blank();
    }
    prescribed
}

/// `[dynamics]`: the field's components, then each prescribed coordinate's acceleration.
fn inputs(w: &mut ModelWriter, options: &Options, prescribed: &[&String]) {
    let mut inputs: Vec<String> = Vec::new();
    if options.field != Field::None {
        inputs.extend(["a1".to_string(), "a2".to_string()]);
    }
    inputs.extend(prescribed.iter().map(|r| format!("{r}_ddot")));
    w.table("dynamics");
    w.strings("inputs", &inputs);
}

/// Where a body's numbers came from: its URDF link and the line it starts on.
fn origin(w: &mut ModelWriter, source: &SourceFile, robot: &Robot, body: &Body) {
    let link = &robot.links[body.link];
    let line = source.locate(link.span.clone()).line;
    w.comment(&format!("URDF link {}, line {line}", link.name));
}

fn write_chain(
    w: &mut ModelWriter,
    source: &SourceFile,
    robot: &Robot,
    chain: &Chain,
    bodies: &[Body],
) {
    w.table("chain");
    if !chain.base_angle.is_zero() {
        w.string("base_angle", &chain.base_angle.to_string());
    }
    for (link, body) in chain.links.iter().zip(bodies) {
        w.blank();
        origin(w, source, robot, body);
        w.array_table("chain.link");
        w.string("name", &link.name);
        w.string("joint", &link.joint);
        w.string("mass", &link.mass);
        w.string("inertia", &link.inertia);
        if let Some(l) = &link.length {
            w.string("length", l);
        }
        w.string("com", &link.com);
    }
}

fn write_bodies(w: &mut ModelWriter, source: &SourceFile, robot: &Robot, bodies: &[Body]) {
    for body in bodies {
        origin(w, source, robot, body);
        w.array_table("body");
        w.string("name", &body.name);
        w.string("mass", &body.mass);
        w.string("inertia", &body.inertia);
        w.string("angle", &body.angle.to_string());
        w.strings("position", &body.position.each_ref().map(|e| e.to_string()));
        w.blank();
    }
}
