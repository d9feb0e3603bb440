//! `lagrangen`: derive a planar robot's equations of motion from a model file and
//! write them as a C header, a Rust module and Markdown, and draw the model as
//! SVG. A thin layer over [`lagrangen::generate`], the same call `cargo xtask
//! regenerate` makes.

use clap::{Parser, Subcommand};
use lagrangen::Generated;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Exit code for a model or data file with mistakes (the diagnostics are printed).
const MODEL_ERROR: u8 = 1;
/// Exit code for usage and I/O errors.
const IO_ERROR: u8 = 2;
/// `identify --strict` with warnings.
const WARNED: u8 = 3;

#[derive(Parser)]
#[command(
    name = "lagrangen",
    version,
    about = "Equations of motion of planar robots, from the Lagrangian to branch-free C and Rust",
    after_help = "Exit codes: 0 success, 1 the model or the data is wrong (diagnostics printed), 2 usage or I/O error, 3 identify --strict with warnings."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Derive a model and write the chosen outputs (all or none: on any error no file changes).
    #[command(
        after_help = "Example:\n  lagrangen generate model/wheeled_biped.toml --c out/wheeled_biped.h --rust out/wheeled_biped.rs --markdown out/wheeled_biped.md --svg out/wheeled_biped.svg"
    )]
    Generate {
        /// The model file (TOML).
        model: PathBuf,
        /// Write the Rust module here.
        #[arg(long, value_name = "OUT.rs")]
        rust: Option<PathBuf>,
        /// Write the C header here.
        #[arg(long, value_name = "OUT.h")]
        c: Option<PathBuf>,
        /// Write the derived equations as Markdown with LaTeX here.
        #[arg(long, value_name = "OUT.md")]
        markdown: Option<PathBuf>,
        /// Write a picture of the model at its `[picture] pose` here, as SVG (the
        /// Markdown, when written too, links it).
        #[arg(long, value_name = "OUT.svg")]
        svg: Option<PathBuf>,
        /// Emit only the single-precision (`_f32`) set in the C header.
        #[arg(long)]
        f32_only: bool,
        /// How the emitted code computes sin/cos: `libm` calls, or `inline` (branch-free
        /// polynomials, no library); overrides the model file's `[emit] trig`.
        #[arg(long, value_name = "libm|inline", value_parser = parse_trig)]
        trig: Option<lagrangen::TrigMode>,
    },
    /// Parse and derive a model, report the sizes of M, C and G, the operation counts and the
    /// time of each stage; write nothing.
    #[command(after_help = "Example:\n  lagrangen check model/wheeled_biped.toml")]
    Check {
        /// The model file (TOML).
        model: PathBuf,
    },
    /// Fit the model's base parameters to logged data by least squares: estimates, standard
    /// errors, the model file's values, the condition number and the residual.
    #[command(
        after_help = "The CSV's header names its columns after the model's symbols: q, q_dot, q_ddot per generalized\ncoordinate, r, r_dot per prescribed one, each entry of a, and tau_<q> per generalized coordinate\n(or one column per actuator, named after it). Other columns are ignored; # starts a comment.\nA log of angles and forces only (no _dot, _ddot columns) needs a time column t in seconds (or\n--rate): the angles and forces are low-passed alike, forwards and backwards, and differentiated.\n\nExample:\n  lagrangen identify model/wheeled_biped.toml log.csv\n  lagrangen identify model/acrobot.toml encoders.csv --field 0,9.81"
    )]
    Identify {
        /// The model file (TOML).
        model: PathBuf,
        /// The logged data (CSV).
        data: PathBuf,
        /// The sampling rate in Hz, for a log without a time column `t`.
        #[arg(long, value_name = "HZ")]
        rate: Option<f64>,
        /// The low-pass cut-off in Hz for a log without velocities (else chosen from the data).
        #[arg(long, value_name = "HZ")]
        cutoff: Option<f64>,
        /// Also write the result as JSON here (every base parameter with its expression,
        /// estimate, standard error and model value; the fit's quality; the warnings).
        #[arg(long, value_name = "OUT.json")]
        json: Option<PathBuf>,
        /// Also write the model file with the parameters the fit determines on their own
        /// set to their estimates, and the base parameters' estimates as a comment.
        #[arg(long, value_name = "OUT.toml")]
        write_model: Option<PathBuf>,
        /// Exit with code 3 when the fit has warnings (a poor fit, parameters the data do not
        /// excite, angles that look like degrees).
        #[arg(long)]
        strict: bool,
        /// Constant entries of `a`, in the model's order, for a log without them (`0,9.81`).
        #[arg(
            long,
            value_name = "A1,A2,...",
            value_delimiter = ',',
            allow_hyphen_values = true
        )]
        field: Option<Vec<f64>>,
    },
    /// Write a planar model file from a URDF: the joints' coordinates, every mass, centre of mass,
    /// inertia about the plane's normal and joint offset as named parameters with the URDF's
    /// values. The model is derived before it is written; nothing is written on any error.
    #[command(after_help = "Example:
  lagrangen import model/wheeled_biped.urdf --plane xz --prescribed th0 --field base --out biped.toml")]
    Import {
        /// The URDF file.
        urdf: PathBuf,
        /// The URDF plane the robot moves in: xz, yz or xy (x or y to the right, z or y up).
        #[arg(long, value_name = "xz|yz|xy", value_parser = lagrangen::import::Plane::parse)]
        plane: lagrangen::import::Plane,
        /// The link that is the model's base frame (default: the URDF's root link).
        #[arg(long, value_name = "LINK")]
        base: Option<String>,
        /// A joint whose motion is given: its coordinate becomes prescribed (repeatable).
        #[arg(long, value_name = "JOINT")]
        prescribed: Vec<String>,
        /// The field (a1, a2): `gravity` (a = (0, g)), `base` (the base's acceleration minus
        /// gravity, as in the biped) or `none`; default gravity, none for the xy plane.
        #[arg(long, value_name = "gravity|base|none", value_parser = lagrangen::import::Field::parse)]
        field: Option<lagrangen::import::Field>,
        /// Largest product of inertia between the plane and its normal that is dropped,
        /// relative to the largest diagonal entry of the link's inertia.
        #[arg(long, value_name = "RATIO", default_value_t = 1e-6)]
        tolerance: f64,
        /// Write the model file here (default: standard output).
        #[arg(long, value_name = "MODEL.toml")]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { model } => check(&model),
        Command::Identify {
            model,
            data,
            rate,
            cutoff,
            field,
            strict,
            json,
            write_model,
        } => identify(
            &model,
            &data,
            &lagrangen::identify::logs::Options {
                rate,
                cutoff,
                field,
            },
            strict,
            json.as_deref(),
            write_model.as_deref(),
        ),
        Command::Import {
            urdf,
            plane,
            base,
            prescribed,
            field,
            tolerance,
            out,
        } => {
            let mut options = lagrangen::import::Options::new(plane);
            options.base = base;
            options.prescribed = prescribed;
            options.field = field.unwrap_or(options.field);
            options.tolerance = tolerance;
            import(&urdf, &options, out)
        }
        Command::Generate {
            model,
            rust,
            c,
            markdown,
            svg,
            f32_only,
            trig,
        } => generate(
            &model,
            Outputs {
                rust,
                c,
                markdown,
                svg,
            },
            f32_only,
            trig,
        ),
    }
}

/// Reads and derives a model, printing diagnostics on failure.
fn load(model: &Path, options: lagrangen::EmitOptions) -> Result<Generated, ExitCode> {
    let shown = model.display().to_string();
    let bytes = lagrangen::read_model_file(model).map_err(|e| {
        eprintln!("error: cannot read `{shown}`: {e}");
        ExitCode::from(IO_ERROR)
    })?;
    lagrangen::generate_with(&shown, &bytes, options).map_err(|e| {
        eprint!("{e}");
        ExitCode::from(MODEL_ERROR)
    })
}

/// Writes the report to stdout. A reader that went away (`lagrangen check m.toml |
/// head -1`) is no error; any other failure to write is an I/O error.
fn print(report: &str) -> ExitCode {
    match std::io::stdout().lock().write_all(report.as_bytes()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot write to standard output: {e}");
            ExitCode::from(IO_ERROR)
        }
    }
}

fn check(model: &Path) -> ExitCode {
    let start = Instant::now();
    let g = match load(model, lagrangen::EmitOptions::default()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let d = &g.dynamics;
    let m = &d.model;
    let (nq, na, nw) = (
        m.independent().len(),
        m.inputs.len(),
        m.velocity_basis.len(),
    );
    let mut r = String::new();
    writeln!(r, "{}: model `{}`, {}", model.display(), m.name, m.title).unwrap();
    writeln!(
        r,
        "  {nq} generalized and {} prescribed coordinates, {na} field components (a), {}, {} parameters, {} bodies, {} lumped coefficients",
        m.prescribed.len(),
        match m.actuators.len() {
            0 => "no actuators (B = I, u = tau)".to_string(),
            1 => "1 actuator (u)".to_string(),
            n => format!("{n} actuators (u)"),
        },
        m.parameters.len(),
        m.bodies.len(),
        g.programs.coefficients.len()
    )
    .unwrap();
    if m.loops.is_empty() {
        writeln!(
            r,
            "  M {nq}×{nq}, C {nq} (= H·w², H {nq}×{nw}), G {nq}×{na} (joints × field components), B {nq}×{}",
            d.nu()
        )
        .unwrap();
    } else {
        let names = |ids: &[lagrangen::SymId]| {
            ids.iter()
                .map(|&q| m.symbols.name(q))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            r,
            "  {} loop{} ({}) fix {} dependent coordinates ({}); M {nq}×{nq}, C {nq}, G {nq}×{na}, B {nq}×{}, reduced from the open tree's {n}×{n} by S = d(q, qdep)/dq",
            m.loops.len(),
            if m.loops.len() == 1 { "" } else { "s" },
            m.loops.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", "),
            m.dependent,
            names(m.dependent_coordinates()),
            d.nu(),
            n = m.generalized.len(),
        )
        .unwrap();
    }
    if !m.legs.is_empty() {
        writeln!(
            r,
            "  legs: {}",
            m.legs
                .iter()
                .map(|l| format!(
                    "{} ({} to {})",
                    l.name, g.programs.points[l.from], g.programs.points[l.to]
                ))
                .collect::<Vec<_>>()
                .join(", ")
        )
        .unwrap();
    }
    if let Some(why) = d.basis_choice.explanation(m, &|x| x.to_string()) {
        writeln!(r, "  {why}").unwrap();
    }
    writeln!(r, "  operations per call:").unwrap();
    for (name, count) in g.operation_counts() {
        writeln!(r, "    {name:<18} {count}").unwrap();
    }
    for f in &g.programs.functions {
        if let Some(note) = &f.note {
            writeln!(r, "  {}: {note}", f.spec.name).unwrap();
        }
    }
    writeln!(
        r,
        "  stages: {}; total {:.2} ms",
        lagrangen::format_timings(&g.timings),
        start.elapsed().as_secs_f64() * 1e3
    )
    .unwrap();
    print(&r)
}

/// The files `lagrangen generate` is asked to write.
struct Outputs {
    rust: Option<PathBuf>,
    c: Option<PathBuf>,
    markdown: Option<PathBuf>,
    svg: Option<PathBuf>,
}

fn generate(
    model: &Path,
    outputs: Outputs,
    f32_only: bool,
    trig: Option<lagrangen::TrigMode>,
) -> ExitCode {
    let Outputs {
        rust,
        c,
        markdown,
        svg,
    } = outputs;
    if rust.is_none() && c.is_none() && markdown.is_none() && svg.is_none() {
        eprintln!(
            "error: nothing to write: pass --rust OUT.rs, --c OUT.h, --markdown OUT.md and/or --svg OUT.svg"
        );
        return ExitCode::from(IO_ERROR);
    }
    let start = Instant::now();
    let options = lagrangen::EmitOptions {
        trig,
        float_only: f32_only,
        ..lagrangen::EmitOptions::default()
    };
    let g = match load(model, options) {
        Ok(g) => g,
        Err(code) => return code,
    };
    // Render everything before writing anything.
    let mut files = Vec::new();
    if let Some(p) = rust {
        files.push((p, g.rust_module()));
    }
    if let Some(p) = c {
        files.push((p, g.c_header()));
    }
    if let Some(p) = markdown {
        let link = svg.as_deref().map(|s| relative_link(&p, s));
        files.push((p, g.markdown_with_picture(link.as_deref())));
    }
    if let Some(p) = svg {
        files.push((p, g.svg()));
    }
    match lagrangen::write_all(&files) {
        Ok(written) => {
            let mut r = String::new();
            for (p, _) in &files {
                let what = if written.contains(p) {
                    "wrote"
                } else {
                    "unchanged"
                };
                writeln!(r, "{what} {}", p.display()).unwrap();
            }
            eprintln!(
                "{}: done in {:.2} ms",
                model.display(),
                start.elapsed().as_secs_f64() * 1e3
            );
            print(&r)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(IO_ERROR)
        }
    }
}

/// The path of `target` relative to the folder of `from`, with `/` separators, for
/// a Markdown link: both are made absolute against the current folder and `.` and
/// `..` are resolved without touching the file system.
fn relative_link(from: &Path, target: &Path) -> String {
    use std::path::Component;
    let absolute = |p: &Path| -> Vec<String> {
        let full = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let mut parts: Vec<String> = Vec::new();
        for c in full.components() {
            match c {
                Component::ParentDir => {
                    parts.pop();
                }
                Component::CurDir => {}
                other => parts.push(other.as_os_str().to_string_lossy().into_owned()),
            }
        }
        parts
    };
    let (mut dir, to) = (absolute(from), absolute(target));
    dir.pop(); // the Markdown file's own name
    let common = dir.iter().zip(&to).take_while(|(a, b)| a == b).count();
    let mut link: Vec<String> = vec!["..".to_string(); dir.len() - common];
    link.extend(to[common..].iter().cloned());
    link.join("/")
}

fn identify(
    model: &Path,
    data: &Path,
    options: &lagrangen::identify::logs::Options,
    strict: bool,
    json: Option<&Path>,
    write_model: Option<&Path>,
) -> ExitCode {
    let g = match load(model, lagrangen::EmitOptions::default()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let shown = data.display().to_string();
    let bytes = match std::fs::read(data) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: cannot read `{shown}`: {e}");
            return ExitCode::from(IO_ERROR);
        }
    };
    match lagrangen::identify::from_csv_with(&g, &shown, &bytes, options) {
        Ok(fit) => {
            if let Some(note) = fit.ignored_note() {
                eprintln!("note: {note}");
            }
            for w in &fit.warnings {
                eprintln!("warning: {w}");
            }
            let mut files = Vec::new();
            if let Some(path) = json {
                files.push((path.to_path_buf(), fit.to_json()));
            }
            if let Some(path) = write_model {
                let text =
                    String::from_utf8_lossy(&lagrangen::read_model_file(model).unwrap_or_default())
                        .into_owned();
                let names: Vec<&str> = g
                    .dynamics
                    .model
                    .parameters
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect();
                files.push((path.to_path_buf(), fit.write_model(&text, &names)));
            }
            // Staged and renamed: a failure leaves no half-written file.
            if let Err(e) = lagrangen::write_all(&files) {
                eprintln!("error: {e}");
                return ExitCode::from(IO_ERROR);
            }
            let code = print(&fit.to_string());
            if strict && !fit.warnings.is_empty() {
                eprintln!("error: --strict: {} warning(s)", fit.warnings.len());
                return ExitCode::from(WARNED);
            }
            code
        }
        Err(e) => {
            eprint!("{e}");
            ExitCode::from(MODEL_ERROR)
        }
    }
}

fn parse_trig(s: &str) -> Result<lagrangen::TrigMode, String> {
    lagrangen::TrigMode::parse(s)
        .ok_or_else(|| format!("`{s}` is not a trig mode: use `libm` or `inline`"))
}

/// `lagrangen import`: the model file's text from the library call, then written
/// atomically (or printed).
fn import(urdf: &Path, options: &lagrangen::import::Options, out: Option<PathBuf>) -> ExitCode {
    let shown = urdf.display().to_string();
    let bytes = match lagrangen::read_model_file(urdf) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: cannot read `{shown}`: {e}");
            return ExitCode::from(IO_ERROR);
        }
    };
    let Ok(text) = String::from_utf8(bytes) else {
        eprintln!("error: `{shown}` is not UTF-8 text");
        return ExitCode::from(IO_ERROR);
    };
    // The command as the header comment quotes it, so the file says how to redo it.
    let mut command = format!("lagrangen import {shown} --plane {}", options.plane.name());
    if let Some(b) = &options.base {
        command.push_str(&format!(" --base {b}"));
    }
    for p in &options.prescribed {
        command.push_str(&format!(" --prescribed {p}"));
    }
    command.push_str(&format!(" --field {}", options.field.name()));
    if options.tolerance != lagrangen::import::Options::new(options.plane).tolerance {
        command.push_str(&format!(" --tolerance {}", options.tolerance));
    }
    let model = match lagrangen::import::urdf_to_model(&shown, &text, options, &command) {
        Ok(m) => m,
        Err(e) => {
            eprint!("{e}");
            return ExitCode::from(MODEL_ERROR);
        }
    };
    match out {
        None => print(&model),
        Some(p) => match lagrangen::write_all(&[(p.clone(), model)]) {
            Ok(_) => {
                eprintln!("wrote {}", p.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(IO_ERROR)
            }
        },
    }
}
