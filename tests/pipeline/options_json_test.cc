#include "options_json.h"

#include <gtest/gtest.h>
