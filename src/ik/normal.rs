//! The normal equations of a least-squares step, in the workspace's form (see
//! [`super::workspace`]): the Gram matrix J·Jᵀ (m × m) or Jᵀ·J (n × n), the damped step
//! δ = Jᵀ(J·Jᵀ + μI)⁻¹r = (Jᵀ·J + μI)⁻¹Jᵀr, and the null-space projection of a secondary
//! motion. Both forms give the same step (the push-through identity); the smaller one is cheaper.
//!
//! J is block-sparse: a target's rows depend only on the unknowns of the joints above it (its
//! chain) and the root's translation. Jᵀ·J is accumulated row by row from each residual row's
//! non-zero entries, so with many targets on a branching skeleton the dense product's n² per
//! row becomes (non-zeros)². In the rows form every product with J (J·Jᵀ, J·z, Jᵀ·y) runs over
//! each target's block only, the [`Block`]s [`prepare`] lists once per solve, and J·Jᵀ is built
//! one 3 × 3 tile (a pair of three-row goals) at a time. Its Cholesky factor is the crate's own,
//! in place in the workspace matrix: one factorisation per damping tried, which the damped
//! null-space motion shares ([`damped_step_toward`]). Nothing here allocates inside a solve:
//! the Jacobian blocks live in buffers sized by [`Workspace::new`], and the n × n form's
//! nalgebra Cholesky borrows the workspace matrix (`Cholesky::new` takes it, `unpack` gives it
//! back).

use nalgebra::{linalg::Cholesky, DMatrix, DVector, Dyn};

use super::problem::{IkProblem, Layout};
use super::workspace::{Form, Workspace};
use crate::model::skeleton::Skeleton;

/// The relative size of the Tikhonov term that keeps a Gram matrix invertible at singularities:
/// ε = 1e-9·(1 + trace).
const TIKHONOV: f64 = 1e-9;

/// One target's block of the Jacobian: its residual rows and, in `Workspace::pattern`, the
/// unknowns that can move it (the root's translation, then its chain's joints leaf to root).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Block {
    /// First residual row.
    pub row: usize,
    /// Residual rows (a multiple of three).
    pub rows: usize,
    /// The range of `Workspace::pattern` holding the block's columns.
    pub cols: (usize, usize),
    /// How many of them lead the list as the root's translation (3 or 0); the chain's joints
    /// follow.
    pub root: usize,
}

/// Readies `ws` for a solve of `problem`: a zero Jacobian (the analytic one then writes its
/// blocks only) and, in the rows form, the blocks of the targets.
pub(crate) fn prepare(skeleton: &Skeleton, problem: &IkProblem, ws: &mut Workspace) {
    ws.jt.fill(0.0);
    jacobian_changed(ws);
    ws.marks.fill(false);
    for start in problem.targets.iter().map(|t| t.node).chain(problem.root) {
        let mut node = Some(start);
        while let Some(j) = node {
            if ws.marks[j] {
                break;
            }
            ws.marks[j] = true;
            node = skeleton.parent(j);
        }
    }
    ws.chain_nodes.clear();
    ws.chain_nodes
        .extend((0..ws.marks.len()).filter(|&j| ws.marks[j]));
    ws.pattern.clear();
    ws.blocks.clear();
    if ws.form != Form::Rows {
        return;
    }
    let layout = &problem.layout;
    let mut row = 0;
    for t in &problem.targets {
        let first = ws.pattern.len();
        if problem.root.is_some() {
            ws.pattern.extend(0..3);
        }
        let mut node = Some(t.node);
        while let Some(j) = node {
            let k = layout.position[j];
            if k != Layout::NOT_MOVING {
                ws.pattern.extend(layout.node_dofs[k as usize].clone());
            }
            node = skeleton.parent(j);
        }
        ws.blocks.push(Block {
            row,
            rows: t.rows(),
            cols: (first, ws.pattern.len()),
            root: if problem.root.is_some() { 3 } else { 0 },
        });
        row += t.rows();
    }
}

/// Factors the symmetric positive definite k × k matrix `a` (column-major, lower triangle read)
/// in place into L·Lᵀ, L in the lower triangle; false if it is not positive definite. Left-looking:
/// column j is updated by the columns before it (contiguous axpys), then scaled.
fn cholesky_factor(a: &mut DMatrix<f64>) -> bool {
    let k = a.nrows();
    let s = a.as_mut_slice();
    for j in 0..k {
        let (done, rest) = s.split_at_mut(j * k);
        let col = &mut rest[j..k];
        for p in 0..j {
            let lp = &done[p * k + j..p * k + k];
            let f = lp[0];
            if f != 0.0 {
                for (c, l) in col.iter_mut().zip(lp) {
                    *c -= f * l;
                }
            }
        }
        let d = col[0];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        col[0] = d;
        for c in &mut col[1..] {
            *c /= d;
        }
    }
    true
}

/// Solves L·Lᵀ·x = b in place with the factor [`cholesky_factor`] left in `l`.
fn cholesky_solve_factored(l: &DMatrix<f64>, b: &mut [f64]) {
    let k = l.nrows();
    let s = l.as_slice();
    for j in 0..k {
        let col = &s[j * k + j..(j + 1) * k];
        let x = b[j] / col[0];
        b[j] = x;
        for (bi, l) in b[j + 1..k].iter_mut().zip(&col[1..]) {
            *bi -= x * l;
        }
    }
    for j in (0..k).rev() {
        let col = &s[j * k + j..(j + 1) * k];
        let dot: f64 = b[j + 1..k].iter().zip(&col[1..]).map(|(x, l)| x * l).sum();
        b[j] = (b[j] - dot) / col[0];
    }
}

/// Solves `A·x = b` in place (`b` becomes `x`), `A` overwritten by its factor; false if `A` is
/// not positive definite. The rows form (small k) uses [`cholesky_factor`]; the n × n form
/// nalgebra's, which borrows `A`'s storage.
pub(crate) fn cholesky_solve(form: Form, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    if form == Form::Rows {
        if !cholesky_factor(a) {
            return false;
        }
        cholesky_solve_factored(a, b.as_mut_slice());
        return true;
    }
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

/// Marks the Gram matrix stale: the Jacobian changed.
pub(crate) fn jacobian_changed(ws: &mut Workspace) {
    ws.gram_eps = None;
}

/// Fills `ws.gram` with the undamped Gram matrix of the current Jacobian of `problem` in the
/// workspace's form and returns the small Tikhonov term ε for it; a Gram matrix still valid
/// (a rejected step retried at another damping) is kept.
pub(crate) fn gram(problem: &IkProblem, ws: &mut Workspace) -> f64 {
    if let Some(eps) = ws.gram_eps {
        return eps;
    }
    match ws.form {
        Form::Rows => block_gram(ws),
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

/// The columns two targets' blocks share, in the order of `a`'s list: the root's translation
/// and the joints the two chains have in common, their ancestors, which end both lists (chains
/// run leaf to root). Every other column of either list is zero in the other's rows.
fn shared_columns<'p>(pattern: &'p [usize], a: &Block, b: &Block) -> (&'p [usize], &'p [usize]) {
    let (pa, pb) = (&pattern[a.cols.0..a.cols.1], &pattern[b.cols.0..b.cols.1]);
    let (ca, cb) = (&pa[a.root..], &pb[b.root..]);
    let common = ca
        .iter()
        .rev()
        .zip(cb.iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    (&pa[..a.root.min(b.root)], &ca[ca.len() - common..])
}

/// Adds to tile `t` the products of rows `ra` and `rb` (three rows of length `n` each) over
/// columns `cols`, in their order.
#[inline(always)]
fn tile(t: &mut [f64; 9], ra: &[f64], rb: &[f64], n: usize, cols: &[usize]) {
    for &c in cols {
        let x = [ra[c], ra[n + c], ra[2 * n + c]];
        let y = [rb[c], rb[n + c], rb[2 * n + c]];
        for i in 0..3 {
            for j in 0..3 {
                t[3 * i + j] += x[i] * y[j];
            }
        }
    }
}

/// J·Jᵀ (m × m) from the targets' blocks of Jᵀ, by 3 × 3 tiles: the tile of three-row groups
/// a and b sums over the columns the two blocks share (the rest of a's row is zero in b's),
/// nine independent sums per column. The lower tiles are computed, the upper mirrored.
/// Leaving out exact zero products changes no sum (they start at +0), so this is the sum
/// over a's whole block to the bit.
fn block_gram(ws: &mut Workspace) {
    let n = ws.jt.nrows();
    let m = ws.jt.ncols();
    let jt = ws.jt.as_slice();
    let g = ws.gram.as_mut_slice();
    for (ia, a) in ws.blocks.iter().enumerate() {
        for ga in (a.row..a.row + a.rows).step_by(3) {
            for b in &ws.blocks[ia..] {
                let (root, chain) = if std::ptr::eq(a, b) {
                    (&ws.pattern[a.cols.0..a.cols.1], &[][..])
                } else {
                    shared_columns(&ws.pattern, a, b)
                };
                for gb in (b.row..b.row + b.rows).step_by(3) {
                    if gb < ga {
                        continue;
                    }
                    let (ra, rb) = (&jt[ga * n..(ga + 3) * n], &jt[gb * n..(gb + 3) * n]);
                    let mut t = [0.0f64; 9];
                    tile(&mut t, ra, rb, n, root);
                    tile(&mut t, ra, rb, n, chain);
                    for i in 0..3 {
                        for j in 0..3 {
                            // Row ga + i, column gb + j, and its mirror.
                            g[(gb + j) * m + ga + i] = t[3 * i + j];
                            g[(ga + i) * m + gb + j] = t[3 * i + j];
                        }
                    }
                }
            }
        }
    }
}

/// `out` = Jᵀ·y (n) over the blocks (rows form): per column of a block, the sum over its
/// three-row groups in registers, then one update of `out`.
fn jt_times(
    blocks: &[Block],
    pattern: &[usize],
    jt: &DMatrix<f64>,
    y: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let n = jt.nrows();
    let jt = jt.as_slice();
    let y = y.as_slice();
    let out = out.as_mut_slice();
    out.fill(0.0);
    for b in blocks {
        let cols = &pattern[b.cols.0..b.cols.1];
        for r in (b.row..b.row + b.rows).step_by(3) {
            let (r0, r1, r2) = (
                &jt[r * n..(r + 1) * n],
                &jt[(r + 1) * n..(r + 2) * n],
                &jt[(r + 2) * n..(r + 3) * n],
            );
            let (y0, y1, y2) = (y[r], y[r + 1], y[r + 2]);
            for &c in cols {
                out[c] += r0[c] * y0 + r1[c] * y1 + r2[c] * y2;
            }
        }
    }
}

/// `out` = J·z (m) over the blocks (rows form).
fn j_times(
    blocks: &[Block],
    pattern: &[usize],
    jt: &DMatrix<f64>,
    z: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let n = jt.nrows();
    let jt = jt.as_slice();
    let z = z.as_slice();
    let out = out.as_mut_slice();
    for b in blocks {
        let cols = &pattern[b.cols.0..b.cols.1];
        for r in (b.row..b.row + b.rows).step_by(3) {
            let (r0, r1, r2) = (
                &jt[r * n..(r + 1) * n],
                &jt[(r + 1) * n..(r + 2) * n],
                &jt[(r + 2) * n..(r + 3) * n],
            );
            let mut s = [0.0f64; 3];
            for &c in cols {
                let zc = z[c];
                s[0] += r0[c] * zc;
                s[1] += r1[c] * zc;
                s[2] += r2[c] * zc;
            }
            out[r] = s[0];
            out[r + 1] = s[1];
            out[r + 2] = s[2];
        }
    }
}

/// `ws.delta` = Jᵀ·r, the gradient direction, in either form.
pub(crate) fn gradient(ws: &mut Workspace) {
    match ws.form {
        Form::Rows => jt_times(&ws.blocks, &ws.pattern, &ws.jt, &ws.r, &mut ws.delta),
        Form::Unknowns => ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0),
    }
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
            if !cholesky_solve(ws.form, &mut ws.system, &mut ws.y) {
                return false;
            }
            jt_times(&ws.blocks, &ws.pattern, &ws.jt, &ws.y, &mut ws.delta);
            true
        }
        Form::Unknowns => {
            ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0);
            cholesky_solve(ws.form, &mut ws.system, &mut ws.delta)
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
            j_times(&ws.blocks, &ws.pattern, &ws.jt, &ws.delta, &mut ws.y);
            if !cholesky_solve(ws.form, &mut ws.system, &mut ws.y) {
                return false;
            }
            jt_times(&ws.blocks, &ws.pattern, &ws.jt, &ws.y, &mut ws.z2);
            ws.delta -= &ws.z2;
            ws.delta /= c;
            true
        }
        Form::Unknowns => cholesky_solve(ws.form, &mut ws.system, &mut ws.delta),
    }
}

/// δ = z + Jᵀ(J·Jᵀ + μI)⁻¹(r − J·z) into `ws.delta`, z in `ws.z`: the damped step that also
/// moves toward z, from the Gram matrix in `ws.gram` (left intact); false if the damped matrix
/// is not positive definite. It minimises ‖r − J·δ‖² + μ‖δ − z‖², so in the n × n form it is
/// (Jᵀ·J + μI)·δ = Jᵀr + μz. The part of z that J sees is traded against the goals at the
/// damping μ: (I − Jᵀ(J·Jᵀ + μI)⁻¹J)·z, the null-space projection damped like the step, so one
/// factorisation serves both.
pub(crate) fn damped_step_toward(ws: &mut Workspace, mu: f64) -> bool {
    ws.system.copy_from(&ws.gram);
    add_diagonal(&mut ws.system, mu);
    match ws.form {
        Form::Rows => {
            j_times(&ws.blocks, &ws.pattern, &ws.jt, &ws.z, &mut ws.y);
            for (y, r) in ws.y.iter_mut().zip(ws.r.iter()) {
                *y = r - *y;
            }
            if !cholesky_solve(ws.form, &mut ws.system, &mut ws.y) {
                return false;
            }
            jt_times(&ws.blocks, &ws.pattern, &ws.jt, &ws.y, &mut ws.delta);
            ws.delta += &ws.z;
            true
        }
        Form::Unknowns => {
            ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0);
            ws.delta.axpy(mu, &ws.z, 1.0);
            cholesky_solve(ws.form, &mut ws.system, &mut ws.delta)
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

    #[test]
    fn block_products_and_the_small_cholesky_match_dense_algebra() {
        use crate::ik::random::{end_effectors, random_problem, RandomSettings, SplitMix64};
        use crate::ik::residual::analytic_jacobian;
        use crate::model::fk::forward_kinematics;
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/corpus/vroid_avatar.glb");
        let rig = crate::gltf_io::load(&path).unwrap().rig;
        let base = IkProblem::builder(&rig, 0)
            .root_translation(true)
            .build()
            .unwrap();
        let effectors = end_effectors(&rig, 0);
        let mut rng = SplitMix64::new(3);
        let settings = RandomSettings::default();
        for _ in 0..3 {
            let (problem, _) =
                random_problem(&rig, 0, &effectors, &base, settings, &mut rng).unwrap();
            let (_, pose) = random_problem(&rig, 0, &effectors, &base, settings, &mut rng).unwrap();
            let mut ws = Workspace::new(&rig.skeleton, &problem);
            assert_eq!(ws.form, Form::Rows);
            prepare(&rig.skeleton, &problem, &mut ws);
            forward_kinematics(&rig.skeleton, &pose, &mut ws.world);
            analytic_jacobian(&rig.skeleton, &problem, &pose, &mut ws);
            let j = ws.jt.transpose();
            let dense = &j * &ws.jt;
            gram(&problem, &mut ws);
            assert!((&ws.gram - &dense).amax() < 1e-12 * (1.0 + dense.amax()));
            // The damped step against nalgebra's LU on the same matrix.
            for (k, r) in ws.r.iter_mut().enumerate() {
                *r = (k as f64 * 0.37).sin();
            }
            let mu = 1e-3;
            let a = &dense + DMatrix::identity(dense.nrows(), dense.nrows()) * mu;
            let y = a.clone().lu().solve(&ws.r).unwrap();
            let expected = &ws.jt * y;
            assert!(damped_step(&mut ws, mu));
            let scale = 1.0 + expected.amax();
            assert!(
                (&ws.delta - &expected).amax() < 1e-9 * scale,
                "{} vs {}",
                ws.delta,
                expected
            );
            assert!(expected.amax() > 1e-3);
            // The step toward z: z + Jᵀ(JJᵀ + μI)⁻¹(r − Jz), which is also
            // (JᵀJ + μI)⁻¹(Jᵀr + μz), against the dense algebra.
            for (k, z) in ws.z.iter_mut().enumerate() {
                *z = 0.05 * (k as f64 * 0.71).cos();
            }
            let z = ws.z.clone();
            let y = a.lu().solve(&(&ws.r - &j * &z)).unwrap();
            let expected = &z + &ws.jt * y;
            let n = ws.jt.nrows();
            let normal = &ws.jt * &j + DMatrix::identity(n, n) * mu;
            let unknowns = normal.lu().solve(&(&ws.jt * &ws.r + &z * mu)).unwrap();
            assert!(damped_step_toward(&mut ws, mu));
            let scale = 1.0 + expected.amax();
            assert!((&ws.delta - &expected).amax() < 1e-9 * scale);
            assert!((&unknowns - &expected).amax() < 1e-6 * scale);
            assert_eq!(ws.z, z, "z is left as it was");
        }
    }
}
