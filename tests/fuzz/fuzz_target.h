// The entry point every deltacast fuzz target defines, in libFuzzer's form. Built with clang and
// -fsanitize=fuzzer it is driven by libFuzzer; built with any compiler and replay_main.cpp it runs
// each file of a corpus once, so the corpus is a regression test in the ordinary build.
//
// A target returns 0 for every input it handled: refusing hostile input with the documented error
// is handling it. Anything else (a crash, a sanitizer report, an exception of another type, a
// broken round trip) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
