#!/usr/bin/env python3
"""Writes the small ONNX graphs the CNN importer tests read, into the folder given.

Each model.onnx comes with model.json: its initializers as flat lists (the importer's weights are
checked against these, which do not come through vkslam), so a test can fail on a transposed or
misplaced weight. Weights come from a fixed numpy seed; the graphs are built with onnx.helper at
opset 13 or 14 (mobile_block has both hard-swish forms: HardSwish, and HardSigmoid times x as
exporters write it before opset 14).
"""
import json
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

rng = np.random.default_rng(5)


def weight(name, shape, lo=-0.5, hi=0.5):
    return numpy_helper.from_array(rng.uniform(lo, hi, size=shape).astype(np.float32), name)


def save(folder, name, nodes, inputs, outputs, initializers, opset=13):
    graph = helper.make_graph(nodes, name, inputs, outputs, initializers)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)])
    model.ir_version = 7  # what Debian's onnx 1.12 and OpenCV 4.6 both read
    onnx.checker.check_model(model)
    onnx.save(model, os.path.join(folder, name + ".onnx"))
    with open(os.path.join(folder, name + ".json"), "w") as f:
        json.dump({t.name: {"dims": list(t.dims), "values": numpy_helper.to_array(t).ravel().tolist()}
                   for t in initializers}, f)


def value(name, shape):
    return helper.make_tensor_value_info(name, TensorProto.FLOAT, shape)


def segnet_block(folder):
    """Conv + BN + ReLU, max pool with indices, grouped conv + ReLU6, unpool, 1x1 conv, argmax.
    Opset 10: OpenCV 4.6 reads Clip only with min and max as attributes."""
    init = [
        weight("w1", (8, 3, 3, 3)), weight("b1", (8,)),
        weight("bn_scale", (8,), 0.5, 1.5), weight("bn_bias", (8,)),
        weight("bn_mean", (8,)), weight("bn_var", (8,), 0.5, 2.0),
        weight("w2", (8, 4, 3, 3)), weight("b2", (8,)),
        weight("w3", (5, 8, 1, 1)), weight("b3", (5,)),
    ]
    nodes = [
        helper.make_node("Conv", ["x", "w1", "b1"], ["c1"], name="conv1", kernel_shape=[3, 3], pads=[1, 1, 1, 1]),
        helper.make_node("BatchNormalization", ["c1", "bn_scale", "bn_bias", "bn_mean", "bn_var"], ["n1"],
                         name="bn1", epsilon=1e-3),
        helper.make_node("Relu", ["n1"], ["r1"], name="relu1"),
        helper.make_node("MaxPool", ["r1"], ["p1", "indices"], name="pool1", kernel_shape=[2, 2], strides=[2, 2]),
        helper.make_node("Conv", ["p1", "w2", "b2"], ["c2"], name="conv2", kernel_shape=[3, 3],
                         pads=[1, 1, 1, 1], group=2),
        helper.make_node("Clip", ["c2"], ["r2"], name="relu6", min=0.0, max=6.0),
        helper.make_node("MaxUnpool", ["r2", "indices"], ["u1"], name="unpool1", kernel_shape=[2, 2], strides=[2, 2]),
        helper.make_node("Conv", ["u1", "w3", "b3"], ["logits"], name="classifier", kernel_shape=[1, 1]),
        helper.make_node("ArgMax", ["logits"], ["labels"], name="argmax", axis=1, keepdims=1),
    ]
    save(folder, "segnet_block", nodes, [value("x", [1, 3, 12, 16])],
         [value("logits", [1, 5, 12, 16]), helper.make_tensor_value_info("labels", TensorProto.INT64, [1, 1, 12, 16]),
          helper.make_tensor_value_info("indices", TensorProto.INT64, [1, 8, 6, 8])], init, opset=10)


def mobile_block(folder):
    """Depthwise stride 2 + HardSwish, squeeze-excite (mean, 1x1, sigmoid, channel Mul), the
    HardSigmoid-times-x hard-swish, average pooling, bilinear and nearest resize, transposed
    convolution with output padding, a constant Add, and a concatenation."""
    init = [
        weight("dw", (4, 1, 3, 3)), weight("dw_b", (4,)),
        weight("pw", (6, 4, 1, 1)), weight("pw_b", (6,)),
        weight("se_w", (6, 6, 1, 1)), weight("se_b", (6,)),
        weight("up_w", (6, 3, 3, 3)), weight("up_b", (3,)),
        weight("shift", (1, 3, 1, 1)),
        numpy_helper.from_array(np.array([1, 1, 2, 2], np.float32), "scales2"),
        numpy_helper.from_array(np.array([], np.float32), "no_roi"),
    ]
    nodes = [
        helper.make_node("Conv", ["x", "dw", "dw_b"], ["d1"], name="depthwise", kernel_shape=[3, 3],
                         strides=[2, 2], pads=[1, 1, 1, 1], group=4),
        helper.make_node("HardSigmoid", ["d1"], ["hs"], name="hsig", alpha=1.0 / 6, beta=0.5),
        helper.make_node("Mul", ["d1", "hs"], ["d1s"], name="hswish"),
        helper.make_node("Conv", ["d1s", "pw", "pw_b"], ["p1"], name="pointwise", kernel_shape=[1, 1]),
        helper.make_node("ReduceMean", ["p1"], ["m1"], name="squeeze", axes=[2, 3], keepdims=1),
        helper.make_node("Conv", ["m1", "se_w", "se_b"], ["e1"], name="excite", kernel_shape=[1, 1]),
        helper.make_node("Sigmoid", ["e1"], ["g1"], name="gate"),
        helper.make_node("Mul", ["p1", "g1"], ["s1"], name="scale"),
        helper.make_node("AveragePool", ["s1"], ["a1"], name="avg", kernel_shape=[3, 3], pads=[1, 1, 1, 1],
                         count_include_pad=0),
        helper.make_node("Resize", ["a1", "no_roi", "scales2"], ["bl"], name="bilinear", mode="linear",
                         coordinate_transformation_mode="half_pixel"),
        helper.make_node("ConvTranspose", ["a1", "up_w", "up_b"], ["t1"], name="deconv", kernel_shape=[3, 3],
                         strides=[2, 2], pads=[1, 1, 1, 1], output_padding=[1, 1]),
        helper.make_node("Add", ["t1", "shift"], ["t2"], name="shift_add"),
        helper.make_node("HardSwish", ["t2"], ["t3"], name="hardswish"),
        helper.make_node("Resize", ["a1", "no_roi", "scales2"], ["nn"], name="nearest", mode="nearest",
                         coordinate_transformation_mode="asymmetric", nearest_mode="floor"),
        helper.make_node("Concat", ["bl", "t3", "nn"], ["out"], name="concat", axis=1),
    ]
    save(folder, "mobile_block", nodes, [value("x", [1, 4, 9, 11])], [value("out", [1, 15, 10, 12])], init, opset=14)


def classifier(folder):
    """Conv + ReLU, average pool, Flatten, Dropout, Gemm (transB) + ReLU, MatMul + bias Add."""
    init = [
        weight("cw", (4, 3, 3, 3)), weight("cb", (4,)),
        weight("fc1_w", (10, 4 * 3 * 3)), weight("fc1_b", (10,)),
        weight("fc2_w", (10, 7)), weight("fc2_b", (7,)),
    ]
    nodes = [
        helper.make_node("Conv", ["x", "cw", "cb"], ["c"], name="conv", kernel_shape=[3, 3], strides=[1, 1]),
        helper.make_node("Relu", ["c"], ["r"], name="relu"),
        helper.make_node("AveragePool", ["r"], ["p"], name="pool", kernel_shape=[2, 2], strides=[2, 2]),
        helper.make_node("Flatten", ["p"], ["f"], name="flatten", axis=1),
        helper.make_node("Dropout", ["f"], ["fd"], name="dropout"),
        helper.make_node("Gemm", ["fd", "fc1_w", "fc1_b"], ["g"], name="fc1", transB=1),
        helper.make_node("Relu", ["g"], ["gr"], name="relu_fc1"),
        helper.make_node("Identity", ["gr"], ["gi"], name="identity"),
        helper.make_node("MatMul", ["gi", "fc2_w"], ["mm"], name="fc2"),
        helper.make_node("Add", ["mm", "fc2_b"], ["scores"], name="fc2_bias"),
    ]
    save(folder, "classifier", nodes, [value("x", [1, 3, 8, 8])], [value("scores", [1, 7])], init)


def scaled_gemm_and_clip(folder):
    """Gemm with alpha and beta (OpenCV 4.6 ignores both, so no OpenCV comparison), Clip with its
    bounds as inputs (opset 11 and later), a Sub and a Div by constants."""
    init = [
        weight("w", (6, 2 * 2 * 2)), weight("b", (6,)),
        numpy_helper.from_array(np.array(0.0, np.float32), "zero"),
        numpy_helper.from_array(np.array(6.0, np.float32), "six"),
        weight("mean", (1, 2, 1, 1)),
        numpy_helper.from_array(np.array([[[2.0]], [[4.0]]], np.float32), "std"),
    ]
    nodes = [
        helper.make_node("Sub", ["x", "mean"], ["centred"], name="sub"),
        helper.make_node("Div", ["centred", "std"], ["normalised"], name="div"),
        helper.make_node("Flatten", ["normalised"], ["f"], name="flatten"),
        helper.make_node("Gemm", ["f", "w", "b"], ["g"], name="fc", transB=1, alpha=0.5, beta=2.0),
        helper.make_node("Clip", ["g", "zero", "six"], ["y"], name="relu6"),
    ]
    save(folder, "scaled_gemm_and_clip", nodes, [value("x", [1, 2, 2, 2])], [value("y", [1, 6])], init)


def exporter_patterns(folder):
    """What torch.onnx.export writes: ReLU6 as Relu then Clip, avg_pool2d's counted padding as a
    Pad before the AveragePool, a Pad before a Conv. Opset 10 (Clip and Pad with attributes), so
    OpenCV 4.6 reads it too."""
    init = [weight("w", (4, 3, 3, 3)), weight("b", (4,)), weight("w2", (2, 4, 3, 3))]
    nodes = [
        helper.make_node("Conv", ["x", "w", "b"], ["c"], name="conv", kernel_shape=[3, 3], pads=[1, 1, 1, 1]),
        helper.make_node("Relu", ["c"], ["r"], name="relu"),
        helper.make_node("Clip", ["r"], ["r6"], name="clip", min=0.0, max=6.0),
        helper.make_node("Pad", ["r6"], ["padded"], name="pad", mode="constant", pads=[0, 0, 1, 1, 0, 0, 1, 1]),
        helper.make_node("AveragePool", ["padded"], ["a"], name="avg", kernel_shape=[3, 3], strides=[2, 2]),
        helper.make_node("Pad", ["a"], ["a_padded"], name="pad2", mode="constant", pads=[0, 0, 2, 0, 0, 0, 1, 1]),
        helper.make_node("Conv", ["a_padded", "w2"], ["y"], name="conv2", kernel_shape=[3, 3]),
    ]
    save(folder, "exporter_patterns", nodes, [value("x", [1, 3, 9, 10])], [value("y", [1, 2, 6, 4])], init,
         opset=10)


def unsupported(folder):
    init = [weight("w", (2, 3, 1, 1))]
    nodes = [
        helper.make_node("Conv", ["x", "w"], ["c"], name="conv", kernel_shape=[1, 1]),
        helper.make_node("LeakyRelu", ["c"], ["y"], name="leaky_1", alpha=0.1),
    ]
    save(folder, "unsupported", nodes, [value("x", [1, 3, 4, 4])], [value("y", [1, 2, 4, 4])], init)


if __name__ == "__main__":
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for make in (segnet_block, mobile_block, classifier, scaled_gemm_and_clip, exporter_patterns, unsupported):
        make(out)
