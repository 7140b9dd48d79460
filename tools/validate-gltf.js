#!/usr/bin/env node
// Validates glTF/GLB files with the Khronos glTF validator (npm gltf-validator).
// Usage: node tools/validate-gltf.js FILE...   Prints one JSON summary line per file and exits
// 1 when any file has validation errors, 2 when a file cannot be read. `codes`: every issue's
// code (errors, warnings, infos and hints), e.g. UNUSED_OBJECT.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const dir = path.dirname(path.resolve(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 100,
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      const full = path.resolve(dir, decodeURIComponent(uri));
      if (!full.startsWith(dir + path.sep)) return reject(new Error('outside folder: ' + uri));
      fs.readFile(full, (err, data) => (err ? reject(err) : resolve(new Uint8Array(data))));
    }),
  });
  const i = report.issues;
  const errors = i.messages.filter((m) => m.severity === 0).map((m) => `${m.code} ${m.pointer || ''}: ${m.message}`);
  const codes = [...new Set(i.messages.map((m) => m.code))];
  console.log(JSON.stringify({file, errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos, messages: errors, codes}));
  return i.numErrors;
}

(async () => {
  let failed = 0;
  for (const f of process.argv.slice(2)) {
    try {
      if (await validate(f)) failed = 1;
    } catch (e) {
      console.log(JSON.stringify({file: f, error: String(e)}));
      process.exit(2);
    }
  }
  process.exit(failed);
})();
