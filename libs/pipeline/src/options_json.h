// One to/from-JSON definition per Options / Summary struct of the tools (private to libs/pipeline).
// Conventions in json_util.h. Each declaration is in the struct's own namespace (ADL).
#pragma once

#include <nlohmann/json.hpp>

#include "json_util.h"
