// tests/bids_check.js - summarise the JSON report of bids-validator --json
// (argv[2]) for the shell tests, one fact per line:
//   errors N / warnings N
//   error CODE KEY FILE        (each error, first file)
//   warning CODE KEY
//   datatype NAME              (summary.dataTypes)
//   subject LABEL              (summary.subjects)
'use strict';
const fs = require('fs');
const r = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const errs = r.issues.errors || [], warns = r.issues.warnings || [];
console.log('errors ' + errs.length);
console.log('warnings ' + warns.length);
for (const i of errs) {
    const f = (i.files || [])[0];
    const p = f && f.file ? f.file.relativePath : '-';
    console.log('error ' + i.code + ' ' + i.key + ' ' + p);
}
for (const i of warns) console.log('warning ' + i.code + ' ' + i.key);
for (const d of r.summary.dataTypes || []) console.log('datatype ' + d);
for (const s of r.summary.subjects || []) console.log('subject ' + s);
