#!/usr/bin/python3
"""Person IoU of a segmentation model run by vkslam (fp32 and int8) on the held-out frames.

    evaluate_person_model.py --vkslam build/bin/vkslam --data build/person_data --out DIR
                             [--model builtin:person]

Takes the test split that tools/train_person_model.py renders (`vkslam synth` seeds never used
in training), runs `vkslam segment` on every frame in fp32 and in int8 (calibrated on 20
training frames), and compares each mask with the world's own person mask at the frame's size:
person IoU pooled over all pixels (intersection and union summed over frames), the mean of
per-frame IoUs over frames that show a person, and the share of pixels where int8 and fp32
agree. Prints a table and writes DIR/person_iou.json.
"""
import argparse
import json
import os
import subprocess
import sys


def frames(data, split):
    root = os.path.join(data, split)
    out = []
    for seq in sorted(os.listdir(root)):
        for name in sorted(os.listdir(os.path.join(root, seq, "rgb"))):
            out.append((seq, name, os.path.join(root, seq, "rgb", name),
                        os.path.join(root, seq, "mask", name)))
    return out


def link_all(items, folder):
    os.makedirs(folder, exist_ok=True)
    for seq, name, rgb, _ in items:
        link = os.path.join(folder, f"{seq}_{name}")
        if not os.path.exists(link):
            os.symlink(os.path.abspath(rgb), link)


def scores(items, mask_dir, threshold=128):
    import numpy as np
    import skimage.io
    inter = union = 0
    per_frame = []
    masks = []
    for seq, name, _, gt_path in items:
        stem = os.path.splitext(f"{seq}_{name}")[0]
        pred = skimage.io.imread(os.path.join(mask_dir, stem + ".mask.png")) >= threshold
        gt = skimage.io.imread(gt_path) >= threshold
        if pred.shape != gt.shape:
            sys.exit(f"{mask_dir}: mask {stem} is {pred.shape}, the ground truth {gt.shape}")
        a = int((pred & gt).sum())
        b = int((pred | gt).sum())
        inter += a
        union += b
        if gt.any():
            per_frame.append(a / b)
        masks.append(pred)
    return inter / max(union, 1), sum(per_frame) / max(len(per_frame), 1), masks


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--vkslam", default="vkslam")
    p.add_argument("--data", required=True, help="folder with test/ and train/ as rendered")
    p.add_argument("--out", required=True)
    p.add_argument("--model", default="builtin:person")
    args = p.parse_args()
    import numpy as np

    test = frames(args.data, "test")
    # Two sequences in each kind of clothes (odd training seeds wear patterned ones).
    calibration = [f for f in frames(args.data, "train")
                   if f[0] in ("seed1", "seed2", "seed5", "seed6")][::15]
    link_all(test, os.path.join(args.out, "test_rgb"))
    link_all(calibration, os.path.join(args.out, "calibration"))
    results = {"model": args.model, "frames": len(test),
               "sequences": sorted({f[0] for f in test}), "calibration_frames": len(calibration)}
    masks = {}
    for precision in ("fp32", "int8"):
        out = os.path.join(args.out, precision)
        cmd = [args.vkslam, "segment", os.path.join(args.out, "test_rgb"), "--model", args.model,
               "--precision", precision, "--out", out]
        if precision == "int8":
            cmd += ["--calibration", os.path.join(args.out, "calibration")]
        print(" ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
        iou, frame_iou, masks[precision] = scores(test, out)
        results[precision] = {"person_iou": iou, "mean_frame_iou": frame_iou}
    agree = np.mean([np.mean(a == b) for a, b in zip(masks["fp32"], masks["int8"])])
    results["int8_fp32_pixel_agreement"] = float(agree)
    print(f"{len(test)} held-out frames, model {args.model}")
    print("| precision | person IoU | mean frame IoU |")
    print("|---|---|---|")
    for precision in ("fp32", "int8"):
        r = results[precision]
        print(f"| {precision} | {r['person_iou']:.4f} | {r['mean_frame_iou']:.4f} |")
    print(f"int8 vs fp32: {100 * agree:.2f}% of pixels agree; IoU "
          f"{100 * (results['int8']['person_iou'] - results['fp32']['person_iou']):+.2f} points")
    with open(os.path.join(args.out, "person_iou.json"), "w") as f:
        json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
