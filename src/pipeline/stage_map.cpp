// map: OctoMap of a trajectory's scans (owned by the map work; see include/debias/map/).
#include <stdexcept>

#include "debias/pipeline/stages.hpp"

namespace debias::pipeline {

void run_map(const StageContext&) { throw std::runtime_error("stage 'map' is not built yet"); }

}  // namespace debias::pipeline
