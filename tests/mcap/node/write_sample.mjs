// Writes an MCAP file with the MCAP TypeScript writer (@mcap/core's
// McapWriter, zstd chunks through @foxglove/wasm-zstd), for the other
// direction of the check: this project's reader must read what the reference
// writer makes (run_node_validate.sh, then `mcap_sample_writer --read`).
// Usage: node write_sample.mjs <out.mcap> <expected.json>
// expected.json gets {"<topic>": messages written}. Deterministic (fixed seed).
import { McapWriter } from "@mcap/core";
import zstd from "@foxglove/wasm-zstd";
import { open, writeFile } from "node:fs/promises";

const [outPath, expectedPath] = process.argv.slice(2);
if (!outPath || !expectedPath) {
  process.stderr.write("usage: node write_sample.mjs <out.mcap> <expected.json>\n");
  process.exit(2);
}
const kMessages = 3000;
const kChannels = 6;
const kStepNs = 1_000_000n;
const kChunkBytes = 8 * 1024;
const kZstdLevel = 3;

await zstd.isLoaded;
const fh = await open(outPath, "w");
let position = 0n;
const writable = {
  write: async (buffer) => { await fh.write(buffer); position += BigInt(buffer.byteLength); },
  position: () => position,
};
const writer = new McapWriter({
  writable,
  chunkSize: kChunkBytes,
  compressChunk: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, kZstdLevel) }),
});
await writer.start({ profile: "", library: "mcap-typescript (waco-twin test)" });
const schema = await writer.registerSchema({
  name: "waco.Test", encoding: "jsonschema", data: new TextEncoder().encode('{"type":"object"}'),
});
const ids = [];
for (let c = 0; c < kChannels; ++c) {
  ids.push(await writer.registerChannel({
    topic: `/ts/topic_${c}`, messageEncoding: "json", schemaId: c === 0 ? 0 : schema,
    metadata: new Map([["index", String(c)]]),
  }));
}
// A linear congruential generator: the same file every time.
let state = 12345;
const next = () => (state = (state * 1103515245 + 12345) % 2147483648);
const expected = {};
for (let i = 0; i < kMessages; ++i) {
  const c = Math.floor((next() / 2147483648) * kChannels);  // the high bits: an LCG's low bits cycle
  const data = new TextEncoder().encode(JSON.stringify({ i, value: next() / 2147483648, pad: "x".repeat(next() % 400) }));
  const t = BigInt(i + 1) * kStepNs;
  await writer.addMessage({ channelId: ids[c], sequence: i, logTime: t, publishTime: t, data });
  expected[`/ts/topic_${c}`] = (expected[`/ts/topic_${c}`] ?? 0) + 1;
}
await writer.end();
await fh.close();
await writeFile(expectedPath, JSON.stringify(expected) + "\n");
process.stdout.write(`${outPath}: ${kMessages} messages on ${kChannels} channels\n`);
