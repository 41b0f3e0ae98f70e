// What `silo dem export liggghts` records next to the deck (silo_deck.json) for the import:
// the time step and sample interval in steps, the fill, the mesh choice and the time-step bounds
// of the scene (private to hopper/; JSON stays out of the public headers).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "silo/dem/time_step.hpp"

namespace silo::hopper {

/// The deck checks its end condition every this many sample intervals (the import decides on
/// every sample; the deck only has to stop no earlier).
inline constexpr std::int64_t kLiggghtsSamplesPerCheck = 10;

struct LiggghtsDeckInfo {
  int format = 1;
  double time_step = 0;           ///< [s]
  std::int64_t sample_steps = 1;  ///< steps per timeseries sample (= per dump frame)
  std::int64_t settle_chunk_steps = 20;
  std::size_t particles = 0;
  double insertion_top = 0, wall_top = 0;  ///< [m]
  int facets = 0;
  int rings = 1;  ///< 0: auto (liggghts_export.hpp)
  int processes = 1;
  std::string contact_area;
  double curvature_deg = 0;
  std::vector<std::string> missing;
  std::string scene_file;  ///< the scene as exported (its copy is scene.toml)
  dem::TimeStepReport time_step_report;
};

std::string DeckInfoJson(const LiggghtsDeckInfo& info);
/// Reads `path` (silo_deck.json); InputError naming the file and key on a missing or bad value.
LiggghtsDeckInfo ReadDeckInfo(const std::string& path);

}  // namespace silo::hopper
