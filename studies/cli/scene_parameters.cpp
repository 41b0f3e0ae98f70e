#include "scene_parameters.hpp"

#include "silo/core/error.hpp"
#ifdef SILO_HAVE_DEM
#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"
#endif

namespace silo::cli {

tomas::OutflowParameters TomasParametersOfScene(const std::string& scene_path) {
#ifdef SILO_HAVE_DEM
  return hopper::TomasParametersOf(hopper::ReadScene(scene_path), 0.40);
#else
  throw Error("--scene " + scene_path +
              ": this build has no DEM modules (configured with "
              "SILO_WITH_DEM=OFF); give the parameters as flags or --parameters");
#endif
}

}  // namespace silo::cli
