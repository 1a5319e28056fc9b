// Validate one glTF 2.0 asset (.glb or .gltf) with the Khronos glTF validator.
//
//   node tools/gltf-validate/validate.mjs FILE [--max-issues N]
//
// Prints the validator's JSON report on stdout. Exit status: 0 without errors, 1 when the
// report has errors, 2 on a usage or read failure (message on stderr).
import { readFile } from "node:fs/promises";
import { basename } from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
let validator;
try {
  validator = require("gltf-validator");
} catch (e) {
  console.error("gltf-validator is not installed: run `make venv` " +
                "(or `cd tools/gltf-validate && npm install --no-audit --no-fund`)");
  process.exit(2);
}

const args = process.argv.slice(2);
let maxIssues = 0; // 0 = report every issue
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === "--max-issues") maxIssues = Number(args[++i]);
  else files.push(args[i]);
}
if (files.length !== 1) {
  console.error("usage: node validate.mjs FILE.glb [--max-issues N]");
  process.exit(2);
}

let bytes;
try {
  bytes = new Uint8Array(await readFile(files[0]));
} catch (e) {
  console.error(`cannot read ${files[0]}: ${e.message}`);
  process.exit(2);
}

const report = await validator.validateBytes(bytes, {
  uri: basename(files[0]),
  maxIssues,
  // A .glb carries its buffer inside; anything external is an error of the exporter.
  externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
});
console.log(JSON.stringify(report, null, 2));
process.exit(report.issues.numErrors > 0 ? 1 : 0);
