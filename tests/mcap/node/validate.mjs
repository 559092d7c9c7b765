// Checks an MCAP file with the MCAP TypeScript reader (@mcap/core).
//
// Usage (Node >= 18; `npm ci` in this folder first, or run ../run_node_validate.sh):
//   node tests/mcap/node/validate.mjs <file.mcap> [expected.json]
// expected.json: {"<topic>": <messages>, ...}, the counts the writer's side
// recorded (e.g. from mcap::Bus::Count of each channel). Topics with 0
// messages may be left out; every topic with messages must be listed.
//
// What it checks, failing (exit 1) on any mismatch:
//   - McapIndexedReader opens the file: footer, summary, summary CRC (verified
//     by @mcap/core when it is non-zero; a zero summary CRC is a failure here);
//   - McapStreamReader (validateCrcs on) parses every record from the first
//     byte to the trailing magic, decompressing each chunk (zstd, lz4) and
//     verifying its uncompressed CRC; each Message lies within its chunk's
//     message_start_time..message_end_time;
//   - the data section CRC (DataEnd) equals the CRC-32 of every byte before the
//     DataEnd record (computed here; a zero CRC is a failure);
//   - messages counted per channel == Statistics.channelMessageCounts ==
//     expected.json; message count, chunk count, channel and schema counts and
//     message start/end times agree with what was read;
//   - McapIndexedReader.readMessages (through the chunk and message indexes)
//     yields the same count per topic;
//   - every channel of the data section is in the summary, and the reverse.
// Prints one JSON object (what it found, and `errors`) on stdout.
// Exit codes: 0 all checks pass, 1 a check failed, 2 bad usage or unreadable.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { crc32Final, crc32Init, crc32Update } from "@foxglove/crc";
import lz4 from "@foxglove/wasm-lz4";
import zstd from "@foxglove/wasm-zstd";
import { open, readFile } from "node:fs/promises";

const kReadBytes = 8 << 20;  // file bytes per read

function usage(message) {
  process.stderr.write(`validate.mjs: ${message}\nusage: node validate.mjs <file.mcap> [expected.json]\n`);
  process.exit(2);
}

const [path, expectedPath] = process.argv.slice(2);
if (!path || process.argv.length > 4) usage("expected one MCAP file and optionally expected.json");

await zstd.isLoaded;
await lz4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

const errors = [];
const check = (ok, message) => { if (!ok) errors.push(message); };
const report = { file: path, ok: false };

let fh;
try {
  fh = await open(path, "r");
} catch (e) {
  usage(`cannot open ${path}: ${e.message}`);
}
const size = BigInt((await fh.stat()).size);
report.bytes = Number(size);
const readable = {
  size: async () => size,
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    const { bytesRead } = await fh.read(buffer, 0, buffer.length, Number(offset));
    if (bytesRead !== buffer.length) throw new Error(`short read at ${offset}: ${bytesRead} of ${length}`);
    return buffer;
  },
};

async function readIndexed() {
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  check(reader.footer.summaryCrc !== 0, "Footer.summary_crc is 0 (not computed)");
  const byTopic = {};
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const topic = reader.channelsById.get(message.channelId)?.topic ?? `#${message.channelId}`;
    byTopic[topic] = (byTopic[topic] ?? 0) + 1;
  }
  return { reader, byTopic };
}

// Every record, in order, with the data section CRC computed alongside.
async function readStream(dataEndOffset) {
  const stream = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
  const records = {};
  const channels = new Map();
  const schemas = new Set();
  const counts = new Map();
  let crc = crc32Init();
  let offset = 0n, chunk, messages = 0, start, end, dataEnd;
  const buffer = new Uint8Array(kReadBytes);
  for (;;) {
    const { bytesRead } = await fh.read(buffer, 0, buffer.length, Number(offset));
    if (bytesRead === 0) break;
    const bytes = buffer.subarray(0, bytesRead);
    if (offset < dataEndOffset) {
      const covered = Number(dataEndOffset - offset < BigInt(bytesRead) ? dataEndOffset - offset : BigInt(bytesRead));
      crc = crc32Update(crc, bytes.subarray(0, covered));
    }
    offset += BigInt(bytesRead);
    stream.append(bytes.slice());
    for (let r; (r = stream.nextRecord()); ) {
      records[r.type] = (records[r.type] ?? 0) + 1;
      if (r.type === "Chunk") chunk = r;
      else if (r.type === "Schema") schemas.add(r.id);
      else if (r.type === "Channel") channels.set(r.id, r);
      else if (r.type === "DataEnd") { dataEnd = r; chunk = undefined; }
      else if (r.type === "MessageIndex") chunk = undefined;  // the chunk's records are over
      else if (r.type === "Message") {
        ++messages;
        counts.set(r.channelId, (counts.get(r.channelId) ?? 0) + 1);
        if (start === undefined || r.logTime < start) start = r.logTime;
        if (end === undefined || r.logTime > end) end = r.logTime;
        if (chunk) {
          check(r.logTime >= chunk.messageStartTime && r.logTime <= chunk.messageEndTime,
            `message on channel ${r.channelId} at log_time ${r.logTime} outside its chunk's ` +
            `${chunk.messageStartTime}..${chunk.messageEndTime}`);
        }
      }
    }
  }
  check(stream.done(), "the stream reader did not reach the Footer and trailing magic (truncated?)");
  return { records, channels, schemas, counts, messages, start, end, dataEnd, dataCrc: crc32Final(crc) };
}

function compareCounts(what, a, b) {
  const topics = new Set([...Object.keys(a), ...Object.keys(b)]);
  for (const t of topics) {
    const x = a[t] ?? 0, y = b[t] ?? 0;
    check(x === y, `${what}: topic ${t}: ${x} != ${y}`);
  }
}

try {
  const { reader, byTopic } = await readIndexed();
  const s = await readStream(reader.dataEndOffset);
  const stats = reader.statistics;
  check(stats !== undefined, "no Statistics record in the summary");
  report.records = s.records;
  report.messages = s.messages;
  report.chunks = s.records.Chunk ?? 0;
  report.data_section_crc = { recorded: s.dataEnd?.dataSectionCrc ?? null, computed: s.dataCrc };
  check(s.dataEnd !== undefined, "no DataEnd record");
  check(s.dataEnd?.dataSectionCrc !== 0, "DataEnd.data_section_crc is 0 (not computed)");
  check(s.dataEnd?.dataSectionCrc === s.dataCrc,
    `data section CRC ${s.dataCrc} != ${s.dataEnd?.dataSectionCrc} recorded in DataEnd`);
  report.summary_crc = reader.footer.summaryCrc;
  const counted = {}, statsCounts = {};
  report.channels = {};
  for (const [id, c] of s.channels) {
    counted[c.topic] = s.counts.get(id) ?? 0;
    report.channels[c.topic] = { id, schema: reader.schemasById.get(c.schemaId)?.name ?? null, messages: counted[c.topic] };
    check(reader.channelsById.has(id), `channel ${id} (${c.topic}) is not in the summary`);
  }
  for (const [id, c] of reader.channelsById) {
    check(s.channels.has(id), `summary channel ${id} (${c.topic}) is not in the data section`);
  }
  if (stats) {
    for (const [id, n] of stats.channelMessageCounts) {
      const topic = reader.channelsById.get(id)?.topic ?? `#${id}`;
      statsCounts[topic] = Number(n);
    }
    compareCounts("counted vs Statistics.channelMessageCounts", counted, statsCounts);
    check(Number(stats.messageCount) === s.messages, `Statistics.messageCount ${stats.messageCount} != ${s.messages} read`);
    check(stats.chunkCount === report.chunks, `Statistics.chunkCount ${stats.chunkCount} != ${report.chunks} read`);
    check(stats.chunkCount === reader.chunkIndexes.length,
      `Statistics.chunkCount ${stats.chunkCount} != ${reader.chunkIndexes.length} chunk indexes`);
    check(stats.channelCount === s.channels.size, `Statistics.channelCount ${stats.channelCount} != ${s.channels.size}`);
    check(stats.schemaCount === s.schemas.size, `Statistics.schemaCount ${stats.schemaCount} != ${s.schemas.size}`);
    if (s.messages > 0) {
      check(stats.messageStartTime === s.start, `Statistics.messageStartTime ${stats.messageStartTime} != ${s.start}`);
      check(stats.messageEndTime === s.end, `Statistics.messageEndTime ${stats.messageEndTime} != ${s.end}`);
    }
    report.statistics = {
      message_count: Number(stats.messageCount), chunk_count: stats.chunkCount, channel_count: stats.channelCount,
      schema_count: stats.schemaCount, message_start_time_ns: String(stats.messageStartTime),
      message_end_time_ns: String(stats.messageEndTime),
    };
  }
  compareCounts("counted vs McapIndexedReader.readMessages", counted, byTopic);
  if (expectedPath) {
    const expected = JSON.parse(await readFile(expectedPath, "utf8"));
    compareCounts(`counted vs ${expectedPath}`, counted, expected);
    report.expected = expectedPath;
  }
} catch (e) {
  errors.push(`${e.message}`);
}
await fh.close();
report.errors = errors;
report.ok = errors.length === 0;
process.stdout.write(JSON.stringify(report) + "\n");
process.exit(report.ok ? 0 : 1);
