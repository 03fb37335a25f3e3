#include "pdm/sim/world.h"
