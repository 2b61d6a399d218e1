// The registered models: one line each, TLQR_MODEL(json_name, TypePrefix). A model
// "Foo" lives in foo_model.cpp and defines FooModelInfo() and MakeFooModel().
TLQR_MODEL(car, Car)
TLQR_MODEL(unicycle, Unicycle)
TLQR_MODEL(double_integrator_2d, DoubleIntegrator2d)
TLQR_MODEL(bicycle, Bicycle)
TLQR_MODEL(diff_drive, DiffDrive)
TLQR_MODEL(car_trailer, CarTrailer)
