// compare-skinned.mjs A.json B.json --tol T [--by-order]
//
// Compares two vertex dumps of skinned.mjs ({"meshes":[{"node","primitive","positions"}]}),
// e.g. a posed skinned file's CPU-skinned vertices against the same pose baked into a
// static file (skinned.mjs --static). Meshes are paired in array order and must name the
// same node and primitive (with --by-order only the order counts, for files whose node
// indices differ); vertices are paired by index. Holds no skinning logic of its own.
//
// --tol T: absolute distance. Prints the worst vertex and a summary line with the max
// distance. Exit 0 if every vertex is within T, 1 if not, 2 on bad input (unreadable,
// malformed, or different meshes or vertex counts).
import { cli, fail, readJson } from './lib/cli.mjs';

const { values, positionals } = cli('A.json B.json --tol T [--by-order]', {
	tol: { type: 'string' },
	'by-order': { type: 'boolean' },
}, 2);
const [fileA, fileB] = positionals;
const tolerance = Number(values.tol);
if (values.tol === undefined || values.tol === '' || !Number.isFinite(tolerance) || tolerance < 0) {
	fail(`--tol wants a non-negative number, got "${values.tol}"`);
}

function meshesOf(file) {
	const doc = readJson(file);
	if (!Array.isArray(doc?.meshes)) fail(`${file}: no "meshes" array`);
	doc.meshes.forEach((mesh, m) => {
		if (!Number.isInteger(mesh?.node) || !Number.isInteger(mesh.primitive)) fail(`${file}: meshes[${m}] has no integer node and primitive`);
		if (!Array.isArray(mesh.positions)) fail(`${file}: meshes[${m}] has no "positions" array`);
		mesh.positions.forEach((p, i) => {
			if (!Array.isArray(p) || p.length !== 3 || !p.every(Number.isFinite)) fail(`${file}: meshes[${m}].positions[${i}] is not 3 numbers`);
		});
	});
	return doc.meshes;
}

const a = meshesOf(fileA);
const b = meshesOf(fileB);
if (a.length !== b.length) fail(`${a.length} meshes in ${fileA}, ${b.length} in ${fileB}`);

let vertices = 0;
let over = 0;
let worst = null;
a.forEach((ma, m) => {
	const mb = b[m];
	const label = `node ${ma.node} primitive ${ma.primitive}` + (values['by-order'] ? ` / node ${mb.node} primitive ${mb.primitive}` : '');
	if (!values['by-order'] && (ma.node !== mb.node || ma.primitive !== mb.primitive)) {
		fail(`meshes[${m}] is node ${ma.node} primitive ${ma.primitive} in ${fileA} but node ${mb.node} primitive ${mb.primitive} in ${fileB} (--by-order pairs them anyway)`);
	}
	if (ma.positions.length !== mb.positions.length) {
		fail(`${label}: ${ma.positions.length} vertices in ${fileA}, ${mb.positions.length} in ${fileB}`);
	}
	ma.positions.forEach((pa, i) => {
		const pb = mb.positions[i];
		const distance = Math.hypot(pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]);
		vertices++;
		if (!(distance <= tolerance)) over++;
		if (worst === null || distance > worst.distance) worst = { label, i, pa, pb, distance };
	});
});

if (worst !== null) {
	console.log(`worst vertex: ${worst.label} vertex ${worst.i}: ${JSON.stringify(worst.pa)} vs ${JSON.stringify(worst.pb)} distance ${worst.distance}`);
}
const verdict = over === 0 ? 'PASS' : `FAIL (${over} vertices over tolerance)`;
console.log(`${vertices} vertices in ${a.length} mesh primitive(s) compared: max distance ${worst?.distance ?? 0}, tolerance ${tolerance}: ${verdict}`);
process.exitCode = over === 0 ? 0 : 1; // not process.exit(), which can cut off piped output
