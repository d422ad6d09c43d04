#pragma once
// What the plant is, for the commands that design or run a loop on it (design pi, simulate): lib/design's.
#include "wncs/design/plausible.hpp"

namespace wncs::cli {

using design::plant_character;
using design::PlantCharacter;

}  // namespace wncs::cli
