#!/usr/bin/python3
"""Writes tests/fixtures/learn/adam.json: torch.optim.Adam / AdamW (PyTorch 1.13) trajectories on a fixed
2x3 parameter and fixed gradients, the reference for tests/learn/nn_test.cpp."""
import json, os, torch

torch.set_default_dtype(torch.float64)
start = [[0.5, -1.0, 2.0], [0.25, 0.0, -0.75]]
grads = [[[0.1, -0.2, 0.3], [1.5, -0.01, 0.0]],
         [[-0.4, 0.2, 0.05], [0.3, 0.02, -1.0]],
         [[0.0, 0.7, -0.3], [-2.0, 0.5, 0.25]]]
cases = []
for name, cls, kw in [("adam", torch.optim.Adam, dict(lr=0.01, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.0)),
                      ("adam_l2", torch.optim.Adam, dict(lr=0.05, betas=(0.8, 0.99), eps=1e-6, weight_decay=0.1)),
                      ("adamw", torch.optim.AdamW, dict(lr=0.05, betas=(0.8, 0.99), eps=1e-6, weight_decay=0.1))]:
    p = torch.nn.Parameter(torch.tensor(start))
    opt = cls([p], **kw)
    after = []
    for g in grads:
        p.grad = torch.tensor(g)
        opt.step()
        after.append(p.detach().tolist())
    cases.append(dict(name=name, lr=kw["lr"], beta1=kw["betas"][0], beta2=kw["betas"][1], eps=kw["eps"],
                      weight_decay=kw["weight_decay"], decoupled=cls is torch.optim.AdamW, after=after))
out = os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures", "learn", "adam.json")
with open(out, "w") as f:
    json.dump(dict(reference="torch " + torch.__version__, start=start, grads=grads, cases=cases), f, indent=1)
