// A hopper scene as a LIGGGHTS 3.8 deck: the second engine behind the same scene file (issue 13).
//
// Contract. ExportLiggghtsDeck(scene, options) returns every file of a complete, commented deck
// (nothing is run); WriteLiggghtsDeck writes them into a folder, each atomically:
//   in.silo          the LIGGGHTS input: materials as fix property/global, `pair_style gran model
//                    hertz tangential history [cohesion sjkr|sjkr2] [rolling_friction cdt|epsd2]`,
//                    walls as STL meshes (fix mesh/surface + one fix wall/gran ... mesh), the plug
//                    as its own mesh that is removed when the outlet opens, the settle loop with
//                    silo's criterion, the discharge loop with silo's end condition, the sink (the
//                    box floor 10 diameters below the outlet: atoms leaving it are lost), and
//                    text dumps of what silo's measurements need (liggghts_import.hpp)
//   run.sh           `run.sh [N]`: mpirun -np N liggghts -in in.silo (N = 1: no mpirun), timed
//   particles.data   the fill: silo's own insertion of the scene (same seed, count, sizes and
//                    places as `silo dem run`), read with read_data, so both engines start from
//                    the same particles
//   cone.stl, cylinder.stl, plug.stl   (a slot: slot_walls.stl, slot_plug.stl)
//   scene.toml       the scene file, verbatim (the import reads it back)
//   silo_deck.json   what the import needs: time step, sample steps, outlet zone, facets, ...
// The deck's header lists the scene features it could not represent (only those allowed with
// `allow_missing`); any other such feature is refused with an InputError naming it.
//
// Physics mapping (LIGGGHTS doc: pair_gran, gran_model_hertz, gran_tangential_history,
// gran_cohesion_sjkr/sjkr2, gran_rolling_friction_cdt/epsd2, fix_wall_gran, fix_mesh_surface):
// silo's kernel is LIGGGHTS' default set (Tsuji damping, Coulomb limit on the repulsive force
// only, i.e. tangential_reduce off), so no model keyword beyond the names is needed.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "silo/hopper/scene.hpp"

namespace silo::hopper {

/// Facets around the axis of the cone and cylinder meshes when not given (docs/liggghts.md
/// explains the choice by the facet-count measurement).
inline constexpr int kDefaultLiggghtsFacets = 60;

struct LiggghtsExportOptions {
  /// Sectors of the cone and cylinder meshes around the axis; the vertices lie on the scene's
  /// cone. 0: kDefaultLiggghtsFacets.
  int facets = 0;
  /// Rings of each sector along the slant (each ring: two triangles per sector). 1: one slender
  /// pair per sector over the whole height; 0: as many as make the triangles about as tall as
  /// wide, which LIGGGHTS needs for a `curvature` above the sector angle (its rule: curvature
  /// below every angle of every triangle).
  int rings = 1;
  /// Scene features LIGGGHTS cannot represent that may be dropped (recorded in the deck's
  /// header): "drag" (Kaskas air drag needs CFD coupling in LIGGGHTS).
  std::vector<std::string> allow_missing;
  /// fix wall/gran `contact_area` value ("" = not written; "overlap", "projection" or
  /// "constant <m^2>"). In LIGGGHTS-PUBLIC 3.8 it only enters heat conduction (measured).
  std::string contact_area;
  /// fix mesh/surface `curvature` [deg] (0 = LIGGGHTS' default: only coplanar facets form one
  /// surface, so every facet edge of a cone is an active edge contact).
  double curvature_deg = 0.0;
  /// Default process count written into run.sh.
  int processes = 1;
  /// Thread count for silo's fill (the insertion only).
  int threads = 1;
  bool IsValid(std::string* error) const;
};

struct LiggghtsDeck {
  std::vector<std::pair<std::string, std::string>> files;  ///< (name in the folder, content)
  std::vector<std::string> missing;  ///< scene features dropped (allowed by allow_missing)
  std::size_t particles = 0;
  double time_step = 0;  ///< [s]
  /// The content of a file by name; throws silo::Error if the deck has none.
  const std::string& File(const std::string& name) const;
};

/// The deck of `scene`. Throws InputError for a feature LIGGGHTS cannot represent that is not in
/// options.allow_missing (key, value and the rule), InvalidParameters for bad options.
LiggghtsDeck ExportLiggghtsDeck(const HopperScene& scene, const LiggghtsExportOptions& options);

/// Writes every file of the deck into `dir` (created), each atomically; run.sh executable.
void WriteLiggghtsDeck(const LiggghtsDeck& deck, const std::string& dir);

/// An ASCII STL of the frustum between (r0, z0) and (r1, z1) about the z axis in `sectors`
/// sectors and `rings` rings (two triangles per cell), vertices on the frustum; normals point to
/// the axis. rings = 0: cells about as tall (along the slant) as wide at mid-height.
std::string FrustumStl(const std::string& name, double r0, double z0, double r1, double z1,
                       int sectors, int rings = 1);

}  // namespace silo::hopper
