#include "waco/common/config.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "waco/common/io.hpp"

namespace waco::common {

namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Refuses text nested deeper than kMaxYamlNesting, before yaml-cpp sees it. A
// linear scan without recursion; the depth of a line is an upper estimate: the
// indentation levels open above it, the block items ("- ", "? ") on it and the
// open flow brackets. Quoted scalars, comments and block scalars (| >) are
// skipped. (yaml-cpp's own guard, at 2000 levels, remains behind this.)
void CheckYamlNesting(std::string_view text, const std::string& path) {
  std::vector<std::size_t> indents;  // columns of the open indentation levels
  int flow = 0;                      // open [ and {
  char quote = 0;                    // inside a quoted scalar (may span lines)
  long block_scalar_indent = -1;     // inside a block scalar: skip lines indented more
  std::size_t line = 0;
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++line) {
    const std::size_t eol = std::min(text.find('\n', i), n);
    std::size_t col = 0;
    while (i + col < eol && text[i + col] == ' ') ++col;
    std::size_t j = i + col;
    const bool blank = j == eol || text[j] == '\r' || text[j] == '#';
    if (quote == 0 && flow == 0) {
      if (block_scalar_indent >= 0 && (blank || static_cast<long>(col) > block_scalar_indent)) {
        i = eol + 1;
        continue;
      }
      block_scalar_indent = -1;
      if (!blank) {
        if (col == 0 && (text.substr(j, 3) == "---" || text.substr(j, 3) == "...") && (j + 3 >= eol || IsBlank(text[j + 3]))) {
          indents.clear();  // a document marker
          j += 3;
        } else {
          while (!indents.empty() && indents.back() > col) indents.pop_back();
          if (indents.empty() || indents.back() < col) indents.push_back(col);
        }
      }
    } else if (quote != 0) {
      j = i;
    }
    int items = 0;                  // block items opened on this line
    bool token = quote == 0;        // at the start of a token
    const auto check = [&] {
      if (static_cast<long>(indents.size()) + items + flow > kMaxYamlNesting)
        throw ConfigError(path + ":" + std::to_string(line + 1) + ": YAML nested deeper than " +
                          std::to_string(kMaxYamlNesting) + " levels; refused");
    };
    for (; j < eol; ++j) {
      const char c = text[j];
      if (quote == '"') {
        if (c == '\\') ++j;
        else if (c == '"') quote = 0, token = false;
        continue;
      }
      if (quote == '\'') {
        if (c == '\'' && j + 1 < eol && text[j + 1] == '\'') ++j;
        else if (c == '\'') quote = 0, token = false;
        continue;
      }
      if (IsBlank(c)) continue;
      const bool blank_after = j + 1 >= eol || IsBlank(text[j + 1]);
      if (c == '#' && (j == i || IsBlank(text[j - 1]))) break;  // a comment
      if (c == '[' || c == '{') {
        ++flow, token = true;
        check();
      } else if (c == ']' || c == '}') {
        if (flow > 0) --flow;
        token = false;
      } else if (c == ',' && flow > 0) {
        token = true;
      } else if (token && (c == '-' || c == '?') && blank_after) {
        if (flow == 0) ++items;
        check();
      } else if (c == ':' && (blank_after || flow > 0)) {
        token = true;
      } else if (token && (c == '\'' || c == '"')) {
        quote = c;
      } else if (token && flow == 0 && (c == '|' || c == '>')) {
        block_scalar_indent = static_cast<long>(col);
        break;  // the rest of the line is the block scalar's header
      } else if (token && (c == '&' || c == '!')) {  // an anchor or a tag: a node follows
        while (j + 1 < eol && !IsBlank(text[j + 1]) && std::string_view(",[]{}").find(text[j + 1]) == std::string_view::npos) ++j;
      } else {
        token = false;
      }
    }
    check();
    i = eol + 1;
  }
}

// Throws at the second occurrence of a key in any mapping (yaml-cpp keeps both
// pairs and lookups find the first). Walks the tree once with an explicit stack;
// a node reached again through an alias is skipped (a node's start position is
// unique), so the cost stays linear in the file.
void RejectDuplicateKeys(const YAML::Node& root, const std::string& path) {
  std::vector<YAML::Node> todo{root};
  std::unordered_set<int> seen;  // start positions of the collections visited
  while (!todo.empty()) {
    const YAML::Node node = todo.back();
    todo.pop_back();
    if (!node.IsMap() && !node.IsSequence()) continue;
    if (!seen.insert(node.Mark().pos).second) continue;
    if (node.IsSequence()) {
      for (const auto& e : node) todo.push_back(e);
      continue;
    }
    std::unordered_map<std::string, int> first_line;
    for (const auto& kv : node) {
      const int key_line = kv.first.Mark().line + 1;
      // The readers take keys as text (a raw yaml-cpp "bad conversion" otherwise).
      if (!kv.first.IsScalar() && !kv.first.IsNull())
        throw ConfigError(path + ":" + std::to_string(key_line) + ": a key that is a " +
                          (kv.first.IsMap() ? "mapping" : "list") + ": keys are names");
      if (kv.first.IsScalar()) {
        const auto [it, fresh] = first_line.emplace(kv.first.Scalar(), key_line);
        if (!fresh)
          throw ConfigError(path + ":" + std::to_string(key_line) + ": key '" + kv.first.Scalar() +
                            "' appears twice (first at line " + std::to_string(it->second) + ")");
      }
      todo.push_back(kv.second);
    }
  }
}

// Where the first two documents of `text` start (fewer when it has fewer),
// reading every event of them: a syntax error in either throws YAML::Exception.
// At most two: yaml-cpp's LoadAll loops forever on some malformed text (e.g.
// ",  i-{p", tests/fuzz/corpus/task_yaml/crash-loadall-endless-documents): its
// parser reports an empty document at the same place again and again.
std::vector<YAML::Mark> DocumentStarts(const std::string& text) {
  struct Starts : YAML::EventHandler {
    std::vector<YAML::Mark> marks;
    void OnDocumentStart(const YAML::Mark& mark) override { marks.push_back(mark); }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  } starts;
  std::istringstream in(text);
  YAML::Parser parser(in);
  constexpr int kDocumentsRead = 2;   // the second one is refused
  for (int i = 0; i < kDocumentsRead && parser.HandleNextDocument(starts); ++i) {
  }
  return starts.marks;
}

}  // namespace

YAML::Node LoadYamlFile(const std::string& path) {
  std::string text;
  try {
    text = ReadInputFile(path, kMaxConfigFileBytes);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  // A NUL byte never occurs in YAML text (a binary file, or one cut by a crash).
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos)
    throw ConfigError(path + ":" + std::to_string(std::count(text.begin(), text.begin() + nul, '\n') + 1) +
                      ": byte " + std::to_string(nul) + " is NUL: not a text (YAML) file");
  CheckYamlNesting(text, path);
  YAML::Node root;
  std::vector<YAML::Mark> documents;
  try {
    documents = DocumentStarts(text);   // every event read, so that a syntax error after the first is not ignored
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (documents.size() > 1 && documents[1].pos == documents[0].pos)
    throw ConfigError(path + ":" + std::to_string(documents[1].line + 1) +
                      ": YAML syntax error: the YAML parser cannot read on from here");
  if (documents.size() > 1)
    throw ConfigError(path + ":" + std::to_string(documents[1].line + 1) +
                      ": a second YAML document ('---'): a configuration file holds one");
  RejectDuplicateKeys(root, path);
  return root;
}

std::string ConfigContext::Describe(const YAML::Node& node) const {
  std::ostringstream s;
  s << (file.empty() ? "<yaml>" : file);
  if (node.IsDefined() && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
  s << ": " << (field.empty() ? "<root>" : field);
  return s.str();
}

ConfigContext ConfigContext::Child(const std::string& key) const {
  return {file, field.empty() ? key : field + "." + key};
}

ConfigContext ConfigContext::Index(std::size_t i) const {
  return {file, field + "[" + std::to_string(i) + "]"};
}

void ThrowConfigError(const ConfigContext& ctx, const YAML::Node& node, const std::string& message) {
  throw ConfigError(ctx.Describe(node) + ": " + message);
}

void RequirePositive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) + ": must be positive");
}
void RequireNonNegative(double value, const char* field) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) + ": must be >= 0");
}
std::string NumberText(double value) {
  std::ostringstream s;
  s << value;   // default stream format: %g, 6 significant digits
  return s.str();
}

void RequireInRange(double value, double lo, double hi, const char* field) {
  if (!(value >= lo && value <= hi))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) + ": must be in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

YamlSection LoadYamlSection(const std::string& path, const std::string& key) {
  const YAML::Node root = LoadYamlFile(path);
  const ConfigContext ctx{path, ""};
  FieldReader top(root, ctx);
  top.Known(key);
  top.RejectUnknownKeys();
  if (!root[key]) ThrowConfigError(ctx, root, "missing key '" + key + "'");
  return {root[key], ctx.Child(key)};
}

}  // namespace waco::common
