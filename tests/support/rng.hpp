#pragma once
// The tests' name for testkit's seeded generator (tlqr/scenarios/rng.hpp).
#include "../../testkit/scenarios/rng.hpp"
