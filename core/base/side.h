// Which of the two meshes something belongs to: M_s (the source, frame 0) or M_t (the target,
// frame 1). Shared by every module.
#pragma once

#include <cstdint>

namespace mm {

enum class Side : std::uint8_t { kSource = 0, kTarget = 1 };

inline constexpr Side opposite(Side side) { return side == Side::kSource ? Side::kTarget : Side::kSource; }
inline constexpr int side_index(Side side) { return static_cast<int>(side); }
// "source" or "target", for messages and JSON.
inline constexpr const char* side_name(Side side) { return side == Side::kSource ? "source" : "target"; }

}  // namespace mm
