"""vkslam.Network on a small ONNX graph written here with python3-onnx (a padded, strided 3x3
convolution with bias, ReLU, and a sigmoid head), against a numpy double-precision evaluation of
the same graph on fresh random inputs; int8 against that reference; and its errors.

Run from ctest, or by hand: PYTHONPATH=build/python /usr/bin/python3 -m unittest discover -s tests/python
"""
import os
import tempfile
import unittest

import numpy as np

import vkslam

try:
    import onnx
    from onnx import TensorProto, helper, numpy_helper
except ImportError:  # python3-onnx is installed by scripts/bootstrap
    onnx = None


def conv2d(x, w, b, stride, pad):
    """NCHW convolution of one image in float64: x C x H x W, w K x C x 3 x 3."""
    c, h, wd = x.shape
    xp = np.pad(x, ((0, 0), (pad, pad), (pad, pad)))
    k = w.shape[0]
    oh = (h + 2 * pad - 3) // stride + 1
    ow = (wd + 2 * pad - 3) // stride + 1
    out = np.zeros((k, oh, ow))
    for dy in range(3):
        for dx in range(3):
            patch = xp[:, dy:dy + stride * oh:stride, dx:dx + stride * ow:stride]
            out += np.einsum("kc,chw->khw", w[:, :, dy, dx], patch)
    return out + b[:, None, None]


@unittest.skipIf(onnx is None, "needs python3-onnx to write the test model")
class NetworkTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.context = vkslam.Context()
        cls.rng = np.random.default_rng()
        cls.w1 = cls.rng.uniform(-0.5, 0.5, (6, 3, 3, 3))
        cls.b1 = cls.rng.uniform(-0.5, 0.5, 6)
        cls.w2 = cls.rng.uniform(-0.5, 0.5, (2, 6, 3, 3))
        cls.b2 = cls.rng.uniform(-0.5, 0.5, 2)
        init = [numpy_helper.from_array(a.astype(np.float32), n)
                for a, n in ((cls.w1, "w1"), (cls.b1, "b1"), (cls.w2, "w2"), (cls.b2, "b2"))]
        nodes = [
            helper.make_node("Conv", ["x", "w1", "b1"], ["c1"], kernel_shape=[3, 3],
                             pads=[1, 1, 1, 1], strides=[2, 2]),
            helper.make_node("Relu", ["c1"], ["features"]),
            helper.make_node("Conv", ["features", "w2", "b2"], ["c2"], kernel_shape=[3, 3],
                             pads=[1, 1, 1, 1]),
            helper.make_node("Sigmoid", ["c2"], ["score"]),
        ]
        graph = helper.make_graph(
            nodes, "net", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 3, 15, 20])],
            [helper.make_tensor_value_info("score", TensorProto.FLOAT, [1, 2, 8, 10])], init)
        model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
        model.ir_version = 7
        cls.tmp = tempfile.TemporaryDirectory()
        cls.path = os.path.join(cls.tmp.name, "net.onnx")
        onnx.save(model, cls.path)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def tearDown(self):
        self.assertEqual(self.context.validation_messages, 0)

    def reference(self, x):
        # The weights as the file holds them (float32), the arithmetic in float64.
        w1, b1 = self.w1.astype(np.float32), self.b1.astype(np.float32)
        w2, b2 = self.w2.astype(np.float32), self.b2.astype(np.float32)
        f = np.maximum(conv2d(x[0].astype(np.float64), w1, b1, 2, 1), 0)
        return 1 / (1 + np.exp(-conv2d(f, w2, b2, 1, 1)))

    def random_input(self):
        return self.rng.uniform(-1, 1, (1, 3, 15, 20)).astype(np.float32)

    def test_shapes_and_fp32_against_numpy(self):
        net = vkslam.Network(self.context, self.path)
        self.assertEqual(net.inputs, [{"name": "x", "shape": (1, 3, 15, 20)}])
        self.assertEqual(net.outputs, [{"name": "score", "shape": (1, 2, 8, 10)}])
        self.assertEqual(net.mode_sequence, "00-00")
        for _ in range(2):
            x = self.random_input()
            out = net.run(x)
            self.assertEqual(len(out), 1)
            self.assertEqual(out[0].shape, (1, 2, 8, 10))
            self.assertEqual(out[0].dtype, np.float32)
            np.testing.assert_allclose(out[0][0], self.reference(x), rtol=0, atol=1e-5)
        self.assertGreater(net.last_gpu_ms, 0)
        layers = vkslam.Network(self.context, self.path, schedule="layer_by_layer")
        x = self.random_input()
        np.testing.assert_array_equal(layers.run([x])[0], net.run([x])[0])

    def test_int8_follows_the_reference(self):
        net = vkslam.Network(self.context, self.path, precision="int8",
                             calibration_inputs=[[self.random_input()] for _ in range(4)])
        self.assertEqual(net.precision, "int8")
        x = self.random_input()
        # Sigmoid outputs in (0, 1) at the output's 8-bit fraction: steps of 1/128 or finer,
        # after two convolutions of 8-bit weights and activations.
        error = np.abs(net.run(x)[0][0] - self.reference(x))
        self.assertLess(error.max(), 0.05)
        self.assertLess(np.sqrt(np.mean(error ** 2)), 0.015)

    def test_bad_input_raises_vkslam_error(self):
        net = vkslam.Network(self.context, self.path)
        with self.assertRaisesRegex(vkslam.Error, "input 'x' has 10 values"):
            net.run(np.zeros(10, np.float32))
        with self.assertRaisesRegex(vkslam.Error, "input has 2 tensors, the network takes 1"):
            net.run([self.random_input(), self.random_input()])
        with self.assertRaisesRegex(vkslam.Error, "not an array of numbers"):
            net.run(["text"])
        with self.assertRaisesRegex(vkslam.Error, "int8 precision needs calibration inputs"):
            vkslam.Network(self.context, self.path, precision="int8")
        with self.assertRaisesRegex(vkslam.Error, "schedule must be fused or layer_by_layer"):
            vkslam.Network(self.context, self.path, schedule="sideways")
        with self.assertRaisesRegex(vkslam.Error, "no such model file"):
            vkslam.Network(self.context, self.path + ".missing.onnx")


if __name__ == "__main__":
    unittest.main()
