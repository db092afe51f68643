// Validate glTF files with the Khronos glTF-Validator (npm package gltf-validator, installed by
// scripts/setup.sh into .cache/gltf-validator). Usage: node scripts/gltf_validate.mjs FILE...
// Prints one JSON line per file: {"file", "errors", "warnings", "messages": [the errors' codes and texts]};
// exits 1 if any file has an error, 3 if the validator is not installed.
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const folder = process.env.LOOKDEV_GLTF_VALIDATOR || path.join(here, "..", ".cache", "gltf-validator");
let validator;
try {
  validator = createRequire(path.join(folder, "package.json"))("gltf-validator");
} catch (e) {
  console.error(`gltf-validator is not installed in ${folder} (scripts/setup.sh installs it)`);
  process.exit(3);
}
let failed = false;
for (const file of process.argv.slice(2)) {
  const full = path.resolve(file);
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(full)), {
    uri: path.basename(full),
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      fs.readFile(path.resolve(path.dirname(full), decodeURIComponent(uri)), (err, data) =>
        err ? reject(err.toString()) : resolve(new Uint8Array(data)));
    }),
  });
  const issues = report.issues;
  const messages = issues.messages.filter((m) => m.severity === 0).map((m) => `${m.code}: ${m.message} (${m.pointer || ""})`);
  if (issues.numErrors > 0) failed = true;
  console.log(JSON.stringify({ file, errors: issues.numErrors, warnings: issues.numWarnings, messages,
    warning_codes: issues.messages.filter((m) => m.severity === 1).map((m) => m.code) }));
}
process.exit(failed ? 1 : 0);
