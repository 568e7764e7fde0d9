#include "observers/state_space.h"

#include <unsupported/Eigen/MatrixFunctions>

namespace emadiag {

Eigen::MatrixXd matrix_exponential(const Eigen::MatrixXd& M) {
  return M.exp();
}

}  // namespace emadiag
