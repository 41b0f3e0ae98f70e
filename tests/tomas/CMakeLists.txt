silo_add_test(tomas
  SOURCES closed_form_test.cpp ode_test.cpp parameters_test.cpp beverloo_test.cpp
  LIBS silo::tomas)
add_subdirectory(jenike)  # the Jenike chain, part of tomas/
