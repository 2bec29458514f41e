// Validates a glTF 2.0 file with the Khronos glTF validator (npm gltf-validator)
// and prints its summary; the full report goes to REPORT.json when asked.
//   node tools/gltf/validate.mjs FILE.glb [REPORT.json]
// Exit status: 0 no errors (warnings and infos are printed), 1 errors, 2 bad use.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const [file, reportPath] = process.argv.slice(2);
if (!file) {
  console.error('usage: node validate.mjs FILE.glb [REPORT.json]');
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(file));
const report = await validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 1000,
  externalResourceFunction: (uri) =>
    new Promise((resolve, reject) => {
      fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
        err ? reject(err.toString()) : resolve(new Uint8Array(data)));
    }),
});
if (reportPath) fs.writeFileSync(reportPath, JSON.stringify(report, null, 2));
const i = report.issues;
console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints; ` +
            `${report.info ? report.info.animationCount : '?'} animations, ${report.info ? report.info.nodeCount ?? '' : ''}`);
for (const m of i.messages.filter((m) => m.severity <= 1).slice(0, 20)) {
  console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer ?? ''}: ${m.message}`);
}
process.exit(i.numErrors > 0 ? 1 : 0);
