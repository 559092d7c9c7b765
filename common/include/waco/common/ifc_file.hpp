#pragma once
// A small reader of IFC files (ISO 10303-21 STEP physical files) for the
// metadata of an IFC 2x3 building model, tolerant of IFC4. Geometry stays with
// assimp (building_model.cpp); this supplies what assimp loses: decoded UTF-8
// names, GlobalIds, entity types, predefined types, storeys, aggregation,
// door and window sizes, and which wall the opening a door fills is cut into.
//
// Two layers: StepFile is the file's syntax (every instance, its type and its
// parameter values, nothing of IFC); ReadMetadata interprets those instances
// as IFC. Pure functions of the text: no geometry, no global state.
//
// Units: lengths in Metadata are metres (the file's length unit applied).
//
// Errors: malformed files throw std::runtime_error beginning "source:line: ",
// naming the instance (#id), the field and the value; malformed string escapes
// given to DecodeString throw std::invalid_argument. Parsing takes time linear
// in the text and nests at most kMaxNesting parentheses deep, so no input can
// crash, hang or exhaust the stack.

#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace waco::common::ifc {

// Parentheses (parameter lists, typed values) an instance may nest; its own
// parameter list is the first level.
constexpr int kMaxNesting = 64;

// One parameter value of a STEP entity instance.
struct Value {
  enum class Type {
    kNull,      // $: not given
    kDerived,   // *: derived by the schema
    kInteger,   // 12, -3: `integer`
    kReal,      // 1., -0.5, 1.E-05: `real`
    kString,    // 'text': `text`, decoded to UTF-8
    kEnum,      // .ELEMENT.: `text` without the dots
    kRef,       // #12: `ref`
    kList,      // (a, b, ...): `items`
    kTyped,     // IFCLABEL('x'): `text` the type name, `items` its one argument
    kBinary     // "0A3F": `text` the hex digits, upper case (the first counts the unused bits)
  };
  Type type = Type::kNull;
  long long integer = 0;
  double real = 0.0;
  std::string text;
  int ref = 0;
  std::vector<Value> items;
};

// `#id=TYPE(args);`. A complex instance `#id=(A(...)B(...));` is kept with an
// empty type and no args.
struct Instance {
  int id = 0;
  std::string type;          // upper case, e.g. IFCWALLSTANDARDCASE
  std::vector<Value> args;
  int line = 0;              // line of its `#id` in the file (1-based)
};

class StepFile {
 public:
  // Parses a whole exchange structure: ISO-10303-21; HEADER; ... ENDSEC;
  // DATA; ... ENDSEC; (one or more DATA sections) END-ISO-10303-21;.
  // Comments /* */ and white space may stand between any two tokens; keywords
  // and enumerations are read case-insensitively and kept upper case.
  // `source` (a file name) prefixes every error: "house.ifc:123: ...". Throws
  // std::runtime_error for an unterminated string or comment, a missing ';',
  // bad reference or number syntax, a duplicate #id, nesting deeper than
  // kMaxNesting, anything but instances in a DATA section, or a missing
  // END-ISO-10303-21.
  static StepFile Parse(std::string_view text, const std::string& source);
  // Reads and parses the file; errors name `path`.
  static StepFile Load(const std::string& path);

  // The instance #id; nullptr if absent.
  const Instance* Find(int id) const;
  // Every instance of the DATA sections, in file order.
  const std::vector<Instance>& instances() const { return instances_; }
  // The header's entities (FILE_DESCRIPTION, FILE_NAME, FILE_SCHEMA, ...), id 0.
  const std::vector<Instance>& header() const { return header_; }
  // FILE_SCHEMA's schema names, e.g. {"IFC2X3"}; empty if the header has none.
  std::vector<std::string> schemas() const;
  // The name errors begin with.
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<Instance> header_;
  std::vector<Instance> instances_;
  std::unordered_map<int, std::size_t> index_;   // id -> position in instances_
};

// Decodes a STEP string's contents (what stands between the quotes) to UTF-8:
// '' -> ', \\ -> \, \X2\hhhh...\X0\ (UTF-16 code units, surrogate pairs
// joined), \X4\hhhhhhhh...\X0\ (code points), \X\hh (an ISO 8859-1 byte),
// \S\c (c + 128 of the ISO 8859 page in force, ISO 8859-1 unless switched),
// \PA\ ... \PI\ page switches (accepted; pages other than A are read as A).
// Other bytes, raw UTF-8 included, pass through; line breaks (CR, LF) are not
// part of a STEP string and are dropped. Throws std::invalid_argument naming
// the escape and its offset for a malformed or unknown escape, a lone quote,
// a lone surrogate or a code point beyond U+10FFFF.
std::string DecodeString(std::string_view raw);

// An IfcBuildingStorey.
struct Storey {
  std::string global_id;
  std::string name;            // decoded; empty if $
  double elevation_m = 0.0;    // Elevation (0 if $), metres
};

// An IfcProduct that is an element or a space (see Metadata::products).
struct Product {
  std::string global_id;
  std::string name;              // decoded; empty if $
  std::string entity;            // CamelCase IFC name, e.g. "IfcWallStandardCase"
  std::string predefined_type;   // e.g. "ROOF"; empty when none, NOTDEFINED or USERDEFINED
  // The storey containing it (IfcRelContainedInSpatialStructure, through a
  // containing space too), else the storey of the product aggregating it (an
  // IfcRoof's slabs, an IfcStair's flights), of the element an opening voids,
  // or of the opening a door fills; empty if none.
  std::string storey_global_id;
  // The product aggregating it (IfcRoof, IfcStair, IfcCurtainWall, ...) by
  // IfcRelAggregates; empty if none or if that is spatial structure (a storey).
  std::string parent_global_id;
  // IfcDoor / IfcWindow OverallWidth and OverallHeight, metres; NaN when not given.
  double overall_width_m = std::numeric_limits<double>::quiet_NaN();
  double overall_height_m = std::numeric_limits<double>::quiet_NaN();
  // Doors, windows (any filling element): the element whose opening it fills
  // (IfcRelFillsElement -> opening -> IfcRelVoidsElement -> wall); empty if unknown.
  std::string host_global_id;
};

struct Metadata {
  std::vector<std::string> schemas;   // FILE_SCHEMA, e.g. {"IFC2X3"}
  // The project's length unit (IfcUnitAssignment LENGTHUNIT) in metres: an
  // IfcSIUnit METRE with its prefix (MILLI -> 0.001), or an
  // IfcConversionBasedUnit's factor (FOOT -> 0.3048); 1 when the file has none.
  double length_unit_m = 1.0;
  std::vector<Storey> storeys;        // sorted by elevation (stable)
  // Every element (walls, slabs, roofs, doors, windows, stairs and their
  // flights, railings, columns, beams, members, plates, coverings, furnishing,
  // proxies, curtain walls, openings, flow terminals, ...) and every space, in
  // file order; not the spatial structure (project, site, building, storey).
  // An entity this reader does not know counts when a relationship names it as
  // contained or aggregated element, or on either side of voiding or filling.
  std::vector<Product> products;
  // The first product with this GlobalId (a linear search); nullptr if none.
  const Product* Find(const std::string& global_id) const;
};

// Interprets the instances as IFC 2x3 (IFC4 when FILE_SCHEMA names it: the
// predefined types of IfcBeam, IfcColumn, IfcDoor, ... are then read too).
// Throws std::runtime_error "source:line: #id TYPE: ..." for a product or
// storey without a GlobalId, a relationship attribute that is not a reference
// or names a missing instance (both ids), an unknown unit prefix, a
// non-numeric length, or a containment/aggregation cycle.
Metadata ReadMetadata(const StepFile& file);
// StepFile::Load, then ReadMetadata.
Metadata LoadMetadata(const std::string& path);

}  // namespace waco::common::ifc
