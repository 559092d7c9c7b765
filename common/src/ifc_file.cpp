#include "waco/common/ifc_file.hpp"

#include "waco/common/io.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace waco::common::ifc {
namespace {

// ---------------------------------------------------------------- strings

constexpr char32_t kMaxCodePoint = 0x10FFFF;
constexpr char32_t kHighSurrogate = 0xD800;   // first high (leading) surrogate
constexpr char32_t kLowSurrogate = 0xDC00;    // first low (trailing) surrogate
constexpr char32_t kSurrogateEnd = 0xE000;    // one past the last low surrogate
constexpr char32_t kSupplementary = 0x10000;  // first code point beyond the BMP
constexpr int kSurrogateBits = 10;
constexpr char32_t kUpperHalf = 0x80;         // \S\c is c + 128
constexpr int kUtf16Digits = 4;               // hex digits of one \X2\ code unit
constexpr int kUcs4Digits = 8;                // hex digits of one \X4\ code point
constexpr int kByteDigits = 2;                // hex digits of \X\hh
constexpr std::string_view kHexRunEnd = "\\X0\\";
constexpr std::size_t kSnippet = 16;          // characters of context in messages

// UTF-8 (RFC 3629): 1 byte below U+0080, 2 below U+0800, 3 below U+10000, else 4;
// lead bytes 0xxxxxxx, 110xxxxx, 1110xxxx, 11110xxx, then 10xxxxxx.
void AppendUtf8(char32_t cp, std::string& out) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < kSupplementary) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

[[noreturn]] void BadEscape(std::string_view raw, std::size_t at, const std::string& why) {
  throw std::invalid_argument("bad string escape at offset " + std::to_string(at) + " ('" +
                              std::string(raw.substr(at, kSnippet)) + "'): " + why);
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// `n` hex digits at raw[pos]; the escape began at `esc`.
char32_t ReadHex(std::string_view raw, std::size_t pos, int n, std::size_t esc) {
  char32_t v = 0;
  for (int i = 0; i < n; ++i) {
    const int d = pos + i < raw.size() ? HexDigit(raw[pos + i]) : -1;
    if (d < 0) BadEscape(raw, esc, "expected " + std::to_string(n) + " hex digits");
    v = (v << 4) | static_cast<char32_t>(d);
  }
  return v;
}

bool IsSurrogate(char32_t u) { return u >= kHighSurrogate && u < kSurrogateEnd; }

// \X2\ (`digits` 4: UTF-16 code units) or \X4\ (8: code points) up to \X0\;
// `pos` is at the first digit. Returns the position after \X0\.
std::size_t DecodeHexRun(std::string_view raw, std::size_t esc, std::size_t pos, int digits, std::string& out) {
  char32_t high = 0;   // a high surrogate waiting for its low one
  while (raw.substr(pos, kHexRunEnd.size()) != kHexRunEnd) {
    if (pos >= raw.size()) BadEscape(raw, esc, "unterminated, expected \\X0\\");
    const char32_t u = ReadHex(raw, pos, digits, esc);
    pos += digits;
    if (digits == kUcs4Digits) {
      if (u > kMaxCodePoint || IsSurrogate(u)) BadEscape(raw, esc, "code point out of range");
      AppendUtf8(u, out);
    } else if (high != 0) {
      if (u < kLowSurrogate || u >= kSurrogateEnd) BadEscape(raw, esc, "high surrogate without a low one");
      AppendUtf8(kSupplementary + ((high - kHighSurrogate) << kSurrogateBits) + (u - kLowSurrogate), out);
      high = 0;
    } else if (u >= kHighSurrogate && u < kLowSurrogate) {
      high = u;
    } else if (IsSurrogate(u)) {
      BadEscape(raw, esc, "low surrogate without a high one");
    } else {
      AppendUtf8(u, out);
    }
  }
  if (high != 0) BadEscape(raw, esc, "high surrogate without a low one");
  return pos + kHexRunEnd.size();
}

// The escape at raw[pos] == '\'; returns the position after it.
std::size_t DecodeEscape(std::string_view raw, std::size_t pos, std::string& out) {
  const std::string_view rest = raw.substr(pos + 1);
  auto starts = [&](std::string_view s) { return rest.substr(0, s.size()) == s; };
  if (starts("\\")) {
    out += '\\';
    return pos + 2;
  }
  if (starts("X2\\")) return DecodeHexRun(raw, pos, pos + 4, kUtf16Digits, out);
  if (starts("X4\\")) return DecodeHexRun(raw, pos, pos + 4, kUcs4Digits, out);
  if (starts("X0\\")) BadEscape(raw, pos, "\\X0\\ without \\X2\\ or \\X4\\");
  if (starts("X\\")) {
    AppendUtf8(ReadHex(raw, pos + 3, kByteDigits, pos), out);
    return pos + 3 + kByteDigits;
  }
  if (starts("S\\")) {
    const std::size_t c = pos + 3;
    if (c >= raw.size() || raw[c] < ' ' || raw[c] > '~') BadEscape(raw, pos, "\\S\\ needs a character from ' ' to '~'");
    const bool quote = raw[c] == '\'';   // written doubled, as everywhere in a string
    if (quote && (c + 1 >= raw.size() || raw[c + 1] != '\'')) BadEscape(raw, pos, "lone quote after \\S\\");
    AppendUtf8(static_cast<unsigned char>(raw[c]) + kUpperHalf, out);
    return c + (quote ? 2 : 1);
  }
  if (rest.size() >= 3 && rest[0] == 'P' && rest[2] == '\\') {
    if (rest[1] < 'A' || rest[1] > 'I') BadEscape(raw, pos, "code page must be A to I");
    return pos + 4;   // pages other than A (ISO 8859-1) are read as A
  }
  BadEscape(raw, pos, "unknown escape");
}

// ---------------------------------------------------------------- lexing and parsing

bool IsLetter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsNameChar(char c) { return IsLetter(c) || IsDigit(c) || c == '_'; }
bool IsHexChar(char c) { return HexDigit(c) >= 0; }

std::string Upper(std::string_view s) {
  std::string u(s);
  for (char& c : u)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return u;
}

// Recursive descent over the exchange structure; one pass, each token read once.
class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {}
  void File(std::vector<Instance>& header, std::vector<Instance>& data);

 private:
  [[noreturn]] void Fail(const std::string& what, int line = 0) const;
  std::string Next() const;
  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek();
  void Expect(char c, const char* where);
  std::string_view Keyword();
  void ExpectKeyword(std::string_view keyword);
  void Header(std::vector<Instance>& header);
  void Data(std::vector<Instance>& data);
  Instance DataInstance();
  void Complex();
  std::vector<Value> List(int depth);
  Value Parameter(int depth);
  Value String();
  Value Enum();
  Value Number();
  Value Binary();
  std::string_view Delimited(char close, bool (*is_member)(char), const char* what);
  Value Typed(int depth);
  int Id();
  std::size_t SkipDigits();

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int id_ = 0;                  // the instance being read (0: none), for messages
  std::string_view type_;       // its entity name as written
};

void Parser::Fail(const std::string& what, int line) const {
  std::string msg = source_ + ":" + std::to_string(line > 0 ? line : line_) + ": ";
  if (id_ > 0) msg += "#" + std::to_string(id_) + (type_.empty() ? "" : " " + std::string(type_)) + ": ";
  throw std::runtime_error(msg + what);
}

// The text at the current position, for messages.
std::string Parser::Next() const {
  if (AtEnd()) return "end of file";
  std::size_t end = pos_;
  while (end < text_.size() && end - pos_ < kSnippet && text_[end] != '\n' && text_[end] != '\r') ++end;
  return "'" + std::string(text_.substr(pos_, end - pos_)) + "'";
}

// Skips white space and comments; the next character, or '\0' at the end.
char Parser::Peek() {
  while (!AtEnd()) {
    const char c = text_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++pos_;
    } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
      const std::size_t end = text_.find("*/", pos_ + 2);
      if (end == std::string_view::npos) Fail("unterminated comment");
      line_ += static_cast<int>(std::count(text_.begin() + pos_, text_.begin() + end, '\n'));
      pos_ = end + 2;
    } else {
      return c;
    }
  }
  return '\0';
}

void Parser::Expect(char c, const char* where) {
  if (Peek() != c || AtEnd()) Fail(std::string("expected '") + c + "' " + where + ", got " + Next());
  ++pos_;
}

// [A-Za-z][A-Za-z0-9_-]* (the hyphen for ISO-10303-21), or empty.
std::string_view Parser::Keyword() {
  if (!IsLetter(Peek())) return {};
  const std::size_t start = pos_;
  while (!AtEnd() && (IsNameChar(text_[pos_]) || text_[pos_] == '-')) ++pos_;
  return text_.substr(start, pos_ - start);
}

void Parser::ExpectKeyword(std::string_view keyword) {
  const std::size_t at = pos_;
  const int line = line_;
  if (Upper(Keyword()) != keyword) {
    pos_ = at;
    Fail("expected " + std::string(keyword) + ", got " + Next(), line);
  }
  Expect(';', ("after " + std::string(keyword)).c_str());
}

void Parser::File(std::vector<Instance>& header, std::vector<Instance>& data) {
  Peek();
  if (Upper(text_.substr(pos_, std::strlen("ISO-10303-21"))) != "ISO-10303-21")
    Fail("not a STEP file: expected ISO-10303-21;, got " + Next());
  ExpectKeyword("ISO-10303-21");
  ExpectKeyword("HEADER");
  Header(header);
  for (;;) {
    Peek();
    const int line = line_;
    const std::size_t at = pos_;
    const std::string section = Upper(Keyword());
    if (section == "END-ISO-10303-21") {
      Expect(';', "after END-ISO-10303-21");
      return;   // what follows the exchange structure is not read
    }
    pos_ = at;
    if (section != "DATA") Fail("expected DATA or END-ISO-10303-21, got " + Next(), line);
    Keyword();
    if (Peek() == '(') List(1);   // DATA(name, schemas) of edition 3
    Expect(';', "after DATA");
    Data(data);
  }
}

void Parser::Header(std::vector<Instance>& header) {
  for (;;) {
    Peek();
    Instance h;
    h.line = line_;
    const std::string_view name = Keyword();
    if (name.empty()) Fail("expected a header entity or ENDSEC, got " + Next());
    h.type = Upper(name);
    if (h.type == "ENDSEC") {
      Expect(';', "after ENDSEC");
      return;
    }
    if (Peek() != '(') Fail("expected '(' after header entity " + h.type + ", got " + Next());
    h.args = List(1);
    Expect(';', ("after header entity " + h.type).c_str());
    header.push_back(std::move(h));
  }
}

void Parser::Data(std::vector<Instance>& data) {
  for (;;) {
    if (Peek() == '#') {
      data.push_back(DataInstance());
      continue;
    }
    if (AtEnd()) Fail("end of file in the DATA section, expected ENDSEC;");
    const std::size_t at = pos_;
    if (Upper(Keyword()) == "ENDSEC") {
      Expect(';', "after ENDSEC");
      return;
    }
    pos_ = at;
    Fail("expected an instance '#id=...;' or ENDSEC in the DATA section, got " + Next());
  }
}

Instance Parser::DataInstance() {
  Instance inst;
  Peek();
  inst.line = line_;
  inst.id = Id();
  id_ = inst.id;
  type_ = {};
  Expect('=', "after the instance name");
  if (Peek() == '(') {
    Complex();
  } else {
    type_ = Keyword();
    if (type_.empty()) Fail("expected an entity name or '(' after '=', got " + Next());
    inst.type = Upper(type_);
    if (Peek() != '(') Fail("expected '(' after the entity name, got " + Next());
    inst.args = List(1);
  }
  Expect(';', "at the end of the instance");
  id_ = 0;
  type_ = {};
  return inst;
}

// (A(...)B(...)...): read for its syntax, kept without type or args.
void Parser::Complex() {
  Expect('(', "to open a complex instance");
  std::size_t parts = 0;
  while (Peek() != ')') {
    const std::string_view part = Keyword();
    if (part.empty()) Fail("expected an entity name or ')' in a complex instance, got " + Next());
    if (Peek() != '(') Fail("expected '(' after " + std::string(part) + ", got " + Next());
    List(2);
    ++parts;
  }
  if (parts == 0) Fail("empty complex instance");
  ++pos_;
}

std::vector<Value> Parser::List(int depth) {
  if (depth > kMaxNesting) Fail("parameter lists nested deeper than " + std::to_string(kMaxNesting) + " levels");
  const int open_line = line_;
  Expect('(', "to open a parameter list");
  std::vector<Value> items;
  if (Peek() == ')') {
    ++pos_;
    return items;
  }
  for (;;) {
    items.push_back(Parameter(depth));
    const char c = Peek();
    if (AtEnd()) Fail("end of file in a parameter list opened at line " + std::to_string(open_line));
    ++pos_;
    if (c == ')') return items;
    if (c != ',') {
      --pos_;
      Fail("expected ',' or ')' in a parameter list, got " + Next());
    }
  }
}

Value Parser::Parameter(int depth) {
  const char c = Peek();
  Value v;
  if (AtEnd()) Fail("end of file, expected a parameter");
  switch (c) {
    case '$': v.type = Value::Type::kNull; ++pos_; return v;
    case '*': v.type = Value::Type::kDerived; ++pos_; return v;
    case '\'': return String();
    case '.': return Enum();
    case '"': return Binary();
    case '#': v.type = Value::Type::kRef; v.ref = Id(); return v;
    case '(': v.type = Value::Type::kList; v.items = List(depth + 1); return v;
    default: break;
  }
  if (IsDigit(c) || c == '+' || c == '-') return Number();
  if (IsLetter(c)) return Typed(depth);
  Fail("expected a parameter, got " + Next());
}

Value Parser::String() {
  const int start_line = line_;
  const std::size_t open = pos_;
  std::size_t close = open + 1;
  for (;;) {
    close = text_.find('\'', close);
    if (close == std::string_view::npos) Fail("unterminated string", start_line);
    if (close + 1 < text_.size() && text_[close + 1] == '\'') {
      close += 2;   // '' is a quote inside the string
      continue;
    }
    break;
  }
  const std::string_view raw = text_.substr(open + 1, close - open - 1);
  line_ += static_cast<int>(std::count(raw.begin(), raw.end(), '\n'));
  pos_ = close + 1;
  Value v;
  v.type = Value::Type::kString;
  try {
    v.text = DecodeString(raw);
  } catch (const std::invalid_argument& e) {
    Fail(std::string("string '") + std::string(raw.substr(0, kSnippet)) + "': " + e.what(), start_line);
  }
  return v;
}

// The token from the opening delimiter at pos_ to `close`: one or more
// characters `is_member` accepts; returns them and moves past `close`.
std::string_view Parser::Delimited(char close, bool (*is_member)(char), const char* what) {
  const std::size_t start = ++pos_;
  while (!AtEnd() && is_member(text_[pos_])) ++pos_;
  if (pos_ == start || AtEnd() || text_[pos_] != close) {
    pos_ = start - 1;
    Fail(std::string("bad ") + what + ", got " + Next());
  }
  return text_.substr(start, pos_++ - start);
}

Value Parser::Enum() {
  Value v;
  v.type = Value::Type::kEnum;
  v.text = Upper(Delimited('.', IsNameChar, "enumeration, expected .NAME."));
  return v;
}

std::size_t Parser::SkipDigits() {
  const std::size_t start = pos_;
  while (!AtEnd() && IsDigit(text_[pos_])) ++pos_;
  return pos_ - start;
}

// [+-]digits[.digits][E[+-]digits]: an integer, or a real with '.' or an exponent.
Value Parser::Number() {
  const std::size_t start = pos_;
  if (text_[pos_] == '+' || text_[pos_] == '-') ++pos_;
  bool real = false;
  bool ok = SkipDigits() > 0;
  if (ok && !AtEnd() && text_[pos_] == '.') {
    real = true;
    ++pos_;
    SkipDigits();
  }
  if (ok && !AtEnd() && (text_[pos_] == 'E' || text_[pos_] == 'e')) {
    real = true;
    ++pos_;
    if (!AtEnd() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
    ok = SkipDigits() > 0;
  }
  const std::string_view token = text_.substr(start, pos_ - start);
  if (!ok) {
    pos_ = start;
    Fail("bad number " + Next());
  }
  const std::string_view body = token[0] == '+' ? token.substr(1) : token;   // from_chars takes no '+'
  Value v;
  v.type = real ? Value::Type::kReal : Value::Type::kInteger;
  const auto r = real ? std::from_chars(body.data(), body.data() + body.size(), v.real)
                      : std::from_chars(body.data(), body.data() + body.size(), v.integer);
  if (r.ec != std::errc() || r.ptr != body.data() + body.size())
    Fail("number " + std::string(token) + " is out of range", line_);
  return v;
}

// "hex": the first digit (0-3) counts the unused bits of the first byte.
Value Parser::Binary() {
  Value v;
  v.type = Value::Type::kBinary;
  v.text = Upper(Delimited('"', IsHexChar, "binary, expected \"hex digits\""));
  if (v.text[0] > '3') Fail("bad binary \"" + v.text + "\": its first digit (the unused bits) must be 0 to 3");
  return v;
}

// TYPE(parameter), e.g. IFCLABEL('x').
Value Parser::Typed(int depth) {
  Value v;
  v.type = Value::Type::kTyped;
  v.text = Upper(Keyword());
  if (Peek() != '(') Fail("expected '(' after typed value " + v.text + ", got " + Next());
  v.items = List(depth + 1);
  if (v.items.size() != 1)
    Fail("typed value " + v.text + " takes one parameter, got " + std::to_string(v.items.size()));
  return v;
}

// #digits, as an instance name or a reference.
int Parser::Id() {
  const std::size_t hash = pos_;
  ++pos_;
  if (SkipDigits() == 0) {
    pos_ = hash;
    Fail("bad reference " + Next() + ", expected '#' and digits");
  }
  int id = 0;
  const auto r = std::from_chars(text_.data() + hash + 1, text_.data() + pos_, id);
  if (r.ec != std::errc() || id <= 0)
    Fail("reference " + std::string(text_.substr(hash, pos_ - hash)) + " is out of range (1 to 2^31-1)");
  return id;
}

}  // namespace

std::string DecodeString(std::string_view raw) {
  std::string out;
  out.reserve(raw.size());
  std::size_t pos = 0;
  while (pos < raw.size()) {
    const char c = raw[pos];
    if (c == '\\') {
      pos = DecodeEscape(raw, pos, out);
    } else if (c == '\'') {
      if (pos + 1 >= raw.size() || raw[pos + 1] != '\'') BadEscape(raw, pos, "lone quote, write ''");
      out += '\'';
      pos += 2;
    } else {
      if (c != '\n' && c != '\r') out += c;
      ++pos;
    }
  }
  return out;
}

StepFile StepFile::Parse(std::string_view text, const std::string& source) {
  StepFile f;
  f.source_ = source;
  Parser(text, f.source_).File(f.header_, f.instances_);
  f.index_.reserve(f.instances_.size());
  for (std::size_t i = 0; i < f.instances_.size(); ++i) {
    const Instance& inst = f.instances_[i];
    const auto [it, fresh] = f.index_.emplace(inst.id, i);
    if (!fresh)
      throw std::runtime_error(source + ":" + std::to_string(inst.line) + ": duplicate instance #" +
                               std::to_string(inst.id) + " (first at line " +
                               std::to_string(f.instances_[it->second].line) + ")");
  }
  return f;
}

StepFile StepFile::Load(const std::string& path) {
  return Parse(ReadInputFile(path, kMaxModelFileBytes), path);
}

const Instance* StepFile::Find(int id) const {
  const auto it = index_.find(id);
  return it == index_.end() ? nullptr : &instances_[it->second];
}

std::vector<std::string> StepFile::schemas() const {
  std::vector<std::string> names;
  for (const Instance& h : header_) {
    if (h.type != "FILE_SCHEMA" || h.args.empty() || h.args[0].type != Value::Type::kList) continue;
    for (const Value& v : h.args[0].items)
      if (v.type == Value::Type::kString) names.push_back(v.text);
  }
  return names;
}

// ---------------------------------------------------------------- IFC metadata

namespace {

constexpr int kNoAttribute = -1;

enum class EntityKind {
  kElement,   // an element or a space: a Product
  kSpatial,   // spatial structure: site, building, storey (and IFC4x3 facilities)
  kOther      // known not to be a product of interest (project, annotation, group, ...)
};

struct EntityInfo {
  const char* name;                    // CamelCase
  EntityKind kind = EntityKind::kElement;
  int predefined_2x3 = kNoAttribute;   // argument of PredefinedType (or ShapeType) in IFC2x3
  int predefined_4 = kNoAttribute;     // ... in IFC4
  bool sized = false;                  // OverallHeight (8), OverallWidth (9): doors, windows
};

// IFC4 puts PredefinedType of building elements after the 8 IfcElement attributes.
constexpr int kElementPredefined = 8;
constexpr int kDoorPredefined4 = 10;         // after OverallHeight, OverallWidth
constexpr int kSpacePredefined4 = 9;         // after LongName, CompositionType
constexpr int kStairFlightPredefined4 = 12;  // after risers, treads, riser height, tread length
constexpr int kAssemblyPredefined = 9;       // after AssemblyPlace
constexpr int kFastenerPredefined4 = 10;     // after NominalDiameter, NominalLength

constexpr EntityKind kSpatial = EntityKind::kSpatial;
constexpr EntityKind kOther = EntityKind::kOther;
constexpr EntityKind kElement = EntityKind::kElement;
constexpr int kNone = kNoAttribute;
constexpr int kPt = kElementPredefined;

// The entities this reader knows by name. IFC2x3 positions from the IFC2x3 TC1
// specification, IFC4 from IFC4 ADD2 TC1.
const EntityInfo kEntities[] = {
    {"IfcProject", kOther}, {"IfcSite", kSpatial}, {"IfcBuilding", kSpatial}, {"IfcBuildingStorey", kSpatial},
    {"IfcFacility", kSpatial}, {"IfcFacilityPart", kSpatial}, {"IfcBridge", kSpatial}, {"IfcBridgePart", kSpatial},
    {"IfcRoad", kSpatial}, {"IfcRoadPart", kSpatial}, {"IfcRailway", kSpatial}, {"IfcRailwayPart", kSpatial},
    {"IfcMarineFacility", kSpatial}, {"IfcMarinePart", kSpatial},
    {"IfcAnnotation", kOther}, {"IfcGrid", kOther}, {"IfcProxy", kOther}, {"IfcDistributionPort", kOther},
    {"IfcTask", kOther}, {"IfcProcedure", kOther}, {"IfcEvent", kOther}, {"IfcActor", kOther},
    {"IfcOccupant", kOther}, {"IfcGroup", kOther}, {"IfcZone", kOther}, {"IfcSystem", kOther},
    {"IfcSpatialZone", kOther}, {"IfcStructuralAnalysisModel", kOther},
    {"IfcSpace", kElement, kNone, kSpacePredefined4},
    {"IfcWall", kElement, kNone, kPt}, {"IfcWallStandardCase", kElement, kNone, kPt},
    {"IfcWallElementedCase", kElement, kNone, kPt}, {"IfcCurtainWall", kElement, kNone, kPt},
    {"IfcSlab", kElement, kPt, kPt}, {"IfcSlabStandardCase", kElement, kPt, kPt},
    {"IfcSlabElementedCase", kElement, kPt, kPt}, {"IfcRoof", kElement, kPt, kPt},
    {"IfcDoor", kElement, kNone, kDoorPredefined4, true}, {"IfcDoorStandardCase", kElement, kNone, kDoorPredefined4, true},
    {"IfcWindow", kElement, kNone, kDoorPredefined4, true},
    {"IfcWindowStandardCase", kElement, kNone, kDoorPredefined4, true},
    {"IfcStair", kElement, kPt, kPt}, {"IfcStairFlight", kElement, kNone, kStairFlightPredefined4},
    {"IfcRamp", kElement, kPt, kPt}, {"IfcRampFlight", kElement, kNone, kPt}, {"IfcRailing", kElement, kPt, kPt},
    {"IfcColumn", kElement, kNone, kPt}, {"IfcColumnStandardCase", kElement, kNone, kPt},
    {"IfcBeam", kElement, kNone, kPt}, {"IfcBeamStandardCase", kElement, kNone, kPt},
    {"IfcMember", kElement, kNone, kPt}, {"IfcMemberStandardCase", kElement, kNone, kPt},
    {"IfcPlate", kElement, kNone, kPt}, {"IfcPlateStandardCase", kElement, kNone, kPt},
    {"IfcCovering", kElement, kPt, kPt}, {"IfcFooting", kElement, kPt, kPt}, {"IfcPile", kElement, kPt, kPt},
    {"IfcBuildingElementProxy", kElement, kNone, kPt}, {"IfcBuildingElementPart", kElement, kNone, kPt},
    {"IfcChimney", kElement, kNone, kPt}, {"IfcShadingDevice", kElement, kNone, kPt},
    {"IfcFurnishingElement", kElement}, {"IfcFurniture", kElement, kNone, kPt},
    {"IfcSystemFurnitureElement", kElement, kNone, kPt},
    {"IfcOpeningElement", kElement, kNone, kPt}, {"IfcOpeningStandardCase", kElement, kNone, kPt},
    {"IfcProjectionElement", kElement, kNone, kPt}, {"IfcTransportElement", kElement, kPt, kPt},
    {"IfcElementAssembly", kElement, kAssemblyPredefined, kAssemblyPredefined},
    {"IfcDiscreteAccessory", kElement, kNone, kPt}, {"IfcFastener", kElement, kNone, kPt},
    {"IfcMechanicalFastener", kElement, kNone, kFastenerPredefined4},
    {"IfcReinforcingBar", kElement}, {"IfcReinforcingMesh", kElement}, {"IfcTendon", kElement},
    {"IfcEquipmentElement", kElement}, {"IfcVirtualElement", kElement}, {"IfcCivilElement", kElement},
    {"IfcGeographicElement", kElement, kNone, kPt},
    {"IfcDistributionElement", kElement}, {"IfcDistributionFlowElement", kElement},
    {"IfcDistributionControlElement", kElement}, {"IfcDistributionChamberElement", kElement, kNone, kPt},
    {"IfcFlowTerminal", kElement}, {"IfcFlowSegment", kElement}, {"IfcFlowFitting", kElement},
    {"IfcFlowController", kElement}, {"IfcFlowMovingDevice", kElement}, {"IfcFlowStorageDevice", kElement},
    {"IfcFlowTreatmentDevice", kElement}, {"IfcEnergyConversionDevice", kElement},
    {"IfcAirTerminal", kElement, kNone, kPt}, {"IfcSanitaryTerminal", kElement, kNone, kPt},
    {"IfcLightFixture", kElement, kNone, kPt}, {"IfcLamp", kElement, kNone, kPt},
    {"IfcOutlet", kElement, kNone, kPt}, {"IfcSwitchingDevice", kElement, kNone, kPt},
    {"IfcPipeSegment", kElement, kNone, kPt}, {"IfcDuctSegment", kElement, kNone, kPt},
    {"IfcPipeFitting", kElement, kNone, kPt}, {"IfcDuctFitting", kElement, kNone, kPt},
    {"IfcCableCarrierSegment", kElement, kNone, kPt}, {"IfcCableSegment", kElement, kNone, kPt},
    {"IfcValve", kElement, kNone, kPt}, {"IfcPump", kElement, kNone, kPt}, {"IfcFan", kElement, kNone, kPt},
    {"IfcBoiler", kElement, kNone, kPt}, {"IfcSpaceHeater", kElement, kNone, kPt},
    {"IfcFireSuppressionTerminal", kElement, kNone, kPt}, {"IfcElectricAppliance", kElement, kNone, kPt},
    {"IfcSensor", kElement, kNone, kPt}, {"IfcAlarm", kElement, kNone, kPt},
    {"IfcUnitaryEquipment", kElement, kNone, kPt}, {"IfcTank", kElement, kNone, kPt},
};

// The table by upper-case name (as entities stand in the file).
const EntityInfo* FindEntity(const std::string& upper) {
  static const std::unordered_map<std::string, const EntityInfo*> by_name = [] {
    std::unordered_map<std::string, const EntityInfo*> m;
    for (const EntityInfo& e : kEntities) m.emplace(Upper(e.name), &e);
    return m;
  }();
  const auto it = by_name.find(upper);
  return it == by_name.end() ? nullptr : it->second;
}

// IFCWALL -> IfcWall from the table; else "Ifc" + the rest capitalized (IFCFOOBAR -> IfcFoobar).
std::string CamelCaseEntity(const std::string& upper, const EntityInfo* info) {
  if (info != nullptr) return info->name;
  const std::size_t prefix = upper.rfind("IFC", 0) == 0 ? 3 : 0;
  std::string name = prefix > 0 ? "Ifc" : "";
  for (std::size_t i = prefix; i < upper.size(); ++i) {
    const char c = upper[i];
    name += i == prefix || c < 'A' || c > 'Z' ? c : static_cast<char>(c - 'A' + 'a');
  }
  return name;
}

// An attribute: its position (0-based) and name, for access and messages.
struct Field {
  std::size_t index;
  const char* name;
};
constexpr Field kGlobalId{0, "GlobalId"};
constexpr Field kName{2, "Name"};
constexpr Field kElevation{9, "Elevation"};             // IfcBuildingStorey
constexpr Field kOverallHeight{8, "OverallHeight"};     // IfcDoor, IfcWindow
constexpr Field kOverallWidth{9, "OverallWidth"};
constexpr Field kUnitsInContext{8, "UnitsInContext"};   // IfcProject
constexpr Field kUnits{0, "Units"};                     // IfcUnitAssignment
constexpr Field kUnitType{1, "UnitType"};               // IfcSIUnit, IfcConversionBasedUnit
constexpr Field kPrefix{2, "Prefix"};                   // IfcSIUnit
constexpr Field kSiName{3, "Name"};
constexpr Field kConversionFactor{3, "ConversionFactor"};   // IfcConversionBasedUnit
constexpr Field kValueComponent{0, "ValueComponent"};       // IfcMeasureWithUnit
constexpr Field kUnitComponent{1, "UnitComponent"};

// Units a conversion-based unit may be defined through before it is taken for a cycle.
constexpr int kMaxUnitChain = 8;

struct SiPrefix {
  const char* name;
  double factor;
};
constexpr SiPrefix kSiPrefixes[] = {
    {"EXA", 1e18}, {"PETA", 1e15}, {"TERA", 1e12}, {"GIGA", 1e9},   {"MEGA", 1e6},   {"KILO", 1e3},
    {"HECTO", 1e2}, {"DECA", 1e1}, {"DECI", 1e-1}, {"CENTI", 1e-2}, {"MILLI", 1e-3}, {"MICRO", 1e-6},
    {"NANO", 1e-9}, {"PICO", 1e-12}, {"FEMTO", 1e-15}, {"ATTO", 1e-18},
};

std::string Describe(const Value& v);

std::string DescribeList(const std::vector<Value>& items) {
  constexpr std::size_t kShown = 3;
  std::string s = "(";
  for (std::size_t i = 0; i < items.size() && i < kShown; ++i) s += (i > 0 ? "," : "") + Describe(items[i]);
  return s + (items.size() > kShown ? ",...)" : ")");
}

// A value as STEP writes it, for messages.
std::string Describe(const Value& v) {
  switch (v.type) {
    case Value::Type::kNull: return "$";
    case Value::Type::kDerived: return "*";
    case Value::Type::kInteger: return std::to_string(v.integer);
    case Value::Type::kReal: {
      std::ostringstream s;
      s << v.real;
      return s.str();
    }
    case Value::Type::kString: return "'" + v.text + "'";
    case Value::Type::kEnum: return "." + v.text + ".";
    case Value::Type::kRef: return "#" + std::to_string(v.ref);
    case Value::Type::kList: return DescribeList(v.items);
    case Value::Type::kTyped: return v.text + DescribeList(v.items);
    case Value::Type::kBinary: return "\"" + v.text + "\"";
  }
  return "?";
}

const Value kNullValue{};

// IfcConversionBasedUnit, or IFC4's IfcConversionBasedUnitWithOffset (its offset does not apply to lengths).
bool IsConversionBasedUnit(const Instance& unit) {
  return unit.type == "IFCCONVERSIONBASEDUNIT" || unit.type == "IFCCONVERSIONBASEDUNITWITHOFFSET";
}

// Reads the instances of a StepFile as IFC; one object a call of ReadMetadata.
class MetadataReader {
 public:
  explicit MetadataReader(const StepFile& file);
  Metadata Read();

 private:
  using Links = std::unordered_map<int, int>;   // instance id -> the instance it is linked to
  struct Relation {
    const char* entity;
    Field many;          // the side that may name several instances (each gets a link)
    Field one;           // the instance they are linked to
    Links MetadataReader::*links;
  };

  [[noreturn]] void Fail(const Instance& inst, const std::string& what) const;
  const Value& Arg(const Instance& inst, Field f) const;
  std::string Text(const Instance& inst, Field f, bool required) const;
  double Number(const Instance& inst, Field f) const;
  const Instance& Target(const Instance& from, Field f, const Value& v) const;
  std::vector<const Instance*> Targets(const Instance& from, Field f) const;
  void ReadRelations();
  double LengthUnit() const;
  double UnitFactor(const Instance& unit, int depth) const;
  std::vector<Storey> ReadStoreys() const;
  bool IsProduct(const Instance& inst, const EntityInfo* info) const;
  Product ReadProduct(const Instance& inst, const EntityInfo* info) const;
  std::string PredefinedType(const Instance& inst, const EntityInfo* info) const;
  std::string StoreyOf(const Instance& inst) const;
  std::string ParentOf(const Instance& inst) const;
  std::string HostOf(const Instance& inst) const;

  const StepFile& file_;
  bool ifc4_ = false;
  double unit_m_ = 1.0;
  Links container_;   // element -> spatial structure containing it
  Links parent_;      // part -> the object aggregating it
  Links voids_;       // opening -> the element it voids
  Links fills_;       // door, window -> the opening it fills
  std::unordered_set<int> related_;   // instances a relationship names as elements
};

MetadataReader::MetadataReader(const StepFile& file) : file_(file) {
  for (const std::string& s : file.schemas())
    if (Upper(s).rfind("IFC4", 0) == 0) ifc4_ = true;
}

void MetadataReader::Fail(const Instance& inst, const std::string& what) const {
  throw std::runtime_error(file_.source() + ":" + std::to_string(inst.line) + ": #" + std::to_string(inst.id) + " " +
                           inst.type + ": " + what);
}

std::string Named(Field f) { return std::string(f.name) + " (argument " + std::to_string(f.index) + ")"; }

// The attribute, $ when the instance has fewer.
const Value& MetadataReader::Arg(const Instance& inst, Field f) const {
  return f.index < inst.args.size() ? inst.args[f.index] : kNullValue;
}

// A string attribute (or a typed one, IFCLABEL('x')); "" for $ unless required.
std::string MetadataReader::Text(const Instance& inst, Field f, bool required) const {
  const Value& a = Arg(inst, f);
  const Value& v = a.type == Value::Type::kTyped ? a.items[0] : a;
  if (v.type == Value::Type::kString && !(required && v.text.empty())) return v.text;
  if (v.type == Value::Type::kNull && !required) return "";
  Fail(inst, Named(f) + " is " + Describe(a) + ", expected a " + (required ? "non-empty " : "") + "string");
}

// A numeric attribute (or a typed one, IFCLENGTHMEASURE(2.)); NaN for $.
double MetadataReader::Number(const Instance& inst, Field f) const {
  const Value& a = Arg(inst, f);
  const Value& v = a.type == Value::Type::kTyped ? a.items[0] : a;
  if (v.type == Value::Type::kReal) return v.real;
  if (v.type == Value::Type::kInteger) return static_cast<double>(v.integer);
  if (v.type == Value::Type::kNull) return std::numeric_limits<double>::quiet_NaN();
  Fail(inst, Named(f) + " is " + Describe(a) + ", expected a number");
}

// The instance `v` (an item of attribute `f` of `from`) refers to.
const Instance& MetadataReader::Target(const Instance& from, Field f, const Value& v) const {
  if (v.type != Value::Type::kRef) Fail(from, Named(f) + " is " + Describe(v) + ", expected a reference");
  const Instance* to = file_.Find(v.ref);
  if (to == nullptr) Fail(from, Named(f) + " refers to #" + std::to_string(v.ref) + ", which is not in the file");
  return *to;
}

// The instances a reference or a list of references names.
std::vector<const Instance*> MetadataReader::Targets(const Instance& from, Field f) const {
  const Value& a = Arg(from, f);
  std::vector<const Instance*> to;
  if (a.type != Value::Type::kList) {
    to.push_back(&Target(from, f, a));
    return to;
  }
  for (const Value& v : a.items) to.push_back(&Target(from, f, v));
  return to;
}

void MetadataReader::ReadRelations() {
  static const Relation kRelations[] = {
      {"IFCRELCONTAINEDINSPATIALSTRUCTURE", {4, "RelatedElements"}, {5, "RelatingStructure"},
       &MetadataReader::container_},
      {"IFCRELAGGREGATES", {5, "RelatedObjects"}, {4, "RelatingObject"}, &MetadataReader::parent_},
      {"IFCRELVOIDSELEMENT", {5, "RelatedOpeningElement"}, {4, "RelatingBuildingElement"}, &MetadataReader::voids_},
      {"IFCRELFILLSELEMENT", {5, "RelatedBuildingElement"}, {4, "RelatingOpeningElement"}, &MetadataReader::fills_},
  };
  for (const Instance& inst : file_.instances()) {
    for (const Relation& rel : kRelations) {
      if (inst.type != rel.entity) continue;
      const Instance& one = Target(inst, rel.one, Arg(inst, rel.one));
      for (const Instance* many : Targets(inst, rel.many)) {
        (this->*rel.links).emplace(many->id, one.id);   // the first relationship wins
        related_.insert(many->id);
      }
      if (rel.links == &MetadataReader::voids_ || rel.links == &MetadataReader::fills_) related_.insert(one.id);
    }
  }
}

// The length unit of the project's unit assignment (else the file's first).
double MetadataReader::LengthUnit() const {
  const Instance* assignment = nullptr;
  for (const Instance& inst : file_.instances()) {
    if (inst.type == "IFCPROJECT" && Arg(inst, kUnitsInContext).type == Value::Type::kRef) {
      assignment = &Target(inst, kUnitsInContext, Arg(inst, kUnitsInContext));
      break;
    }
    if (inst.type == "IFCUNITASSIGNMENT" && assignment == nullptr) assignment = &inst;
  }
  if (assignment == nullptr) return 1.0;
  for (const Instance* unit : Targets(*assignment, kUnits)) {
    const Value& type = Arg(*unit, kUnitType);
    const bool named_unit = unit->type == "IFCSIUNIT" || IsConversionBasedUnit(*unit);
    if (named_unit && type.type == Value::Type::kEnum && type.text == "LENGTHUNIT") return UnitFactor(*unit, 0);
  }
  return 1.0;
}

// Metres in one `unit`: an IfcSIUnit METRE with a prefix, or an
// IfcConversionBasedUnit's IfcMeasureWithUnit (value times its unit).
double MetadataReader::UnitFactor(const Instance& unit, int depth) const {
  if (depth > kMaxUnitChain) Fail(unit, "length unit defined through more than " + std::to_string(kMaxUnitChain) + " units");
  if (unit.type == "IFCSIUNIT") {
    const Value& name = Arg(unit, kSiName);
    if (name.type != Value::Type::kEnum || name.text != "METRE")
      Fail(unit, Named(kSiName) + " is " + Describe(name) + ", expected .METRE. for a length");
    const Value& prefix = Arg(unit, kPrefix);
    if (prefix.type == Value::Type::kNull) return 1.0;
    for (const SiPrefix& p : kSiPrefixes)
      if (prefix.type == Value::Type::kEnum && prefix.text == p.name) return p.factor;
    Fail(unit, Named(kPrefix) + " is " + Describe(prefix) + ", expected an SI prefix such as .MILLI.");
  }
  if (!IsConversionBasedUnit(unit))
    Fail(unit, "a length unit must be an IfcSIUnit or an IfcConversionBasedUnit");
  const Instance& measure = Target(unit, kConversionFactor, Arg(unit, kConversionFactor));
  const double value = Number(measure, kValueComponent);
  if (!(value > 0.0)) Fail(measure, Named(kValueComponent) + " is " + Describe(Arg(measure, kValueComponent)) +
                                        ", expected a positive number");
  return value * UnitFactor(Target(measure, kUnitComponent, Arg(measure, kUnitComponent)), depth + 1);
}

std::vector<Storey> MetadataReader::ReadStoreys() const {
  std::vector<Storey> storeys;
  for (const Instance& inst : file_.instances()) {
    if (inst.type != "IFCBUILDINGSTOREY") continue;
    Storey s;
    s.global_id = Text(inst, kGlobalId, true);
    s.name = Text(inst, kName, false);
    const double elevation = Number(inst, kElevation);
    s.elevation_m = std::isnan(elevation) ? 0.0 : elevation * unit_m_;
    storeys.push_back(std::move(s));
  }
  std::stable_sort(storeys.begin(), storeys.end(),
                   [](const Storey& a, const Storey& b) { return a.elevation_m < b.elevation_m; });
  return storeys;
}

bool MetadataReader::IsProduct(const Instance& inst, const EntityInfo* info) const {
  if (info != nullptr) return info->kind == EntityKind::kElement;
  return !inst.type.empty() && related_.count(inst.id) > 0;   // an entity this reader does not know
}

// The enumeration at the entity's PredefinedType position; "" for none,
// NOTDEFINED and USERDEFINED.
std::string MetadataReader::PredefinedType(const Instance& inst, const EntityInfo* info) const {
  if (info == nullptr) return "";
  const int index = ifc4_ ? info->predefined_4 : info->predefined_2x3;
  if (index == kNoAttribute) return "";
  const Value& v = Arg(inst, {static_cast<std::size_t>(index), "PredefinedType"});
  if (v.type != Value::Type::kEnum || v.text == "NOTDEFINED" || v.text == "USERDEFINED") return "";
  return v.text;
}

// The storey up the links: containment, else aggregation, else the element
// an opening voids, else the opening a door fills; "" if none.
std::string MetadataReader::StoreyOf(const Instance& inst) const {
  const Links* const up_links[] = {&container_, &parent_, &voids_, &fills_};
  const Instance* at = &inst;
  std::size_t max_steps = 1;
  for (const Links* links : up_links) max_steps += links->size();
  for (std::size_t step = 0; step <= max_steps; ++step) {
    if (at->type == "IFCBUILDINGSTOREY") return Text(*at, kGlobalId, true);
    const Instance* next = nullptr;
    for (const Links* links : up_links) {
      const auto up = links->find(at->id);
      if (up == links->end()) continue;
      next = file_.Find(up->second);   // ReadRelations checked that it exists
      break;
    }
    if (next == nullptr) return "";
    at = next;
  }
  Fail(inst, "containment or aggregation cycle through #" + std::to_string(at->id));
}

// The aggregating product; "" if none or spatial structure.
std::string MetadataReader::ParentOf(const Instance& inst) const {
  const auto up = parent_.find(inst.id);
  if (up == parent_.end()) return "";
  const Instance& parent = *file_.Find(up->second);
  const EntityInfo* info = FindEntity(parent.type);
  if (info != nullptr && info->kind != EntityKind::kElement) return "";
  return Text(parent, kGlobalId, true);
}

// The element voided by the opening `inst` fills; "" if unknown.
std::string MetadataReader::HostOf(const Instance& inst) const {
  const auto opening = fills_.find(inst.id);
  if (opening == fills_.end()) return "";
  const auto host = voids_.find(opening->second);
  if (host == voids_.end()) return "";
  return Text(*file_.Find(host->second), kGlobalId, true);
}

Product MetadataReader::ReadProduct(const Instance& inst, const EntityInfo* info) const {
  Product p;
  p.global_id = Text(inst, kGlobalId, true);
  p.name = Text(inst, kName, false);
  p.entity = CamelCaseEntity(inst.type, info);
  p.predefined_type = PredefinedType(inst, info);
  p.storey_global_id = StoreyOf(inst);
  p.parent_global_id = ParentOf(inst);
  if (info != nullptr && info->sized) {
    p.overall_height_m = Number(inst, kOverallHeight) * unit_m_;
    p.overall_width_m = Number(inst, kOverallWidth) * unit_m_;
  }
  p.host_global_id = HostOf(inst);
  return p;
}

Metadata MetadataReader::Read() {
  Metadata m;
  m.schemas = file_.schemas();
  unit_m_ = m.length_unit_m = LengthUnit();
  ReadRelations();
  m.storeys = ReadStoreys();
  for (const Instance& inst : file_.instances()) {
    const EntityInfo* info = FindEntity(inst.type);
    if (IsProduct(inst, info)) m.products.push_back(ReadProduct(inst, info));
  }
  return m;
}

}  // namespace

const Product* Metadata::Find(const std::string& global_id) const {
  for (const Product& p : products)
    if (p.global_id == global_id) return &p;
  return nullptr;
}

Metadata ReadMetadata(const StepFile& file) { return MetadataReader(file).Read(); }

Metadata LoadMetadata(const std::string& path) { return ReadMetadata(StepFile::Load(path)); }

}  // namespace waco::common::ifc
