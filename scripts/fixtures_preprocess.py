#!/usr/bin/python3
"""Writes tests/fixtures/clip/{images,preprocess}/: references from Pillow 9.4 (Debian python3-pil) + numpy.

images/     small PNG/BMP/JPEG files in several modes (L, LA, RGBA, P, RGB) and Pillow's
            `Image.open(f).convert("RGB")` of each as raw interleaved uint8 (`*.rgb`).
preprocess/ deterministic test images of odd sizes (`src_WxH.png`) and CLIP's preprocessing of each
            before normalisation (`out_WxH.png`, 224x224 RGB), plus `cases.json` with the intermediate
            sizes and a sample of the normalised floats, and `sweep.json`: the CRC-32 of the crop for
            48 more sizes of images given by a formula the C++ test computes too.

CLIP's transform is torchvision Compose([Resize(224, BICUBIC), CenterCrop(224), ToTensor(), Normalize]).
torchvision is not installed, so its size arithmetic is reproduced here from its source:
  Resize(224):   short side -> 224, long side -> int(224 * long / short) (truncation, Python float division);
                 the image is returned unchanged when the short side already is 224 (Pillow copies too);
                 the resampling itself is PIL's Image.resize(size, Image.BICUBIC) (no reducing_gap).
  CenterCrop:    top = int(round((h - 224) / 2.0)), left = int(round((w - 224) / 2.0)) (round half to even).
  ToTensor:      float32(u8) / 255;  Normalize: (x - mean) / std, both in float32.
Run: /usr/bin/python3 scripts/fixtures_preprocess.py
"""
import json
import os
import zlib

import numpy as np
from PIL import Image

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures", "clip")
SIZE = 224
MEAN = np.array([0.48145466, 0.4578275, 0.40821073], dtype=np.float32)
STD = np.array([0.26862954, 0.26130258, 0.27577711], dtype=np.float32)


def pattern(w, h, seed, noise):
    """Smooth gradients, a hard-edged disc and stripes (overshoot and clipping in bicubic), plus some noise."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    u, v = x / max(w - 1, 1), y / max(h - 1, 1)
    r = 255 * u
    g = 255 * (0.5 + 0.5 * np.sin(6.0 * v + 3.0 * u))
    b = 255 * v * (1 - u)
    disc = (u - 0.6) ** 2 + (v - 0.4) ** 2 < 0.05
    stripes = (np.floor(x / 3) + np.floor(y / 5)) % 2 == 0
    img = np.stack([r, g, b], axis=-1)
    img[disc] = [255, 255, 255]
    img[stripes & (u < 0.25)] = [0, 0, 0]
    if noise:
        img += np.random.RandomState(seed).randint(-16, 17, size=img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def resized_size(w, h):
    short, long = (w, h) if w <= h else (h, w)
    new_short, new_long = SIZE, int(SIZE * long / short)
    return (new_short, new_long) if w <= h else (new_long, new_short)


def clip_uint8(img):
    w, h = img.size
    rw, rh = resized_size(w, h)
    if (rw, rh) != (w, h):
        img = img.resize((rw, rh), Image.BICUBIC)
    top = int(round((rh - SIZE) / 2.0))
    left = int(round((rw - SIZE) / 2.0))
    out = img.crop((left, top, left + SIZE, top + SIZE))
    return out, (rw, rh), (left, top)


def normalized(u8):
    x = u8.astype(np.float32) / np.float32(255)
    return ((x - MEAN) / STD).transpose(2, 0, 1)  # HWC -> CHW like ToTensor


def write_preprocess():
    out_dir = os.path.join(ROOT, "preprocess")
    os.makedirs(out_dir, exist_ok=True)
    sizes = [(37, 53), (300, 199), (640, 480), (225, 1000), (5, 5), (1, 300), (224, 301), (500, 223)]
    cases = []
    for i, (w, h) in enumerate(sizes):
        src = pattern(w, h, seed=i, noise=w * h < 40000)
        name = f"{w}x{h}"
        Image.fromarray(src, "RGB").save(os.path.join(out_dir, f"src_{name}.png"), optimize=True)
        # Re-read the file so the reference starts from exactly the bytes the test decodes.
        img = Image.open(os.path.join(out_dir, f"src_{name}.png")).convert("RGB")
        out, (rw, rh), (left, top) = clip_uint8(img)
        out.save(os.path.join(out_dir, f"out_{name}.png"), optimize=True)
        x = normalized(np.asarray(out))
        flat = x.reshape(-1)
        idx = np.random.RandomState(100 + i).choice(flat.size, 64, replace=False)
        idx.sort()
        cases.append({
            "src": f"src_{name}.png", "out": f"out_{name}.png", "width": w, "height": h,
            "resized_width": rw, "resized_height": rh, "crop_left": left, "crop_top": top,
            "normalized_sample": {"index": [int(k) for k in idx], "value": [float(flat[k]) for k in idx]},
            "normalized_channel_sum": [float(x[c].astype(np.float64).sum()) for c in range(3)],
        })
    with open(os.path.join(out_dir, "cases.json"), "w") as f:
        json.dump({"reference": "Pillow 9.4 Image.resize BICUBIC + torchvision Resize/CenterCrop arithmetic",
                   "size": SIZE, "mean": MEAN.tolist(), "std": STD.tolist(), "cases": cases}, f, indent=1)


def formula_image(w, h, kind):
    """An image both this script and the C++ test compute: hashed noise (kind 0) or a sawtooth (kind 1)."""
    y, x, c = np.mgrid[0:h, 0:w, 0:3].astype(np.uint32)
    if kind == 0:
        with np.errstate(over="ignore"):
            v = (x * np.uint32(73856093)) ^ (y * np.uint32(19349663)) ^ (c * np.uint32(83492791))
        return ((v >> np.uint32(11)) & np.uint32(255)).astype(np.uint8)
    return (((x + 2 * y + 50 * c) * 3) & 255).astype(np.uint8)


def write_sweep():
    """CRC-32 of Pillow's result for many sizes of formula images (no pixels committed)."""
    rng = np.random.RandomState(5)
    sizes = [(1, 1), (1, 2), (2, 1), (3, 7), (7, 3), (223, 223), (225, 225), (447, 448), (449, 224), (224, 449),
             (1500, 224), (224, 1500), (2, 999), (999, 2), (112, 113), (896, 672), (1000, 1000), (300, 300)]
    sizes += [(int(rng.randint(1, 900)), int(rng.randint(1, 900))) for _ in range(30)]
    cases = []
    for i, (w, h) in enumerate(sizes):
        kind = i % 2
        out, _, _ = clip_uint8(Image.fromarray(formula_image(w, h, kind), "RGB"))
        cases.append({"width": w, "height": h, "kind": kind, "crc32": zlib.crc32(out.tobytes())})
    with open(os.path.join(ROOT, "preprocess", "sweep.json"), "w") as f:
        json.dump({"reference": "Pillow 9.4, CRC-32 (zlib) of the 224x224 RGB crop", "cases": cases}, f, indent=0)


def write_images():
    out_dir = os.path.join(ROOT, "images")
    os.makedirs(out_dir, exist_ok=True)
    w, h = 23, 17
    rgb = pattern(w, h, seed=7, noise=True)
    alpha = ((np.arange(w * h).reshape(h, w) * 37) % 256).astype(np.uint8)
    grey = rgb[..., 1]
    files = {
        "grey.png": Image.fromarray(grey, "L"),
        "grey_alpha.png": Image.merge("LA", [Image.fromarray(grey, "L"), Image.fromarray(alpha, "L")]),
        "rgba.png": Image.fromarray(np.dstack([rgb, alpha]), "RGBA"),
        "palette.png": Image.fromarray(rgb, "RGB").quantize(colors=16),
        "rgb.png": Image.fromarray(rgb, "RGB"),
        "rgb.bmp": Image.fromarray(rgb, "RGB"),
        "rgb.jpg": Image.fromarray(rgb, "RGB"),
    }
    for name, img in files.items():
        path = os.path.join(out_dir, name)
        if name.endswith(".jpg"):
            img.save(path, quality=95, subsampling=0)  # 4:4:4, so only the IDCT differs between decoders
        else:
            img.save(path)
        ref = np.asarray(Image.open(path).convert("RGB"))
        ref.tofile(path.rsplit(".", 1)[0] + "_" + name.rsplit(".", 1)[1] + ".rgb")


if __name__ == "__main__":
    write_images()
    write_preprocess()
    write_sweep()
