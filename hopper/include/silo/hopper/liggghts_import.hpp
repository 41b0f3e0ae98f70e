// A LIGGGHTS run of an exported deck (liggghts_export.hpp) read back into silo's outputs.
//
// Contract. ImportLiggghtsRun(deck_dir, out_dir) reads the deck's scene.toml, silo_deck.json,
// open_step.txt, settled.txt, wall_time.json and the text dumps frames/frame_<step>.dump (one per
// sample interval from the opening of the outlet, `dump custom` with the columns id type x y z vx
// vy vz omegax omegay omegaz radius mass), measures every frame with analysis/ exactly as
// `silo dem run` measures its samples (outlet zone, crossing counter, radial or slot profile,
// no-flow detector, stationary window, end condition), and writes the same files as a silo run
// (hopper_run.hpp): timeseries.csv, radial_profile.csv or slot_profile.csv, fields_t*.csv,
// particles.pvd + particles_*.vtu, hopper.vtp and summary.json, the last with
// `engine = "liggghts"` and a `liggghts` object (processes, facets, wall time, features not
// represented). `silo report`, `silo calibrate` and `silo study` read these unchanged.
// Differences from a silo run, by construction: the VTK files have no contact counts (LIGGGHTS
// does not dump them), and `wall_time_s` is LIGGGHTS' run time as run.sh measured it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "silo/hopper/hopper_run.hpp"

namespace silo::hopper {

/// One frame of a LIGGGHTS `dump custom` text file.
struct LiggghtsDumpFrame {
  std::int64_t step = 0;
  std::vector<std::uint32_t> id;  ///< LIGGGHTS atom id - 1 (silo's ids start at 0)
  std::vector<double> x, y, z, vx, vy, vz, wx, wy, wz, radius, mass;
  std::size_t size() const { return id.size(); }
};

/// Parses one dump file. Throws InputError naming the file, line, column and rule on any
/// malformed or missing item (a required column absent, a count that does not match, a number
/// that does not parse or is not finite).
LiggghtsDumpFrame ReadLiggghtsDump(const std::string& path);
LiggghtsDumpFrame ParseLiggghtsDump(const std::string& text, const std::string& source_name);

/// The frame files of a deck folder (frames/frame_<step>.dump), sorted by step.
std::vector<std::string> ListLiggghtsFrames(const std::string& deck_dir);

/// Reads the LIGGGHTS run in `deck_dir` and writes silo's outputs into `out_dir` (created).
/// Throws silo::Error naming the file when the run did not finish or a file is missing.
RunSummary ImportLiggghtsRun(const std::string& deck_dir, const std::string& out_dir);

}  // namespace silo::hopper
