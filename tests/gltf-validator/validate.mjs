// Validate a .glb or .gltf file with the Khronos glTF-Validator and print its
// report as JSON on stdout.
//
//   node tests/gltf-validator/validate.mjs FILE.glb|FILE.gltf [--quiet]
//
// Setup (once, needs the npm registry): `npm ci` in this folder; the package
// version is pinned in package.json / package-lock.json and node_modules is
// not committed.  The tests (tests/io/gltf_export_test.cpp) run this script
// when node and node_modules/gltf-validator are present, and skip otherwise.
//
// External resources (the .bin of a .gltf) are read from beside the file, so
// they are validated too.  --quiet prints only the one-line summary (stderr).
//
// Exit status: 0 no errors and no warnings (infos and hints are fine);
// 1 at least one error or warning; 2 bad usage, unreadable file, or the
// validator could not parse the input at all; 3 the validator is not installed.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import process from 'node:process';

const args = process.argv.slice(2);
const quiet = args.includes('--quiet');
const files = args.filter((a) => a !== '--quiet');
if (files.length !== 1 || files[0].startsWith('-')) {
  console.error('usage: node validate.mjs FILE.glb|FILE.gltf [--quiet]');
  process.exit(2);
}
const file = path.resolve(files[0]);

let validator;
try {
  validator = await import('gltf-validator');
} catch {
  console.error(`validate.mjs: gltf-validator is not installed; run: (cd ${path.dirname(new URL(import.meta.url).pathname)} && npm ci)`);
  process.exit(3);
}

let bytes;
try {
  bytes = new Uint8Array(await readFile(file));
} catch (e) {
  console.error(`validate.mjs: cannot read ${file}: ${e.message}`);
  process.exit(2);
}

let report;
try {
  report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // all of them
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
} catch (e) {
  console.error(`validate.mjs: the validator rejected ${file}: ${e}`);
  process.exit(2);
}

const i = report.issues;
if (!quiet) console.log(JSON.stringify(report, null, 2));
console.error(`${path.basename(file)}: ${i.numErrors} errors, ${i.numWarnings} warnings, ` +
              `${i.numInfos} infos, ${i.numHints} hints (glTF-Validator ${report.validatorVersion})`);
process.exit(i.numErrors > 0 || i.numWarnings > 0 ? 1 : 0);
