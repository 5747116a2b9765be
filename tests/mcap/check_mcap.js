// SPDX-License-Identifier: Apache-2.0
// An independent reader of followd's recordings: the MCAP project's own TypeScript reader (@mcap/core,
// @mcap/nodejs) reads the file, checks its CRCs, and lists channels, schemas, message counts and time order;
// each JSON message of a Foxglove type is validated against Foxglove's published JSON schema
// (@foxglove/schemas). Prints one JSON summary on stdout; exits 1 on any problem, naming it.
//   node check_mcap.js FILE.mcap           the whole file, through its index (summary, chunk CRCs)
//   node check_mcap.js --stream FILE.mcap  record by record from the start, as for a file cut short: reads
//                                          every complete chunk and reports where the data ends
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const foxglove = require("@foxglove/schemas/jsonschema");
const Ajv = require("ajv");

const ajv = new Ajv({ strict: false, allErrors: false });
const validators = {};
for (const [name, schema] of Object.entries(foxglove)) {
  if (schema && typeof schema === "object" && typeof schema.title === "string") {
    try {
      validators[schema.title] = ajv.compile(schema);
    } catch (e) {
      // A schema this validator cannot compile is not one followd writes.
    }
  }
}

const problems = [];
function problem(what) {
  if (problems.length < 20) problems.push(what);
}

const decoder = new TextDecoder();
const span = { first: undefined, last: undefined };
function check(channels, schemas, counts, last, invalid, m) {
  if (span.first === undefined || m.logTime < span.first) span.first = m.logTime;
  if (span.last === undefined || m.logTime > span.last) span.last = m.logTime;
  const channel = channels.get(m.channelId);
  if (!channel) return problem(`message on unknown channel ${m.channelId}`);
  counts[channel.topic] = (counts[channel.topic] || 0) + 1;
  const t = m.logTime;
  if (last[channel.topic] !== undefined && t < last[channel.topic]) {
    problem(`${channel.topic}: log time ${t} before ${last[channel.topic]}`);
  }
  last[channel.topic] = t;
  let json;
  try {
    json = JSON.parse(decoder.decode(m.data));
  } catch (e) {
    return problem(`${channel.topic}: message ${m.sequence} is not JSON: ${e.message}`);
  }
  const schema = schemas.get(channel.schemaId);
  const validate = schema && validators[schema.name];
  if (validate && !validate(json)) {
    invalid[channel.topic] = (invalid[channel.topic] || 0) + 1;
    problem(`${channel.topic} (${schema.name}) message ${m.sequence}: ${ajv.errorsText(validate.errors)}`);
  }
}

function summary(channels, schemas, counts, invalid, extra) {
  const out = { channels: {}, problems, first_ns: span.first, last_ns: span.last, ...extra };
  for (const c of channels.values()) {
    const s = schemas.get(c.schemaId);
    out.channels[c.topic] = {
      schema: s ? s.name : "",
      encoding: c.messageEncoding,
      schema_encoding: s ? s.encoding : "",
      messages: counts[c.topic] || 0,
      invalid: invalid[c.topic] || 0,
      validated: !!(s && validators[s.name]),
    };
  }
  return out;
}

async function indexed(path) {
  const handle = await fs.promises.open(path, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
    const channels = reader.channelsById, schemas = reader.schemasById;
    const counts = {}, last = {}, invalid = {};
    let previous = -1n, total = 0;
    // In log-time order across the file; every chunk's CRC is checked as it is read.
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      if (m.logTime < previous) problem(`messages out of log-time order at ${m.logTime}`);
      previous = m.logTime;
      ++total;
      check(channels, schemas, counts, last, invalid, m);
    }
    const stats = reader.statistics;
    if (stats && Number(stats.messageCount) !== total) {
      problem(`the summary counts ${stats.messageCount} messages, the file holds ${total}`);
    }
    const metadata = {};
    for (const idx of reader.metadataIndexes) {
      for await (const r of reader.readMetadata({ name: idx.name })) {
        metadata[r.name] = Object.fromEntries(r.metadata);
      }
    }
    return summary(channels, schemas, counts, invalid, {
      messages: total,
      chunks: reader.chunkIndexes.length,
      library: reader.header.library,
      profile: reader.header.profile,
      metadata_keys: Object.fromEntries(Object.entries(metadata).map(([k, v]) => [k, Object.keys(v).length])),
      metadata,
    });
  } finally {
    await handle.close();
  }
}

function stream(path) {
  const data = fs.readFileSync(path);
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(data);
  const channels = new Map(), schemas = new Map();
  const counts = {}, last = {}, invalid = {};
  let total = 0, footer = false, error = "";
  for (;;) {
    let record;
    try {
      record = reader.nextRecord();
    } catch (e) {
      error = e.message;
      break;
    }
    if (!record) break;
    if (record.type === "Schema") schemas.set(record.id, record);
    if (record.type === "Channel") channels.set(record.id, record);
    if (record.type === "Footer") footer = true;
    if (record.type === "Message") {
      ++total;
      check(channels, schemas, counts, last, invalid, record);
    }
  }
  return summary(channels, schemas, counts, invalid, {
    messages: total,
    complete: footer && reader.done(),
    bytes: data.length,
    stopped: error,
  });
}

async function main() {
  const args = process.argv.slice(2);
  const streaming = args[0] === "--stream";
  const path = streaming ? args[1] : args[0];
  if (!path) {
    console.error("usage: node check_mcap.js [--stream] FILE.mcap");
    process.exit(64);
  }
  let out;
  try {
    out = streaming ? stream(path) : await indexed(path);
  } catch (e) {
    console.log(JSON.stringify({ problems: [`${path}: ${e.message}`] }));
    process.exit(1);
  }
  console.log(JSON.stringify(out, (k, v) => (typeof v === "bigint" ? Number(v) : v)));
  process.exit(problems.length ? 1 : 0);
}
main();
