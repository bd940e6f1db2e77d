// sample-clip.mjs FILE --animation NAME|INDEX --times T1,T2,... [--skin N]
//
// Plays a glTF animation with three.js's AnimationMixer (the player web viewers use) and prints
// every skin joint's world transform at each time: mixer.setTime(t), then
// scene.updateMatrixWorld(true), then Matrix4.decompose of each joint's world matrix. The
// clip is the one GLTFLoader built from `animations[...]` (its own sampler code: LINEAR with
// slerp for rotations, STEP, CUBICSPLINE), so rigpose's own sampling can be checked against it.
//
// Output: {"times":[...],"frames":[{"time":t,"skins":[{"index":N,"joints":[{"index","name",
// "world_position","world_rotation"}]}]}]}. Exit 2 on bad input or an unknown animation.
import { AnimationMixer, Vector3, Quaternion } from 'three';
import { cli, fail, indexOption, canonicalQuat, printJson } from './lib/cli.mjs';
import { loadGltf } from './lib/three-gltf.mjs';

const { values, positionals } = cli(
	'FILE --animation NAME|INDEX --times T1,T2,... [--skin N]',
	{ animation: { type: 'string' }, times: { type: 'string' }, skin: { type: 'string' } },
	1,
);
const file = positionals[0];
if (values.animation === undefined) fail('--animation is required');
if (values.times === undefined) fail('--times is required');
const times = values.times.split(',').map((t) => {
	const v = Number(t);
	if (!Number.isFinite(v)) fail(`--times: "${t}" is not a number`);
	return v;
});
const { gltf, nodeObjects } = await loadGltf(file);
const json = gltf.parser.json;
const animations = json.animations ?? [];
let clipIndex = /^\d+$/.test(values.animation)
	? Number(values.animation)
	: animations.findIndex((a) => a.name === values.animation);
if (clipIndex < 0 || clipIndex >= gltf.animations.length) {
	fail(`${file}: no animation ${JSON.stringify(values.animation)} (it has ${animations.map((a, i) => a.name ?? i).join(', ')})`);
}
const clip = gltf.animations[clipIndex];
const skins = json.skins ?? [];
const only = indexOption(values, 'skin');
const wanted = only === undefined ? skins.map((_, i) => i) : [only];
const mixer = new AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
action.play();
const position = new Vector3();
const rotation = new Quaternion();
const scale = new Vector3();
const frames = times.map((t) => {
	mixer.setTime(t);
	gltf.scene.updateMatrixWorld(true);
	return {
		time: t,
		skins: wanted.map((s) => ({
			index: s,
			joints: skins[s].joints.map((nodeIndex, i) => {
				const bone = nodeObjects.get(nodeIndex);
				if (bone === undefined) fail(`${file}: skins[${s}].joints[${i}] is not in the loaded scene`);
				bone.matrixWorld.decompose(position, rotation, scale);
				return {
					index: i,
					name: json.nodes[nodeIndex].name ?? null,
					world_position: position.toArray(),
					world_rotation: canonicalQuat(rotation.toArray()),
				};
			}),
		})),
	};
});
printJson({ times, frames });
