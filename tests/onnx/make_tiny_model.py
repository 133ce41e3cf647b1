#!/usr/bin/env python3
"""Writes tiny ONNX segmentation models for the strux ONNX backend tests.

usage: make_tiny_model.py OUT_DIR

tiny_logits.onnx: a 1x1 convolution mapping an RGB pixel (scaled to 0..1) to 4 class logits:
  class 0 = red, 1 = green, 2 = blue, 3 = dark (bias only).
tiny_labels.onnx: the same followed by ArgMax over the channels (output 1x1xHxW, int64).
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

H = W = 8
# logits[c] = sum_k weight[c, k] * x[k] + bias[c], x = rgb / 255.
WEIGHT = np.array([[10, -5, -5], [-5, 10, -5], [-5, -5, 10], [0, 0, 0]], np.float32)
BIAS = np.array([-2, -2, -2, 1], np.float32)


def conv_graph(with_argmax):
    w = numpy_helper.from_array(WEIGHT.reshape(4, 3, 1, 1), "weight")
    b = numpy_helper.from_array(BIAS, "bias")
    nodes = [helper.make_node("Conv", ["image", "weight", "bias"], ["logits"], kernel_shape=[1, 1])]
    out_name, out_type, out_shape = "logits", TensorProto.FLOAT, [1, 4, H, W]
    if with_argmax:
        nodes.append(helper.make_node("ArgMax", ["logits"], ["labels"], axis=1, keepdims=1))
        out_name, out_type, out_shape = "labels", TensorProto.INT64, [1, 1, H, W]
    graph = helper.make_graph(
        nodes, "tiny_seg",
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, H, W])],
        [helper.make_tensor_value_info(out_name, out_type, out_shape)], [w, b])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 6
    onnx.checker.check_model(model)
    return model


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    onnx.save(conv_graph(False), os.path.join(out, "tiny_logits.onnx"))
    onnx.save(conv_graph(True), os.path.join(out, "tiny_labels.onnx"))


if __name__ == "__main__":
    main()
