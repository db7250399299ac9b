// Validates a .gltf with the Khronos glTF-Validator (npm gltf-validator); prints its counts and every
// error, exits 1 on any error. Usage: node validate.js scene.gltf
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');
const file = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 1000,
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    try { resolve(new Uint8Array(fs.readFileSync(path.resolve(path.dirname(file), decodeURIComponent(uri))))); } catch (e) { reject(e.toString()); }
  }),
}).then((report) => {
  const i = report.issues;
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
  for (const m of i.messages) if (m.severity === 0) console.log(`  error ${m.code}: ${m.message} (${m.pointer || ''})`);
  for (const m of i.messages) if (m.severity === 1) console.log(`  warning ${m.code}: ${m.message} (${m.pointer || ''})`);
  process.exit(i.numErrors === 0 ? 0 : 1);
}, (error) => { console.log(`${file}: the validator failed: ${error}`); process.exit(1); });
