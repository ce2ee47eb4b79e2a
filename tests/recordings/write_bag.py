#!/usr/bin/python3
"""Writes ROS 1 bags from the shared frames with Debian's python3-rosbag and python3-sensor-msgs,
an independent writer for the recordings tests (and resources/samples/redwood_livingroom.bag).

  write_bag.py tum OUT.bag DATA_DIR      one TUM frame on every topic form the reader takes:
      Image rgb8 / bgr8 / mono8, CompressedImage jpeg / png, depth 32FC1 (metres) and 16UC1
      (millimetres), CameraInfo, an organized XYZRGB PointCloud2, a static transform
  write_bag.py yuv OUT.bag DATA_DIR       a yuv422 colour Image (an encoding the reader refuses)
      with the TUM depth and camera info
  write_bag.py redwood OUT.bag DATA_DIR [--frames N] [--compressed [--colour-file FILE]]
      the Redwood living-room frames at 30 Hz (depth 7 ms after colour) with the camera's pose
      in /tf from trajectory.log; --compressed writes jpeg colour and png depth, --colour-file
      the bytes of FILE as every colour CompressedImage (a hostile image inside a real bag)
"""
import argparse
import sys

import cv2
import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, PointCloud2, PointField
from tf2_msgs.msg import TFMessage

FX = FY = 525.0
CX, CY = 319.5, 239.5


def header(msg, stamp, frame):
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    return msg


def image(pixels, encoding, stamp, frame):
    msg = header(Image(), stamp, frame)
    msg.height, msg.width = pixels.shape[:2]
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = pixels.strides[0]
    msg.data = np.ascontiguousarray(pixels).tobytes()
    return msg


def compressed(data, fmt, stamp, frame):
    msg = header(CompressedImage(), stamp, frame)
    msg.format = fmt
    msg.data = data
    return msg


def camera_info(width, height, stamp, frame):
    msg = header(CameraInfo(), stamp, frame)
    msg.width, msg.height = width, height
    msg.distortion_model = "plumb_bob"
    msg.D = [0.0] * 5
    msg.K = [FX, 0, CX, 0, FY, CY, 0, 0, 1]
    msg.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    msg.P = [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0]
    return msg


def organized_cloud(rgb, metres, stamp, frame):
    """x y z float32 and rgb (0x00RRGGBB packed in a float32), one point per pixel, NaN without depth."""
    h, w = metres.shape
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    z = metres.astype(np.float64)
    x = (u - CX) * z / FX
    y = (v - CY) * z / FY
    valid = z > 0
    points = np.zeros((h, w), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
    for name, values in (("x", x), ("y", y), ("z", z)):
        points[name] = np.where(valid, values, np.nan)
    r, g, b = (rgb[..., i].astype(np.uint32) for i in range(3))
    points["rgb"] = (r << 16) | (g << 8) | b
    msg = header(PointCloud2(), stamp, frame)
    msg.height, msg.width = h, w
    msg.fields = [PointField(n, o, PointField.FLOAT32, 1) for n, o in (("x", 0), ("y", 4), ("z", 8), ("rgb", 12))]
    msg.is_bigendian = False
    msg.point_step = 16
    msg.row_step = 16 * w
    msg.data = points.tobytes()
    msg.is_dense = False
    return msg


def transform(parent, child, stamp, matrix):
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = matrix[:3, 3]
    q = rotation_to_quaternion(matrix[:3, :3])
    t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = q
    return t


def rotation_to_quaternion(m):
    """(x, y, z, w) of a rotation matrix (Shepperd's method)."""
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2 * np.sqrt(trace + 1)
        return ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * np.sqrt(1 + m[i, i] - m[j, j] - m[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = s / 4
    q[j] = (m[j, i] + m[i, j]) / s
    q[k] = (m[k, i] + m[i, k]) / s
    q[3] = (m[k, j] - m[j, k]) / s
    return tuple(q)


def write_tum(out, data):
    bgr = cv2.imread(f"{data}/tum/TUM_color.png", cv2.IMREAD_COLOR)
    raw = cv2.imread(f"{data}/tum/TUM_depth.png", cv2.IMREAD_UNCHANGED)
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    metres = raw.astype(np.float32) / 5000.0
    millimetres = np.round(raw.astype(np.float64) / 5.0).astype(np.uint16)
    t, td = rospy.Time(1, 0), rospy.Time(1, 5000000)
    optical = "camera_rgb_optical_frame"
    mount = np.eye(4)
    mount[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # optical frame: z forward, x right, y down
    mount[:3, 3] = [0.1, 0.0, 0.8]
    with rosbag.Bag(out, "w") as bag:
        bag.write("/tf_static", TFMessage([transform("base_link", optical, rospy.Time(0), mount)]), t)
        bag.write("/camera/rgb/camera_info", camera_info(640, 480, t, optical), t)
        bag.write("/camera/rgb/image_color", image(rgb, "rgb8", t, optical), t)
        bag.write("/camera/rgb/image_bgr", image(bgr, "bgr8", t, optical), t)
        bag.write("/camera/rgb/image_mono", image(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY), "mono8", t, optical), t)
        bag.write("/camera/rgb/image_color/compressed",
                  compressed(cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, 95])[1].tobytes(), "jpeg", t, optical), t)
        with open(f"{data}/tum/TUM_color.png", "rb") as f:
            bag.write("/camera/rgb/image_png/compressed", compressed(f.read(), "rgb8; png compressed bgr8", t, optical), t)
        bag.write("/camera/depth/image", image(metres, "32FC1", td, optical), td)
        bag.write("/camera/depth/image_raw", image(millimetres, "16UC1", td, optical), td)
        bag.write("/camera/depth_registered/points", organized_cloud(rgb, metres, t, optical), t)


def write_yuv(out, data):
    raw = cv2.imread(f"{data}/tum/TUM_depth.png", cv2.IMREAD_UNCHANGED)
    t = rospy.Time(1, 0)
    yuv = np.zeros((480, 640, 2), dtype=np.uint8)
    with rosbag.Bag(out, "w") as bag:
        bag.write("/camera/rgb/camera_info", camera_info(640, 480, t, "camera"), t)
        bag.write("/camera/rgb/image_yuv", image(yuv, "yuv422", t, "camera"), t)
        bag.write("/camera/depth/image", image(raw.astype(np.float32) / 5000.0, "32FC1", t, "camera"), t)


def read_trajectory(path):
    rows = [line.split() for line in open(path) if line.strip()]
    poses = []
    for i in range(0, len(rows), 5):
        poses.append(np.array([[float(x) for x in r] for r in rows[i + 1:i + 5]]))
    return poses


def write_redwood(out, data, frames, compress, colour_bytes=None):
    root = f"{data}/redwood_livingroom"
    poses = read_trajectory(f"{root}/trajectory.log")
    optical = "camera_optical"
    with rosbag.Bag(out, "w") as bag:
        for i in range(frames):
            t = rospy.Time.from_sec(10.0 + i / 30.0)
            td = rospy.Time.from_sec(10.0 + i / 30.0 + 0.007)
            bag.write("/tf", TFMessage([transform("world", optical, t, poses[i])]), t)
            bag.write("/camera/color/camera_info", camera_info(640, 480, t, optical), t)
            colour_file, depth_file = f"{root}/color/{i:05d}.jpg", f"{root}/depth/{i:05d}.png"
            if compress:
                if colour_bytes is None:
                    with open(colour_file, "rb") as f:
                        colour_bytes_i = f.read()
                else:
                    colour_bytes_i = colour_bytes
                bag.write("/camera/color/image_raw/compressed", compressed(colour_bytes_i, "jpeg", t, optical), t)
                with open(depth_file, "rb") as f:
                    bag.write("/camera/depth/image_rect_raw/compressed", compressed(f.read(), "png", td, optical), td)
            else:
                rgb = cv2.cvtColor(cv2.imread(colour_file, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
                bag.write("/camera/color/image_raw", image(rgb, "rgb8", t, optical), t)
                depth = cv2.imread(depth_file, cv2.IMREAD_UNCHANGED)
                bag.write("/camera/depth/image_rect_raw", image(depth, "16UC1", td, optical), td)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("kind", choices=["tum", "yuv", "redwood"])
    p.add_argument("out")
    p.add_argument("data")
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--compressed", action="store_true")
    p.add_argument("--colour-file")
    a = p.parse_args()
    colour = open(a.colour_file, "rb").read() if a.colour_file else None
    if a.kind == "tum":
        write_tum(a.out, a.data)
    elif a.kind == "yuv":
        write_yuv(a.out, a.data)
    else:
        write_redwood(a.out, a.data, a.frames, a.compressed, colour)
    return 0


if __name__ == "__main__":
    sys.exit(main())
