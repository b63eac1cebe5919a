// Writes an MCAP file whose channel has an `omgidl` schema of a type dockline does not
// know (modules, a constant used as an array length, an enum with @value, a typedef'd
// array, nested structs by scoped name, bounded strings and sequences, 64-bit integers),
// serialized by @foxglove/omgidl-serialization, and OUT.json with the values written, for
// unit_mcap's "[.npm_ros2]" case: `dockline bag echo --json` must print the same values.
// Usage: node write_omgidl_bag.mjs OUT.mcap OUT.json
import { open, writeFile } from "node:fs/promises";
import { McapWriter } from "@mcap/core";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";

const { parseIDL } = omgidlParser;
const { MessageWriter } = omgidlSerialization;
const [outFile, outJson] = process.argv.slice(2);
if (!outFile || !outJson) {
  console.error("usage: node write_omgidl_bag.mjs OUT.mcap OUT.json");
  process.exit(2);
}
const idl = `// a foreign type
module geo {
  const long N = 3;
  enum Mode { IDLE, @value(5) RUN, STOP };
  typedef double Vec[N];
  struct Point { double x; double y; };
  module nav {
    /* a pose, with
       a block comment */
    @final
    struct Pose {
      @key uint32 id;
      string<16> frame;
      geo::Point position;
      Vec velocity;
      sequence<Point> path;
      sequence<int16, 4> codes;
      Mode mode;
      int64 big;
      unsigned long long ubig;
      boolean ok;
      octet raw[4];
      float f;
    };
  };
};
`;
const root = "geo::nav::Pose";
const writer = new MessageWriter(root, parseIDL(idl));
const modes = ["IDLE", "RUN", "STOP"];
const modeValue = { IDLE: 0, RUN: 5, STOP: 6 };
const fh = await open(outFile, "w");
let pos = 0n;
const writable = { position: () => pos, write: async (b) => { await fh.write(b); pos += BigInt(b.byteLength); } };
const w = new McapWriter({ writable, chunkSize: 2048 });
await w.start({ profile: "", library: "dockline write_omgidl_bag.mjs" });
const sid = await w.registerSchema({ name: root, encoding: "omgidl", data: new TextEncoder().encode(idl) });
const cid = await w.registerChannel({ topic: "/pose", schemaId: sid, messageEncoding: "cdr", metadata: new Map() });
const expect = [];
for (let i = 0; i < 10; i++) {
  const m = {
    id: 1000 + i,
    frame: "map".slice(0, i % 4),
    position: { x: i * 0.5, y: -i },
    velocity: Float64Array.from([i, 0.25, -1e-9]),
    path: Array.from({ length: i % 3 }, (_, k) => ({ x: k, y: k + 0.5 })),
    codes: Int16Array.from({ length: i % 5 }, (_, k) => -k * 100),
    mode: modeValue[modes[i % 3]],
    big: -(2n ** 40n) - BigInt(i),
    ubig: 2n ** 64n - 1n - BigInt(i),
    ok: i % 2 === 0,
    raw: Uint8Array.from([i, 1, 2, 255]),
    f: 1.5 * i,
  };
  const t = 2_000_000_000n + BigInt(i) * 50_000_000n;
  await w.addMessage({ channelId: cid, sequence: i, logTime: t, publishTime: t, data: writer.writeMessage(m) });
  expect.push({
    ...m,
    velocity: Array.from(m.velocity),
    codes: Array.from(m.codes),
    raw: Array.from(m.raw),
    mode: modes[i % 3],  // dockline prints an enum by its literal
    big: m.big.toString(),
    ubig: m.ubig.toString(),
  });
}
await w.end();
await fh.close();
await writeFile(outJson, JSON.stringify({ "/pose": expect }, null, 1));
console.log(`wrote ${outFile}: /pose, 10 messages`);
