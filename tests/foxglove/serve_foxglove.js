#!/usr/bin/env node
// A Foxglove WebSocket server made with the reference implementation (@foxglove/ws-protocol's
// FoxgloveServer over ws) that publishes the shared Redwood frames as real sensor_msgs: CDR from
// @foxglove/rosmsg2-serialization, ROS 1 serialization from @foxglove/rosmsg-serialization, and
// JSON (data in base64). An independent peer for the live Foxglove source's tests.
//
//   NODE_PATH=build-peers/node_modules node serve_foxglove.js DATA_DIR RAW_DIR [--no-subprotocol]
//
// RAW_DIR holds each frame's pixels as the test decoded them from the shared files
// (color_0000N.rgb: RGB bytes, depth_0000N.u16: little-endian uint16), 640x480. Prints
// "listening PORT", then reads commands on stdin, one a line, and answers "done COMMAND" on stdout
// once the messages are handed to the sockets:
//   subscribed N         answers once N channels have a subscriber (the client's subscribe
//                        travels on the socket, this command on stdin: the test waits for both)
//   publish I            frame I (0..4) on every subscribed channel: camera info, colour at
//                        t = 10 + I/30 s, depth at t + 7 ms, the cloud at t
//   burst N              N frames at once (stamps 20 + k/30 s, frame k % 5's pixels)
//   truncated-header     a messageData of 7 bytes (opcode and 6 bytes) to every subscription
//   truncated-payload T  the colour message of frame 0 on topic T cut to half its bytes
// --no-subprotocol: the WebSocket handshake selects no subprotocol (not a Foxglove server).
"use strict";
const { FoxgloveServer } = require("@foxglove/ws-protocol");
const { WebSocketServer } = require("ws");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter: CdrWriter } = require("@foxglove/rosmsg2-serialization");
const { MessageWriter: Ros1Writer } = require("@foxglove/rosmsg-serialization");
const { readFileSync } = require("node:fs");
const readline = require("node:readline");

const [dataDir, rawDir, ...flags] = process.argv.slice(2);
const noSubprotocol = flags.includes("--no-subprotocol");
const W = 640, H = 480, FX = 525.0, FY = 525.0, CX = 319.5, CY = 239.5;

const SEP = "\n================================================================================\n";
const ROS2_HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id" + SEP +
                    "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
const ROS1_HEADER = "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id";
const ROI = "MSG: sensor_msgs/RegionOfInterest\nuint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify";
const IMAGE = "uint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data";
const FIELDS = "uint32 height\nuint32 width\nstring distortion_model\n";
const ROS2 = {
  "sensor_msgs/msg/Image": "std_msgs/Header header\n" + IMAGE + SEP + ROS2_HEADER,
  "sensor_msgs/msg/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data" + SEP + ROS2_HEADER,
  "sensor_msgs/msg/CameraInfo": "std_msgs/Header header\n" + FIELDS + "float64[] d\nfloat64[9] k\nfloat64[9] r\n" +
    "float64[12] p\nuint32 binning_x\nuint32 binning_y\nsensor_msgs/RegionOfInterest roi" + SEP + ROS2_HEADER + SEP + ROI,
  "sensor_msgs/msg/PointCloud2":
    "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n" +
    "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense" + SEP + ROS2_HEADER + SEP +
    "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n" +
    "uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count",
};
const ROS1 = {
  "sensor_msgs/Image": "Header header\n" + IMAGE + SEP + ROS1_HEADER,
  "sensor_msgs/CameraInfo": "Header header\n" + FIELDS + "float64[] D\nfloat64[9] K\nfloat64[9] R\nfloat64[12] P\n" +
    "uint32 binning_x\nuint32 binning_y\nRegionOfInterest roi" + SEP + ROS1_HEADER + SEP + ROI,
};

// topic -> how its messages are made: encoding, schema, and the message of frame i at time t.
const CHANNELS = [
  ["/camera/color/image_raw", "cdr", "sensor_msgs/msg/Image", "colour"],
  ["/camera/color/image_raw/compressed", "cdr", "sensor_msgs/msg/CompressedImage", "jpeg"],
  ["/camera/depth/image_rect_raw", "cdr", "sensor_msgs/msg/Image", "depth16"],
  ["/camera/depth/image_float", "cdr", "sensor_msgs/msg/Image", "depth32"],
  ["/camera/color/camera_info", "cdr", "sensor_msgs/msg/CameraInfo", "info"],
  ["/camera/depth/points", "cdr", "sensor_msgs/msg/PointCloud2", "cloud"],
  ["/ros1/color/image_raw", "ros1", "sensor_msgs/Image", "colour"],
  ["/ros1/depth/image_rect_raw", "ros1", "sensor_msgs/Image", "depth16"],
  ["/ros1/color/camera_info", "ros1", "sensor_msgs/CameraInfo", "info"],
  ["/json/color/image_raw", "json", "sensor_msgs/msg/Image", "colour"],
  ["/json/depth/image_float", "json", "sensor_msgs/msg/Image", "depth32"],
  ["/json/color/camera_info", "json", "sensor_msgs/msg/CameraInfo", "info"],
  ["/camera/color/image_protobuf", "protobuf", "sensor_msgs/msg/Image", "colour"],
  ["/camera/color/foxglove_image", "cdr", "foxglove_msgs/msg/RawImage", "colour"],
];

const writers = {};
for (const [name, text] of Object.entries(ROS2)) writers[name] = new CdrWriter(parse(text, { ros2: true }));
for (const [name, text] of Object.entries(ROS1)) writers[name] = new Ros1Writer(parse(text));

const frames = [];
for (let i = 0; i < 5; ++i) {
  const name = String(i).padStart(5, "0");
  const depthBytes = readFileSync(`${rawDir}/depth_${name}.u16`);
  const depthMm = new Uint16Array(depthBytes.buffer, depthBytes.byteOffset, W * H);
  const metres = new Float32Array(W * H);
  for (let k = 0; k < W * H; ++k) metres[k] = depthMm[k] / 1000;
  frames.push({ rgb: new Uint8Array(readFileSync(`${rawDir}/color_${name}.rgb`)), depthMm,
                depth16: new Uint8Array(depthBytes.buffer, depthBytes.byteOffset, 2 * W * H),
                depth32: new Uint8Array(metres.buffer),
                jpeg: new Uint8Array(readFileSync(`${dataDir}/redwood_livingroom/color/${name}.jpg`)) });
}

function organizedCloud(rgb, depthMm) {
  const pointStep = 16, data = new Uint8Array(W * H * pointStep), view = new DataView(data.buffer);
  for (let v = 0; v < H; ++v)
    for (let u = 0; u < W; ++u) {
      const i = v * W + u, z = depthMm[i] / 1000, o = i * pointStep;
      view.setFloat32(o, z > 0 ? ((u - CX) * z) / FX : NaN, true);
      view.setFloat32(o + 4, z > 0 ? ((v - CY) * z) / FY : NaN, true);
      view.setFloat32(o + 8, z > 0 ? z : NaN, true);
      view.setUint32(o + 12, (rgb[3 * i] << 16) | (rgb[3 * i + 1] << 8) | rgb[3 * i + 2], true);
    }
  const field = (name, offset, datatype) => ({ name, offset, datatype, count: 1 });
  return { height: H, width: W, fields: [field("x", 0, 7), field("y", 4, 7), field("z", 8, 7), field("rgb", 12, 6)],
           is_bigendian: false, point_step: pointStep, row_step: pointStep * W, data, is_dense: false };
}

// The message of kind `what` for frame `f` at `seconds`, in the channel's encoding.
function message(encoding, what, f, seconds) {
  const sec = Math.floor(seconds), nanos = Math.round((seconds - sec) * 1e9);
  const stamp = encoding === "ros1" ? { sec, nsec: nanos } : { sec, nanosec: nanos };
  const header = encoding === "ros1" ? { seq: 0, stamp, frame_id: "camera_optical" } : { stamp, frame_id: "camera_optical" };
  const image = (encodingName, step, data) => ({ header, height: H, width: W, encoding: encodingName, is_bigendian: 0, step, data });
  const lower = encoding !== "ros1";
  switch (what) {
    case "colour": return image("rgb8", 3 * W, f.rgb);
    case "depth16": return image("16UC1", 2 * W, f.depth16);
    case "depth32": return image("32FC1", 4 * W, f.depth32);
    case "jpeg": return { header, format: "jpeg", data: f.jpeg };
    case "cloud": return { header, ...organizedCloud(f.rgb, f.depthMm) };
    case "info": {
      const m = { header, height: H, width: W, distortion_model: "plumb_bob", binning_x: 0, binning_y: 0,
                  roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false } };
      m[lower ? "d" : "D"] = [0, 0, 0, 0, 0];
      m[lower ? "k" : "K"] = [FX, 0, CX, 0, FY, CY, 0, 0, 1];
      m[lower ? "r" : "R"] = [1, 0, 0, 0, 1, 0, 0, 0, 1];
      m[lower ? "p" : "P"] = [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0];
      return m;
    }
  }
  throw new Error(`unknown message kind ${what}`);
}

function serialize(encoding, schemaName, msg) {
  if (encoding === "json") {
    const plain = { ...msg };
    if (plain.data instanceof Uint8Array) plain.data = Buffer.from(plain.data).toString("base64");
    return new TextEncoder().encode(JSON.stringify(plain));
  }
  if (encoding === "protobuf") return new Uint8Array([8, 1, 16, 2]);
  const writer = writers[schemaName] || writers["sensor_msgs/msg/Image"];
  return writer.writeMessage(msg);
}

const server = new FoxgloveServer({ name: "groundwork test peer (@foxglove/ws-protocol)" });
const channelIds = new Map();  // topic -> channel id
const subscribed = new Set();  // channel ids with a subscriber
const sockets = new Set();
const subscriptionsOf = new Map();  // socket -> Map(subscription id -> channel id)
for (const [topic, encoding, schemaName] of CHANNELS) {
  const schemaEncoding = encoding === "json" ? "jsonschema" : encoding === "ros1" ? "ros1msg" : encoding === "cdr" ? "ros2msg" : "protobuf";
  const schema = encoding === "json" ? "{}" : (ROS2[schemaName] || ROS1[schemaName] || "");
  channelIds.set(topic, server.addChannel({ topic, encoding, schemaName, schema, schemaEncoding }));
}
server.on("subscribe", (id) => subscribed.add(id));
server.on("unsubscribe", (id) => subscribed.delete(id));
server.on("error", (e) => console.error("server error:", e.message));

const wss = new WebSocketServer({ host: "127.0.0.1", port: 0,
  handleProtocols: (protocols) => (noSubprotocol ? false : server.handleProtocols(protocols)) });
wss.on("listening", () => console.log(`listening ${wss.address().port}`));
wss.on("connection", (ws, req) => {
  sockets.add(ws);
  const subs = new Map();
  subscriptionsOf.set(ws, subs);
  // Read the client's subscriptions beside the server, for the raw messages below.
  ws.on("message", (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(data.toString());
    if (m.op === "subscribe") for (const s of m.subscriptions) subs.set(s.id, s.channelId);
    if (m.op === "unsubscribe") for (const id of m.subscriptionIds) subs.delete(id);
  });
  ws.on("close", () => { sockets.delete(ws); subscriptionsOf.delete(ws); });
  if (!noSubprotocol) server.handleConnection(ws, `${req.socket.remoteAddress}:${req.socket.remotePort}`);
});

function publishFrame(f, t) {
  const order = ["info", "colour", "jpeg", "depth16", "depth32", "cloud"];
  for (const kind of order)
    for (const [topic, encoding, schemaName, what] of CHANNELS) {
      if (what !== kind) continue;
      const id = channelIds.get(topic);
      if (!subscribed.has(id)) continue;
      const seconds = kind.startsWith("depth") ? t + 0.007 : t;
      server.sendMessage(id, BigInt(Math.round(seconds * 1e9)), serialize(encoding, schemaName, message(encoding, what, f, seconds)));
    }
}

function raw(subscription, logTime, payload) {
  const out = new Uint8Array(13 + payload.byteLength), view = new DataView(out.buffer);
  view.setUint8(0, 1);
  view.setUint32(1, subscription, true);
  view.setBigUint64(5, logTime, true);
  out.set(payload, 13);
  return out;
}

const lines = readline.createInterface({ input: process.stdin });
lines.on("line", (line) => {
  const [command, arg] = line.trim().split(/\s+/);
  if (command === "subscribed") {
    const poll = setInterval(() => {
      if (subscribed.size < Number(arg)) return;
      clearInterval(poll);
      console.log(`done ${line.trim()}`);
    }, 10);
    return;
  }
  if (command === "publish") {
    const i = Number(arg);
    publishFrame(frames[i], 10 + i / 30);
  } else if (command === "burst") {
    for (let k = 0; k < Number(arg); ++k) publishFrame(frames[k % 5], 20 + k / 30);
  } else if (command === "truncated-header") {
    for (const [ws, subs] of subscriptionsOf)
      for (const sub of subs.keys()) ws.send(raw(sub, 0n, new Uint8Array(0)).subarray(0, 7));
  } else if (command === "truncated-payload") {
    const id = channelIds.get(arg);
    const [, encoding, schemaName, what] = CHANNELS.find((c) => c[0] === arg);
    const full = serialize(encoding, schemaName, message(encoding, what, frames[0], 10));
    for (const [ws, subs] of subscriptionsOf)
      for (const [sub, channel] of subs) if (channel === id) ws.send(raw(sub, 10n, full.subarray(0, full.byteLength >> 1)));
  } else if (command) {
    console.error(`unknown command '${line}'`);
  }
  console.log(`done ${line.trim()}`);
});
lines.on("close", () => { for (const ws of sockets) ws.terminate(); wss.close(); process.exit(0); });
