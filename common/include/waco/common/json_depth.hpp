#pragma once
// How deeply JSON text nests, counted on its bytes before a parser sees them.
// nlohmann's parser, its serializer and its error messages recurse once per
// level, so a document nested a hundred thousand levels deep overflows the
// stack; every reader of outside JSON (results.json for `waco check` and
// `waco report`, rosbridge frames) scans first. Brackets inside strings do not
// count; a closing bracket never takes the depth below zero (so stray closers
// cannot buy extra levels). Pure function, any thread.

#include <cstddef>
#include <optional>
#include <string_view>

namespace waco::common {

// Where the text first opens more than the allowed number of arrays / objects.
struct JsonNestingExcess {
  std::size_t line = 1;   // 1-based line of the offending bracket
  std::size_t byte = 0;   // 0-based byte offset of the offending bracket
};

// The first '[' or '{' (outside strings) that opens level `max_depth` + 1;
// nullopt when the text never nests deeper than `max_depth`.
std::optional<JsonNestingExcess> FindJsonNestingBeyond(std::string_view text, std::size_t max_depth);

}  // namespace waco::common
