#include <gtest/gtest.h>
#include "foos/sim2d/table_config.h"
