// Independent check of sylva's ROS 2 I/O with the Foxglove/MCAP reference libraries
// (@mcap/core, @mcap/support, @foxglove/rosmsg, @foxglove/rosmsg2-serialization).
//   node check.mjs write OUT.mcap [REAL.mcap]  writes a zstd bag with full ROS 2 message
//       definitions (Odometry / TFMessage schemas copied from a real rosbag2 recording when
//       given) and prints what it wrote as JSON, for sylva to read back.
//   node check.mjs read IN.mcap  reads a bag through its summary and chunk indexes, decodes
//       every message with the schema embedded in the file, prints a JSON digest.
import { readFileSync, writeFileSync } from "node:fs";
import { McapIndexedReader, McapWriter } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";

const SEP = "\n================================================================================\n";
const HEADER = "MSG: std_msgs/Header\n# Standard metadata for higher-level stamped data types.\nbuiltin_interfaces/Time stamp\n# Transform frame with which this data is associated.\nstring frame_id\n" +
  SEP + "MSG: builtin_interfaces/Time\n# The seconds component, valid over all int32 values.\nint32 sec\n# The nanoseconds component, valid in the range [0, 10e9).\nuint32 nanosec\n";
const VEC3 = "MSG: geometry_msgs/Vector3\n# This represents a vector in free space.\nfloat64 x\nfloat64 y\nfloat64 z\n";
const QUAT = "MSG: geometry_msgs/Quaternion\n# This represents an orientation in free space in quaternion form.\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const DEFS = {
  "sensor_msgs/msg/PointCloud2":
    "# This message holds a collection of N-dimensional points.\nstd_msgs/Header header\n# 2D structure of the point cloud.\nuint32 height\nuint32 width\n# Describes the channels and their layout in the binary data blob.\nPointField[] fields\nbool    is_bigendian # Is this data bigendian?\nuint32  point_step   # Length of a point in bytes\nuint32  row_step     # Length of a row in bytes\nuint8[] data         # Actual point data, size is (row_step*height)\nbool is_dense        # True if there are no invalid points\n" +
    SEP + HEADER + SEP + "MSG: sensor_msgs/PointField\nuint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\nuint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\nstring name      # Name of field\nuint32 offset    # Offset from start of point struct\nuint8  datatype  # Datatype enumeration, see above\nuint32 count     # How many elements are in the field\n",
  "sensor_msgs/msg/Imu":
    "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance # Row major about x, y, z axes\ngeometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance # Row major about x, y, z axes\ngeometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance # Row major x, y z\n" +
    SEP + HEADER + SEP + QUAT + SEP + VEC3,
};

async function openIndexed(path) {
  const bytes = readFileSync(path);
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  return McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });
}

async function write(out, real) {
  await zstd.isLoaded;
  const chunks = [];
  let position = 0n;
  const writable = { position: () => position, write: async (b) => { chunks.push(Buffer.from(b)); position += BigInt(b.length); } };
  const w = new McapWriter({ writable, chunkSize: 64 * 1024, compressChunk: (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 3) }) });
  await w.start({ profile: "ros2", library: "sylva check.mjs" });
  const defs = { ...DEFS };
  if (real) {  // the Odometry and TFMessage definitions exactly as rosbag2 recorded them
    const r = await openIndexed(real);
    for (const s of r.schemasById.values()) defs[s.name] = new TextDecoder().decode(s.data);
  }
  const channels = {};
  const writers = {};
  for (const [topic, type] of [["/points", "sensor_msgs/msg/PointCloud2"], ["/imu", "sensor_msgs/msg/Imu"],
                               ["/tf_static", "tf2_msgs/msg/TFMessage"], ["/odom", "nav_msgs/msg/Odometry"]]) {
    if (!defs[type]) throw new Error("no definition for " + type);
    const schemaId = await w.registerSchema({ name: type, encoding: "ros2msg", data: new TextEncoder().encode(defs[type]) });
    channels[topic] = await w.registerChannel({ topic, schemaId, messageEncoding: "cdr", metadata: new Map() });
    writers[topic] = new MessageWriter(parse(defs[type], { ros2: true }));
  }
  const expected = { scans: [], imu: [], tf_static: [], odom: 0 };
  const put = async (topic, ns, msg) =>
    w.addMessage({ channelId: channels[topic], sequence: 0, logTime: ns, publishTime: ns, data: writers[topic].writeMessage(msg) });
  const stamp = (ns) => ({ sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n) });
  const t0 = 1700000000000000000n;
  const tf = { transforms: [{ header: { stamp: stamp(t0), frame_id: "base_link" }, child_frame_id: "os_sensor",
    transform: { translation: { x: 0.1, y: -0.2, z: 0.5 }, rotation: { x: 0, y: 0, z: Math.SQRT1_2, w: Math.SQRT1_2 } } },
    { header: { stamp: stamp(t0), frame_id: "base_link" }, child_frame_id: "imu_link",
    transform: { translation: { x: 0, y: 0, z: 0.3 }, rotation: { x: 0, y: 0, z: 0, w: 1 } } }] };
  await put("/tf_static", t0, tf);
  expected.tf_static = tf.transforms.map((t) => ({ child: t.child_frame_id, parent: t.header.frame_id, ...t.transform.translation }));
  // Ouster-style cloud: x y z (float32), 4 pad bytes, intensity (float32), t (uint32 ns), reflectivity (uint16),
  // ring (uint16) - 26 bytes padded to 32, as the Ouster driver lays it out.
  for (let k = 0; k < 3; k++) {
    const ns = t0 + BigInt(k) * 100000000n;
    const n = 1000 + k;
    const step = 32;
    const buf = new DataView(new ArrayBuffer(n * step));
    const pts = [];
    for (let i = 0; i < n; i++) {
      const x = Math.fround(5 * Math.cos(i * 0.01)), y = Math.fround(5 * Math.sin(i * 0.01)), z = Math.fround(0.001 * i - 0.5);
      buf.setFloat32(i * step + 0, x, true); buf.setFloat32(i * step + 4, y, true); buf.setFloat32(i * step + 8, z, true);
      buf.setFloat32(i * step + 16, i % 100, true);
      buf.setUint32(i * step + 20, i * 50000, true);
      buf.setUint16(i * step + 24, 7, true);
      buf.setUint16(i * step + 26, i % 128, true);
      if (i % 250 === 0) pts.push({ i, x, y, z, t_ns: i * 50000, ring: i % 128 });
    }
    const F = (name, offset, datatype) => ({ name, offset, datatype, count: 1 });
    await put("/points", ns, { header: { stamp: stamp(ns), frame_id: "os_sensor" }, height: 1, width: n,
      fields: [F("x", 0, 7), F("y", 4, 7), F("z", 8, 7), F("intensity", 16, 7), F("t", 20, 6), F("reflectivity", 24, 4), F("ring", 26, 4)],
      is_bigendian: false, point_step: step, row_step: n * step, data: new Uint8Array(buf.buffer), is_dense: true });
    expected.scans.push({ stamp_ns: ns.toString(), points: n, samples: pts });
  }
  for (let k = 0; k < 30; k++) {
    const ns = t0 + BigInt(k) * 10000000n;
    const acc = { x: 0.01 * k, y: -0.02, z: 9.81 }, gyro = { x: 0.001, y: 0.002 * k, z: -0.003 };
    await put("/imu", ns, { header: { stamp: stamp(ns), frame_id: "imu_link" }, orientation: { x: 0, y: 0, z: 0, w: 1 },
      orientation_covariance: new Float64Array(9), angular_velocity: gyro, angular_velocity_covariance: new Float64Array(9),
      linear_acceleration: acc, linear_acceleration_covariance: new Float64Array(9) });
    expected.imu.push({ t_ns: ns.toString(), acc, gyro });
  }
  for (let k = 0; k < 5; k++) {
    const ns = t0 + BigInt(k) * 50000000n;
    await put("/odom", ns, { header: { stamp: stamp(ns), frame_id: "odom" }, child_frame_id: "base_footprint",
      pose: { pose: { position: { x: k, y: 2 * k, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }, covariance: new Float64Array(36) },
      twist: { twist: { linear: { x: 1, y: 0, z: 0 }, angular: { x: 0, y: 0, z: 0 } }, covariance: new Float64Array(36) } });
    expected.odom++;
  }
  await w.end();
  writeFileSync(out, Buffer.concat(chunks));
  console.log(JSON.stringify(expected));
}

async function read(path) {
  const r = await openIndexed(path);
  const digest = { chunks: r.chunkIndexes.length, topics: {}, messages: {} };
  const readers = new Map();
  for (const ch of r.channelsById.values()) {
    const schema = r.schemasById.get(ch.schemaId);
    digest.topics[ch.topic] = { type: schema.name, encoding: schema.encoding, count: Number(r.statistics?.channelMessageCounts.get(ch.id) ?? -1) };
    readers.set(ch.id, new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })));
  }
  for await (const m of r.readMessages()) {
    const topic = r.channelsById.get(m.channelId).topic;
    const msg = readers.get(m.channelId).readMessage(m.data);
    const d = (digest.messages[topic] ??= { read: 0, first: null, last: null });
    d.read++;
    let brief = msg;
    if (msg.data instanceof Uint8Array && !msg.fields) {  // Image, CompressedImage: no pixel dumps
      brief = { ...msg, data: msg.data.length };
    } else if (msg.data instanceof Uint8Array) {  // PointCloud2: decode the first point's fields too
      const dv = new DataView(msg.data.buffer, msg.data.byteOffset, msg.data.byteLength);
      const first = {};
      for (const f of msg.fields ?? []) {
        const get = { 7: (o) => dv.getFloat32(o, true), 8: (o) => dv.getFloat64(o, true), 6: (o) => dv.getUint32(o, true), 4: (o) => dv.getUint16(o, true), 2: (o) => dv.getUint8(o) }[f.datatype];
        if (get && msg.width > 0) first[f.name] = get(f.offset);
      }
      brief = { header: msg.header, width: msg.width, height: msg.height, point_step: msg.point_step, fields: msg.fields.map((f) => f.name), first_point: first };
    } else if (msg.data && Array.isArray(msg.data)) {  // GridMap
      brief = { header: msg.header, info: msg.info, layers: msg.layers, data: msg.data.map((a) => ({ dim: a.layout.dim, values: Array.from(a.data) })) };
    } else if (msg.poses) {
      brief = { header: msg.header, poses: msg.poses.length, last: msg.poses.at(-1)?.pose };
    }
    d.first ??= brief;
    d.last = brief;
  }
  console.log(JSON.stringify(digest, (k, v) => (typeof v === "bigint" ? v.toString() : ArrayBuffer.isView(v) ? Array.from(v) : v)));
}

const [mode, file, extra] = process.argv.slice(2);
if (mode === "write") await write(file, extra);
else if (mode === "read") await read(file);
else { console.error("usage: node check.mjs write OUT.mcap [REAL.mcap] | read IN.mcap"); process.exit(2); }
