silo_add_test(analysis
  SOURCES outlet_meter_test.cpp coarse_graining_test.cpp plane_coarse_graining_test.cpp flow_state_test.cpp vtk_test.cpp
  LIBS silo::analysis)
