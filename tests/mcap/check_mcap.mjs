#!/usr/bin/env node
// Checks an MCAP file with the reference TypeScript reader (@mcap/core) and prints one JSON object on stdout.
// Usage: node check_mcap.mjs FILE [--dump TOPIC:INDEX:OUTFILE ...]; exit code 0 when ok, 1 when not, 2 on usage errors.
// The file is read twice: with McapIndexedReader (summary, chunk and message indexes, CRCs) and with McapStreamReader
// over the whole bytes (the record stream alone, in file order); tests/test_mcap_writer.cpp runs it.
import { createHash } from "node:crypto";
import { open, readFile, writeFile } from "node:fs/promises";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import Ajv from "ajv";

const USAGE = "usage: node check_mcap.mjs FILE [--dump TOPIC:INDEX:OUTFILE ...]";
// Message encodings whose messages cannot be read without a schema (the spec's registry); json or cbor may go without.
const NEEDS_SCHEMA = new Set(["ros1", "cdr", "protobuf", "flatbuffer"]);
const MAX_LISTED = 5;  // invalid messages listed per channel; the rest are only counted
const DATA_END_LENGTH = 1 + 8 + 4;
const FOOTER_LENGTH = 1 + 8 + 8 + 8 + 4;
const MAGIC_LENGTH = 8;

function parseArgs(argv) {
  let file;
  const dumps = [];
  for (let i = 0; i < argv.length; ++i) {
    if (argv[i] === "--dump") {
      // The greedy topic lets a topic hold colons; the index is the last ":digits:" before the output file.
      const m = /^(.+):(\d+):(.+)$/.exec(argv[++i] ?? "");
      if (!m) return undefined;
      dumps.push({ topic: m[1], index: Number(m[2]), file: m[3], data: undefined });
    } else if (argv[i].startsWith("-") || file !== undefined) {
      return undefined;
    } else {
      file = argv[i];
    }
  }
  return file === undefined ? undefined : { file, dumps };
}

// JSON with BigInt values written as exact integers (nanosecond times exceed 2^53).
function stringify(value) {
  return JSON.stringify(value, (_, v) => (typeof v === "bigint" ? `@@bigint@@${v}` : v)).replace(
    /"@@bigint@@(\d+)"/g,
    "$1",
  );
}

const utf8 = new TextDecoder("utf-8", { fatal: true });

// CRC-32 (zlib's polynomial, as MCAP's), computed here rather than by zlib: the writer's CRCs come from zlib.
const CRC_TABLE = Uint32Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; ++i) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

async function checkIndexed(file, out, dumps, decompressHandlers, error) {
  const handle = await open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
    out.profile = reader.header.profile;
    out.library = reader.header.library;
    out.chunks = reader.chunkIndexes.length;
    out.compression = [...new Set(reader.chunkIndexes.map((c) => c.compression))].sort();
    if (reader.footer.summaryCrc === 0) error("the Footer has no summary CRC (0)");

    for (const schema of reader.schemasById.values()) {
      if (schema.id === 0) error(`schema ${schema.name}: id 0 is reserved for "no schema"`);
      if (schema.encoding === "" && schema.data.byteLength !== 0) {
        error(`schema ${schema.id} (${schema.name}): an empty encoding needs empty data`);
      }
    }
    const ajv = new Ajv({ allErrors: true });
    const states = new Map();
    for (const ch of [...reader.channelsById.values()].sort((a, b) => a.id - b.id)) {
      const schema = ch.schemaId === 0 ? undefined : reader.schemasById.get(ch.schemaId);
      const what = `channel ${ch.id} (${ch.topic})`;
      if (ch.schemaId !== 0 && !schema) error(`${what}: its schema ${ch.schemaId} does not exist`);
      if (ch.schemaId === 0 && NEEDS_SCHEMA.has(ch.messageEncoding)) {
        error(`${what}: message encoding ${ch.messageEncoding} needs a schema, schema_id is 0`);
      }
      let validate;
      if (schema && ch.messageEncoding === "json" && schema.encoding === "jsonschema") {
        try {
          validate = ajv.compile(JSON.parse(utf8.decode(schema.data)));
        } catch (e) {
          error(`schema ${schema.id} (${schema.name}) of ${what}: ${e.message}`);
        }
      }
      states.set(ch.id, {
        out: {
          id: ch.id,
          topic: ch.topic,
          schema: schema?.name ?? null,
          schema_encoding: schema?.encoding ?? null,
          message_encoding: ch.messageEncoding,
          count: 0,
          first_ns: null,
          last_ns: null,
          monotonic: true,
          invalid: 0,
        },
        json: ch.messageEncoding === "json",
        validate,
        listed: 0,
        hash: createHash("sha256"),
      });
    }
    out.channels = [...states.values()].map((s) => s.out);

    let count = 0;
    let ordered = true;
    let prevTime;
    let minTime;
    let maxTime;
    for await (const msg of reader.readMessages()) {
      const s = states.get(msg.channelId);
      if (!s) {
        error(`a message on channel ${msg.channelId}, not in the summary`);
        continue;
      }
      if (ordered && prevTime !== undefined && msg.logTime < prevTime) {
        ordered = false;
        error(`readMessages() not in log-time order at message ${count} (${msg.logTime} after ${prevTime})`);
      }
      prevTime = msg.logTime;
      minTime = minTime === undefined || msg.logTime < minTime ? msg.logTime : minTime;
      maxTime = maxTime === undefined || msg.logTime > maxTime ? msg.logTime : maxTime;
      const c = s.out;
      const index = c.count++;
      ++count;
      if (c.last_ns !== null && msg.logTime < c.last_ns) c.monotonic = false;
      if (c.first_ns === null) c.first_ns = msg.logTime;
      c.last_ns = msg.logTime;
      s.hash.update(`${msg.logTime}:${msg.data.byteLength}:`).update(msg.data);

      let value;
      if (s.json) {
        const fault = (text) => {
          ++c.invalid;
          if (s.listed++ < MAX_LISTED) error(`${c.topic}[${index}]: ${text}`);
        };
        try {
          value = JSON.parse(utf8.decode(msg.data));
          if (s.validate && !s.validate(value)) fault(ajv.errorsText(s.validate.errors, { dataVar: "message" }));
        } catch (e) {
          fault(`not JSON: ${e.message}`);
        }
      }
      for (const d of dumps) {
        if (d.topic !== c.topic || d.index !== index) continue;
        // A foxglove.CompressedImage (or any JSON message with a base64 `data` string) dumps its decoded bytes.
        d.base64 = typeof value?.data === "string";
        d.data = d.base64 ? Buffer.from(value.data, "base64") : Buffer.from(msg.data);
      }
    }
    out.message_count = count;
    for (const s of states.values()) {
      if (!s.out.monotonic) error(`${s.out.topic}: log times decrease in log-time order (a broken index)`);
    }

    let metadataCount = 0;
    for await (const m of reader.readMetadata()) {
      void m;
      ++metadataCount;
    }
    out.metadata_count = metadataCount;

    const st = reader.statistics;
    if (!st) {
      error("no Statistics record in the summary");
    } else {
      const mismatches = [];
      const expect = (name, got, want) => {
        if (got !== want) mismatches.push(`${name} ${got}, read ${want}`);
      };
      expect("message_count", st.messageCount, BigInt(count));
      expect("schema_count", st.schemaCount, reader.schemasById.size);
      expect("channel_count", st.channelCount, reader.channelsById.size);
      expect("chunk_count", st.chunkCount, reader.chunkIndexes.length);
      expect("metadata_count", st.metadataCount, metadataCount);
      expect("attachment_count", st.attachmentCount, reader.attachmentIndexes.length);
      expect("message_start_time", st.messageStartTime, minTime ?? 0n);
      expect("message_end_time", st.messageEndTime, maxTime ?? 0n);
      for (const s of states.values()) {
        expect(`channel_message_counts[${s.out.id}]`, st.channelMessageCounts.get(s.out.id) ?? 0n, BigInt(s.out.count));
      }
      for (const id of st.channelMessageCounts.keys()) {
        if (!states.has(id)) mismatches.push(`channel_message_counts names channel ${id}, not in the summary`);
      }
      for (const m of mismatches) error(`Statistics: ${m}`);
      out.statistics_match = mismatches.length === 0;
    }
    return { states, dataEndOffset: reader.dataEndOffset, dataSectionCrc: reader.dataSectionCrc, reader };
  } finally {
    await handle.close();
  }
}

// Every SummaryOffset covers whole records of its own opcode.
function checkSummaryOffsets(bytes, reader, error) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  for (const so of reader.summaryOffsetsByOpcode.values()) {
    let at = Number(so.groupStart);
    const end = at + Number(so.groupLength);
    for (; at < end; ) {
      if (at + 9 > end || view.getUint8(at) !== so.groupOpcode) break;
      at += 9 + Number(view.getBigUint64(at + 1, true));
    }
    if (at !== end) error(`SummaryOffset of opcode ${so.groupOpcode}: not whole records of that opcode`);
  }
}

function checkStream(bytes, out, indexed, decompressHandlers, error) {
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
  stream.append(bytes);
  const counts = new Map();
  const hashes = new Map();
  const last = new Map();
  const decreasing = new Set();
  let messages = 0;
  let chunks = 0;
  let footer;
  let dataEnd;
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Message") {
      ++messages;
      counts.set(r.channelId, (counts.get(r.channelId) ?? 0) + 1);
      if (!hashes.has(r.channelId)) hashes.set(r.channelId, createHash("sha256"));
      hashes.get(r.channelId).update(`${r.logTime}:${r.data.byteLength}:`).update(r.data);
      if (last.has(r.channelId) && r.logTime < last.get(r.channelId)) decreasing.add(r.channelId);
      last.set(r.channelId, r.logTime);
    } else if (r.type === "Chunk") {
      ++chunks;
      if (r.uncompressedCrc === 0) error(`chunk ${chunks - 1}: no uncompressed CRC (0)`);
    } else if (r.type === "DataEnd") {
      dataEnd = r;
    } else if (r.type === "Footer") {
      footer = r;
    }
  }
  if (!stream.done()) error(`stream reader: no Footer and closing magic (${stream.bytesRemaining()} bytes left)`);
  out.stream_message_count = messages;
  if (messages !== out.message_count) error(`stream reader: ${messages} messages, the indexed reader ${out.message_count}`);
  if (chunks !== out.chunks) error(`stream reader: ${chunks} chunks, the chunk indexes ${out.chunks}`);

  // DataEnd's CRC covers every byte before it, from the leading magic on.
  if (dataEnd && footer) {
    const dataEndOffset =
      footer.summaryStart !== 0n
        ? Number(footer.summaryStart) - DATA_END_LENGTH
        : bytes.byteLength - MAGIC_LENGTH - FOOTER_LENGTH - DATA_END_LENGTH;
    if (dataEnd.dataSectionCrc === 0) {
      error("DataEnd has no data section CRC (0)");
    } else {
      const crc = crc32(bytes.subarray(0, dataEndOffset));
      out.data_section_crc_ok = crc === dataEnd.dataSectionCrc;
      if (!out.data_section_crc_ok) error(`data section CRC ${crc}, DataEnd says ${dataEnd.dataSectionCrc}`);
    }
  } else if (!dataEnd) {
    error("stream reader: no DataEnd record");
  }

  if (!indexed) return;
  for (const [id, s] of indexed.states) {
    const c = s.out;
    if (decreasing.has(id)) {
      c.monotonic = false;
      error(`${c.topic}: log times decrease in file order`);
    }
    if ((counts.get(id) ?? 0) !== c.count) {
      error(`${c.topic}: the stream reader reads ${counts.get(id) ?? 0} messages, the indexed reader ${c.count}`);
    } else if (c.monotonic && c.count > 0 && hashes.get(id).digest("hex") !== s.hash.digest("hex")) {
      error(`${c.topic}: the indexed reader's messages differ from the file's`);
    }
  }
  for (const id of counts.keys()) {
    if (!indexed.states.has(id)) error(`stream reader: messages on channel ${id}, not in the summary`);
  }
  checkSummaryOffsets(bytes, indexed.reader, error);
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  if (!args) {
    console.error(USAGE);
    return 2;
  }
  const out = {
    ok: false,
    errors: [],
    file: args.file,
    profile: null,
    library: null,
    chunks: 0,
    compression: [],
    channels: [],
    message_count: 0,
    stream_message_count: 0,
    metadata_count: 0,
    statistics_match: false,
    data_section_crc_ok: false,
    dumps: [],
  };
  const error = (text) => out.errors.push(text);
  const decompressHandlers = await loadDecompressHandlers();
  let indexed;
  try {
    indexed = await checkIndexed(args.file, out, args.dumps, decompressHandlers, error);
  } catch (e) {
    error(`indexed reader: ${e.message}`);
  }
  try {
    checkStream(await readFile(args.file), out, indexed, decompressHandlers, error);
  } catch (e) {
    error(`stream reader: ${e.message}`);
  }
  for (const d of args.dumps) {
    if (d.data === undefined) {
      error(`--dump: no message ${d.index} on ${d.topic}`);
      continue;
    }
    await writeFile(d.file, d.data);
    out.dumps.push({ topic: d.topic, index: d.index, file: d.file, bytes: d.data.byteLength, base64: d.base64 });
  }
  out.ok = out.errors.length === 0;
  process.stdout.write(`${stringify(out)}\n`);
  return out.ok ? 0 : 1;
}

process.exitCode = await main();
