//! `lagrangen import`: a URDF to a planar model file.
//!
//! - The biped's URDF (`model/wheeled_biped.urdf`, and its frozen copy in
//!   `tests/fixtures/`) imports to exactly the normal form of the biped's TOML: the
//!   same `M`, `G`, `H` and velocity basis, symbol for symbol, once the imported
//!   parameters carry the TOML's names (a renaming written here from the two files).
//! - The same robot written differently (frames turned about the normal, a joint
//!   axis flipped, the body split in two parts on a fixed joint, a massless frame
//!   with geometry-free links) imports to a model with the same inverse dynamics at
//!   every state, through the explicit-body route.
//! - Every imported model agrees with the independent oracle (`support/oracle.rs`).
//! - Each hostile URDF is refused with a message at its text; the messages are a
//!   reviewed snapshot.

#[path = "support/model_checks.rs"]
mod model_checks;

use lagrangen::import::{Field, Options, Plane, urdf_to_model};
use model_checks::Subject;
use model_checks::oracle::State;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn biped_options() -> Options {
    let mut o = Options::new(Plane::Xz);
    o.prescribed = vec!["th0".to_string()];
    o.field = Field::Base;
    o
}

fn import(path: &str, text: &str, options: &Options) -> String {
    urdf_to_model(path, text, options, "lagrangen import (test)")
        .unwrap_or_else(|e| panic!("{path} must import:\n{e}"))
}

/// The imported biped's parameter names as the TOML names them.
const RENAME: &[(&str, &str)] = &[
    ("m_shank", "m1"),
    ("m_thigh", "m2"),
    ("m_body", "m3"),
    ("I_shank", "I1"),
    ("I_thigh", "I2"),
    ("I_body", "I3"),
    ("th2_z", "l1"),
    ("th3_z", "l2"),
    ("body_com_z", "l3"),
    ("shank_com_z", "x1c"),
    ("thigh_com_z", "x2c"),
];

/// The imported text with the TOML's parameter names, its `[parameters]` lines in
/// the TOML's order (symbols are numbered in declaration order, so the normal
/// forms compare symbol for symbol), and the TOML's velocity basis.
fn as_the_toml_names_it(imported: &str, toml: &str) -> String {
    let mut text = imported.to_string();
    for (from, to) in RENAME {
        text = text.replace(&format!("\"{from}\""), &format!("\"{to}\""));
        text = text.replace(&format!("\n{from} = "), &format!("\n{to} = "));
    }
    let order: Vec<&str> = RENAME.iter().map(|(_, to)| *to).collect();
    let mut sorted: Vec<&str> = text
        .lines()
        .filter(|l| order.iter().any(|n| l.starts_with(&format!("{n} = "))))
        .collect();
    let toml_order: Vec<String> = toml
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| order.contains(n))
        .map(str::to_string)
        .collect();
    sorted.sort_by_key(|l| {
        toml_order
            .iter()
            .position(|n| l.starts_with(&format!("{n} = ")))
    });
    let params = sorted.join("\n");
    let start = text.find("[parameters]\n").unwrap() + "[parameters]\n".len();
    let end = start + text[start..].find("\n\n").unwrap();
    format!("{}{params}{}", &text[..start], &text[end..])
}

fn assert_same_normal_form(urdf_path: &str, toml_path: &str, same_values: bool) {
    let urdf = std::fs::read_to_string(root().join(urdf_path)).unwrap();
    let toml = std::fs::read_to_string(root().join(toml_path)).unwrap();
    let imported = import(urdf_path, &urdf, &biped_options());
    assert!(
        imported.contains("[chain]\nbase_angle = \"th0\""),
        "{urdf_path}: the biped is a chain on the base angle th0:\n{imported}"
    );
    let renamed = as_the_toml_names_it(&imported, &toml);
    let a = lagrangen::generate("imported.toml", renamed.as_bytes())
        .unwrap_or_else(|e| panic!("{e}\n{renamed}"))
        .dynamics;
    let b = lagrangen::generate(toml_path, toml.as_bytes())
        .unwrap()
        .dynamics;
    let names = |d: &lagrangen::internal::mechanics::Dynamics| -> Vec<String> {
        d.model
            .symbols
            .iter()
            .map(|(id, _)| d.model.symbols.name(id).to_string())
            .collect()
    };
    // The same symbols in the same order, so that equal polynomials mean equal
    // normal forms.
    let (na, nb) = (names(&a), names(&b));
    for n in &nb {
        assert!(na.contains(n), "{urdf_path}: the import lacks `{n}`");
    }
    assert_eq!(
        na.iter().filter(|n| nb.contains(n)).collect::<Vec<_>>(),
        nb.iter().collect::<Vec<_>>(),
        "{urdf_path}: symbols in the TOML's order"
    );
    assert_eq!(
        a.mass_matrix().unwrap(),
        b.mass_matrix().unwrap(),
        "{urdf_path}: M"
    );
    assert_eq!(a.input_matrix, b.input_matrix, "{urdf_path}: G");
    assert_eq!(
        a.model.velocity_basis, b.model.velocity_basis,
        "{urdf_path}: w"
    );
    assert_eq!(
        a.centrifugal().unwrap(),
        b.centrifugal().unwrap(),
        "{urdf_path}: H"
    );
    // And the imported values are the TOML's.
    let values = |d: &lagrangen::internal::mechanics::Dynamics| -> Vec<(String, f64)> {
        let mut v: Vec<(String, f64)> = d
            .model
            .parameters
            .iter()
            .map(|p| (p.name.clone(), p.value))
            .collect();
        v.sort_by(|x, y| x.0.cmp(&y.0));
        v
    };
    if same_values {
        assert_eq!(values(&a), values(&b), "{urdf_path}: parameter values");
    }
}

#[test]
fn the_biped_urdf_imports_to_the_normal_form_of_its_toml() {
    assert_same_normal_form(
        "tests/fixtures/wheeled_biped.urdf",
        "tests/fixtures/wheeled_biped.toml",
        true,
    );
}

/// What holds of `model/`: the URDF there is the TOML there (edit both together).
#[test]
fn the_biped_urdf_in_model_is_the_biped_toml_in_model() {
    // Values are the user's to edit in either file; the structure is what must match.
    assert_same_normal_form(
        "model/wheeled_biped.urdf",
        "model/wheeled_biped.toml",
        false,
    );
}

/// The biped written differently: the shank's frame turned by 0.4 rad about the
/// normal at th1 (so its offsets and inertial origin are turned back by −0.4),
/// the thigh's axis flipped to +y (its coordinate counts the other way), and the
/// body split into a torso and a head on a fixed joint, whose masses, centres of
/// mass and inertias combine to the body's. It must have the inverse dynamics of
/// the biped at every state, with th2 → −th2.
#[test]
fn the_same_robot_written_differently_has_the_same_dynamics() {
    let (c, s) = (0.4_f64.cos(), 0.4_f64.sin());
    // A vector (x, z) of the shank's frame expressed in the turned frame: R(−0.4)
    // in the model's (x, y) = URDF (x, z) plane, the rotation about −y.
    let turned = |x: f64, z: f64| (c * x + s * z, -s * x + c * z);
    let (kx, kz) = turned(0.0, 0.15);
    let (cx, cz) = turned(0.0, 0.07);
    // The body, m3 = 3.2 at l3 = 0.12 with I3 = 0.021: a torso of 2.4 at 0.10 and a
    // head of 0.8 at 0.18 (0.10·2.4 + 0.18·0.8 = 0.12·3.2), with I_torso + I_head +
    // 2.4·0.02² + 0.8·0.06² = 0.021.
    let i_head = 0.002;
    let i_torso = 0.021 - i_head - 2.4 * 0.02_f64.powi(2) - 0.8 * 0.06_f64.powi(2);
    let urdf = format!(
        r#"<?xml version="1.0"?>
<robot name="biped_rewritten">
  <link name="axle"/>
  <link name="base"/>
  <link name="shank">
    <inertial><origin xyz="{cx} 0 {cz}"/><mass value="0.35"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="0.0018" iyz="0" izz="1"/></inertial>
  </link>
  <link name="thigh">
    <inertial><origin xyz="0 0 0.065"/><mass value="0.45"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="0.0026" iyz="0" izz="1"/></inertial>
  </link>
  <link name="torso">
    <inertial><origin xyz="0 0 0.10"/><mass value="2.4"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="{i_torso}" iyz="0" izz="1"/></inertial>
  </link>
  <link name="head">
    <inertial><origin xyz="0 0 0.03"/><mass value="0.8"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="{i_head}" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="th0" type="revolute"><parent link="axle"/><child link="base"/><axis xyz="0 -1 0"/></joint>
  <joint name="th1" type="continuous"><parent link="base"/><child link="shank"/>
    <origin xyz="0 0 0" rpy="0 -0.4 0"/><axis xyz="0 -1 0"/></joint>
  <joint name="th2" type="revolute"><parent link="shank"/><child link="thigh"/>
    <origin xyz="{kx} 0 {kz}" rpy="0 0.4 0"/><axis xyz="0 1 0"/></joint>
  <joint name="th3" type="revolute"><parent link="thigh"/><child link="torso"/>
    <origin xyz="0 0 0.15"/><axis xyz="0 -1 0"/></joint>
  <joint name="neck" type="fixed"><parent link="torso"/><child link="head"/>
    <origin xyz="0 0 0.15"/></joint>
</robot>
"#
    );
    let imported = import("rewritten.urdf", &urdf, &biped_options());
    assert!(
        imported.contains("[[body]]") && imported.contains("explicit bodies"),
        "the rewritten robot needs explicit bodies:\n{imported}"
    );
    let toml = std::fs::read_to_string(root().join("tests/fixtures/wheeled_biped.toml")).unwrap();
    let (a, b) = (
        Subject::from_text("rewritten.toml", imported.clone()),
        Subject::from_text("wheeled_biped.toml", toml),
    );
    a.check_against_the_oracle();
    let tau = |subject: &Subject, s: &State| -> Vec<f64> {
        let g = &subject.generated;
        let k = &g.programs.coeffs.eval(|_, i| s.params[i])[0];
        g.programs
            .program("inverse_dynamics")
            .unwrap()
            .eval(|arg, i| {
                use lagrangen::Arg;
                match arg {
                    Arg::Coeff => k[i],
                    Arg::Q => s.q[i],
                    Arg::Qd => s.qd[i],
                    Arg::Qdd => s.qdd[i],
                    Arg::R => s.r[i],
                    Arg::Rd => s.rd[i],
                    Arg::A => s.a[i],
                    _ => unreachable!(),
                }
            })[0]
            .clone()
    };
    let flip = |v: &[f64]| vec![v[0], -v[1], v[2]];
    for (n, s) in b.states(5).into_iter().enumerate() {
        let rewritten = State {
            params: a.oracle.values(),
            q: flip(&s.q),
            qd: flip(&s.qd),
            qdd: flip(&s.qdd),
            ..s.clone()
        };
        let biped = State {
            params: b.oracle.values(),
            ..s
        };
        let (got, want) = (flip(&tau(&a, &rewritten)), tau(&b, &biped));
        for i in 0..3 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-9 * want[i].abs().max(1.0),
                "state {n}: tau[{i}] of the rewritten robot {} against the biped's {}",
                got[i],
                want[i]
            );
        }
    }
}

/// One hostile URDF per refusal, with the options it is imported with.
fn hostile() -> Vec<(&'static str, String, Options)> {
    let link = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#
        )
    };
    let robot = |body: &str| {
        format!(
            "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"base\"/>\n  {}\n  {}\n{body}\n</robot>\n",
            link("a"),
            link("b")
        )
    };
    let joint = |name: &str, kind: &str, parent: &str, child: &str, extra: &str| {
        format!(
            r#"  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#
        )
    };
    let ok_a = joint("j1", "revolute", "base", "a", r#"<axis xyz="0 -1 0"/>"#);
    let xz = Options::new(Plane::Xz);
    let mut tolerant = Options::new(Plane::Xz);
    tolerant.tolerance = 0.5;
    let mut prescribed_unknown = Options::new(Plane::Xz);
    prescribed_unknown.prescribed = vec!["j9".to_string()];
    let coupled = robot(&format!(
        "{ok_a}\n{}",
        joint("j2", "revolute", "a", "b", r#"<origin xyz="0 0 0.2"/><axis xyz="0 -1 0"/>"#)
    ))
    .replace(
        r#"<link name="b"><inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" "#,
        r#"<link name="b"><inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0.002" "#,
    );
    vec![
        (
            "an axis in the plane",
            robot(&format!(
                "{ok_a}\n{}",
                joint(
                    "j2",
                    "revolute",
                    "a",
                    "b",
                    r#"<origin xyz="0 0 0.2"/><axis xyz="1 0 0"/>"#
                )
            )),
            xz.clone(),
        ),
        (
            "an origin off the plane",
            robot(&format!(
                "{ok_a}\n{}",
                joint(
                    "j2",
                    "revolute",
                    "a",
                    "b",
                    r#"<origin xyz="0 0.05 0.2"/><axis xyz="0 -1 0"/>"#
                )
            )),
            xz.clone(),
        ),
        (
            "an origin turned out of the plane",
            robot(&format!(
                "{ok_a}\n{}",
                joint(
                    "j2",
                    "revolute",
                    "a",
                    "b",
                    r#"<origin xyz="0 0 0.2" rpy="0.3 0 0"/><axis xyz="0 -1 0"/>"#
                )
            )),
            xz.clone(),
        ),
        (
            "products of inertia coupling the plane to its normal",
            coupled.clone(),
            xz.clone(),
        ),
        (
            "a prismatic axis off the plane",
            robot(&format!(
                "{ok_a}\n{}",
                joint("j2", "prismatic", "a", "b", r#"<axis xyz="0 1 0"/>"#)
            )),
            xz.clone(),
        ),
        (
            "a floating joint",
            robot(&format!(
                "{ok_a}\n{}",
                joint("j2", "floating", "a", "b", "")
            )),
            xz.clone(),
        ),
        (
            "a planar joint",
            robot(&format!("{ok_a}\n{}", joint("j2", "planar", "a", "b", ""))),
            xz.clone(),
        ),
        (
            "a mimic joint",
            robot(&format!(
                "{ok_a}\n{}",
                joint(
                    "j2",
                    "revolute",
                    "a",
                    "b",
                    r#"<axis xyz="0 -1 0"/><mimic joint="j1"/>"#
                )
            )),
            xz.clone(),
        ),
        (
            "a closed loop",
            robot(&format!(
                "{ok_a}\n{}\n{}",
                joint("j2", "revolute", "a", "b", r#"<axis xyz="0 -1 0"/>"#),
                joint("j3", "revolute", "base", "b", r#"<axis xyz="0 -1 0"/>"#)
            )),
            xz.clone(),
        ),
        (
            "a mesh-only link",
            robot(&format!(
                "{ok_a}\n{}\n  <link name=\"shell\"><visual><geometry><mesh filename=\"shell.stl\"/></geometry></visual></link>\n{}",
                joint("j2", "revolute", "a", "b", r#"<axis xyz="0 -1 0"/>"#),
                joint("j3", "fixed", "b", "shell", "")
            )),
            xz.clone(),
        ),
        (
            "a joint naming an unknown link",
            robot(&format!(
                "{ok_a}\n{}",
                joint("j2", "revolute", "a", "bb", r#"<axis xyz="0 -1 0"/>"#)
            )),
            xz.clone(),
        ),
        ("two root links", robot(&ok_a), xz.clone()),
        (
            "an unknown joint type",
            robot(&format!("{ok_a}\n{}", joint("j2", "hinge", "a", "b", ""))),
            xz.clone(),
        ),
        (
            "a malformed number",
            robot(&format!(
                "{ok_a}\n{}",
                joint(
                    "j2",
                    "revolute",
                    "a",
                    "b",
                    r#"<origin xyz="0 0 zero"/><axis xyz="0 -1 0"/>"#
                )
            )),
            xz.clone(),
        ),
        (
            "malformed XML",
            "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n"
                .to_string(),
            xz.clone(),
        ),
        (
            "not a URDF",
            "<?xml version=\"1.0\"?>\n<sdf version=\"1.6\"/>\n".to_string(),
            xz.clone(),
        ),
        (
            "an unknown prescribed joint",
            robot(&format!(
                "{ok_a}\n{}",
                joint("j2", "revolute", "a", "b", r#"<axis xyz="0 -1 0"/>"#)
            )),
            prescribed_unknown,
        ),
        (
            "a massless last link (a coordinate that moves nothing)",
            format!(
                "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"base\"/>\n  {}\n  <link name=\"tip\"/>\n{ok_a}\n{}\n</robot>\n",
                link("a"),
                joint("j2", "revolute", "a", "tip", r#"<axis xyz="0 -1 0"/>"#)
            ),
            xz,
        ),
        (
            "(accepted with --tolerance 0.5) products of inertia",
            coupled,
            tolerant,
        ),
    ]
}

#[test]
fn hostile_urdfs_are_refused_at_their_text() {
    let mut report = String::new();
    for (what, text, options) in hostile() {
        let result = urdf_to_model("robot.urdf", &text, &options, "lagrangen import (test)");
        report.push_str(&format!("== {what}\n"));
        match result {
            Err(e) => {
                assert!(!what.starts_with("(accepted"), "{what}: refused:\n{e}");
                report.push_str(&e.to_string());
            }
            Ok(model) => {
                assert!(what.starts_with("(accepted"), "{what}: imported:\n{model}");
                report.push_str("imported\n");
            }
        }
        report.push('\n');
    }
    insta::assert_snapshot!("hostile_urdf_messages", report);
}

/// A tree (two legs on one hip) imports as explicit bodies and derives; a
/// prismatic joint slides along its axis; both agree with the oracle.
#[test]
fn trees_and_prismatic_joints_import_and_agree_with_the_oracle() {
    let link = |name: &str, z: f64| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0.01 0 {z}"/><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>"#
        )
    };
    let urdf = format!(
        r#"<?xml version="1.0"?>
<robot name="two_legs">
  <link name="world"/>
  {}
  {}
  {}
  {}
  <joint name="slide" type="prismatic"><parent link="world"/><child link="hip"/><axis xyz="1 0 0"/></joint>
  <joint name="left" type="revolute"><parent link="hip"/><child link="left_leg"/><origin xyz="0 0 -0.05"/><axis xyz="0 -1 0"/></joint>
  <joint name="right" type="revolute"><parent link="hip"/><child link="right_leg"/><origin xyz="0.02 0 -0.05" rpy="0 0.3 0"/><axis xyz="0 1 0"/></joint>
  <joint name="foot" type="revolute"><parent link="right_leg"/><child link="right_foot"/><origin xyz="0 0 -0.4"/><axis xyz="0 -1 0"/></joint>
</robot>
"#,
        link("hip", 0.0),
        link("left_leg", -0.2),
        link("right_leg", -0.2),
        link("right_foot", -0.05)
    );
    let imported = import("two_legs.urdf", &urdf, &Options::new(Plane::Xz));
    assert!(imported.contains("[[body]]"), "{imported}");
    assert!(
        imported.contains("generalized = [\"slide\", \"left\", \"right\", \"foot\"]"),
        "{imported}"
    );
    let s = Subject::from_text("two_legs.toml", imported);
    s.check_against_the_oracle();
    s.check_forward_dynamics();
}

/// No input panics the importer: the biped's URDF cut short, with bytes and
/// numbers changed, attributes dropped and elements repeated, 400 times (seeded),
/// gives a model or an error, never a panic.
#[test]
fn mutated_urdfs_give_a_model_or_an_error_never_a_panic() {
    let original =
        std::fs::read_to_string(root().join("tests/fixtures/wheeled_biped.urdf")).unwrap();
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n.max(1) as u64) as usize
    };
    let replacements = [
        "0",
        "-1",
        "nan",
        "1e309",
        "",
        "0 0",
        "0 1 0",
        "0 0 1",
        "\"",
        "<",
        ">",
        "&amp;",
        "revolute",
        "floating",
        "fixed",
        "prismatic",
        "base",
        "th1",
        "shank",
    ];
    let (mut imported, mut refused) = (0, 0);
    for _ in 0..400 {
        let mut text: Vec<u8> = original.clone().into_bytes();
        for _ in 0..1 + next(4) {
            let at = next(text.len());
            match next(5) {
                0 => text.truncate(at),
                1 => {
                    if at < text.len() {
                        text[at] = b"<>\"/= 0-.e"[next(10)];
                    }
                }
                2 => {
                    let r = replacements[next(replacements.len())];
                    // Replace a quoted attribute value after `at`.
                    let s = String::from_utf8_lossy(&text).into_owned();
                    let a = at.min(s.len());
                    let open = s.is_char_boundary(a).then(|| s[a..].find('"')).flatten();
                    if let Some(open) = open.map(|i| i + a)
                        && let Some(close) = s[open + 1..].find('"').map(|i| i + open + 1)
                    {
                        text = format!("{}{r}{}", &s[..open + 1], &s[close..]).into_bytes();
                    }
                }
                3 => {
                    let s = String::from_utf8_lossy(&text).into_owned();
                    let a = at.min(s.len());
                    let b = (a + next(200)).min(s.len());
                    if s.is_char_boundary(a) && s.is_char_boundary(b) {
                        text = format!("{}{}", &s[..b], &s[a..]).into_bytes();
                    }
                }
                _ => {
                    let s = String::from_utf8_lossy(&text).into_owned();
                    let a = at.min(s.len());
                    let b = (a + next(80)).min(s.len());
                    if s.is_char_boundary(a) && s.is_char_boundary(b) {
                        text = format!("{}{}", &s[..a], &s[b..]).into_bytes();
                    }
                }
            }
        }
        let text = String::from_utf8_lossy(&text).into_owned();
        for options in [biped_options(), Options::new(Plane::Yz)] {
            match std::panic::catch_unwind(|| {
                urdf_to_model("mutated.urdf", &text, &options, "lagrangen import (test)")
            }) {
                Ok(Ok(_)) => imported += 1,
                Ok(Err(e)) => {
                    assert!(!e.to_string().is_empty());
                    refused += 1;
                }
                Err(_) => panic!("the importer panicked on:\n{text}"),
            }
        }
    }
    eprintln!("{imported} imported, {refused} refused");
    // Both outcomes are exercised.
    assert!(
        imported > 0 && refused > 100,
        "{imported} imported, {refused} refused"
    );
}
