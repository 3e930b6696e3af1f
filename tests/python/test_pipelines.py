"""vkslam.Segmenter, vkslam.DynamicFilter and vkslam.FastSlam against references computed here:
the synthetic world's own person masks (frames from `vkslam synth`), a numpy implementation of the
dynamic-filtering seed's eq. 4-6, and the RMSE of the returned poses against the ground truth.

Run from ctest, or by hand: PYTHONPATH=build/python /usr/bin/python3 -m unittest discover -s tests/python
"""
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np
from skimage import io

import vkslam


def vkslam_binary():
    """The vkslam command: VKSLAM_BIN (ctest sets it), else bin/ beside the build's python/."""
    path = os.environ.get("VKSLAM_BIN")
    if path:
        return path
    return os.path.join(os.path.dirname(os.path.abspath(vkslam.__file__)), "..", "bin", "vkslam")


def mask_i(person, threshold):
    """maskI at the person map's own size: probability above the threshold (uint8: nonzero)."""
    if person.dtype == np.uint8:
        return (person > 0).astype(np.float64)
    return (person.astype(np.float64) > threshold).astype(np.float64)


def mean_filter(mask, kw, kh):
    """Eq. 4: the kw x kh mean, the window from kw//2 before the pixel, clipped to the image."""
    h, w = mask.shape
    integral = np.zeros((h + 1, w + 1))
    integral[1:, 1:] = mask.cumsum(0).cumsum(1)
    ys, xs = np.arange(h), np.arange(w)
    y0 = np.clip(ys - kh // 2, 0, h)
    y1 = np.clip(ys - kh // 2 + kh, 0, h)
    x0 = np.clip(xs - kw // 2, 0, w)
    x1 = np.clip(xs - kw // 2 + kw, 0, w)
    total = (integral[y1][:, x1] - integral[y0][:, x1] - integral[y1][:, x0] + integral[y0][:, x0])
    count = np.outer(y1 - y0, x1 - x0)
    return total / count


def random_person(rng, h, w):
    person = rng.uniform(0, 0.45, size=(h, w)).astype(np.float32)
    for _ in range(3):
        y, x, r = rng.integers(0, h), rng.integers(0, w), rng.integers(2, 7)
        person[max(0, y - r):y + r, max(0, x - r):x + r] += 0.5
    return person


class DynamicFilterTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.context = vkslam.Context()

    def tearDown(self):
        self.assertEqual(self.context.validation_messages, 0)

    def check(self, person, depth_m, out_depth, out_mask, kw, kh, beta, threshold=0.5):
        mean = mean_filter(mask_i(person, threshold), kw, kh)
        decided = np.abs(mean - beta) > 1e-6  # a tie with beta within float rounding: either
        expected = mean > beta
        self.assertEqual(out_mask.dtype, np.uint8)
        self.assertEqual(out_depth.dtype, np.float32)
        self.assertTrue(set(np.unique(out_mask)) <= {0, 255})
        np.testing.assert_array_equal((out_mask == 255)[decided], expected[decided])
        self.assertGreater(expected.sum(), 0)
        self.assertLess(expected.sum(), expected.size)
        np.testing.assert_allclose(out_depth, np.where(out_mask == 255, 0, depth_m), atol=1e-6)

    def test_float_probability_and_metres_match_equations_4_to_6(self):
        rng = np.random.default_rng(21)
        h, w = 48, 64
        f = vkslam.DynamicFilter(self.context, w, h, w, h, kernel_width=11, kernel_height=7,
                                 beta=0.15)
        person = random_person(rng, h, w)
        depth = rng.uniform(0.3, 5.0, size=(h, w)).astype(np.float32)
        out_depth, out_mask = f.apply(person, depth)
        self.check(person, depth, out_depth, out_mask, 11, 7, 0.15)

    def test_uint8_mask_and_raw_depth_match_equations_4_to_6(self):
        rng = np.random.default_rng(22)
        h, w = 40, 56
        f = vkslam.DynamicFilter(self.context, w, h, w, h, kernel_width=5, kernel_height=5,
                                 depth_units_per_metre=5000)
        mask = np.where(random_person(rng, h, w) > 0.5, 255, 0).astype(np.uint8)
        raw = rng.integers(0, 30000, size=(h, w)).astype(np.uint16)
        raw[:6, :6] = 0
        out_depth, out_mask = f.apply(mask, raw)
        self.check(mask, raw.astype(np.float64) / 5000, out_depth, out_mask, 5, 5, 0.1)

    def test_bad_input_raises_vkslam_error(self):
        f = vkslam.DynamicFilter(self.context, 8, 8, 16, 16)
        with self.assertRaisesRegex(vkslam.Error, "depth"):
            f.apply(np.zeros((8, 8), np.float32), np.zeros((16, 16), np.float64))
        with self.assertRaisesRegex(vkslam.Error, "person"):
            f.apply(np.zeros((9, 8), np.float32), np.zeros((16, 16), np.float32))
        with self.assertRaisesRegex(vkslam.Error, "beta"):
            vkslam.DynamicFilter(self.context, 8, 8, 8, 8, beta=2.0)


@unittest.skipUnless(os.path.isfile(vkslam_binary()), "needs the vkslam command (VKSLAM_BIN)")
class SegmenterTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.context = vkslam.Context()
        cls.tmp = tempfile.TemporaryDirectory()
        seq = os.path.join(cls.tmp.name, "seq")
        subprocess.run([vkslam_binary(), "synth", "--out", seq, "--frames", "1", "--width", "320",
                        "--height", "240", "--people", "2", "--motion", "static", "--seed", "7",
                        "--quiet"], check=True, stdout=subprocess.DEVNULL)
        name = sorted(os.listdir(os.path.join(seq, "rgb")))[0]
        rgb = io.imread(os.path.join(seq, "rgb", name))[:, :, :3]
        cls.bgr = np.ascontiguousarray(rgb[:, :, ::-1])  # the binding takes OpenCV's BGR order
        cls.truth = io.imread(os.path.join(seq, "mask", name)) > 0

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def tearDown(self):
        self.assertEqual(self.context.validation_messages, 0)

    def check_people(self, segmenter, bound):
        out = segmenter.segment(self.bgr)
        self.assertEqual(out["classes"].shape, (240, 320))
        self.assertEqual(out["classes"].dtype, np.uint8)
        p = out["person_probability"]
        self.assertEqual(p.dtype, np.float32)
        self.assertEqual(p.shape, (240, 320))
        self.assertTrue(0 <= p.min() and p.max() <= 1)
        np.testing.assert_array_equal(out["person_mask"] == 255, p > 0.5)
        self.assertGreater(self.truth.sum(), 0)
        mask = out["person_mask"] > 0
        iou = (mask & self.truth).sum() / (mask | self.truth).sum()
        self.assertGreater(iou, bound)  # loose: a broken import or channel order gives near 0

    def test_person_network_finds_the_synthetic_people(self):
        s = vkslam.Segmenter(self.context, "builtin:person")
        self.assertTrue(s.has_person)
        self.assertEqual((s.input_width, s.input_height), (160, 96))
        self.check_people(s, 0.4)

    def test_int8_finds_them_too(self):
        s = vkslam.Segmenter(self.context, "builtin:person", precision="int8",
                             calibration_images=[self.bgr])
        self.assertEqual(s.precision, "int8")
        self.check_people(s, 0.3)

    def test_bad_input_raises_vkslam_error(self):
        with self.assertRaisesRegex(vkslam.Error, "builtin:nobody"):
            vkslam.Segmenter(self.context, "builtin:nobody")
        with self.assertRaisesRegex(vkslam.Error, "calibration"):
            vkslam.Segmenter(self.context, "builtin:person", precision="int8")
        with self.assertRaisesRegex(vkslam.Error, "fp16"):
            vkslam.Segmenter(self.context, "builtin:person", precision="fp16")
        s = vkslam.Segmenter(self.context, "builtin:person")
        with self.assertRaisesRegex(vkslam.Error, "dtype"):
            s.segment(np.zeros((10, 10, 3), np.float32))


class FastSlamTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.context = vkslam.Context()

    def test_episode_follows_the_ground_truth(self):
        e = vkslam.FastSlam(self.context, particles=64, steps=60).run()
        est, truth = e["trajectory"], e["ground_truth"]
        self.assertEqual(est.shape, (61, 3))
        self.assertEqual(truth.shape, (61, 3))
        self.assertEqual(est.dtype, np.float64)
        np.testing.assert_array_equal(est[0], truth[0])
        rmse = math.sqrt(np.mean(np.sum((est[:, :2] - truth[:, :2]) ** 2, axis=1)))
        self.assertAlmostEqual(e["rmse_m"], rmse, places=9)
        travelled = np.sum(np.hypot(*np.diff(truth[:, :2], axis=0).T))
        self.assertAlmostEqual(travelled, 60 * 0.04, delta=0.1)
        self.assertLess(rmse, 0.05 * travelled)
        self.assertTrue(np.all(np.abs(est[:, 2]) <= math.pi + 1e-12))
        self.assertEqual(len(e["mean_block_ms"]), 6)
        self.assertAlmostEqual(sum(e["mean_block_ms"].values()), e["mean_step_ms"], places=6)
        self.assertEqual(self.context.validation_messages, 0)

    def test_bad_parameters_raise_vkslam_error(self):
        with self.assertRaisesRegex(vkslam.Error, "particles"):
            vkslam.FastSlam(self.context, particles=0)
        with self.assertRaisesRegex(vkslam.Error, "mode"):
            vkslam.FastSlam(self.context, mode="lidar")


if __name__ == "__main__":
    unittest.main()
