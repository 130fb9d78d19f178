// The vessel and its model (PROBLEM.md section 1): the header users include. The model itself
// is header-only and lives in dockmpc/model/ (the CMake target dockmpc::model).
#pragma once

#include "dockmpc/model/vessel_model.hpp"
