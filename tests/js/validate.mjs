// Validate one glTF file with Khronos glTF-Validator; print its JSON report on stdout.
// Usage: node tests/js/validate.mjs FILE.gltf|FILE.glb
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import validator from "gltf-validator";

const path = process.argv[2];
const report = await validator.validateBytes(new Uint8Array(readFileSync(path)), {
  uri: path,
  externalResourceFunction: (uri) =>
    Promise.resolve(new Uint8Array(readFileSync(join(dirname(path), decodeURIComponent(uri))))),
});
console.log(JSON.stringify(report));
