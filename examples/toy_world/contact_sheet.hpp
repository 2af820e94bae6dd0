// PNG output of rollouts: each frame, and a contact sheet with one labelled row per motion.
#pragma once

#include <filesystem>
#include <string_view>

#include "experts.hpp"
#include "render.hpp"

namespace victor::toyworld {

// Writes DIR/frame_0000.png ... and DIR/contact_sheet.png (title, then per motion its name and up to
// `per_row` of its frames, evenly spaced). Returns the number of frame files written.
std::size_t write_rollout_pngs(const Rollout& r, const Renderer& renderer, std::string_view title,
                               const std::filesystem::path& dir, int per_row = 8);

}  // namespace victor::toyworld
