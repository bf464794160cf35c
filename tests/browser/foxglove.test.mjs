// `pawlink serve --foxglove`, seen by Foxglove's own protocol client (@foxglove/ws-protocol, the
// implementation Lichtblick and Foxglove's older apps use): serverInfo first, the channels
// advertised with their schemas, and the robot's frames and states arriving at the state rate.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import wsProtocol from '@foxglove/ws-protocol';
import WebSocket from 'ws';

// The package is CommonJS: its classes come off the default export.
const { FoxgloveClient } = wsProtocol;
import { printedLine, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
let server;
let address;

before(async () => {
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  ({ server } = await startServer(BIN, ['--no-event-log', '--no-recordings', '--foxglove', '127.0.0.1:0']));
  [, address] = await printedLine(server, /^Foxglove\/Lichtblick: ws:\/\/(\S+)/);
});

after(() => stopServer(server));

test('a Foxglove client gets serverInfo, the channels, and frames and states at the state rate', async () => {
  const ws = new WebSocket(`ws://${address}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  ws.binaryType = 'arraybuffer';
  const client = new FoxgloveClient({ ws });
  const order = [];
  const errors = [];
  client.on('error', (e) => errors.push(String(e)));
  const info = new Promise((resolve) => client.on('serverInfo', (m) => { order.push('serverInfo'); resolve(m); }));
  const channels = new Promise((resolve) => client.on('advertise', (c) => { order.push('advertise'); resolve(c); }));
  const serverInfo = await info;
  const advertised = await channels;
  assert.deepEqual(order, ['serverInfo', 'advertise'], 'serverInfo comes first');
  assert.deepEqual(serverInfo.capabilities, [], 'read-only: no publishing, services or parameters');
  const byTopic = Object.fromEntries(advertised.map((c) => [c.topic, c]));
  const expected = {
    '/pawlink/state': 'pawlink.State', '/pawlink/events': 'pawlink.Event', '/pawlink/gesture': 'pawlink.Gesture',
    '/robot_description': 'std_msgs/String', '/tf': 'foxglove.FrameTransforms',
    '/pawlink/foot_forces': 'foxglove.SceneUpdate', '/pawlink/support': 'foxglove.SceneUpdate',
  };
  for (const [topic, schemaName] of Object.entries(expected)) {
    assert.equal(byTopic[topic]?.schemaName, schemaName, topic);
    assert.equal(byTopic[topic].encoding, 'json');
    assert.equal(JSON.parse(byTopic[topic].schema).type, 'object', `${topic}: a JSON Schema`);
  }
  const subscription = {
    [client.subscribe(byTopic['/pawlink/state'].id)]: 'state',
    [client.subscribe(byTopic['/tf'].id)]: 'tf',
    [client.subscribe(byTopic['/robot_description'].id)]: 'description',
  };
  const got = { state: [], tf: [], description: [] };
  const decoder = new TextDecoder();
  const enough = new Promise((resolve) => client.on('message', ({ subscriptionId, timestamp, data }) => {
    got[subscription[subscriptionId]].push({ timestamp, message: JSON.parse(decoder.decode(data)) });
    if (got.state.length >= 100 && got.tf.length >= 100) resolve();
  }));
  await enough;
  client.close();
  assert.deepEqual(errors, [], 'the client parsed everything');
  assert.equal(got.description.length, 1);
  assert.match(got.description[0].message.data, /<robot name="go1">/);
  // At the state rate, in robot time: 50 states a second, one frame set per state.
  const t = got.state.map((s) => s.message.t);
  const rate = (t.length - 1) / (t[t.length - 1] - t[0]);
  assert.ok(rate > 40 && rate < 60, `${rate.toFixed(1)} states a second of robot time`);
  assert.ok(Math.abs(got.tf.length - got.state.length) <= 2, `${got.tf.length} frame sets, ${got.state.length} states`);
  const frames = got.tf.at(-1).message.transforms;
  assert.equal(frames[0].parent_frame_id, 'world');
  assert.equal(frames[0].child_frame_id, 'trunk');
  assert.ok(frames.some((f) => f.child_frame_id === 'FL_foot'), 'every link has its frame');
  const stamp = frames[0].timestamp;
  assert.equal(BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nsec), got.tf.at(-1).timestamp, 'stamped with the log time');
});
