#!/usr/bin/env python3
"""Peer for bench_classifier: one 30-network ensemble of the papers' shape (9 inputs -> 9 tansig ->
5 logsig -> 7 logsig), trained full-batch for 200 epochs on the mean squared error with
torch.optim.Rprop (the same iRprop- and constants as emadiag), float64, on the same closed-form
data as bench_classifier.cpp (N windows, x_ij = cos(0.3 (i+1)(j+1)) + 0.1 i, label j % 7).

    /usr/bin/python3 tests/bench/torch_ensemble_peer.py [N] [threads]
Prints one line: seconds for the ensemble, per network, and the mean final loss.
"""
import math
import sys
import time

import torch

N = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
THREADS = int(sys.argv[2]) if len(sys.argv) > 2 else 1
NETWORKS, EPOCHS = 30, 200
torch.set_num_threads(THREADS)
torch.set_default_dtype(torch.float64)
torch.manual_seed(1)

i = torch.arange(9, dtype=torch.float64).unsqueeze(0)
j = torch.arange(N, dtype=torch.float64).unsqueeze(1)
X = torch.cos(0.3 * (i + 1) * (j + 1)) + 0.1 * i
X = (X - X.mean(0)) / X.std(0)
T = torch.zeros(N, 7)
T[torch.arange(N), torch.arange(N) % 7] = 1.0

t0 = time.perf_counter()
losses = []
for k in range(NETWORKS):
    net = torch.nn.Sequential(torch.nn.Linear(9, 9), torch.nn.Tanh(), torch.nn.Linear(9, 5),
                              torch.nn.Sigmoid(), torch.nn.Linear(5, 7), torch.nn.Sigmoid())
    opt = torch.optim.Rprop(net.parameters(), lr=0.07, etas=(0.5, 1.2), step_sizes=(1e-6, 50.0))
    for epoch in range(EPOCHS):
        opt.zero_grad()
        loss = torch.nn.functional.mse_loss(net(X), T)
        loss.backward()
        opt.step()
    losses.append(loss.item())
seconds = time.perf_counter() - t0
print(f"torch {torch.__version__}: {NETWORKS} networks x {EPOCHS} epochs on {N} windows, "
      f"{THREADS} thread(s): {seconds:.3f} s ({seconds / NETWORKS * 1000:.1f} ms per network), "
      f"mean final mse {sum(losses) / len(losses):.5f}")
