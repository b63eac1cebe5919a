// Reads a dockline MCAP file with @mcap/core's indexed reader, decodes every message from
// its embedded omgidl schema and compares topics, schemas, counts and field values with
// an expectation file: {"topics": {TOPIC: {"schema", "count", "fields": [{index, path, value}]}}}.
// Usage: node check_mcap.mjs FILE.mcap EXPECT.json   (exit 0: all match)
import { readFileSync } from "node:fs";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
import { openMcap } from "./open_mcap.mjs";

// CommonJS packages: named imports are not available from ESM.
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

const [file, expectFile] = process.argv.slice(2);
const expect = JSON.parse(readFileSync(expectFile, "utf8"));
const reader = await openMcap(file);

const failures = [];
const decoders = new Map();
for (const [id, ch] of reader.channelsById) {
  const schema = reader.schemasById.get(ch.schemaId);
  if (!schema || schema.encoding !== "omgidl" || ch.messageEncoding !== "cdr") {
    failures.push(`${ch.topic}: schema encoding ${schema?.encoding}, message encoding ${ch.messageEncoding}`);
    continue;
  }
  const defs = parseIDL(new TextDecoder().decode(schema.data));
  decoders.set(id, { topic: ch.topic, schema: schema.name, reader: new MessageReader(schema.name, defs) });
}

const seen = new Map();
let lastLog = -1n;
for await (const msg of reader.readMessages()) {
  const d = decoders.get(msg.channelId);
  if (!d) continue;
  if (msg.logTime < lastLog) failures.push(`${d.topic}: log times out of order`);
  lastLog = msg.logTime;
  const value = d.reader.readMessage(msg.data);  // throws on a payload that does not match the schema
  if (!seen.has(d.topic)) seen.set(d.topic, []);
  seen.get(d.topic).push(value);
}

const get = (obj, path) => path.split(".").reduce((o, k) => (o == null ? undefined : o[k]), obj);
for (const [topic, want] of Object.entries(expect.topics)) {
  const d = [...decoders.values()].find((x) => x.topic === topic);
  if (!d) { failures.push(`${topic}: no channel`); continue; }
  if (d.schema !== want.schema) failures.push(`${topic}: schema ${d.schema}, expected ${want.schema}`);
  const msgs = seen.get(topic) ?? [];
  if (msgs.length !== want.count) failures.push(`${topic}: ${msgs.length} messages, expected ${want.count}`);
  for (const f of want.fields ?? []) {
    let v = get(msgs[f.index], f.path);
    if (typeof v === "bigint") v = Number(v);
    if (v !== f.value) failures.push(`${topic}[${f.index}].${f.path} = ${v}, expected ${f.value}`);
  }
}
const stats = reader.statistics;
console.log(`read ${file}: ${reader.chunkIndexes.length} chunks, ${stats ? stats.messageCount : "?"} messages, ` +
            `topics ${[...seen.keys()].join(" ")}`);
if (failures.length) {
  for (const f of failures) console.log(`FAIL ${f}`);
  process.exit(1);
}
console.log("npm MCAP check: OK");
