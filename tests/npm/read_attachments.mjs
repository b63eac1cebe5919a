// dockline's attachments and metadata as @mcap/core's indexed reader finds them through the
// summary's AttachmentIndex and MetadataIndex records (written by unit_mcap "[recover]").
// Usage: node read_attachments.mjs FILE.mcap...   (exit 0: each has the calibration and the mission)
import { openMcap } from "./open_mcap.mjs";

for (const file of process.argv.slice(2)) {
  const r = await openMcap(file);
  const atts = [];
  for await (const a of r.readAttachments()) atts.push(a);
  const metas = [];
  for await (const m of r.readMetadata()) metas.push(m);
  const a = atts[0], m = metas[0];
  const ok = atts.length === 1 && r.attachmentIndexes.length === 1 && a.name === "calibration.yaml" &&
    a.mediaType === "application/yaml" && a.logTime === 1005n && a.createTime === 999n &&
    new TextDecoder().decode(a.data) === "camera_matrix: [1, 0, 0]\n" && metas.length === 1 &&
    m.name === "mission" && m.metadata.get("seed") === "12" && m.metadata.get("scenario") === "default.yaml";
  if (!ok) {
    console.error(`FAIL: ${file}: ${JSON.stringify({ atts: atts.map((x) => x.name), metas: metas.map((x) => x.name) })}`);
    process.exit(1);
  }
  console.log(`${file}: attachment ${a.name} (${a.data.length} bytes) and metadata ${m.name} read by @mcap/core`);
}
