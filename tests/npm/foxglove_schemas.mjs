// Foxglove's own OMG IDL for its well-known schemas, as @foxglove/schemas generates it
// (generateOmgIdl), so that the checks decode dockline's Foxglove channels with Foxglove's
// definitions and not with the schema text dockline wrote itself.
import { createRequire } from "node:module";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";

const require = createRequire(import.meta.url);
const { foxgloveMessageSchemas } = require("@foxglove/schemas/internal");
const { generateOmgIdl } = require("@foxglove/schemas/dist/internal/generateOmgIdl.js");
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

// foxglove::Time is not generated (schemas/omgidl/foxglove/Time.idl in foxglove-sdk is
// hand-written): sec and nsec, both uint32.
const TIME_IDL = "module foxglove { struct Time { uint32 sec; uint32 nsec; }; };\n";

function idlOf(name, seen = new Set()) {
  if (seen.has(name)) return "";
  seen.add(name);
  const schema = foxgloveMessageSchemas[name];
  if (!schema) throw new Error(`@foxglove/schemas has no ${name}`);
  let deps = "";
  for (const f of schema.fields)
    if (f.type.type === "nested") deps += idlOf(f.type.schema.name, seen);
  const own = generateOmgIdl(schema).replace(/^#include .*$/gm, "");
  return deps + own;
}

// A reader of "foxglove::RawImage" etc. built from Foxglove's definitions.
export function foxgloveReader(schemaName) {
  const short = schemaName.replace(/^foxglove::/, "");
  return new MessageReader(schemaName, parseIDL(TIME_IDL + idlOf(short)));
}

// A reader from the schema text a channel carries.
export function channelReader(schemaName, idl) {
  return new MessageReader(schemaName, parseIDL(idl));
}
