# classifier: the papers' features, the MLP with RPROP, ensembles, the FP/FN/MC/NI metrics.
add_library(emadiag_classifier
  paper_features.cpp
  mlp.cpp
  rprop.cpp
  ensemble.cpp
  diagnosis_metrics.cpp
)
target_link_libraries(emadiag_classifier PUBLIC emadiag_lib Threads::Threads PRIVATE emadiag_warnings)
