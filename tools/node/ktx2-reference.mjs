// Reference RGBA8 of a KTX2 / Basis Universal texture: transcodes mip level 0 (layer 0, face 0)
// to RGBA32 with Binomial's own transcoder (lib/basis-reference.mjs) and writes it as an RGBA
// PNG. Prints "WxH CODEC supercompression N".
//
//   node tools/node/ktx2-reference.mjs IN.ktx2 OUT.png
import fs from 'node:fs';
import { PNG } from 'pngjs';
import { transcodeKtx2 } from './lib/basis-reference.mjs';
import { cli, fail, readBytes } from './lib/cli.mjs';

const { positionals } = cli('IN.ktx2 OUT.png', {}, 2);
const [input, output] = positionals;
let image;
try {
	image = await transcodeKtx2(readBytes(input));
} catch (err) {
	fail(`${input}: ${err.message}`);
}
const png = new PNG({ width: image.width, height: image.height });
png.data = Buffer.from(image.pixels);
fs.writeFileSync(output, PNG.sync.write(png, { colorType: 6 }));
process.stdout.write(`${image.width}x${image.height} ${image.codec} supercompression ${image.supercompression}\n`);
