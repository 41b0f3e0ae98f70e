#include "run_summary_text.hpp"

#include <fmt/format.h>

#include <iostream>

namespace silo::cli {

void PrintFlowSummary(const hopper::RunSummary& s) {
  if (s.arched)
    std::cout << fmt::format("  arched at t = {:.4g} s\n", s.arched_at);
  else if (s.v_outlet_steady > 0)
    std::cout << fmt::format(
        "  steady outlet velocity {:.4g} m/s, mass flow {:.4g} kg/s, outlet porosity {:.3f}, "
        "t76 {:.4g} s\n",
        s.v_outlet_steady, s.mass_flow_steady, s.outlet_porosity, s.t76_measured);
}

}  // namespace silo::cli
