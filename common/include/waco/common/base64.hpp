#pragma once
// Base64 (RFC 4648, standard alphabet, '=' padding, no line breaks): the report
// embeds pictures with it, the run's log LiDAR sweeps (foxglove.PointCloud's
// `data`). Pure functions, any thread.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace waco::common {

// Appends the Base64 text of `bytes` to `out`.
void AppendBase64(std::string_view bytes, std::string& out);
std::string Base64(std::string_view bytes);
// The bytes of `text`; nullopt with `bad_at` (the offending character's
// offset) when it is not padded standard Base64.
std::optional<std::string> DecodeBase64(std::string_view text, std::size_t* bad_at = nullptr);

}  // namespace waco::common
