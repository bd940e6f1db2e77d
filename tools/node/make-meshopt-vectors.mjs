// Test vectors for rigpose's meshopt decoder: seeded data encoded by meshoptimizer's own
// JavaScript encoder in every mode, filter and vertex-codec version the glTF extensions allow,
// each with the bytes meshoptimizer's own JavaScript decoder gives back (the reference).
// Covers what the fixture rigs do not: the COLOR filter, INDICES mode, 16-bit filter variants,
// the v0 and v1 vertex codecs side by side.
//
//   node tools/node/make-meshopt-vectors.mjs OUT.json
//
// Output: {"generator", "cases": [{name, mode, filter, byteStride, count, encoded, decoded}]},
// with `encoded` and `decoded` in base64.
import fs from 'node:fs';
import { MeshoptDecoder, MeshoptEncoder } from 'meshoptimizer';
import { cli } from './lib/cli.mjs';

const { positionals } = cli('OUT.json', {}, 1);
await MeshoptEncoder.ready;
await MeshoptDecoder.ready;

// Deterministic data: a 32-bit LCG.
let seed = 12345;
const random = () => {
	seed = (Math.imul(seed, 1664525) + 1013904223) >>> 0;
	return seed / 2 ** 32;
};
const smooth = (count, components, scale) => {
	const out = new Float32Array(count * components);
	for (let i = 0; i < count; i++) {
		for (let c = 0; c < components; c++) out[i * components + c] = scale * Math.sin(i * 0.05 * (c + 1) + c) + 0.01 * random();
	}
	return out;
};
const unitVectors = (count) => {
	const out = new Float32Array(count * 4);
	for (let i = 0; i < count; i++) {
		const z = 2 * random() - 1;
		const a = 2 * Math.PI * random();
		const r = Math.sqrt(1 - z * z);
		out.set([r * Math.cos(a), r * Math.sin(a), z, random() < 0.5 ? -1 : 1], i * 4);
	}
	return out;
};
const quaternions = (count) => {
	const out = new Float32Array(count * 4);
	for (let i = 0; i < count; i++) {
		const q = [0, 0, 0, 0].map(() => 2 * random() - 1);
		const n = Math.hypot(...q) || 1;
		out.set(q.map((x) => x / n), i * 4);
	}
	return out;
};
const colors = (count) => {
	const out = new Float32Array(count * 4);
	for (let i = 0; i < count; i++) out.set([random(), random(), random(), random()], i * 4);
	return out;
};
const bytesOf = (array) => new Uint8Array(array.buffer, array.byteOffset, array.byteLength);

const cases = [];
function add(name, mode, filter, byteStride, count, raw, version) {
	const encoded = MeshoptEncoder.encodeGltfBuffer(raw, count, byteStride, mode, version);
	const decoded = new Uint8Array(count * byteStride);
	MeshoptDecoder.decodeGltfBuffer(decoded, count, byteStride, encoded, mode, filter);
	cases.push({
		name,
		mode,
		filter,
		byteStride,
		count,
		encoded: Buffer.from(encoded).toString('base64'),
		decoded: Buffer.from(decoded).toString('base64'),
	});
}

for (const version of [0, 1]) {
	const v = `v${version}`;
	for (const [stride, count] of [
		[4, 1],
		[4, 257],
		[12, 300],
		[16, 300],
		[20, 33],
		[64, 70],
		[256, 20],
	]) {
		const raw = new Uint8Array(stride * count);
		const floats = smooth((stride * count) / 4, 1, 10);
		raw.set(bytesOf(floats).subarray(0, raw.length));
		for (let i = 0; i < raw.length; i += 7) raw[i] ^= (random() * 4) | 0;
		add(`attributes none ${v} stride ${stride} count ${count}`, 'ATTRIBUTES', 'NONE', stride, count, raw, version);
	}
	for (const [stride, bits] of [
		[4, 8],
		[8, 12],
		[8, 16],
	]) {
		const count = 200;
		add(`octahedral ${v} stride ${stride} bits ${bits}`, 'ATTRIBUTES', 'OCTAHEDRAL', stride, count, MeshoptEncoder.encodeFilterOct(unitVectors(count), count, stride, bits), version);
	}
	for (const bits of [8, 12, 16]) {
		const count = 150;
		add(`quaternion ${v} bits ${bits}`, 'ATTRIBUTES', 'QUATERNION', 8, count, MeshoptEncoder.encodeFilterQuat(quaternions(count), count, 8, bits), version);
	}
	for (const [stride, bits, expMode] of [
		[4, 23, 'Separate'],
		[12, 15, 'SharedVector'],
		[12, 18, 'SharedComponent'],
		[8, 10, 'Clamped'],
	]) {
		const count = 120;
		const source = smooth(count, stride / 4, 100);
		add(`exponential ${v} stride ${stride} bits ${bits} ${expMode}`, 'ATTRIBUTES', 'EXPONENTIAL', stride, count, MeshoptEncoder.encodeFilterExp(source, count, stride, bits, expMode), version);
	}
	for (const [stride, bits] of [
		[4, 8],
		[4, 6],
		[8, 12],
		[8, 16],
	]) {
		const count = 130;
		add(`color ${v} stride ${stride} bits ${bits}`, 'ATTRIBUTES', 'COLOR', stride, count, MeshoptEncoder.encodeFilterColor(colors(count), count, stride, bits), version);
	}
}

// A strip of quads over a grid, in an order meshoptimizer's index codec likes, and a shuffled one.
const grid = (w, h) => {
	const out = [];
	for (let y = 0; y < h; y++) {
		for (let x = 0; x < w; x++) {
			const a = y * (w + 1) + x;
			out.push(a, a + 1, a + w + 1, a + 1, a + w + 2, a + w + 1);
		}
	}
	return out;
};
const shuffledTriangles = (indices) => {
	const tris = [];
	for (let i = 0; i < indices.length; i += 3) tris.push(indices.slice(i, i + 3));
	for (let i = tris.length - 1; i > 0; i--) {
		const j = Math.floor(random() * (i + 1));
		[tris[i], tris[j]] = [tris[j], tris[i]];
	}
	return tris.flat();
};
for (const [name, indices] of [
	['grid', grid(20, 10)],
	['shuffled', shuffledTriangles(grid(12, 12))],
	['one triangle', [0, 1, 2]],
]) {
	for (const stride of [2, 4]) {
		const raw = stride === 2 ? Uint16Array.from(indices) : Uint32Array.from(indices);
		add(`triangles ${name} stride ${stride}`, 'TRIANGLES', 'NONE', stride, indices.length, bytesOf(raw));
		add(`indices ${name} stride ${stride}`, 'INDICES', 'NONE', stride, indices.length, bytesOf(raw));
	}
}
const lineStrip = Array.from({ length: 101 }, (_, i) => (i * 7) % 101);
add('indices line strip stride 4', 'INDICES', 'NONE', 4, lineStrip.length, bytesOf(Uint32Array.from(lineStrip)));

fs.writeFileSync(positionals[0], JSON.stringify({ generator: 'tools/node/make-meshopt-vectors.mjs, meshoptimizer (npm) 1.2.0', cases }, null, 1) + '\n');
process.stdout.write(`${cases.length} cases\n`);
