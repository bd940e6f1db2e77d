// Decodes every EXT_meshopt_compression / KHR_meshopt_compression bufferView of a GLB with
// meshoptimizer's own JavaScript decoder, and writes a GLB whose bufferViews hold the decoded
// bytes. Everything else (accessors, meshes, indices of every object) is kept as it is, so the
// output's accessor N is the input's accessor N. It is the decoded reference for
// KHR_meshopt_compression, which `gltf-transform copy` (4.5) does not read.
//
//   node tools/node/meshopt-decode.mjs IN.glb OUT.glb
import fs from 'node:fs';
import { MeshoptDecoder } from 'meshoptimizer';
import { cli, fail, readBytes } from './lib/cli.mjs';

const { positionals } = cli('IN.glb OUT.glb', {}, 2);
const [input, output] = positionals;
const glb = readBytes(input);
if (glb.readUInt32LE(0) !== 0x46546c67) fail(`${input}: not a GLB file`);
const jsonLength = glb.readUInt32LE(12);
const json = JSON.parse(glb.subarray(20, 20 + jsonLength).toString('utf8'));
const binStart = 20 + jsonLength;
const bin = binStart + 8 <= glb.length ? glb.subarray(binStart + 8, binStart + 8 + glb.readUInt32LE(binStart)) : null;
for (const buffer of json.buffers ?? []) {
	if (buffer.uri !== undefined) fail(`${input}: external buffer "${buffer.uri}" (only GLB-embedded buffers are read)`);
}
const bufferBytes = (index) => (index === 0 && bin ? bin : null);

await MeshoptDecoder.ready;
const NAMES = ['EXT_meshopt_compression', 'KHR_meshopt_compression'];
const chunks = [];
let offset = 0;
const append = (bytes) => {
	const start = offset;
	chunks.push(bytes);
	offset += bytes.length;
	const pad = (4 - (offset % 4)) % 4;
	if (pad) {
		chunks.push(new Uint8Array(pad));
		offset += pad;
	}
	return start;
};
for (const [i, view] of (json.bufferViews ?? []).entries()) {
	const name = NAMES.find((n) => view.extensions?.[n]);
	let bytes;
	if (name) {
		const ext = view.extensions[name];
		const source = bufferBytes(ext.buffer);
		if (!source) fail(`${input}: bufferView ${i} reads compressed data from buffer ${ext.buffer}, which has no bytes`);
		const compressed = source.subarray(ext.byteOffset ?? 0, (ext.byteOffset ?? 0) + ext.byteLength);
		bytes = new Uint8Array(ext.count * ext.byteStride);
		MeshoptDecoder.decodeGltfBuffer(bytes, ext.count, ext.byteStride, compressed, ext.mode, ext.filter ?? 'NONE');
		delete view.extensions[name];
		if (Object.keys(view.extensions).length === 0) delete view.extensions;
	} else {
		const source = bufferBytes(view.buffer);
		if (!source) fail(`${input}: bufferView ${i} is in buffer ${view.buffer}, which has no bytes`);
		bytes = source.subarray(view.byteOffset ?? 0, (view.byteOffset ?? 0) + view.byteLength);
	}
	view.buffer = 0;
	view.byteOffset = append(bytes);
	view.byteLength = bytes.length;
}
json.buffers = [{ byteLength: offset }];
for (const key of ['extensionsUsed', 'extensionsRequired']) {
	if (json[key]) {
		json[key] = json[key].filter((n) => !NAMES.includes(n));
		if (json[key].length === 0) delete json[key];
	}
}
let text = Buffer.from(JSON.stringify(json), 'utf8');
text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
const body = Buffer.concat(chunks.map((c) => Buffer.from(c.buffer, c.byteOffset, c.byteLength)));
const header = Buffer.alloc(12);
header.writeUInt32LE(0x46546c67, 0);
header.writeUInt32LE(2, 4);
header.writeUInt32LE(12 + 8 + text.length + 8 + body.length, 8);
const chunkHeader = (length, type) => {
	const h = Buffer.alloc(8);
	h.writeUInt32LE(length, 0);
	h.writeUInt32LE(type, 4);
	return h;
};
fs.writeFileSync(output, Buffer.concat([header, chunkHeader(text.length, 0x4e4f534a), text, chunkHeader(body.length, 0x004e4942), body]));
