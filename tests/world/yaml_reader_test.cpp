// Strict YAML reading: every error is one line "file:line:col: message" (or "--set key=value:
// message") naming the key, the bound or the expected form. Messages are asserted exactly where
// they are ours; where the text comes from yaml-cpp (syntax errors) only our part and the place.
#include "uvswarm/world/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <functional>
#include <memory>
#include <string>

#include "test_files.hpp"

namespace uvswarm::world {
namespace {

using test::ScratchDir;

using test::error_of;

// Splits "file:line:col: rest" after checking that it starts with `file:line:` and a column
// number; returns the column (0 on mismatch) and sets `rest`.
int column_after(const std::string& msg, const std::string& file, int line, std::string& rest) {
  const std::string prefix = file + ":" + std::to_string(line) + ":";
  if (msg.rfind(prefix, 0) != 0) return 0;
  std::size_t i = prefix.size();
  int col = 0;
  while (i < msg.size() && std::isdigit(static_cast<unsigned char>(msg[i]))) col = col * 10 + (msg[i++] - '0');
  if (msg.compare(i, 2, ": ") != 0) return 0;
  rest = msg.substr(i + 2);
  return col;
}

// A file read through MapReader, as the scenario loader does.
struct Doc {
  YAML::Node root;
  std::shared_ptr<YamlSource> source = std::make_shared<YamlSource>();
  explicit Doc(const std::string& path) : root(load_yaml_file(path)) { source->file = path; }
  MapReader reader() const { return MapReader(root, "", source); }
};

// ---- Loading ----------------------------------------------------------------------------------

TEST(LoadYamlFile, MissingFileIsReportedAtLineOne) {
  ScratchDir dir;
  const std::string path = (dir.path() / "nope.yaml").string();
  EXPECT_EQ(error_of([&] { load_yaml_file(path); }), path + ":1:1: cannot read the file (no such file)");
}

TEST(LoadYamlFile, DirectoryIsNotARegularFile) {
  ScratchDir dir;
  const std::string path = dir.path().string();
  EXPECT_EQ(error_of([&] { load_yaml_file(path); }), path + ":1:1: cannot read the file (not a regular file)");
}

TEST(LoadYamlFile, EmptyFileIsAnError) {
  ScratchDir dir;
  const std::string path = dir.write("empty.yaml", "# only a comment\n");
  EXPECT_EQ(error_of([&] { load_yaml_file(path); }), path + ":1:1: the file is empty");
}

TEST(LoadYamlFile, SyntaxErrorNamesTheLine) {
  ScratchDir dir;
  // Line 4 is indented deeper than its sibling: "illegal map value" at line 4.
  const std::string path = dir.write("bad.yaml", "name: x\nswarm:\n  count: 2\n   bad: 3\n");
  const std::string msg = error_of([&] { load_yaml_file(path); });
  std::string rest;
  EXPECT_GT(column_after(msg, path, 4, rest), 0) << msg;
  EXPECT_EQ(rest.rfind("YAML syntax error: ", 0), 0u) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
}

TEST(LoadYamlFile, SyntaxErrorInAFlowListNamesItsLineAndColumn) {
  ScratchDir dir;
  // The stray ']' at line 3, column 18.
  const std::string path = dir.write("bad.yaml", "name: x\nswarm:\n  goal: [1, 2, 3]]\n  count: 2\n");
  const std::string msg = error_of([&] { load_yaml_file(path); });
  std::string rest;
  EXPECT_EQ(column_after(msg, path, 3, rest), 18) << msg;
  EXPECT_EQ(rest.rfind("YAML syntax error: ", 0), 0u) << msg;
}

TEST(LoadYamlFile, DuplicateKeyIsAnError) {
  ScratchDir dir;
  const std::string path = dir.write("dup.yaml", "name: x\ncount: 2\nname: y\n");
  Doc doc(path);
  MapReader r = doc.reader();
  r.text("name", "");
  r.integer("count", 1, 1, 10);
  EXPECT_EQ(error_of([&] { r.finish(); }), path + ":3:1: duplicate key 'name' (first at line 1)");
}

// ---- Unknown keys -----------------------------------------------------------------------------

TEST(MapReader, UnknownKeyNamesTheDottedKeyAndSuggestsANearMiss) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nswarm:\n  count: 2\n  cuont: 3\n");
  Doc doc(path);
  MapReader root = doc.reader();
  root.text("name", "");
  auto swarm = root.map("swarm");
  ASSERT_TRUE(swarm);
  EXPECT_EQ(swarm->integer("count", 1, 1, 10), 2);
  EXPECT_EQ(error_of([&] { swarm->finish(); }), path + ":4:3: unknown key 'swarm.cuont' (did you mean 'swarm.count'?)");
}

TEST(MapReader, UnknownKeyFarFromEveryKnownKeyHasNoHint) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nwobble: 3\n");
  Doc doc(path);
  MapReader root = doc.reader();
  root.text("name", "");
  EXPECT_EQ(error_of([&] { root.finish(); }), path + ":2:1: unknown key 'wobble'");
}

TEST(MapReader, EveryReadKeyCountsEvenWhenAbsentOrSkipped) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "a: 1\nb: {c: 2}\n");
  Doc doc(path);
  MapReader root = doc.reader();
  EXPECT_EQ(root.number("a", 0), 1.0);
  EXPECT_EQ(root.number("absent", 7.5), 7.5);
  auto b = root.map("b");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->path(), "b");
  EXPECT_EQ(b->integer("c", 0, 0, 5), 2);
  EXPECT_NO_THROW(b->finish());
  EXPECT_NO_THROW(root.finish());
  EXPECT_FALSE(root.map("nothing"));
}

TEST(MapReader, RootMustBeAMap) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "- 1\n- 2\n");
  Doc doc(path);
  EXPECT_EQ(error_of([&] { doc.reader(); }), path + ":1:1: the scenario must be a map of key: value");
}

// ---- Numbers ----------------------------------------------------------------------------------

TEST(MapReader, OutOfRangeNumberNamesTheKeyAndTheBound) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "radius: -0.5\n"
                                     "dropout: 1.5\n"
                                     "dt: 0.5\n"
                                     "gain: 7\n"
                                     "spacing: 0\n");
  Doc doc(path);
  MapReader r = doc.reader();
  constexpr double inf = MapReader::kInf;
  EXPECT_EQ(error_of([&] { r.number("radius", 1.0, 0.0, inf, true); }),
            path + ":1:9: 'radius' must be > 0, got -0.5");
  EXPECT_EQ(error_of([&] { r.number("dropout", 0.0, 0.0, 1.0); }),
            path + ":2:10: 'dropout' must be in [0, 1], got 1.5");
  EXPECT_EQ(error_of([&] { r.number("dt", 0.01, 0.0, 0.1, true); }),
            path + ":3:5: 'dt' must be in (0, 0.1], got 0.5");
  EXPECT_EQ(error_of([&] { r.number("gain", 1.0, -inf, 5.0); }), path + ":4:7: 'gain' must be <= 5, got 7");
  EXPECT_EQ(error_of([&] { r.number("spacing", 1.0, 0.0, inf, true); }),
            path + ":5:10: 'spacing' must be > 0, got 0");
  // The inclusive lower bound admits the bound itself.
  EXPECT_EQ(r.number("spacing", 1.0, 0.0, inf), 0.0);
}

TEST(MapReader, OutOfRangeIntegerNamesTheKeyAndTheBound) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "swarm:\n  count: 0\n");
  Doc doc(path);
  MapReader r = doc.reader();
  auto swarm = r.map("swarm");
  ASSERT_TRUE(swarm);
  EXPECT_EQ(error_of([&] { swarm->integer("count", 1, 1, 100000); }),
            path + ":2:10: 'swarm.count' must be in [1, 100000], got 0");
}

TEST(MapReader, NonNumbersAreRejectedWithTheValueShown) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "a: abc\n"
                                     "b: .inf\n"
                                     "c: [1, 2]\n"
                                     "n: 2.5\n"
                                     "f: maybe\n");
  Doc doc(path);
  MapReader r = doc.reader();
  EXPECT_EQ(error_of([&] { r.number("a", 0.0); }), path + ":1:4: 'a' must be a finite number, got 'abc'");
  EXPECT_EQ(error_of([&] { r.number("b", 0.0); }), path + ":2:4: 'b' must be a finite number, got '.inf'");
  EXPECT_EQ(error_of([&] { r.number("c", 0.0); }), path + ":3:4: 'c' must be a finite number");
  EXPECT_EQ(error_of([&] { r.integer("n", 0, 0, 10); }), path + ":4:4: 'n' must be an integer, got '2.5'");
  EXPECT_EQ(error_of([&] { r.integer("a", 0, 0, 10); }), path + ":1:4: 'a' must be an integer, got 'abc'");
  EXPECT_EQ(error_of([&] { r.boolean("f", false); }), path + ":5:4: 'f' must be true or false");
}

TEST(MapReader, ChoicesListTheAllowedValues) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "model: perfect\nother: noisy\n");
  Doc doc(path);
  MapReader r = doc.reader();
  EXPECT_EQ(error_of([&] { r.choice("model", "ideal", {"ideal", "noisy"}); }),
            path + ":1:8: 'model' must be one of ideal, noisy, got 'perfect'");
  EXPECT_EQ(r.choice("other", "ideal", {"ideal", "noisy"}), "noisy");
  EXPECT_EQ(r.choice("absent", "ideal", {"ideal", "noisy"}), "ideal");
}

TEST(MapReader, VectorsNeedTheirLength) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "goal: [1, 2]\n"
                                     "center: [1, 2]\n"
                                     "bad: [1, x, 3]\n"
                                     "goals:\n"
                                     "  - [1, 2, 3]\n"
                                     "  - [4, 5]\n");
  Doc doc(path);
  MapReader r = doc.reader();
  EXPECT_EQ(error_of([&] { r.vec3("goal", {0, 0, 0}); }), path + ":1:7: 'goal' must be a list [x, y, z]");
  const geometry::Vec2 c = r.vec2("center", {0, 0});
  EXPECT_EQ(c, geometry::Vec2(1, 2));
  EXPECT_EQ(error_of([&] { r.vec3("bad", {0, 0, 0}); }), path + ":3:6: 'bad' must be a finite number, got 'x'");
  // A bad item of a list is reported at the item.
  EXPECT_EQ(error_of([&] { r.vec3_list("goals"); }), path + ":6:5: each item of 'goals' must be [x, y, z]");
}

TEST(MapReader, ItemsOfAListOfMapsAreNamedByIndex) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "world:\n"
                                     "  cylinders:\n"
                                     "    - {center: [0, 0], radius: 0.2}\n"
                                     "    - {center: [1, 0], radius: -1}\n");
  Doc doc(path);
  MapReader r = doc.reader();
  auto w = r.map("world");
  ASSERT_TRUE(w);
  auto items = w->map_list("cylinders");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[1].path(), "world.cylinders.1");
  EXPECT_EQ(error_of([&] { items[1].number("radius", 0.2, 0.0, MapReader::kInf, true); }),
            path + ":4:32: 'world.cylinders.1.radius' must be > 0, got -1");
}

TEST(MapReader, FailNamesTheKeyOrTheMap) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nswarm:\n  count: 2\n");
  Doc doc(path);
  MapReader r = doc.reader();
  auto swarm = r.map("swarm");
  ASSERT_TRUE(swarm);
  EXPECT_EQ(error_of([&] { swarm->fail("count", "too many"); }), path + ":3:10: too many");
  EXPECT_EQ(error_of([&] { swarm->fail("", "the swarm is odd"); }), path + ":3:3: the swarm is odd");
  // An absent key is reported at its map.
  EXPECT_EQ(error_of([&] { swarm->fail("goal", "needs a goal"); }), path + ":3:3: needs a goal");
}

// ---- --set overrides --------------------------------------------------------------------------

TEST(ApplyOverride, CreatesMissingMapsAndRecordsTheOverride) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nswarm:\n  count: 2\n");
  Doc doc(path);
  apply_override(doc.root, "perception.neighbors.sigma_r=0.5", *doc.source);
  apply_override(doc.root, "swarm.count=7", *doc.source);
  apply_override(doc.root, "swarm.goal=[1, 2, 3]", *doc.source);

  MapReader r = doc.reader();
  EXPECT_EQ(r.text("name", ""), "x");
  auto perception = r.map("perception");
  ASSERT_TRUE(perception);
  auto neighbors = perception->map("neighbors");
  ASSERT_TRUE(neighbors);
  EXPECT_EQ(neighbors->number("sigma_r", 0.0), 0.5);
  auto swarm = r.map("swarm");
  ASSERT_TRUE(swarm);
  EXPECT_EQ(swarm->integer("count", 1, 1, 100), 7);  // Replaced, not duplicated.
  EXPECT_EQ(swarm->vec3("goal", {0, 0, 0}), geometry::Vec3(1, 2, 3));
  EXPECT_NO_THROW(swarm->finish());
  EXPECT_NO_THROW(neighbors->finish());
  EXPECT_NO_THROW(perception->finish());
  EXPECT_NO_THROW(r.finish());

  EXPECT_EQ(doc.source->overrides.at("perception.neighbors.sigma_r"), "perception.neighbors.sigma_r=0.5");
  EXPECT_EQ(doc.source->overrides.at("swarm.count"), "swarm.count=7");
}

TEST(ApplyOverride, ErrorsInAnOverriddenValueNameTheOverride) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nswarm:\n  count: 2\n");
  Doc doc(path);
  apply_override(doc.root, "swarm.count=abc", *doc.source);
  apply_override(doc.root, "perception.neighbors.dropout=2", *doc.source);
  MapReader r = doc.reader();
  auto swarm = r.map("swarm");
  ASSERT_TRUE(swarm);
  EXPECT_EQ(error_of([&] { swarm->integer("count", 1, 1, 100); }),
            "--set swarm.count=abc: 'swarm.count' must be an integer, got 'abc'");
  // A map the override created is reported as the override too.
  auto perception = r.map("perception");
  ASSERT_TRUE(perception);
  auto neighbors = perception->map("neighbors");
  ASSERT_TRUE(neighbors);
  EXPECT_EQ(error_of([&] { neighbors->number("dropout", 0.0, 0.0, 1.0); }),
            "--set perception.neighbors.dropout=2: 'perception.neighbors.dropout' must be in [0, 1], got 2");
  // Values the override did not touch keep their file place.
  EXPECT_EQ(error_of([&] { r.fail("name", "bad name"); }), path + ":1:7: bad name");
}

TEST(ApplyOverride, UnknownKeyFromAnOverrideNamesTheOverride) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nswarm:\n  count: 2\n");
  Doc doc(path);
  apply_override(doc.root, "swarm.cuont=3", *doc.source);
  MapReader r = doc.reader();
  auto swarm = r.map("swarm");
  ASSERT_TRUE(swarm);
  swarm->integer("count", 1, 1, 100);
  EXPECT_EQ(error_of([&] { swarm->finish(); }), "--set swarm.cuont=3: unknown key 'swarm.cuont' (did you mean 'swarm.count'?)");
}

TEST(ApplyOverride, UnknownKeyInAMapTheOverrideCreatedNamesTheOverride) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nswarm:\n  count: 2\n");
  Doc doc(path);
  // 'swarm.modle' does not exist in the file: the override creates it, and the error is the override's.
  apply_override(doc.root, "swarm.modle.cohesion_weight=2", *doc.source);
  MapReader r = doc.reader();
  auto swarm = r.map("swarm");
  ASSERT_TRUE(swarm);
  swarm->integer("count", 1, 1, 100);
  swarm->map("model");
  EXPECT_EQ(error_of([&] { swarm->finish(); }),
            "--set swarm.modle.cohesion_weight=2: unknown key 'swarm.modle' (did you mean 'swarm.model'?)");
}

TEST(ApplyOverride, MalformedAssignmentsAreRejected) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\nswarm:\n  count: 2\n");
  Doc doc(path);
  YamlSource& src = *doc.source;
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "swarm.count", src); }),
            "--set swarm.count: expected key=value, e.g. --set swarm.count=5");
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "=5", src); }),
            "--set =5: expected key=value, e.g. --set swarm.count=5");
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "swarm..count=5", src); }),
            "--set swarm..count=5: empty component in the key 'swarm..count'");
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "swarm.count=[1, 2", src); }).rfind(
                "--set swarm.count=[1, 2: the value is not valid YAML: ", 0),
            0u);
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "swarm.count={a: 1}", src); }),
            "--set swarm.count={a: 1}: the value must be a scalar or a list");
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "swarm.count.x=1", src); }),
            "--set swarm.count.x=1: the key before 'x' is not a map");
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "swarm.count.x.y=1", src); }),
            "--set swarm.count.x.y=1: 'count' is not a map");
  EXPECT_TRUE(src.overrides.empty());
}

TEST(ApplyOverride, ARootThatIsNotAMapIsReportedNotDereferenced) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "just a string\n");
  Doc doc(path);
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "a.b=1", *doc.source); }),
            "--set a.b=1: the scenario is not a map of key: value");
  EXPECT_EQ(error_of([&] { apply_override(doc.root, "a=1", *doc.source); }),
            "--set a=1: the scenario is not a map of key: value");
}

TEST(ApplyOverride, AValueMayContainEqualsSigns) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", "name: x\n");
  Doc doc(path);
  apply_override(doc.root, "name=a=b", *doc.source);
  MapReader r = doc.reader();
  EXPECT_EQ(r.text("name", ""), "a=b");
}

}  // namespace
}  // namespace uvswarm::world
