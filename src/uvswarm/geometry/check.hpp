// Always-on checks for our own bugs (STYLE.md's first error tier): a broken invariant aborts
// with the place and the condition. Bad user input never reaches these: it is reported as
// world::InputError before anything runs.
#pragma once

#include <cstdio>
#include <cstdlib>

#define UVSWARM_CHECK(cond, message)                                                              \
  do {                                                                                            \
    if (!(cond)) {                                                                                \
      std::fprintf(stderr, "%s:%d: internal error: %s (%s)\n", __FILE__, __LINE__, message, #cond); \
      std::abort();                                                                               \
    }                                                                                             \
  } while (false)
