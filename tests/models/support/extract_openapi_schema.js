#!/usr/bin/env node
// Extracts one schema of an OpenAPI document into a self-contained JSON Schema: the schema itself
// plus every component it reaches through $ref, under "$defs", with each $ref rewritten to point
// there. Recursive schemas stay finite because references are kept, not expanded.
//   usage: node extract_openapi_schema.js OPENAPI.yaml SCHEMA_NAME OUT.json
'use strict';
const fs = require('fs');
const yaml = require('js-yaml');

const [specPath, rootName, outPath] = process.argv.slice(2);
if (!specPath || !rootName || !outPath) {
  console.error('usage: extract_openapi_schema.js OPENAPI.yaml SCHEMA_NAME OUT.json');
  process.exit(2);
}
const spec = yaml.load(fs.readFileSync(specPath, 'utf8'));
const components = (spec.components && spec.components.schemas) || {};
if (!components[rootName]) {
  console.error(`${specPath}: no schema named ${rootName} under components.schemas`);
  process.exit(1);
}

const prefix = '#/components/schemas/';
const defs = {};
const pending = [rootName];

function rewrite(node) {
  if (Array.isArray(node)) return node.map(rewrite);
  if (node === null || typeof node !== 'object') return node;
  const out = {};
  for (const [key, value] of Object.entries(node)) {
    if (key === '$ref' && typeof value === 'string') {
      if (!value.startsWith(prefix)) throw new Error(`unsupported reference ${value}`);
      const name = value.slice(prefix.length);
      if (!components[name]) throw new Error(`dangling reference ${value}`);
      if (!(name in defs) && !pending.includes(name)) pending.push(name);
      out[key] = `#/$defs/${name}`;
    } else {
      out[key] = rewrite(value);
    }
  }
  return out;
}

while (pending.length > 0) {
  const name = pending.shift();
  defs[name] = null;  // reserve: a schema that refers to itself must not be queued again
  defs[name] = rewrite(components[name]);
}
const root = { $ref: `#/$defs/${rootName}`, $defs: defs };
fs.writeFileSync(outPath, JSON.stringify(root, null, 1));
console.log(`${rootName}: ${Object.keys(defs).length} schemas written to ${outPath}`);
