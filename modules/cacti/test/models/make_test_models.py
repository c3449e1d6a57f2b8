#!/usr/bin/env python3
"""Writes the two small ONNX denoisers the DnnDenoiser tests load.

Their weights are set by hand, so that a test can compute what each must output without the model:

- box_with_noise_map.onnx, FFDNet-style: input (N, 2, H, W) holds a frame and its noise map;
  output (N, 1, H, W) = the 3x3 mean of the frame (zero outside it) + 0.5 * the map.
- box_mean.onnx: the same layout, output the 3x3 mean of the frame alone (the map weighs 0): a
  crude denoiser that maps a scene to a smoother one, for solver tests that need a working network.
- temporal_mean.onnx, FastDVDnet-style: input (N, 6, H, W) holds 5 consecutive frames and the
  map; output (N, 1, H, W) = 0.1, 0.2, 0.4, 0.2, 0.1 times the frames, summed, plus 0.25 * map.
- clip_at_half.onnx: input (N, 1, H, W), output max(x - 0.5, 0): not homogeneous, so its output
  shows the range the frames were scaled to.
- square_root_of_x_minus_2.onnx: input (N, 1, H, W), output sqrt(x - 2): NaN for data in 0..1.

Usage: make_test_models.py [OUTPUT_DIR]   (default: the directory of this script)
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


def conv_model(name, weights, kernel, pads):
    channels = weights.shape[1]
    x = helper.make_tensor_value_info("input", TensorProto.FLOAT, ["N", channels, "H", "W"])
    y = helper.make_tensor_value_info("output", TensorProto.FLOAT, ["N", 1, "H", "W"])
    w = numpy_helper.from_array(weights.astype(np.float32), "weights")
    conv = helper.make_node("Conv", ["input", "weights"], ["output"], kernel_shape=[kernel, kernel], pads=pads)
    graph = helper.make_graph([conv], name, [x], [y], initializer=[w])
    model = helper.make_model(graph, producer_name="cacti test models", opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    return model


def box_with_noise_map():
    w = np.zeros((1, 2, 3, 3))
    w[0, 0] = 1.0 / 9.0
    w[0, 1, 1, 1] = 0.5
    return conv_model("box_with_noise_map", w, 3, [1, 1, 1, 1])


def box_mean():
    w = np.zeros((1, 2, 3, 3))
    w[0, 0] = 1.0 / 9.0
    return conv_model("box_mean", w, 3, [1, 1, 1, 1])


def temporal_mean():
    w = np.zeros((1, 6, 1, 1))
    w[0, :5, 0, 0] = [0.1, 0.2, 0.4, 0.2, 0.1]
    w[0, 5, 0, 0] = 0.25
    return conv_model("temporal_mean", w, 1, [0, 0, 0, 0])


def elementwise_model(name, ops):
    """(N, 1, H, W) through a chain of (op, constant or None) nodes."""
    x = helper.make_tensor_value_info("input", TensorProto.FLOAT, ["N", 1, "H", "W"])
    y = helper.make_tensor_value_info("output", TensorProto.FLOAT, ["N", 1, "H", "W"])
    nodes, initializers, current = [], [], "input"
    for i, (op, constant) in enumerate(ops):
        out = "output" if i + 1 == len(ops) else "t%d" % i
        inputs = [current]
        if constant is not None:
            initializers.append(numpy_helper.from_array(np.array([constant], dtype=np.float32), "c%d" % i))
            inputs.append("c%d" % i)
        nodes.append(helper.make_node(op, inputs, [out]))
        current = out
    graph = helper.make_graph(nodes, name, [x], [y], initializer=initializers)
    model = helper.make_model(graph, producer_name="cacti test models", opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    return model


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    os.makedirs(out, exist_ok=True)
    models = (
        ("box_with_noise_map", box_with_noise_map()),
        ("box_mean", box_mean()),
        ("temporal_mean", temporal_mean()),
        ("clip_at_half", elementwise_model("clip_at_half", [("Sub", 0.5), ("Relu", None)])),
        ("square_root_of_x_minus_2", elementwise_model("square_root_of_x_minus_2", [("Sub", 2.0), ("Sqrt", None)])),
    )
    for name, model in models:
        with open(os.path.join(out, name + ".onnx"), "wb") as f:
            f.write(model.SerializeToString())


if __name__ == "__main__":
    main()
