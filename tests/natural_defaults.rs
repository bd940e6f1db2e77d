//! "Natural by default" on rigs that are not ours: on every rig of the corpus (one to five
//! spine joints, unmapped intermediate trunk joints, twist and helper bones, Z-up, centimetres,
//! bones along X or Y), one reachable hand target moves the arm, not the trunk, and a look-at
//! within the neck's range turns the head and neck, not the body, as read back from the
//! written files.

mod common;

use std::path::Path;

use common::corpus::{axis, corpus};
use common::run_rigpose;
use glam::{Quat, Vec3};
use serde_json::Value;

/// Every joint's world position and rotation in `model` (or in its pose by `args`).
fn joints(model: &Path, args: &[&str]) -> Vec<(String, Vec3, Quat)> {
    let run = run_rigpose(&[&["inspect", model.to_str().unwrap(), "--json"], args].concat());
    assert_eq!(run.code, 0, "{}", run.stderr);
    let report: Value = serde_json::from_str(&run.stdout).unwrap();
    report["skins"][0]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| {
            let f = |v: &Value, k: usize| v[k].as_f64().unwrap() as f32;
            let p = &j["world_position"];
            let r = &j["world_rotation"];
            (
                j["name"].as_str().unwrap().to_string(),
                Vec3::new(f(p, 0), f(p, 1), f(p, 2)),
                Quat::from_xyzw(f(r, 0), f(r, 1), f(r, 2), f(r, 3)),
            )
        })
        .collect()
}

/// The joints from `top`'s parent down to `bottom` (inclusive): the trunk between hips and neck.
fn trunk(model: &Path, bottom: &str, top: &str) -> Vec<String> {
    let run = run_rigpose(&["inspect", model.to_str().unwrap(), "--json"]);
    let report: Value = serde_json::from_str(&run.stdout).unwrap();
    let list = report["skins"][0]["joints"].as_array().unwrap().clone();
    let index = |name: &str| list.iter().position(|j| j["name"] == name).unwrap();
    let mut out = Vec::new();
    let mut j = list[index(top)]["parent"].as_u64().map(|p| p as usize);
    while let Some(k) = j {
        out.push(list[k]["name"].as_str().unwrap().to_string());
        if list[k]["name"] == bottom {
            break;
        }
        j = list[k]["parent"].as_u64().map(|p| p as usize);
    }
    out
}

fn turn_degrees(a: Quat, b: Quat) -> f32 {
    let d = b * a.inverse();
    (2.0 * d.xyz().length().atan2(d.w.abs())).to_degrees()
}

#[test]
fn a_hand_target_moves_the_arm_not_the_trunk_on_every_rig() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for rig in corpus() {
        let t = &rig.truth;
        let h = t["height"].as_f64().unwrap() as f32;
        let (up, front) = (
            axis(t["up"].as_str().unwrap()),
            axis(t["front"].as_str().unwrap()),
        );
        let bone = |b: &str| t["humanoid"][b].as_str().unwrap().to_string();
        let rest = joints(&rig.model, &[]);
        let at = |list: &[(String, Vec3, Quat)], name: &str| {
            list.iter().find(|j| j.0 == name).cloned().unwrap()
        };
        let hand = bone("leftHand");
        // Up 0.12 h and forward 0.15 h from the rest, kept within 90% of the arm's reach from
        // the shoulder (a T-pose arm is straight already), so the arm alone can reach it.
        let (shoulder, elbow) = (
            at(&rest, &bone("leftUpperArm")).1,
            at(&rest, &bone("leftLowerArm")).1,
        );
        let reach = (elbow - shoulder).length() + (at(&rest, &hand).1 - elbow).length();
        let mut goal = at(&rest, &hand).1 + up * (0.12 * h) + front * (0.15 * h);
        if (goal - shoulder).length() > 0.9 * reach {
            goal = shoulder + (goal - shoulder).normalize() * 0.9 * reach;
        }
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("posed.glb");
        let target = format!("{hand}={},{},{}", goal.x, goal.y, goal.z);
        let run = run_rigpose(&[
            "pose",
            rig.model.to_str().unwrap(),
            "--humanoid",
            rig.map.to_str().unwrap(),
            "--target",
            &target,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(run.code, 0, "{}: {}", rig.name, run.stderr);
        let posed = joints(&out, &[]);
        let reached = (at(&posed, &hand).1 - goal).length() / h;
        let top = t["humanoid"]
            .get("neck")
            .map_or_else(|| bone("head"), |n| n.as_str().unwrap().to_string());
        let trunk_joints = trunk(&rig.model, &bone("hips"), &top);
        let (worst_turn, worst_joint) = trunk_joints
            .iter()
            .map(|j| (turn_degrees(at(&rest, j).2, at(&posed, j).2), j.clone()))
            .fold(
                (0.0f32, String::new()),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        let others = ["rightHand", "leftFoot", "rightFoot", "head"];
        let (worst_move, worst_effector) = others
            .iter()
            .map(|b| {
                let j = bone(b);
                (
                    (at(&posed, &j).1 - at(&rest, &j).1).length() / h,
                    b.to_string(),
                )
            })
            .fold(
                (0.0f32, String::new()),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        let line = format!(
            "{}: {} trunk joints, worst turn {worst_turn:.2}° ({worst_joint}), other effectors {:.3}% ({worst_effector}), target missed by {:.4}%",
            rig.name,
            trunk_joints.len(),
            100.0 * worst_move,
            100.0 * reached
        );
        if worst_turn >= 5.0 || worst_move >= 0.01 || reached > 1e-3 {
            failures.push(line.clone());
        }
        report.push(line);
    }
    println!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_look_at_within_the_necks_range_turns_the_head_and_neck_only() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for rig in corpus() {
        let t = &rig.truth;
        let h = t["height"].as_f64().unwrap() as f32;
        let (up, front) = (
            axis(t["up"].as_str().unwrap()),
            axis(t["front"].as_str().unwrap()),
        );
        let bone = |b: &str| t["humanoid"][b].as_str().unwrap().to_string();
        let rest = joints(&rig.model, &[]);
        let at = |list: &[(String, Vec3, Quat)], name: &str| {
            list.iter().find(|j| j.0 == name).cloned().unwrap()
        };
        let head = bone("head");
        // A point a height away, 30° to the character's left and 10° up.
        let look = Quat::from_axis_angle(up, 30f32.to_radians())
            * Quat::from_axis_angle(up.cross(front).normalize(), (-10f32).to_radians())
            * front;
        let goal = at(&rest, &head).1 + look * h;
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("look.glb");
        let run = run_rigpose(&[
            "pose",
            rig.model.to_str().unwrap(),
            "--humanoid",
            rig.map.to_str().unwrap(),
            "--look-at",
            &format!("{head}={},{},{}", goal.x, goal.y, goal.z),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(run.code, 0, "{}: {}", rig.name, run.stderr);
        let posed = joints(&out, &[]);
        // The head faces the goal: its turn carries the front onto the goal's direction.
        let (_, p, q) = at(&posed, &head);
        let faced = (q * at(&rest, &head).2.inverse()) * front;
        let miss = faced.angle_between((goal - p).normalize()).to_degrees();
        // Nothing below the neck turns: every joint outside the neck's subtree.
        let neck = t["humanoid"]
            .get("neck")
            .map(|n| n.as_str().unwrap().to_string());
        let above: Vec<String> = trunk_subtree(&rig.model, neck.as_deref().unwrap_or(&head));
        let (worst, joint) = rest
            .iter()
            .filter(|j| !above.contains(&j.0))
            .map(|j| (turn_degrees(j.2, at(&posed, &j.0).2), j.0.clone()))
            .fold(
                (0.0f32, String::new()),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        let line = format!(
            "{}: head misses the goal by {miss:.2}°, worst turn below the neck {worst:.3}° ({joint})",
            rig.name
        );
        // The chain stops at the neck, so below it nothing turns at all (the bound is
        // 2°; the trunk's stiffness alone keeps it near 1°, so this asks for the chain).
        if worst > 0.1 || miss > 2.0 {
            failures.push(line.clone());
        }
        report.push(line);
    }
    println!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The names of `top` and every joint below it.
fn trunk_subtree(model: &Path, top: &str) -> Vec<String> {
    let run = run_rigpose(&["inspect", model.to_str().unwrap(), "--json"]);
    let report: Value = serde_json::from_str(&run.stdout).unwrap();
    let list = report["skins"][0]["joints"].as_array().unwrap().clone();
    let parent = |k: usize| list[k]["parent"].as_u64().map(|p| p as usize);
    (0..list.len())
        .filter(|&k| {
            let mut j = Some(k);
            while let Some(a) = j {
                if list[a]["name"] == top {
                    return true;
                }
                j = parent(a);
            }
            false
        })
        .map(|k| list[k]["name"].as_str().unwrap().to_string())
        .collect()
}
