// Writes a rosbag2-style MCAP file (profile "ros2", schema encoding ros2msg with the
// `===`-separated dependencies, CDR from @foxglove/rosmsg2-serialization, the channel
// metadata rosbag2 writes) and OUT.json with the values of every message, for unit_mcap's
// "[.npm_ros2]" case: `dockline bag echo --json` must print the same values.
// Types: std_msgs/msg/String; a test_msgs-style type with every primitive, bounded and
// unbounded strings and sequences, fixed arrays, constants, a default value, a nested
// type, builtin_interfaces/Time and comments; std_msgs/msg/Empty.
// Usage: node write_ros2_bag.mjs OUT.mcap OUT.json
import { open, writeFile } from "node:fs/promises";
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";

const [outFile, outJson] = process.argv.slice(2);
if (!outFile || !outJson) {
  console.error("usage: node write_ros2_bag.mjs OUT.mcap OUT.json");
  process.exit(2);
}
const sep = "=".repeat(80);
const schemas = {
  "std_msgs/msg/String": "# A string, as in std_msgs\nstring data\n",
  "dockline_test/msg/Everything": [
    "# test_msgs/BasicTypes and friends",
    "int32 ANSWER=42",
    "string GREETING=\"hello # not a comment\"",
    "bool bool_value",
    "byte byte_value",
    "char char_value",
    "float32 float32_value",
    "float64 float64_value 1.5  # a default value",
    "int8 int8_value",
    "uint8 uint8_value",
    "int16 int16_value",
    "uint16 uint16_value",
    "int32 int32_value",
    "uint32 uint32_value",
    "int64 int64_value",
    "uint64 uint64_value",
    "string string_value",
    "string<=10 bounded_string",
    "int32[3] fixed_array",
    "float64[] unbounded_sequence",
    "uint8[<=4] bounded_sequence",
    "builtin_interfaces/Time stamp",
    "Nested single",
    "Nested[] nested_sequence",
    sep,
    "MSG: dockline_test/Nested",
    "float64 x",
    "string label",
    "int16[2] pair",
    sep,
    "MSG: builtin_interfaces/Time",
    "int32 sec",
    "uint32 nanosec",
    "",
  ].join("\n"),
  "std_msgs/msg/Empty": "",
};
const topics = [
  { topic: "/chatter", type: "std_msgs/msg/String" },
  { topic: "/everything", type: "dockline_test/msg/Everything" },
  { topic: "/empty", type: "std_msgs/msg/Empty" },
];
const qos = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n" +
  "  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n" +
  "    nsec: 4294967295\n  avoid_ros_namespace_conventions: false\n";

function message(type, i) {
  if (type === "std_msgs/msg/String") return { data: i % 4 === 1 ? "" : `hello ${i}` };
  if (type === "std_msgs/msg/Empty") return {};
  return {
    bool_value: i % 2 === 1,
    byte_value: (i * 7) & 0xff,
    char_value: 65 + (i % 26),
    float32_value: 0.25 * i - 3,  // exact in float32
    float64_value: Math.PI * i,
    int8_value: -128 + i,
    uint8_value: 255 - i,
    int16_value: -32768 + i,
    uint16_value: 65535 - i,
    int32_value: -2147483648 + i,
    uint32_value: 4294967295 - i,
    int64_value: -(2n ** 62n) + BigInt(i),
    uint64_value: 2n ** 63n + BigInt(i),
    string_value: "x".repeat(i),
    bounded_string: "abc".slice(0, i % 4),
    fixed_array: Int32Array.from([i, -i, 7]),
    unbounded_sequence: Float64Array.from({ length: i % 5 }, (_, k) => k + 0.5),
    bounded_sequence: Uint8Array.from({ length: i % 5 }, (_, k) => k * 3),
    stamp: { sec: 1700000000 + i, nanosec: 123456789 },
    single: { x: -i, label: `n${i}`, pair: Int16Array.from([i, -1]) },
    nested_sequence: Array.from({ length: i % 3 }, (_, k) => ({ x: k, label: "", pair: Int16Array.from([k, k]) })),
  };
}

// JSON of what was written: typed arrays as lists, 64-bit integers as their digits.
function plain(v) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}

const fh = await open(outFile, "w");
let pos = 0n;
const writable = { position: () => pos, write: async (b) => { await fh.write(b); pos += BigInt(b.byteLength); } };
const w = new McapWriter({ writable, chunkSize: 4096 });
await w.start({ profile: "ros2", library: "dockline write_ros2_bag.mjs (as rosbag2)" });
const ids = {};
const writers = {};
for (const { topic, type } of topics) {
  const sid = await w.registerSchema({ name: type, encoding: "ros2msg", data: new TextEncoder().encode(schemas[type]) });
  ids[topic] = await w.registerChannel({
    topic, schemaId: sid, messageEncoding: "cdr", metadata: new Map([["offered_qos_profiles", qos]]),
  });
  writers[topic] = new MessageWriter(parse(schemas[type], { ros2: true }));
}
const expect = {};
for (let i = 0; i < 12; i++) {
  for (const { topic, type } of topics) {
    const m = message(type, i);
    const t = 1_000_000_000n + BigInt(i) * 100_000_000n;
    await w.addMessage({ channelId: ids[topic], sequence: i, logTime: t, publishTime: t, data: writers[topic].writeMessage(m) });
    (expect[topic] ??= []).push(type === "std_msgs/msg/Empty" ? { structure_needs_at_least_one_member: 0 } : plain(m));
  }
}
await w.end();
await fh.close();
await writeFile(outJson, JSON.stringify(expect, null, 1));
console.log(`wrote ${outFile}: ${topics.length} topics, 12 messages each`);
