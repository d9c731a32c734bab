// Validates a .gltf/.glb file with the Khronos glTF validator (installed by
// scripts/setup_validator.sh) and prints its report as JSON on stdout.
// Usage: node scripts/validate_gltf.js FILE
"use strict";
const fs = require("fs");
const path = require("path");
const folder = process.env.SPLINEVIEW_GLTF_VALIDATOR
    || path.join(__dirname, "..", ".tools", "gltf-validator");
const validator = require(path.join(path.resolve(folder), "node_modules", "gltf-validator"));
const file = process.argv[2];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 100,
}).then((report) => {
    process.stdout.write(JSON.stringify(report));
}).catch((error) => {
    process.stderr.write(String(error) + "\n");
    process.exit(2);
});
