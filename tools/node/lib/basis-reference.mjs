// Binomial's own Basis Universal transcoder (the wasm build three.js ships), used as the
// reference that rigpose's KTX2 decoder is checked against.
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import vm from 'node:vm';

const require = createRequire(import.meta.url);
let basisModule;

async function basis() {
	if (basisModule) return basisModule;
	const dir = path.dirname(require.resolve('three/examples/jsm/libs/basis/basis_transcoder.js'));
	const script = path.join(dir, 'basis_transcoder.js');
	// The file is a CommonJS/UMD script inside an ES-module package: evaluate it as a script.
	const module = { exports: {} };
	vm.runInThisContext(`(function (module, exports, require, __filename, __dirname) {${fs.readFileSync(script, 'utf8')}\n})`)(
		module,
		module.exports,
		require,
		script,
		dir,
	);
	basisModule = await module.exports({ wasmBinary: fs.readFileSync(path.join(dir, 'basis_transcoder.wasm')) });
	basisModule.initializeBasis();
	return basisModule;
}

// Mip level 0 (layer 0, face 0) of a KTX2 file as RGBA8: { width, height, pixels, codec,
// supercompression }. Throws on a file the transcoder refuses.
export async function transcodeKtx2(bytes) {
	const b = await basis();
	const file = new b.KTX2File(new Uint8Array(bytes));
	try {
		if (!file.isValid()) throw new Error('not a valid KTX2 file');
		if (!file.startTranscoding()) throw new Error('startTranscoding failed');
		const RGBA32 = b.transcoder_texture_format.cTFRGBA32.value;
		const pixels = new Uint8Array(file.getImageTranscodedSizeInBytes(0, 0, 0, RGBA32));
		// transcodeImage(dst, level, layer, face, format, getAlphaForOpaqueFormats, channel0, channel1)
		if (!file.transcodeImage(pixels, 0, 0, 0, RGBA32, 0, -1, -1)) throw new Error('transcodeImage failed');
		return {
			width: file.getWidth(),
			height: file.getHeight(),
			pixels,
			codec: file.isUASTC() ? 'UASTC' : 'ETC1S',
			supercompression: file.getHeader().supercompressionScheme,
		};
	} finally {
		file.close();
		file.delete();
	}
}
