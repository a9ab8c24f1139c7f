// Tests of the scene file (theory.md §7): defaults, a full document, every class of error (each
// message must name the key and, for a range, the range), files, and the JSON round trip.
#include "Error.h"
#include "Scene/Scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using namespace tf;
namespace fs = std::filesystem;

// --- helpers -------------------------------------------------------------------------------

/// The message of the tf::Error that f throws ("(no error)" when it throws none).
std::string errorOf(const std::function<void()> &f) {
  try {
    f();
  } catch (const Error &e) {
    return e.what();
  }
  return "(no error)";
}

std::string parseError(const std::string &doc) {
  return errorOf([&] { (void)parseScene(doc); });
}

/// parseScene(doc) throws a tf::Error whose message contains every one of `parts`.
void expectError(const std::string &doc, const std::vector<std::string> &parts) {
  SCOPED_TRACE("document: " + doc);
  const std::string message = parseError(doc);
  for (const std::string &part : parts)
    EXPECT_NE(message.find(part), std::string::npos)
        << "message: " << message << "\nexpected to contain: " << part;
}

std::string str(const Vec3 &v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

void expectVecEq(const Vec3 &a, const Vec3 &b, const std::string &what) {
  EXPECT_TRUE(a == b) << what << ": " << str(a) << " != " << str(b);
}

/// Every member of two scenes is equal (exactly: the round trip must be lossless).
void expectSceneEq(const Scene &a, const Scene &b) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);

  EXPECT_EQ(a.time.dt, b.time.dt);
  EXPECT_EQ(a.time.frameInterval, b.time.frameInterval);
  EXPECT_EQ(a.time.frames, b.time.frames);

  ASSERT_EQ(a.core.points.size(), b.core.points.size());
  for (std::size_t i = 0; i < a.core.points.size(); ++i)
    expectVecEq(a.core.points[i], b.core.points[i], "core.points[" + std::to_string(i) + "]");
  EXPECT_EQ(a.core.interpolation, b.core.interpolation);
  EXPECT_EQ(a.core.closed, b.core.closed);
  EXPECT_EQ(a.core.segments, b.core.segments);
  EXPECT_EQ(a.core.circulation, b.core.circulation);
  EXPECT_EQ(a.core.coreRadiusFraction, b.core.coreRadiusFraction);
  EXPECT_EQ(a.core.selfAdvection, b.core.selfAdvection);
  expectVecEq(a.core.wind, b.core.wind, "core.wind");
  EXPECT_EQ(a.core.top, b.core.top);

  EXPECT_EQ(a.funnel.alpha, b.funnel.alpha);
  EXPECT_EQ(a.funnel.swirl, b.funnel.swirl);
  ASSERT_EQ(a.funnel.keyframes.size(), b.funnel.keyframes.size());
  for (std::size_t i = 0; i < a.funnel.keyframes.size(); ++i) {
    const ProfileKeyframe &ka = a.funnel.keyframes[i], &kb = b.funnel.keyframes[i];
    EXPECT_EQ(ka.time, kb.time) << "keyframe " << i;
    ASSERT_EQ(ka.profile.size(), kb.profile.size()) << "keyframe " << i;
    for (std::size_t j = 0; j < ka.profile.size(); ++j) {
      EXPECT_EQ(ka.profile[j].x, kb.profile[j].x) << "keyframe " << i << " pair " << j;
      EXPECT_EQ(ka.profile[j].y, kb.profile[j].y) << "keyframe " << i << " pair " << j;
    }
  }

  EXPECT_EQ(a.particles.perStep, b.particles.perStep);
  EXPECT_EQ(a.particles.max, b.particles.max);
  EXPECT_EQ(a.particles.lifetime, b.particles.lifetime);
  EXPECT_EQ(a.particles.seed, b.particles.seed);
  EXPECT_EQ(a.particles.emit, b.particles.emit);
  EXPECT_EQ(a.particles.emitRadiusFactor, b.particles.emitRadiusFactor);
  EXPECT_EQ(a.particles.device, b.particles.device);

  EXPECT_EQ(a.terrain.type, b.terrain.type);
  expectVecEq(a.terrain.point, b.terrain.point, "terrain.point");
  expectVecEq(a.terrain.normal, b.terrain.normal, "terrain.normal");
  EXPECT_EQ(a.terrain.file, b.terrain.file);
  EXPECT_EQ(a.terrain.array, b.terrain.array);
}

/// A fresh empty folder under the system temp folder, removed at the end of the test.
class TempDir {
public:
  TempDir() {
    const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("TestScene_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string write(const std::string &name, const std::string &text) const {
    const fs::path file = path_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file.string();
  }
  const fs::path &path() const { return path_; }

private:
  fs::path path_;
};

// --- defaults and full documents -----------------------------------------------------------

// The defaults of every key are the tornado of Data/scenes/default.json (the menu's Tornado,
// the bench's scene): a scene that gives no key is that file, value for value.
TEST(Scene, DefaultSceneIsDataDefaultJson) {
  Scene file = loadSceneFile(std::string(TWISTERFORGE_SOURCE_DIR) + "/Data/scenes/default.json");
  file.name.clear();
  file.description.clear();
  expectSceneEq(file, defaultScene());
  EXPECT_EQ(sceneToJson(file), sceneToJson(defaultScene()));
  EXPECT_EQ(parseScene("{}").core.circulation, 20000.0);
  EXPECT_EQ(parseScene("{}").funnel.swirl, SwirlMode::Local);
}

TEST(Scene, EmptyDocumentGivesTheDefaults) {
  expectSceneEq(parseScene("{}"), defaultScene());
  // Empty sections keep their defaults too.
  expectSceneEq(parseScene(R"({"time": {}, "core": {}, "funnel": {}, "particles": {},
                                "terrain": {}})"),
                defaultScene());
}

TEST(Scene, MissingKeysKeepTheirDefaults) {
  const Scene s = parseScene(R"({"core": {"circulation": -2500}})");
  Scene expected = defaultScene();
  expected.core.circulation = -2500.0;
  expectSceneEq(s, expected);
}

TEST(Scene, FullDocumentParsesEveryKey) {
  const Scene s = parseScene(R"({
    "version": 1,
    "name": "Moore 2013",
    "description": "EF5 wedge",
    "time": { "dt": 0.002, "frame_interval": 0.1, "frames": 250 },
    "core": { "points": [[1, 2, 0], [10, 0, 400], [30, 5, 900]],
              "interpolation": "polyline", "closed": false, "segments": 80,
              "circulation": 25000.5, "core_radius_fraction": 0.001,
              "self_advection": false, "wind": [12, -3.5, 0.25], "top": "free" },
    "funnel": { "alpha": 120.0, "swirl": "local",
                "keyframes": [ { "time": 0.0, "profile": [[0, 50], [500, 90]] },
                               { "time": 5.5, "profile": [[0, 80], [300, 100], [900, 200]] } ] },
    "particles": { "per_step": 250, "max": 200000, "lifetime": 12.5, "seed": 9007199254740992,
                   "emit": "core", "emit_radius_factor": 1.5, "device": "gpu" },
    "terrain": { "type": "plane", "point": [0, 0, -2], "normal": [0, 0, 4] }
  })");
  EXPECT_EQ(s.version, 1);
  EXPECT_EQ(s.name, "Moore 2013");
  EXPECT_EQ(s.description, "EF5 wedge");
  EXPECT_EQ(s.time.dt, 0.002);
  EXPECT_EQ(s.time.frameInterval, 0.1);
  EXPECT_EQ(s.time.frames, 250);
  ASSERT_EQ(s.core.points.size(), 3u);
  expectVecEq(s.core.points[0], Vec3(1, 2, 0), "core.points[0]");
  expectVecEq(s.core.points[1], Vec3(10, 0, 400), "core.points[1]");
  expectVecEq(s.core.points[2], Vec3(30, 5, 900), "core.points[2]");
  EXPECT_EQ(s.core.interpolation, CurveInterpolation::Polyline);
  EXPECT_FALSE(s.core.closed);
  EXPECT_EQ(s.core.segments, 80);
  EXPECT_EQ(s.core.circulation, 25000.5);
  EXPECT_EQ(s.core.coreRadiusFraction, 0.001);
  EXPECT_FALSE(s.core.selfAdvection);
  expectVecEq(s.core.wind, Vec3(12, -3.5, 0.25), "core.wind");
  EXPECT_EQ(s.core.top, TopMode::Free);
  EXPECT_EQ(s.funnel.alpha, 120.0);
  EXPECT_EQ(s.funnel.swirl, SwirlMode::Local);
  ASSERT_EQ(s.funnel.keyframes.size(), 2u);
  EXPECT_EQ(s.funnel.keyframes[0].time, 0.0);
  ASSERT_EQ(s.funnel.keyframes[0].profile.size(), 2u);
  EXPECT_TRUE(s.funnel.keyframes[0].profile[1] == Vec2(500, 90));
  EXPECT_EQ(s.funnel.keyframes[1].time, 5.5);
  ASSERT_EQ(s.funnel.keyframes[1].profile.size(), 3u);
  EXPECT_TRUE(s.funnel.keyframes[1].profile[2] == Vec2(900, 200));
  EXPECT_EQ(s.particles.perStep, 250);
  EXPECT_EQ(s.particles.max, 200000);
  EXPECT_EQ(s.particles.lifetime, 12.5);
  EXPECT_EQ(s.particles.seed, 9007199254740992u);
  EXPECT_EQ(s.particles.emit, EmitMode::Core);
  EXPECT_EQ(s.particles.emitRadiusFactor, 1.5);
  EXPECT_EQ(s.particles.device, DeviceMode::Gpu);
  EXPECT_EQ(s.terrain.type, TerrainType::Plane);
  expectVecEq(s.terrain.point, Vec3(0, 0, -2), "terrain.point");
  expectVecEq(s.terrain.normal, Vec3(0, 0, 1), "terrain.normal (normalized)");
}

TEST(Scene, PlaneNormalIsNormalized) {
  const Scene s = parseScene(R"({"terrain": {"normal": [3, 0, 4]}})");
  EXPECT_NEAR(s.terrain.normal.x, 0.6, 1e-15);
  EXPECT_EQ(s.terrain.normal.y, 0.0);
  EXPECT_NEAR(s.terrain.normal.z, 0.8, 1e-15);
  // Huge and tiny normals do not overflow or underflow.
  EXPECT_NEAR(parseScene(R"({"terrain": {"normal": [0, 1e300, 1e300]}})").terrain.normal.y,
              std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(parseScene(R"({"terrain": {"normal": [1e-300, 0, 0]}})").terrain.normal.x, 1.0,
              1e-15);
}

TEST(Scene, ClosedCoreNeedsThreePointsAndSegments) {
  const Scene s = parseScene(
      R"({"core": {"closed": true, "segments": 3, "self_advection": false, "points": [[0,0,0], [1,0,0], [0,1,0]]}})");
  EXPECT_TRUE(s.core.closed);
  EXPECT_EQ(s.core.segments, 3);
  expectError(R"({"core": {"closed": true, "points": [[0,0,0], [1,0,0]]}})",
              {"\"core.points\"", "has 2 points", "at least 3", "closed"});
  expectError(R"({"core": {"closed": true, "segments": 2,
                           "points": [[0,0,0], [1,0,0], [0,1,0]]}})",
              {"\"core.segments\"", "[3, 100000]", "closed"});
  // The closing segment of a closed core counts as consecutive.
  expectError(R"({"core": {"closed": true, "points": [[0,0,0], [1,0,0], [0,1,0], [0,0,0]]}})",
              {"\"core.points[0]\" coincides with \"core.points[3]\""});
}

TEST(Scene, HeightfieldTerrain) {
  const Scene s =
      parseScene(R"({"terrain": {"type": "heightfield", "file": "dem.vti"}})", "/data/scenes");
  EXPECT_EQ(s.terrain.type, TerrainType::Heightfield);
  EXPECT_EQ(s.terrain.file, (fs::path("/data/scenes") / "dem.vti").string());
  EXPECT_EQ(s.terrain.array, "elevation");

  const Scene absolute = parseScene(
      R"({"terrain": {"type": "heightfield", "file": "/dem/a.vti", "array": "height"}})",
      "/data/scenes");
  EXPECT_EQ(absolute.terrain.file, "/dem/a.vti");
  EXPECT_EQ(absolute.terrain.array, "height");

  // Without a base folder a relative path stays as it is.
  EXPECT_EQ(parseScene(R"({"terrain": {"type": "heightfield", "file": "dem.vti"}})").terrain.file,
            "dem.vti");
}

// --- errors ---------------------------------------------------------------------------------

TEST(SceneErrors, UnknownKeyTopLevel) {
  expectError(R"({"versoin": 1})",
              {"unknown key \"versoin\"", "allowed: version, name, description, time, core"});
}

TEST(SceneErrors, UnknownKeyNested) {
  expectError(R"({"core": {"segmnts": 64}})",
              {"unknown key \"core.segmnts\"", "allowed: points, interpolation, closed, segments"});
  expectError(R"({"time": {"df": 0.001}})", {"unknown key \"time.df\"", "dt, frame_interval"});
  expectError(R"({"funnel": {"keyframes": [{"time": 0, "profile": [[0,1],[1,2]], "t": 1}]}})",
              {"unknown key \"funnel.keyframes[0].t\"", "allowed: time, profile"});
  expectError(R"({"particles": {"devices": "gpu"}})", {"unknown key \"particles.devices\""});
}

TEST(SceneErrors, UnknownKeyDependsOnTerrainType) {
  expectError(R"({"terrain": {"type": "plane", "file": "dem.vti"}})",
              {"unknown key \"terrain.file\"", "plane", "allowed: type, point, normal"});
  expectError(R"({"terrain": {"file": "dem.vti"}})", {"unknown key \"terrain.file\""});
  expectError(R"({"terrain": {"type": "heightfield", "file": "d.vti", "normal": [0,0,1]}})",
              {"unknown key \"terrain.normal\"", "heightfield", "allowed: type, file, array"});
}

TEST(SceneErrors, WrongType) {
  // string for a number
  expectError(R"({"core": {"circulation": "1000"}})",
              {"\"core.circulation\" must be a number, got string"});
  // a float for an integer (64.0 too: integers must be JSON integers)
  expectError(R"({"core": {"segments": 64.5}})",
              {"\"core.segments\" must be an integer, got number 64.5"});
  expectError(R"({"time": {"frames": 100.0}})", {"\"time.frames\" must be an integer"});
  expectError(R"({"particles": {"seed": 1.5}})", {"\"particles.seed\" must be an integer"});
  // an object for an array
  expectError(R"({"core": {"points": {"x": 0}}})",
              {"\"core.points\" must be an array", "got object"});
  expectError(R"({"core": {"wind": {"x": 0}}})",
              {"\"core.wind\" must be an array of 3 numbers or a list of {\"time\", \"wind\"} keyframes, got object"});
  // wrong sizes and element types
  expectError(R"({"core": {"wind": [1, 2]}})", {"\"core.wind\"", "got array of 2"});
  expectError(R"({"core": {"points": [[0,0,0], [1,1]]}})", {"\"core.points[1]\"", "3 numbers"});
  expectError(R"({"core": {"points": [[0,0,0], [1,"a",1]]}})",
              {"\"core.points[1][1]\" must be a number, got string"});
  expectError(R"({"funnel": {"keyframes": [{"profile": [[0, 1, 2], [1, 2]]}]}})",
              {"\"funnel.keyframes[0].profile[0]\"", "[z, r] pair"});
  expectError(R"({"funnel": {"keyframes": {"time": 0}}})",
              {"\"funnel.keyframes\" must be an array"});
  expectError(R"({"funnel": {"keyframes": [[0, 1]]}})",
              {"\"funnel.keyframes[0]\" must be an object, got array of 2"});
  // booleans, strings, sections
  expectError(R"({"core": {"closed": 1}})", {"\"core.closed\" must be a boolean, got number 1"});
  expectError(R"({"core": {"self_advection": "yes"}})",
              {"\"core.self_advection\" must be a boolean, got string"});
  expectError(R"({"core": {"top": 1}})", {"\"core.top\" must be a string"});
  expectError(R"({"name": 3})", {"\"name\" must be a string"});
  expectError(R"({"terrain": {"type": "heightfield", "file": null}})",
              {"\"terrain.file\" must be a string, got null"});
  expectError(R"({"time": [1]})", {"\"time\" must be an object, got array of 1"});
  expectError(R"({"version": "1"})", {"\"version\" must be an integer, got string"});
}

TEST(SceneErrors, MissingKeyframeProfile) {
  expectError(R"({"funnel": {"keyframes": [{"time": 0}]}})",
              {"\"funnel.keyframes[0].profile\" is required"});
}

struct RangeCase {
  const char *label;
  const char *doc;
  std::vector<std::string> parts; ///< key and range text expected in the message
};

class SceneOutOfRange : public ::testing::TestWithParam<RangeCase> {};

TEST_P(SceneOutOfRange, MessageNamesKeyAndRange) { expectError(GetParam().doc, GetParam().parts); }

const RangeCase kRangeCases[] = {
    {"Version", R"({"version": 2})", {"\"version\" = 2", "[1, 1]"}},
    {"DtNegative", R"({"time": {"dt": -1}})",
     {"\"time.dt\" = -1 is out of range (0, 1]"}},
    {"DtZero", R"({"time": {"dt": 0}})", {"\"time.dt\" = 0", "(0, 1]"}},
    {"DtTooLarge", R"({"time": {"dt": 2, "frame_interval": 4}})", {"\"time.dt\" = 2", "(0, 1]"}},
    {"FrameIntervalZero", R"({"time": {"frame_interval": 0}})",
     {"\"time.frame_interval\" = 0", "(0, 3600]"}},
    {"FramesZero", R"({"time": {"frames": 0}})", {"\"time.frames\" = 0", "[1, 1000000]"}},
    {"FramesHuge", R"({"time": {"frames": 10000000000}})",
     {"\"time.frames\" = 10000000000", "[1, 1000000]"}},
    {"SegmentsOne", R"({"core": {"segments": 1}})", {"\"core.segments\" = 1", "[2, 100000]"}},
    {"SegmentsNegative", R"({"core": {"segments": -5}})",
     {"\"core.segments\" = -5", "[2, 100000]"}},
    {"CirculationZero", R"({"core": {"circulation": 0}})",
     {"\"core.circulation\" = 0", "[-1e8, 1e8], not 0"}},
    {"CirculationHuge", R"({"core": {"circulation": -2e8}})",
     {"\"core.circulation\" = -2e8", "[-1e8, 1e8]"}},
    {"RadiusFractionNegative", R"({"core": {"core_radius_fraction": -0.001}})",
     {"\"core.core_radius_fraction\" = -0.001", "(0, 0.05]"}},
    {"RadiusFractionTooLarge", R"({"core": {"core_radius_fraction": 0.1}})",
     {"\"core.core_radius_fraction\" = 0.1", "(0, 0.05]"}},
    {"WindComponent", R"({"core": {"wind": [0, 1500, 0]}})",
     {"\"core.wind[1]\" = 1500", "[-1000, 1000]"}},
    {"InterpolationEnum", R"({"core": {"interpolation": "bezier"}})",
     {"\"core.interpolation\" = \"bezier\"", "\"spline\", \"polyline\""}},
    {"TopEnum", R"({"core": {"top": "floating"}})",
     {"\"core.top\" = \"floating\"", "\"tethered\", \"free\""}},
    {"AlphaZero", R"({"funnel": {"alpha": 0}})", {"\"funnel.alpha\" = 0", "[-1e7, 1e7], not 0"}},
    {"SwirlEnum", R"({"funnel": {"swirl": "biot-savart"}})",
     {"\"funnel.swirl\"", "\"biot_savart\", \"local\""}},
    {"NoKeyframes", R"({"funnel": {"keyframes": []}})",
     {"\"funnel.keyframes\" has 0 keyframes", "at least 1"}},
    {"KeyframeTimesOutOfOrder",
     R"({"funnel": {"keyframes": [{"time": 2, "profile": [[0,1],[1,2]]},
                                  {"time": 1, "profile": [[0,1],[1,2]]}]}})",
     {"\"funnel.keyframes[1].time\" = 1", "\"funnel.keyframes[0].time\" = 2",
      "strictly increasing"}},
    {"KeyframeTimesEqual",
     R"({"funnel": {"keyframes": [{"time": 2, "profile": [[0,1],[1,2]]},
                                  {"time": 2, "profile": [[0,1],[1,2]]}]}})",
     {"\"funnel.keyframes[1].time\"", "strictly increasing"}},
    {"ProfileOnePair", R"({"funnel": {"keyframes": [{"profile": [[0, 1]]}]}})",
     {"\"funnel.keyframes[0].profile\" has 1 pair", "at least 2"}},
    {"ProfileZNotIncreasing",
     R"({"funnel": {"keyframes": [{"profile": [[0, 1], [250, 2], [100, 3]]}]}})",
     {"\"funnel.keyframes[0].profile[2].z\" = 100",
      "\"funnel.keyframes[0].profile[1].z\" = 250", "strictly increasing"}},
    {"ProfileRadiusZero", R"({"funnel": {"keyframes": [{"profile": [[0, 1], [10, 0]]}]}})",
     {"\"funnel.keyframes[0].profile[1].r\" = 0", "(0, inf)"}},
    {"ProfileRadiusNegative", R"({"funnel": {"keyframes": [{"profile": [[0, -1], [10, 2]]}]}})",
     {"\"funnel.keyframes[0].profile[0].r\" = -1", "(0, inf)"}},
    {"PerStepNegative", R"({"particles": {"per_step": -1}})",
     {"\"particles.per_step\" = -1", "[0, 10000000]"}},
    {"MaxTooLarge", R"({"particles": {"max": 100000001}})",
     {"\"particles.max\" = 100000001", "[0, 100000000]"}},
    {"LifetimeZero", R"({"particles": {"lifetime": 0}})",
     {"\"particles.lifetime\" = 0", "(0, 1e6]"}},
    {"SeedNegative", R"({"particles": {"seed": -1}})",
     {"\"particles.seed\" = -1", "[0, 9007199254740992]"}},
    {"SeedTooLarge", R"({"particles": {"seed": 18446744073709551615}})",
     {"\"particles.seed\" = 18446744073709551615", "[0, 9007199254740992]"}},
    {"EmitEnum", R"({"particles": {"emit": "top"}})",
     {"\"particles.emit\" = \"top\"", "\"base\", \"core\""}},
    {"EmitRadiusFactor", R"({"particles": {"emit_radius_factor": 101}})",
     {"\"particles.emit_radius_factor\" = 101", "(0, 100]"}},
    {"DeviceEnum", R"({"particles": {"device": "cuda"}})",
     {"\"particles.device\" = \"cuda\"", "\"auto\", \"cpu\", \"gpu\""}},
    {"TerrainTypeEnum", R"({"terrain": {"type": "mesh"}})",
     {"\"terrain.type\" = \"mesh\"", "\"plane\", \"heightfield\""}},
    {"PlaneNormalZero", R"({"terrain": {"normal": [0, 0, 0]}})",
     {"\"terrain.normal\"", "nonzero"}},
    {"HeightfieldNoFile", R"({"terrain": {"type": "heightfield"}})",
     {"\"terrain.file\" is required"}},
    {"HeightfieldEmptyFile", R"({"terrain": {"type": "heightfield", "file": ""}})",
     {"\"terrain.file\" is required", "non-empty"}},
    {"HeightfieldEmptyArray", R"({"terrain": {"type": "heightfield", "file": "a", "array": ""}})",
     {"\"terrain.array\"", "non-empty"}},
};

INSTANTIATE_TEST_SUITE_P(SceneErrors, SceneOutOfRange, ::testing::ValuesIn(kRangeCases),
                         [](const ::testing::TestParamInfo<RangeCase> &param) {
                           return std::string(param.param.label);
                         });

TEST(SceneErrors, FewerThanTwoCorePoints) {
  expectError(R"({"core": {"points": [[0, 0, 0]]}})",
              {"\"core.points\" has 1 point,", "needs at least 2"});
  expectError(R"({"core": {"points": []}})", {"\"core.points\" has 0 points", "at least 2"});
}

TEST(SceneErrors, CoincidentConsecutivePoints) {
  // Exactly equal.
  expectError(R"({"core": {"points": [[0,0,0], [1,0,0], [1,0,0], [2,0,0]]}})",
              {"\"core.points[2]\" coincides with \"core.points[1]\""});
  // Within 1e-9 of the bounding-box diagonal (1000 m -> 1e-6 m).
  expectError(R"({"core": {"points": [[0,0,0], [0,0,500], [0,0,500.0000001], [0,0,1000]]}})",
              {"\"core.points[2]\" coincides with \"core.points[1]\"", "bounding-box diagonal"});
  // Farther apart than the tolerance, and a repeated point that is not consecutive: fine.
  EXPECT_NO_THROW(parseScene(R"({"core": {"points": [[0,0,0], [0,0,500], [0,0,500.01]]}})"));
  EXPECT_NO_THROW(parseScene(R"({"core": {"points": [[0,0,0], [0,0,500], [0,0,0]]}})"));
}

TEST(SceneErrors, CoreRadiusTooLargeForTheSegments) {
  // a / l = core_radius_fraction x segments must stay below 0.25 (segments >= 4 core radii):
  // 0.002 x 128 = 0.256 is refused at validation, naming both keys, before any run is built;
  // 0.0019 x 128 = 0.2432 passes.
  expectError(R"({"core": {"segments": 128, "core_radius_fraction": 0.002}})",
              {"core.core_radius_fraction", "core.segments", "below 0.25", "0.256"});
  EXPECT_NO_THROW(parseScene(R"({"core": {"segments": 128, "core_radius_fraction": 0.0019},
                                 "time": {"dt": 0.0005}})"));
}

// Found by the fuzzer: z = -1e308 and 1e308 are finite and increasing, but the spline through
// them overflows in between; the difference of two z must be finite.
TEST(SceneErrors, ProfileSpanBeyondADouble) {
  expectError(R"({"funnel": {"keyframes": [{"time": 0, "profile": [[-1e308, 1e308], [1e308, 1e-308]]}]}})",
              {"\"funnel.keyframes[0].profile[1].z\" = 1e308", "difference must be finite"});
}

// Found by the fuzzer: with r and z near the limits of a double the spline's value at a point
// itself rounds to <= 0 (1e308 − 1e308 + ...); the points are sampled with the spans.
TEST(SceneErrors, ProfileValueAtAPointRoundsToZero) {
  expectError(R"({"funnel": {"keyframes": [{"time": 0, "profile": [[3.812872081341281e180, 9.999996669281301e307], [1e308, 1e-308]]}]}})",
              {"\"funnel.keyframes[0].profile\"", "dips to r ="});
}

TEST(SceneErrors, FrameIntervalNotAMultipleOfDt) {
  expectError(R"({"time": {"dt": 0.001, "frame_interval": 0.0405}})",
              {"\"time.frame_interval\" = 0.0405", "whole multiple of \"time.dt\" = 0.001"});
  expectError(R"({"time": {"dt": 0.01, "frame_interval": 0.005}})",
              {"\"time.frame_interval\"", "whole multiple"});
  // Round-off in the ratio is fine (0.045 / 0.001 = 44.99999999999999).
  EXPECT_NO_THROW(parseScene(R"({"time": {"dt": 0.001, "frame_interval": 0.045}})"));
  EXPECT_NO_THROW(parseScene(R"({"time": {"dt": 0.1, "frame_interval": 0.3},
                                 "core": {"self_advection": false}})"));
}

TEST(SceneErrors, TruncatedJson) {
  const std::string message = parseError(R"({"time": {"dt": 0.001)");
  EXPECT_NE(message.find("not valid JSON"), std::string::npos) << message;
  EXPECT_NE(message.find("byte"), std::string::npos) << message;
  expectError("", {"not valid JSON"});
  expectError(R"({"time": {"dt": 0.001,}})", {"not valid JSON"});
  expectError(R"({"core": {"circulation": 1e400}})", {"not valid JSON", "1e400"});
}

TEST(SceneErrors, NonObjectRoot) {
  expectError("[1, 2]", {"the document must be a JSON object, got array of 2"});
  expectError("42", {"must be a JSON object"});
  expectError("null", {"must be a JSON object"});
}

TEST(SceneErrors, DuplicateKey) {
  expectError(R"({"core": {"segments": 64, "segments": 65}})",
              {"duplicate key \"core.segments\""});
  expectError(R"({"funnel": {"keyframes": [{"time": 0, "time": 1, "profile": [[0,1],[1,2]]}]}})",
              {"duplicate key \"funnel.keyframes[0].time\""});
}

// --- files ----------------------------------------------------------------------------------

TEST(SceneFile, MissingFile) {
  const std::string path = "/nonexistent/folder/scene.json";
  EXPECT_EQ(errorOf([&] { (void)loadSceneFile(path); }),
            "scene file \"" + path + "\": cannot be read");
}

TEST(SceneFile, EmptyFileOrFolder) {
  TempDir dir;
  const std::string empty = dir.write("empty.json", "");
  EXPECT_EQ(errorOf([&] { (void)loadSceneFile(empty); }),
            "scene file \"" + empty + "\": cannot be read");
  const std::string folder = dir.path().string();
  EXPECT_EQ(errorOf([&] { (void)loadSceneFile(folder); }),
            "scene file \"" + folder + "\": cannot be read");
}

TEST(SceneFile, LoadsAndResolvesPathsAgainstItsFolder) {
  TempDir dir;
  const std::string path = dir.write(
      "scene.json", R"({"core": {"segments": 32}, "terrain": {"type": "heightfield",
                                                             "file": "dem/dem.vti"}})");
  const Scene s = loadSceneFile(path);
  EXPECT_EQ(s.core.segments, 32);
  EXPECT_EQ(s.terrain.file, (dir.path() / "dem/dem.vti").string());
}

TEST(SceneFile, ParseErrorsNameTheFile) {
  TempDir dir;
  const std::string path = dir.write("bad.json", R"({"core": {"circulation": 0}})");
  const std::string message = errorOf([&] { (void)loadSceneFile(path); });
  EXPECT_EQ(message.rfind("scene file \"" + path + "\": \"core.circulation\" = 0", 0), 0u)
      << message;
  const std::string truncated = dir.write("truncated.json", R"({"core": )");
  EXPECT_NE(errorOf([&] { (void)loadSceneFile(truncated); }).find("not valid JSON"),
            std::string::npos);
}

// --- round trip and validateScene -----------------------------------------------------------

Scene nonDefaultScene() {
  Scene s = defaultScene();
  s.name = "round \"trip\" [a, b] \\";
  s.description = "non-default values, awkward doubles: \u00e9 [1,\n 2] {\"x\": [3]}";
  s.time.dt = 1.0 / 3000.0;
  s.time.frameInterval = 30.0 / 3000.0; // 30 steps
  s.time.frames = 777;
  s.core.points = {{0.1, 0.2, 0.0}, {1.0 / 3.0, -7.25, 123.456}, {1e-7, 2e5, 987.654321}};
  s.core.interpolation = CurveInterpolation::Polyline;
  s.core.segments = 123;
  s.core.circulation = -31415.926535897932;
  s.core.coreRadiusFraction = 0.00123;
  s.core.selfAdvection = false;
  s.core.wind = {0.1 + 0.2, -999.999, 1e-300};
  s.core.top = TopMode::Free;
  s.funnel.alpha = 77.7;
  s.funnel.swirl = SwirlMode::Local;
  s.funnel.keyframes = {ProfileKeyframe{-1.5, {{-10, 0.5}, {0.1, 1.0 / 7.0}}},
                        ProfileKeyframe{2.25, {{0, 40}, {100, 60}, {900, 1e4}}}};
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.particles.condensationMax = 7;
  s.particles.condensationLifetime = 1.25;
  s.particles.densityResolution = 0;
  s.particles.max = 0;
  s.particles.lifetime = 0.333;
  s.particles.seed = (std::uint64_t(1) << 53) - 1;
  s.particles.emit = EmitMode::Core;
  s.particles.emitRadiusFactor = 2.5;
  s.particles.device = DeviceMode::Cpu;
  s.terrain.point = {1.5, -2.5, 3.75};
  s.terrain.normal = Vec3(0.6, 0.0, 0.8);
  return s;
}

TEST(SceneRoundTrip, PlaneScene) {
  const Scene s = nonDefaultScene();
  ASSERT_NO_THROW(validateScene(s));
  const std::string json = sceneToJson(s);
  SCOPED_TRACE(json);
  expectSceneEq(parseScene(json), s);
  // Stable: writing the parsed scene gives the same text.
  EXPECT_EQ(sceneToJson(parseScene(json)), json);
}

TEST(SceneRoundTrip, HeightfieldScene) {
  Scene s = nonDefaultScene();
  s.terrain = TerrainSettings{};
  s.terrain.type = TerrainType::Heightfield;
  s.terrain.file = "/data/dem/site 1.vti";
  s.terrain.array = "height";
  const std::string json = sceneToJson(s);
  SCOPED_TRACE(json);
  expectSceneEq(parseScene(json, "/elsewhere"), s);
}

TEST(SceneRoundTrip, WritesEveryKeyWithTwoSpaceIndent) {
  const std::string json = sceneToJson(defaultScene());
  for (const char *key :
       {"\"version\"", "\"name\"", "\"description\"", "\"dt\"", "\"frame_interval\"",
        "\"frames\"", "\"points\"", "\"interpolation\": \"spline\"", "\"closed\"", "\"segments\"",
        "\"circulation\"", "\"core_radius_fraction\"", "\"self_advection\"", "\"wind\"",
        "\"top\": \"tethered\"", "\"alpha\"", "\"swirl\": \"local\"", "\"keyframes\"",
        "\"profile\"", "\"per_step\"", "\"max\"", "\"lifetime\"", "\"seed\"",
        "\"emit\": \"base\"", "\"emit_radius_factor\"", "\"device\": \"auto\"",
        "\"type\": \"plane\"", "\"point\"", "\"normal\""})
    EXPECT_NE(json.find(key), std::string::npos) << key << " missing in\n" << json;
  EXPECT_EQ(json.rfind("{\n  \"version\": 1,", 0), 0u) << json;
  // Points and vectors on one line each.
  EXPECT_NE(json.find("[40.0, 10.0, 250.0]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"wind\": [8.0, 3.0, 0.0]"), std::string::npos) << json;
  expectSceneEq(parseScene(json), defaultScene());
}

TEST(SceneValidate, RejectsABadSceneBuiltInCodeWithTheParseMessage) {
  Scene s = defaultScene();
  s.core.circulation = 0.0;
  const std::string message = errorOf([&] { validateScene(s); });
  EXPECT_NE(message.find("\"core.circulation\""), std::string::npos) << message;
  EXPECT_EQ(message, parseError(R"({"core": {"circulation": 0}})"));

  Scene t = defaultScene();
  t.time.dt = -1.0;
  EXPECT_EQ(errorOf([&] { validateScene(t); }), "\"time.dt\" = -1 is out of range (0, 1]");

  Scene u = defaultScene();
  u.funnel.keyframes[0].profile[2].x = 100.0; // z: 0, 150, 100, 1000
  EXPECT_EQ(errorOf([&] { validateScene(u); }),
            parseError(R"({"funnel": {"keyframes": [{"time": 0,
                           "profile": [[0, 35], [150, 28], [100, 40], [1000, 90]]}]}})"));
}

TEST(SceneValidate, ChecksWhatJsonCannotHold) {
  Scene s = defaultScene();
  s.core.points[1].y = std::nan("");
  EXPECT_NE(errorOf([&] { validateScene(s); }).find("\"core.points[1]\""), std::string::npos);

  Scene t = defaultScene();
  t.particles.lifetime = std::numeric_limits<double>::infinity();
  EXPECT_NE(errorOf([&] { validateScene(t); }).find("\"particles.lifetime\" = inf"),
            std::string::npos);

  Scene u = defaultScene();
  u.core.top = static_cast<TopMode>(7);
  EXPECT_EQ(errorOf([&] { validateScene(u); }), "\"core.top\" has an invalid value 7: it must be one of \"tethered\", \"free\"");
  EXPECT_EQ(errorOf([&] { (void)sceneToJson(u); }), "\"core.top\" has an invalid value 7: it must be one of \"tethered\", \"free\"");

  Scene w = defaultScene();
  w.name = "\xff\xfe";
  EXPECT_NE(errorOf([&] { (void)sceneToJson(w); }).find("cannot be written as JSON"),
            std::string::npos);

  Scene v = defaultScene();
  v.particles.seed = (std::uint64_t(1) << 53) + 1;
  EXPECT_NE(errorOf([&] { validateScene(v); }).find("\"particles.seed\" = 9007199254740993"),
            std::string::npos);
}

// The rules of funnel.keyframes alone, as the GUI's profile editor checks each edit: the same
// verdicts as the whole scene's validation.
TEST(SceneErrors, FunnelKeyframesAlone) {
  FunnelSettings f = defaultScene().funnel;
  EXPECT_EQ(errorOf([&] { validateFunnelKeyframes(f); }), "(no error)");
  auto verdict = [](const FunnelSettings &funnel) {
    const std::string alone = errorOf([&] { validateFunnelKeyframes(funnel); });
    Scene s = defaultScene();
    s.funnel = funnel;
    EXPECT_EQ(alone, errorOf([&] { validateScene(s); }));
    return alone;
  };
  FunnelSettings z = f; // z not increasing
  z.keyframes[0].profile = {{0.0, 30.0}, {500.0, 40.0}, {500.0, 50.0}};
  EXPECT_NE(verdict(z).find("\"funnel.keyframes[0].profile[2].z\" = 500 must be greater than"),
            std::string::npos);
  FunnelSettings r = f; // r <= 0 at a point
  r.keyframes[0].profile = {{0.0, 0.0}, {500.0, 40.0}};
  EXPECT_NE(verdict(r).find("\"funnel.keyframes[0].profile[0].r\" = 0 is out of range"),
            std::string::npos);
  FunnelSettings dip = f; // every r > 0, the spline between them dips below 0
  dip.keyframes[0].profile = {{0.0, 100.0}, {10.0, 1.0}, {11.0, 100.0}, {100.0, 100.0}};
  EXPECT_NE(verdict(dip).find("the spline through the points dips to r"), std::string::npos);
  FunnelSettings t = f; // keyframe times not increasing
  t.keyframes.push_back(t.keyframes[0]);
  EXPECT_NE(verdict(t).find("\"funnel.keyframes[1].time\" = 0 must be greater than"),
            std::string::npos);
  FunnelSettings none = f;
  none.keyframes.clear();
  EXPECT_NE(verdict(none).find("funnel.keyframes"), std::string::npos);
}

} // namespace
