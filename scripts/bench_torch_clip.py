#!/usr/bin/python3
"""Times the PyTorch fp32 CLIP ViT-B/32 forward (the reference of scripts/fixtures_clip_model.py, OpenAI
clip/model.py semantics) at the batch sizes of benchmarks/clip_bench.cpp, on 2 threads.
Run: /usr/bin/python3 scripts/bench_torch_clip.py [--repetitions 3] [--batches 1 8 32]
Prints the BLAS library actually loaded: Debian's reference BLAS is ~7x slower than libopenblas0-pthread.
"""
import argparse
import os
import statistics
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fixtures_clip_model import encode_image, encode_text, random_state_dict  # noqa: E402

B32 = {"vision": {"width": 768, "layers": 12, "heads": 12, "patch": 32, "image": 224, "embed": 512},
       "text": {"width": 512, "layers": 12, "heads": 8, "context": 77, "vocab": 49408, "embed": 512}}
IMAGE_GFLOP = 8.82  # as benchmarks/clip_bench.cpp counts one 50-token image
TEXT_GFLOP = 5.97   # one 77-token text


def blas_loaded():
    with open("/proc/self/maps") as f:
        libs = {line.split()[-1] for line in f if "blas" in line.lower() or "lapack" in line.lower()}
    return sorted(os.path.realpath(l) for l in libs)


def time_call(fn, min_seconds=1.0):
    fn()  # warm-up
    n, start = 0, time.perf_counter()
    while True:
        fn()
        n += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_seconds:
            return elapsed / n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 8, 32])
    args = ap.parse_args()
    torch.set_num_threads(2)
    print("torch", torch.__version__, "threads", torch.get_num_threads(), "BLAS loaded:", blas_loaded())
    sd = random_state_dict(B32, seed=1)
    with torch.no_grad():
        for tower, gflop in (("image", IMAGE_GFLOP), ("text", TEXT_GFLOP)):
            for batch in args.batches:
                if tower == "image":
                    x = torch.randn(batch, 3, 224, 224)
                    fn = lambda: encode_image(sd, B32, x)
                else:
                    ids = torch.randint(1, 49000, (batch, 77))
                    ids[:, 76] = 49407
                    fn = lambda: encode_text(sd, B32, ids)
                runs = [time_call(fn) for _ in range(args.repetitions)]
                s = statistics.median(runs)
                print(f"torch_vit_b32_{tower}/batch:{batch}  {s * 1e3:9.1f} ms  {batch / s:7.2f} items/s  "
                      f"{batch * gflop / s:6.1f} GFLOP/s  (median of {args.repetitions})", flush=True)


if __name__ == "__main__":
    main()
