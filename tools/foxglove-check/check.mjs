// Reads a ROS 2 bag (.mcap) with the libraries Foxglove's app reads one with
// (@mcap/core, @foxglove/rosmsg, @foxglove/rosmsg2-serialization, zstd chunks
// through @foxglove/wasm-zstd), decodes every message of every channel, and
// prints one JSON object: per topic its schema, encoding, count, first and
// last log time (ns) and a summary of what was decoded.
//
//   node tools/foxglove-check/check.mjs FILE.mcap
//
// Exits 1 with a plain message when the file cannot be read, a schema does
// not parse or a message does not decode.
import { open } from "node:fs/promises";

import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";

function fail(message) {
  process.stderr.write(`foxglove-check: ${message}\n`);
  process.exit(1);
}

function ns(t) {
  if (t > BigInt(Number.MAX_SAFE_INTEGER)) fail(`log time ${t} ns is past what JSON holds exactly`);
  return Number(t);
}

// the file as @mcap/core's IReadable
function readable(handle) {
  return {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, size) => {
      const buffer = new Uint8Array(Number(size));
      const { bytesRead } = await handle.read(buffer, 0, buffer.length, Number(offset));
      if (bytesRead !== buffer.length) throw new Error(`short read at ${offset}`);
      return buffer;
    },
  };
}

const xyz = (p) => [p.x, p.y, p.z];

// what each topic's summary keeps, by schema: (summary, message) -> summary
const summarise = {
  "nav_msgs/msg/Odometry": (s, m) => ({
    first_position: s.first_position ?? xyz(m.pose.pose.position),
    last_position: xyz(m.pose.pose.position),
    frames: [m.header.frame_id, m.child_frame_id],
  }),
  "sensor_msgs/msg/PointCloud2": (s, m) => ({
    points: (s.points ?? 0) + m.width * m.height,
    fields: m.fields.map((f) => f.name),
    frame_id: m.header.frame_id,
  }),
  "tf2_msgs/msg/TFMessage": (s, m) => {
    const pairs = new Set(s.frame_pairs?.map((p) => JSON.stringify(p)));
    for (const t of m.transforms) pairs.add(JSON.stringify([t.header.frame_id, t.child_frame_id]));
    return { frame_pairs: [...pairs].sort().map((p) => JSON.parse(p)) };
  },
  "octomap_msgs/msg/Octomap": (_s, m) => ({
    id: m.id,
    binary: m.binary,
    resolution: m.resolution,
    data_length: m.data.length,
    frame_id: m.header.frame_id,
  }),
  "nav_msgs/msg/Path": (_s, m) => ({ last_poses: m.poses.length, frame_id: m.header.frame_id }),
  "rosgraph_msgs/msg/Clock": (s, m) => ({
    first_clock: s.first_clock ?? [m.clock.sec, m.clock.nanosec],
    last_clock: [m.clock.sec, m.clock.nanosec],
  }),
};

async function main(path) {
  await zstd.isLoaded;
  const decompressHandlers = { zstd: (buffer, size) => zstd.decompress(buffer, Number(size)) };
  const handle = await open(path, "r");
  let reader;
  try {
    reader = await McapIndexedReader.Initialize({ readable: readable(handle), decompressHandlers });
  } catch (error) {
    fail(`${path} is not an indexed MCAP file @mcap/core reads: ${error.message}`);
  }
  const topics = {};
  const decoders = new Map();
  for (const channel of reader.channelsById.values()) {
    const schema = reader.schemasById.get(channel.schemaId);
    if (schema === undefined) fail(`channel ${channel.topic} has no schema`);
    if (schema.encoding !== "ros2msg" || channel.messageEncoding !== "cdr") {
      fail(`channel ${channel.topic}: schema ${schema.encoding}, messages ${channel.messageEncoding}, not ROS 2's ros2msg and cdr`);
    }
    let definitions;
    try {
      definitions = parse(new TextDecoder().decode(schema.data), { ros2: true });
    } catch (error) {
      fail(`the schema ${schema.name} of ${channel.topic} does not parse: ${error.message}`);
    }
    decoders.set(channel.id, new MessageReader(definitions));
    topics[channel.topic] = {
      schema: schema.name,
      schema_encoding: schema.encoding,
      message_encoding: channel.messageEncoding,
      count: 0,
      first_log_time: null,
      last_log_time: null,
      summary: {},
    };
  }
  let lastTime = -1n;
  for await (const record of reader.readMessages()) {
    const channel = reader.channelsById.get(record.channelId);
    const topic = topics[channel.topic];
    const schema = reader.schemasById.get(channel.schemaId);
    let message;
    try {
      message = decoders.get(record.channelId).readMessage(record.data);
    } catch (error) {
      fail(`message ${topic.count} of ${channel.topic} (${schema.name}) does not decode: ${error.message}`);
    }
    if (record.logTime < lastTime) fail(`${channel.topic}: log times out of order`);
    lastTime = record.logTime;
    topic.count += 1;
    topic.first_log_time ??= ns(record.logTime);
    topic.last_log_time = ns(record.logTime);
    const step = summarise[schema.name];
    if (step !== undefined) topic.summary = step(topic.summary, message);
  }
  await handle.close();

  // the same file read front to back, as Foxglove reads one without an index:
  // every record's CRC checked, the same messages per channel
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  const file = await open(path, "r");
  const streamed = new Map();
  try {
    for await (const chunk of file.createReadStream({ highWaterMark: 1 << 20 })) {
      stream.append(chunk);
      for (let record; (record = stream.nextRecord()); ) {
        if (record.type === "Message") streamed.set(record.channelId, (streamed.get(record.channelId) ?? 0) + 1);
      }
    }
  } catch (error) {
    fail(`${path} does not read as a stream: ${error.message}`);
  }
  if (!stream.done()) fail(`${path}: ${stream.bytesRemaining()} bytes left after the stream's last record`);
  for (const channel of reader.channelsById.values()) {
    const n = streamed.get(channel.id) ?? 0;
    if (n !== topics[channel.topic].count) {
      fail(`${channel.topic}: ${topics[channel.topic].count} messages by the index, ${n} read as a stream`);
    }
  }
  process.stdout.write(`${JSON.stringify({ file: path, library: reader.header.library, profile: reader.header.profile, topics })}\n`);
}

if (process.argv.length !== 3) fail("usage: node tools/foxglove-check/check.mjs FILE.mcap");
main(process.argv[2]).catch((error) => fail(error.message ?? String(error)));
