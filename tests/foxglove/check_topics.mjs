// Checks a run's run.mcap topic by topic, as Foxglove will read it: every
// topic of topics.json is there with its schema name, schema encoding
// "jsonschema" and message encoding "json"; every schema document and every
// message parses as JSON; each message has the top-level fields its schema
// requires. Prints one JSON object on stdout: per topic {schema, messages,
// bytes (message data, uncompressed), first_t_s, last_t_s}, and `errors`.
//
// Usage: node check_topics.mjs <node_modules dir with @mcap/core> <run.mcap> <topics.json>
// topics.json: {"<topic>": "<schema name>", ...}; a topic listed must have at
// least one message. Exit codes: 0 ok, 1 a check failed, 2 bad usage.
import { open, readFile } from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";

const [modules, file, topicsPath] = process.argv.slice(2);
if (!modules || !file || !topicsPath) {
  process.stderr.write("usage: node check_topics.mjs <node_modules> <run.mcap> <topics.json>\n");
  process.exit(2);
}
// The packages the MCAP checker installed (tests/mcap/node), by their CommonJS entries.
const require = createRequire(path.join(path.resolve(modules), "..", "package.json"));
const { McapIndexedReader } = require("@mcap/core");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");
await zstd.isLoaded;
await lz4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

const wanted = JSON.parse(await readFile(topicsPath, "utf8"));
const fh = await open(file, "r");
const size = BigInt((await fh.stat()).size);
const readable = {
  size: async () => size,
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    await fh.read(buffer, 0, buffer.length, Number(offset));
    return buffer;
  },
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
const errors = [];
const decoder = new TextDecoder();
const topics = {};
const required = new Map();   // channel id -> the schema's required top-level fields
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  const t = (topics[channel.topic] = { schema: schema?.name, messages: 0, bytes: 0 });
  if (channel.messageEncoding !== "json") errors.push(`${channel.topic}: message encoding ${channel.messageEncoding}`);
  if (schema?.encoding !== "jsonschema") errors.push(`${channel.topic}: schema encoding ${schema?.encoding}`);
  try {
    required.set(id, JSON.parse(decoder.decode(schema.data)).required ?? []);
  } catch (e) {
    errors.push(`${channel.topic}: schema ${schema?.name} is not JSON: ${e.message}`);
    required.set(id, []);
  }
}
for await (const m of reader.readMessages()) {
  const channel = reader.channelsById.get(m.channelId);
  const t = topics[channel.topic];
  const t_s = Number(m.logTime) / 1e9;
  if (t.messages === 0) t.first_t_s = t_s;
  t.last_t_s = t_s;
  ++t.messages;
  t.bytes += m.data.byteLength;
  let msg;
  try {
    msg = JSON.parse(decoder.decode(m.data));
  } catch (e) {
    errors.push(`${channel.topic}: message ${t.messages} is not JSON: ${e.message}`);
    continue;
  }
  for (const field of required.get(m.channelId)) {
    if (!(field in msg)) {
      errors.push(`${channel.topic}: message ${t.messages} lacks '${field}'`);
      break;
    }
  }
}
for (const [topic, schema] of Object.entries(wanted)) {
  const t = topics[topic];
  if (!t) errors.push(`${topic}: no such channel`);
  else if (t.schema !== schema) errors.push(`${topic}: schema ${t.schema}, expected ${schema}`);
  else if (t.messages === 0) errors.push(`${topic}: no messages`);
}
await fh.close();
process.stdout.write(JSON.stringify({ file, topics, errors }, null, 1) + "\n");
process.exit(errors.length ? 1 : 0);
