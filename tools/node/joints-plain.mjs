// joints-plain.mjs FILE [--skin N]
//
// Prints the rest-pose world transform of every skin joint, computed from the glTF JSON
// alone: no three.js, no rigpose code. Reads .gltf (JSON) or .glb (the binary container is
// parsed here); node transforms live in the JSON, so no buffer is read. Each node's local
// matrix is its `matrix` or T·R·S (column-major, quaternion [x,y,z,w]); its world matrix is
// the product of local matrices from the scene root down, found by walking `children`
// backwards to the parents. Being a second implementation of what joints.mjs gets from
// three.js, the two must agree.
//
// world_rotation is taken from the upper 3x3 with its columns normalised (the same
// convention as three.js Matrix4.decompose, not the polar decomposition): with non-uniform
// scale under a rotation the columns are not orthogonal and the result is approximate.
// If the 3x3 has a negative determinant the first column is negated first (as three.js
// does), so the rotation is proper. Quaternions are printed with w >= 0.
//
// Output: {"skins":[{"index":N,"joints":[{"index":i,"name":...,"world_position":[x,y,z],
// "world_rotation":[x,y,z,w]}]}]}, joints in skins[N].joints order. Exit 2 on bad input.
import { cli, fail, indexOption, readBytes, canonicalQuat, printJson } from './lib/cli.mjs';

const { values, positionals } = cli('FILE [--skin N]', { skin: { type: 'string' } }, 1);
const file = positionals[0];

function readGltfJson(bytes) {
	const GLB_MAGIC = 0x46546c67; // "glTF"
	const JSON_CHUNK = 0x4e4f534a; // "JSON"
	let text;
	if (bytes.length >= 4 && bytes.readUInt32LE(0) === GLB_MAGIC) {
		if (bytes.length < 20) fail(`${file}: GLB shorter than its header`);
		const version = bytes.readUInt32LE(4);
		const length = bytes.readUInt32LE(8);
		const chunkLength = bytes.readUInt32LE(12);
		if (version !== 2) fail(`${file}: GLB version ${version}, expected 2`);
		if (length > bytes.length) fail(`${file}: GLB header says ${length} bytes, file has ${bytes.length}`);
		if (bytes.readUInt32LE(16) !== JSON_CHUNK) fail(`${file}: first GLB chunk is not JSON`);
		if (20 + chunkLength > length) fail(`${file}: GLB JSON chunk runs past the end`);
		text = bytes.subarray(20, 20 + chunkLength).toString('utf8');
	} else {
		text = bytes.toString('utf8');
	}
	try {
		return JSON.parse(text);
	} catch (err) {
		fail(`${file}: glTF JSON does not parse: ${err.message}`);
	}
}

// 4x4 column-major product a·b
function multiply(a, b) {
	const out = new Array(16);
	for (let col = 0; col < 4; col++) {
		for (let row = 0; row < 4; row++) {
			let sum = 0;
			for (let k = 0; k < 4; k++) sum += a[k * 4 + row] * b[col * 4 + k];
			out[col * 4 + row] = sum;
		}
	}
	return out;
}

// Local matrix of a node: `matrix`, or T·R·S with the glTF defaults.
function localMatrix(node, index) {
	if (node.matrix !== undefined) {
		if (!Array.isArray(node.matrix) || node.matrix.length !== 16) fail(`${file}: nodes[${index}].matrix is not 16 numbers`);
		return node.matrix.slice();
	}
	const [tx, ty, tz] = node.translation ?? [0, 0, 0];
	const [x, y, z, w] = node.rotation ?? [0, 0, 0, 1];
	const [sx, sy, sz] = node.scale ?? [1, 1, 1];
	// rotation matrix of the unit quaternion, columns scaled by S, translation in column 3
	return [
		(1 - 2 * (y * y + z * z)) * sx, (2 * (x * y + z * w)) * sx, (2 * (x * z - y * w)) * sx, 0,
		(2 * (x * y - z * w)) * sy, (1 - 2 * (x * x + z * z)) * sy, (2 * (y * z + x * w)) * sy, 0,
		(2 * (x * z + y * w)) * sz, (2 * (y * z - x * w)) * sz, (1 - 2 * (x * x + y * y)) * sz, 0,
		tx, ty, tz, 1,
	];
}

// Quaternion [x,y,z,w] of a rotation matrix given as three unit columns (Shepperd's method).
function quaternionOf(c0, c1, c2) {
	const [m11, m21, m31] = c0;
	const [m12, m22, m32] = c1;
	const [m13, m23, m33] = c2;
	const trace = m11 + m22 + m33;
	if (trace > 0) {
		const s = 0.5 / Math.sqrt(trace + 1);
		return [(m32 - m23) * s, (m13 - m31) * s, (m21 - m12) * s, 0.25 / s];
	}
	if (m11 > m22 && m11 > m33) {
		const s = 2 * Math.sqrt(1 + m11 - m22 - m33);
		return [0.25 * s, (m12 + m21) / s, (m13 + m31) / s, (m32 - m23) / s];
	}
	if (m22 > m33) {
		const s = 2 * Math.sqrt(1 + m22 - m11 - m33);
		return [(m12 + m21) / s, 0.25 * s, (m23 + m32) / s, (m13 - m31) / s];
	}
	const s = 2 * Math.sqrt(1 + m33 - m11 - m22);
	return [(m13 + m31) / s, (m23 + m32) / s, 0.25 * s, (m21 - m12) / s];
}

function worldRotation(m) {
	const columns = [m.slice(0, 3), m.slice(4, 7), m.slice(8, 11)];
	const det = columns[0][0] * (columns[1][1] * columns[2][2] - columns[2][1] * columns[1][2])
		- columns[1][0] * (columns[0][1] * columns[2][2] - columns[2][1] * columns[0][2])
		+ columns[2][0] * (columns[0][1] * columns[1][2] - columns[1][1] * columns[0][2]);
	const unit = columns.map((c, i) => {
		const length = Math.hypot(...c) * (i === 0 && det < 0 ? -1 : 1);
		return c.map((v) => v / length);
	});
	return canonicalQuat(quaternionOf(...unit));
}

const json = readGltfJson(readBytes(file));
const nodes = json.nodes ?? [];
const skins = json.skins ?? [];

const parentOf = new Map();
nodes.forEach((node, index) => {
	for (const child of node.children ?? []) {
		if (nodes[child] === undefined) fail(`${file}: nodes[${index}] has child ${child}, which does not exist`);
		if (parentOf.has(child)) fail(`${file}: node ${child} has two parents (${parentOf.get(child)} and ${index})`);
		parentOf.set(child, index);
	}
});

const worldCache = new Map();
function worldMatrix(index) {
	if (worldCache.has(index)) return worldCache.get(index);
	// collect the chain up to the root, then multiply down from the root
	const chain = [];
	for (let i = index; i !== undefined && !worldCache.has(i); i = parentOf.get(i)) {
		if (chain.includes(i)) fail(`${file}: node hierarchy has a cycle through node ${i}`);
		chain.push(i);
	}
	const top = parentOf.get(chain[chain.length - 1]);
	let m = top === undefined ? null : worldCache.get(top);
	for (let k = chain.length - 1; k >= 0; k--) {
		const local = localMatrix(nodes[chain[k]], chain[k]);
		m = m === null ? local : multiply(m, local);
		worldCache.set(chain[k], m);
	}
	return m;
}

const only = indexOption(values, 'skin');
if (only !== undefined && only >= skins.length) fail(`${file}: --skin ${only}, but the file has ${skins.length} skin(s)`);
const wanted = only === undefined ? skins.map((_, i) => i) : [only];

printJson({
	skins: wanted.map((s) => ({
		index: s,
		joints: skins[s].joints.map((nodeIndex, i) => {
			if (nodes[nodeIndex] === undefined) fail(`${file}: skins[${s}].joints[${i}] = ${nodeIndex} is not a node`);
			const m = worldMatrix(nodeIndex);
			return {
				index: i,
				name: nodes[nodeIndex].name ?? null,
				world_position: [m[12], m[13], m[14]],
				world_rotation: worldRotation(m),
			};
		}),
	})),
});
