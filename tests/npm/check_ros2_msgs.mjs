// The generated ROS 2 interface package (idl/ros2/dockline_msgs) against dockline's own
// bytes: every .msg file is parsed with @foxglove/rosmsg (with its dependencies in
// rosbag2's concatenated form), and one filled sample of every dockline type, serialized
// by Cyclone, is decoded with @foxglove/rosmsg2-serialization through those definitions;
// the values must equal dockline's own decoding (reflect::to_json) field for field, and
// the .msg constants the IDL's.
// Usage: node check_ros2_msgs.mjs MSG_DIR SAMPLES.json   (exit 0: all equal)
import { readFileSync, readdirSync } from "node:fs";
import rosmsg from "@foxglove/rosmsg";
import rosmsg2 from "@foxglove/rosmsg2-serialization";

const { parse } = rosmsg;
const { MessageReader } = rosmsg2;
const [msgDir, samplesFile] = process.argv.slice(2);
const samples = JSON.parse(readFileSync(samplesFile, "utf8")).types;
const PKG = "dockline_msgs";
const PRIMS = new Set(["bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
  "uint64", "float32", "float64", "string", "wstring"]);
const failures = [];

const textOf = (name) => readFileSync(`${msgDir}/${name}.msg`, "utf8");
// The .msg text with every type it uses after it, as rosbag2 stores a ros2msg schema.
function withDependencies(name) {
  const order = [], seen = new Set([name]);
  const visit = (n) => {
    for (const line of textOf(n).split("\n")) {
      const m = line.replace(/#.*/, "").trim().match(/^([A-Za-z0-9_/]+)(?:<=\d+)?(?:\[[^\]]*\])?\s+[a-z]/);
      if (!m || PRIMS.has(m[1]) || line.includes("=")) continue;
      const dep = m[1].includes("/") ? m[1].split("/").at(-1) : m[1];
      if (!seen.has(dep)) { seen.add(dep); order.push(dep); visit(dep); }
    }
  };
  visit(name);
  return [textOf(name), ...order.map((d) => `${"=".repeat(80)}\nMSG: ${PKG}/${d}\n${textOf(d)}`)].join("\n");
}

const plain = (v) => {
  if (typeof v === "bigint") return Number(v);
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
};
function compare(path, got, want) {
  if (Array.isArray(want)) {
    if (!Array.isArray(got) || got.length !== want.length) return failures.push(`${path}: ${JSON.stringify(got)} vs ${JSON.stringify(want)}`);
    want.forEach((w, i) => compare(`${path}[${i}]`, got[i], w));
  } else if (want && typeof want === "object") {
    const gk = Object.keys(got ?? {}), wk = Object.keys(want);
    if (gk.join() !== wk.join()) return failures.push(`${path}: fields ${gk.join(",")} vs ${wk.join(",")}`);
    for (const k of wk) compare(`${path}.${k}`, got[k], want[k]);
  } else if (got !== want) {
    failures.push(`${path}: ${JSON.stringify(got)} vs ${JSON.stringify(want)}`);
  }
}

const files = new Set(readdirSync(msgDir).filter((f) => f.endsWith(".msg")).map((f) => f.slice(0, -4)));
let fields = 0, constants = 0;
for (const s of samples) {
  const name = s.ros_name.split("/").at(-1);
  if (!files.delete(name)) { failures.push(`${s.ros_name}: no ${name}.msg`); continue; }
  let defs;
  try {
    defs = parse(withDependencies(name), { ros2: true });
  } catch (e) {
    failures.push(`${name}.msg: @foxglove/rosmsg refuses it: ${e.message}`);
    continue;
  }
  const bytes = Uint8Array.from(s.cdr.match(/../g).map((h) => parseInt(h, 16)));
  let value;
  try {
    value = plain(new MessageReader(defs).readMessage(bytes));
  } catch (e) {
    failures.push(`${name}: dockline's bytes do not decode: ${e.message}`);
    continue;
  }
  compare(name, value, s.value);
  fields += JSON.stringify(s.value).split(":").length - 1;
  const got = defs[0].definitions.filter((d) => d.isConstant).map((d) => [d.name, String(d.value)]);
  const want = s.constants.map((c) => [c.name.split("__").slice(1).join("__"), c.value.replace(/^"|"$/g, "")]);
  if (JSON.stringify(got) !== JSON.stringify(want)) failures.push(`${name}: constants ${JSON.stringify(got)} vs ${JSON.stringify(want)}`);
  constants += want.length;
}
// What is left: messages of constants only (ParamType), which no sample has.
for (const f of files) {
  try {
    const defs = parse(withDependencies(f), { ros2: true });
    if (defs[0].definitions.some((d) => !d.isConstant)) failures.push(`${f}.msg: not a message of any dockline type`);
  } catch (e) {
    failures.push(`${f}.msg: @foxglove/rosmsg refuses it: ${e.message}`);
  }
}
if (failures.length) {
  for (const f of failures.slice(0, 20)) console.error(`FAIL: ${f}`);
  process.exit(1);
}
console.log(`ros2 msgs ok: types=${samples.length} fields=${fields} constants=${constants} constants_only=${[...files].join(",")}`);
