// Command-line plumbing shared by the checkers: argument parsing, reading files and
// one-line failures. Holds no glTF or geometry logic, so sharing it costs no independence.
import fs from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';

const script = path.basename(process.argv[1] ?? 'checker');

// Prints "script: message" on stderr and exits with `code` (2 = bad input or usage).
export function fail(message, code = 2) {
	process.stderr.write(`${script}: ${message}\n`);
	process.exit(code);
}

// Parses process.argv with node:util parseArgs; a usage mistake exits 2 naming the usage.
// `positionals` is the exact number of positional arguments required.
export function cli(usage, options, positionals) {
	let parsed;
	try {
		parsed = parseArgs({ args: process.argv.slice(2), options, allowPositionals: true, strict: true });
	} catch (err) {
		fail(`${err.message} (usage: ${script} ${usage})`);
	}
	if (parsed.positionals.length !== positionals) {
		fail(`expected ${positionals} file argument(s), got ${parsed.positionals.length} (usage: ${script} ${usage})`);
	}
	return parsed;
}

// A non-negative integer option value, or undefined when the option was not given.
export function indexOption(values, name) {
	const text = values[name];
	if (text === undefined) return undefined;
	if (!/^\d+$/.test(text)) fail(`--${name} wants a non-negative integer, got "${text}"`);
	return Number(text);
}

export function readBytes(file) {
	try {
		return fs.readFileSync(file);
	} catch (err) {
		fail(`cannot read ${file}: ${err.code ?? err.message}`);
	}
}

export function readJson(file) {
	const text = readBytes(file).toString('utf8');
	try {
		return JSON.parse(text);
	} catch (err) {
		fail(`${file} is not JSON: ${err.message}`);
	}
}

// Makes a quaternion's sign canonical (w >= 0) so that q and -q print the same.
export function canonicalQuat([x, y, z, w]) {
	return w < 0 ? [-x, -y, -z, -w] : [x, y, z, w];
}

export function printJson(value) {
	process.stdout.write(JSON.stringify(value) + '\n');
}
