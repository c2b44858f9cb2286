// The target that compiles the unit tests' precompiled header (cmake/DeltacastTesting.cmake);
// GoogleTest's main links it into a program of no tests.
