#pragma once
// The loaders under test read files: each input is written to one file per fuzzing
// process (reused from input to input) and its path handed over.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

// The path, or "" when the file cannot be written.
inline std::string fuzz_input_file(const char* ext, const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/dockline-fuzz-" + std::to_string(getpid()) + ext;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return "";
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}
