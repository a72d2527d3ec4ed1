// Validates glTF/GLB files with the Khronos glTF-Validator; fails on any
// error or warning. Usage: node validate_gltf.mjs [--like RIG.glb] FILE...
// --like: a file made from an artist's rig may keep the warnings the rig
// itself has (same code at the same place); any other warning still fails.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const dir = path.dirname(file);
  return validator.validateBytes(bytes, {
    uri: file,
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        const p = path.resolve(dir, decodeURIComponent(uri));
        if (!p.startsWith(path.resolve(dir))) return reject(new Error('uri leaves the folder: ' + uri));
        fs.readFile(p, (err, data) => (err ? reject(err) : resolve(new Uint8Array(data))));
      }),
  });
}

let args = process.argv.slice(2);
let allowed = new Set();
if (args[0] === '--like') {
  const rig = await validate(args[1]);
  for (const m of rig.issues.messages) if (m.severity === 1) allowed.add(`${m.code} ${m.pointer || ''}`);
  args = args.slice(2);
}
let failed = false;
for (const file of args) {
  const report = await validate(file);
  const i = report.issues;
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
  let newWarnings = 0;
  for (const m of i.messages) {
    const kept = m.severity === 1 && allowed.has(`${m.code} ${m.pointer || ''}`);
    if (m.severity === 1 && !kept) newWarnings += 1;
    if (m.severity <= 1) {
      console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}${kept ? ' (as in the rig)' : ''}`);
    }
  }
  if (allowed.size) console.log(`${file}: ${newWarnings} warnings the rig does not have`);
  if (i.numErrors > 0 || newWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
