// Makes a small textured glTF for texture-decoder tests: one quad whose material's base colour
// texture is IMAGE (a PNG or JPEG file), or the first texture of a glTF/GLB file. The texture
// variants of make-variants.mjs (gt-webp, ktx2-etc1s, ktx2-uastc) are then made from it.
//
//   node tools/node/make-texture-quad.mjs IMAGE|MODEL OUT.glb [--size N]
//
// --size N resizes the image to N×N first (sharp, Lanczos), for benchmark textures.
import fs from 'node:fs';
import { Document, NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import sharp from 'sharp';
import { cli, fail, readBytes } from './lib/cli.mjs';

const { values, positionals } = cli('IMAGE|MODEL OUT.glb [--size N]', { size: { type: 'string' } }, 2);
const [input, output] = positionals;
const io = new NodeIO().registerExtensions(ALL_EXTENSIONS);

let image;
let mimeType;
if (/\.(glb|gltf)$/i.test(input)) {
	const texture = (await io.read(input)).getRoot().listTextures()[0];
	if (!texture) fail(`${input}: has no texture`);
	image = texture.getImage();
	mimeType = texture.getMimeType();
} else {
	image = new Uint8Array(readBytes(input));
	mimeType = /\.jpe?g$/i.test(input) ? 'image/jpeg' : 'image/png';
}
if (values.size !== undefined) {
	const size = Number(values.size);
	if (!Number.isInteger(size) || size < 4 || size > 8192) fail(`--size wants 4..8192, got "${values.size}"`);
	image = new Uint8Array(await sharp(image).resize(size, size, { kernel: 'lanczos3' }).png().toBuffer());
	mimeType = 'image/png';
}

const doc = new Document();
const buffer = doc.createBuffer();
const position = doc.createAccessor().setType('VEC3').setBuffer(buffer).setArray(new Float32Array([-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0]));
const uv = doc.createAccessor().setType('VEC2').setBuffer(buffer).setArray(new Float32Array([0, 1, 1, 1, 1, 0, 0, 0]));
const indices = doc.createAccessor().setType('SCALAR').setBuffer(buffer).setArray(new Uint16Array([0, 1, 2, 0, 2, 3]));
const texture = doc.createTexture('base colour').setImage(image).setMimeType(mimeType);
const material = doc.createMaterial('textured').setBaseColorTexture(texture);
const prim = doc.createPrimitive().setAttribute('POSITION', position).setAttribute('TEXCOORD_0', uv).setIndices(indices).setMaterial(material);
const node = doc.createNode('quad').setMesh(doc.createMesh('quad').addPrimitive(prim));
doc.createScene().addChild(node);
await io.write(output, doc);
fs.statSync(output);
