// Connects to a running dockline foxglove-bridge with Foxglove's own client
// (@foxglove/ws-protocol's FoxgloveClient over `ws`), subscribes to a vehicle's camera
// (dockline's Image_ and its foxglove::RawImage form), sonar fan, pose and guidance state,
// decodes them (Foxglove's channels with Foxglove's own IDL from @foxglove/schemas), and
// checks that the RawImage carries the same pixels as the Image_ of the same stamp. Then
// a second, raw connection sends malformed requests and expects status errors.
// Usage: node check_foxglove_ws.mjs URL VEHICLE_NS [TIMEOUT_S]   (exit 0: all good)
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
import { foxgloveReader, channelReader } from "./foxglove_schemas.mjs";

const { FoxgloveClient } = wsProtocol;  // CommonJS: no named imports from ESM
const [url, vns, timeoutArg] = process.argv.slice(2);
const timeout = Number(timeoutArg ?? 120) * 1000;
const want = {
  image: `/${vns}/camera/image`,
  foxImage: `/foxglove/${vns}/camera/image`,
  foxSonar: `/foxglove/${vns}/sonar/image`,
  foxNav: `/foxglove/${vns}/nav/state`,
  state: `/${vns}/guidance/state`,
};
const fail = (why) => {
  console.error(`FAIL: ${why}`);
  process.exit(1);
};
setTimeout(() => fail(`timed out after ${timeout / 1000} s; got ${JSON.stringify(summary())}`), timeout);

let serverInfo = null;
const byTopic = new Map();     // topic -> channel
const subs = new Map();        // subscription id -> {topic, reader}
const got = new Map();         // topic -> decoded messages
const frames = new Map();      // stamp ns -> {image, fox}
let matched = null;

function summary() {
  return Object.fromEntries([...got].map(([t, v]) => [t, v.length]));
}

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
client.on("error", (e) => fail(`client error: ${e?.message ?? e}`));
client.on("serverInfo", (i) => { serverInfo = i; });
client.on("status", (s) => console.log(`status ${s.level}: ${s.message}`));
client.on("advertise", (channels) => {
  for (const ch of channels) {
    byTopic.set(ch.topic, ch);
    if (!Object.values(want).includes(ch.topic)) continue;
    if (ch.encoding !== "cdr" || ch.schemaEncoding !== "omgidl") fail(`${ch.topic}: encoding ${ch.encoding}/${ch.schemaEncoding}`);
    const reader = ch.schemaName.startsWith("foxglove::") ? foxgloveReader(ch.schemaName) : channelReader(ch.schemaName, ch.schema);
    subs.set(client.subscribe(ch.id), { topic: ch.topic, reader });
  }
});

const stampOf = (t) => BigInt(t.sec) * 1000000000n + BigInt(t.nsec);
client.on("message", ({ subscriptionId, data }) => {
  const s = subs.get(subscriptionId);
  if (!s) return;
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  const msg = s.reader.readMessage(bytes);  // throws on bytes that do not match the schema
  if (!got.has(s.topic)) got.set(s.topic, []);
  const list = got.get(s.topic);
  if (list.length < 50) list.push(s.topic === want.image || s.topic === want.foxImage ? { w: msg.width, h: msg.height } : msg);
  if (s.topic === want.image) {
    const k = BigInt(msg.header.stamp_ns);
    frames.set(k, { ...frames.get(k), image: msg });
  } else if (s.topic === want.foxImage) {
    if (msg.data.length !== msg.step * msg.height) fail(`RawImage: ${msg.data.length} bytes for ${msg.height} rows of ${msg.step}`);
    const k = stampOf(msg.timestamp);
    frames.set(k, { ...frames.get(k), fox: msg });
  } else if (s.topic === want.foxSonar) {
    if (msg.encoding !== "mono8" || msg.data.length !== msg.width * msg.height) fail(`sonar fan: ${msg.encoding} ${msg.width}x${msg.height}, ${msg.data.length} bytes`);
  } else if (s.topic === want.foxNav) {
    const q = msg.rotation;
    const n = Math.hypot(q.x, q.y, q.z, q.w);
    if (Math.abs(n - 1) > 1e-9 || msg.child_frame_id !== vns) fail(`FrameTransform ${JSON.stringify(msg)}`);
  }
  for (const [k, f] of frames) {
    if (!f.image || !f.fox || matched) continue;
    const a = f.image, b = f.fox;
    if (a.width !== b.width || a.height !== b.height || a.encoding !== b.encoding || a.step !== b.step)
      fail(`frame ${k}: Image_ ${a.width}x${a.height} ${a.encoding} vs RawImage ${b.width}x${b.height} ${b.encoding}`);
    if (Buffer.compare(Buffer.from(a.data), Buffer.from(b.data)) !== 0) fail(`frame ${k}: pixels differ`);
    matched = { stamp: k, width: b.width, height: b.height, encoding: b.encoding };
  }
  const done = Object.values(want).every((t) => (got.get(t) ?? []).length >= 2) && matched;
  if (done) finish();
});

let finishing = false;
async function finish() {
  if (finishing) return;
  finishing = true;
  client.close();
  if (serverInfo?.name !== "dockline") fail(`serverInfo ${JSON.stringify(serverInfo)}`);
  const st = got.get(want.state).at(-1);
  if (typeof st.state !== "number") fail(`guidance state ${JSON.stringify(st)}`);
  // Malformed requests on a raw connection: each answered with a status error, connection kept.
  const errors = await new Promise((resolve) => {
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    const seen = [];
    ws.on("message", (d, binary) => {
      if (binary) return;
      const m = JSON.parse(d.toString());
      if (m.op === "status") seen.push(m);
      if (seen.length === 3) { ws.close(); resolve(seen); }
    });
    ws.on("open", () => {
      ws.send("{not json");
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 999999 }] }));
      ws.send(JSON.stringify({ op: "launchTheRockets" }));
    });
  });
  if (!/not JSON/.test(errors[0].message) || !/999999/.test(errors[1].message) || !/launchTheRockets/.test(errors[2].message))
    fail(`status replies ${JSON.stringify(errors)}`);
  console.log(`foxglove ws ok: channels=${byTopic.size} frame=${matched.width}x${matched.height} ${matched.encoding} ` +
              `state=${st.state} messages=${JSON.stringify(summary())} errors=${errors.map((e) => e.level).join(",")}`);
  process.exit(0);
}
