// Loads a glTF/GLB file with three.js GLTFLoader in plain Node (no DOM), for joints.mjs and
// skinned.mjs. Things three.js would do through browser APIs are replaced:
//  - textures: every texture reference resolves to "no texture" (images need a DOM to
//    decode and play no part in geometry), so files with textures load;
//  - buffers with a URI: three's FileLoader needs browser events (ProgressEvent) and Node's
//    fetch cannot load relative paths, so a .bin is read from disk relative to the file and
//    a data: URI is decoded by Node's fetch. The GLB body stays with three.js;
//  - compressed geometry: EXT_/KHR_meshopt_compression through the meshopt decoder three.js
//    ships (libs/meshopt_decoder.module.js), KHR_draco_mesh_compression through three's own
//    DRACOLoader, whose web worker (three's worker code and the Google decoder three ships in
//    libs/draco) runs in a node:vm context instead of a browser Worker.
// Everything that matters to the checks (node transforms, skins, accessors, decoding,
// skinning) is three.js's own code.
import fs from 'node:fs/promises';
import { readFileSync } from 'node:fs';
import { resolveObjectURL } from 'node:buffer';
import { createRequire } from 'node:module';
import path from 'node:path';
import vm from 'node:vm';
import { SkinnedMesh } from 'three';
import { DRACOLoader } from 'three/examples/jsm/loaders/DRACOLoader.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';
import { fail, readBytes } from './cli.mjs';

const threeLibs = path.join(path.dirname(createRequire(import.meta.url).resolve('three')), '..', 'examples', 'jsm', 'libs');

// A browser Worker running a blob-URL script (what DRACOLoader makes) in a node:vm context,
// messages passed as they come, on the event loop.
class VmWorker {
	constructor(url) {
		this.onmessage = null;
		const worker = this;
		const context = {
			WebAssembly, console, setTimeout, clearTimeout, Promise, TextDecoder, performance,
			postMessage: (data) => setImmediate(() => worker.onmessage?.({ data })),
		};
		context.self = context;
		vm.createContext(context);
		this.ready = resolveObjectURL(url).text().then((source) => vm.runInContext(source, context));
		this.context = context;
	}
	postMessage(data) {
		this.ready.then(() => this.context.onmessage({ data }));
	}
	terminate() {}
}

// three's DRACOLoader with its libraries read from three's libs/draco and its worker in a vm.
class NodeDracoLoader extends DRACOLoader {
	constructor() {
		super();
		this.setDecoderPath(path.join(threeLibs, 'draco') + path.sep);
		this.setWorkerLimit(1);
	}
	_loadLibrary(url, responseType) {
		const data = readFileSync(url);
		return Promise.resolve(responseType === 'arraybuffer' ? data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength) : data.toString('utf8'));
	}
	_getWorker(taskID, taskCost) {
		const saved = globalThis.Worker;
		globalThis.Worker = VmWorker;
		return super._getWorker(taskID, taskCost).finally(() => {
			globalThis.Worker = saved;
		});
	}
}

function nodeShim(parser, dir) {
	parser.assignTexture = () => Promise.resolve(null);
	const loadBuffer = parser.loadBuffer.bind(parser);
	parser.loadBuffer = (index) => {
		const uri = parser.json.buffers[index].uri;
		if (uri === undefined) return loadBuffer(index);
		if (uri.startsWith('data:')) {
			return fetch(uri).then((response) => response.arrayBuffer()).catch(
				(err) => Promise.reject(new Error(`cannot decode buffer ${index} (data URI): ${err.message}`)));
		}
		const file = path.resolve(dir, decodeURIComponent(uri));
		return fs.readFile(file).then(
			(data) => data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength),
			(err) => Promise.reject(new Error(`cannot read buffer ${index} (${file}): ${err.code ?? err.message}`)),
		);
	};
	return { name: 'RIGPOSE_node_shim' };
}

// Resolves to { gltf, nodeObjects } where gltf.scene (three's Group holding the default
// scene's root nodes, identity transform) has up-to-date world matrices in the rest pose
// stored in the file, and nodeObjects maps glTF node index -> three Object3D, built from
// parser.associations (names are not used: they can repeat).
// GLTFLoader rescales every vertex's skin weights to sum to 1 (SkinnedMesh
// .normalizeSkinWeights); with rawWeights that step is switched off for this process so
// the weights stay as stored in the file.
export async function loadGltf(file, { rawWeights = false } = {}) {
	if (rawWeights) SkinnedMesh.prototype.normalizeSkinWeights = () => {};
	const bytes = readBytes(file);
	const dir = path.dirname(path.resolve(file));
	const loader = new GLTFLoader();
	loader.register((parser) => nodeShim(parser, dir));
	await MeshoptDecoder.ready;
	loader.setMeshoptDecoder(MeshoptDecoder);
	const draco = new NodeDracoLoader();
	loader.setDRACOLoader(draco);
	let gltf;
	try {
		gltf = await loader.parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), dir + path.sep);
	} catch (err) {
		fail(`${file}: three.js GLTFLoader failed: ${err?.message ?? err}`);
	}
	draco.dispose();
	if (!gltf.scene) fail(`${file}: the file has no scene`);
	gltf.scene.updateMatrixWorld(true);
	const nodeObjects = new Map();
	gltf.scene.traverse((object) => {
		const nodeIndex = gltf.parser.associations.get(object)?.nodes;
		if (nodeIndex !== undefined) nodeObjects.set(nodeIndex, object);
	});
	return { gltf, nodeObjects };
}
