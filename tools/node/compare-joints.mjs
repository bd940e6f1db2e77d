// compare-joints.mjs EXPECTED.json ACTUAL.json --tol T [--rot-tol DEG]
//
// Compares joint world positions between two dumps, joint by joint (same skin index, same
// joint index). Either file may be the output of joints.mjs / joints-plain.mjs or
// rigpose's `inspect --json` (both keep skins[].index, skins[].joints[].index and
// .world_position), so rigpose's numbers can be checked against implementations that are
// not rigpose's. Only the JSON paths above are read.
//
// --tol T        absolute distance, or rel:F for F × EXPECTED's "size" (the character's size,
//                the largest side of its bounds; "height" in files of older rigpose versions),
//                an error if EXPECTED has no positive size.
// --rot-tol DEG  also compare world_rotation, as the angle between the two rotations.
// Prints every joint over tolerance, the worst joint and a summary line.
// Exit 0 if all joints are within tolerance, 1 if not, 2 on bad input (unreadable or
// malformed files, different skins, different joint counts).
import { cli, fail, readJson } from './lib/cli.mjs';

const { values, positionals } = cli('EXPECTED.json ACTUAL.json --tol T [--rot-tol DEG]', {
	tol: { type: 'string' },
	'rot-tol': { type: 'string' },
}, 2);
const [expectedFile, actualFile] = positionals;
const expected = readJson(expectedFile);
const actual = readJson(actualFile);

function number(text, what) {
	const value = Number(text);
	if (text === undefined || text === '' || !Number.isFinite(value) || value < 0) fail(`${what} wants a non-negative number, got "${text}"`);
	return value;
}

if (values.tol === undefined) fail('--tol T is required (absolute, or rel:F for F × EXPECTED size)');
let tolerance;
let toleranceText;
if (values.tol.startsWith('rel:')) {
	const factor = number(values.tol.slice(4), '--tol rel:');
	const size = expected.size ?? expected.height;
	if (typeof size !== 'number' || !(size > 0)) fail(`--tol ${values.tol} needs a positive "size" in ${expectedFile}`);
	tolerance = factor * size;
	toleranceText = `${tolerance} (${factor} × size ${size})`;
} else {
	tolerance = number(values.tol, '--tol');
	toleranceText = `${tolerance}`;
}
const rotTolerance = values['rot-tol'] === undefined ? undefined : number(values['rot-tol'], '--rot-tol');

const isVector = (v, n) => Array.isArray(v) && v.length === n && v.every(Number.isFinite);

// skin index -> { joints: Map(joint index -> joint) }, checking the shape on the way
function skinsOf(doc, file) {
	if (!Array.isArray(doc?.skins)) fail(`${file}: no "skins" array`);
	const skins = new Map();
	doc.skins.forEach((skin, s) => {
		if (!Number.isInteger(skin?.index)) fail(`${file}: skins[${s}] has no integer "index"`);
		if (!Array.isArray(skin.joints)) fail(`${file}: skins[${s}] has no "joints" array`);
		if (skins.has(skin.index)) fail(`${file}: skin index ${skin.index} appears twice`);
		const joints = new Map();
		skin.joints.forEach((joint, j) => {
			const where = `${file}: skins[${s}].joints[${j}]`;
			if (!Number.isInteger(joint?.index)) fail(`${where} has no integer "index"`);
			if (joints.has(joint.index)) fail(`${where}: joint index ${joint.index} appears twice`);
			if (!isVector(joint.world_position, 3)) fail(`${where}.world_position is not 3 numbers`);
			if (rotTolerance !== undefined && !isVector(joint.world_rotation, 4)) fail(`${where}.world_rotation is not 4 numbers`);
			joints.set(joint.index, joint);
		});
		skins.set(skin.index, joints);
	});
	return skins;
}

// angle in degrees between the rotations of two quaternions (q and -q are the same), from
// the chord between the unit quaternions: |a - b| = 2 sin(angle / 4), precise near zero
function angleDegrees(a, b) {
	const ua = a.map((v) => v / Math.hypot(...a));
	const ub = b.map((v) => v / Math.hypot(...b));
	const sign = ua.reduce((sum, v, i) => sum + v * ub[i], 0) < 0 ? -1 : 1;
	const chord = Math.hypot(...ua.map((v, i) => v - sign * ub[i]));
	return (4 * Math.asin(Math.min(1, chord / 2)) * 180) / Math.PI;
}

const expectedSkins = skinsOf(expected, expectedFile);
const actualSkins = skinsOf(actual, actualFile);
const skinList = (m) => [...m.keys()].sort((a, b) => a - b).join(',');
if (skinList(expectedSkins) !== skinList(actualSkins)) {
	fail(`skin indices differ: [${skinList(expectedSkins)}] in ${expectedFile}, [${skinList(actualSkins)}] in ${actualFile}`);
}

let compared = 0;
let over = 0;
const lines = []; // printed once every pair is known to be comparable
let worst = null;
let worstAngle = null;
for (const [s, expectedJoints] of expectedSkins) {
	const actualJoints = actualSkins.get(s);
	if (expectedJoints.size !== actualJoints.size) {
		fail(`skin ${s}: ${expectedJoints.size} joints in ${expectedFile}, ${actualJoints.size} in ${actualFile}`);
	}
	for (const [j, e] of expectedJoints) {
		const a = actualJoints.get(j);
		if (a === undefined) fail(`skin ${s}: joint index ${j} is in ${expectedFile} but not in ${actualFile}`);
		const name = e.name ?? a.name ?? null;
		const distance = Math.hypot(...e.world_position.map((v, k) => v - a.world_position[k]));
		const angle = rotTolerance === undefined ? undefined : angleDegrees(e.world_rotation, a.world_rotation);
		compared++;
		const positionBad = !(distance <= tolerance);
		const rotationBad = angle !== undefined && !(angle <= rotTolerance);
		if (positionBad || rotationBad) {
			over++;
			lines.push(`OVER skin ${s} joint ${j} ${JSON.stringify(name)}: distance ${distance}` + (angle === undefined ? '' : `, angle ${angle}°`));
		}
		if (worst === null || distance > worst.distance) worst = { s, j, name, e: e.world_position, a: a.world_position, distance };
		if (angle !== undefined && (worstAngle === null || angle > worstAngle.angle)) worstAngle = { s, j, name, angle };
	}
}

if (worst !== null) {
	lines.push(`worst position: skin ${worst.s} joint ${worst.j} ${JSON.stringify(worst.name)}: expected ${JSON.stringify(worst.e)} actual ${JSON.stringify(worst.a)} distance ${worst.distance}`);
}
if (worstAngle !== null) {
	lines.push(`worst rotation: skin ${worstAngle.s} joint ${worstAngle.j} ${JSON.stringify(worstAngle.name)}: angle ${worstAngle.angle}°`);
}
const verdict = over === 0 ? 'PASS' : `FAIL (${over} over tolerance)`;
lines.push(`${compared} joints in ${expectedSkins.size} skin(s) compared: max distance ${worst?.distance ?? 0}, tolerance ${toleranceText}`
	+ (worstAngle === null ? '' : `, max angle ${worstAngle.angle}° (tolerance ${rotTolerance}°)`) + `: ${verdict}`);
process.stdout.write(lines.join('\n') + '\n');
process.exitCode = over === 0 ? 0 : 1; // not process.exit(), which can cut off piped output
