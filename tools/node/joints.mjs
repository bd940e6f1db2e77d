// joints.mjs FILE [--skin N]
//
// Prints the rest-pose world transform of every skin joint as three.js sees it: the file is
// loaded with three.js GLTFLoader (an implementation that shares no code with rigpose), no
// animation is played, world matrices come from scene.updateMatrixWorld(true), and each
// joint's world matrix is decomposed with Matrix4.decompose. Joints are listed in
// skins[N].joints order and mapped to three's objects through parser.associations.
// Quaternions are printed with w >= 0.
//
// Output: {"skins":[{"index":N,"joints":[{"index":i,"name":...,"world_position":[x,y,z],
// "world_rotation":[x,y,z,w]}]}]}. Exit 2 on bad input (including a joint that is not in
// the default scene, which three.js does not place in the world).
import { Vector3, Quaternion } from 'three';
import { cli, fail, indexOption, canonicalQuat, printJson } from './lib/cli.mjs';
import { loadGltf } from './lib/three-gltf.mjs';

const { values, positionals } = cli('FILE [--skin N]', { skin: { type: 'string' } }, 1);
const file = positionals[0];
const { gltf, nodeObjects } = await loadGltf(file);
const json = gltf.parser.json;
const skins = json.skins ?? [];

const only = indexOption(values, 'skin');
if (only !== undefined && only >= skins.length) fail(`${file}: --skin ${only}, but the file has ${skins.length} skin(s)`);
const wanted = only === undefined ? skins.map((_, i) => i) : [only];

const position = new Vector3();
const rotation = new Quaternion();
const scale = new Vector3();

printJson({
	skins: wanted.map((s) => ({
		index: s,
		joints: skins[s].joints.map((nodeIndex, i) => {
			const bone = nodeObjects.get(nodeIndex);
			if (bone === undefined) fail(`${file}: skins[${s}].joints[${i}] = node ${nodeIndex} is not in the loaded scene`);
			bone.matrixWorld.decompose(position, rotation, scale);
			return {
				index: i,
				name: json.nodes[nodeIndex].name ?? null,
				world_position: position.toArray(),
				world_rotation: canonicalQuat(rotation.toArray()),
			};
		}),
	})),
});
