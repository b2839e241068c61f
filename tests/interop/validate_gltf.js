// Runs the Khronos glTF-Validator (npm package gltf-validator) on each file given and prints one
// JSON line per file: {"file", "errors", "warnings", "infos", "messages": [codes]}.
// Usage: node validate_gltf.js MODULE_DIR FILE...   (MODULE_DIR holds node_modules/gltf-validator)
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require(path.join(process.argv[2], 'node_modules', 'gltf-validator'));

async function main() {
  let failed = false;
  for (const file of process.argv.slice(3)) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(bytes, {
      uri: file,
      format: file.endsWith('.glb') ? 'glb' : 'gltf',
    });
    const i = report.issues;
    console.log(JSON.stringify({
      file, errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos,
      messages: i.messages.map((m) => `${m.code} ${m.pointer || ''} ${m.message}`),
    }));
    if (i.numErrors || i.numWarnings) failed = true;
  }
  process.exit(failed ? 1 : 0);
}
main().catch((e) => { console.error(e); process.exit(2); });
