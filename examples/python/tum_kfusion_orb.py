"""KinectFusion over a TUM RGB-D folder and ORB on its first colour image, with numpy arrays.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/tum_kfusion_orb.py <tum folder> [mesh.ply]

Reads the PNGs with Pillow (Debian: python3-pil, which scripts/bootstrap installs); a folder from
`vkslam synth` works as is.
"""
import pathlib
import sys

import numpy as np
from PIL import Image

import vkslam


def listed(folder, name):
    """The files of a TUM list (rgb.txt, depth.txt): `timestamp filename` lines."""
    lines = (folder / name).read_text().splitlines()
    return [folder / line.split()[1] for line in lines if line and not line.startswith("#")]


def main(folder, mesh_path):
    folder = pathlib.Path(folder)
    depth_files = listed(folder, "depth.txt")
    first = np.asarray(Image.open(depth_files[0]), dtype=np.uint16)
    height, width = first.shape
    config = vkslam.KinectFusionConfig(width=width, height=height, depth_units_per_metre=5000,
                                       compute_size_ratio=2)
    intrinsics = folder / "intrinsics.txt"
    if intrinsics.exists():  # fx fy cx cy width height, as `vkslam synth` writes it
        row = [l for l in intrinsics.read_text().splitlines() if not l.startswith("#")][0]
        config.fx, config.fy, config.cx, config.cy = map(float, row.split()[:4])

    context = vkslam.Context()
    print("device:", context.device["name"])
    kf = vkslam.KinectFusion(context, config)
    for path in depth_files:
        depth = np.asarray(Image.open(path), dtype=np.uint16)  # TUM: 5000 units per metre
        frame = kf.process(depth)
    print("%d frames; last tracked: %s; camera at %s m" %
          (kf.frames, frame["tracked"], np.round(kf.pose[:3, 3], 3)))
    mesh = kf.mesh()
    print("mesh: %d vertices, %d triangles" % (len(mesh["vertices"]), len(mesh["triangles"])))
    if mesh_path:
        kf.write_mesh_ply(mesh_path)
        print("wrote", mesh_path)

    grey = np.asarray(Image.open(listed(folder, "rgb.txt")[0]).convert("L"), dtype=np.uint8)
    orb = vkslam.OrbExtractor(context, grey.shape[1], grey.shape[0], nfeatures=500)
    keypoints, descriptors = orb.detect_and_compute(grey)
    print("ORB: %d keypoints, descriptors %s %s, %.2f ms on the GPU" %
          (len(keypoints), descriptors.shape, descriptors.dtype, orb.last_gpu_ms))
    strongest = max(keypoints, key=lambda k: k["response"])
    print("strongest keypoint: (%.1f, %.1f) angle %.1f" %
          (strongest["x"], strongest["y"], strongest["angle"]))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    try:
        main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
    except vkslam.Error as error:
        sys.exit("tum_kfusion_orb: %s" % error)
