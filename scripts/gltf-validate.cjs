// Validates glTF/GLB files with the Khronos glTF-Validator (npm `gltf-validator`).
// Usage: node scripts/gltf-validate.cjs MODULE_DIR FILE...
// MODULE_DIR is the npm prefix it was installed into. Prints one JSON line per file:
// {"file", "errors", "warnings", "infos", "hints", "messages": [code: message at pointer]}.
"use strict";
const fs = require("fs");
const path = require("path");

const [moduleDir, ...files] = process.argv.slice(2);
if (!moduleDir || files.length === 0) {
  console.error("usage: node gltf-validate.cjs MODULE_DIR FILE...");
  process.exit(2);
}
const validator = require(path.resolve(moduleDir, "node_modules", "gltf-validator"));

(async () => {
  for (const file of files) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      maxIssues: 0,
      writeTimestamp: false,
    });
    const issues = report.issues;
    console.log(JSON.stringify({
      file,
      errors: issues.numErrors,
      warnings: issues.numWarnings,
      infos: issues.numInfos,
      hints: issues.numHints,
      messages: issues.messages.map((m) => `${m.code}: ${m.message} at ${m.pointer || "-"}`),
    }));
  }
})().catch((e) => {
  console.error(`gltf-validate: ${e}`);
  process.exit(1);
});
