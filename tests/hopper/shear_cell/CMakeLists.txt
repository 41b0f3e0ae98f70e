# The virtual Jenike shear tester (hopper/shear_cell*.hpp): servo, inertial number, friction angle of
# non-cohesive spheres, cohesion raising sigma_c, the written file read back by the Jenike reader.
silo_add_test(shear_cell SOURCES shear_cell_test.cpp shear_cell_material_test.cpp shear_cell_bounds_test.cpp LIBS silo::hopper silo::tomas)
