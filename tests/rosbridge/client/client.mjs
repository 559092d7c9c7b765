// A real roslib (roslibjs) client against the waco rosbridge server: the
// operator console's point of view. Usage: node client.mjs ws://127.0.0.1:<port>
// Exits 0 when every check passes, 1 (with the reason on stderr) otherwise.
import { Ros, Service, Topic } from 'roslib';

const url = process.argv[2];
if (!url) {
  console.error('usage: node client.mjs ws://host:port');
  process.exit(2);
}

function fail(why) {
  console.error(`FAIL: ${why}`);
  process.exit(1);
}
setTimeout(() => fail('the whole client test took more than 30 s'), 30000).unref();

function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`timed out after ${ms} ms waiting for ${what}`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

async function until(pred, what, ms = 5000) {
  const deadline = Date.now() + ms;
  while (!pred()) {
    if (Date.now() > deadline) throw new Error(`timed out after ${ms} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 10));
  }
}

function check(cond, what) {
  if (!cond) fail(what);
  console.log(`ok: ${what}`);
}

async function main() {
  // ---- connect -------------------------------------------------------------------
  const ros = new Ros({ url });
  await withTimeout(
    new Promise((resolve, reject) => {
      ros.on('connection', resolve);
      ros.on('error', (e) => reject(new Error(`cannot connect to ${url}: ${e?.message ?? e}`)));
    }),
    10000,
    `a connection to ${url}`,
  );
  console.log(`ok: connected to ${url}`);

  // Every status message the server sends (roslib only routes them by id).
  const statuses = [];
  ros.transport.on('message', (m) => {
    if (m && m.op === 'status') statuses.push(m);
  });

  const call = (name, serviceType, args) =>
    withTimeout(
      new Promise((resolve, reject) =>
        new Service({ ros, name, serviceType }).callService(args, resolve, (e) =>
          reject(new Error(`${name} failed: ${JSON.stringify(e)}`)),
        ),
      ),
      5000,
      `the answer of ${name}`,
    );
  const callExpectingFailure = (name, serviceType, args) =>
    withTimeout(
      new Promise((resolve, reject) =>
        new Service({ ros, name, serviceType }).callService(
          args,
          (v) => reject(new Error(`${name} unexpectedly succeeded: ${JSON.stringify(v)}`)),
          resolve,
        ),
      ),
      5000,
      `the failure of ${name}`,
    );

  // ---- subscribe -----------------------------------------------------------------
  let tasks = null;
  new Topic({ ros, name: '/waco/task_status', messageType: 'waco_msgs/TaskStatusArray' }).subscribe((m) => {
    tasks = m.tasks;
  });
  let state = null;
  new Topic({ ros, name: '/waco/robot_state', messageType: 'waco_msgs/RobotState', throttle_rate: 20 }).subscribe(
    (m) => {
      state = m;
    },
  );
  await until(() => Array.isArray(tasks) && state !== null, 'the first /waco/task_status and /waco/robot_state');
  check(tasks.some((t) => t.id === 'A_wall' && t.state === 'done'), 'task_status lists {id, state, reason}');
  check(typeof state.pose?.x === 'number' && typeof state.t_s === 'number', 'robot_state has pose.x and t_s');

  // ---- submit a task -------------------------------------------------------------
  const task = {
    id: 'B_grid',
    type: 'mark',
    component: 'wall_B',
    position_m: [12.5, 16.0, 1.0],
    lateral_reference: 'wall_east',
    pattern: { rows: 3, cols: 3, spacing_m: 0.05 },
    tool: 'marker',
    hal: true,
  };
  const submitted = await call('/waco/submit_task', 'waco_msgs/SubmitTask', { task });
  check(submitted.success === true && submitted.message.includes('B_grid'), `submit_task answered ${JSON.stringify(submitted)}`);
  await until(() => tasks.some((t) => t.id === 'B_grid' && t.state === 'pending'), 'B_grid in task_status');
  console.log('ok: B_grid appears in task_status');

  // ---- pause ---------------------------------------------------------------------
  const paused = await call('/waco/pause', 'std_srvs/Trigger', {});
  check(paused.success === true && typeof paused.message === 'string', `pause answered ${JSON.stringify(paused)}`);
  await until(() => state.mode === 'paused', 'robot_state.mode == paused');
  console.log('ok: robot_state reports paused');

  // ---- malformed input -----------------------------------------------------------
  const command = new Topic({ ros, name: '/waco/operator_command', messageType: 'std_msgs/String' });
  command.publish('pause');   // msg must be an object ({data: 'pause'})
  await until(
    () => statuses.some((s) => s.level === 'error' && s.msg.includes("'msg' must be an object") && s.id?.startsWith('publish:')),
    "a status error for a publish whose msg is not an object (with the publish's id)",
  );
  console.log('ok: bad publish -> status error');
  ros.transport.socket.send('{"op": "publish", "topic": ');
  await until(
    () => statuses.some((s) => s.level === 'error' && s.msg.includes('malformed JSON')),
    'a status error for malformed JSON',
  );
  console.log('ok: malformed JSON -> status error');
  const why = await callExpectingFailure('/waco/fly', 'std_srvs/Trigger', {});
  check(String(why).includes("unknown service '/waco/fly'"), `unknown service fails the call: ${why}`);

  // ---- resume through the topic, then abort --------------------------------------
  command.publish({ data: 'resume' });
  await until(() => state.mode === 'running', 'robot_state.mode == running after operator_command resume');
  console.log('ok: operator_command resume');
  const aborted = await call('/waco/abort', 'std_srvs/Trigger', {});
  check(aborted.success === true, `abort answered ${JSON.stringify(aborted)}`);

  ros.close();
  console.log('PASS');
}

main().then(
  () => process.exit(0),
  (e) => fail(e?.message ?? String(e)),
);
