#!/usr/bin/python3
"""Train the dynamic-filtering seed's person network on `vkslam synth` frames and export ONNX.

Subcommands:
  render  --vkslam BIN --data DIR     render the train/val/test sequences (different seeds)
  train   --data DIR --out DIR        train with the seed's focal loss, test on the held-out set,
                                      export DIR/person_net.onnx and check it
  export  --checkpoint PT --data DIR --out DIR
                                      test a saved checkpoint on the held-out set and export it
"""
import argparse
import os
import subprocess
import sys

# (split, seed, frames, people, motion, action, speed, clothes, walls). Test and validation seeds
# never occur in training, so their rooms, textures and people differ from every training
# sequence. Every other training sequence dresses its people in patterned clothes (vkslam synth
# --clothes), and every other pair of seeds paints the walls plain (--walls), so that each
# clothes meets each walls in a quarter of the sequences.
def _clothes(seed):
    return "patterned" if seed % 2 == 1 else "striped"


def _walls(seed):
    return "plain" if (seed // 2) % 2 == 1 else "patchwork"


SEQUENCES = (
    [("train", s, 70, 1 + s % 5, m, "sitting" if s % 4 == 3 else "walking", 1.0 + 0.5 * (s % 3),
      _clothes(s), _walls(s))
     for s, m in zip(range(1, 19),
                     ["handheld", "xyz", "rpy", "halfsphere", "handheld", "static"] * 3)]
    # Many short sequences: more rooms, textures and people than the first 18 long ones give.
    + [("train", s, 24, 1 + s % 5, m, "sitting" if s % 4 == 3 else "walking", 1.0 + 0.5 * (s % 3),
        _clothes(s), _walls(s))
       for s, m in zip(list(range(19, 119)) + list(range(301, 419)),
                       ["handheld", "xyz", "rpy", "halfsphere", "static"] * 44)]
    + [("val", 501, 40, 3, "handheld", "walking", 1.5, "striped", "patchwork"),
       ("val", 502, 40, 2, "halfsphere", "walking", 1.0, "striped", "plain"),
       ("val", 503, 40, 3, "xyz", "walking", 1.0, "patterned", "plain")]
    + [("test", 201, 60, 3, "handheld", "walking", 1.0, "striped", "patchwork"),
       ("test", 202, 60, 4, "xyz", "walking", 1.5, "striped", "plain"),
       ("test", 203, 60, 2, "halfsphere", "sitting", 1.0, "striped", "patchwork"),
       ("test", 204, 60, 5, "rpy", "walking", 2.0, "striped", "plain"),
       ("test", 205, 60, 3, "handheld", "walking", 1.0, "patterned", "plain"),
       ("test", 206, 60, 4, "xyz", "walking", 1.5, "patterned", "patchwork"),
       ("test", 207, 60, 2, "halfsphere", "sitting", 1.0, "patterned", "plain"),
       ("test", 208, 60, 5, "rpy", "walking", 2.0, "patterned", "patchwork")]
)


def render(args):
    for split, seed, frames, people, motion, action, speed, clothes, walls in SEQUENCES:
        out = os.path.join(args.data, split, f"seed{seed}")
        if os.path.isdir(out):
            continue
        cmd = [args.vkslam, "synth", "--out", out, "--frames", str(frames), "--width", str(args.width),
               "--height", str(args.height), "--seed", str(seed), "--people", str(people),
               "--motion", motion, "--people-action", action, "--speed", str(speed),
               "--clothes", clothes, "--walls", walls, "--quiet"]
        print(" ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)



def set_determinism(seed):
    import random
    import numpy as np
    import torch
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)


def build_model(width=0.5, classes=2):
    """The seed's network (its Table 1 and Figs. 4-8), channel counts scaled by `width`."""
    import torch
    from torch import nn
    import torch.nn.functional as F

    def ch(c):
        return max(8, int(c * width / 8 + 0.5) * 8)  # as person_net_channels in C++

    class CBR6(nn.Module):  # conv + batch norm + ReLU6 (or no activation)
        def __init__(self, cin, cout, k=3, s=1, act=True):
            super().__init__()
            self.conv = nn.Conv2d(cin, cout, k, s, k // 2, bias=False)
            self.bn = nn.BatchNorm2d(cout)
            self.act = act

        def forward(self, x):
            y = self.bn(self.conv(x))
            return torch.clamp(y, 0.0, 6.0) if self.act else y  # exports as one Clip(0, 6)

    class STDCL(nn.Module):
        """Three 3x3 CBR6 in sequence (the first strided), their outputs (c/2, c/4, c/4)
        concatenated: receptive fields 3, 5, 7 (stride 1) or 3, 7, 11 (stride 2)."""
        def __init__(self, cin, cout, s):
            super().__init__()
            self.l1 = CBR6(cin, cout // 2, 3, s)
            self.l2 = CBR6(cout // 2, cout // 4)
            self.l3 = CBR6(cout // 4, cout - cout // 2 - cout // 4)

        def forward(self, x):
            a = self.l1(x)
            b = self.l2(a)
            c = self.l3(b)
            return torch.cat([a, b, c], 1)

    class AT(nn.Module):
        """Residual attention: x + x * sigmoid(BN(FC(GAP(x)))); the FC is a 1x1 convolution on
        the pooled [N, C, 1, 1] tensor, which is the same map and exports without a Flatten."""
        def __init__(self, c):
            super().__init__()
            self.fc = nn.Conv2d(c, c, 1, bias=True)
            self.bn = nn.BatchNorm2d(c)

        def forward(self, x):
            w = torch.sigmoid(self.bn(self.fc(F.adaptive_avg_pool2d(x, 1))))
            return x + x * w

    class Fusion(nn.Module):
        """Bilateral guided aggregation (BiSeNet v2) with the seed's two changes: 3x3 standard
        convolutions in place of depthwise-separable ones, and concatenation in place of the sum."""
        def __init__(self, c_detail, c_semantic, c):
            super().__init__()
            self.detail_keep = CBR6(c_detail, c, act=False)
            self.detail_down = CBR6(c_detail, c, s=2, act=False)
            self.semantic_keep = CBR6(c_semantic, c, act=False)
            self.semantic_up = CBR6(c_semantic, c, act=False)
            self.out = CBR6(2 * c, c)

        def forward(self, detail, semantic):
            up = lambda t: F.interpolate(t, scale_factor=4.0, mode="bilinear", align_corners=False)
            left = self.detail_keep(detail) * torch.sigmoid(up(self.semantic_up(semantic)))
            down = F.avg_pool2d(self.detail_down(detail), 3, 2, 1)
            right = up(down * torch.sigmoid(self.semantic_keep(semantic)))
            return self.out(torch.cat([left, right], 1))

    class PersonNet(nn.Module):
        def __init__(self):
            super().__init__()
            c1, c2, c3, c4, cf = ch(32), ch(64), ch(128), ch(256), ch(64)
            self.s1 = nn.Sequential(CBR6(3, c1, 3, 2), CBR6(c1, c1))
            self.s2 = nn.Sequential(CBR6(c1, c2, 3, 2), CBR6(c2, c2))
            self.s3 = nn.Sequential(STDCL(c2, c3, 2), STDCL(c3, c3, 1))
            self.s4 = nn.Sequential(STDCL(c3, c4, 2), STDCL(c4, c4, 1))
            self.at = AT(c4)
            self.fusion = Fusion(c2, c4, cf)
            self.classifier = nn.Conv2d(cf, classes, 1, bias=True)

        def forward(self, x):
            detail = self.s2(self.s1(x))
            semantic = self.at(self.s4(self.s3(detail)))
            logits = self.classifier(self.fusion(detail, semantic))
            return F.interpolate(logits, scale_factor=4.0, mode="bilinear", align_corners=False)

    return PersonNet()


def focal_loss(logits, target, gamma, delta):
    """The seed's eq. 3, FL(p_t) = -delta_t (1 - p_t)^gamma log(p_t), with delta_t = delta on
    person pixels and 1 - delta on background (the alpha-balanced form of the focal-loss paper;
    delta = 0.5 is the seed's single weight). With two classes the softmax probability of the
    person class is the sigmoid of the logit difference, the seed's y'."""
    import torch.nn.functional as F
    log_p = F.log_softmax(logits, 1)
    log_pt = log_p.gather(1, target.unsqueeze(1)).squeeze(1)
    pt = log_pt.exp()
    delta_t = delta * target + (1 - delta) * (1 - target)
    return (-delta_t * (1 - pt) ** gamma * log_pt).mean()


def preprocess(rgb_uint8):
    """uint8 [N, H, W, 3] RGB -> float [N, 3, H, W], (x - 127.5) / 127.5."""
    return (rgb_uint8.permute(0, 3, 1, 2).float() - 127.5) / 127.5


def load_split(data, split, height, width):
    import numpy as np
    import skimage.io
    import skimage.transform
    import torch
    images, masks = [], []
    root = os.path.join(data, split)
    for seq in sorted(os.listdir(root)):
        names = sorted(os.listdir(os.path.join(root, seq, "rgb")))
        for name in names:
            rgb = skimage.io.imread(os.path.join(root, seq, "rgb", name))[..., :3]
            mask = skimage.io.imread(os.path.join(root, seq, "mask", name))
            if rgb.shape[:2] != (height, width):
                rgb = (skimage.transform.resize(rgb, (height, width), order=1, anti_aliasing=True)
                       * 255 + 0.5).astype(np.uint8)
                mask = skimage.transform.resize(mask.astype(np.float32) / 255, (height, width),
                                                order=1, anti_aliasing=True) * 255
            images.append(rgb)
            masks.append((mask >= 128).astype(np.uint8))
    return torch.from_numpy(np.stack(images)), torch.from_numpy(np.stack(masks))


def evaluate(model, images, masks, batch=16):
    """Person IoU over all pixels of the split (intersection and union summed over frames), and
    the mean of the per-frame IoUs over frames that show a person."""
    import torch
    model.eval()
    inter = union = 0
    per_frame = []
    with torch.no_grad():
        for i in range(0, len(images), batch):
            pred = model(preprocess(images[i:i + batch])).argmax(1)
            gt = masks[i:i + batch].long()
            for p, g in zip(pred, gt):
                a = int(((p == 1) & (g == 1)).sum())
                b = int(((p == 1) | (g == 1)).sum())
                inter += a
                union += b
                if int(g.sum()) > 0:
                    per_frame.append(a / b)
    return inter / max(union, 1), sum(per_frame) / max(len(per_frame), 1)


def augment(images, masks, generator, crop_h, crop_w):
    """Random crops (at the frame's scale, so people keep their size in pixels), horizontal flips
    and per-image brightness/contrast jitter (uint8 in, float out)."""
    import torch
    h, w = images.shape[1:3]
    crops_x, crops_y = [], []
    for image, mask in zip(images, masks):
        top = int(torch.randint(0, h - crop_h + 1, (1,), generator=generator))
        left = int(torch.randint(0, w - crop_w + 1, (1,), generator=generator))
        crops_x.append(image[top:top + crop_h, left:left + crop_w])
        crops_y.append(mask[top:top + crop_h, left:left + crop_w])
    x = preprocess(torch.stack(crops_x))
    y = torch.stack(crops_y).long()
    flip = torch.rand(len(x), generator=generator) < 0.5
    x[flip] = x[flip].flip(-1)
    y[flip] = y[flip].flip(-1)
    gain = 1 + 0.3 * (torch.rand(len(x), 1, 1, 1, generator=generator) - 0.5)
    shift = 0.2 * (torch.rand(len(x), 3, 1, 1, generator=generator) - 0.5)
    return (x * gain + shift).clamp(-1, 1), y


def log(path, text):
    print(text, flush=True)
    with open(path, "a") as f:
        f.write(text + "\n")


def train(args):
    import time
    import torch
    torch.set_num_threads(args.threads)
    set_determinism(args.seed)
    os.makedirs(args.out, exist_ok=True)
    log_path = os.path.join(args.out, "training_log.txt")
    log(log_path, "command: /usr/bin/python3 " + " ".join(sys.argv))
    t0 = time.time()
    train_x, train_y = load_split(args.data, "train", args.height, args.width)
    val_x, val_y = load_split(args.data, "val", args.height, args.width)
    log(log_path, f"data: {len(train_x)} train, {len(val_x)} val frames at {args.height}x{args.width}, "
        f"person pixels {float(train_y.float().mean()):.3f} of train")
    model = build_model(args.width_multiplier)
    params = sum(p.numel() for p in model.parameters())
    log(log_path, f"training on random {args.crop_height}x{args.crop_width} crops, batch {args.batch}, "
        f"focal loss gamma={args.gamma} delta={args.delta}, Adam one-cycle max lr {args.lr}")
    log(log_path, f"model: width multiplier {args.width_multiplier}, {params} parameters")
    opt = torch.optim.Adam(model.parameters(), lr=args.lr, weight_decay=1e-5)
    steps_per_epoch = len(train_x) // args.batch
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=args.lr, epochs=args.epochs,
                                                steps_per_epoch=steps_per_epoch, pct_start=0.15)
    gen = torch.Generator().manual_seed(args.seed)
    best = -1.0
    for epoch in range(args.epochs):
        model.train()
        order = torch.randperm(len(train_x), generator=gen)
        total = 0.0
        for step in range(steps_per_epoch):
            idx = order[step * args.batch:(step + 1) * args.batch]
            x, y = augment(train_x[idx], train_y[idx], gen, args.crop_height, args.crop_width)
            loss = focal_loss(model(x), y, args.gamma, args.delta)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss)
            if step % 20 == 0:
                print(f"  epoch {epoch + 1} step {step}/{steps_per_epoch} loss {float(loss):.5f} "
                      f"t={time.time() - t0:.0f}s", flush=True)
        val_iou, val_frame_iou = evaluate(model, val_x, val_y)
        log(log_path, f"epoch {epoch + 1}/{args.epochs} focal_loss={total / steps_per_epoch:.5f} "
            f"val_person_iou={val_iou:.4f} val_mean_frame_iou={val_frame_iou:.4f} "
            f"elapsed_s={time.time() - t0:.0f}")
        if val_iou > best:
            best = val_iou
            torch.save(model.state_dict(), os.path.join(args.out, "person_net.pt"))
    model.load_state_dict(torch.load(os.path.join(args.out, "person_net.pt")))
    del train_x, train_y
    test_x, test_y = load_split(args.data, "test", args.height, args.width)
    test_iou, test_frame_iou = evaluate(model, test_x, test_y)
    log(log_path, f"best val_person_iou={best:.4f}; held-out test ({len(test_x)} frames, seeds "
        f"{sorted({s[1] for s in SEQUENCES if s[0] == 'test'})}): person_iou={test_iou:.4f} "
        f"mean_frame_iou={test_frame_iou:.4f}")
    log(log_path, f"training time: {time.time() - t0:.0f} s")
    export(model, args, test_x[::60], log_path)


def test_and_export(args):
    """Evaluates a saved checkpoint on the held-out test split and exports it."""
    import torch
    torch.set_num_threads(args.threads)
    set_determinism(args.seed)
    log_path = os.path.join(args.out, "training_log.txt")
    log(log_path, "command: /usr/bin/python3 " + " ".join(sys.argv))
    model = build_model(args.width_multiplier)
    model.load_state_dict(torch.load(args.checkpoint))
    test_x, test_y = load_split(args.data, "test", args.height, args.width)
    test_iou, test_frame_iou = evaluate(model, test_x, test_y)
    log(log_path, f"{args.checkpoint} on the held-out test ({len(test_x)} frames at {args.height}x{args.width}, "
        f"seeds {sorted({s[1] for s in SEQUENCES if s[0] == 'test'})}): person_iou={test_iou:.4f} "
        f"mean_frame_iou={test_frame_iou:.4f}")
    export(model, args, test_x[::60], log_path)


def simplify_onnx(model):
    """Rewrites torch's export onto the runtime's operator list: Constant nodes become
    initializers, and each Pad feeding an AveragePool (torch's form of count_include_pad) becomes
    the AveragePool's own pads with count_include_pad = 1."""
    import onnx
    from onnx import helper, numpy_helper
    graph = model.graph
    for node in [n for n in graph.node if n.op_type == "Constant"]:
        value = next(a.t for a in node.attribute if a.name == "value")
        value.name = node.output[0]
        graph.initializer.append(value)
        graph.node.remove(node)
    inits = {t.name: t for t in graph.initializer}
    consumers = {}
    for node in graph.node:
        for name in node.input:
            consumers.setdefault(name, []).append(node)
    for pad in [n for n in graph.node if n.op_type == "Pad"]:
        users = consumers.get(pad.output[0], [])
        mode = next((helper.get_attribute_value(a) for a in pad.attribute if a.name == "mode"),
                    b"constant")
        pads = numpy_helper.to_array(inits[pad.input[1]]).tolist()
        value = numpy_helper.to_array(inits[pad.input[2]]).item() if len(pad.input) > 2 and pad.input[2] else 0.0
        if (len(users) != 1 or users[0].op_type != "AveragePool" or mode != b"constant" or value != 0.0
                or pads[0:2] != [0, 0] or pads[4:6] != [0, 0]):
            raise SystemExit(f"unexpected Pad node {pad.name}")
        pool = users[0]
        old = next((helper.get_attribute_value(a) for a in pool.attribute if a.name == "pads"), [0, 0, 0, 0])
        keep = [a for a in pool.attribute if a.name not in ("pads", "count_include_pad")]
        del pool.attribute[:]
        pool.attribute.extend(keep)
        pool.attribute.extend([
            helper.make_attribute("pads", [pads[2] + old[0], pads[3] + old[1], pads[6] + old[2], pads[7] + old[3]]),
            helper.make_attribute("count_include_pad", 1)])
        pool.input[0] = pad.input[0]
        graph.node.remove(pad)
    used = {name for n in graph.node for name in n.input}
    for t in [t for t in graph.initializer if t.name not in used]:
        graph.initializer.remove(t)
    return model


def opencv_copy(model):
    """OpenCV 4.6's dnn reads Clip only in its opset-6 form (min and max as attributes): a copy
    with Clip rewritten so, for checking against OpenCV. Not a valid opset-11 model."""
    import copy
    from onnx import helper, numpy_helper
    model = copy.deepcopy(model)
    inits = {t.name: t for t in model.graph.initializer}
    for node in model.graph.node:
        if node.op_type == "Clip" and len(node.input) > 1:
            lo = float(numpy_helper.to_array(inits[node.input[1]]))
            hi = float(numpy_helper.to_array(inits[node.input[2]]))
            del node.input[1:]
            node.attribute.extend([helper.make_attribute("min", lo), helper.make_attribute("max", hi)])
    return model


def export(model, args, sample_images, log_path):
    import numpy as np
    import onnx
    import torch
    model.eval()
    path = os.path.join(args.out, "person_net.onnx")
    dummy = torch.zeros(1, 3, args.height, args.width)
    torch.onnx.export(model, dummy, path, opset_version=args.opset, input_names=["image"],
                      output_names=["logits"], do_constant_folding=True)
    m = simplify_onnx(onnx.load(path))
    onnx.checker.check_model(m)
    onnx.save(m, path)
    ops = sorted({n.op_type for n in m.graph.node})
    log(log_path, f"onnx: opset {args.opset}, {os.path.getsize(path)} bytes, {len(m.graph.node)} nodes, "
        f"ops {ops}")
    x = preprocess(sample_images)
    with torch.no_grad():
        ref = model(x).numpy()
    try:
        import cv2
    except ImportError:
        log(log_path, "opencv check: skipped (python3-opencv not installed)")
        return
    net = cv2.dnn.readNetFromONNX(opencv_copy(m).SerializeToString())
    worst = 0.0
    agree = []
    for i in range(len(x)):
        net.setInput(x[i:i + 1].numpy())
        out = net.forward()
        worst = max(worst, float(np.abs(out - ref[i:i + 1]).max() / np.abs(ref[i:i + 1]).max()))
        agree.append(float((out.argmax(1) == ref[i:i + 1].argmax(1)).mean()))
    log(log_path, f"opencv {cv2.__version__} dnn vs torch on {len(x)} test frames: max |diff| / max |logit| "
        f"= {worst:.2e}, argmax agreement {min(agree):.6f} (worst frame)")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("render")
    p.add_argument("--vkslam", default="vkslam")
    p.add_argument("--data", required=True)
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--height", type=int, default=192)
    p = sub.add_parser("train")
    p.add_argument("--data", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--height", type=int, default=192)
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--crop-height", type=int, default=96, help="training crop (multiple of 16)")
    p.add_argument("--crop-width", type=int, default=160)
    p.add_argument("--width-multiplier", type=float, default=0.5)
    p.add_argument("--epochs", type=int, default=20)
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--lr", type=float, default=3e-3)
    p.add_argument("--gamma", type=float, default=2.0, help="focal loss regulatory factor")
    p.add_argument("--delta", type=float, default=0.5, help="focal loss weight of person pixels (background: 1 - delta)")
    p.add_argument("--seed", type=int, default=5)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--opset", type=int, default=11)
    p = sub.add_parser("export")
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--data", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--height", type=int, default=192)
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--width-multiplier", type=float, default=0.5)
    p.add_argument("--seed", type=int, default=5)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--opset", type=int, default=11)
    args = parser.parse_args()
    if args.command == "render":
        render(args)
    elif args.command == "train":
        train(args)
    else:
        test_and_export(args)


if __name__ == "__main__":
    main()
