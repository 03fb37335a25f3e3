#include "pdm/sim/physics.h"
