//! Residuals, their Jacobian, and when a pose counts as solved.
//!
//! Residuals are r = x̃ − f(θ): for each target three position rows √w·(x̃ − p)/s and, with a
//! goal rotation, three rows √w_r·log(R̃·R⁻¹). Lengths are divided by the character's size s so
//! damping, tolerances and the root-translation unknowns are scale-free (assimp rigs measure in
//! centimetres with scales of 100).

use glam::Vec3;
use nalgebra::DVector;

use super::normal::jacobian_changed;
use super::params::{IkParams, JacobianKind};
use super::problem::{Dof, IkProblem, Layout};
use super::step::apply_step_raw;
use super::workspace::Workspace;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rotation::{rotation_vector, world_rotation};
use crate::model::skeleton::Skeleton;

/// Step of the central finite differences, in the solver's (scaled) coordinates.
const FINITE_DIFFERENCE_STEP: f64 = 1e-3;

/// Fills `out` with r = x̃ − f(θ) for the pose whose world transforms are `world`; returns ½‖r‖².
pub(crate) fn residuals(
    problem: &IkProblem,
    world: &WorldTransforms,
    out: &mut DVector<f64>,
) -> f64 {
    let mut row = 0;
    let h = problem.size;
    for t in &problem.targets {
        let m = &world.matrices[t.node];
        let p = Vec3::from(m.translation);
        let w = t.weight.sqrt();
        let e = (t.position - p) * (w / h);
        out[row] = e.x as f64;
        out[row + 1] = e.y as f64;
        out[row + 2] = e.z as f64;
        row += 3;
        if let Some(goal) = t.rotation {
            let e = rotation_vector(goal * world_rotation(m).inverse()) * t.rotation_weight.sqrt();
            out[row] = e.x as f64;
            out[row + 1] = e.y as f64;
            out[row + 2] = e.z as f64;
            row += 3;
        }
    }
    0.5 * out.norm_squared()
}

/// ½‖r‖² of the trial pose (runs FK into the trial buffers).
pub(crate) fn trial_cost(skeleton: &Skeleton, problem: &IkProblem, ws: &mut Workspace) -> f64 {
    forward_kinematics(skeleton, &ws.trial, &mut ws.trial_world);
    residuals(problem, &ws.trial_world, &mut ws.r_trial)
}

/// Whether every target of the pose whose world transforms are `world` is within tolerance
/// (no allocation).
pub(crate) fn converged(problem: &IkProblem, params: &IkParams, world: &WorldTransforms) -> bool {
    let tol = params.tolerance * problem.size;
    problem.targets.iter().all(|t| {
        let m = &world.matrices[t.node];
        let ok = (Vec3::from(m.translation) - t.position).length() <= tol;
        ok && t
            .rotation
            .is_none_or(|goal| goal.angle_between(world_rotation(m)) <= params.rotation_tolerance)
    })
}

/// The world direction of a rotation axis of `node` (its own frame, after its local rotation).
#[inline]
fn world_axis(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &WorldTransforms,
    node: usize,
    axis: Vec3,
) -> Vec3 {
    let local = pose.locals[node].rotation * axis;
    let a = match skeleton.parent(node) {
        Some(p) => world.matrices[p].transform_vector3(local),
        None => local,
    };
    a.normalize_or_zero()
}

/// J_r⁻¹(φ)·v, the inverse right Jacobian of SO(3) at rotation vector φ applied to v:
/// v + ½ φ×v + (1/θ² − (1 + cos θ)/(2θ sin θ)) φ×(φ×v).
fn right_jacobian_inverse(phi: Vec3, v: Vec3) -> Vec3 {
    let theta = phi.length();
    let c = if theta < 1e-4 {
        1.0 / 12.0
    } else {
        1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    let pv = phi.cross(v);
    v + 0.5 * pv + c * phi.cross(pv)
}

/// Fills the Jacobian of the current pose (whose FK is in `ws.world`) as `params` asks.
pub(crate) fn jacobian(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &Pose,
    ws: &mut Workspace,
) {
    match params.jacobian {
        JacobianKind::Analytic => analytic_jacobian(skeleton, problem, pose, ws),
        JacobianKind::FiniteDifference => finite_difference_jacobian(skeleton, problem, pose, ws),
    }
    jacobian_changed(ws);
}

/// The analytic Jacobian of f (column-scaled by 1/√stiffness) into `ws.jt` and `ws.j`:
/// a × (p − p_j) for positions, a for rotations, the unit axes for the root translation. Each
/// target fills the columns of the moving joints on its own path up the skeleton only, so the
/// cost is the targets' chain lengths, not targets × unknowns.
pub(crate) fn analytic_jacobian(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &Pose,
    ws: &mut Workspace,
) {
    let h = problem.size;
    let layout = &problem.layout;
    let Workspace {
        world, jt, axes, ..
    } = ws;
    jt.fill(0.0);
    for (c, dof) in layout.dofs.iter().enumerate() {
        if let Dof::Rotation { node, axis } = *dof {
            axes[c] = world_axis(skeleton, pose, world, node, axis);
        }
    }
    let mut row = 0;
    for t in &problem.targets {
        let wt = t.weight.sqrt();
        if problem.root.is_some() {
            for axis in 0..3 {
                jt[(axis, row + axis)] = (wt * layout.scale[axis]) as f64;
            }
        }
        let p = Vec3::from(world.matrices[t.node].translation);
        // The residual is log(R̃·R⁻¹); turning R by δ about a changes it by −J_r⁻¹(φ)·a·δ
        // (exact, so large rotation errors converge too).
        let phi = t
            .rotation
            .map(|goal| rotation_vector(goal * world_rotation(&world.matrices[t.node]).inverse()));
        let mut node = Some(t.node);
        while let Some(j) = node {
            let k = layout.position[j];
            if k != Layout::NOT_MOVING {
                let pj = Vec3::from(world.matrices[j].translation);
                for c in layout.node_dofs[k as usize].clone() {
                    let (a, s) = (axes[c], layout.scale[c]);
                    let d = a.cross(p - pj) * (wt * s / h);
                    jt[(c, row)] = d.x as f64;
                    jt[(c, row + 1)] = d.y as f64;
                    jt[(c, row + 2)] = d.z as f64;
                    if let Some(phi) = phi {
                        let d = right_jacobian_inverse(phi, a) * (t.rotation_weight.sqrt() * s);
                        jt[(c, row + 3)] = d.x as f64;
                        jt[(c, row + 4)] = d.y as f64;
                        jt[(c, row + 5)] = d.z as f64;
                    }
                }
            }
            node = skeleton.parent(j);
        }
        row += if t.rotation.is_some() { 6 } else { 3 };
    }
    ws.jt.transpose_to(&mut ws.j);
}

/// The Jacobian by central finite differences (for checking the analytic one), same layout.
pub(crate) fn finite_difference_jacobian(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &Pose,
    ws: &mut Workspace,
) {
    let n = ws.dofs();
    let eps = FINITE_DIFFERENCE_STEP;
    let m = ws.r.len();
    for c in 0..n {
        for (sign, target) in [(1.0, 0usize), (-1.0, 1)] {
            ws.delta.fill(0.0);
            ws.delta[c] = sign * eps;
            ws.trial.locals.clone_from(&pose.locals);
            apply_step_raw(skeleton, problem, &ws.world, &mut ws.trial, &ws.delta);
            forward_kinematics(skeleton, &ws.trial, &mut ws.trial_world);
            let buf = if target == 0 { &mut ws.y } else { &mut ws.y2 };
            residuals(problem, &ws.trial_world, buf);
        }
        for r in 0..m {
            // f = x̃ − r, so ∂f = −∂r.
            ws.jt[(c, r)] = -(ws.y[r] - ws.y2[r]) / (2.0 * eps);
        }
    }
    ws.jt.transpose_to(&mut ws.j);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;
    use crate::ik::random::{end_effectors, random_problem, RandomSettings, SplitMix64};
    use crate::ik::IkTarget;

    /// The fixture rigs of `tests/fixtures/models`.
    fn fixture_rigs() -> Vec<(String, crate::model::rig::Rig)> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models");
        let mut paths: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("glb" | "gltf")))
            .collect();
        paths.sort();
        paths
            .into_iter()
            .map(|p| {
                (
                    p.display().to_string(),
                    crate::gltf_io::load(&p).unwrap().rig,
                )
            })
            .collect()
    }

    #[test]
    fn analytic_jacobians_match_finite_differences_on_every_fixture_rig() {
        let rigs = fixture_rigs();
        assert_eq!(rigs.len(), 6, "the six fixture rigs");
        for (name, rig) in rigs {
            let base = IkProblem::builder(&rig, 0)
                .root_translation(true)
                .build()
                .unwrap();
            let effectors = end_effectors(&rig, 0);
            let mut rng = SplitMix64::new(7);
            let settings = RandomSettings::default();
            let (problem, _) =
                random_problem(&rig, 0, &effectors, &base, settings, &mut rng).unwrap();
            // A rotation goal too, so the orientation rows are checked.
            let mut targets = problem.targets().to_vec();
            targets[0] = IkTarget {
                rotation: Some(glam::Quat::from_rotation_y(0.4)),
                ..targets[0]
            };
            let problem = base.with_targets(targets).unwrap();
            // Evaluate at a random (non-rest) pose.
            let (_, pose) = random_problem(&rig, 0, &effectors, &base, settings, &mut rng).unwrap();
            let mut ws = Workspace::new(&rig.skeleton, &problem);
            forward_kinematics(&rig.skeleton, &pose, &mut ws.world);
            analytic_jacobian(&rig.skeleton, &problem, &pose, &mut ws);
            let analytic = ws.jt.clone();
            finite_difference_jacobian(&rig.skeleton, &problem, &pose, &mut ws);
            assert!(
                analytic.ncols() >= 6 && analytic.nrows() >= 6,
                "{name}: {:?}",
                analytic.shape()
            );
            assert_approx_eq(
                &analytic,
                &ws.jt,
                2e-3,
                format!("{name}: analytic vs finite differences"),
            );
            assert!(analytic.amax() > 0.1, "{name}: Jacobian is all zeros");
        }
    }
}
