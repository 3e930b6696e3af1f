"""The Python module against references computed here: FAST's segment test for the ORB keypoints,
the input geometry for KinectFusion's raycast and mesh, and the C++ API's own error messages.

Run from ctest, or by hand: PYTHONPATH=build/python /usr/bin/python3 -m unittest discover -s tests/python
"""
import os
import tempfile
import unittest

import numpy as np

import vkslam

# FAST's Bresenham circle of radius 3, in order (dx, dy).
CIRCLE = [(0, -3), (1, -3), (2, -2), (3, -1), (3, 0), (3, 1), (2, 2), (1, 3),
          (0, 3), (-1, 3), (-2, 2), (-3, 1), (-3, 0), (-3, -1), (-2, -2), (-1, -3)]


def is_fast_corner(image, x, y, threshold):
    """FAST-9: 9 contiguous circle pixels all brighter than p + t or all darker than p - t."""
    p = int(image[y, x])
    ring = [int(image[y + dy, x + dx]) for dx, dy in CIRCLE]
    for sign in (1, -1):
        flags = [sign * (v - p) > threshold for v in ring]
        run = 0
        for flag in flags + flags:
            run = run + 1 if flag else 0
            if run >= 9:
                return True
    return False


def textured_image(width, height, seed):
    """Blocks of random grey levels, smoothed a little: many corners, all away from noise."""
    rng = np.random.default_rng(seed)
    blocks = rng.integers(0, 256, size=(height // 8 + 1, width // 8 + 1))
    image = np.kron(blocks, np.ones((8, 8)))[:height, :width]
    image = image + rng.normal(0, 4, size=image.shape)
    return np.clip(image, 0, 255).astype(np.uint8)


class ContextTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.context = vkslam.Context()

    def test_device_and_shaders(self):
        device = self.context.device
        self.assertTrue(device["usable"])
        self.assertIn(device["index"], [d["index"] for d in vkslam.list_devices()])
        self.assertTrue(os.path.isfile(os.path.join(vkslam.shader_dir(), "orb", "rbrief.spv")))

    def test_a_missing_device_is_a_vkslam_error(self):
        with self.assertRaises(vkslam.Error) as raised:
            vkslam.Context(device="no such device 1234")
        self.assertIsInstance(raised.exception, RuntimeError)
        self.assertIn("no such device 1234", str(raised.exception))


class OrbExtractorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.context = vkslam.Context()
        cls.width, cls.height = 200, 150
        cls.orb = vkslam.OrbExtractor(cls.context, cls.width, cls.height, nfeatures=300)

    def tearDown(self):
        self.assertEqual(self.context.validation_messages, 0)

    def test_level0_keypoints_pass_fasts_segment_test(self):
        image = textured_image(self.width, self.height, seed=7)
        keypoints, descriptors = self.orb.detect_and_compute(image)
        self.assertGreater(len(keypoints), 50)
        self.assertLessEqual(len(keypoints), 300)
        self.assertEqual(descriptors.shape, (len(keypoints), 32))
        self.assertEqual(descriptors.dtype, np.uint8)
        level0 = [k for k in keypoints if k["octave"] == 0]
        self.assertGreater(len(level0), 10)
        for k in level0:
            x, y = k["x"], k["y"]
            self.assertEqual((x, y), (round(x), round(y)))  # level 0: integer positions
            self.assertTrue(is_fast_corner(image, int(x), int(y), 20), k)
            self.assertEqual(k["size"], 31.0)
            self.assertTrue(0 <= k["angle"] < 360, k)
        for k in keypoints:
            self.assertTrue(0 <= k["octave"] < 8)
            self.assertTrue(0 <= k["x"] < self.width and 0 <= k["y"] < self.height, k)
        # A uniform image has no corners at all.
        none, empty = self.orb.detect_and_compute(np.full((self.height, self.width), 90, np.uint8))
        self.assertEqual((len(none), empty.shape), (0, (0, 32)))

    def test_strides_and_channels_do_not_change_the_result(self):
        image = textured_image(self.width, self.height, seed=11)
        expected, expected_descriptors = self.orb.detect_and_compute(image)
        transposed = np.ascontiguousarray(image.T).T  # Fortran order: a copy must be made
        self.assertFalse(transposed.flags["C_CONTIGUOUS"])
        keypoints, descriptors = self.orb.detect_and_compute(transposed)
        self.assertEqual(keypoints, expected)
        np.testing.assert_array_equal(descriptors, expected_descriptors)
        bgr = np.repeat(image[:, :, None], 3, axis=2)  # grey as BGR converts back exactly
        keypoints, descriptors = self.orb.detect_and_compute(bgr)
        self.assertEqual(keypoints, expected)
        np.testing.assert_array_equal(descriptors, expected_descriptors)

    def test_compute_describes_given_keypoints_as_detection_did(self):
        image = textured_image(self.width, self.height, seed=3)
        keypoints, descriptors = self.orb.detect_and_compute(image)
        kept, described = self.orb.compute(image, keypoints)
        self.assertEqual(len(kept), len(keypoints))
        np.testing.assert_array_equal(described, descriptors)
        # A keypoint at the very corner cannot be described and is dropped, as cv2.ORB drops it.
        kept, described = self.orb.compute(image, [{"x": 1.0, "y": 1.0}] + keypoints[:5])
        self.assertEqual(len(kept), 5)
        np.testing.assert_array_equal(described, descriptors[:5])

    def test_graphs_report_their_nodes(self):
        self.orb.detect_and_compute(textured_image(self.width, self.height, seed=5))
        graphs = self.orb.graphs()
        self.assertEqual(len(graphs), 2)
        kernels = {n["kernel"] for g in graphs for n in g["nodes"]}
        self.assertIn("orb/rbrief", kernels)
        self.assertTrue(all(g["runs"] >= 1 for g in graphs))
        indirect = {n["kernel"] for g in graphs for n in g["nodes"] if n["indirect"]}
        self.assertEqual(indirect, {"orb/harris", "orb/orient"})

    def test_errors_carry_the_libraries_messages(self):
        with self.assertRaises(vkslam.Error) as raised:
            self.orb.detect_and_compute(np.zeros((self.height, self.width), np.float32))
        self.assertEqual(str(raised.exception),
                         "OrbExtractor.detect_and_compute: image: dtype must be uint8, got float32")
        with self.assertRaises(vkslam.Error) as raised:
            self.orb.detect_and_compute(np.zeros((10, 12), np.uint8))
        self.assertEqual(str(raised.exception),
                         "OrbExtractor: the image is 12x10, expected 200x150")
        with self.assertRaises(vkslam.Error) as raised:
            vkslam.OrbExtractor(self.context, 64, 64, nlevels=0)
        self.assertEqual(str(raised.exception),
                         "ORB parameters: nlevels 0 is out of range (1..32)")


class KinectFusionTest(unittest.TestCase):
    """A static camera 1 m in front of a wall with a box 0.2 m proud of it."""
    width, height = 64, 48

    @classmethod
    def setUpClass(cls):
        cls.context = vkslam.Context()
        depth = np.full((cls.height, cls.width), 1.0, np.float32)
        depth[14:34, 20:44] = 0.8
        depth[:, :2] = 0  # no data along one edge
        cls.depth_m = depth

    def tearDown(self):
        self.assertEqual(self.context.validation_messages, 0)

    def config(self, **kwargs):
        return vkslam.KinectFusionConfig(
            width=self.width, height=self.height, fx=50.0, fy=50.0, cx=31.5, cy=23.5,
            volume_resolution=64, volume_size_m=2.0, integration_rate=1, rendering_rate=1,
            **kwargs)

    def test_a_static_camera_maps_the_wall_where_it_is(self):
        kf = vkslam.KinectFusion(self.context, self.config())
        initial = kf.initial_pose
        np.testing.assert_allclose(initial[:3, 3], [1.0, 1.0, 0.0])
        for _ in range(4):
            frame = kf.process(self.depth_m)
        self.assertEqual(kf.frames, 4)
        self.assertEqual(frame["frame"], 3)
        self.assertTrue(frame["integrated"])
        self.assertEqual(frame["pose"].shape, (4, 4))
        self.assertEqual(frame["pose"].dtype, np.float64)
        np.testing.assert_allclose(kf.pose, initial, atol=2e-3)

        raycast = kf.raycast_depth(initial)
        self.assertEqual((raycast.shape, raycast.dtype), ((48, 64), np.float32))
        seen = (raycast > 0) & (self.depth_m > 0)
        self.assertGreater(seen.mean(), 0.8)
        voxel = 2.0 / 64
        errors = np.abs(raycast[seen] - self.depth_m[seen])
        self.assertLess(np.median(errors), voxel / 2)

        mesh = kf.mesh()
        vertices = mesh["vertices"]
        self.assertGreater(len(vertices), 200)
        self.assertEqual(mesh["normals"].shape, vertices.shape)
        self.assertEqual(mesh["triangles"].shape[1], 3)
        self.assertLess(mesh["triangles"].max(), len(vertices))
        # Every surface point lies on the wall (z = 1) or the box's front (z = 0.8) or its sides.
        z = vertices[:, 2]
        self.assertTrue(np.all((z > 0.8 - 2 * voxel) & (z < 1.0 + 2 * voxel)), (z.min(), z.max()))
        on_wall = np.abs(z - 1.0) < voxel
        on_box = np.abs(z - 0.8) < voxel
        self.assertGreater(on_wall.mean() + on_box.mean(), 0.6)

        render = kf.render_volume()
        self.assertEqual((render.shape, render.dtype), ((48, 64, 3), np.uint8))
        self.assertGreater(render.max(), 0)
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "mesh.ply")
            kf.write_mesh_ply(path)
            with open(path, "rb") as ply:
                self.assertIn(b"element vertex %d\n" % len(vertices), ply.read(400))

    def test_uint16_millimetres_equal_float_metres(self):
        metres = vkslam.KinectFusion(self.context, self.config())
        millimetres = vkslam.KinectFusion(self.context, self.config(depth_units_per_metre=1000))
        depth_mm = np.round(self.depth_m * 1000).astype(np.uint16)
        for _ in range(3):
            a = metres.process(self.depth_m)
            b = millimetres.process(depth_mm)
        np.testing.assert_array_equal(a["pose"], b["pose"])
        np.testing.assert_array_equal(metres.raycast_depth(metres.pose),
                                      millimetres.raycast_depth(millimetres.pose))

    def test_known_poses_map_without_tracking(self):
        kf = vkslam.KinectFusion(self.context, self.config())
        pose = kf.initial_pose.copy()
        pose[0, 3] += 0.05
        frame = kf.process(self.depth_m, pose=pose)
        self.assertTrue(frame["tracked"])
        np.testing.assert_allclose(frame["pose"], pose, atol=1e-6)
        graphs = kf.graphs()
        self.assertTrue(any(g["runs"] == 1 and g["nodes"] for g in graphs))

    def test_errors_carry_the_libraries_messages(self):
        kf = vkslam.KinectFusion(self.context, self.config())
        cases = [
            (lambda: kf.process(self.depth_m.astype(np.float64)),
             "KinectFusion.process: depth: dtype must be uint16 or float32, got float64"),
            (lambda: kf.process(np.zeros((10, 10), np.float32)),
             "KinectFusion: frame 0 is 10x10, expected 64x48"),
            (lambda: kf.process(self.depth_m, pose=np.eye(3)),
             "KinectFusion.process: pose: expected a 4x4 array"),
            (lambda: kf.process(self.depth_m, pose=2 * np.eye(4)),
             "KinectFusion: frame 0: the pose: the upper-left 3x3 is not a rotation "
             "(orthonormal, determinant 1)"),
            (lambda: vkslam.KinectFusion(self.context, self.config(mu_m=-1.0)),
             "--mu must be positive"),
            (lambda: vkslam.KinectFusionConfig(volume_resolutoin=64),
             "KinectFusionConfig: no parameter 'volume_resolutoin'"),
        ]
        for call, message in cases:
            with self.assertRaises(vkslam.Error) as raised:
                call()
            self.assertEqual(str(raised.exception), message)
        self.assertEqual(kf.frames, 0)


if __name__ == "__main__":
    unittest.main()
