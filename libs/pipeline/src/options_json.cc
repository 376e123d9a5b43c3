#include "options_json.h"
