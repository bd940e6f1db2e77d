//! The normal equations of a least-squares step, in the workspace's form (see
//! [`super::workspace`]): the Gram matrix J·Jᵀ (m × m) or Jᵀ·J (n × n), the damped step
//! δ = Jᵀ(J·Jᵀ + μI)⁻¹r = (Jᵀ·J + μI)⁻¹Jᵀr, and the null-space projection of a secondary
//! motion. Both forms give the same step (the push-through identity); the smaller one is cheaper.
//!
//! Jᵀ·J is accumulated row by row from each residual row's non-zero entries: a target only moves
//! the joints above it, so with many targets on a branching skeleton most of J is zero and the
//! dense product would cost n² per row instead of (non-zeros)². Nothing here allocates: the
//! Cholesky factor borrows the workspace matrix (`Cholesky::new` takes it, `unpack` gives it
//! back).

use nalgebra::{linalg::Cholesky, DMatrix, DVector, Dyn};

use super::workspace::{Form, Workspace};

/// The relative size of the Tikhonov term that keeps a Gram matrix invertible at singularities:
/// ε = 1e-9·(1 + trace).
const TIKHONOV: f64 = 1e-9;

/// Solves `A·x = b` in place (`b` becomes `x`) with a Cholesky factorisation that borrows `A`'s
/// storage; false if `A` is not positive definite.
pub(crate) fn cholesky_solve(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let (rows, cols) = a.shape();
    match Cholesky::<f64, Dyn>::new(std::mem::take(a)) {
        Some(chol) => {
            chol.solve_mut(b);
            *a = chol.unpack();
            true
        }
        None => {
            // The matrix was consumed; this path (never taken with μ > 0) allocates anew.
            *a = DMatrix::zeros(rows, cols);
            false
        }
    }
}

fn add_diagonal(a: &mut DMatrix<f64>, v: f64) {
    for i in 0..a.nrows() {
        a[(i, i)] += v;
    }
}

/// Fills `ws.gram` with the undamped Gram matrix of the current Jacobian in the workspace's
/// form and returns the small Tikhonov term ε for it.
pub(crate) fn gram(ws: &mut Workspace) -> f64 {
    match ws.form {
        Form::Rows => ws.gram.gemm(1.0, &ws.j, &ws.jt, 0.0),
        Form::Unknowns => sparse_gram(&ws.jt, &mut ws.gram, &mut ws.nonzero),
    }
    TIKHONOV * (1.0 + ws.gram.trace())
}

/// Jᵀ·J from Jᵀ (n × m, one column per residual row), skipping zero entries.
fn sparse_gram(jt: &DMatrix<f64>, out: &mut DMatrix<f64>, nonzero: &mut Vec<usize>) {
    out.fill(0.0);
    let n = jt.nrows();
    for row in jt.column_iter() {
        nonzero.clear();
        nonzero.extend((0..n).filter(|&c| row[c] != 0.0));
        for &b in nonzero.iter() {
            let vb = row[b];
            let mut column = out.column_mut(b);
            for &a in nonzero.iter() {
                column[a] += row[a] * vb;
            }
        }
    }
}

/// δ = Jᵀ(J·Jᵀ + μI)⁻¹r into `ws.delta`, from the Gram matrix in `ws.gram` (left intact);
/// false if the damped matrix is not positive definite.
pub(crate) fn damped_step(ws: &mut Workspace, mu: f64) -> bool {
    ws.system.copy_from(&ws.gram);
    add_diagonal(&mut ws.system, mu);
    match ws.form {
        Form::Rows => {
            ws.y.copy_from(&ws.r);
            if !cholesky_solve(&mut ws.system, &mut ws.y) {
                return false;
            }
            ws.delta.gemv(1.0, &ws.jt, &ws.y, 0.0);
            true
        }
        Form::Unknowns => {
            ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0);
            cholesky_solve(&mut ws.system, &mut ws.delta)
        }
    }
}

/// δ = (Jᵀ·J + cI)⁻¹·g for `g` in `ws.delta` (replaced by δ), from the Gram matrix in
/// `ws.gram`; in the rows form through (Jᵀ·J + cI)⁻¹ = (I − Jᵀ(J·Jᵀ + cI)⁻¹J)/c. False if the
/// damped matrix is not positive definite.
pub(crate) fn regularized_step(ws: &mut Workspace, c: f64) -> bool {
    ws.system.copy_from(&ws.gram);
    add_diagonal(&mut ws.system, c);
    match ws.form {
        Form::Rows => {
            ws.y.gemv(1.0, &ws.j, &ws.delta, 0.0);
            if !cholesky_solve(&mut ws.system, &mut ws.y) {
                return false;
            }
            ws.z2.gemv(1.0, &ws.jt, &ws.y, 0.0);
            ws.delta -= &ws.z2;
            ws.delta /= c;
            true
        }
        Form::Unknowns => cholesky_solve(&mut ws.system, &mut ws.delta),
    }
}

/// δ += (I − Jᵀ(J·Jᵀ + εI)⁻¹J)·`ws.z`, the part of the secondary motion z that leaves the
/// targets alone (to first order); consumes the Gram matrix in `ws.gram`.
pub(crate) fn add_null_space_motion(ws: &mut Workspace, eps: f64) {
    add_diagonal(&mut ws.gram, eps);
    match ws.form {
        Form::Rows => {
            ws.y2.gemv(1.0, &ws.j, &ws.z, 0.0);
            if cholesky_solve(&mut ws.gram, &mut ws.y2) {
                ws.z2.gemv(1.0, &ws.jt, &ws.y2, 0.0);
                ws.z -= &ws.z2;
                ws.delta += &ws.z;
            }
        }
        Form::Unknowns => {
            // (I − (JᵀJ + εI)⁻¹JᵀJ)·z = ε·(JᵀJ + εI)⁻¹·z.
            ws.z2.copy_from(&ws.z);
            if cholesky_solve(&mut ws.gram, &mut ws.z2) {
                ws.delta.axpy(eps, &ws.z2, 1.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sparse_gram_matrix_equals_the_dense_product() {
        let jt = DMatrix::from_row_slice(
            3,
            4,
            &[1.0, 0.0, 2.0, 0.0, 0.0, 3.0, -1.0, 0.0, 4.0, 0.0, 0.5, 2.0],
        );
        let mut out = DMatrix::zeros(3, 3);
        let mut scratch = Vec::new();
        sparse_gram(&jt, &mut out, &mut scratch);
        let dense = &jt * jt.transpose();
        assert!(
            (&out - &dense).amax() < 1e-12,
            "sparse {out} vs dense {dense}"
        );
    }
}
