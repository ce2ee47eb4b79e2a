#!/usr/bin/env node
// Writes ROS 2 MCAP recordings with the reference TypeScript implementation (@mcap/core) and
// CDR from @foxglove/rosmsg2-serialization: an independent writer for the recordings tests.
//
//   NODE_PATH=build-peers/node_modules node write_mcap.js OUT.mcap DATA_DIR RAW_DIR [--compression zstd|lz4|none|brotli]
//       [--frames N] [--colour-file FILE]
//
// The Redwood living-room frames at 30 Hz: colour as sensor_msgs/msg/Image rgb8 and as the
// JPEG file in a CompressedImage, depth as 16UC1 (millimetres, as recorded) 7 ms after colour and
// as 32FC1 metres, CameraInfo, an organized XYZRGB PointCloud2 and the camera pose in /tf (from
// trajectory.log). RAW_DIR holds each frame's pixels as the test decoded them from the shared
// files (color_0000N.rgb: RGB bytes, depth_0000N.u16: little-endian uint16), 640x480.
// With lz4 the cloud is left out: lz4js writes frames of more than one 4 MB block that no lz4
// decoder reads (the lz4 command line tool refuses them too), and a cloud message is 4.9 MB.
// "brotli" labels the chunks with a compression the reader does not know; a channel in
// "protobuf" encoding carries one colour message. --frames writes the first N frames (1..5, all by
// default); --colour-file puts the bytes of FILE in every colour CompressedImage (a hostile image
// inside a real MCAP file).
"use strict";
const { McapWriter } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter } = require("@foxglove/rosmsg2-serialization");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("lz4js");
const { open, readFile } = require("node:fs/promises");

const [out, dataDir, rawDir, ...rest] = process.argv.slice(2);
const option = (name, fallback) => (rest.indexOf(name) >= 0 ? rest[rest.indexOf(name) + 1] : fallback);
const compression = option("--compression", "zstd");
const frames = Math.min(5, Math.max(1, Number(option("--frames", "5"))));
const colourFile = option("--colour-file", "");
const W = 640, H = 480, FX = 525.0, FY = 525.0, CX = 319.5, CY = 239.5;

const SEP = "\n================================================================================\n";
const TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
const HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id" + SEP + TIME;
const DEFINITIONS = {
  "sensor_msgs/msg/Image":
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n" +
    "uint32 step\nuint8[] data" + SEP + HEADER,
  "sensor_msgs/msg/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data" + SEP + HEADER,
  "sensor_msgs/msg/CameraInfo":
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n" +
    "float64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n" +
    "sensor_msgs/RegionOfInterest roi" + SEP + HEADER + SEP +
    "MSG: sensor_msgs/RegionOfInterest\nuint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify",
  "sensor_msgs/msg/PointCloud2":
    "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n" +
    "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense" + SEP + HEADER + SEP +
    "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n" +
    "uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count",
  "tf2_msgs/msg/TFMessage":
    "geometry_msgs/TransformStamped[] transforms" + SEP +
    "MSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform" +
    SEP + HEADER + SEP + "MSG: geometry_msgs/Transform\ngeometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation" +
    SEP + "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z" + SEP +
    "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
};

class FileWritable {
  constructor(handle) { this.handle = handle; this.offset = 0n; }
  async write(buffer) { await this.handle.write(buffer); this.offset += BigInt(buffer.byteLength); }
  position() { return this.offset; }
}

function compressChunk(data) {
  if (compression === "zstd") return { compression: "zstd", compressedData: zstd.compress(data, 3) };
  if (compression === "lz4") return { compression: "lz4", compressedData: Uint8Array.from(lz4.compress(data)) };
  if (compression === "brotli") return { compression: "brotli", compressedData: data };
  return { compression: "", compressedData: data };
}

function stamp(seconds) {
  const sec = Math.floor(seconds);
  return { sec, nanosec: Math.round((seconds - sec) * 1e9) };
}

function quaternion(m) {  // (x, y, z, w) of a row-major 3x3 rotation (Shepperd's method)
  const t = m[0][0] + m[1][1] + m[2][2];
  if (t > 0) {
    const s = 2 * Math.sqrt(t + 1);
    return [(m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, s / 4];
  }
  const d = [m[0][0], m[1][1], m[2][2]];
  const i = d.indexOf(Math.max(...d)), j = (i + 1) % 3, k = (i + 2) % 3;
  const s = 2 * Math.sqrt(1 + m[i][i] - m[j][j] - m[k][k]);
  const q = [0, 0, 0, 0];
  q[i] = s / 4;
  q[j] = (m[j][i] + m[i][j]) / s;
  q[k] = (m[k][i] + m[i][k]) / s;
  q[3] = (m[k][j] - m[j][k]) / s;
  return q;
}

async function poses() {
  const rows = (await readFile(`${dataDir}/redwood_livingroom/trajectory.log`, "utf8"))
    .split("\n").filter((l) => l.trim()).map((l) => l.trim().split(/\s+/).map(Number));
  const out = [];
  for (let i = 0; i < rows.length; i += 5) out.push(rows.slice(i + 1, i + 5));
  return out;
}

function organizedCloud(rgb, depthMm) {
  const pointStep = 16, data = new Uint8Array(W * H * pointStep), view = new DataView(data.buffer);
  for (let v = 0; v < H; ++v)
    for (let u = 0; u < W; ++u) {
      const i = v * W + u, z = depthMm[i] / 1000, o = i * pointStep;
      const x = z > 0 ? ((u - CX) * z) / FX : NaN, y = z > 0 ? ((v - CY) * z) / FY : NaN;
      view.setFloat32(o, x, true);
      view.setFloat32(o + 4, y, true);
      view.setFloat32(o + 8, z > 0 ? z : NaN, true);
      view.setUint32(o + 12, (rgb[3 * i] << 16) | (rgb[3 * i + 1] << 8) | rgb[3 * i + 2], true);
    }
  const field = (name, offset) => ({ name, offset, datatype: 7, count: 1 });
  return { height: H, width: W, fields: [field("x", 0), field("y", 4), field("z", 8), { name: "rgb", offset: 12, datatype: 6, count: 1 }],
           is_bigendian: false, point_step: pointStep, row_step: pointStep * W, data, is_dense: false };
}

async function main() {
  await zstd.isLoaded;
  const handle = await open(out, "w");
  const writer = new McapWriter({ writable: new FileWritable(handle), useChunks: true, chunkSize: 1 << 20, compressChunk });
  await writer.start({ profile: "ros2", library: "groundwork tests (@mcap/core)" });
  const writers = {}, schemas = {};
  for (const [name, text] of Object.entries(DEFINITIONS)) {
    writers[name] = new MessageWriter(parse(text, { ros2: true }));
    schemas[name] = await writer.registerSchema({ name, encoding: "ros2msg", data: new TextEncoder().encode(text) });
  }
  const channels = {};
  const channel = async (topic, type, messageEncoding = "cdr") =>
    (channels[topic] = await writer.registerChannel({ topic, schemaId: schemas[type], messageEncoding, metadata: new Map() }));
  await channel("/tf", "tf2_msgs/msg/TFMessage");
  await channel("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo");
  await channel("/camera/color/image_raw", "sensor_msgs/msg/Image");
  await channel("/camera/color/image_raw/compressed", "sensor_msgs/msg/CompressedImage");
  await channel("/camera/color/image_protobuf", "sensor_msgs/msg/Image", "protobuf");
  await channel("/camera/depth/image_rect_raw", "sensor_msgs/msg/Image");
  await channel("/camera/depth/image_float", "sensor_msgs/msg/Image");
  await channel("/camera/depth/points", "sensor_msgs/msg/PointCloud2");
  let sequence = 0;
  const add = (topic, type, seconds, msg) =>
    writer.addMessage({ channelId: channels[topic], sequence: sequence++, logTime: BigInt(Math.round(seconds * 1e9)),
                        publishTime: BigInt(Math.round(seconds * 1e9)), data: writers[type].writeMessage(msg) });
  const trajectory = await poses();
  const frameId = "camera_optical";
  const hostileColour = colourFile ? new Uint8Array(await readFile(colourFile)) : null;
  for (let i = 0; i < frames; ++i) {
    const t = 10 + i / 30, td = t + 0.007, name = String(i).padStart(5, "0");
    const header = { stamp: stamp(t), frame_id: frameId }, depthHeader = { stamp: stamp(td), frame_id: frameId };
    const m = trajectory[i];
    await add("/tf", "tf2_msgs/msg/TFMessage", t, { transforms: [{ header: { stamp: stamp(t), frame_id: "world" }, child_frame_id: frameId,
      transform: { translation: { x: m[0][3], y: m[1][3], z: m[2][3] },
                   rotation: Object.fromEntries(quaternion(m).map((v, k) => ["xyzw"[k], v])) } }] });
    await add("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo", t, { header, height: H, width: W, distortion_model: "plumb_bob",
      d: [0, 0, 0, 0, 0], k: [FX, 0, CX, 0, FY, CY, 0, 0, 1], r: [1, 0, 0, 0, 1, 0, 0, 0, 1], p: [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0],
      binning_x: 0, binning_y: 0, roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false } });
    const rgb = new Uint8Array(await readFile(`${rawDir}/color_${name}.rgb`));
    const depthBytes = await readFile(`${rawDir}/depth_${name}.u16`);
    const depthMm = new Uint16Array(depthBytes.buffer, depthBytes.byteOffset, W * H);
    const image = { header, height: H, width: W, encoding: "rgb8", is_bigendian: 0, step: 3 * W, data: rgb };
    await add("/camera/color/image_raw", "sensor_msgs/msg/Image", t, image);
    if (i === 0)
      await writer.addMessage({ channelId: channels["/camera/color/image_protobuf"], sequence: sequence++, logTime: BigInt(Math.round(t * 1e9)),
                                publishTime: BigInt(Math.round(t * 1e9)), data: new Uint8Array([8, 1, 16, 2]) });
    await add("/camera/color/image_raw/compressed", "sensor_msgs/msg/CompressedImage", t,
              { header, format: "jpeg",
                data: hostileColour || new Uint8Array(await readFile(`${dataDir}/redwood_livingroom/color/${name}.jpg`)) });
    await add("/camera/depth/image_rect_raw", "sensor_msgs/msg/Image", td, { header: depthHeader, height: H, width: W, encoding: "16UC1",
      is_bigendian: 0, step: 2 * W, data: new Uint8Array(depthBytes.buffer, depthBytes.byteOffset, 2 * W * H) });
    const metres = new Float32Array(W * H);
    for (let k = 0; k < W * H; ++k) metres[k] = depthMm[k] / 1000;
    await add("/camera/depth/image_float", "sensor_msgs/msg/Image", td, { header: depthHeader, height: H, width: W, encoding: "32FC1",
      is_bigendian: 0, step: 4 * W, data: new Uint8Array(metres.buffer) });
    if (compression !== "lz4")
      await add("/camera/depth/points", "sensor_msgs/msg/PointCloud2", t, { header, ...organizedCloud(rgb, depthMm) });
  }
  await writer.end();
  await handle.close();
}

main().catch((e) => { console.error(e); process.exit(1); });
