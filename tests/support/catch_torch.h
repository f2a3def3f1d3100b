#pragma once
// Include this instead of catch.hpp in tests that use LibTorch: c10's logging header defines its
// own CHECK macro (which aborts and is not counted by Catch), so torch comes first and Catch's
// CHECK replaces it.
#include <torch/torch.h>
#undef CHECK
#include <catch2/catch.hpp>
