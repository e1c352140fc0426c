// The shared doctest entry point for every test executable (one per tests/*/test_*.cpp file).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
