//! Humanoid rigs: a height no human has (a unit slip), required bones the map lacks or only
//! guessed, and left and right bones whose lengths or weights differ.

use super::context::SkinContext;
use super::finding::{Finding, Place, Severity};
use crate::humanoid::{HumanBone, Side};

pub(super) const UNITS: &str = "units-height";
pub(super) const BONE_MISSING: &str = "humanoid-bone-missing";
pub(super) const BONE_GUESSED: &str = "humanoid-bone-guessed";
pub(super) const SYMMETRY_LENGTH: &str = "symmetry-bone-length";
pub(super) const SYMMETRY_WEIGHTS: &str = "symmetry-weights";

/// Human heights, in metres (glTF's unit): from a toddler to the tallest people.
const HUMAN: (f32, f32) = (0.5, 2.5);
/// How far outside the human range a height must be to be a unit slip rather than a giant
/// or a figurine.
const UNIT_SLIP: f32 = 10.0;
/// Left and right lengths or weights differing by more than this (relative to the larger)
/// are reported.
const SYMMETRY: f32 = 0.02;
/// Bones shorter than this × the height are too short to compare.
const SHORTEST: f32 = 1e-3;
/// Joints whose weights cover less than this share of the skin's surface are too light to
/// compare.
const LIGHTEST: f64 = 1e-5;

/// Runs the humanoid checks when the skin is linted as a humanoid.
pub(super) fn check(ctx: &SkinContext, out: &mut Vec<Finding>) {
    let Some(map) = &ctx.map else {
        return;
    };
    units(ctx, out);
    let gaps = map.gaps();
    for bone in gaps.not_found {
        out.push(Finding {
            code: BONE_MISSING,
            severity: Severity::Warning,
            place: Place::Bone {
                skin: ctx.skin,
                bone: bone.name(),
            },
            json_path: format!("/skins/{}", ctx.skin),
            message: format!(
                "no joint of the skin is the required humanoid bone {}: retargeting, @{} in pose files and the humanoid frame cannot use it",
                bone.name(),
                bone.name()
            ),
        });
    }
    for bone in gaps.guessed {
        let Some(node) = map.get(bone) else { continue };
        out.push(Finding {
            code: BONE_GUESSED,
            severity: Severity::Warning,
            place: ctx.node_place(node),
            json_path: format!("/nodes/{}", ctx.source(node)),
            message: format!(
                "the joint is only guessed to be the required humanoid bone {} (from where it sits next to named joints): retargeting moves it as that bone",
                bone.name()
            ),
        });
    }
    lengths(ctx, out);
    weights(ctx, out);
}

fn units(ctx: &SkinContext, out: &mut Vec<Finding>) {
    let h = ctx.height;
    let (lo, hi) = HUMAN;
    if h >= lo / UNIT_SLIP && h <= hi * UNIT_SLIP {
        return;
    }
    let s = &ctx.rig.skeleton;
    let mut top = ctx.rig.skins[ctx.skin]
        .root
        .unwrap_or(ctx.rig.skins[ctx.skin].joints[0]);
    while let Some(p) = s.parent(top) {
        top = p;
    }
    // Against a 1.75 m human: the unit it was likely modelled in, and the factor.
    let factor = h / 1.75;
    let unit = [
        (100.0, "centimetres"),
        (1000.0, "millimetres"),
        (39.37, "inches"),
        (0.001, "kilometres"),
    ]
    .into_iter()
    .find(|(f, _)| (factor / f).ln().abs() < 0.7);
    let factor = unit.map_or(factor, |(f, _)| f);
    let unit = unit.map_or(String::new(), |(_, u)| {
        format!("; it looks modelled in {u}")
    });
    let size = if factor > 1.0 {
        format!("about {factor:.4}× too large")
    } else {
        format!("about {:.4}× too small", 1.0 / factor)
    };
    out.push(Finding {
        code: UNITS,
        severity: Severity::Error,
        place: ctx.node_place(top),
        json_path: format!("/nodes/{}", ctx.source(top)),
        message: format!(
            "the humanoid is {h:.4} tall in the file's units, which glTF defines as metres: more than {UNIT_SLIP}× outside a human's {lo}..{hi} m{unit}; viewers that place it among other models, AR and engines show it {size}"
        ),
    });
}

/// The sided bones and their one child in the VRM hierarchy (limb and finger segments).
fn segments() -> impl Iterator<Item = (HumanBone, HumanBone)> {
    HumanBone::ALL
        .iter()
        .copied()
        .filter(|b| b.side() == Some(Side::Left))
        .filter_map(|b| {
            let mut children = HumanBone::ALL.iter().filter(|c| c.parent() == Some(b));
            match (children.next(), children.next()) {
                (Some(&c), None) => Some((b, c)),
                _ => None,
            }
        })
}

fn lengths(ctx: &SkinContext, out: &mut Vec<Finding>) {
    for (b, c) in segments() {
        let ends = (
            ctx.bone_joint(b),
            ctx.bone_joint(c),
            ctx.bone_joint(b.mirror()),
            ctx.bone_joint(c.mirror()),
        );
        let (Some(lb), Some(lc), Some(rb), Some(rc)) = ends else {
            continue;
        };
        let left = (ctx.joint_pos[lc] - ctx.joint_pos[lb]).length();
        let right = (ctx.joint_pos[rc] - ctx.joint_pos[rb]).length();
        let longer = left.max(right);
        if longer < SHORTEST * ctx.height || (left - right).abs() <= SYMMETRY * longer {
            continue;
        }
        let node = ctx.joint_node(lb);
        out.push(Finding {
            code: SYMMETRY_LENGTH,
            severity: Severity::Warning,
            place: ctx.node_place(node),
            json_path: format!("/nodes/{}", ctx.source(node)),
            message: format!(
                "the {} bone is {left:.4} long (to {}) and the {} bone {right:.4}: {:.1}% apart; mirroring a pose and retargeting place the shorter limb's end off",
                b.name(),
                c.name(),
                b.mirror().name(),
                100.0 * (left - right).abs() / longer
            ),
        });
    }
}

/// Each joint's weight integrated over the skin's surface as modelled (∫ w dA over the bind
/// positions, morph targets aside, each vertex standing for a third of its triangles): the
/// same for mirrored joints of a mirrored rig however the two sides are tessellated.
/// Primitives without triangles count each vertex as area 1.
fn surface_weights(ctx: &SkinContext) -> Vec<f64> {
    let n = ctx.rig.skins[ctx.skin].joints.len();
    let mut total = vec![0.0f64; n];
    for (mesh, _) in &ctx.meshes {
        for prim in &ctx.rig.meshes[*mesh].primitives {
            let rest = &prim.positions;
            let Some(infl) = &prim.influences else {
                continue;
            };
            let mut area = vec![0.0f64; prim.positions.len()];
            if prim.triangles.is_empty() {
                area.fill(1.0);
            }
            for t in &prim.triangles {
                let [a, b, c] = t.map(|i| rest[i as usize].as_dvec3());
                let third = (b - a).cross(c - a).length() / 6.0;
                for i in t {
                    area[*i as usize] += third;
                }
            }
            for set in &infl.sets {
                for ((js, ws), a) in set.joints.iter().zip(&set.weights).zip(&area) {
                    for (&j, &w) in js.iter().zip(ws) {
                        if let Some(t) = total.get_mut(j as usize) {
                            *t += f64::from(w) * a;
                        }
                    }
                }
            }
        }
    }
    total
}

fn weights(ctx: &SkinContext, out: &mut Vec<Finding>) {
    let total = surface_weights(ctx);
    let lightest = LIGHTEST * total.iter().sum::<f64>();
    for &b in HumanBone::ALL
        .iter()
        .filter(|b| b.side() == Some(Side::Left))
    {
        let (Some(l), Some(r)) = (ctx.bone_joint(b), ctx.bone_joint(b.mirror())) else {
            continue;
        };
        let (left, right) = (total[l], total[r]);
        let heavier = left.max(right);
        if heavier < lightest || (left - right).abs() <= f64::from(SYMMETRY) * heavier {
            continue;
        }
        let node = ctx.joint_node(l);
        out.push(Finding {
            code: SYMMETRY_WEIGHTS,
            severity: Severity::Warning,
            place: ctx.node_place(node),
            json_path: format!("/skins/{}/joints/{l}", ctx.skin),
            message: format!(
                "the {} joint's weights cover {left:.4e} of the surface and the {} joint's {right:.4e} (weight × area): {:.1}% apart; the two sides bend differently under a mirrored pose",
                b.name(),
                b.mirror().name(),
                100.0 * (left - right).abs() / heavier
            ),
        });
    }
}
