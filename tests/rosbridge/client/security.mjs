// Real clients against a waco rosbridge server that has a token, an origin
// allow-list and small limits (run_node_client.sh ... security starts it with
// --token-file, --allowed-origin http://console.test:8080, --max-clients 4,
// --max-message-bytes 4096, --max-messages-per-s 0.001, --message-burst 20):
// a browser-like Origin refused with 403, no auth / a wrong token refused, the
// right token through roslib's Ros.authenticate, a too-large message closed
// with its reason, the rate limit's status errors, the extra connection refused
// with 503. Usage: node security.mjs ws://127.0.0.1:<port> <token file>
// Exits 0 when every check passes, 1 (with the reason on stderr) otherwise.
// Nothing here depends on timing beyond generous timeouts: the rate limit's
// refill (one message per 1000 s) never happens within the test.
import { readFileSync } from 'node:fs';
import { Ros, Service, Topic } from 'roslib';
import WebSocket from 'ws';

const [url, tokenFile] = process.argv.slice(2);
if (!url || !tokenFile) {
  console.error('usage: node security.mjs ws://host:port <token file>');
  process.exit(2);
}
const token = readFileSync(tokenFile, 'utf8').split('\n')[0].trim();
const kAllowedOrigin = 'http://console.test:8080';
const kMaxClients = 4;
const kMaxMessageBytes = 4096;
const kBurst = 20;
const kWaitMs = 10000;   // for anything the server answers: generous on a loaded machine

function fail(why) {
  console.error(`FAIL: ${why}`);
  process.exit(1);
}
setTimeout(() => fail('the whole security test took more than 90 s'), 90000).unref();

function check(cond, what) {
  if (!cond) fail(what);
  console.log(`ok: ${what}`);
}

function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`timed out after ${ms} ms waiting for ${what}`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

// A raw 'ws' client (the package roslib uses): resolves {ws, messages} once
// open, or {refused: {status, reason, body}} when the handshake is refused.
function connect(options = {}) {
  return withTimeout(
    new Promise((resolve, reject) => {
      const ws = new WebSocket(url, options);
      const messages = [];
      ws.on('message', (data) => messages.push(JSON.parse(String(data))));
      ws.on('open', () => resolve({ ws, messages }));
      ws.on('unexpected-response', (req, res) => {
        let body = '';
        res.on('data', (chunk) => (body += chunk));
        res.on('end', () => resolve({ refused: { status: res.statusCode, reason: res.statusMessage, body } }));
      });
      ws.on('error', (e) => reject(new Error(`connecting to ${url}: ${e.message}`)));
    }),
    kWaitMs,
    `the handshake with ${url}`,
  );
}

const closed = (ws) =>
  withTimeout(
    new Promise((resolve) => ws.on('close', (code, reason) => resolve({ code, reason: String(reason) }))),
    kWaitMs,
    'the server to close the connection',
  );

async function until(pred, what, ms = kWaitMs) {
  const deadline = Date.now() + ms;
  while (!pred()) {
    if (Date.now() > deadline) throw new Error(`timed out after ${ms} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 10));
  }
}

const statusErrors = (messages, text) =>
  messages.filter((m) => m.op === 'status' && m.level === 'error' && m.msg.includes(text));

async function authenticated(options = {}) {
  const c = await connect(options);
  if (c.refused) throw new Error(`refused: ${c.refused.status} ${c.refused.reason}`);
  c.ws.send(JSON.stringify({ op: 'auth', mac: token }));
  return c;
}

async function origins() {
  const page = await connect({ origin: 'https://evil.example' });
  check(page.refused?.status === 403, `a browser page's Origin is refused with HTTP 403 (${JSON.stringify(page.refused)})`);
  check(page.refused.reason.includes("Origin 'https://evil.example' is not allowed"), `403 names the origin: ${page.refused.reason}`);
  const console_ = await connect({ origin: kAllowedOrigin });
  check(!console_.refused, `the allowed origin ${kAllowedOrigin} is let in`);
  console_.ws.close();
}

async function withoutAuth() {
  const c = await connect();
  check(!c.refused, 'a client without Origin is let in (it still has to authenticate)');
  const end = closed(c.ws);
  c.ws.send(JSON.stringify({ op: 'call_service', service: '/waco/pause', id: 'p1' }));
  await until(() => c.messages.some((m) => m.op === 'service_response' && m.id === 'p1'), 'the refused call to fail');
  check(statusErrors(c.messages, 'authentication required').length === 1, 'no auth: the call is refused with a status error');
  check(c.messages.find((m) => m.id === 'p1' && m.op === 'service_response').result === false, 'and its service_response fails');
  c.ws.send(JSON.stringify({ op: 'subscribe', topic: '/waco/robot_state' }));
  c.ws.send(JSON.stringify({ op: 'auth', mac: `${token}-wrong` }));
  const { code, reason } = await end;
  check(statusErrors(c.messages, 'auth refused: wrong token').length === 1, 'a wrong token is refused with a status error');
  check(code === 1008 && reason.includes('max_auth_attempts = 3'), `after 3 attempts the server closes: ${code} ${reason}`);
}

// roslib itself: the failure callback fires when the call is refused before auth.
async function roslibWithoutAuth() {
  const ros = new Ros({ url });
  await withTimeout(new Promise((resolve) => ros.on('connection', resolve)), kWaitMs, 'roslib to connect');
  const why = await withTimeout(
    new Promise((resolve, reject) =>
      new Service({ ros, name: '/waco/pause', serviceType: 'std_srvs/Trigger' }).callService(
        {},
        (v) => reject(new Error(`pause without auth succeeded: ${JSON.stringify(v)}`)),
        resolve,
      ),
    ),
    kWaitMs,
    'the unauthenticated pause to fail',
  );
  check(String(why).includes('authentication required'), `roslib's failure callback gets the reason: ${why}`);
  ros.close();
}

async function roslibWithToken() {
  const ros = new Ros({ url });
  await withTimeout(new Promise((resolve) => ros.on('connection', resolve)), kWaitMs, 'roslib to connect');
  ros.authenticate(token, '127.0.0.1', '127.0.0.1', 'rand', Date.now() / 1000, 'operator', Date.now() / 1000 + 60);
  let state = null;
  new Topic({ ros, name: '/waco/robot_state', messageType: 'waco_msgs/RobotState' }).subscribe((m) => (state = m));
  const paused = await withTimeout(
    new Promise((resolve, reject) =>
      new Service({ ros, name: '/waco/pause', serviceType: 'std_srvs/Trigger' }).callService({}, resolve, (e) =>
        reject(new Error(`pause failed: ${e}`)),
      ),
    ),
    kWaitMs,
    'the authenticated pause',
  );
  check(paused.success === true, `with the token (Ros.authenticate) pause works: ${JSON.stringify(paused)}`);
  await until(() => state?.mode === 'paused', 'robot_state.mode == paused');
  console.log('ok: robot_state reports paused');
  return ros;
}

async function tooLarge() {
  const c = await authenticated();
  const end = closed(c.ws);
  c.ws.send(JSON.stringify({ op: 'publish', topic: '/waco/operator_command', msg: { data: 'x'.repeat(2 * kMaxMessageBytes) } }));
  const { code, reason } = await end;
  check(code === 1009 && reason === 'A message was too large', `a message over max_message_bytes closes with 1009: '${reason}'`);
}

async function rateLimit() {
  const c = await authenticated();   // the auth op is the burst's first message
  const kSent = 30;
  for (let i = 0; i < kSent; ++i) c.ws.send(JSON.stringify({ op: 'subscribe', topic: '/waco/task_status', id: `s${i}` }));
  const expected = kSent - (kBurst - 1);
  const refused = () => statusErrors(c.messages, 'rate limit, max_messages_per_s = 0.001 after a burst of message_burst = 20');
  await until(() => refused().length >= expected, `${expected} rate-limit status errors`);
  c.ws.send(JSON.stringify({ op: 'subscribe', topic: '/waco/task_status', id: 'last' }));
  await until(() => refused().some((m) => m.id === 'last'), 'the status error for the last message');
  check(refused().length === expected + 1, `the burst passes, every message beyond it gets a status error (${refused().length})`);
  check(refused()[0].id === `s${kBurst - 1}`, `the first refused is the first beyond the burst (${refused()[0].id})`);
  c.ws.close();
}

// `ros` holds one slot; fill the others (retrying while the closes of the
// clients before are still being processed), then one more is refused.
async function connectionLimit() {
  const holders = [];
  const deadline = Date.now() + kWaitMs;
  while (holders.length < kMaxClients - 1) {
    const c = await connect();
    if (!c.refused) holders.push(c);
    else if (Date.now() > deadline) fail(`could not open ${kMaxClients - 1} more connections: ${JSON.stringify(c.refused)}`);
    else await new Promise((r) => setTimeout(r, 100));
  }
  const extra = await connect();
  check(extra.refused?.status === 503, `connection ${kMaxClients + 1} is refused with HTTP 503`);
  check(extra.refused.reason.includes(`max_clients = ${kMaxClients}`), `503 names the limit: ${extra.refused.reason}`);
  holders.forEach((h) => h.ws.close());
}

async function main() {
  await origins();
  await withoutAuth();
  await roslibWithoutAuth();
  await tooLarge();
  await rateLimit();
  const ros = await roslibWithToken();
  await connectionLimit();
  const aborted = await withTimeout(
    new Promise((resolve, reject) =>
      new Service({ ros, name: '/waco/abort', serviceType: 'std_srvs/Trigger' }).callService({}, resolve, reject),
    ),
    kWaitMs,
    'the abort',
  );
  check(aborted.success === true, 'abort (ends the server)');
  ros.close();
  console.log('PASS');
}

main().then(
  () => process.exit(0),
  (e) => fail(e?.message ?? String(e)),
);
