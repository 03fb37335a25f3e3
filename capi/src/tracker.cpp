// The streaming-tracker part of the C API (pdm_c.h, "the streaming tracker").
#include "handles.h"
