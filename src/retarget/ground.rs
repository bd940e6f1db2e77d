//! Grounding the retargeted root: where each character's floor is, how high the hips stand above
//! it, and where the root travels (`--root`).
//!
//! **Floors.** A character's floor is a height along its up axis (the axis the retargeter
//! works out from the rest pose, snapped to the world's axes). A rig's floor is the lowest point
//! of its rest mesh, or of its rest joints when it has no geometry. A BVH take has no mesh, and
//! its rest (every channel zero) often stands with the hips at the origin while the motion's root
//! positions are absolute, so its floor is estimated from the take: the
//! [`FLOOR_PERCENTILE`] quantile of the per-frame lowest foot joint (foot or toes) over the whole
//! take. A low quantile, not the minimum, so a few frames of a foot glitching through the floor
//! do not sink everything; low enough that a take spending most of its time in the air (jumps)
//! still finds the ground from the frames where a foot is down. The whole take counts whatever
//! range is retargeted, so every clip of one take stands on the same floor.
//!
//! **Hips.** Let `k` be the ratio of the leg lengths (upper leg to lower leg to foot, along the
//! bones, target over source). The hip joints (the upper legs' mid point) stand `k` times as high
//! above the standing ankles as the source's do: `m_t − A_t = k·(m_s − A_s)`, where a
//! character's standing ankle level `A` is its floor plus the height of its ankles above the
//! floor at rest (for a take: above its rest's lowest foot joint). Measuring from the hip joints
//! rather than the hips bone keeps rigs whose hips bone sits high above the legs (CMU's is 10 cm
//! above them) from floating; measuring to the ankles keeps feet of different heights from
//! sinking. The hips travel `k` times the source's horizontal path, turned into target axes
//! ([`RootMode`] chooses where it starts).
//!
//! **On the floor.** Rotations copied onto legs and feet of other proportions do not put the
//! target's feet exactly where the source's are (a longer foot on tiptoe, one source leg longer
//! than the other). So, while the source's lowest foot point is within [`TOUCH_FRACTION`] of its
//! height above its floor, the hips are moved up or down so the target's lowest foot point (the
//! mesh vertices moving with the feet) is as high above its rest level as the source's is,
//! scaled; the correction fades out (smoothly) as the source's feet rise to
//! [`RELEASE_FRACTION`] of its height, where the rule above alone places the hips. A source
//! foot below its floor (mocap toes often dip) puts the target's as far below, scaled, rather
//! than lifting the whole body off the other foot.

use glam::Vec3;
use serde::Serialize;

use super::motion::Motion;
use super::Retargeter;
use crate::humanoid::{HumanBone, Limb, Side};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{instance_geometry, GeometryScratch};
use crate::model::morph::{apply_morphs, MorphedVertices};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::skeleton::Skeleton;

/// The quantile of the per-frame lowest foot joint taken as a take's sole level.
pub const FLOOR_PERCENTILE: f32 = 0.05;

/// A source's feet touch its floor while its lowest foot point is less than this fraction of
/// its height above where it stands (the report's float and penetration are measured on those
/// frames).
pub const TOUCH_FRACTION: f32 = 0.01;

/// The floor correction fades out as the source's lowest foot point rises from
/// [`TOUCH_FRACTION`] to this fraction of its height above where it stands.
pub const RELEASE_FRACTION: f32 = 0.05;

/// At most this many frames of a take are read to estimate its floor (longer takes are read at
/// an even stride).
const FLOOR_FRAMES: usize = 20_000;

/// Where the retargeted hips travel horizontally. Vertically they always follow the grounded
/// rule (the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RootMode {
    /// The source's path, scaled, in target axes (the default).
    #[default]
    Source,
    /// Held over the start position (the first frame's, as [`RootMode::Source`] puts it).
    InPlace,
    /// The source's path, scaled, translated so the first frame's hips are over the world
    /// origin.
    Origin,
}

/// How a floor was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FloorFrom {
    /// The lowest point of the rest mesh.
    RestMesh,
    /// The lowest rest joint (no geometry).
    RestJoints,
    /// Estimated from the take's feet ([`FLOOR_PERCENTILE`]).
    TakeFeet,
}

/// A character's floor, along its up axis, in its own world units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Floor {
    /// The floor's height (world position · up).
    pub height: f32,
    /// How high the lowest foot joint stands above the floor when standing: at rest for a rig,
    /// 0 for a take (whose floor is its lowest foot joints' level).
    pub sole: f32,
    /// How high the ankles (the foot joints) stand above the floor when standing: at rest for a
    /// rig; for a take, its rest's ankles above its rest's lowest foot joint.
    pub ankle: f32,
    /// How the floor was found.
    pub from: FloorFrom,
}

impl Floor {
    /// The height of the soles standing on the floor: `height + sole`.
    pub fn sole_level(&self) -> f32 {
        self.height + self.sole
    }

    /// The height of the ankles standing on the floor: `height + ankle`.
    pub fn ankle_level(&self) -> f32 {
        self.height + self.ankle
    }
}

/// What [`Retargeter::ground`] grounds the source on.
#[derive(Debug, Clone, Copy)]
pub enum SourceGround<'a> {
    /// A rig whose rest stands on its floor (a glTF source): the floor is its rest mesh's
    /// lowest point.
    Rig(&'a Rig),
    /// A take whose floor is estimated from its feet (a BVH source).
    Take(&'a Motion<'a>),
}

/// The lowest `point · up` of `points`, or `None` when there are none.
fn lowest(points: impl IntoIterator<Item = Vec3>, up: Vec3) -> Option<f32> {
    points
        .into_iter()
        .map(|p| p.dot(up))
        .filter(|h| h.is_finite())
        .reduce(f32::min)
}

fn translation(w: &WorldTransforms, n: usize) -> Vec3 {
    Vec3::from(w.matrices[n].translation)
}

/// The lowest of the `nodes` in `w` along `up` (`+∞` when there are none).
pub(crate) fn lowest_node(w: &WorldTransforms, nodes: &[usize], up: Vec3) -> f32 {
    lowest(nodes.iter().map(|&n| translation(w, n)), up).unwrap_or(f32::INFINITY)
}

/// The lowest point of every mesh instance of `rig` in the pose `world`, along `up`.
fn lowest_vertex(rig: &Rig, world: &WorldTransforms, up: Vec3) -> Option<f32> {
    let mut scratch = GeometryScratch::default();
    let mut prims = Vec::new();
    let mut low: Option<f32> = None;
    for inst in &rig.instances {
        instance_geometry(rig, world, inst, &mut scratch, &mut prims);
        for p in &prims {
            if let Some(h) = lowest(p.positions.iter().copied(), up) {
                low = Some(low.map_or(h, |l| l.min(h)));
            }
        }
    }
    low
}

/// The [`FLOOR_PERCENTILE`] quantile, over every frame of `motion` (at most [`FLOOR_FRAMES`],
/// at an even stride), of the lowest of `soles` along `up`; `None` when no frame has one.
fn sole_percentile(motion: &Motion, soles: &[usize], up: Vec3) -> Option<f32> {
    let times = motion.native_times();
    let stride = times.len().div_ceil(FLOOR_FRAMES).max(1);
    let mut pose = Pose::rest(motion.skeleton);
    // Every frame of the take counts, whatever range is retargeted, so a clip of part of a
    // take stands where the whole take does.
    let mut w = WorldTransforms::new(motion.skeleton);
    let mut lows: Vec<f32> = times
        .iter()
        .step_by(stride)
        .filter_map(|&t| {
            motion.pose_at(t, &mut pose);
            forward_kinematics(motion.skeleton, &pose, &mut w);
            Some(lowest_node(&w, soles, up)).filter(|h| h.is_finite())
        })
        .collect();
    if lows.is_empty() {
        return None;
    }
    lows.sort_by(f32::total_cmp);
    let k = ((lows.len() - 1) as f32 * FLOOR_PERCENTILE).round() as usize;
    Some(lows[k.min(lows.len() - 1)])
}

/// A take's floor along `up`, estimated as a retarget estimates its source's: the
/// [`FLOOR_PERCENTILE`] quantile of each frame's lowest foot or toe joint (its lower legs, or
/// upper legs, on a side whose map has no foot; every node when the map has no legs). `None`
/// when the motion has no node at all.
pub fn take_floor(motion: &Motion, up: Vec3) -> Option<f32> {
    let mut soles = Vec::new();
    for side in [Side::Left, Side::Right] {
        let node = |l: Limb| motion.map.get(HumanBone::limb(side, l));
        if let Some(n) = [Limb::Foot, Limb::LowerLeg, Limb::UpperLeg]
            .into_iter()
            .find_map(node)
        {
            soles.push(n);
            soles.extend(node(Limb::Foot).and(node(Limb::Toes)));
        }
    }
    if soles.is_empty() {
        soles.extend(0..motion.skeleton.len());
    }
    sole_percentile(motion, &soles, up)
}

/// The rest world transforms of a skeleton.
fn rest_world(skeleton: &Skeleton) -> WorldTransforms {
    let mut w = WorldTransforms::new(skeleton);
    forward_kinematics(skeleton, &Pose::rest(skeleton), &mut w);
    w
}

/// The floor of a skeleton's rest joints, with the soles `soles` (per side, the ankle first).
pub(crate) fn joints_floor(w: &WorldTransforms, soles: &[Vec<usize>; 2], up: Vec3) -> Floor {
    let height = lowest(w.matrices.iter().map(|m| Vec3::from(m.translation)), up).unwrap_or(0.0);
    let sole = lowest_node(w, &soles.concat(), up);
    let ankles: Vec<f32> = soles
        .iter()
        .filter_map(|s| s.first())
        .map(|&n| translation(w, n).dot(up))
        .collect();
    let ankle = ankles.iter().sum::<f32>() / ankles.len().max(1) as f32;
    let above = |h: f32| if h.is_finite() { h - height } else { 0.0 };
    Floor {
        height,
        sole: above(sole),
        ankle: if ankles.is_empty() { 0.0 } else { above(ankle) },
        from: FloorFrom::RestJoints,
    }
}

/// The extent of the joints of `w` along `up` (at least the smallest positive number).
pub(crate) fn joints_height(w: &WorldTransforms, up: Vec3) -> f32 {
    let pts = || w.matrices.iter().map(|m| Vec3::from(m.translation));
    let lo = lowest(pts(), up).unwrap_or(0.0);
    let hi = lowest(pts(), -up).map_or(0.0, |h| -h);
    (hi - lo).max(f32::MIN_POSITIVE)
}

/// The weight of the floor correction when the source's lowest foot joint is `above` its
/// soles' level, as a fraction of the source's height: 1 up to [`TOUCH_FRACTION`], 0 from
/// [`RELEASE_FRACTION`], smooth between.
fn touch_weight(above: f32) -> f32 {
    let x = ((above - TOUCH_FRACTION) / (RELEASE_FRACTION - TOUCH_FRACTION)).clamp(0.0, 1.0);
    1.0 - x * x * (3.0 - 2.0 * x)
}

/// The floor of a rig's rest pose: its mesh's lowest point (its joints' without geometry).
fn rig_floor(rig: &Rig, soles: &[Vec<usize>; 2], up: Vec3) -> Floor {
    let w = rest_world(&rig.skeleton);
    let joints = joints_floor(&w, soles, up);
    match lowest_vertex(rig, &w, up) {
        Some(height) => Floor {
            height,
            sole: joints.sole_level() - height,
            ankle: joints.ankle_level() - height,
            from: FloorFrom::RestMesh,
        },
        None => joints,
    }
}

impl Retargeter {
    /// The up directions (source, target), each in its own world axes.
    pub fn up(&self) -> (Vec3, Vec3) {
        (self.up_source, self.up_target)
    }

    /// The floors (source, target) the hips are grounded on.
    pub fn floors(&self) -> (Floor, Floor) {
        (self.source_floor, self.target_floor)
    }

    /// The root mode.
    pub fn root(&self) -> RootMode {
        self.root
    }

    /// Grounds the hips on real floors: the target's rest mesh (`target`, the rig the target
    /// skeleton belongs to) and the source's rest mesh or take (module documentation), and
    /// turns on the correction that keeps the target's feet on its floor while the source's
    /// touch. Without this, both floors are their rest joints' and there is no correction.
    pub fn ground(&mut self, source: SourceGround, target: &Rig) {
        self.feet_points = Some(FootPoints::new(target, self.target_feet, self.up_target));
        self.source_feet_points = match source {
            SourceGround::Rig(rig) => Some(FootPoints::new(rig, self.source_feet, self.up_source)),
            SourceGround::Take(_) => None,
        };
        self.target_floor = rig_floor(target, &self.target_soles, self.up_target);
        self.source_floor = match source {
            SourceGround::Rig(rig) => rig_floor(rig, &self.source_soles, self.up_source),
            SourceGround::Take(motion) => match self.take_sole_level(motion) {
                Some(level) => {
                    // The take's ankles stand as high above its soles as in its rest.
                    let rest = joints_floor(
                        &rest_world(motion.skeleton),
                        &self.source_soles,
                        self.up_source,
                    );
                    Floor {
                        height: level,
                        sole: 0.0,
                        ankle: rest.ankle_level() - rest.sole_level(),
                        from: FloorFrom::TakeFeet,
                    }
                }
                None => self.source_floor,
            },
        };
    }

    /// Chooses where the hips travel; `start` is the source hips' world position at the first
    /// frame (see [`Motion::hips_at`]).
    pub fn set_root(&mut self, mode: RootMode, start: Vec3) {
        self.root = mode;
        self.start = start;
    }

    /// The [`FLOOR_PERCENTILE`] quantile of the per-frame lowest sole joint of `motion`.
    fn take_sole_level(&self, motion: &Motion) -> Option<f32> {
        sole_percentile(motion, &self.source_soles.concat(), self.up_source)
    }

    /// Where the target's hips go (target world) when the source's are at `source_hips` and
    /// the mid point of its hip joints (upper legs) at `source_mid` (source world), and the
    /// target's hip joints' mid point is `target_mid` away from its hips (target world).
    pub(crate) fn hips_target(
        &self,
        source_hips: Vec3,
        source_mid: Vec3,
        target_mid: Vec3,
    ) -> Vec3 {
        let (us, ut, k) = (self.up_source, self.up_target, self.hip_scale);
        let flat = |v: Vec3, u: Vec3| v - u * v.dot(u);
        let mid = self.target_floor.ankle_level()
            + k * (source_mid.dot(us) - self.source_floor.ankle_level());
        let height = mid - target_mid.dot(ut);
        let rest = flat(self.target_rest_hips, ut);
        let horizontal = match self.root {
            RootMode::Source => {
                rest + self.frame * (flat(source_hips - self.source_rest_hips, us) * k)
            }
            RootMode::InPlace => {
                rest + self.frame * (flat(self.start - self.source_rest_hips, us) * k)
            }
            RootMode::Origin => self.frame * (flat(source_hips - self.start, us) * k),
        };
        horizontal + ut * height
    }
}

impl Retargeter {
    /// `want` (the hips' grounded position, target world) moved along up so the target's
    /// lowest foot point stands where the source's lowest foot joint does above its soles,
    /// scaled, above the target's rest feet; in full while the source's feet touch its floor,
    /// fading out as they rise ([`touch_weight`]). `hips_now` is where the hips are in `tw`,
    /// the target's pose before the hips move; `sw` is the source's pose.
    pub(crate) fn on_floor(
        &self,
        want: Vec3,
        hips_now: Vec3,
        sw: &WorldTransforms,
        tw: &WorldTransforms,
    ) -> Vec3 {
        let Some(feet) = &self.feet_points else {
            return want;
        };
        let above = self.source_above(sw);
        let weight = touch_weight(above / self.source_height);
        let rest = feet.rest()[0].min(feet.rest()[1]);
        if !(weight > 0.0 && rest.is_finite()) {
            return want;
        }
        let ut = self.up_target;
        let [l, r] = feet.lowest(tw);
        let low = l.min(r) + (want - hips_now).dot(ut);
        let desired = rest + self.hip_scale * above;
        if !low.is_finite() {
            return want;
        }
        want + ut * (weight * (desired - low))
    }
}

impl Retargeter {
    /// How far the source's lowest foot point is above where it stands (source units, in the
    /// pose `sw`): its feet's mesh against their rest when it was grounded on a rig, else its
    /// lowest sole joint against its soles' level.
    pub(crate) fn source_above(&self, sw: &WorldTransforms) -> f32 {
        if let Some(feet) = &self.source_feet_points {
            let ([l, r], [a, b]) = (feet.lowest(sw), feet.rest());
            let (low, rest) = (l.min(r), a.min(b));
            if low.is_finite() && rest.is_finite() {
                return low - rest;
            }
        }
        lowest_node(sw, &self.source_sole_nodes, self.up_source) - self.source_floor.sole_level()
    }
}

impl Motion<'_> {
    /// The world position of the source's hips at `time`, or `None` when it maps no hips.
    pub fn hips_at(&self, time: f32) -> Option<Vec3> {
        let hips = self.map.get(HumanBone::Hips)?;
        let mut pose = Pose::rest(self.skeleton);
        self.pose_at(time, &mut pose);
        let mut w = WorldTransforms::new(self.skeleton);
        forward_kinematics(self.skeleton, &pose, &mut w);
        Some(translation(&w, hips))
    }
}

/// One vertex of a target foot: per joint (or node) that moves it, the node, the weight and the
/// vertex in that node's space (the inverse bind matrix applied), so skinning it is a weighted
/// sum of transformed points.
#[derive(Debug, Clone)]
struct FootVertex {
    side: usize,
    terms: Vec<(usize, f32, Vec3)>,
}

/// The points that stand for a target's feet: the mesh vertices that move mostly with a foot
/// (the foot joint or a joint under it, or a mesh under the foot), or the foot joints
/// themselves when no vertex does.
#[derive(Debug, Clone)]
pub(crate) struct FootPoints {
    vertices: Vec<FootVertex>,
    /// Per side, the nodes used when that side has no vertex.
    joints: [Vec<usize>; 2],
    has_vertices: [bool; 2],
    /// Per side, the lowest point at rest (`+∞` without a foot).
    rest: [f32; 2],
    up: Vec3,
}

impl FootPoints {
    /// The foot points of `rig`, whose feet (per side, left then right) are the subtrees of
    /// the nodes `feet` (`None`: no such foot), with `up` its up direction. Vertices carry the
    /// file's morph weights (retargeted clips animate none).
    pub(crate) fn new(rig: &Rig, feet: [Option<usize>; 2], up: Vec3) -> FootPoints {
        let s = &rig.skeleton;
        let side_of = |node: usize| {
            feet.iter()
                .position(|f| f.is_some_and(|f| s.is_ancestor_or_self(f, node)))
        };
        let mut vertices = Vec::new();
        let mut morphed = MorphedVertices::default();
        for inst in &rig.instances {
            let mesh = &rig.meshes[inst.mesh];
            let weights = rig.default_morph_weights(inst);
            for prim in &mesh.primitives {
                let positions =
                    if apply_morphs(&prim.positions, None, &prim.targets, weights, &mut morphed) {
                        morphed.positions.as_slice()
                    } else {
                        prim.positions.as_slice()
                    };
                match (inst.skin, &prim.influences) {
                    (Some(skin), Some(infl)) => {
                        let skin = &rig.skins[skin];
                        let mut unweighted = vec![false; positions.len()];
                        for &v in &infl.unweighted {
                            if let Some(u) = unweighted.get_mut(v as usize) {
                                *u = true;
                            }
                        }
                        for (v, &p) in positions.iter().enumerate() {
                            if unweighted[v] {
                                continue;
                            }
                            let influences = infl
                                .sets
                                .iter()
                                .flat_map(|set| set.joints[v].iter().zip(&set.weights[v]))
                                .filter(|(_, &w)| w > 0.0);
                            let Some(dominant) = influences
                                .clone()
                                .max_by(|a, b| a.1.total_cmp(b.1))
                                .and_then(|(&j, _)| skin.joints.get(j as usize))
                            else {
                                continue;
                            };
                            let Some(side) = side_of(*dominant) else {
                                continue;
                            };
                            let terms = influences
                                .filter_map(|(&j, &w)| {
                                    let j = j as usize;
                                    Some((
                                        *skin.joints.get(j)?,
                                        w,
                                        skin.inverse_bind.get(j)?.transform_point3(p),
                                    ))
                                })
                                .collect();
                            vertices.push(FootVertex { side, terms });
                        }
                    }
                    (None, _) => {
                        if let Some(side) = side_of(inst.node) {
                            vertices.extend(positions.iter().map(|&p| FootVertex {
                                side,
                                terms: vec![(inst.node, 1.0, p)],
                            }));
                        }
                    }
                    _ => {}
                }
            }
        }
        let joints = feet.map(|f| f.map_or(Vec::new(), |f| (f..s.subtree_end(f)).collect()));
        let has_vertices = [0, 1].map(|k| vertices.iter().any(|v| v.side == k));
        let mut points = FootPoints {
            vertices,
            joints,
            has_vertices,
            rest: [f32::INFINITY; 2],
            up,
        };
        points.rest = points.lowest(&rest_world(s));
        points
    }

    /// Per side, the lowest point at rest.
    pub(crate) fn rest(&self) -> [f32; 2] {
        self.rest
    }

    /// Per side, the lowest foot point in the pose `world` (`+∞` without that foot).
    pub(crate) fn lowest(&self, world: &WorldTransforms) -> [f32; 2] {
        let mut low = [f32::INFINITY; 2];
        for v in &self.vertices {
            let p: Vec3 = v
                .terms
                .iter()
                .map(|&(node, w, q)| world.matrices[node].transform_point3(q) * w)
                .sum();
            let h = p.dot(self.up);
            if h < low[v.side] {
                low[v.side] = h;
            }
        }
        for ((low, has), joints) in low.iter_mut().zip(self.has_vertices).zip(&self.joints) {
            if !has {
                *low = lowest_node(world, joints, self.up);
            }
        }
        low
    }
}

/// How well the retargeted clip stands on the target's floor.
#[derive(Debug, Clone, Serialize)]
pub struct GroundReport {
    /// Where the hips travel.
    pub root: RootMode,
    /// The factor applied to the hips' height above the soles and to their horizontal travel:
    /// the ratio of the leg lengths (target / source).
    pub scale: f32,
    /// The source's up direction (source world axes).
    pub source_up: [f32; 3],
    /// The target's up direction.
    pub target_up: [f32; 3],
    /// The source's floor.
    pub source_floor: Floor,
    /// The target's floor.
    pub target_floor: Floor,
    /// The target's rest height along its up axis (the mesh's extent, or the joints').
    pub target_height: f32,
    /// Frames where the source's feet touch its floor (its lowest foot joint within
    /// [`TOUCH_FRACTION`] of its height of its sole level).
    pub touching_frames: usize,
    /// The highest the target's lowest foot point gets above where it stands at rest, over
    /// those frames, in target units (0 when it never floats).
    pub worst_float: f32,
    /// The deepest it gets below, in target units (0 when it never sinks).
    pub worst_penetration: f32,
    /// [`GroundReport::worst_float`] as a fraction of the target's height.
    pub worst_float_fraction: f32,
    /// [`GroundReport::worst_penetration`] as a fraction of the target's height.
    pub worst_penetration_fraction: f32,
}

/// The extent of a rig's rest pose along `up` (mesh, or joints without geometry).
fn rest_height(rig: &Rig, up: Vec3) -> f32 {
    let w = rest_world(&rig.skeleton);
    let low = lowest_vertex(rig, &w, up);
    let high = lowest_vertex(rig, &w, -up).map(|h| -h);
    let (low, high) = match (low, high) {
        (Some(l), Some(h)) => (l, h),
        _ => {
            let pts = || w.matrices.iter().map(|m| Vec3::from(m.translation));
            (
                lowest(pts(), up).unwrap_or(0.0),
                lowest(pts(), -up).map_or(0.0, |h| -h),
            )
        }
    };
    let h = high - low;
    if h > 0.0 && h.is_finite() {
        h
    } else {
        1.0
    }
}

/// Measures how the target's feet stand on its floor in `poses` (the target's, at `times` of
/// `source`) while the source's feet touch the source's floor. `target` is the rig the
/// retargeter was grounded on ([`Retargeter::ground`]), if it was.
pub fn ground_report(
    retargeter: &Retargeter,
    source: &Motion,
    target: &Rig,
    times: &[f32],
    poses: &[Pose],
) -> GroundReport {
    let r = retargeter;
    // The grounded retargeter's feet are `target`'s; others are found here.
    let found;
    let feet = match &r.feet_points {
        Some(feet) => feet,
        None => {
            found = FootPoints::new(target, r.target_feet, r.up_target);
            &found
        }
    };
    let rest = feet.rest()[0].min(feet.rest()[1]);
    let touch = TOUCH_FRACTION * r.source_height;
    let mut sp = Pose::rest(source.skeleton);
    let mut sw = WorldTransforms::new(source.skeleton);
    let mut tw = WorldTransforms::new(&target.skeleton);
    let (mut touching, mut float, mut sink) = (0, 0.0f32, 0.0f32);
    for (&t, pose) in times.iter().zip(poses) {
        source.pose_at(t, &mut sp);
        forward_kinematics(source.skeleton, &sp, &mut sw);
        if r.source_above(&sw) > touch {
            continue;
        }
        touching += 1;
        forward_kinematics(&target.skeleton, pose, &mut tw);
        let [l, rt] = feet.lowest(&tw);
        let d = l.min(rt) - rest;
        if d.is_finite() {
            float = float.max(d);
            sink = sink.max(-d);
        }
    }
    let height = rest_height(target, r.up_target);
    GroundReport {
        root: r.root,
        scale: r.hip_scale,
        source_up: r.up_source.to_array(),
        target_up: r.up_target.to_array(),
        source_floor: r.source_floor,
        target_floor: r.target_floor,
        target_height: height,
        touching_frames: touching,
        worst_float: float,
        worst_penetration: sink,
        worst_float_fraction: float / height,
        worst_penetration_fraction: sink / height,
    }
}
