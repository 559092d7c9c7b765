// live.foxglove_client: the Foxglove WebSocket protocol's own client
// (@foxglove/ws-protocol, over the 'ws' package) against a real
// `waco run --live`, then the same scenario and seed without --live.
//   1. starts `waco run SCENARIO --live --live-port 0`, reads the bound port from
//      its stderr, connects, lists the channels, subscribes to every channel
//      (also those advertised later), and decodes every message: JSON.parse,
//      then the fields checked against the channel's advertised JSON Schema;
//   2. when the run has ended: every channel was subscribed, messages arrived
//      and decoded on at least MIN_CHANNELS_WITH_DATA channels, none failed its
//      schema, results.json has live {port, clients, messages_sent, dropped}
//      with this client counted; per topic, no more messages than the run
//      recorded in its MCAP file, and some on every topic it recorded any;
//   3. starts the same run without --live and requires the deterministic part
//      of results.json to be equal (not wall times): subscribing does not
//      change the results.
// Every process it starts is killed when it exits, also on failure.
// Usage: node client.mjs <waco> <scenario.yaml> <work dir> [extra waco run args...]

import { spawn } from "node:child_process";
import { readFileSync } from "node:fs";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const [waco, scenario, work, ...extraArgs] = process.argv.slice(2);
const MIN_CHANNELS_WITH_DATA = 3;
const PORT_TIMEOUT_MS = 120_000;   // world loading before the server starts
const RUN_TIMEOUT_MS = 900_000;
// results.json keys whose values are wall-clock measurements or about the live
// view itself: everything else must be equal with and without --live.
// (`recording`: the log's own wall times and sizes; `profile`: wall and CPU
// times; the MCAP file holds the stack's compute times, so its compressed size
// varies by a few bytes.)
const NOT_DETERMINISTIC = /((^|_)(ms|us)(_|$)|wall_time|real_time_factor|^build$|^live$|^recording$|^profile$|^scenario_file$|^images$|^renders$)/;

const children = new Set();
const killAll = () => { for (const c of children) c.kill("SIGKILL"); };
process.on("exit", killAll);
for (const sig of ["SIGINT", "SIGTERM"]) process.on(sig, () => { killAll(); process.exit(2); });

function fail(msg) {
  console.error(`FAIL: ${msg}`);
  process.exit(1);
}

// Starts `waco run`; resolves the live port from stderr (when live) and the exit code.
function startRun(out, live) {
  const args = ["run", scenario, "--out", out, "--no-render", "--quiet", ...extraArgs];
  if (live) args.push("--live", "--live-port", "0");
  const child = spawn(waco, args, { stdio: ["ignore", "pipe", "pipe"] });
  children.add(child);
  let stderr = "";
  let resolvePort;
  const port = new Promise((resolve) => { resolvePort = resolve; });
  child.stderr.on("data", (d) => {
    stderr += d;
    const m = /live: Foxglove WebSocket on ws:\/\/127\.0\.0\.1:(\d+)/.exec(stderr);
    if (m) resolvePort(Number(m[1]));
  });
  child.stdout.on("data", () => {});
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => {
    children.delete(child);
    resolvePort(null);
    resolve({ code, signal, stderr });
  }));
  return { port, exited };
}

function withTimeout(promise, ms, what) {
  let timer;
  return Promise.race([promise, new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what}: no answer in ${ms / 1000} s`)), ms);
  })]).finally(() => clearTimeout(timer));
}

// The JSON Schema subset the project's schemas use: type, properties, required, items, enum.
function schemaErrors(value, schema, path, out) {
  if (!schema || typeof schema !== "object" || out.length > 10) return;
  const types = schema.type === undefined ? [] : [].concat(schema.type);
  const typeOf = (v) => (v === null ? "null" : Array.isArray(v) ? "array" : typeof v);
  const matches = (t) => t === typeOf(value) || (t === "integer" && Number.isInteger(value)) ||
    (t === "number" && typeof value === "number");
  if (types.length && !types.some(matches)) {
    out.push(`${path}: ${typeOf(value)}, the schema says ${types.join("|")}`);
    return;
  }
  if (schema.enum && !schema.enum.some((e) => JSON.stringify(e) === JSON.stringify(value)))
    out.push(`${path}: ${JSON.stringify(value)} not in the schema's enum`);
  if (typeOf(value) === "object") {
    for (const key of schema.required ?? []) if (!(key in value)) out.push(`${path}.${key}: required, missing`);
    for (const [key, sub] of Object.entries(schema.properties ?? {}))
      if (key in value) schemaErrors(value[key], sub, `${path}.${key}`, out);
  }
  if (typeOf(value) === "array" && schema.items)
    value.forEach((v, i) => schemaErrors(v, schema.items, `${path}[${i}]`, out));
}

// Subscribes to everything, decodes everything; resolves with what it saw when the server closes.
function watch(port) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    const client = new FoxgloveClient({ ws });
    const seen = { serverInfo: null, channels: new Map(), subscribed: new Map(), received: new Map(),
                   schemaFailures: [], statuses: [], times: 0, lastTime: 0n, timeWentBack: new Set() };
    const decoder = new TextDecoder();
    client.on("serverInfo", (info) => { seen.serverInfo = info; });
    client.on("status", (s) => seen.statuses.push(s));
    client.on("error", (e) => reject(e));
    client.on("time", (t) => { seen.times++; seen.lastTime = t.timestamp; });
    client.on("advertise", (channels) => {
      for (const ch of channels) {
        if (seen.channels.has(ch.id)) continue;
        let schema = null;
        if (ch.schemaEncoding === "jsonschema" && ch.schema) {
          try { schema = JSON.parse(ch.schema); } catch (e) { seen.schemaFailures.push(`${ch.topic}: schema is not JSON: ${e}`); }
        }
        seen.channels.set(ch.id, { ...ch, parsed: schema });
        seen.subscribed.set(client.subscribe(ch.id), ch.id);
      }
    });
    client.on("message", ({ subscriptionId, timestamp, data }) => {
      const id = seen.subscribed.get(subscriptionId);
      const ch = seen.channels.get(id);
      if (!ch) { seen.schemaFailures.push(`message for unknown subscription ${subscriptionId}`); return; }
      const r = seen.received.get(id) ?? { count: 0, first: null, lastTime: 0n };
      r.count++;
      if (timestamp < r.lastTime) seen.timeWentBack.add(ch.topic);   // allowed (MCAP, the protocol): reported
      r.lastTime = timestamp;
      let msg;
      try {
        msg = JSON.parse(decoder.decode(data));
      } catch (e) {
        seen.schemaFailures.push(`${ch.topic}: message ${r.count} is not JSON: ${e}`);
        return;
      }
      if (r.first === null) r.first = msg;
      const errs = [];
      schemaErrors(msg, ch.parsed, ch.topic, errs);
      if (errs.length) seen.schemaFailures.push(...errs.slice(0, 3));
      seen.received.set(id, r);
    });
    client.on("close", (ev) => resolve({ ...seen, closeCode: ev.code }));
  });
}

// The deterministic leaves of a results.json, by path.
function leaves(value, path = "", out = new Map()) {
  if (value !== null && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) {
      if (NOT_DETERMINISTIC.test(k)) continue;
      leaves(v, path ? `${path}.${k}` : k, out);
    }
  } else {
    out.set(path, value);
  }
  return out;
}

async function main() {
  if (!waco || !scenario || !work) fail("usage: node client.mjs <waco> <scenario.yaml> <work dir> [waco run args...]");
  const liveRun = startRun(`${work}/live`, true);
  const port = await withTimeout(liveRun.port, PORT_TIMEOUT_MS, "the live run's port on stderr");
  if (!port) fail(`the live run ended without reporting its port:\n${(await liveRun.exited).stderr}`);
  console.log(`live run serving on port ${port}`);
  const seen = await withTimeout(watch(port), RUN_TIMEOUT_MS, "the live run");
  const live = await withTimeout(liveRun.exited, RUN_TIMEOUT_MS, "the live run's exit");
  if (live.code !== 0) fail(`the live run exited with ${live.code ?? live.signal}:\n${live.stderr}`);

  if (!seen.serverInfo || !seen.serverInfo.capabilities.includes("time")) fail("no serverInfo with the time capability");
  if (seen.closeCode !== 1001) fail(`the server closed with ${seen.closeCode}, not 1001 (going away)`);
  if (seen.channels.size === 0) fail("no channel was advertised");
  if (seen.subscribed.size !== seen.channels.size) fail("not every channel was subscribed");
  const withData = [...seen.received.entries()].filter(([, r]) => r.count > 0);
  console.log(`${seen.channels.size} channels advertised, subscribed to all; messages on ${withData.length}; ` +
              `${seen.times} time messages (last ${seen.lastTime} ns)`);
  for (const [id, ch] of seen.channels) {
    const r = seen.received.get(id);
    console.log(`  ${String(id).padStart(3)} ${ch.topic.padEnd(34)} ${ch.schemaName.padEnd(30)} ${r ? r.count : 0}`);
  }
  if (seen.timeWentBack.size) console.log(`note: log time went back on ${[...seen.timeWentBack].join(", ")}`);
  if (seen.statuses.length) fail(`the server sent status messages: ${JSON.stringify(seen.statuses)}`);
  if (seen.schemaFailures.length) fail(`messages that do not decode with their schema:\n  ${seen.schemaFailures.slice(0, 20).join("\n  ")}`);
  if (withData.length < MIN_CHANNELS_WITH_DATA) fail(`messages on ${withData.length} channels, fewer than ${MIN_CHANNELS_WITH_DATA}`);

  const liveResults = JSON.parse(readFileSync(`${work}/live/results.json`, "utf8"));
  const l = liveResults.live;
  if (!l || l.port !== port || !(l.clients >= 1) || !(l.messages_sent > 0) || typeof l.dropped !== "number")
    fail(`results.json live is ${JSON.stringify(l)}: want {port: ${port}, clients >= 1, messages_sent > 0, dropped}`);
  const received = withData.reduce((n, [, r]) => n + r.count, 0);
  if (received > l.messages_sent) fail(`received ${received} messages, the server counted ${l.messages_sent} sent`);
  // Against the run's own count per topic (its MCAP recording): never more
  // (no message twice), and at least one on every topic that had any (the
  // static ones are latched for a client that connects after they were written).
  const recorded = liveResults.recording?.mcap?.messages_per_topic;
  if (recorded) {
    for (const [id, ch] of seen.channels) {
      const got = seen.received.get(id)?.count ?? 0, want = recorded[ch.topic] ?? 0;
      if (got > want) fail(`${ch.topic}: received ${got} messages, the run recorded ${want}`);
      if (want > 0 && got === 0) fail(`${ch.topic}: the run recorded ${want} messages, none received`);
    }
  }

  const plainRun = startRun(`${work}/plain`, false);
  const plain = await withTimeout(plainRun.exited, RUN_TIMEOUT_MS, "the run without --live");
  if (plain.code !== 0) fail(`the run without --live exited with ${plain.code ?? plain.signal}:\n${plain.stderr}`);
  const plainResults = JSON.parse(readFileSync(`${work}/plain/results.json`, "utf8"));
  if ("live" in plainResults) fail("results.json of a run without --live has a live section");
  const a = leaves(liveResults), b = leaves(plainResults);
  const differ = [];
  for (const [k, v] of b) if (!a.has(k) || JSON.stringify(a.get(k)) !== JSON.stringify(v)) differ.push(`${k}: ${JSON.stringify(a.get(k))} with --live, ${JSON.stringify(v)} without`);
  for (const k of a.keys()) if (!b.has(k)) differ.push(`${k}: only with --live`);
  if (differ.length) fail(`results differ with --live:\n  ${differ.slice(0, 20).join("\n  ")}`);
  for (const key of ["tasks", "dots_placed", "estimator"])
    if (![...a.keys()].some((k) => k.startsWith(key))) fail(`results.json has no ${key} to compare`);
  console.log(`results equal with and without --live: ${a.size} figures compared`);
  console.log(`real_time_factor: ${liveResults.real_time_factor.toFixed(2)} with --live and one subscribed client ` +
              `(${received} messages received, ${l.messages_sent} sent, ${l.dropped} dropped, ` +
              `${l.write_wall_time_s.toFixed(3)} s of the run's ${liveResults.wall_time_s.toFixed(1)} s in the server), ` +
              `${plainResults.real_time_factor.toFixed(2)} without`);
  console.log("PASS");
}

main().catch((e) => fail(e.stack ?? String(e)));
