// The ensemble-training figure of doc/performance.md: one 30-network ensemble of the papers' shape,
// 200 RPROP epochs, full batch, on N closed-form windows (the data of torch_ensemble_peer.py), on
// 1 and 2 threads; and the PyTorch peer on the same data in the same run when python3-torch is
// installed.
//   bench_classifier [N] [--no-peer]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "classifier/ensemble.h"

int main(int argc, char** argv) {
  using namespace emadiag;
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  const bool peer = !(argc > 2 && std::string(argv[2]) == "--no-peer");
  Eigen::MatrixXd X(9, n);
  std::vector<int> labels;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < 9; ++i) X(i, j) = std::cos(0.3 * (i + 1) * (j + 1)) + 0.1 * i;
    labels.push_back(j % 7);
  }
  for (int threads : {1, 2}) {
    EnsembleOptions o;
    o.threads = threads;
    const auto t0 = std::chrono::steady_clock::now();
    const Ensemble e = train_ensemble(X, labels, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double loss = 0;
    for (const auto& t : e.training) loss += t.final_loss / static_cast<double>(e.training.size());
    std::printf(
        "emadiag: 30 networks x 200 epochs on %d windows, %d thread(s): %.3f s (%.1f ms per "
        "network), mean final mse %.5f\n",
        n, threads, s, 1000 * s / 30, loss);
  }
  if (peer) {
    const std::string cmd = std::string("/usr/bin/python3 ") + EMADIAG_SOURCE_DIR +
                            "/tests/bench/torch_ensemble_peer.py " + std::to_string(n) + " 1";
    std::fflush(stdout);
    if (std::system(cmd.c_str()) != 0) std::printf("(the PyTorch peer needs python3-torch)\n");
  }
}
