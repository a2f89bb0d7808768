// Validate a .glb with the Khronos glTF validator; print its report (JSON) on stdout.
// Usage: node validate-gltf.js FILE.glb
const fs = require("fs");
const validator = require("gltf-validator");

const path = process.argv[2];
validator
  .validateBytes(new Uint8Array(fs.readFileSync(path)), { maxIssues: 100 })
  .then((report) => process.stdout.write(JSON.stringify(report)))
  .catch((error) => {
    process.stderr.write(`validator failed: ${error}\n`);
    process.exit(1);
  });
