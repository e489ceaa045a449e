// Validates a .gltf or .glb file with the Khronos glTF validator and prints its report as JSON.
// Usage: NODE_PATH=<folder holding gltf-validator> node validate_gltf.js FILE
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const file = process.argv[2];
const folder = path.dirname(file);
validator
  .validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(folder, decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  })
  .then((report) => {
    process.stdout.write(JSON.stringify(report, null, 1));
  })
  .catch((error) => {
    process.stderr.write(`validation failed: ${error}\n`);
    process.exit(1);
  });
