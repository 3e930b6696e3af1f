#pragma once
// The one error type of vkslam (defined in the public include/vkslam/error.hpp, so that library
// users catch what the internals throw). The CLI prints it on one line and exits with code 2
// (bad input, missing device). Anything else that escapes is an internal error.
#include "vkslam/error.hpp"
