// The IFC metadata reader (common/ifc_file.hpp): STEP string decoding, the
// STEP syntax with its errors (file:line), and IFC metadata from hand-written
// houses (tests/data/ifc/house_mm.ifc and house_m.ifc, the same house in
// millimetres and in metres) and the shipped two_walls_slab.ifc.

#include "waco/common/ifc_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/paths.hpp"

namespace waco::common::ifc {
namespace {

// The header Step() writes has this many lines; the first DATA line follows.
constexpr int kHeaderLines = 7;
constexpr int kFirstDataLine = kHeaderLines + 1;

// A STEP file around `data` (instances, one a line).
std::string Step(const std::string& data, const std::string& schema = "IFC2X3") {
  return "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nFILE_NAME('t.ifc','',(''),(''),'','','');\n"
         "FILE_SCHEMA(('" + schema + "'));\nENDSEC;\nDATA;\n" + data + "ENDSEC;\nEND-ISO-10303-21;\n";
}

StepFile Parse(const std::string& text) { return StepFile::Parse(text, "t.ifc"); }

template <typename Exception, typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Exception& e) {
    return e.what();
  }
  return "(no error)";
}

std::string ParseError(const std::string& text) { return ErrorOf<std::runtime_error>([&] { Parse(text); }); }
std::string MetadataError(const std::string& text) {
  return ErrorOf<std::runtime_error>([&] { ReadMetadata(Parse(text)); });
}

const Product& Get(const Metadata& m, const std::string& global_id) {
  const Product* p = m.Find(global_id);
  if (p == nullptr) throw std::runtime_error("no product " + global_id);
  return *p;
}

// UTF-8 of the umlaut and the emoji the decoder must produce.
const std::string kAe = "\xC3\xA4";                 // U+00E4
const std::string kGrinning = "\xF0\x9F\x98\x80";   // U+1F600

TEST(DecodeString, EscapesBecomeUtf8) {
  EXPECT_EQ(DecodeString("Gel\\X2\\00E4\\X0\\nde"), "Gel" + kAe + "nde");
  EXPECT_EQ(DecodeString("Gel\\X\\E4nde"), "Gel" + kAe + "nde");
  EXPECT_EQ(DecodeString("Gel\\S\\dnde"), "Gel" + kAe + "nde");   // 'd' + 128 = 0xE4
  EXPECT_EQ(DecodeString("\\PA\\Gel\\S\\dnde"), "Gel" + kAe + "nde");
  EXPECT_EQ(DecodeString("\\PB\\\\S\\d"), kAe) << "other pages are accepted and read as ISO 8859-1";
  EXPECT_EQ(DecodeString("\\X2\\D83DDE00\\X0\\"), kGrinning) << "a surrogate pair";
  EXPECT_EQ(DecodeString("\\X4\\0001F600\\X0\\"), kGrinning);
  EXPECT_EQ(DecodeString("\\X2\\00C400D600DC\\X0\\!"), "\xC3\x84\xC3\x96\xC3\x9C!") << "several code units in one run";
  EXPECT_EQ(DecodeString("\\X2\\\\X0\\"), "") << "an empty run";
  EXPECT_EQ(DecodeString("it''s"), "it's");
  EXPECT_EQ(DecodeString("a\\\\b"), "a\\b");
  EXPECT_EQ(DecodeString("\\S\\''"), "\xC2\xA7") << "\\S\\ with the (doubled) quote";
  EXPECT_EQ(DecodeString("Gel" + kAe + "nde"), "Gel" + kAe + "nde") << "raw UTF-8 passes through";
  EXPECT_EQ(DecodeString("two\r\nlines"), "twolines") << "line breaks are not part of a STEP string";
  EXPECT_EQ(DecodeString("; ) ( , #1 $ *"), "; ) ( , #1 $ *");
  EXPECT_EQ(DecodeString(""), "");
}

TEST(DecodeString, MalformedEscapesThrowSayingWhich) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"\\X2\\00E\\X0\\", "hex digits"},   {"\\X2\\00E4", "unterminated"},
      {"\\X2\\D83D\\X0\\", "high surrogate"}, {"\\X2\\DE00\\X0\\", "low surrogate"},
      {"\\X4\\00110000\\X0\\", "out of range"}, {"\\X4\\0000D800\\X0\\", "out of range"},
      {"\\X\\G1", "hex digits"},           {"\\X\\E", "hex digits"},
      {"\\S\\", "\\S\\ needs"},            {"\\Q\\", "unknown escape"},
      {"\\PZ\\", "code page"},             {"a'b", "lone quote"},
      {"end\\", "unknown escape"},         {"\\X0\\", "without \\X2\\"},
  };
  for (const auto& [raw, why] : bad) {
    const std::string e = ErrorOf<std::invalid_argument>([&] { DecodeString(raw); });
    EXPECT_NE(e.find(why), std::string::npos) << raw << ": " << e;
    EXPECT_NE(e.find("offset"), std::string::npos) << raw << ": " << e;
  }
}

TEST(StepFile, ReadsEveryValueType) {
  const StepFile f = Parse(Step(
      "#1=IFCTEST($,*,42,-7,1.E-05,-0.,2.5E3,'a;b)c''d',.NOTDEFINED.,#1,((1,2),()),IFCLABEL('x'),\"0AF\",+3,.t.);\n"));
  ASSERT_EQ(f.instances().size(), 1u);
  const Instance& i = f.instances()[0];
  EXPECT_EQ(i.id, 1);
  EXPECT_EQ(i.type, "IFCTEST");
  EXPECT_EQ(i.line, kFirstDataLine);
  ASSERT_EQ(i.args.size(), 15u);
  using T = Value::Type;
  EXPECT_EQ(i.args[0].type, T::kNull);
  EXPECT_EQ(i.args[1].type, T::kDerived);
  EXPECT_EQ(i.args[2].type, T::kInteger);
  EXPECT_EQ(i.args[2].integer, 42);
  EXPECT_EQ(i.args[3].integer, -7);
  EXPECT_EQ(i.args[4].type, T::kReal);
  EXPECT_DOUBLE_EQ(i.args[4].real, 1e-5);
  EXPECT_EQ(i.args[5].type, T::kReal);
  EXPECT_EQ(i.args[5].real, 0.0);
  EXPECT_TRUE(std::signbit(i.args[5].real));
  EXPECT_DOUBLE_EQ(i.args[6].real, 2500.0);
  EXPECT_EQ(i.args[7].type, T::kString);
  EXPECT_EQ(i.args[7].text, "a;b)c'd");
  EXPECT_EQ(i.args[8].type, T::kEnum);
  EXPECT_EQ(i.args[8].text, "NOTDEFINED");
  EXPECT_EQ(i.args[9].type, T::kRef);
  EXPECT_EQ(i.args[9].ref, 1);
  ASSERT_EQ(i.args[10].type, T::kList);
  ASSERT_EQ(i.args[10].items.size(), 2u);
  EXPECT_EQ(i.args[10].items[0].items[1].integer, 2);
  EXPECT_TRUE(i.args[10].items[1].items.empty());
  EXPECT_EQ(i.args[11].type, T::kTyped);
  EXPECT_EQ(i.args[11].text, "IFCLABEL");
  ASSERT_EQ(i.args[11].items.size(), 1u);
  EXPECT_EQ(i.args[11].items[0].text, "x");
  EXPECT_EQ(i.args[12].type, T::kBinary);
  EXPECT_EQ(i.args[12].text, "0AF");
  EXPECT_EQ(i.args[13].integer, 3);
  EXPECT_EQ(i.args[14].text, "T") << "enumerations are kept upper case";
}

TEST(StepFile, CommentsAndLineBreaksStandBetweenAnyTokens) {
  const StepFile f = Parse(Step(
      "/* a comment\n   over two lines */ #1 /*a*/ = /*b*/ IFCAXIS2PLACEMENT3D /*c*/ ( #2 /*d*/ ,\n"
      "  $ , ( 1. ,\n 2. ) /*e*/ ) /*f*/ ;\n"
      "#2=IFCDIRECTION((0.,0.,1.));#3=ifcperson('multi\nline');\n"
      "#4=IFCX('/* not a comment */');\n"));
  ASSERT_EQ(f.instances().size(), 4u);
  const Instance& a = *f.Find(1);
  EXPECT_EQ(a.type, "IFCAXIS2PLACEMENT3D") << "entity names with digits";
  EXPECT_EQ(a.line, kFirstDataLine + 1);
  ASSERT_EQ(a.args.size(), 3u);
  EXPECT_EQ(a.args[0].ref, 2);
  EXPECT_DOUBLE_EQ(a.args[2].items[1].real, 2.0);
  EXPECT_EQ(f.Find(2)->line, kFirstDataLine + 4);
  EXPECT_EQ(f.Find(3)->type, "IFCPERSON");
  EXPECT_EQ(f.Find(3)->args[0].text, "multiline");
  EXPECT_EQ(f.Find(4)->line, kFirstDataLine + 6) << "line breaks inside strings are counted";
  EXPECT_EQ(f.Find(4)->args[0].text, "/* not a comment */");
  EXPECT_EQ(f.Find(5), nullptr);
}

TEST(StepFile, KeepsUnknownAndComplexInstances) {
  const StepFile f = Parse(Step(
      "#5=(IFCNAMEDUNIT(*,.LENGTHUNIT.)IFCSIUNIT()IFCLENGTHUNIT(IFCLABEL('a'),(1,2)));\n#6=IFCWHATEVER2(#5);\n"));
  ASSERT_EQ(f.instances().size(), 2u);
  EXPECT_EQ(f.Find(5)->type, "");
  EXPECT_TRUE(f.Find(5)->args.empty());
  EXPECT_EQ(f.Find(6)->type, "IFCWHATEVER2");
  EXPECT_EQ(f.schemas(), std::vector<std::string>{"IFC2X3"});
  ASSERT_EQ(f.header().size(), 3u);
  EXPECT_EQ(f.header()[1].type, "FILE_NAME");
}

TEST(StepFile, ReadsSeveralDataSectionsAndSchemas) {
  const StepFile f = Parse(
      "ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('IFC4','OTHER'));\nENDSEC;\nDATA;\n#1=IFCA(1);\nENDSEC;\n"
      "DATA('second',('IFC4'));\n#2=IFCB(2);\nENDSEC;\nEND-ISO-10303-21;\n");
  EXPECT_EQ(f.instances().size(), 2u);
  EXPECT_EQ(f.schemas(), (std::vector<std::string>{"IFC4", "OTHER"}));
  EXPECT_TRUE(Parse("ISO-10303-21;HEADER;ENDSEC;DATA;ENDSEC;END-ISO-10303-21;").schemas().empty());
}

TEST(StepFile, ErrorsNameTheFileAndLine) {
  struct Case {
    std::string text;
    int line;
    std::string what;
  };
  const int d = kFirstDataLine;
  const std::vector<Case> cases = {
      {Step("#1=IFCA('abc);\n"), d, "unterminated string"},
      {Step("#1=IFCA(1)\n#2=IFCB(2);\n"), d + 1, "#1 IFCA: expected ';' at the end of the instance, got '#2=IFCB(2);'"},
      {Step("#1=IFCA(#x);\n"), d, "#1 IFCA: bad reference '#x);'"},
      {Step("#=IFCA(1);\n"), d, "bad reference '#=IFCA(1);'"},
      {Step("#1=IFCA(1);\n#1=IFCB(2);\n"), d + 1, "duplicate instance #1 (first at line 8)"},
      {Step("#1=IFCA(1);\nGARBAGE;\n"), d + 1, "expected an instance '#id=...;' or ENDSEC in the DATA section, got 'GARBAGE;'"},
      {Step("#1=IFCA(1);\n/* never closed\n#2=IFCA(1);\n"), d + 1, "unterminated comment"},
      {Step("#1=IFCA(-x);\n"), d, "bad number '-x);'"},
      {Step("#1=IFCA(1.E);\n"), d, "bad number '1.E);'"},
      {Step("#1=IFCA(.ABC);\n"), d, "bad enumeration"},
      {Step("#1=IFCA(\"5F\");\n"), d, "bad binary"},
      {Step("#1=IFCA(IFCLABEL('a','b'));\n"), d, "typed value IFCLABEL takes one parameter, got 2"},
      {Step("#1=IFCA(\n'\\Q\\');\n"), d + 1, "#1 IFCA: string '\\Q\\': bad string escape at offset 0"},
      {Step("#1=IFCA((1,2);\n"), d, "expected ',' or ')' in a parameter list, got ';'"},
      {Step("#1=IFCA(99999999999999999999);\n"), d, "number 99999999999999999999 is out of range"},
      {Step("#1=IFCA(#99999999999);\n"), d, "reference #99999999999 is out of range"},
      {Step("#1=IFCA(1);\n#2 IFCB(2);\n"), d + 1, "#2: expected '=' after the instance name"},
      {"ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=IFCA(1,\n", 6, "end of file, expected a parameter"},
      {"ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=IFCA(1);\nENDSEC;\n", 7, "expected DATA or END-ISO-10303-21, got end of file"},
      {"ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=IFCA(1);\n", 6, "end of file in the DATA section"},
      {"hello\n", 1, "not a STEP file"},
      {"ISO-10303-21;\nHEADER;\nENDSEC;\nBOGUS;\n", 4, "expected DATA or END-ISO-10303-21, got 'BOGUS;'"},
  };
  for (const Case& c : cases) {
    const std::string e = ParseError(c.text);
    const std::string where = "t.ifc:" + std::to_string(c.line) + ": ";
    EXPECT_EQ(e.rfind(where, 0), 0u) << "expected " << where << "..., got: " << e;
    EXPECT_NE(e.find(c.what), std::string::npos) << "expected '" << c.what << "' in: " << e;
  }
}

TEST(StepFile, NestingIsLimited) {
  auto nested = [](std::size_t levels) {   // lists inside the instance's own parameter list
    return Step("#1=IFCA(" + std::string(levels, '(') + "1" + std::string(levels, ')') + ");\n");
  };
  const StepFile f = Parse(nested(kMaxNesting - 1));
  EXPECT_EQ(f.instances().size(), 1u);
  EXPECT_NE(ParseError(nested(kMaxNesting)).find("nested deeper than 64 levels"), std::string::npos);
  EXPECT_NE(ParseError(nested(1000000)).find("nested deeper than 64 levels"), std::string::npos)
      << "a deep file ends in an error, not in a stack overflow";
  const std::string typed = "#1=IFCA(" + std::string(100, 'X') + ");\n";   // not a typed value: no '('
  EXPECT_NE(ParseError(Step(typed)).find("expected '(' after typed value"), std::string::npos);
}

TEST(StepFile, ParsesALargeFile) {
  constexpr std::size_t kBytes = 10u << 20;   // 10 MB
  std::string text = Step("");
  text.resize(text.size() - std::string("ENDSEC;\nEND-ISO-10303-21;\n").size());
  int id = 0;
  while (text.size() < kBytes) {
    ++id;
    const std::string n = std::to_string(id);
    text += id % 2 ? "#" + n + "=IFCCARTESIANPOINT((" + n + ".,-0.5,1.E-03));\n"
                   : "#" + n + "=IFCWALL('" + n + "',#1,'Wall \\X2\\00E4\\X0\\ " + n + "',$,$,#" + n + ",$,$); /* c */\n";
  }
  text += "ENDSEC;\nEND-ISO-10303-21;\n";
  const StepFile f = Parse(text);
  ASSERT_EQ(f.instances().size(), static_cast<std::size_t>(id));
  const Instance* last = f.Find(id);
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(last->line, kHeaderLines + id);
  const Instance* wall = f.Find(id % 2 ? id - 1 : id);
  EXPECT_EQ(wall->args[2].text, "Wall " + kAe + " " + std::to_string(wall->id));
}

TEST(StepFile, LoadNamesThePath) {
  const std::string e = ErrorOf<std::runtime_error>([] { StepFile::Load("/no/such/house.ifc"); });
  EXPECT_EQ(e.rfind("/no/such/house.ifc: cannot open", 0), 0u) << e;
  const std::string path = test::SourcePath("tests/data/two_walls_slab.ifc");
  const StepFile f = StepFile::Load(path);
  EXPECT_EQ(f.source(), path);
  EXPECT_EQ(f.Find(37)->type, "IFCWALLSTANDARDCASE");
}

TEST(IfcMetadata, HouseInMillimetres) {
  const Metadata m = LoadMetadata(test::SourcePath("tests/data/ifc/house_mm.ifc"));
  EXPECT_EQ(m.schemas, std::vector<std::string>{"IFC2X3"});
  EXPECT_DOUBLE_EQ(m.length_unit_m, 0.001);
  ASSERT_EQ(m.storeys.size(), 2u);
  EXPECT_EQ(m.storeys[0].name, "Erdgeschoss") << "sorted by elevation";
  EXPECT_EQ(m.storeys[0].elevation_m, 0.0);
  EXPECT_EQ(m.storeys[1].name, "Obergescho\xC3\x9F");
  EXPECT_NEAR(m.storeys[1].elevation_m, 3.0, 1e-12);
  const std::string ground = m.storeys[0].global_id, upper = m.storeys[1].global_id;
  EXPECT_EQ(ground, "0StoreyGround000000000");

  std::vector<std::string> entities;
  for (const Product& p : m.products) entities.push_back(p.entity);
  EXPECT_EQ(entities, (std::vector<std::string>{"IfcWallStandardCase", "IfcOpeningElement", "IfcDoor", "IfcSlab",
                                                "IfcStair", "IfcStairFlight", "IfcRailing", "IfcWindow", "IfcSpace",
                                                "IfcRoof", "IfcSlab", "IfcCovering"}))
      << "elements and spaces in file order, no spatial structure";

  const Product& wall = Get(m, "2WallSouth000000000000");
  EXPECT_EQ(wall.name, "Wall south");
  EXPECT_EQ(wall.storey_global_id, ground);
  EXPECT_EQ(wall.predefined_type, "");
  EXPECT_TRUE(std::isnan(wall.overall_width_m));
  const Product& door = Get(m, "4DoorFront000000000000");
  EXPECT_EQ(door.name, "Haust\xC3\xBCr");
  EXPECT_EQ(door.host_global_id, wall.global_id) << "door -> opening -> wall";
  EXPECT_NEAR(door.overall_width_m, 0.9, 1e-12);
  EXPECT_NEAR(door.overall_height_m, 2.1, 1e-12);
  EXPECT_EQ(door.storey_global_id, ground);
  const Product& opening = Get(m, "3OpeningDoor0000000000");
  EXPECT_EQ(opening.storey_global_id, ground) << "the storey of the wall it voids";
  EXPECT_EQ(opening.host_global_id, "");

  EXPECT_EQ(Get(m, "5SlabGround00000000000").predefined_type, "FLOOR");
  const Product& roof = Get(m, "ARoof00000000000000000");
  EXPECT_EQ(roof.predefined_type, "FLAT_ROOF");
  EXPECT_EQ(roof.storey_global_id, upper);
  const Product& roof_slab = Get(m, "ARoofSlab0000000000000");
  EXPECT_EQ(roof_slab.predefined_type, "ROOF");
  EXPECT_EQ(roof_slab.parent_global_id, roof.global_id);
  EXPECT_EQ(roof_slab.storey_global_id, upper) << "inherited from the aggregating roof";

  const Product& stair = Get(m, "6Stair0000000000000000");
  EXPECT_EQ(stair.predefined_type, "STRAIGHT_RUN_STAIR");
  const Product& flight = Get(m, "6StairFlight0000000000");
  EXPECT_EQ(flight.parent_global_id, stair.global_id);
  EXPECT_EQ(flight.storey_global_id, ground);
  EXPECT_EQ(flight.predefined_type, "") << "IFC2x3 stair flights have none";

  const Product& railing = Get(m, "7Railing00000000000000");
  EXPECT_EQ(railing.name, "Gel" + kAe + "nder");
  EXPECT_EQ(railing.predefined_type, "HANDRAIL");
  const Product& window = Get(m, "8Window000000000000000");
  EXPECT_EQ(window.name, "");
  EXPECT_TRUE(std::isnan(window.overall_width_m) && std::isnan(window.overall_height_m));
  EXPECT_EQ(window.host_global_id, "");
  const Product& space = Get(m, "9Space0000000000000000");
  EXPECT_EQ(space.storey_global_id, ground) << "aggregated by the storey";
  EXPECT_EQ(space.parent_global_id, "") << "a storey is not a parent product";
  EXPECT_EQ(space.predefined_type, "") << "IFC2x3 InteriorOrExteriorSpace is not a predefined type";
  EXPECT_EQ(Get(m, "BCovering0000000000000").predefined_type, "") << ".NOTDEFINED.";
  EXPECT_EQ(Get(m, "BCovering0000000000000").storey_global_id, upper);
  EXPECT_EQ(m.Find("0Site00000000000000000"), nullptr);
  EXPECT_EQ(m.Find("nothing"), nullptr);
}

TEST(IfcMetadata, TheSameHouseInMetresReadsTheSame) {
  const Metadata mm = LoadMetadata(test::SourcePath("tests/data/ifc/house_mm.ifc"));
  const Metadata m = LoadMetadata(test::SourcePath("tests/data/ifc/house_m.ifc"));
  EXPECT_EQ(m.length_unit_m, 1.0);
  ASSERT_EQ(m.storeys.size(), mm.storeys.size());
  for (std::size_t i = 0; i < m.storeys.size(); ++i) {
    EXPECT_EQ(m.storeys[i].global_id, mm.storeys[i].global_id);
    EXPECT_NEAR(m.storeys[i].elevation_m, mm.storeys[i].elevation_m, 1e-12);
  }
  ASSERT_EQ(m.products.size(), mm.products.size());
  for (std::size_t i = 0; i < m.products.size(); ++i) {
    const Product &a = m.products[i], &b = mm.products[i];
    EXPECT_EQ(a.global_id, b.global_id);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.entity + a.predefined_type + a.storey_global_id + a.parent_global_id + a.host_global_id,
              b.entity + b.predefined_type + b.storey_global_id + b.parent_global_id + b.host_global_id);
    auto same = [](double x, double y) { return std::isnan(x) ? std::isnan(y) : std::abs(x - y) < 1e-12; };
    EXPECT_TRUE(same(a.overall_width_m, b.overall_width_m)) << a.global_id;
    EXPECT_TRUE(same(a.overall_height_m, b.overall_height_m)) << a.global_id;
  }
  EXPECT_NEAR(Get(m, "4DoorFront000000000000").overall_width_m, 0.9, 1e-12);
}

TEST(IfcMetadata, ShippedTwoWallsSlab) {
  const Metadata m = LoadMetadata(test::SourcePath("tests/data/two_walls_slab.ifc"));
  EXPECT_EQ(m.length_unit_m, 1.0);
  ASSERT_EQ(m.storeys.size(), 1u);
  EXPECT_EQ(m.storeys[0].name, "Ground floor");
  ASSERT_EQ(m.products.size(), 3u);
  EXPECT_EQ(m.products[0].name, "Wall A");
  EXPECT_EQ(m.products[0].entity, "IfcWallStandardCase");
  EXPECT_EQ(m.products[1].name, "Wall B");
  EXPECT_EQ(m.products[2].entity, "IfcSlab");
  EXPECT_EQ(m.products[2].predefined_type, "FLOOR");
  for (const Product& p : m.products) EXPECT_EQ(p.storey_global_id, "3YvctVUKr0kugbFTf53O9L") << p.name;
}

TEST(IfcMetadata, ConversionBasedLengthUnits) {
  const std::string feet = Step(
      "#1=IFCSIUNIT(*,.LENGTHUNIT.,$,.METRE.);\n#2=IFCMEASUREWITHUNIT(IFCLENGTHMEASURE(0.3048),#1);\n"
      "#3=IFCDIMENSIONALEXPONENTS(1,0,0,0,0,0,0);\n#4=IFCCONVERSIONBASEDUNIT(#3,.LENGTHUNIT.,'FOOT',#2);\n"
      "#5=IFCSIUNIT(*,.PLANEANGLEUNIT.,$,.RADIAN.);\n#6=IFCUNITASSIGNMENT((#5,#4));\n"
      "#7=IFCPROJECT('P',$,'P',$,$,$,$,$,#6);\n#8=IFCBUILDINGSTOREY('S',$,'S',$,$,$,$,$,.ELEMENT.,10);\n"
      "#9=IFCDOOR('D',$,'D',$,$,$,$,$,7.,3.);\n#10=IFCRELCONTAINEDINSPATIALSTRUCTURE('R',$,$,$,(#9),#8);\n");
  const Metadata m = ReadMetadata(Parse(feet));
  EXPECT_DOUBLE_EQ(m.length_unit_m, 0.3048);
  EXPECT_DOUBLE_EQ(m.storeys[0].elevation_m, 3.048);
  EXPECT_DOUBLE_EQ(Get(m, "D").overall_width_m, 0.9144);
  EXPECT_DOUBLE_EQ(Get(m, "D").overall_height_m, 2.1336);
  // An inch defined through millimetres; no project: the file's unit assignment.
  const std::string inches = Step(
      "#1=IFCSIUNIT(*,.LENGTHUNIT.,.MILLI.,.METRE.);\n#2=IFCMEASUREWITHUNIT(IFCRATIOMEASURE(25.4),#1);\n"
      "#4=IFCCONVERSIONBASEDUNIT(#3,.LENGTHUNIT.,'INCH',#2);\n#3=IFCDIMENSIONALEXPONENTS(1,0,0,0,0,0,0);\n"
      "#6=IFCUNITASSIGNMENT((#4));\n");
  EXPECT_DOUBLE_EQ(ReadMetadata(Parse(inches)).length_unit_m, 0.0254);
  EXPECT_DOUBLE_EQ(ReadMetadata(Parse(Step("#1=IFCSIUNIT(*,.LENGTHUNIT.,.CENTI.,.METRE.);\n"
                                           "#2=IFCUNITASSIGNMENT((#1));\n")))
                       .length_unit_m,
                   0.01);
}

TEST(IfcMetadata, Ifc4PredefinedTypesAndUnknownEntities) {
  const std::string data =
      "#1=IFCBUILDINGSTOREY('S',$,'S',$,$,$,$,$,.ELEMENT.,0.);\n"
      "#2=IFCDOOR('D',$,$,$,$,$,$,$,2.1,0.9,.DOOR.,.SINGLE_SWING_LEFT.,$);\n"
      "#3=IFCCOLUMN('C',$,$,$,$,$,$,$,.COLUMN.);\n"
      "#4=IFCFOOBARELEMENT('F',$,IFCLABEL('Foo'),$);\n"
      "#5=IFCWALL('W',$,$,$,$,$,$,$,.USERDEFINED.);\n"
      "#6=(IFCA(1)IFCB(2));\n"
      "#7=IFCRELCONTAINEDINSPATIALSTRUCTURE('R',$,$,$,(#2,#3,#4,#5,#6),#1);\n"
      "#8=IFCANNOTATION('A',$,$,$,$,$,$);\n#9=IFCRELCONTAINEDINSPATIALSTRUCTURE('R2',$,$,$,(#8),#1);\n";
  const Metadata m = ReadMetadata(Parse(Step(data, "IFC4")));
  ASSERT_EQ(m.products.size(), 4u) << "complex instances and annotations are not products";
  EXPECT_EQ(Get(m, "D").predefined_type, "DOOR");
  EXPECT_NEAR(Get(m, "D").overall_width_m, 0.9, 1e-12);
  EXPECT_EQ(Get(m, "C").predefined_type, "COLUMN");
  EXPECT_EQ(Get(m, "F").entity, "IfcFoobarelement") << "unknown entities named by a relationship count";
  EXPECT_EQ(Get(m, "F").name, "Foo");
  EXPECT_EQ(Get(m, "F").storey_global_id, "S");
  EXPECT_EQ(Get(m, "W").predefined_type, "");
  // In IFC2x3 a column has no predefined type: the 9th argument is not read.
  EXPECT_EQ(Get(ReadMetadata(Parse(Step(data))), "C").predefined_type, "");
}

TEST(IfcMetadata, ErrorsNameTheInstanceFieldAndValue) {
  const std::string storey = "#1=IFCBUILDINGSTOREY('S',$,'S',$,$,$,$,$,.ELEMENT.,0.);\n";
  const int d = kFirstDataLine;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {Step("#1=IFCWALL($,$,'W',$,$,$,$,$);\n"),
       "t.ifc:" + std::to_string(d) + ": #1 IFCWALL: GlobalId (argument 0) is $, expected a non-empty string"},
      {Step(storey + "#2=IFCRELCONTAINEDINSPATIALSTRUCTURE('R',$,$,$,(#99),#1);\n"),
       "t.ifc:" + std::to_string(d + 1) +
           ": #2 IFCRELCONTAINEDINSPATIALSTRUCTURE: RelatedElements (argument 4) refers to #99, which is not in the file"},
      {Step("#2=IFCWALL('W',$,$,$,$,$,$,$);\n#3=IFCRELCONTAINEDINSPATIALSTRUCTURE('R',$,$,$,(#2),$);\n"),
       "#3 IFCRELCONTAINEDINSPATIALSTRUCTURE: RelatingStructure (argument 5) is $, expected a reference"},
      {Step("#1=IFCSIUNIT(*,.LENGTHUNIT.,.BOGO.,.METRE.);\n#2=IFCUNITASSIGNMENT((#1));\n"),
       "#1 IFCSIUNIT: Prefix (argument 2) is .BOGO., expected an SI prefix"},
      {Step("#1=IFCSIUNIT(*,.LENGTHUNIT.,$,.SQUARE_METRE.);\n#2=IFCUNITASSIGNMENT((#1));\n"),
       "#1 IFCSIUNIT: Name (argument 3) is .SQUARE_METRE., expected .METRE."},
      {Step("#1=IFCWALL('A',$,$,$,$,$,$,$);\n#2=IFCWALL('B',$,$,$,$,$,$,$);\n"
            "#3=IFCRELAGGREGATES('R',$,$,$,#1,(#2));\n#4=IFCRELAGGREGATES('R2',$,$,$,#2,(#1));\n"),
       "#1 IFCWALL: containment or aggregation cycle"},
      {Step(storey + "#2=IFCDOOR('D',$,$,$,$,$,$,$,2.1,'wide');\n"),
       "#2 IFCDOOR: OverallWidth (argument 9) is 'wide', expected a number"},
      {Step("#1=IFCSLAB('S',$,12,$,$,$,$,$,.FLOOR.);\n"), "#1 IFCSLAB: Name (argument 2) is 12, expected a string"},
  };
  for (const auto& [text, what] : cases) {
    const std::string e = MetadataError(text);
    EXPECT_EQ(e.rfind("t.ifc:", 0), 0u) << e;
    EXPECT_NE(e.find(what), std::string::npos) << "expected '" << what << "' in: " << e;
  }
}

}  // namespace
}  // namespace waco::common::ifc
