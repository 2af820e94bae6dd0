#!/usr/bin/python3
"""Writes tests/fixtures/clip/model/: reference CLIP embeddings from PyTorch 1.13 (Debian python3-torch).

The reference forward pass below mirrors OpenAI's clip/model.py (pre-LN residual blocks with
nn.MultiheadAttention semantics, QuickGELU, class-token and end-token pooling) in plain torch ops, and is
cross-checked against a second, hand-written attention. Two models:
  tiny:  random weights, saved as safetensors in OpenAI and HuggingFace naming (written by hand here;
         the `safetensors` package is not installed), with inputs and outputs;
  vit_b32: the full ViT-B/32 shape with weights from a counter-based hash formula that
         include/victor/encoders/clip/synthetic.hpp computes too; only outputs are committed.
Run: /usr/bin/python3 scripts/fixtures_clip_model.py
"""
import json
import math
import os
import struct

import numpy as np
import torch
import torch.nn.functional as F

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures", "clip", "model")
M64 = np.uint64(0xFFFFFFFFFFFFFFFF)


# ---- the deterministic weight formula (same as synthetic.hpp) ----

def fnv1a64(s):
    h = 0xCBF29CE484222325
    for c in s.encode():
        h = ((h ^ c) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def splitmix64(x):
    with np.errstate(over="ignore"):
        z = x + np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def uniform(name, n):
    """v in [-1, 1) on a 2^-23 grid, one per element index."""
    with np.errstate(over="ignore"):
        idx = np.arange(n, dtype=np.uint64) + np.uint64(fnv1a64(name))
    return (splitmix64(idx) >> np.uint64(40)).astype(np.float64) * 2.0**-23 - 1.0


def synthetic_value(name, shape):
    n = int(np.prod(shape)) if shape else 1
    if name == "logit_scale":
        return np.array(np.float32(2.6592600345611572)).reshape(shape)
    v = uniform(name, n)
    bias = name.endswith("bias")
    if "ln_" in name:
        out = v / 8 if bias else 1.0 + v / 4
    elif bias or name.endswith("embedding") or name == "token_embedding.weight":
        out = v / 32
    else:
        fan_in = int(np.prod(shape[1:]))
        if name in ("visual.proj", "text_projection"):
            fan_in = shape[0]
        out = v * float(np.float32(1.0 / math.sqrt(fan_in)))
    return out.astype(np.float32).reshape(shape)


# ---- OpenAI state-dict layout ----

def openai_shapes(c):
    v, t = c["vision"], c["text"]
    w, p, g = v["width"], v["patch"], v["image"] // v["patch"]
    s = {"visual.conv1.weight": [w, 3, p, p], "visual.class_embedding": [w],
         "visual.positional_embedding": [g * g + 1, w], "visual.ln_pre.weight": [w], "visual.ln_pre.bias": [w]}

    def blocks(prefix, width, layers):
        for i in range(layers):
            b = f"{prefix}transformer.resblocks.{i}."
            s.update({b + "ln_1.weight": [width], b + "ln_1.bias": [width],
                      b + "attn.in_proj_weight": [3 * width, width], b + "attn.in_proj_bias": [3 * width],
                      b + "attn.out_proj.weight": [width, width], b + "attn.out_proj.bias": [width],
                      b + "ln_2.weight": [width], b + "ln_2.bias": [width],
                      b + "mlp.c_fc.weight": [4 * width, width], b + "mlp.c_fc.bias": [4 * width],
                      b + "mlp.c_proj.weight": [width, 4 * width], b + "mlp.c_proj.bias": [width]})

    blocks("visual.", w, v["layers"])
    s.update({"visual.ln_post.weight": [w], "visual.ln_post.bias": [w], "visual.proj": [w, v["embed"]]})
    tw = t["width"]
    s.update({"token_embedding.weight": [t["vocab"], tw], "positional_embedding": [t["context"], tw]})
    blocks("", tw, t["layers"])
    s.update({"ln_final.weight": [tw], "ln_final.bias": [tw], "text_projection": [tw, t["embed"]],
              "logit_scale": []})
    return s


def synthetic_state_dict(c):
    return {k: torch.from_numpy(synthetic_value(k, sh)) for k, sh in openai_shapes(c).items()}


def random_state_dict(c, seed):
    g = torch.Generator().manual_seed(seed)
    sd = {}
    for k, sh in openai_shapes(c).items():
        r = torch.randn(sh, generator=g)
        if k == "logit_scale":
            sd[k] = torch.tensor(math.log(1 / 0.07), dtype=torch.float32)
        elif "ln_" in k:
            sd[k] = (0.1 * r) if k.endswith("bias") else (1.0 + 0.2 * r)
        elif k.endswith("bias") or k.endswith("embedding") or k == "token_embedding.weight":
            sd[k] = 0.05 * r
        else:
            fan_in = sh[0] if k in ("visual.proj", "text_projection") else int(np.prod(sh[1:]))
            sd[k] = r / math.sqrt(fan_in)
    return sd


def to_huggingface(sd, c):
    """OpenAI names -> HF CLIPModel names (q/k/v split, projections as [out, in] Linear weights)."""
    hf = {}
    for tower, src, dst, layers in (("vision", "visual.", "vision_model.", c["vision"]["layers"]),
                                    ("text", "", "text_model.", c["text"]["layers"])):
        for i in range(layers):
            a, b = f"{src}transformer.resblocks.{i}.", f"{dst}encoder.layers.{i}."
            for j, part in enumerate(torch.chunk(sd[a + "attn.in_proj_weight"], 3)):
                hf[b + "self_attn." + "qkv"[j] + "_proj.weight"] = part
            for j, part in enumerate(torch.chunk(sd[a + "attn.in_proj_bias"], 3)):
                hf[b + "self_attn." + "qkv"[j] + "_proj.bias"] = part
            for o, h in (("attn.out_proj", "self_attn.out_proj"), ("ln_1", "layer_norm1"), ("ln_2", "layer_norm2"),
                         ("mlp.c_fc", "mlp.fc1"), ("mlp.c_proj", "mlp.fc2")):
                hf[b + h + ".weight"] = sd[a + o + ".weight"]
                hf[b + h + ".bias"] = sd[a + o + ".bias"]
    m = {"visual.conv1.weight": "vision_model.embeddings.patch_embedding.weight",
         "visual.class_embedding": "vision_model.embeddings.class_embedding",
         "visual.positional_embedding": "vision_model.embeddings.position_embedding.weight",
         "token_embedding.weight": "text_model.embeddings.token_embedding.weight",
         "positional_embedding": "text_model.embeddings.position_embedding.weight", "logit_scale": "logit_scale"}
    for ln_o, ln_h in (("visual.ln_pre", "vision_model.pre_layrnorm"), ("visual.ln_post", "vision_model.post_layernorm"),
                       ("ln_final", "text_model.final_layer_norm")):
        m[ln_o + ".weight"], m[ln_o + ".bias"] = ln_h + ".weight", ln_h + ".bias"
    for k, v in m.items():
        hf[v] = sd[k]
    hf["visual_projection.weight"] = sd["visual.proj"].t().contiguous()
    hf["text_projection.weight"] = sd["text_projection"].t().contiguous()
    # HF keeps an int64 position_ids buffer; the loader must skip it.
    hf["text_model.embeddings.position_ids"] = torch.arange(c["text"]["context"]).unsqueeze(0)
    return hf


# ---- safetensors by hand: u64 LE header size, JSON header, raw little-endian data ----

def write_safetensors(path, tensors):
    header, blobs, offset = {}, [], 0
    for name in sorted(tensors):
        t = tensors[name].contiguous()
        dtype = {torch.float32: "F32", torch.int64: "I64"}[t.dtype]
        data = t.numpy().astype("<f4" if dtype == "F32" else "<i8").tobytes()
        header[name] = {"dtype": dtype, "shape": list(t.shape), "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + b"".join(blobs))


def read_safetensors(path):
    with open(path, "rb") as f:
        raw = f.read()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8:8 + n])
    out = {}
    for name, e in header.items():
        b, end = e["data_offsets"]
        dt = {"F32": np.float32, "I64": np.int64}[e["dtype"]]
        out[name] = torch.from_numpy(np.frombuffer(raw[8 + n + b:8 + n + end], dtype=dt).reshape(e["shape"]).copy())
    return out


# ---- reference forward pass (OpenAI clip/model.py semantics) ----

def layer_norm(x, sd, name):
    return F.layer_norm(x, x.shape[-1:], sd[name + ".weight"], sd[name + ".bias"], 1e-5)


def attention_torch(x, sd, a, heads, mask):
    """nn.MultiheadAttention's functional form, as model.py calls it (x is L x N x D)."""
    d = x.shape[-1]
    return F.multi_head_attention_forward(
        x, x, x, d, heads, sd[a + "in_proj_weight"], sd[a + "in_proj_bias"], None, None, False, 0.0,
        sd[a + "out_proj.weight"], sd[a + "out_proj.bias"], training=False, need_weights=False, attn_mask=mask)[0]


def attention_manual(x, sd, a, heads, mask):
    """The same attention written out: the cross-check of attention_torch."""
    L, N, D = x.shape
    hd = D // heads
    q, k, v = F.linear(x, sd[a + "in_proj_weight"], sd[a + "in_proj_bias"]).chunk(3, dim=-1)
    split = lambda t: t.reshape(L, N * heads, hd).transpose(0, 1)  # (N*heads) x L x hd
    s = split(q) @ split(k).transpose(1, 2) / math.sqrt(hd)
    if mask is not None:
        s = s + mask
    o = (s.softmax(-1) @ split(v)).transpose(0, 1).reshape(L, N, D)
    return F.linear(o, sd[a + "out_proj.weight"], sd[a + "out_proj.bias"])


def transformer(x, sd, prefix, layers, heads, mask, attention):
    for i in range(layers):
        b = f"{prefix}transformer.resblocks.{i}."
        x = x + attention(layer_norm(x, sd, b + "ln_1"), sd, b + "attn.", heads, mask)
        h = F.linear(layer_norm(x, sd, b + "ln_2"), sd[b + "mlp.c_fc.weight"], sd[b + "mlp.c_fc.bias"])
        h = h * torch.sigmoid(1.702 * h)  # QuickGELU
        x = x + F.linear(h, sd[b + "mlp.c_proj.weight"], sd[b + "mlp.c_proj.bias"])
    return x


def encode_image(sd, c, pixels, attention=attention_torch):
    v = c["vision"]
    x = F.conv2d(pixels, sd["visual.conv1.weight"], stride=v["patch"])
    x = x.reshape(x.shape[0], x.shape[1], -1).permute(0, 2, 1)
    cls = sd["visual.class_embedding"] + torch.zeros(x.shape[0], 1, x.shape[-1])
    x = torch.cat([cls, x], dim=1) + sd["visual.positional_embedding"]
    x = layer_norm(x, sd, "visual.ln_pre").permute(1, 0, 2)
    x = transformer(x, sd, "visual.", v["layers"], v["heads"], None, attention).permute(1, 0, 2)
    return layer_norm(x[:, 0, :], sd, "visual.ln_post") @ sd["visual.proj"]


def encode_text(sd, c, ids, attention=attention_torch):
    t = c["text"]
    x = sd["token_embedding.weight"][ids] + sd["positional_embedding"]
    mask = torch.full((t["context"], t["context"]), float("-inf")).triu_(1)
    x = transformer(x.permute(1, 0, 2), sd, "", t["layers"], t["heads"], mask, attention).permute(1, 0, 2)
    x = layer_norm(x, sd, "ln_final")
    return x[torch.arange(x.shape[0]), ids.argmax(dim=-1)] @ sd["text_projection"]


def logits(sd, img, txt):
    img = img / img.norm(dim=-1, keepdim=True)
    txt = txt / txt.norm(dim=-1, keepdim=True)
    return sd["logit_scale"].exp() * img @ txt.t()


def padded(rows, context):
    ids = torch.zeros(len(rows), context, dtype=torch.int64)
    for i, r in enumerate(rows):
        ids[i, :len(r)] = torch.tensor(r)
    return ids


def rel_err(a, b):
    return float((a - b).abs().max() / b.abs().max())


def check_reference(sd, c, pixels, ids):
    """The two attention implementations agree, so the reference computes what it says."""
    for name, f in (("image", lambda att: encode_image(sd, c, pixels, att)), ("text", lambda att: encode_text(sd, c, ids, att))):
        e = rel_err(f(attention_manual), f(attention_torch))
        assert e < 1e-5, f"{name}: manual and torch attention differ by {e}"
        print(f"  {name}: manual vs F.multi_head_attention_forward rel err {e:.2e}")


def floats(t):
    return [float(x) for x in t.reshape(-1).tolist()]


def synthetic_pixels(n, size):
    """Normalised-looking pixels from the formula (name 'pixels'), so no image needs committing."""
    return torch.from_numpy((2.0 * uniform("pixels", n * 3 * size * size)).astype(np.float32)).reshape(n, 3, size, size)


def main():
    torch.set_num_threads(2)
    os.makedirs(OUT, exist_ok=True)

    # Tiny model: head counts are not width/64, so the loader is given them (HF config.json style).
    tiny = {"vision": {"width": 48, "layers": 2, "heads": 3, "patch": 8, "image": 32, "embed": 24},
            "text": {"width": 32, "layers": 3, "heads": 2, "context": 77, "vocab": 300, "embed": 24}}
    sd = random_state_dict(tiny, seed=20250101)
    write_safetensors(os.path.join(OUT, "tiny_openai.safetensors"), sd)
    write_safetensors(os.path.join(OUT, "tiny_hf.safetensors"), to_huggingface(sd, tiny))
    # Read both back: the OpenAI file round-trips and the HF file holds the same numbers renamed.
    back, hf_back = read_safetensors(os.path.join(OUT, "tiny_openai.safetensors")), read_safetensors(os.path.join(OUT, "tiny_hf.safetensors"))
    assert all(torch.equal(back[k], sd[k]) for k in sd)
    hf_expected = to_huggingface(back, tiny)
    assert sorted(hf_back) == sorted(hf_expected) and all(torch.equal(hf_back[k], hf_expected[k]) for k in hf_back)

    g = torch.Generator().manual_seed(7)
    pixels = torch.randn(2, 3, 32, 32, generator=g)
    end = tiny["text"]["vocab"] - 1  # the end token is the highest id, as 49407 is in the real vocabulary
    rows = [[end - 1, 5, 17, 42, end], [end - 1, end], [end - 1] + [int(i) for i in torch.randint(1, end - 1, (75,), generator=g)] + [end]]
    ids = padded(rows, tiny["text"]["context"])
    print("tiny:")
    check_reference(sd, tiny, pixels, ids)
    with torch.no_grad():
        img, txt = encode_image(sd, tiny, pixels), encode_text(sd, tiny, ids)
        lg = logits(sd, img, txt)
    with open(os.path.join(OUT, "tiny.json"), "w") as f:
        json.dump({"reference": "PyTorch " + torch.__version__ + ", OpenAI clip/model.py semantics",
                   "config": tiny, "pixels_shape": list(pixels.shape), "pixels": floats(pixels),
                   "ids": ids.tolist(), "image_embeddings": floats(img), "text_embeddings": floats(txt),
                   "logits": floats(lg)}, f)

    # Full ViT-B/32 with the formula weights; heads = width / 64 as CLIP's build_model infers them.
    b32 = {"vision": {"width": 768, "layers": 12, "heads": 12, "patch": 32, "image": 224, "embed": 512},
           "text": {"width": 512, "layers": 12, "heads": 8, "context": 77, "vocab": 49408, "embed": 512}}
    sd = synthetic_state_dict(b32)
    pixels = synthetic_pixels(1, 224)
    ids = padded([[49406, 320, 1125, 539, 320, 2368, 49407], [49406, 49407]], 77)
    print("vit_b32:")
    with torch.no_grad():
        img, txt = encode_image(sd, b32, pixels), encode_text(sd, b32, ids)
        check_reference(sd, b32, pixels, ids)
    with open(os.path.join(OUT, "vit_b32_synthetic.json"), "w") as f:
        json.dump({"reference": "PyTorch " + torch.__version__ + ", OpenAI clip/model.py semantics, synthetic.hpp weights",
                   "config": b32, "pixels": "synthetic_pixels: 2 * uniform('pixels', n) as 1x3x224x224",
                   "probe": {"visual.conv1.weight": floats(sd["visual.conv1.weight"].reshape(-1)[:4]),
                             "visual.proj": floats(sd["visual.proj"].reshape(-1)[:4]),
                             "ln_final.weight": floats(sd["ln_final.weight"][:4]), "pixels": floats(pixels.reshape(-1)[:4])},
                   "ids": ids.tolist(), "image_embeddings": floats(img), "text_embeddings": floats(txt)}, f)
    print("wrote", OUT)


if __name__ == "__main__":
    main()
