# observers: state-space models from the physics model, Kalman filters, parity relations, the
# observer bank and residual evaluation.
add_library(emadiag_observers
  state_space.cpp
  ema_linearization.cpp
  parity_space.cpp
  redundant_sensors.cpp
  ema_residuals.cpp
  fault_signature.cpp
  observer_bank.cpp
  ema_ekf.cpp
)
target_link_libraries(emadiag_observers PUBLIC emadiag_lib PRIVATE emadiag_warnings)
