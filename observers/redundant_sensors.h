#pragma once
// Observer schemes over a set of redundant measurements of one quantity, y_j = z + c_j + v_j
// (here: the log vibration level of the accelerometers, after removing each one's baseline c_j).
//
//   dedicated (DOS)    observer k uses sensor k alone: z_k = y_k; its residuals r_kj = y_j - y_k.
//                      Sensor k is faulty when every residual of observer k is large, while each
//                      other observer flags only its residual on k.
//   generalized (GOS)  observer k uses all sensors but k: z_(-k) = median_{j != k} y_j; its
//   residual
//                      r_k = y_k - z_(-k). A single faulty sensor corrupts no observer but its own
//                      comparison (the median of the others ignores it), so r_k alone is large.
// Both isolate a single fault; GOS is what the bank outputs (one residual per sensor).
#include <string>
#include <vector>

namespace emadiag {

/// GOS residuals: y_k minus the median of the other sensors (needs at least 3 sensors).
std::vector<double> generalized_residuals(const std::vector<double>& y);
/// DOS residuals: r[k][j] = y_j - y_k.
std::vector<std::vector<double>> dedicated_residuals(const std::vector<double>& y);
/// The sensor index the scheme isolates with threshold t (on |r|), or -1 when no single sensor
/// explains the pattern.
int isolate_generalized(const std::vector<double>& r, double threshold);
int isolate_dedicated(const std::vector<std::vector<double>>& r, double threshold);
/// The median of values (by copy).
double median(std::vector<double> values);

}  // namespace emadiag
