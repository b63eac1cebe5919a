// Writes the same recording as every MCAP variant that @mcap/core's writer can produce
// (chunked or not, with or without message indexes, chunk indexes, statistics, summary
// offsets, repeated schemas and channels, attachment and metadata indexes, channel ids
// from 0 or 1, zstd or uncompressed chunks) into OUTDIR, with OUTDIR/expect.json saying
// what every file holds. unit_mcap's "[.npm_variants]" case reads each with dockline's
// reader and compares (ctest unit_mcap_npm_variants, tests/npm/run_variants.sh).
// Usage: node write_variants.mjs OUTDIR
import { open, mkdir, writeFile } from "node:fs/promises";
import { McapWriter } from "@mcap/core";
import zstd from "@foxglove/wasm-zstd";

const [outDir] = process.argv.slice(2);
if (!outDir) {
  console.error("usage: node write_variants.mjs OUTDIR");
  process.exit(2);
}
await mkdir(outDir, { recursive: true });
await zstd.isLoaded;

const hex = (u8) => Buffer.from(u8).toString("hex");
const payload = (i) => Uint8Array.from({ length: i % 7 === 3 ? 0 : 3 + (i % 13) }, (_, k) => (i * 31 + k * 7) & 0xff);

// The recording: two schemas (omgidl, ros2msg), a schemaless json channel, a channel
// registered half-way (it appears only in later chunks), messages that share log times
// (three per timestamp, across chunk boundaries too), empty payloads, two attachments
// (one empty) and two metadata records (one empty).
async function writeRecording(writer) {
  await writer.start({ profile: "", library: "dockline write_variants.mjs" });
  const sPoint = await writer.registerSchema({
    name: "test::Point", encoding: "omgidl", data: new TextEncoder().encode("module test { struct Point { double x; }; };"),
  });
  const sBar = await writer.registerSchema({ name: "foo/msg/Bar", encoding: "ros2msg", data: new TextEncoder().encode("int32 a\n") });
  const chans = {};
  chans["/a"] = await writer.registerChannel({ topic: "/a", schemaId: sPoint, messageEncoding: "cdr", metadata: new Map([["k", "v"]]) });
  chans["/b"] = await writer.registerChannel({ topic: "/b", schemaId: sBar, messageEncoding: "cdr", metadata: new Map() });
  chans["/json"] = await writer.registerChannel({ topic: "/json", schemaId: 0, messageEncoding: "json", metadata: new Map() });
  const messages = [];
  const topics = ["/a", "/b", "/json"];
  for (let i = 0; i < 60; i++) {
    if (i === 30) {
      chans["/late"] = await writer.registerChannel({ topic: "/late", schemaId: sPoint, messageEncoding: "cdr", metadata: new Map() });
      topics.push("/late");
    }
    const topic = topics[i % topics.length];
    const logTime = 1_000_000_000n + BigInt(Math.floor(i / 3)) * 10_000_000n;
    const data = payload(i);
    await writer.addMessage({ channelId: chans[topic], sequence: i, logTime, publishTime: logTime + 1n, data });
    messages.push({ topic, sequence: i, log_time: String(logTime), publish_time: String(logTime + 1n), data: hex(data) });
    if (i === 20) {
      await writer.addAttachment({
        name: "calib.yaml", logTime: 5n, createTime: 6n, mediaType: "application/yaml", data: new TextEncoder().encode("fx: 1.5\n"),
      });
      await writer.addMetadata({ name: "run", metadata: new Map([["seed", "7"], ["who", "npm"]]) });
    }
  }
  await writer.addAttachment({ name: "empty.bin", logTime: 7n, createTime: 8n, mediaType: "application/octet-stream", data: new Uint8Array() });
  await writer.addMetadata({ name: "empty", metadata: new Map() });
  await writer.end();
  return {
    messages,
    attachments: [
      { name: "calib.yaml", media_type: "application/yaml", log_time: "5", create_time: "6", data: hex(new TextEncoder().encode("fx: 1.5\n")) },
      { name: "empty.bin", media_type: "application/octet-stream", log_time: "7", create_time: "8", data: "" },
    ],
    metadata: [
      { name: "run", metadata: { seed: "7", who: "npm" } },
      { name: "empty", metadata: {} },
    ],
    channels: { "/a": "test::Point", "/b": "foo/msg/Bar", "/json": "", "/late": "test::Point" },
  };
}

const flags = ["useStatistics", "useSummaryOffsets", "repeatSchemas", "repeatChannels", "useAttachmentIndex",
  "useMetadataIndex", "useMessageIndex", "useChunkIndex"];
const variants = [];
for (const useChunks of [false, true]) {
  const own = useChunks ? flags : flags.filter((f) => f !== "useMessageIndex" && f !== "useChunkIndex");
  for (let bits = 0; bits < 1 << own.length; bits++) {
    for (const startChannelId of [0, 1]) {
      for (const compression of useChunks ? ["", "zstd"] : [""]) {
        const opts = { useChunks, startChannelId, chunkSize: 120 };
        own.forEach((f, k) => { opts[f] = (bits & (1 << k)) !== 0; });
        if (!useChunks) { opts.useMessageIndex = false; opts.useChunkIndex = false; }
        if (compression === "zstd") opts.compressChunk = (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 1) });
        variants.push({ opts, compression });
      }
    }
  }
}

let expect;
const files = [];
for (const [n, v] of variants.entries()) {
  const name = `v${String(n).padStart(4, "0")}.mcap`;
  const fh = await open(`${outDir}/${name}`, "w");
  let pos = 0n;
  const writable = {
    position: () => pos,
    write: async (buf) => { await fh.write(buf); pos += BigInt(buf.byteLength); },
  };
  const got = await writeRecording(new McapWriter({ writable, ...v.opts }));
  await fh.close();
  expect ??= got;
  const options = { ...v.opts, compression: v.compression };
  delete options.compressChunk;
  files.push({ file: name, options });
}
await writeFile(`${outDir}/expect.json`, JSON.stringify({ ...expect, files }, null, 1));
console.log(`wrote ${files.length} MCAP variants into ${outDir}`);
