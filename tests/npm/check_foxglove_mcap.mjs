// Reads a SIL recording made with `dockline record --foxglove` with Foxglove's libraries:
// @mcap/core reads the file, and every message on a Foxglove channel is decoded with
// Foxglove's own IDL (@foxglove/schemas), not the schema text in the file. Checks the
// camera frames are images the Image panel can show (a supported encoding, step * height
// bytes) with the pixels of dockline's Image_ of the same stamp, the sonar fans mono8
// images, and the poses unit-quaternion transforms in the NED world frame.
// With LAYOUT (config/foxglove/sil.layout.json): every topic the layout's panels name
// (vehicle namespace `vehicle` read as VEHICLE_NS) is a channel of the recording.
// Usage: node check_foxglove_mcap.mjs FILE.mcap VEHICLE_NS [LAYOUT]   (exit 0: all good)
import { readFileSync } from "node:fs";
import { openMcap } from "./open_mcap.mjs";
import { foxgloveReader, channelReader } from "./foxglove_schemas.mjs";

const [file, vns, layoutFile] = process.argv.slice(2);
const reader = await openMcap(file);
const failures = [];
// RawImage encodings Foxglove's Image panel decodes (docs: foxglove.RawImage).
const panelEncodings = new Set(["rgb8", "rgba8", "bgr8", "bgra8", "bgr8", "32FC1", "bayer_rggb8", "bayer_bggr8",
  "bayer_gbrg8", "bayer_grbg8", "mono8", "8UC1", "mono16", "16UC1", "yuv422", "uyvy", "yuyv", "yuv422_yuy2", "8UC3"]);

const topics = {
  image: `/${vns}/camera/image`,
  foxImage: `/foxglove/${vns}/camera/image`,
  foxSonar: `/foxglove/${vns}/sonar/image`,
  foxNav: `/foxglove/${vns}/nav/state`,
};
const decoders = new Map();
for (const [id, ch] of reader.channelsById) {
  const schema = reader.schemasById.get(ch.schemaId);
  if (!schema) continue;
  if (ch.topic.startsWith("/foxglove/")) {
    if (!schema.name.startsWith("foxglove::")) failures.push(`${ch.topic}: schema ${schema.name}`);
    decoders.set(id, { topic: ch.topic, reader: foxgloveReader(schema.name) });
  } else if (ch.topic === topics.image) {
    decoders.set(id, { topic: ch.topic, reader: channelReader(schema.name, new TextDecoder().decode(schema.data)) });
  }
}
for (const t of Object.values(topics))
  if (![...decoders.values()].some((d) => d.topic === t)) failures.push(`${t}: no channel`);

const frames = new Map();  // stamp -> {image, fox}
const count = {};
let fan = null;
for await (const msg of reader.readMessages()) {
  const d = decoders.get(msg.channelId);
  if (!d) continue;
  const m = d.reader.readMessage(msg.data);
  count[d.topic] = (count[d.topic] ?? 0) + 1;
  if (d.topic === topics.image) {
    frames.set(BigInt(m.header.stamp_ns), { ...frames.get(BigInt(m.header.stamp_ns)), image: m });
  } else if (d.topic === topics.foxImage || d.topic === topics.foxSonar) {
    if (!panelEncodings.has(m.encoding)) failures.push(`${d.topic}: encoding ${m.encoding} is not one the Image panel shows`);
    if (m.data.length !== m.step * m.height || m.step < m.width) failures.push(`${d.topic}: ${m.data.length} bytes, ${m.height} rows of ${m.step} for width ${m.width}`);
    if (d.topic === topics.foxImage) {
      const k = BigInt(m.timestamp.sec) * 1000000000n + BigInt(m.timestamp.nsec);
      frames.set(k, { ...frames.get(k), fox: m });
    } else {
      if (m.encoding !== "mono8") failures.push(`${d.topic}: fan encoding ${m.encoding}`);
      fan = fan ?? m;
    }
  } else if (d.topic === topics.foxNav) {
    const q = m.rotation;
    if (Math.abs(Math.hypot(q.x, q.y, q.z, q.w) - 1) > 1e-9) failures.push(`${d.topic}: rotation ${JSON.stringify(q)}`);
    if (m.parent_frame_id !== "ned" || m.child_frame_id !== vns) failures.push(`${d.topic}: ${m.parent_frame_id} -> ${m.child_frame_id}`);
  }
}
if (layoutFile) {
  const layout = JSON.parse(readFileSync(layoutFile, "utf8"));
  const have = new Set([...reader.channelsById.values()].map((c) => c.topic));
  const named = new Set();
  const add = (s) => named.add(s.replace(/[.[].*$/, "").replace(/^(\/foxglove)?\/vehicle\//, `$1/${vns}/`));
  JSON.stringify(layout.configById, (k, v) => {  // topics as values and as keys ("topics": {TOPIC: ...})
    if (k.startsWith("/")) add(k);
    if (typeof v === "string" && v.startsWith("/")) add(v);
    return v;
  });
  for (const t of named) if (!have.has(t)) failures.push(`layout names ${t}, which the recording does not have`);
  if (named.size < 6) failures.push(`layout names only ${[...named].join(" ")}`);
}
let same = 0;
for (const [k, f] of frames) {
  if (!f.image || !f.fox) {
    failures.push(`frame ${k}: ${f.image ? "no RawImage" : "no Image_"}`);
    continue;
  }
  if (f.image.width !== f.fox.width || f.image.height !== f.fox.height || f.image.encoding !== f.fox.encoding ||
      Buffer.compare(Buffer.from(f.image.data), Buffer.from(f.fox.data)) !== 0)
    failures.push(`frame ${k}: RawImage differs from Image_`);
  else ++same;
}
if (same < 1) failures.push("no camera frame in the recording");
if (!fan) failures.push("no sonar fan");
if (failures.length) {
  for (const f of failures.slice(0, 20)) console.error(`FAIL: ${f}`);
  process.exit(1);
}
const any = [...frames.values()][0].fox;
console.log(`foxglove mcap ok: frames=${same} ${any.width}x${any.height} ${any.encoding}, fans=${count[topics.foxSonar]} ` +
            `${fan.width}x${fan.height}, poses=${count[topics.foxNav]}`);
