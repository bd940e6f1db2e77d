// retarget-check.mjs FILE --animation NAME --bvh TAKE.bvh --take-truth TAKES.json
//     --rig-truth RIG.truth.json --frames F1,F2,... [--start F] [--floor-bar 0.02] [--angle-bar 3]
//
// Checks a clip retargeted from a BVH take onto a rig with readers that are not rigpose's:
// three.js plays the clip (GLTFLoader, AnimationMixer.setTime, updateMatrixWorld) and skins the
// mesh on the CPU (SkinnedMesh.applyBoneTransform per vertex, then the mesh's matrixWorld), and
// the take is read and posed by this script's own BVH parser and forward kinematics. At each
// BVH frame F (clip time (F − start) × frame time):
//   - floor: while the take's feet are on its floor (its lowest foot or toe joint within 1.5%
//     of its height of the median of that lowest point over its first second), the lowest
//     skinned vertex of the rig's feet (vertices whose strongest influence is a foot or toes
//     joint or one below them) against the lowest vertex of the rest mesh, as a fraction of
//     the rest mesh's height;
//   - directions: upper arms, forearms, thighs, shins, the spine (to the next trunk bone the
//     rig maps) and the neck, from the rig's joints against the take's, each in its own
//     humanoid frame (left, up, front: the rig's truth and the take's truth give them).
// The humanoid joints of both sides come from the truth files, not from rigpose's detection.
//
// Output: {"floor":{"rest_lowest","height","down","worst","worst_frame","take_there"},
// "directions":{"worst","limb","frame","compared"},"frames"}. Exit 0 within the bars (2% and
// 3°, with at least 10 frames with the feet down), 1 outside, 2 on bad input.
import path from 'node:path';
import { AnimationMixer, LoopOnce, Quaternion, Vector3 } from 'three';
import { cli, fail, printJson, readBytes, readJson } from './lib/cli.mjs';
import { loadGltf } from './lib/three-gltf.mjs';

const { values, positionals } = cli(
	'FILE --animation NAME --bvh TAKE.bvh --take-truth TAKES.json --rig-truth RIG.truth.json --frames F1,F2,... [--start F] [--floor-bar F] [--angle-bar DEG]',
	{
		animation: { type: 'string' },
		bvh: { type: 'string' },
		'take-truth': { type: 'string' },
		'rig-truth': { type: 'string' },
		frames: { type: 'string' },
		start: { type: 'string' },
		'floor-bar': { type: 'string' },
		'angle-bar': { type: 'string' },
	},
	1,
);
for (const k of ['animation', 'bvh', 'take-truth', 'rig-truth', 'frames']) {
	if (values[k] === undefined) fail(`--${k} is required`);
}
const number = (text, what) => {
	const v = Number(text);
	if (!Number.isFinite(v)) fail(`${what}: "${text}" is not a number`);
	return v;
};
const file = positionals[0];
const frames = values.frames.split(',').map((f) => number(f, '--frames'));
const start = values.start === undefined ? 0 : number(values.start, '--start');
const floorBar = values['floor-bar'] === undefined ? 0.02 : number(values['floor-bar'], '--floor-bar');
const angleBar = values['angle-bar'] === undefined ? 3 : number(values['angle-bar'], '--angle-bar');

// ---- The take: a BVH parser and forward kinematics of its own.
// Local transform of a joint: translation (OFFSET + position channels), then the rotation
// channels composed in the order listed (R = R1·R2·R3), angles in degrees.
function parseBvh(text, name) {
	const words = text.split(/\s+/).filter((w) => w.length > 0);
	let k = 0;
	const next = () => {
		if (k >= words.length) fail(`${name}: the file ends early`);
		return words[k++];
	};
	const joints = [];
	const stack = [];
	if (next() !== 'HIERARCHY') fail(`${name}: no HIERARCHY`);
	let word = next();
	while (word !== 'MOTION') {
		if (word === 'ROOT' || word === 'JOINT') {
			joints.push({ name: next(), parent: stack.length ? stack[stack.length - 1] : -1, offset: [0, 0, 0], channels: [] });
			if (next() !== '{') fail(`${name}: expected { after ${joints[joints.length - 1].name}`);
			stack.push(joints.length - 1);
		} else if (word === 'End') {
			next(); // Site
			let depth = 0;
			do {
				const w = next();
				if (w === '{') depth += 1;
				if (w === '}') depth -= 1;
			} while (depth > 0);
		} else if (word === 'OFFSET') {
			joints[stack[stack.length - 1]].offset = [0, 1, 2].map(() => number(next(), `${name}: OFFSET`));
		} else if (word === 'CHANNELS') {
			const n = number(next(), `${name}: CHANNELS`);
			joints[stack[stack.length - 1]].channels = Array.from({ length: n }, () => next());
		} else if (word === '}') {
			stack.pop();
		} else {
			fail(`${name}: unexpected "${word}"`);
		}
		word = next();
	}
	if (next() !== 'Frames:') fail(`${name}: no Frames:`);
	const count = number(next(), `${name}: Frames`);
	if (next() !== 'Frame' || next() !== 'Time:') fail(`${name}: no Frame Time:`);
	const frameTime = number(next(), `${name}: Frame Time`);
	const width = joints.reduce((n, j) => n + j.channels.length, 0);
	const values = words.slice(k).map((w) => number(w, `${name}: motion`));
	if (values.length < count * width) fail(`${name}: ${values.length} motion values for ${count} frames of ${width}`);
	return { joints, frameTime, count, row: (f) => values.slice(f * width, (f + 1) * width) };
}

const AXIS = { X: new Vector3(1, 0, 0), Y: new Vector3(0, 1, 0), Z: new Vector3(0, 0, 1) };

// World positions of every joint of frame f (or of the rest, all channels zero, for f = null).
function takePositions(take, f) {
	const row = f === null ? null : take.row(f);
	const rot = [];
	const pos = [];
	let c = 0;
	for (const j of take.joints) {
		const t = new Vector3(...j.offset);
		const q = new Quaternion();
		for (const ch of j.channels) {
			const v = row === null ? 0 : row[c];
			c += 1;
			const axis = AXIS[ch[0]];
			if (ch.endsWith('position')) t.addScaledVector(axis, v);
			else q.multiply(new Quaternion().setFromAxisAngle(axis, (v * Math.PI) / 180));
		}
		if (j.parent < 0) {
			rot.push(q);
			pos.push(t);
		} else {
			rot.push(rot[j.parent].clone().multiply(q));
			pos.push(pos[j.parent].clone().add(t.applyQuaternion(rot[j.parent])));
		}
	}
	return pos;
}

const axisVector = (text, what) => {
	const m = /^([+-])([XYZ])$/.exec(text ?? '');
	if (!m) fail(`${what}: "${text}" is no axis`);
	return AXIS[m[2]].clone().multiplyScalar(m[1] === '-' ? -1 : 1);
};

const take = parseBvh(readBytes(values.bvh).toString('utf8'), values.bvh);
const takeTruth = readJson(values['take-truth'])[path.basename(values.bvh)];
if (!takeTruth) fail(`${values['take-truth']}: no ${path.basename(values.bvh)}`);
const takeJoint = (bone) => {
	const name = takeTruth.humanoid[bone];
	if (name === undefined) return undefined;
	const j = take.joints.findIndex((x) => x.name === name);
	if (j < 0) fail(`${values.bvh}: no joint ${name} (${bone})`);
	return j;
};
const takeAxes = ['left', 'up', 'front'].map((k) => axisVector(takeTruth[k], `take ${k}`));
const takeFeet = ['leftFoot', 'rightFoot', 'leftToes', 'rightToes'].map(takeJoint).filter((j) => j !== undefined);
const takeUp = takeAxes[1];
const lowestTakeFoot = (pos) => Math.min(...takeFeet.map((j) => pos[j].dot(takeUp)));
const standing = Array.from({ length: Math.min(take.count, Math.round(1 / take.frameTime)) }, (_, f) => lowestTakeFoot(takePositions(take, f)))
	.sort((a, b) => a - b);
const takeFloor = standing[Math.floor(standing.length / 2)];
const first = takePositions(take, 0).map((p) => p.dot(takeUp));
const takeHeight = Math.max(...first) - Math.min(...first);

// ---- The rig, as three.js loads and plays it.
const rigTruth = readJson(values['rig-truth']);
const { gltf, nodeObjects } = await loadGltf(file);
const json = gltf.parser.json;
const rigObject = (bone) => {
	const name = rigTruth.humanoid[bone];
	if (name === undefined) return undefined;
	const index = (json.nodes ?? []).findIndex((n) => n.name === name);
	const object = nodeObjects.get(index);
	if (object === undefined) fail(`${file}: no node ${name} (${bone})`);
	return object;
};
const rigAxes = ['left', 'up', 'front'].map((k) => axisVector(rigTruth[k], `rig ${k}`));
const rigUp = rigAxes[1];
const clip = gltf.animations.find((a) => a.name === values.animation);
if (!clip) fail(`${file}: no animation ${JSON.stringify(values.animation)}`);
const meshes = [];
gltf.scene.traverse((o) => {
	if (o.isSkinnedMesh) meshes.push(o);
});
if (meshes.length === 0) fail(`${file}: the loaded scene has no skinned mesh`);

// Per mesh, the vertices of the feet.
const footObjects = new Set(['leftFoot', 'rightFoot', 'leftToes', 'rightToes'].map(rigObject).filter((o) => o));
const belowFeet = (object) => {
	for (let o = object; o; o = o.parent) if (footObjects.has(o)) return true;
	return false;
};
const feet = meshes.map((mesh) => {
	const index = mesh.geometry.getAttribute('skinIndex');
	const weight = mesh.geometry.getAttribute('skinWeight');
	const out = [];
	for (let v = 0; v < index.count; v++) {
		let best = 0;
		for (let c = 1; c < 4; c++) if (weight.getComponent(v, c) > weight.getComponent(v, best)) best = c;
		if (belowFeet(mesh.skeleton.bones[index.getComponent(v, best)])) out.push(v);
	}
	return out;
});
if (feet.every((f) => f.length === 0)) fail(`${file}: no vertex moves with the feet`);

const v = new Vector3();
// Lowest and highest skinned vertex along up, of the vertices `which(mesh index)` (all when
// it gives undefined), in the scene's current pose.
function extent(which) {
	gltf.scene.updateMatrixWorld(true);
	let lowest = Infinity;
	let highest = -Infinity;
	meshes.forEach((mesh, m) => {
		const position = mesh.geometry.getAttribute('position');
		const list = which(m) ?? Array.from({ length: position.count }, (_, i) => i);
		for (const i of list) {
			v.fromBufferAttribute(position, i);
			mesh.applyBoneTransform(i, v);
			const h = v.applyMatrix4(mesh.matrixWorld).dot(rigUp);
			lowest = Math.min(lowest, h);
			highest = Math.max(highest, h);
		}
	});
	return { lowest, highest };
}
const rest = extent(() => undefined);
const height = rest.highest - rest.lowest;

const LIMBS = [
	['left upper arm', 'leftUpperArm', ['leftLowerArm']],
	['left forearm', 'leftLowerArm', ['leftHand']],
	['right upper arm', 'rightUpperArm', ['rightLowerArm']],
	['right forearm', 'rightLowerArm', ['rightHand']],
	['left thigh', 'leftUpperLeg', ['leftLowerLeg']],
	['left shin', 'leftLowerLeg', ['leftFoot']],
	['right thigh', 'rightUpperLeg', ['rightLowerLeg']],
	['right shin', 'rightLowerLeg', ['rightFoot']],
	['spine', 'spine', ['chest', 'upperChest', 'neck', 'head']],
	['neck', 'neck', ['head']],
];
const inFrame = (d, axes) => new Vector3(d.dot(axes[0]), d.dot(axes[1]), d.dot(axes[2])).normalize();

const mixer = new AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
action.setLoop(LoopOnce, 1);
action.clampWhenFinished = true;
action.play();
const floor = { rest_lowest: rest.lowest, height, down: 0, worst: 0, worst_frame: null, take_there: null };
const directions = { worst: 0, limb: null, frame: null, compared: 0 };
const a = new Vector3();
const b = new Vector3();
for (const f of frames) {
	if (!Number.isInteger(f) || f < 0 || f >= take.count) fail(`--frames: ${f} is not a frame of ${values.bvh}`);
	mixer.setTime((f - start) * take.frameTime);
	const pos = takePositions(take, f);
	const above = lowestTakeFoot(pos) - takeFloor;
	if (above < 0.015 * takeHeight) {
		const d = (extent((m) => feet[m]).lowest - rest.lowest) / height;
		floor.down += 1;
		if (Math.abs(d) > Math.abs(floor.worst)) Object.assign(floor, { worst: d, worst_frame: f, take_there: above / takeHeight });
	} else {
		gltf.scene.updateMatrixWorld(true);
	}
	for (const [limb, from, to] of LIMBS) {
		const rigFrom = rigObject(from);
		const toBone = to.find((t) => rigObject(t) !== undefined);
		if (rigFrom === undefined || toBone === undefined) continue;
		const [sa, sb] = [takeJoint(from), takeJoint(toBone)];
		if (sa === undefined || sb === undefined) fail(`${values['take-truth']}: the take has no ${from} or ${toBone}`);
		rigFrom.getWorldPosition(a);
		rigObject(toBone).getWorldPosition(b);
		const target = inFrame(b.sub(a), rigAxes);
		const source = inFrame(pos[sb].clone().sub(pos[sa]), takeAxes);
		const angle = (Math.acos(Math.min(1, Math.max(-1, target.dot(source)))) * 180) / Math.PI;
		directions.compared += 1;
		if (angle > directions.worst) Object.assign(directions, { worst: angle, limb, frame: f });
	}
}
printJson({ floor, directions, frames: frames.length });
process.exit(floor.down >= 10 && Math.abs(floor.worst) < floorBar && directions.worst < angleBar ? 0 : 1);
