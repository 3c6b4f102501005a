#!/usr/bin/env node
// Runs a cohex ONNX export (cohex export --format onnx) in ONNX Runtime and prints its logits.
//
//   NODE_PATH=build/node/node_modules node scripts/onnx_check.js MODEL.onnx INPUTS.json
//
// INPUTS.json: a list of batches, each {"input_ids": [[...], ...], "attention_mask": [[...],
// ...], "token_type_ids": [[...], ...]} (token_type_ids only where the graph has that input;
// the rows of a batch of equal length). Prints {"logits": [batch, ...]} on stdout, each batch's
// logits a list of rows. One session runs every batch, with 2 intra-op threads and ONNX
// Runtime's default (all) graph optimisations, as a deployment would.
'use strict';
const fs = require('fs');
const ort = require('onnxruntime-node');

function int64Tensor(rows) {
  const seq = rows.length ? rows[0].length : 0;
  const data = new BigInt64Array(rows.length * seq);
  rows.forEach((row, i) => {
    if (row.length !== seq) throw new Error(`row ${i} has ${row.length} ids, row 0 has ${seq}`);
    row.forEach((v, j) => { data[i * seq + j] = BigInt(v); });
  });
  return new ort.Tensor('int64', data, [rows.length, seq]);
}

async function main() {
  const [modelPath, inputsPath] = process.argv.slice(2);
  if (!modelPath || !inputsPath) {
    console.error('usage: onnx_check.js MODEL.onnx INPUTS.json');
    process.exit(2);
  }
  const batches = JSON.parse(fs.readFileSync(inputsPath, 'utf8'));
  const session = await ort.InferenceSession.create(modelPath, {intraOpNumThreads: 2});
  const logits = [];
  for (const [b, inputs] of batches.entries()) {
    const feeds = {};
    for (const name of session.inputNames) {
      if (!(name in inputs)) throw new Error(`${inputsPath}: batch ${b} has no "${name}"`);
      feeds[name] = int64Tensor(inputs[name]);
    }
    const out = (await session.run(feeds)).logits;
    const [rows, labels] = out.dims;
    const batch = [];
    for (let i = 0; i < rows; ++i) batch.push(Array.from(out.data.slice(i * labels, (i + 1) * labels)));
    logits.push(batch);
  }
  process.stdout.write(JSON.stringify({logits}) + '\n');
}

main().catch((e) => {
  console.error(`onnx_check.js: ${e.message}`);
  process.exit(1);
});
