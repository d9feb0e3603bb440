//! The columns a robot's log leaves out, made from the ones it has: with a time
//! column `t` (or a rate), the angles are filtered by a zero-phase low-pass and
//! the missing velocities and accelerations are the filtered angles' central
//! differences ([`super::signal`]); the solve then filters every column of the
//! regressor and the forces by the same low-pass (parallel filtering: the
//! regression stays exact, and the noise the differences amplify is averaged
//! out of both sides alike) and cuts off the ends where the filters have not
//! settled. Entries of `a` the log does not have may be given as constants.
//! Columns the log has are used as they are.

pub use super::data::Derived;
use super::data::{Data, DataError, DataErrorKind, Forces, Layout};
use super::signal::{self, LowPass};
use crate::front::diag::SourceFile;
use std::ops::Range;

pub use super::data::TIME;

/// Time steps further than this fraction from the log's median step are irregular.
pub const JITTER: f64 = 0.01;

/// How to make the columns a log leaves out.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// The sampling rate in Hz, when the log has no time column.
    pub rate: Option<f64>,
    /// The low-pass cut-off in Hz (else chosen from the data).
    pub cutoff: Option<f64>,
    /// Constant values of `a`, in the model's order, for the entries the log lacks.
    pub field: Option<Vec<f64>>,
}

fn error(
    kind: DataErrorKind,
    message: String,
    source: &SourceFile,
    span: Range<usize>,
) -> DataError {
    DataError::at(kind, message, source, span)
}

/// Makes the columns `data` leaves out, as `options` say, and records how.
pub fn complete(data: &mut Data, options: &Options) -> Result<(), DataError> {
    if data.given.iter().all(|&g| g) {
        return Ok(());
    }
    let derived = fill(
        &data.layout,
        data.forces,
        &data.given,
        data.times.as_deref(),
        options,
        &mut data.values,
        &data.spans,
        &data.source,
    )?;
    data.derived = Some(derived);
    Ok(())
}

/// Fills the columns not `given` of `values` (rows of `given.len()`, one per
/// span of `spans`); `time` is the time column's values, when the log has one.
/// The rows the filters leave unsettled are cut off by the solve.
#[allow(clippy::too_many_arguments)]
fn fill(
    layout: &Layout,
    forces: Forces,
    given: &[bool],
    time: Option<&[f64]>,
    options: &Options,
    values: &mut [f64],
    spans: &[Range<usize>],
    source: &SourceFile,
) -> Result<Derived, DataError> {
    let width = given.len();
    let n = spans.len();
    let column =
        |values: &[f64], j: usize| -> Vec<f64> { (0..n).map(|i| values[i * width + j]).collect() };
    let names = layout.header(forces);
    let mut derived = Derived {
        differentiated: Vec::new(),
        constants: Vec::new(),
        rate: 0.0,
        cutoff: None,
        trimmed: 0,
    };
    // The field's constants.
    for j in (0..width).filter(|&j| !given[j] && layout.is_field(j)) {
        let field = options.field.as_deref().unwrap_or_default();
        let entry = j - (3 * layout.nq + 2 * layout.nr);
        let Some(&v) = field.get(entry) else {
            let message = format!(
                "--field gives {} value{} but the model's a has {} entries ({}), in that order",
                field.len(),
                if field.len() == 1 { "" } else { "s" },
                layout.na,
                super::data::list(
                    &names
                        [3 * layout.nq + 2 * layout.nr..3 * layout.nq + 2 * layout.nr + layout.na]
                )
            );
            let mut e = error(DataErrorKind::Options, message, source, 0..0);
            e.diagnostic.location = None;
            return Err(e);
        };
        for i in 0..n {
            values[i * width + j] = v;
        }
        derived.constants.push((names[j].clone(), v));
    }
    let rates: Vec<usize> = (0..width)
        .filter(|&j| !given[j] && layout.is_rate(j))
        .collect();
    if rates.is_empty() {
        return Ok(derived);
    }
    let rate = match (time, options.rate) {
        (Some(t), _) => rate_of(t, spans, source)?,
        (None, Some(r)) if r.is_finite() && r > 0.0 => r,
        _ => {
            let mut e = error(
                DataErrorKind::Options,
                "--rate must be a positive number of Hz".into(),
                source,
                0..0,
            );
            e.diagnostic.location = None;
            return Err(e);
        }
    };
    derived.rate = rate;
    let (nq, nr) = (layout.nq, layout.nr);
    // The angles: q, then r (their columns in the row).
    let angles: Vec<usize> = (0..nq).chain(3 * nq..3 * nq + nr).collect();
    let cutoff = match options.cutoff {
        Some(c) => (c, false),
        None => {
            let cols: Vec<Vec<f64>> = angles.iter().map(|&j| column(values, j)).collect();
            (signal::default_cutoff(&cols, rate), true)
        }
    };
    // The angles at twice the cut-off before they are differentiated (so the
    // motion's own band is not bent), the regressor and the forces at the
    // cut-off in the solve (where the differences' noise is averaged out).
    let (Some(filter), Some(parallel)) = (
        LowPass::butterworth(signal::DIFFERENTIATE * cutoff.0, rate),
        LowPass::butterworth(cutoff.0, rate),
    ) else {
        let mut e = error(
            DataErrorKind::Options,
            format!(
                "the cut-off {} Hz must lie between 0 and a quarter of the rate, {} Hz (the angles are filtered at twice it)",
                cutoff.0,
                rate / 4.0
            ),
            source,
            0..0,
        );
        e.diagnostic.location = None;
        return Err(e);
    };
    derived.cutoff = Some(cutoff);
    let trim = filter.settling() + parallel.settling();
    if n <= 2 * trim + 2 {
        let message = format!(
            "{n} rows are too few to filter at {:.3} Hz: the filters need {trim} rows to settle at each end ({:.3} s at {rate} Hz); log longer, or raise --cutoff",
            cutoff.0,
            trim as f64 / rate
        );
        let span = spans.last().map_or(0..0, |s| s.start..s.start);
        return Err(error(DataErrorKind::Options, message, source, span));
    }
    let h = 1.0 / rate;
    for (k, &j) in angles.iter().enumerate() {
        let filtered = filter.zero_phase(&column(values, j));
        let (d1, d2) = signal::derivatives(&filtered, h);
        // q_dot, q_ddot of q[k]; r_dot of r[k - nq].
        let targets: Vec<(usize, &Vec<f64>)> = if k < nq {
            vec![(nq + k, &d1), (2 * nq + k, &d2)]
        } else {
            vec![(3 * nq + nr + (k - nq), &d1)]
        };
        for (col, d) in targets {
            if !given[col] {
                for i in 0..n {
                    values[i * width + col] = d[i];
                }
                derived.differentiated.push(names[col].clone());
            }
        }
        for i in 0..n {
            values[i * width + j] = filtered[i];
        }
    }
    // The forces are filtered with the regressor, by the same filter, in the
    // solve (`super::solve`: `F[tau] = F[Y] beta` holds exactly, as the
    // regression is linear in beta, however Y depends on the state); the rows
    // where either filter has not settled are cut off there.
    derived.trimmed = trim;
    derived
        .differentiated
        .sort_by_key(|c| names.iter().position(|n| n == c));
    Ok(derived)
}

/// The rate of a time column: its median step, every step within [`JITTER`]
/// of it (the row of the first that is not is the error's place).
fn rate_of(t: &[f64], spans: &[Range<usize>], source: &SourceFile) -> Result<f64, DataError> {
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let Some(&median) = sorted.get(sorted.len() / 2) else {
        return Err(error(
            DataErrorKind::Options,
            "one row has no time step".into(),
            source,
            0..0,
        ));
    };
    if median <= 0.0 {
        let span = spans.first().cloned().unwrap_or(0..0);
        return Err(error(
            DataErrorKind::IrregularTime,
            format!("the time column `{TIME}` does not increase (its median step is {median} s)"),
            source,
            span,
        ));
    }
    for (i, step) in steps.drain(..).enumerate() {
        if (step - median).abs() > JITTER * median {
            return Err(error(
                DataErrorKind::IrregularTime,
                format!(
                    "the time step before this row is {step} s, the log's is {median} s: lagrangen differentiates at a fixed rate, so resample the log to one (steps may differ by {} %)",
                    JITTER * 100.0
                ),
                source,
                spans[i + 1].clone(),
            ));
        }
    }
    // Over the whole log: the printed time stamps' rounding averages out.
    Ok((t.len() - 1) as f64 / (t[t.len() - 1] - t[0]))
}
