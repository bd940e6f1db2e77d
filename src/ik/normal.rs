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

use super::problem::IkProblem;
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

/// Marks the Gram matrix (and the projector factored from it) stale: the Jacobian changed.
pub(crate) fn jacobian_changed(ws: &mut Workspace) {
    ws.gram_eps = None;
    ws.projector_state = None;
}

/// Fills `ws.gram` with the undamped Gram matrix of the current Jacobian of `problem` in the
/// workspace's form and returns the small Tikhonov term ε for it; a Gram matrix still valid
/// (a rejected step retried at another damping) is kept.
pub(crate) fn gram(problem: &IkProblem, ws: &mut Workspace) -> f64 {
    if let Some(eps) = ws.gram_eps {
        return eps;
    }
    match ws.form {
        Form::Rows => ws.gram.gemm(1.0, &ws.j, &ws.jt, 0.0),
        Form::Unknowns => {
            let groups = problem
                .targets
                .iter()
                .map(|t| if t.rotation.is_some() { 6 } else { 3 });
            sparse_gram(&ws.jt, groups, &mut ws.gram, &mut ws.nonzero, &mut ws.block);
        }
    }
    let eps = TIKHONOV * (1.0 + ws.gram.trace());
    ws.gram_eps = Some(eps);
    eps
}

/// Jᵀ·J from Jᵀ (n × m, one column per residual row), skipping zero entries. The rows come in
/// groups of `group` (a target's three position rows, or six with a rotation goal) that share
/// their non-zero columns, so each group is gathered into a dense block and adds its outer
/// product to the lower triangle once; the triangle is mirrored at the end.
fn sparse_gram(
    jt: &DMatrix<f64>,
    groups: impl Iterator<Item = usize>,
    out: &mut DMatrix<f64>,
    nonzero: &mut Vec<usize>,
    block: &mut Vec<f64>,
) {
    let n = jt.nrows();
    out.fill(0.0);
    let a = out.as_mut_slice();
    let rows = jt.as_slice();
    let mut first = 0;
    for group in groups {
        let g = &rows[first * n..(first + group) * n];
        first += group;
        nonzero.clear();
        nonzero.extend((0..n).filter(|&c| (0..group).any(|r| g[r * n + c] != 0.0)));
        block.clear();
        for &c in nonzero.iter() {
            block.extend((0..group).map(|r| g[r * n + c]));
        }
        for (i, &b) in nonzero.iter().enumerate() {
            let vb = &block[i * group..(i + 1) * group];
            let column = &mut a[b * n..(b + 1) * n];
            for (j, &k) in nonzero.iter().enumerate().skip(i) {
                let vk = &block[j * group..(j + 1) * group];
                column[k] += match (vb, vk) {
                    ([a0, a1, a2], [b0, b1, b2]) => a0 * b0 + a1 * b1 + a2 * b2,
                    _ => vb.iter().zip(vk).map(|(x, y)| x * y).sum::<f64>(),
                };
            }
        }
    }
    // Lower (row ≥ column) to upper.
    for b in 0..n {
        for k in b + 1..n {
            a[k * n + b] = a[b * n + k];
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

/// Solves (Gram + εI)·x = b in place with the factor of the Gram matrix in `ws.gram`, factoring
/// it on first use after the Jacobian changed (kept across rejected steps); false if the
/// matrix is not positive definite.
fn projector_solve(ws: &mut Workspace, eps: f64, b: &mut DVector<f64>) -> bool {
    if ws.projector_state.is_none() {
        ws.projector.copy_from(&ws.gram);
        add_diagonal(&mut ws.projector, eps);
        let (rows, cols) = ws.projector.shape();
        ws.projector_state = Some(
            match Cholesky::<f64, Dyn>::new(std::mem::take(&mut ws.projector)) {
                Some(chol) => {
                    ws.projector = chol.unpack_dirty();
                    true
                }
                None => {
                    ws.projector = DMatrix::zeros(rows, cols);
                    false
                }
            },
        );
    }
    if ws.projector_state != Some(true) {
        return false;
    }
    let chol = Cholesky::<f64, Dyn>::pack_dirty(std::mem::take(&mut ws.projector));
    chol.solve_mut(b);
    ws.projector = chol.unpack_dirty();
    true
}

/// δ += (I − Jᵀ(J·Jᵀ + εI)⁻¹J)·`ws.z`, the part of the secondary motion z that leaves the
/// targets alone (to first order), from the Gram matrix in `ws.gram`.
pub(crate) fn add_null_space_motion(ws: &mut Workspace, eps: f64) {
    match ws.form {
        Form::Rows => {
            let mut y2 = std::mem::take(&mut ws.y2);
            y2.gemv(1.0, &ws.j, &ws.z, 0.0);
            if projector_solve(ws, eps, &mut y2) {
                ws.z2.gemv(1.0, &ws.jt, &y2, 0.0);
                ws.z -= &ws.z2;
                ws.delta += &ws.z;
            }
            ws.y2 = y2;
        }
        Form::Unknowns => {
            // (I − (JᵀJ + εI)⁻¹JᵀJ)·z = ε·(JᵀJ + εI)⁻¹·z.
            let mut z2 = std::mem::take(&mut ws.z2);
            z2.copy_from(&ws.z);
            if projector_solve(ws, eps, &mut z2) {
                ws.delta.axpy(eps, &z2, 1.0);
            }
            ws.z2 = z2;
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
        let (mut nonzero, mut block) = (Vec::new(), Vec::new());
        // Two groups: the first row alone, then the other three (one zero column among them).
        sparse_gram(&jt, [1, 3].into_iter(), &mut out, &mut nonzero, &mut block);
        let dense = &jt * jt.transpose();
        assert!(
            (&out - &dense).amax() < 1e-12,
            "sparse {out} vs dense {dense}"
        );
    }
}
