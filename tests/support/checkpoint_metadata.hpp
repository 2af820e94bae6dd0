// Rewrites one metadata entry of a safetensors checkpoint: how tests plant what save() would never write.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "victor/io/safetensors.hpp"

namespace victor::test {

// Rewrites the file at `path` with its metadata `key` set to `value`, keeping every tensor (as F32) and every
// other metadata entry.
inline void set_metadata(const std::filesystem::path& path, const std::string& key, const std::string& value) {
  const safetensors::File f = safetensors::open(path);
  safetensors::Writer w;
  for (const auto& name : f.names()) {
    std::vector<float> values(f.info(name).numel());
    f.read_into(name, values);
    w.add(name, values, f.info(name).shape);
  }
  for (const auto& [k, v] : f.metadata()) w.metadata(k, v);
  w.metadata(key, value);
  w.save(path);
}

}  // namespace victor::test
