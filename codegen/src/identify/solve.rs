//! The least-squares fit of the base parameters: `tau = Y_b(q, q̇, q̈, r, ṙ, a) β`
//! stacked over every row of the data, solved through an SVD.
//!
//! The stacked `Y_b` is reduced to a square `R` by Householder QR a block of rows at
//! a time (so a long log never needs its whole `Y_b` in memory), with `tau` as one
//! more column, so that `Qᵀ tau` comes with it. Its columns differ in size by orders
//! of magnitude (an inertia against a mass times a length, times `q̈` or `a`), so
//! the SVD is taken of `R` with its columns scaled to unit norm, and the condition
//! number reported is that of the scaled matrix (the unscaled one is reported
//! beside it). Singular values below `s_max · max(N, NB) · ε` count as zero: the
//! base parameters with a part in their singular vectors are not excited by the
//! data (a joint that never moved), which is a warning, not a panic, and those
//! parameters get no estimate.
//!
//! The noise is taken to be the same on every equation of one coordinate, but not
//! the same for every coordinate: a log that carries the actuator inputs has noise
//! on `B u` only, so a coordinate without an actuator has none, and sensors differ.
//! The estimate is the plain least-squares one; its covariance is
//! `(Y_bᵀ Y_b)⁻¹ (Σ_q σ_q² Y_qᵀ Y_q) (Y_bᵀ Y_b)⁻¹` over the coordinates `q` (`Y_q`
//! their rows of the stack), with `σ_q² = RSS_q / (rows − h_q)` and `h_q` the
//! leverage of the coordinate's equations. When every `σ_q` is the same `σ` this is
//! `σ² (Y_bᵀ Y_b)⁻¹` with `σ² = RSS / (N − rank)`, the textbook formula. With the
//! acrobot's noise on its one actuator, the textbook formula understated the errors
//! by a factor of 1.44 over repeated simulated logs; this one is within 5 % for it
//! and for the biped (`tests/identify.rs` checks 20 %). Everything goes through the
//! SVD and the rows of its `U`, never the normal equations.

use super::data::{Data, DataError, DataErrorKind, Forces};
use super::formula::{BaseFormula, base_formulas};
use crate::pipeline::Generated;
use crate::program::Arg;
use nalgebra::{DMatrix, QR, SVD};

/// The SVD's iteration limit (it converges in a few dozen sweeps; the limit turns a
/// pathological input into an error instead of a hang).
const SVD_ITERATIONS: usize = 100_000;

/// Equations per QR block.
const BLOCK_EQUATIONS: usize = 512;

/// A base parameter's row of the result.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseParameter {
    /// Its index in `β` (the output of `base_parameters`).
    pub index: usize,
    /// What it is, in `k` and in the model's parameters.
    pub formula: BaseFormula,
    /// The least-squares estimate; `None` when the data do not excite it.
    pub estimate: Option<f64>,
    /// Its standard error, from the covariance of the estimate with each
    /// coordinate's own noise (`σ √((Y_bᵀ Y_b)⁻¹)_bb` when they are all the same);
    /// `None` when not excited.
    pub standard_error: Option<f64>,
    /// Its value at the model file's parameters, for comparison.
    pub model_value: f64,
}

/// The result of identifying a model's base parameters from data.
#[derive(Clone, Debug)]
pub struct Identification {
    /// The model's name.
    pub model: String,
    /// The data file, as named.
    pub data: String,
    /// Where the forces came from, and their columns.
    pub forces: Forces,
    /// The force columns read.
    pub force_columns: Vec<String>,
    /// The header's columns that were not used.
    pub ignored: Vec<String>,
    /// Data rows.
    pub rows: usize,
    /// Equations: rows × generalized coordinates.
    pub equations: usize,
    /// The number of lumped coefficients `k` (of which the base parameters are combinations).
    pub lumped: usize,
    /// One per base parameter, in order.
    pub parameters: Vec<BaseParameter>,
    /// The numerical rank of the stacked `Y_b` (the number of base parameters when
    /// the data excite them all).
    pub rank: usize,
    /// The condition number of the stacked `Y_b` with its columns scaled to unit
    /// norm (infinite when a column is zero).
    pub condition: f64,
    /// The condition number over the columns that are not zero in every row
    /// (the same as [`Identification::condition`] when none is).
    pub condition_excited: f64,
    /// The condition number of the stacked `Y_b` as it is.
    pub condition_unscaled: f64,
    /// The noise's estimated standard deviation over all equations, `√(RSS / (N − rank))`.
    pub sigma: f64,
    /// Each generalized coordinate's noise, `(tau_<q>, σ_q)` with `σ_q² = RSS_q /
    /// (rows − h_q)`, `h_q` the leverage of its equations (the `h_q` sum to the rank).
    pub noise: Vec<(String, f64)>,
    /// The residual's RMS for each generalized coordinate: `(tau_<q>, rms)`.
    pub residual_rms: Vec<(String, f64)>,
    /// The residual's RMS over the torque's, per channel that has torque: above
    /// [`POOR_FIT`], a warning.
    pub relative_residual: Vec<(String, f64)>,
    /// What the user should know: base parameters the data do not excite.
    pub warnings: Vec<String>,
    /// How the columns the log left out were made, if it left any out.
    pub derived: Option<super::logs::Derived>,
}

/// A fit leaving more than this share of a channel's torque RMS unexplained is
/// warned about.
pub const POOR_FIT: f64 = 0.2;

/// `(Y_b, tau)` of one row: `Y_b` row-major `NQ × NB`.
type RowEquations = (Vec<f64>, Vec<f64>);

/// Fits the base parameters to the data.
pub fn solve(g: &Generated, data: &Data) -> Result<Identification, DataError> {
    let m = &g.dynamics.model;
    let l = &data.layout;
    let (nq, nr) = (l.nq, l.nr);
    let nb = g.programs.base.len();
    let formulas = base_formulas(g);
    let program = |name: &str| {
        g.programs
            .program(name)
            .unwrap_or_else(|| panic!("every model has a `{name}` program"))
    };
    let (yb_program, actuation, beta_program) = (
        program("base_regressor"),
        program("actuation"),
        program("base_parameters"),
    );
    let params = m.parameter_values();
    let k_model = g.programs.coeffs.eval(|_, i| params[i]).swap_remove(0);
    let beta_model = beta_program.eval(|_, i| k_model[i]).swap_remove(0);
    let nu = g.dynamics.nu();
    let equations_of = |i: usize| -> RowEquations {
        let row = data.row(i);
        let forces = &row[l.state.len()..];
        let input = |arg: Arg, j: usize| match arg {
            Arg::Q => row[j],
            Arg::Qd => row[nq + j],
            Arg::Qdd => row[2 * nq + j],
            Arg::R => row[3 * nq + j],
            Arg::Rd => row[3 * nq + nr + j],
            Arg::A => row[3 * nq + 2 * nr + j],
            Arg::Coeff => k_model[j],
            Arg::Param => params[j],
            Arg::U => forces[j],
            Arg::Solved => unreachable!("never an argument"),
        };
        let yb = yb_program.eval(input).swap_remove(0);
        let tau = match data.forces {
            Forces::Tau => forces.to_vec(),
            Forces::Actuators => {
                let b = actuation.eval(input).swap_remove(0);
                (0..nq)
                    .map(|q| (0..nu).map(|u| b[q * nu + u] * forces[u]).sum())
                    .collect()
            }
        };
        (yb, tau)
    };
    // A log whose rates were derived: every column of Y_b and tau through the
    // same zero-phase low-pass, the unsettled ends cut off (`super::logs`).
    let parallel = data.derived.as_ref().and_then(|d| {
        let (cutoff, _) = d.cutoff?;
        Some((
            super::signal::LowPass::butterworth(cutoff, d.rate)?,
            d.trimmed,
        ))
    });
    let (first, table): (usize, Option<Vec<RowEquations>>) = match &parallel {
        None => (0, None),
        Some((filter, trim)) => {
            let all: Vec<RowEquations> = (0..data.rows()).map(equations_of).collect();
            let n = all.len();
            let mut out: Vec<RowEquations> = all[*trim..n - trim].to_vec();
            for j in 0..nq * nb {
                let series: Vec<f64> = all.iter().map(|(y, _)| y[j]).collect();
                let filtered = filter.zero_phase(&series);
                for (e, v) in out.iter_mut().zip(&filtered[*trim..n - trim]) {
                    e.0[j] = *v;
                }
            }
            for q in 0..nq {
                let series: Vec<f64> = all.iter().map(|(_, t)| t[q]).collect();
                let filtered = filter.zero_phase(&series);
                for (e, v) in out.iter_mut().zip(&filtered[*trim..n - trim]) {
                    e.1[q] = *v;
                }
            }
            (*trim, Some(out))
        }
    };
    let equations_of = |i: usize| -> RowEquations {
        match &table {
            Some(t) => t[i].clone(),
            None => equations_of(i),
        }
    };
    let span_of = |i: usize| data.span(first + i);
    let rows = table.as_ref().map_or(data.rows(), Vec::len);
    let n_eq = rows * nq;

    // Pass 1: every value finite, and each column's largest magnitude (the
    // pre-scaling that keeps the QR's sums of squares from overflowing).
    let mut col_max = vec![0.0f64; nb];
    let mut tau_max = 0.0f64;
    for i in 0..rows {
        let (yb, tau) = equations_of(i);
        if yb.iter().chain(&tau).any(|x| !x.is_finite()) {
            return Err(DataError::at(
                DataErrorKind::Overflow,
                "the values of this row overflow the regressor or the forces (a product is not finite)".to_string(),
                &data.source,
                span_of(i).start..span_of(i).start,
            ));
        }
        for (j, c) in col_max.iter_mut().enumerate() {
            for q in 0..nq {
                *c = c.max(yb[q * nb + j].abs());
            }
        }
        tau_max = tau.iter().fold(tau_max, |a, x| a.max(x.abs()));
    }
    let pre: Vec<f64> = col_max
        .iter()
        .map(|&c| if c > 0.0 { c } else { 1.0 })
        .collect();
    let tau_pre = if tau_max > 0.0 { tau_max } else { 1.0 };

    // Pass 2: QR of [Y_b / pre | tau / tau_pre], a block at a time.
    let block = (BLOCK_EQUATIONS / nq).max(1);
    let mut r = DMatrix::<f64>::zeros(0, nb + 1);
    for start in (0..rows).step_by(block) {
        let end = (start + block).min(rows);
        let top = r.nrows();
        let mut a = DMatrix::<f64>::zeros(top + (end - start) * nq, nb + 1);
        a.view_mut((0, 0), (top, nb + 1)).copy_from(&r);
        for i in start..end {
            let (yb, tau) = equations_of(i);
            for q in 0..nq {
                let e = top + (i - start) * nq + q;
                for j in 0..nb {
                    a[(e, j)] = yb[q * nb + j] / pre[j];
                }
                a[(e, nb)] = tau[q] / tau_pre;
            }
        }
        r = QR::new(a).r();
    }
    let solve_error = || {
        DataError::at(
            DataErrorKind::Solve,
            "the least-squares solve did not converge".to_string(),
            &data.source,
            span_of(rows - 1).start..span_of(rows - 1).start,
        )
    };
    if r.nrows() < nb + 1 {
        // Not reached: there are more equations than base parameters.
        return Err(solve_error());
    }
    let rb = r.view((0, 0), (nb, nb)).into_owned();
    let z = r.view((0, nb), (nb, 1)).into_owned();
    // Scale the columns to unit norm.
    let norms: Vec<f64> = (0..nb)
        .map(|j| {
            let n = rb.column(j).norm();
            if n > 0.0 { n } else { 1.0 }
        })
        .collect();
    let mut scaled = rb.clone();
    for (j, &n) in norms.iter().enumerate() {
        scaled.column_mut(j).unscale_mut(n);
    }
    let scaled_copy = scaled.clone();
    let svd =
        SVD::try_new(scaled, true, true, f64::EPSILON, SVD_ITERATIONS).ok_or_else(solve_error)?;
    let (u, v_t) = match (&svd.u, &svd.v_t) {
        (Some(u), Some(v_t)) => (u, v_t),
        _ => return Err(solve_error()),
    };
    let s = &svd.singular_values;
    let s_max = s.iter().copied().fold(0.0, f64::max);
    let s_min = s.iter().copied().fold(f64::INFINITY, f64::min);
    let tol = s_max * (n_eq.max(nb) as f64) * f64::EPSILON;
    let kept: Vec<usize> = (0..nb).filter(|&i| s[i] > tol && s[i] > 0.0).collect();
    let rank = kept.len();
    let condition = if s_min > 0.0 {
        s_max / s_min
    } else {
        f64::INFINITY
    };
    // Columns zero in every row (what they multiply is constant zero in this
    // log: an entry of a held at 0) are not excited by this data whatever the
    // motion; the condition number that matters is that of the others.
    let zero_columns: Vec<usize> = (0..nb).filter(|&j| col_max[j] == 0.0).collect();
    let condition_excited = if zero_columns.is_empty() || zero_columns.len() == nb {
        condition
    } else {
        let others: Vec<usize> = (0..nb).filter(|j| !zero_columns.contains(j)).collect();
        let sub = scaled_copy.select_columns(others.iter());
        SVD::try_new(sub, false, false, f64::EPSILON, SVD_ITERATIONS).map_or(f64::INFINITY, |svd| {
            let sv = &svd.singular_values;
            let (hi, lo) = (
                sv.iter().copied().fold(0.0, f64::max),
                sv.iter().copied().fold(f64::INFINITY, f64::min),
            );
            if lo > 0.0 { hi / lo } else { f64::INFINITY }
        })
    };
    let mut unscaled = rb.clone();
    for (j, &p) in pre.iter().enumerate() {
        unscaled.column_mut(j).scale_mut(p);
    }
    let condition_unscaled = SVD::try_new(unscaled, false, false, f64::EPSILON, SVD_ITERATIONS)
        .map(|svd| {
            let sv = &svd.singular_values;
            let (hi, lo) = (
                sv.iter().copied().fold(0.0, f64::max),
                sv.iter().copied().fold(f64::INFINITY, f64::min),
            );
            if lo > 0.0 { hi / lo } else { f64::INFINITY }
        })
        .unwrap_or(f64::NAN);

    // The minimum-norm solution in the scaled coordinates, then back.
    let mut beta_scaled = vec![0.0; nb];
    for &i in &kept {
        let c = u.column(i).dot(&z) / s[i];
        for (j, b) in beta_scaled.iter_mut().enumerate() {
            *b += v_t[(i, j)] * c;
        }
    }
    let beta: Vec<f64> = (0..nb)
        .map(|j| beta_scaled[j] / norms[j] * tau_pre / pre[j])
        .collect();
    // A parameter is excited when it has no part in the null space.
    let excited: Vec<bool> = (0..nb)
        .map(|j| {
            let null: f64 = (0..nb)
                .filter(|i| !kept.contains(i))
                .map(|i| v_t[(i, j)].powi(2))
                .sum();
            null <= 1e-6
        })
        .collect();

    // Pass 3: residuals, and for each coordinate the Gram matrix of its rows of
    // U = Y_b V Σ⁻¹ (the left singular vectors, over the kept directions), whose
    // trace is the leverage of its equations.
    let nk = kept.len();
    // u_e = P y_e with P = Σ⁻¹ Vᵀ diag(1 / (pre · norms)), row-major nk × nb.
    let p: Vec<f64> = kept
        .iter()
        .flat_map(|&k| (0..nb).map(move |j| (k, j)))
        .map(|(k, j)| v_t[(k, j)] / (s[k] * pre[j] * norms[j]))
        .collect();
    let mut rss = vec![0.0f64; nq];
    let mut power = vec![0.0f64; nq];
    // For a filtered log, whose residuals are correlated over the filter's
    // length: the score u_e r_e summed over blocks of that length (a batch-means
    // sandwich, `Σ_b g_b g_bᵀ`, in place of `Σ_q σ_q² U_qᵀ U_q`).
    let block_rows = parallel.as_ref().map(|(f, _)| f.settling());
    let mut blocks = DMatrix::<f64>::zeros(nk, nk);
    let mut score = vec![0.0f64; nk];
    let mut gram = vec![vec![0.0f64; nk * nk]; nq];
    let mut ue = vec![0.0f64; nk];
    for i in 0..rows {
        let (yb, tau) = equations_of(i);
        for q in 0..nq {
            let y = &yb[q * nb..(q + 1) * nb];
            let fit: f64 = y.iter().zip(&beta).map(|(a, b)| a * b).sum();
            rss[q] += (tau[q] - fit).powi(2);
            power[q] += tau[q] * tau[q];
            for (slot, row) in ue.iter_mut().zip(p.chunks_exact(nb.max(1))) {
                *slot = row.iter().zip(y).map(|(a, b)| a * b).sum();
            }
            if block_rows.is_some() {
                for (g, &u) in score.iter_mut().zip(&ue) {
                    *g += u * (tau[q] - fit);
                }
            }
            for (g_row, &ua) in gram[q].chunks_exact_mut(nk.max(1)).zip(&ue) {
                for (g, &ub) in g_row.iter_mut().zip(&ue) {
                    *g += ua * ub;
                }
            }
        }
        if let Some(len) = block_rows
            && ((i + 1) % len == 0 || i + 1 == rows)
        {
            let g = nalgebra::DVector::from_column_slice(&score);
            blocks += &g * g.transpose();
            score.iter_mut().for_each(|x| *x = 0.0);
        }
    }
    let gram: Vec<DMatrix<f64>> = gram
        .into_iter()
        .map(|g| DMatrix::from_row_slice(nk, nk, &g))
        .collect();
    let dof = n_eq - rank;
    let sigma = (rss.iter().sum::<f64>() / dof as f64).sqrt();
    let residual_rms = l
        .tau
        .iter()
        .zip(&rss)
        .map(|(name, &r)| (name.clone(), (r / rows as f64).sqrt()))
        .collect();
    // The share of each channel's torque the fit leaves unexplained.
    let relative_residual: Vec<(String, f64)> = l
        .tau
        .iter()
        .zip(rss.iter().zip(&power))
        .filter(|(_, (_, p))| **p > 0.0)
        .map(|(name, (&r, &p))| (name.clone(), (r / p).sqrt()))
        .collect();
    // Each coordinate's noise, with its share of the degrees of freedom.
    let noise_var: Vec<f64> = rss
        .iter()
        .zip(&gram)
        .map(|(&r, g)| {
            let d = rows as f64 - g.trace();
            if d > 0.0 { r / d } else { 0.0 }
        })
        .collect();
    let noise = l
        .tau
        .iter()
        .zip(&noise_var)
        .map(|(name, &v)| (name.clone(), v.sqrt()))
        .collect();
    // The covariance of the estimate in the scaled coordinates:
    // V Σ⁻¹ (Σ_q σ_q² U_qᵀ U_q) Σ⁻¹ Vᵀ, which is σ² V Σ⁻² Vᵀ when every σ_q is σ.
    let mut middle = DMatrix::<f64>::zeros(nk, nk);
    for (g, &v) in gram.iter().zip(&noise_var) {
        middle += g * v;
    }
    if block_rows.is_some() {
        // Scaled by N / (N − rank), the residuals' lost degrees of freedom.
        middle = blocks * (n_eq as f64 / (n_eq - rank).max(1) as f64);
    }

    let parameters: Vec<BaseParameter> = formulas
        .into_iter()
        .enumerate()
        .map(|(j, formula)| {
            let (estimate, standard_error) = if excited[j] {
                let w: Vec<f64> = kept.iter().map(|&k| v_t[(k, j)] / s[k]).collect();
                let mut var = 0.0;
                for a in 0..nk {
                    for b in 0..nk {
                        var += w[a] * middle[(a, b)] * w[b];
                    }
                }
                (
                    Some(beta[j]),
                    Some(var.max(0.0).sqrt() / (norms[j] * pre[j])),
                )
            } else {
                (None, None)
            };
            BaseParameter {
                index: j,
                formula,
                estimate,
                standard_error,
                model_value: beta_model.get(j).copied().unwrap_or(f64::NAN),
            }
        })
        .collect();
    let mut warnings = data.warnings.clone();
    if !zero_columns.is_empty() {
        let which: Vec<String> = zero_columns
            .iter()
            .map(|&j| format!("{j} (`{}`)", parameters[j].formula.in_parameters))
            .collect();
        warnings.push(format!(
            "not excited by this data: {} (their columns of Yb are zero in every row: what they multiply, such as an entry of a held at 0, does not vary in this log), so they have no estimate; the condition number of the other {} is {condition_excited:.2e}",
            which.join(", "),
            nb - zero_columns.len()
        ));
    }
    let not_excited: Vec<&BaseParameter> = parameters
        .iter()
        .filter(|p| p.estimate.is_none() && !zero_columns.contains(&p.index))
        .collect();
    if !not_excited.is_empty() {
        let which: Vec<String> = not_excited
            .iter()
            .map(|p| format!("{} (`{}`)", p.index, p.formula.in_parameters))
            .collect();
        let which = match which.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
            None => String::new(),
        };
        warnings.push(format!(
            "the data do not excite {} of the {nb} base parameters (the stacked Yb has numerical rank {rank} of {nb}, condition number {condition_excited:.1e} with its columns scaled, over the columns that are not zero): {which}; the data determine them only in combinations, so they have no estimate; log motions that move every coordinate",
            not_excited.len(),
        ));
    }
    // Estimates that imply a negative mass or inertia: a parameter positive by
    // its units (masses, inertias, lengths squared) estimated below zero beyond
    // three of its errors.
    let units: Vec<(&str, &str)> = m
        .parameters
        .iter()
        .map(|p| (p.name.as_str(), p.unit.as_str()))
        .collect();
    let negative: Vec<String> = parameters
        .iter()
        .filter_map(|p| {
            let (e, se) = (p.estimate?, p.standard_error?);
            (e < -3.0 * se && super::checks::positive_by_units(&p.formula.in_parameters, &units))
                .then(|| format!("{} (`{}` = {e:.3e})", p.index, p.formula.in_parameters))
        })
        .collect();
    if !negative.is_empty() {
        warnings.push(format!(
            "estimates that imply a negative mass or inertia: {} (a sum of masses and inertias cannot be negative); check the forces' sign and units, the angles' sense, and the model",
            negative.join(", ")
        ));
    }
    // Estimates of the opposite sign to the model file's value, far beyond their
    // errors: a flipped convention (gravity's sign, an angle's sense) or units.
    let flipped: Vec<String> = parameters
        .iter()
        .filter_map(|p| {
            let (e, se) = (p.estimate?, p.standard_error?);
            (e * p.model_value < 0.0 && (e - p.model_value).abs() > 10.0 * se).then(|| {
                format!(
                    "{} (`{}`: {e:.3e}, the file has {:.3e})",
                    p.index, p.formula.in_parameters, p.model_value
                )
            })
        })
        .collect();
    if !flipped.is_empty() {
        warnings.push(format!(
            "{} of the estimates have the opposite sign to the model file's value, far beyond their errors: {}; check the sign of a (gravity is a2 = +9.81, not -9.81), the angles' sense and zero, and the forces' sign",
            flipped.len(),
            flipped.join(", ")
        ));
    }
    let poor: Vec<String> = relative_residual
        .iter()
        .filter(|(_, r)| *r > POOR_FIT)
        .map(|(name, r)| format!("{name} {:.0} %", 100.0 * r))
        .collect();
    if !poor.is_empty() {
        warnings.push(format!(
            "the fit leaves more than {:.0} % of the torque unexplained ({}): the likely causes are the velocities and accelerations (give a time column `t` and leave them to lagrangen, or check their filter), the units (angles in radians, torques in N m), the sign of a (gravity is a2 = +9.81, not -9.81), or a log of another model",
            100.0 * POOR_FIT,
            poor.join(", ")
        ));
    }
    Ok(Identification {
        relative_residual,
        condition_excited,
        model: m.name.clone(),
        data: data.source.path.clone(),
        forces: data.forces,
        force_columns: l.forces(data.forces).to_vec(),
        ignored: data.ignored.clone(),
        rows,
        equations: n_eq,
        lumped: g.programs.coefficients.len(),
        parameters,
        rank,
        condition,
        condition_unscaled,
        sigma,
        noise,
        residual_rms,
        warnings,
        derived: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pendulum() -> Generated {
        let text = crate::front::catalog::planar_chain(1).expect("a chain");
        crate::generate("pendulum.toml", text.as_bytes()).expect("derives")
    }

    /// A log as text from rows of the state and `tau`.
    fn csv(g: &Generated, rows: &[Vec<f64>]) -> Vec<u8> {
        let mut out = super::super::data::Layout::new(g)
            .header(Forces::Tau)
            .join(",");
        for r in rows {
            out.push('\n');
            let cells: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
            out.push_str(&cells.join(","));
        }
        out.into_bytes()
    }

    fn fit(g: &Generated, rows: &[Vec<f64>]) -> Identification {
        let d = super::super::data::read(g, "p.csv", &csv(g, rows)).expect("reads");
        solve(g, &d).expect("solves")
    }

    /// A pendulum held still: its inertia's column is zero, so that parameter is
    /// not excited and has no estimate, and the gravity term is still fitted.
    #[test]
    fn a_zero_column_is_not_excited_and_the_others_are_fitted() {
        let g = pendulum();
        let width = super::super::data::Layout::new(&g)
            .header(Forces::Tau)
            .len();
        assert_eq!(g.programs.base.len(), 2, "I + m d² and m d");
        let rows: Vec<Vec<f64>> = (0..5)
            .map(|i| {
                let mut r = vec![0.0; width];
                r[0] = 0.1 * i as f64 + 0.2; // q: sin q varies
                r[width - 2] = 9.81; // a2
                r
            })
            .collect();
        let got = fit(&g, &rows);
        assert_eq!(got.rank, 1);
        assert!(got.condition.is_infinite());
        let excited: Vec<bool> = got
            .parameters
            .iter()
            .map(|p| p.estimate.is_some())
            .collect();
        assert_eq!(excited.iter().filter(|&&e| e).count(), 1, "{excited:?}");
        assert_eq!(got.warnings.len(), 1);
        assert!(got.to_string().contains("not excited"));
    }

    /// All zeros, forces too: rank 0, nothing estimated, no panic.
    #[test]
    fn all_zero_data_is_rank_zero() {
        let g = pendulum();
        let width = super::super::data::Layout::new(&g)
            .header(Forces::Tau)
            .len();
        let got = fit(&g, &vec![vec![0.0; width]; 4]);
        assert_eq!(got.rank, 0);
        assert!(got.parameters.iter().all(|p| p.estimate.is_none()));
        assert_eq!(got.sigma, 0.0);
    }
}
