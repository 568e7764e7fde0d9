#!/usr/bin/env python3
"""Reference weights for test_classifier.cpp (RpropMatchesTorch): the papers' network shape
(inputs -> 9 tansig -> 5 logsig -> 7 logsig) on a fixed tiny problem, trained full-batch on the mean
squared error by PyTorch's torch.optim.Rprop (iRprop-) with the constants emadiag uses.

Run with Debian's python3-torch:  /usr/bin/python3 tests/data/rprop_torch_reference.py > \
    tests/data/rprop_torch_reference.csv
Output: one row per epoch (after the update, epochs 1..20): epoch, then every parameter in
emadiag's order (per layer: W column-major, then b).
The initial weights and the data are closed-form, the same expressions as in the C++ test.
"""
import math
import torch

torch.set_default_dtype(torch.float64)
INPUTS, LAYERS, SAMPLES, EPOCHS = 4, [9, 5, 7], 12, 20


def theta0(i):
    return 0.5 * math.sin(1.0 + 0.7 * i)


def x(i, j):  # input i of sample j
    return math.cos(0.3 * (i + 1) * (j + 1)) + 0.1 * i


sizes = [INPUTS] + LAYERS
layers, k = [], 0
for l in range(len(LAYERS)):
    n_in, n_out = sizes[l], sizes[l + 1]
    W = torch.zeros(n_out, n_in)
    for c in range(n_in):  # column-major, as emadiag stores it
        for r in range(n_out):
            W[r, c] = theta0(k)
            k += 1
    b = torch.tensor([theta0(k + r) for r in range(n_out)])
    k += n_out
    layers.append((W.requires_grad_(), b.requires_grad_()))

X = torch.tensor([[x(i, j) for i in range(INPUTS)] for j in range(SAMPLES)])
T = torch.zeros(SAMPLES, LAYERS[-1])
for j in range(SAMPLES):
    T[j, j % LAYERS[-1]] = 1.0

params = [p for wb in layers for p in wb]
opt = torch.optim.Rprop(params, lr=0.07, etas=(0.5, 1.2), step_sizes=(1e-6, 50.0))


def forward(a):
    for l, (W, b) in enumerate(layers):
        z = a @ W.T + b
        a = torch.tanh(z) if l == 0 else torch.sigmoid(z)
    return a


for epoch in range(1, EPOCHS + 1):
    opt.zero_grad()
    loss = torch.nn.functional.mse_loss(forward(X), T)
    loss.backward()
    opt.step()
    flat = []
    for W, b in layers:
        flat += W.detach().T.reshape(-1).tolist() + b.detach().tolist()
    print(",".join([str(epoch)] + [repr(v) for v in flat]))
