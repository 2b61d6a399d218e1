tlqr_add_library(tlqr_models LAYER models
  SOURCES model_registry.cpp car_model.cpp unicycle_model.cpp double_integrator_2d_model.cpp
          bicycle_model.cpp diff_drive_model.cpp car_trailer_model.cpp
  PUBLIC Eigen3::Eigen)
# The math functions need not set errno (nothing here reads it): sin, cos, ... are then pure,
# and the sine and cosine of one angle in a model's automatic derivatives are one sincos call
# (docs/benchmarks.md, "Models").
target_compile_options(tlqr_models PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
