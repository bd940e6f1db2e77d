// pixelmatch.mjs A.png B.png [--threshold T] [--include-aa]
//
// Counts differing pixels with mapbox's pixelmatch (the reference implementation of the measure
// `rigpose diff` uses) and prints {"diff_pixels": N}. CI compares the two counts on the same
// image pairs. Exit 0, or 2 on unreadable images or different sizes.
import { PNG } from 'pngjs';
import pixelmatch from 'pixelmatch';
import { cli, fail, readBytes } from './lib/cli.mjs';

const { values, positionals } = cli('A.png B.png [--threshold T] [--include-aa]', {
	threshold: { type: 'string' },
	'include-aa': { type: 'boolean' },
}, 2);
const read = (file) => {
	try {
		return PNG.sync.read(readBytes(file));
	} catch (err) {
		fail(`${file}: not a readable PNG: ${err.message}`);
	}
};
const [a, b] = positionals.map(read);
if (a.width !== b.width || a.height !== b.height) fail(`sizes differ: ${a.width}x${a.height} vs ${b.width}x${b.height}`);
const threshold = Number(values.threshold ?? 0.1);
const diff = pixelmatch(a.data, b.data, null, a.width, a.height, { threshold, includeAA: Boolean(values['include-aa']) });
process.stdout.write(`${JSON.stringify({ diff_pixels: diff })}\n`);
