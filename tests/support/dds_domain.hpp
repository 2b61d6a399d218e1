#pragma once
// The tests' name for testkit's DDS domain pool (tlqr/process/dds_domain.hpp).
#include "../../testkit/process/dds_domain.hpp"
