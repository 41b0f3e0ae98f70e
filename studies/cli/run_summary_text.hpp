// The text summary of a finished discharge, the same for `silo dem run` and
// `silo dem import liggghts`.
#pragma once

#include "silo/hopper/hopper_run.hpp"

namespace silo::cli {

/// "arched at t = ..." or the steady outlet velocity, mass flow, outlet porosity and t76.
void PrintFlowSummary(const hopper::RunSummary& s);

}  // namespace silo::cli
