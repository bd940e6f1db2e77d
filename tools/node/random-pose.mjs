// random-pose.mjs INSPECT.json --seed N [--max-deg D] [--root F]
//
// Writes a random rigpose pose file (version 1) to stdout for the rig described by INSPECT.json
// (rigpose's `inspect --json`): about half of skin 0's joints get a rotation (quat, Euler in a
// random order, or axis-angle; mostly `rotate`, sometimes `set`) of up to D degrees (default 60),
// and the root moves by up to F × size (default 0.1; the character's size, the largest side of its
// bounds). The same seed gives the same file, so a
// CI failure can be replayed. Holds no posing logic: rigpose applies the file, and the checkers
// compare rigpose's own prediction (`inspect --pose`) with what other readers see in the output.
import { cli, fail, readJson } from './lib/cli.mjs';

const { values, positionals } = cli('INSPECT.json --seed N [--max-deg D] [--root F]', {
	seed: { type: 'string' },
	'max-deg': { type: 'string' },
	root: { type: 'string' },
}, 1);
const report = readJson(positionals[0]);
const seed = Number(values.seed ?? 'x');
if (!Number.isInteger(seed)) fail('--seed wants an integer');
const maxDeg = Number(values['max-deg'] ?? 60);
const rootFrac = Number(values.root ?? 0.1);
const joints = report?.skins?.[0]?.joints;
if (!Array.isArray(joints) || joints.length === 0) fail(`${positionals[0]}: no joints in skins[0]`);
const size = Number(report.size ?? report.height);
if (!Number.isFinite(size) || size <= 0) fail(`${positionals[0]}: no positive "size"`);

// mulberry32: a small, well-known seeded generator.
let state = seed >>> 0;
function random() {
	state = (state + 0x6d2b79f5) >>> 0;
	let t = state;
	t = Math.imul(t ^ (t >>> 15), t | 1);
	t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
	return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
}
const uniform = (a, b) => a + (b - a) * random();
function unitVector() {
	const z = uniform(-1, 1);
	const phi = uniform(0, 2 * Math.PI);
	const r = Math.sqrt(1 - z * z);
	return [r * Math.cos(phi), r * Math.sin(phi), z];
}
const round = (x) => Math.round(x * 1e6) / 1e6;

function rotation() {
	const angle = uniform(-maxDeg, maxDeg);
	const axis = unitVector();
	switch (Math.floor(random() * 3)) {
		case 0: {
			const h = (angle * Math.PI) / 360;
			return { quat: [...axis.map((a) => a * Math.sin(h)), Math.cos(h)].map(round) };
		}
		case 1: {
			const orders = ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'];
			const limit = maxDeg / Math.sqrt(3);
			return { euler_deg: [0, 1, 2].map(() => round(uniform(-limit, limit))), order: orders[Math.floor(random() * 6)] };
		}
		default:
			return { axis: axis.map(round), angle_deg: round(angle) };
	}
}

const pose = { version: 1, skin: 0, joints: {}, root: { translation: unitVector().map((c) => round(c * rootFrac * size * random())) } };
const names = new Map();
for (const j of joints) names.set(j.name, (names.get(j.name) ?? 0) + 1);
for (const j of joints) {
	// Unnamed or duplicated names cannot be addressed by name.
	if (!j.name || names.get(j.name) > 1 || random() < 0.5) continue;
	pose.joints[j.name] = random() < 0.15 ? { set: rotation() } : { rotate: rotation() };
}
process.stdout.write(`${JSON.stringify(pose, null, 2)}\n`);
