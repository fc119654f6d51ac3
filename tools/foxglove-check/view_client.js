// A Foxglove WebSocket client (@foxglove/ws-protocol over ws) for sleipnir's live-view tests.
//
//   node view_client.js URL [--topics T1,T2|all] [--count N] [--timeout S]
//       subscribes to the topics and collects messages until the first has N and each other one
//       at least one (or the timeout); prints
//       {"server", "channels": [...], "topics": {TOPIC: {"count", "times_ns": [...], "first": MESSAGE}},
//        "status": [...], "unsubscribed_messages": N, "close": {"code", "reason"}}
//   node view_client.js URL --send TEXT [--timeout S]
//       sends TEXT once the server has advertised its channels and reports what came back
//       (status messages, the close code and reason): how the server treats garbage
//   node view_client.js URL --stall S [--topics ...]
//       subscribes, then stops reading from the socket for S seconds (a viewer on a dead link)
'use strict';
const { FoxgloveClient } = require('@foxglove/ws-protocol');
const WebSocket = require('ws');

const args = process.argv.slice(2);
const url = args[0];
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const topicsWanted = opt('--topics', 'all');
const count = Number(opt('--count', '1'));
const timeoutS = Number(opt('--timeout', '20'));
const send = opt('--send', undefined);
const stallS = opt('--stall', undefined);
if (!url) {
  console.error('usage: node view_client.js URL [--topics T,...] [--count N] [--timeout S] [--send TEXT] [--stall S]');
  process.exit(2);
}

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const out = { server: null, channels: [], topics: {}, status: [], unsubscribed_messages: 0, close: null, errors: [] };
const bySubscription = new Map();
let finished = false;

function finish() {
  if (finished) return;
  finished = true;
  // Exit once the line is written: process.exit() right after a large write to a pipe cuts it short.
  process.stdout.write(JSON.stringify(out) + '\n', () => process.exit(0));
}
setTimeout(() => {
  out.errors.push('timeout');
  try { ws.terminate(); } catch (e) { /* closed */ }
  finish();
}, timeoutS * 1000);

client.on('serverInfo', (info) => { out.server = info; });
client.on('status', (s) => { out.status.push({ level: s.level, message: s.message }); });
client.on('error', (e) => { out.errors.push(String(e && e.message ? e.message : e)); });
client.on('close', (e) => {
  out.close = { code: e.code, reason: e.reason ? String(e.reason) : '' };
  finish();
});
client.on('advertise', (channels) => {
  for (const c of channels) out.channels.push({ id: c.id, topic: c.topic, schemaName: c.schemaName, encoding: c.encoding });
  if (send !== undefined) {
    ws.send(send);
    return;
  }
  for (const c of channels) {
    if (topicsWanted !== 'all' && !topicsWanted.split(',').includes(c.topic)) continue;
    const id = client.subscribe(c.id);
    bySubscription.set(id, c.topic);
    out.topics[c.topic] = { count: 0, times_ns: [], first: null };
  }
  if (stallS !== undefined) {
    ws._socket.pause();  // read nothing more: the server's queue for us fills
    setTimeout(() => { ws._socket.resume(); ws.terminate(); }, Number(stallS) * 1000);
  }
});
client.on('message', ({ subscriptionId, timestamp, data }) => {
  const topic = bySubscription.get(subscriptionId);
  if (topic === undefined) {
    ++out.unsubscribed_messages;
    return;
  }
  const t = out.topics[topic];
  ++t.count;
  t.times_ns.push(timestamp.toString());
  if (t.first === null) {
    try {
      t.first = JSON.parse(new TextDecoder().decode(data));
    } catch (e) {
      out.errors.push(`${topic}: not JSON`);
    }
  }
  const all = Object.values(out.topics);
  const primary = topicsWanted === 'all' ? all[0] : out.topics[topicsWanted.split(',')[0]];
  if (stallS === undefined && primary && primary.count >= count && all.every((x) => x.count >= 1)) {
    client.close();
  }
});
