tlqr_add_library(tlqr_models LAYER models
  SOURCES model_registry.cpp car_model.cpp unicycle_model.cpp double_integrator_2d_model.cpp
          bicycle_model.cpp diff_drive_model.cpp car_trailer_model.cpp
  PUBLIC Eigen3::Eigen)
