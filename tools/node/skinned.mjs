// skinned.mjs FILE [--mesh-node N] [--static] [--raw-weights] [--every K]
//
// Dumps world-space vertex positions as three.js computes them (GLTFLoader plus three's
// CPU skinning, SkinnedMesh.getVertexPosition; no rigpose code), in the rest pose stored
// in the file (no animation played; morph target weights as stored are applied).
//
// Default: every SkinnedMesh, skinned on the CPU. three binds glTF skins with an identity
// bind matrix in "attached" mode, so getVertexPosition returns
// matrixWorld⁻¹ · Σ w·(jointWorld·IBM)·v, and multiplying by the mesh's matrixWorld (what
// three's renderer does) gives Σ w·(jointWorld·IBM)·v in scene space: the positions glTF
// defines, independent of the mesh node's own transform.
// Like any three.js viewer this uses the weights as GLTFLoader leaves them: rescaled to
// sum to 1 per vertex. --raw-weights keeps the weights as stored instead (they differ only
// for files whose weights are not normalised).
// --static: every Mesh that is not skinned, its vertices transformed by its node's world
// matrix, so a baked (static) file can be compared with a skinned file's skinned vertices.
// --mesh-node N: only the meshes of glTF node N.
// --every K: only every K-th vertex (0, K, 2K, ...), for small committed references; each
// position then comes with its vertex index ("indices").
//
// Output: {"meshes":[{"node":gltfNodeIndex,"primitive":p,"positions":[[x,y,z],...]}]},
// sorted by node, then primitive. Exit 2 on bad input, or if no mesh of the kind asked for
// is found.
import { Matrix4, Vector3 } from 'three';
import { cli, fail, indexOption, printJson } from './lib/cli.mjs';
import { loadGltf } from './lib/three-gltf.mjs';

const { values, positionals } = cli('FILE [--mesh-node N] [--static] [--raw-weights] [--every K]', {
	'mesh-node': { type: 'string' },
	static: { type: 'boolean' },
	'raw-weights': { type: 'boolean' },
	every: { type: 'string' },
}, 1);
const file = positionals[0];
const onlyNode = indexOption(values, 'mesh-node');
const every = values.every === undefined ? 1 : Number(values.every);
if (!Number.isInteger(every) || every < 1) fail(`--every wants a positive integer, got "${values.every}"`);
const { gltf } = await loadGltf(file, { rawWeights: values['raw-weights'] === true });
const associations = gltf.parser.associations;

// glTF node of a three mesh: the mesh itself, or for a multi-primitive mesh the Group above it
function gltfNodeOf(object) {
	for (let o = object; o !== null; o = o.parent) {
		const nodeIndex = associations.get(o)?.nodes;
		if (nodeIndex !== undefined) return nodeIndex;
	}
	fail(`${file}: three mesh "${object.name}" belongs to no glTF node`);
}

const wantSkinned = values.static !== true;
const selected = [];
gltf.scene.traverse((object) => {
	if (!object.isMesh || (object.isSkinnedMesh === true) !== wantSkinned) return;
	const node = gltfNodeOf(object);
	if (onlyNode === undefined || node === onlyNode) selected.push({ object, node, primitive: associations.get(object).primitives });
});
if (selected.length === 0) {
	fail(`${file}: ${onlyNode === undefined ? 'the loaded scene' : `node ${onlyNode}`} has no ${wantSkinned ? 'skinned' : 'static (non-skinned)'} mesh`);
}
selected.sort((a, b) => a.node - b.node || a.primitive - b.primitive);

// The identity bind matrix is what makes the result independent of the mesh node's transform.
const identity = new Matrix4();
for (const { object, node } of selected) {
	if (object.isSkinnedMesh && !object.bindMatrix.equals(identity)) fail(`${file}: three bound node ${node}'s skin with a non-identity bind matrix`);
}

const v = new Vector3();
printJson({
	meshes: selected.map(({ object, node, primitive }) => {
		const count = object.geometry.getAttribute('position').count;
		const indices = [];
		const positions = [];
		for (let i = 0; i < count; i += every) {
			indices.push(i);
			positions.push(object.getVertexPosition(i, v).applyMatrix4(object.matrixWorld).toArray());
		}
		return every === 1 ? { node, primitive, positions } : { node, primitive, indices, positions };
	}),
});
