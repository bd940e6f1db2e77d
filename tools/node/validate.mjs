// validate.mjs FILE [--baseline INPUT_FILE] [--json]
//
// Checks a glTF/GLB file with the Khronos glTF-Validator (npm `gltf-validator`, the
// reference validator compiled from Dart), which shares no code with rigpose. External
// resources (.bin buffers, images) are read relative to the file being validated.
//
// Without --baseline: exit 1 if FILE has any error or warning.
// With --baseline: INPUT_FILE is validated too, and exit 1 only if some (severity, code)
// occurs more often in FILE than in INPUT_FILE ("no new errors or warnings relative to the
// input"), e.g. an input whose weights are not normalised keeps its
// ACCESSOR_WEIGHTS_NON_NORMALIZED errors without failing. Infos and hints are ignored.
// Exit 2 if a file cannot be read or is not glTF/GLB at all.
import fs from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';
import { cli, fail, readBytes, printJson } from './lib/cli.mjs';

const SEVERITIES = ['error', 'warning']; // validator severities 0 and 1; 2 (info) and 3 (hint) are ignored

const { values, positionals } = cli('FILE [--baseline INPUT_FILE] [--json]', {
	baseline: { type: 'string' },
	json: { type: 'boolean' },
}, 1);

async function validate(file) {
	const bytes = readBytes(file);
	const dir = path.dirname(path.resolve(file));
	let report;
	try {
		report = await validator.validateBytes(new Uint8Array(bytes), {
			uri: path.basename(file),
			maxIssues: 0, // 0 = report every issue
			externalResourceFunction: (uri) =>
				fs.readFile(path.resolve(dir, decodeURIComponent(uri))).then((data) => new Uint8Array(data)),
		});
	} catch (err) {
		fail(`${file}: validator could not run: ${err}`);
	}
	const issues = report.issues.messages
		.filter((m) => m.severity < SEVERITIES.length)
		.map((m) => ({ severity: SEVERITIES[m.severity], code: m.code, pointer: m.pointer ?? '', message: m.message }));
	return { file, issues };
}

// "severity code" -> number of occurrences
function countByKind(issues) {
	const counts = new Map();
	for (const { severity, code } of issues) {
		const key = `${severity} ${code}`;
		counts.set(key, (counts.get(key) ?? 0) + 1);
	}
	return counts;
}

const checked = await validate(positionals[0]);
const counts = countByKind(checked.issues);
const base = values.baseline === undefined ? undefined : await validate(values.baseline);
const baseCounts = base === undefined ? new Map() : countByKind(base.issues);

// Kinds whose count in FILE exceeds the baseline's (without a baseline: every kind present).
const excess = [...counts]
	.filter(([key, n]) => n > (baseCounts.get(key) ?? 0))
	.map(([key, n]) => {
		const [severity, code] = key.split(' ');
		return { severity, code, count: n, baseline_count: baseCounts.get(key) ?? 0 };
	});
const pass = excess.length === 0;

if (values.json) {
	printJson({
		file: checked.file,
		issues: checked.issues,
		counts: Object.fromEntries(counts),
		baseline: base === undefined ? null : { file: base.file, counts: Object.fromEntries(baseCounts) },
		excess,
		pass,
	});
} else {
	const lines = checked.issues.map(({ severity, code, pointer, message }) => `${severity} ${code} ${pointer || '-'} ${message}`);
	for (const [key, n] of counts) {
		lines.push(`count ${key}: ${n}` + (base === undefined ? '' : ` (baseline ${baseCounts.get(key) ?? 0})`));
	}
	if (base !== undefined) {
		for (const { severity, code, count, baseline_count } of excess) {
			lines.push(`NEW ${severity} ${code}: ${count} in ${checked.file}, ${baseline_count} in ${base.file}`);
		}
	}
	const errors = checked.issues.filter((i) => i.severity === 'error').length;
	const warnings = checked.issues.length - errors;
	const verdict = base === undefined
		? (pass ? 'PASS' : 'FAIL')
		: (pass ? `PASS (no new errors or warnings relative to ${base.file})` : 'FAIL (new errors or warnings)');
	lines.push(`${checked.file}: ${errors} errors, ${warnings} warnings: ${verdict}`);
	process.stdout.write(lines.join('\n') + '\n');
}
// exitCode, not process.exit(): exiting at once can cut off output still queued for a pipe
process.exitCode = pass ? 0 : 1;
