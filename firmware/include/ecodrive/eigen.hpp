#pragma once
// Single entry point for Eigen in ecodrive. Routes eigen_assert to our own fatal handler so
// that Eigen never pulls in newlib's __assert_func (stdio, malloc) on the ECU target.

#include "ecodrive/fatal.hpp"

#ifndef eigen_assert
#ifdef NDEBUG
#define eigen_assert(x) static_cast<void>(0)
#else
#define eigen_assert(x) \
  ((x) ? static_cast<void>(0) : ::ecodrive::fatal_error("eigen_assert: " #x, __FILE__, __LINE__))
#endif
#endif

#include <Eigen/Core>
