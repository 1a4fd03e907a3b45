#pragma once
// Umbrella header of valvesim_config: schema declaration, parsing, resolved nodes,
// units and the YAML writers.
#include "common/config/describe.hpp"
#include "common/config/node.hpp"
#include "common/config/parse.hpp"
#include "common/config/schema.hpp"
#include "common/config/units.hpp"
