// An adapter that includes a core: allowed (downward).
#include "plant/core/model.hpp"
