//! Inverse kinematics on the fixture rigs and the sample: Jacobians, solve rates, limits,
//! regularisation, locks, every solver, unreachable targets, and the CLI.

mod common;

use std::path::Path;

use common::fixture_model_files;
use glam::{Quat, Vec3};
use rigpose::gltf_io::load;
use rigpose::ik::random::{end_effectors, random_problem, RandomSettings, SplitMix64};
use rigpose::ik::spec::open_problem;
use rigpose::ik::workspace::{analytic_jacobian, finite_difference_jacobian};
use rigpose::ik::{
    solve, IkParams, IkProblem, Limit, Regularization, SolverKind, Target, Workspace,
};
use rigpose::{forward_kinematics, Pose, Rig, WorldTransforms};

fn sample() -> Rig {
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb"))
        .unwrap()
        .rig
}

fn node(rig: &Rig, name: &str) -> usize {
    (0..rig.skeleton.len())
        .find(|&i| rig.skeleton.name(i) == name)
        .unwrap_or_else(|| panic!("no {name}"))
}

fn world(rig: &Rig, pose: &Pose) -> WorldTransforms {
    let mut w = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut w);
    w
}

fn position(rig: &Rig, pose: &Pose, n: usize) -> Vec3 {
    world(rig, pose).matrices[n].translation.into()
}

#[test]
fn analytic_jacobians_match_finite_differences_on_every_fixture_rig() {
    for path in fixture_model_files() {
        let rig = load(&path).unwrap().rig;
        let base = open_problem(&rig, 0, true);
        let effectors = end_effectors(&rig, 0);
        let mut rng = SplitMix64::new(7);
        let (mut problem, _) = random_problem(
            &rig,
            0,
            &effectors,
            &base,
            RandomSettings::default(),
            &mut rng,
        );
        // A rotation goal too, so the orientation rows are checked.
        problem.targets[0].rotation = Some(Quat::from_rotation_y(0.4));
        // Evaluate at a random (non-rest) pose.
        let (_, pose) = random_problem(
            &rig,
            0,
            &effectors,
            &base,
            RandomSettings::default(),
            &mut rng,
        );
        let mut ws = Workspace::new(&rig.skeleton, &problem);
        forward_kinematics(&rig.skeleton, &pose, &mut ws.world);
        analytic_jacobian(&rig.skeleton, &problem, &pose, &mut ws);
        let analytic = ws.jt.clone();
        finite_difference_jacobian(&rig.skeleton, &problem, &pose, &mut ws);
        let fd = ws.jt.clone();
        assert!(
            analytic.ncols() >= 6 && analytic.nrows() >= 6,
            "{}: {:?}",
            path.display(),
            analytic.shape()
        );
        let worst = (&analytic - &fd).amax();
        assert!(
            worst < 2e-3,
            "{}: analytic and finite-difference Jacobians differ by {worst}",
            path.display()
        );
        assert!(
            analytic.amax() > 0.1,
            "{}: Jacobian is all zeros",
            path.display()
        );
    }
}

#[test]
fn dls_reaches_random_reachable_hand_and_foot_targets_with_root_translation() {
    let mut total = 0;
    let mut solved = 0;
    let params = IkParams::default();
    for path in fixture_model_files() {
        let rig = load(&path).unwrap().rig;
        let base = open_problem(&rig, 0, true);
        let effectors = end_effectors(&rig, 0);
        assert!(!effectors.is_empty());
        let mut rng = SplitMix64::new(2024);
        let mut ws = None;
        for _ in 0..100 {
            let (problem, _) = random_problem(
                &rig,
                0,
                &effectors,
                &base,
                RandomSettings::default(),
                &mut rng,
            );
            let ws = ws.get_or_insert_with(|| Workspace::new(&rig.skeleton, &problem));
            let mut pose = Pose::rest(&rig.skeleton);
            let report = solve(&rig.skeleton, &problem, &params, &mut pose, ws).unwrap();
            total += 1;
            if report.converged {
                solved += 1;
                // Converged means within 1e-4 × height, measured on the final pose.
                for (t, r) in problem.targets.iter().zip(&report.targets) {
                    let p = position(&rig, &pose, t.node);
                    assert!((p - t.position).length() <= 1e-4 * problem.height + 1e-7);
                    assert!((r.achieved - p).length() < 1e-5 * problem.height);
                }
            }
            assert!(pose
                .locals
                .iter()
                .all(|l| l.rotation.is_finite() && l.translation.is_finite()));
        }
    }
    assert_eq!(total, 500);
    assert!(solved * 100 >= total * 99, "dls solved {solved} of {total}");
}

/// Limits on the sample's arms, legs and spine.
fn limited_problem(rig: &Rig) -> IkProblem {
    let mut p = open_problem(rig, 0, true);
    let deg = |d: f32| d.to_radians();
    for side in ["L", "R"] {
        p.limits[node(rig, &format!("forearm.{side}"))] = Some(Limit::Hinge {
            axis: Vec3::Z,
            min: deg(-10.0),
            max: deg(140.0),
        });
        p.limits[node(rig, &format!("shin.{side}"))] = Some(Limit::Hinge {
            axis: Vec3::X,
            min: 0.0,
            max: deg(150.0),
        });
        p.limits[node(rig, &format!("upper_arm.{side}"))] = Some(Limit::Cone {
            axis: Vec3::X,
            max_swing: deg(80.0),
            twist_min: deg(-45.0),
            twist_max: deg(45.0),
        });
        p.limits[node(rig, &format!("thigh.{side}"))] = Some(Limit::Cone {
            axis: Vec3::NEG_Y,
            max_swing: deg(90.0),
            twist_min: deg(-30.0),
            twist_max: deg(30.0),
        });
    }
    for spine in ["spine", "chest", "upper_chest"] {
        p.limits[node(rig, spine)] = Some(Limit::Euler {
            order: rigpose::model::rotation::EulerOrder::XYZ,
            min: Vec3::new(deg(-20.0), deg(-15.0), deg(-10.0)),
            max: Vec3::new(deg(30.0), deg(15.0), deg(10.0)),
        });
    }
    p
}

#[test]
fn limits_hold_in_every_output_of_every_solver() {
    let rig = sample();
    let base = limited_problem(&rig);
    let effectors = end_effectors(&rig, 0);
    for solver in SolverKind::ALL {
        let mut base = base.clone();
        if solver == SolverKind::TwoBone {
            base.root = None;
        }
        let mut rng = SplitMix64::new(99);
        for case in 0..8 {
            // Wide random targets: some unreachable within the limits.
            let settings = RandomSettings {
                max_angle: 1.6,
                root_offset: 0.2,
            };
            let (problem, _) = random_problem(
                &rig,
                0,
                &effectors,
                &open_problem(&rig, 0, base.root.is_some()),
                settings,
                &mut rng,
            );
            let problem = IkProblem {
                targets: problem.targets,
                ..base.clone()
            };
            let mut ws = Workspace::new(&rig.skeleton, &problem);
            let mut pose = Pose::rest(&rig.skeleton);
            let params = IkParams {
                solver,
                ..Default::default()
            };
            let report = solve(&rig.skeleton, &problem, &params, &mut pose, &mut ws);
            let Ok(report) = report else { continue };
            assert!(report.targets.iter().all(|t| t.error.is_finite()));
            for (j, limit) in problem.limits.iter().enumerate() {
                let Some(limit) = limit else { continue };
                let offset = problem.rest_rotations[j].inverse() * pose.locals[j].rotation;
                assert!(
                    limit.holds(offset, 1e-3),
                    "{solver:?} case {case}: {} violates {limit:?}",
                    rig.skeleton.name(j)
                );
            }
        }
    }
}

/// Sum of rotation angles between two poses.
fn distance(a: &Pose, b: &Pose) -> f32 {
    a.locals
        .iter()
        .zip(&b.locals)
        .map(|(x, y)| {
            x.rotation.angle_between(y.rotation) + (x.translation - y.translation).length()
        })
        .sum()
}

fn hand_target(rig: &Rig, offset: Vec3) -> Target {
    let hand = node(rig, "hand.L");
    Target {
        node: hand,
        position: position(rig, &Pose::rest(&rig.skeleton), hand) + offset,
        rotation: None,
        weight: 1.0,
        rotation_weight: 0.1,
    }
}

#[test]
fn more_regularization_changes_the_pose_less() {
    let rig = sample();
    let mut problem = open_problem(&rig, 0, false);
    problem.targets = vec![hand_target(&rig, Vec3::new(-0.2, -0.3, 0.25))];
    let rest = Pose::rest(&rig.skeleton);
    let mut ws = Workspace::new(&rig.skeleton, &problem);
    for mode in [Regularization::Penalty, Regularization::NullSpace] {
        let mut moved = Vec::new();
        for lambda in [0.0, 0.01, 0.1] {
            let params = IkParams {
                regularization: lambda,
                mode,
                ..Default::default()
            };
            let mut pose = rest.clone();
            let report = solve(&rig.skeleton, &problem, &params, &mut pose, &mut ws).unwrap();
            if mode == Regularization::NullSpace {
                assert!(
                    report.converged,
                    "null-space regularisation {lambda} kept a reachable target from being reached"
                );
            }
            moved.push(distance(&pose, &rest));
        }
        match mode {
            // The plain penalty trades accuracy for staying close: strictly less motion.
            Regularization::Penalty => assert!(
                moved[0] > moved[1] && moved[1] > moved[2],
                "{mode:?}: {moved:?}"
            ),
            // From θ_ref the damped steps are already the least-change solution; the pull must
            // not make it move more.
            Regularization::NullSpace => {
                assert!(moved[2] <= moved[0] * 1.02, "{mode:?}: {moved:?}")
            }
        }
    }
}

#[test]
fn locked_joints_stay_put_and_stiff_joints_move_less() {
    let rig = sample();
    let mut problem = open_problem(&rig, 0, false);
    problem.targets = vec![hand_target(&rig, Vec3::new(-0.25, 0.2, 0.3))];
    let rest = Pose::rest(&rig.skeleton);
    let mut ws = Workspace::new(&rig.skeleton, &problem);
    let params = IkParams::default();
    let mut free = rest.clone();
    solve(&rig.skeleton, &problem, &params, &mut free, &mut ws).unwrap();
    let chest = node(&rig, "chest");
    assert!(
        free.locals[chest]
            .rotation
            .angle_between(rest.locals[chest].rotation)
            > 1e-3,
        "the chest should help when free"
    );

    let mut locked = problem.clone();
    for name in ["chest", "spine", "upper_chest"] {
        locked.locked[node(&rig, name)] = true;
    }
    let mut ws = Workspace::new(&rig.skeleton, &locked);
    let mut pose = rest.clone();
    let report = solve(&rig.skeleton, &locked, &params, &mut pose, &mut ws).unwrap();
    assert!(report.converged);
    for name in ["chest", "spine", "upper_chest"] {
        assert_eq!(
            pose.locals[node(&rig, name)],
            rest.locals[node(&rig, name)],
            "{name} moved while locked"
        );
    }

    let mut stiff = problem.clone();
    stiff.stiffness[chest] = 50.0;
    let mut ws = Workspace::new(&rig.skeleton, &stiff);
    let mut pose = rest.clone();
    assert!(
        solve(&rig.skeleton, &stiff, &params, &mut pose, &mut ws)
            .unwrap()
            .converged
    );
    let angle = |p: &Pose| {
        p.locals[chest]
            .rotation
            .angle_between(rest.locals[chest].rotation)
    };
    assert!(
        angle(&pose) < 0.5 * angle(&free),
        "stiff chest moved {} vs free {}",
        angle(&pose),
        angle(&free)
    );
}

#[test]
fn every_solver_reaches_single_chain_targets() {
    let rig = sample();
    let upper = node(&rig, "upper_arm.L");
    let fore = node(&rig, "forearm.L");
    let hand = node(&rig, "hand.L");
    let mut rng = SplitMix64::new(5);
    for solver in SolverKind::ALL {
        let params = IkParams {
            solver,
            max_iterations: if solver == SolverKind::Jt { 2000 } else { 200 },
            ..Default::default()
        };
        let mut reached = 0;
        let cases = 20;
        for _ in 0..cases {
            // Bend only the arm: the two-bone solver's own chain, reachable by all.
            let mut goal_pose = Pose::rest(&rig.skeleton);
            goal_pose.locals[upper].rotation =
                Quat::from_axis_angle(rng.direction(), rng.range(0.2, 1.2));
            goal_pose.locals[fore].rotation = Quat::from_rotation_z(rng.range(0.3, 1.8));
            let mut problem = open_problem(&rig, 0, false);
            problem.targets = vec![Target {
                node: hand,
                position: position(&rig, &goal_pose, hand),
                rotation: None,
                weight: 1.0,
                rotation_weight: 0.1,
            }];
            let mut ws = Workspace::new(&rig.skeleton, &problem);
            let mut pose = Pose::rest(&rig.skeleton);
            let report = solve(&rig.skeleton, &problem, &params, &mut pose, &mut ws).unwrap();
            reached += report.converged as usize;
        }
        assert!(
            reached * 100 >= cases * 95,
            "{solver:?} reached {reached} of {cases}"
        );
    }
}

#[test]
fn unreachable_targets_straighten_the_limb_toward_them_without_nan() {
    let rig = sample();
    let (upper, hand) = (node(&rig, "upper_arm.L"), node(&rig, "hand.L"));
    let goal = Vec3::new(3.0, 2.5, 1.0);
    let mut problem = open_problem(&rig, 0, false);
    for name in [
        "root",
        "hips",
        "spine",
        "chest",
        "upper_chest",
        "shoulder.L",
    ] {
        problem.locked[node(&rig, name)] = true;
    }
    problem.targets = vec![Target {
        node: hand,
        position: goal,
        rotation: None,
        weight: 1.0,
        rotation_weight: 0.1,
    }];
    // Gauss–Newton has no adaptive damping and may stop short near the singularity (documented).
    for solver in [
        SolverKind::Dls,
        SolverKind::Ccd,
        SolverKind::Fabrik,
        SolverKind::TwoBone,
    ] {
        let mut ws = Workspace::new(&rig.skeleton, &problem);
        let mut pose = Pose::rest(&rig.skeleton);
        // Start bent, so straightening is the solver's work.
        pose.locals[node(&rig, "forearm.L")].rotation = Quat::from_rotation_z(1.0);
        let report = solve(
            &rig.skeleton,
            &problem,
            &IkParams {
                solver,
                ..Default::default()
            },
            &mut pose,
            &mut ws,
        )
        .unwrap();
        assert!(!report.converged);
        assert_ne!(report.stop_reason, rigpose::ik::StopReason::Reached);
        let (pu, ph) = (position(&rig, &pose, upper), position(&rig, &pose, hand));
        let along = (ph - pu).normalize().dot((goal - pu).normalize());
        assert!(
            along > 0.999,
            "{solver:?}: the arm points {along} toward the goal"
        );
        let rest = Pose::rest(&rig.skeleton);
        let reach = (position(&rig, &rest, hand) - position(&rig, &rest, upper)).length();
        assert!(
            (ph - pu).length() > 0.995 * reach,
            "{solver:?}: the arm is not straight"
        );
    }
}
