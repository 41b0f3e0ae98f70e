# DEM verification tests (analytic oracles, reference-path comparisons, input validation).
silo_add_test(dem
  SOURCES
    contact_model_test.cpp
    impact_test.cpp
    conservation_test.cpp
    drag_test.cpp
    cohesion_test.cpp
    neighbor_list_test.cpp
    validation_test.cpp
    scene_components_test.cpp
    periodic_test.cpp
    wall_plane_strip_test.cpp
    checkpoint_validation_test.cpp
    pair_batch_test.cpp
    force_evaluator_test.cpp
    thread_adapter_test.cpp
    integrator_test.cpp
    spin_barrier_test.cpp
    memory_layout_test.cpp
  LIBS silo::dem)
