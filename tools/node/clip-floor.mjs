// clip-floor.mjs FILE --animation NAME|INDEX --times T1,T2,...
//
// How a clip stands on the floor, as three.js plays it: the lowest point (along +Y) of every
// SkinnedMesh, skinned on the CPU by three.js (SkinnedMesh.getVertexPosition, then the mesh's
// matrixWorld: Σ w·(jointWorld·IBM)·v in scene space, as skinned.mjs computes), in the file's rest
// pose (before the clip plays) and at each time of the clip (AnimationMixer.setTime, then
// updateMatrixWorld(true), as sample-clip.mjs plays it). No rigpose code.
//
// Output: {"rest":{"lowest":y,"highest":y},"frames":[{"time":t,"lowest":y}]}. Exit 2 on bad
// input, an unknown animation, or a file without a skinned mesh.
import { AnimationMixer, Vector3 } from 'three';
import { cli, fail, printJson } from './lib/cli.mjs';
import { loadGltf } from './lib/three-gltf.mjs';

const { values, positionals } = cli(
	'FILE --animation NAME|INDEX --times T1,T2,...',
	{ animation: { type: 'string' }, times: { type: 'string' } },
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
const { gltf } = await loadGltf(file);
const animations = gltf.parser.json.animations ?? [];
const clipIndex = /^\d+$/.test(values.animation)
	? Number(values.animation)
	: animations.findIndex((a) => a.name === values.animation);
if (clipIndex < 0 || clipIndex >= gltf.animations.length) {
	fail(`${file}: no animation ${JSON.stringify(values.animation)} (it has ${animations.map((a, i) => a.name ?? i).join(', ')})`);
}
const meshes = [];
gltf.scene.traverse((o) => {
	if (o.isSkinnedMesh) meshes.push(o);
});
if (meshes.length === 0) fail(`${file}: the loaded scene has no skinned mesh`);

const v = new Vector3();
// The lowest and highest skinned vertex of every mesh, in the scene's current pose.
function extent() {
	gltf.scene.updateMatrixWorld(true);
	let lowest = Infinity;
	let highest = -Infinity;
	for (const mesh of meshes) {
		const count = mesh.geometry.getAttribute('position').count;
		for (let i = 0; i < count; i++) {
			const y = mesh.getVertexPosition(i, v).applyMatrix4(mesh.matrixWorld).y;
			lowest = Math.min(lowest, y);
			highest = Math.max(highest, y);
		}
	}
	return { lowest, highest };
}

const rest = extent();
const mixer = new AnimationMixer(gltf.scene);
mixer.clipAction(gltf.animations[clipIndex]).play();
const frames = times.map((time) => {
	mixer.setTime(time);
	return { time, lowest: extent().lowest };
});
printJson({ rest, frames });
