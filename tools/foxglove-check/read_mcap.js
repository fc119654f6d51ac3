// Reads an MCAP file with @mcap/core, an independent reader, and prints one JSON object with what
// it found, for sleipnir's tests to compare with what they wrote:
//   {"topics": {TOPIC: {"schema", "encoding", "count", "log_times_ns": ["...", ...]}},
//    "statistics": {"message_count", "channel_count", "chunk_count", "start_ns", "end_ns"},
//    "errors": ["..."]}
// It reads the file twice: start to end with McapStreamReader (every record, each chunk's CRC,
// and the Data End CRC recomputed here over the data section), and through the summary and index
// with McapIndexedReader (footer, summary CRC, chunk indexes, message indexes, statistics). Both
// must find the same messages. Each message on a channel whose schema is a Foxglove one
// ("foxglove.X") is checked against that schema as @foxglove/schemas publishes it (types,
// required fields, ranges, enumerations), and the channel's own schema must require the same fields.
//
// Usage: node read_mcap.js FILE.mcap
'use strict';
const fs = require('fs');
const { McapStreamReader, McapIndexedReader } = require('@mcap/core');
const { crc32 } = require('@foxglove/crc');
const foxgloveSchemas = require('@foxglove/schemas/jsonschema');

const path = process.argv[2];
if (!path) {
  console.error('usage: node read_mcap.js FILE.mcap');
  process.exit(2);
}
const bytes = fs.readFileSync(path);
const errors = [];

// A small JSON Schema check: the keywords the Foxglove schemas use.
function check(schema, value, where, out) {
  if (out.length > 20) return;
  if (schema.oneOf) {
    if (!schema.oneOf.some((s) => s.const === value)) out.push(`${where}: ${JSON.stringify(value)} is none of ${schema.title}`);
    return;
  }
  switch (schema.type) {
    case 'object':
      if (typeof value !== 'object' || value === null || Array.isArray(value)) return out.push(`${where}: not an object`);
      for (const r of schema.required ?? []) if (!(r in value)) out.push(`${where}.${r}: missing`);
      for (const [k, s] of Object.entries(schema.properties ?? {})) if (k in value) check(s, value[k], `${where}.${k}`, out);
      return;
    case 'array':
      if (!Array.isArray(value)) return out.push(`${where}: not an array`);
      if (schema.minItems !== undefined && value.length < schema.minItems) out.push(`${where}: fewer than ${schema.minItems} items`);
      if (schema.maxItems !== undefined && value.length > schema.maxItems) out.push(`${where}: more than ${schema.maxItems} items`);
      value.forEach((v, i) => check(schema.items, v, `${where}[${i}]`, out));
      return;
    case 'string':
      if (typeof value !== 'string') out.push(`${where}: not a string`);
      else if (schema.contentEncoding === 'base64' && !/^[A-Za-z0-9+/]*={0,2}$/.test(value)) out.push(`${where}: not base64`);
      return;
    case 'integer':
    case 'number':
      if (typeof value !== 'number' || !Number.isFinite(value)) return out.push(`${where}: not a number`);
      if (schema.type === 'integer' && !Number.isInteger(value)) out.push(`${where}: not an integer`);
      if (schema.minimum !== undefined && value < schema.minimum) out.push(`${where}: below ${schema.minimum}`);
      if (schema.maximum !== undefined && value > schema.maximum) out.push(`${where}: above ${schema.maximum}`);
      return;
    case 'boolean':
      if (typeof value !== 'boolean') out.push(`${where}: not a boolean`);
      return;
  }
}

function officialSchema(name) {
  if (!name.startsWith('foxglove.')) return undefined;
  return foxgloveSchemas[name.slice('foxglove.'.length)];
}

async function main() {
  // 1. Start to end.
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map(), channels = new Map(), streamed = new Map();
  let dataEnd, dataEndOffset = -1, records = 0, footer;
  let offset = 8;  // after the magic
  for (let record; (record = stream.nextRecord()); ) {
    ++records;
    if (record.type === 'Schema') schemas.set(record.id, record);
    if (record.type === 'Channel') channels.set(record.id, record);
    if (record.type === 'Message') {
      const ch = channels.get(record.channelId);
      if (!ch) { errors.push(`message on unknown channel ${record.channelId}`); continue; }
      if (!streamed.has(ch.topic)) streamed.set(ch.topic, []);
      streamed.get(ch.topic).push(record);
    }
    if (record.type === 'DataEnd') dataEnd = record;
    if (record.type === 'Footer') footer = record;
  }
  if (!stream.done()) errors.push('the stream reader did not reach the end of the file');
  if (!footer) errors.push('no footer');
  // The Data End record sits just before the summary: find it from the footer's summary start.
  if (dataEnd && footer) {
    dataEndOffset = Number(footer.summaryStart) - (1 + 8 + 4);
    if (bytes[dataEndOffset] !== 0x0f) errors.push(`no Data End record at ${dataEndOffset}`);
    const crc = crc32(bytes.subarray(0, dataEndOffset));
    if (dataEnd.dataSectionCrc !== crc) errors.push(`data section CRC ${dataEnd.dataSectionCrc}, computed ${crc}`);
  } else {
    errors.push('no Data End record');
  }

  // 2. Through the summary and the index.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (off, len) => bytes.subarray(Number(off), Number(off + len)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable });
  const viaIndex = new Map();
  for await (const m of indexed.readMessages()) {
    const ch = indexed.channelsById.get(m.channelId);
    if (!viaIndex.has(ch.topic)) viaIndex.set(ch.topic, []);
    viaIndex.get(ch.topic).push(m);
  }
  const stats = indexed.statistics;
  if (!stats) errors.push('no statistics record');

  const topics = {};
  for (const [id, ch] of indexed.channelsById) {
    const schema = indexed.schemasById.get(ch.schemaId);
    const s = streamed.get(ch.topic) ?? [];
    const ix = viaIndex.get(ch.topic) ?? [];
    const key = (m) => `${m.logTime}:${m.sequence}`;
    const sortedS = s.map(key).sort(), sortedI = ix.map(key).sort();
    if (sortedS.join() !== sortedI.join()) errors.push(`${ch.topic}: the stream has ${s.length} messages, the index ${ix.length}, not the same`);
    if (stats && stats.channelMessageCounts.get(id) !== BigInt(s.length)) {
      errors.push(`${ch.topic}: statistics count ${stats.channelMessageCounts.get(id)}, messages ${s.length}`);
    }
    const name = schema ? schema.name : '';
    const official = officialSchema(name);
    if (name.startsWith('foxglove.') && !official) errors.push(`${ch.topic}: ${name} is not a Foxglove schema`);
    if (official) {
      const ours = JSON.parse(new TextDecoder().decode(schema.data));
      const a = [...(ours.required ?? [])].sort().join(), b = [...(official.required ?? [])].sort().join();
      if (a !== b) errors.push(`${ch.topic}: our ${name} requires [${a}], Foxglove's [${b}]`);
    }
    const problems = [];
    for (const m of s) {
      let value;
      try {
        value = JSON.parse(new TextDecoder().decode(m.data));
      } catch (e) {
        problems.push(`message at ${m.logTime}: not JSON`);
        continue;
      }
      if (official) check(official, value, `${ch.topic}@${m.logTime}`, problems);
    }
    errors.push(...problems.slice(0, 5));
    topics[ch.topic] = {
      schema: name,
      schema_encoding: schema ? schema.encoding : '',
      encoding: ch.messageEncoding,
      count: s.length,
      log_times_ns: s.map((m) => m.logTime.toString()),
    };
  }
  console.log(JSON.stringify({
    records,
    topics,
    statistics: stats ? {
      message_count: Number(stats.messageCount),
      channel_count: stats.channelCount,
      chunk_count: stats.chunkCount,
      start_ns: stats.messageStartTime.toString(),
      end_ns: stats.messageEndTime.toString(),
    } : null,
    chunk_indexes: indexed.chunkIndexes.length,
    errors,
  }));
}

main().catch((e) => {
  console.log(JSON.stringify({ errors: [`@mcap/core: ${e.message}`] }));
  process.exit(1);
});
