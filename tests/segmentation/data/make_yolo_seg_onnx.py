#!/usr/bin/env python3
"""Builds small ONNX networks with YOLOv8-seg's exported layout, whose outputs are known, for
tests/segmentation/onnx_segmenter_test.cpp and the perceive test (no weights can be downloaded,
so the tests run this network instead of a trained one).

The network looks at a 128x128 RGB input (values 0..1, the letterboxed frame) and finds red,
green and blue squares on a neutral (grey/white/black) background:
  output0 [1, 4+3+32, 32]: one candidate per cell of a 4x4 grid of 32x32-pixel cells, twice.
    cx, cy, w, h: the cell (centre and size, input pixels; constants added to a zero convolution).
    class c score (c = red, green, blue): mean over the cell of channel c minus half the means of
      the other two channels (0 on grey, white and black, 1 on a cell of pure colour).
    mask coefficients: coefficient c (c < 3) is ReLU(score c); the other 29 are 0.
    The second set of 16 is the first shifted 4 px right with scores times 0.9: duplicates that
    non-maximum suppression must remove.
  output1 [1, 32, 32, 32]: prototypes at a quarter of the input resolution (4x4 average, stride 4):
    prototype c (c < 3) = 20 * c - 15 * (other two channels) - 5, i.e. > 0 exactly where the
    pixel is mostly of colour c; the other 29 are 0.
So a square of colour c inside one cell gives one detection of class c with the cell as its box,
and its mask (sigmoid(coefficients . prototypes) > 0.5) is the square.

Also writes networks whose outputs do not have that layout, for the refusal tests:
  detect_only.onnx: one output [1, 39, 32] (a detection model: no prototypes);
  few_channels.onnx: output0 [1, 20, 32] with prototypes [1, 32, 32, 32] (20 < 4 + 32);
  huge_input.onnx: an input declared [1, 3, 100000, 100000] (refused before anything is allocated).

usage: make_yolo_seg_onnx.py OUT_DIR   (writes OUT_DIR/seg.onnx, classes.txt and the three others)
Needs python3-onnx (Debian) and numpy; uses only Conv, Add, Relu, Concat and Reshape, which
OpenCV 4.6's ONNX importer runs.
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

SIZE = 128     # input side, pixels
CELL = 32      # grid cell side, pixels
GRID = SIZE // CELL
NC = 3         # classes: red, green, blue
NM = 32        # mask coefficients / prototypes
PROTO = SIZE // 4
CHANNELS = 4 + NC + NM


def init(name, array):
    return numpy_helper.from_array(np.asarray(array, dtype=np.float32), name)


def class_weights(scale):
    """Conv weights [NC, 3, CELL, CELL]: mean of channel c minus half the other two."""
    w = np.full((NC, 3, CELL, CELL), -0.5 * scale / (CELL * CELL), dtype=np.float32)
    for c in range(NC):
        w[c, c] = scale / (CELL * CELL)
    return w


def box_grid(shift_x):
    """[1, 4, GRID, GRID]: each cell's cx, cy, w, h in input pixels."""
    g = np.zeros((1, 4, GRID, GRID), dtype=np.float32)
    for row in range(GRID):
        for col in range(GRID):
            g[0, :, row, col] = [col * CELL + CELL / 2 + shift_x, row * CELL + CELL / 2, CELL, CELL]
    return g


def head(prefix, scale, shift_x, nodes, inits):
    """One set of GRID*GRID candidates: [1, CHANNELS, GRID*GRID]."""
    inits += [init(prefix + "_wbox", np.zeros((4, 3, CELL, CELL))), init(prefix + "_grid", box_grid(shift_x)),
              init(prefix + "_wcls", class_weights(scale)),
              init(prefix + "_wcoef_rgb", class_weights(1.0)), init(prefix + "_wcoef_rest", np.zeros((NM - NC, 3, CELL, CELL))),
              numpy_helper.from_array(np.array([1, CHANNELS, GRID * GRID], dtype=np.int64), prefix + "_shape")]
    conv = dict(kernel_shape=[CELL, CELL], strides=[CELL, CELL])
    nodes += [
        helper.make_node("Conv", ["images", prefix + "_wbox"], [prefix + "_box0"], **conv),
        helper.make_node("Add", [prefix + "_box0", prefix + "_grid"], [prefix + "_box"]),
        helper.make_node("Conv", ["images", prefix + "_wcls"], [prefix + "_cls"], **conv),
        helper.make_node("Conv", ["images", prefix + "_wcoef_rgb"], [prefix + "_coef_rgb0"], **conv),
        helper.make_node("Relu", [prefix + "_coef_rgb0"], [prefix + "_coef_rgb"]),
        helper.make_node("Conv", ["images", prefix + "_wcoef_rest"], [prefix + "_coef_rest"], **conv),
        helper.make_node("Concat", [prefix + "_box", prefix + "_cls", prefix + "_coef_rgb", prefix + "_coef_rest"],
                         [prefix + "_cells"], axis=1),
        helper.make_node("Reshape", [prefix + "_cells", prefix + "_shape"], [prefix + "_out"]),
    ]
    return prefix + "_out"


def prototypes(nodes, inits, name="output1"):
    w = np.zeros((NM, 3, 4, 4), dtype=np.float32)
    b = np.zeros((NM,), dtype=np.float32)
    for c in range(NC):
        w[c, :] = -15.0 / 16
        w[c, c] = 20.0 / 16
        b[c] = -5.0
    inits += [init("proto_w", w), init("proto_b", b)]
    nodes.append(helper.make_node("Conv", ["images", "proto_w", "proto_b"], [name], kernel_shape=[4, 4], strides=[4, 4]))
    return name


def model(nodes, inits, outputs, side=SIZE):
    graph = helper.make_graph(nodes, "yolo_seg_test",
                              [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, side, side])],
                              outputs, initializer=inits)
    m = helper.make_model(graph, producer_name="groundwork-tests", opset_imports=[helper.make_opsetid("", 12)])
    m.ir_version = 7
    onnx.checker.check_model(m)
    return m


def seg_model():
    nodes, inits = [], []
    first = head("a", 1.0, 0, nodes, inits)
    second = head("b", 0.9, 4, nodes, inits)
    nodes.append(helper.make_node("Concat", [first, second], ["output0"], axis=2))
    prototypes(nodes, inits)
    return model(nodes, inits, [
        helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, CHANNELS, 2 * GRID * GRID]),
        helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, NM, PROTO, PROTO])])


def detect_only_model():
    nodes, inits = [], []
    first = head("a", 1.0, 0, nodes, inits)
    second = head("b", 0.9, 4, nodes, inits)
    nodes.append(helper.make_node("Concat", [first, second], ["output0"], axis=2))
    return model(nodes, inits, [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, CHANNELS, 2 * GRID * GRID])])


def few_channels_model():
    nodes, inits = [], []
    inits += [init("w", np.zeros((20, 3, CELL, CELL))),
              numpy_helper.from_array(np.array([1, 20, GRID * GRID], dtype=np.int64), "shape")]
    nodes += [helper.make_node("Conv", ["images", "w"], ["cells"], kernel_shape=[CELL, CELL], strides=[CELL, CELL]),
              helper.make_node("Reshape", ["cells", "shape"], ["output0"])]
    prototypes(nodes, inits)
    return model(nodes, inits, [
        helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 20, GRID * GRID]),
        helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, NM, PROTO, PROTO])])


def huge_input_model():
    nodes, inits = [], []
    prototypes(nodes, inits)
    side = 100000
    return model(nodes, inits, [helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, NM, side // 4, side // 4])], side)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    onnx.save(seg_model(), os.path.join(out, "seg.onnx"))
    onnx.save(detect_only_model(), os.path.join(out, "detect_only.onnx"))
    onnx.save(few_channels_model(), os.path.join(out, "few_channels.onnx"))
    onnx.save(huge_input_model(), os.path.join(out, "huge_input.onnx"))
    with open(os.path.join(out, "classes.txt"), "w") as f:
        f.write("red block\ngreen block\nblue block\n")


if __name__ == "__main__":
    main()
