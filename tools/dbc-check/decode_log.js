// Decodes a candump log with a DBC file through candied, an independent DBC reader, and prints
// one JSON line per frame: {"line", "id", "extended", "message", "signals": {name: {"raw", "value"}}}
// (frames whose id the DBC lacks print "message": null). sleipnir's test compares these with
// its own decoding.
//
// Usage: node decode_log.js ATV.DBC LOG
'use strict';
const fs = require('fs');
const { Dbc, Can } = require('candied');

const [dbcPath, logPath] = process.argv.slice(2);
if (!dbcPath || !logPath) {
  console.error('usage: node decode_log.js ATV.DBC LOG');
  process.exit(2);
}
const dbc = new Dbc();
const data = dbc.load(fs.readFileSync(dbcPath, 'utf8'));
const can = new Can();
can.database = data;

const lines = fs.readFileSync(logPath, 'utf8').split('\n');
const pattern = /^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]*)$/;
lines.forEach((text, i) => {
  const m = pattern.exec(text.trim());
  if (!m) return;
  const extended = m[3].length === 8;
  const id = parseInt(m[3], 16);
  const bytes = (m[4].match(/../g) || []).map((h) => parseInt(h, 16));
  // DBC files mark 29-bit ids with bit 31; candied keys its messages by the DBC's number.
  const dbcId = extended ? id + 0x80000000 : id;
  const out = { line: i + 1, id, extended, message: null, signals: {} };
  if (bytes.length > 0) {
    const bound = can.decode(can.createFrame(dbcId, bytes, extended));
    if (bound) {
      out.message = bound.name;
      for (const [name, sig] of bound.boundSignals) out.signals[name] = { raw: sig.rawValue, value: sig.value };
    }
  }
  console.log(JSON.stringify(out));
});
