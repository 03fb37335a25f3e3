#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "study_fixtures.h"

namespace pdm::study {
namespace {

TEST(Design, SameSeedGivesByteIdenticalManifest) {
  const auto dir = pdm::testing::temp_dir();
  write_manifest(dir / "a", test::fixture_manifest(7));
  write_manifest(dir / "b", test::fixture_manifest(7));
  write_manifest(dir / "c", test::fixture_manifest(8));
  EXPECT_EQ(read_file(dir / "a/manifest.json"), read_file(dir / "b/manifest.json"));
  EXPECT_EQ(read_file(dir / "a/manifest.csv"), read_file(dir / "b/manifest.csv"));
  EXPECT_NE(read_file(dir / "a/manifest.json"), read_file(dir / "c/manifest.json"));
}

TEST(Design, EntriesCoverScenariosWithReferenceAndRanges) {
  const Manifest m = test::fixture_manifest(3);
  ASSERT_EQ(m.entries.size(), 4u * 13u);
  EXPECT_EQ(m.scenarios(), (std::vector<std::string>{"pass_through", "corridor", "standing_group",
                                                     "narrow_exit"}));
  const auto sources = test::fixture_scenarios();
  for (const auto& s : sources) {
    const ManifestEntry* ref = m.find(reference_video_id(s.id));
    ASSERT_NE(ref, nullptr) << s.id;
    EXPECT_EQ(ref->parameters, default_motion_parameters());
    for (double x : ref->x)
      EXPECT_EQ(x, 0.0);
    const auto q = m.questions(s.id);
    ASSERT_EQ(q.size(), 12u);
    for (const auto* e : q) {
      EXPECT_EQ(e->crowd_seed, s.crowd_seed);  // identical crowd in reference and questions
      EXPECT_EQ(e->scenario_sha256, s.sha256);
      for (size_t k = 0; k < kMotionParameterCount; ++k) {
        const auto& info = kMotionParameters[k];
        EXPECT_GE(e->parameters[k], info.min);
        EXPECT_LE(e->parameters[k], info.max);
        // The default is not the range centre, so x spans e.g. [-2, 0] for the horizon.
        EXPECT_EQ(e->x[k], (e->parameters[k] - info.default_value) / info.half_range());
        if (info.integer) {
          EXPECT_EQ(e->parameters[k], std::round(e->parameters[k]));
        }
      }
    }
  }
  EXPECT_EQ(m.find("PT-01")->video, "videos/PT-01.mp4");
  EXPECT_NE(m.find("NE-12"), nullptr);
  EXPECT_EQ(m.find("C-ref")->crowd_seed, 23u);
}

TEST(Design, ScenarioSeedAndHashComeFromTheFile) {
  const auto s = load_scenario_source(test::data_dir() / "scenarios/corridor.toml");
  EXPECT_EQ(s.id, "corridor");
  EXPECT_EQ(s.crowd_seed, 23u);
  EXPECT_EQ(s.sha256, sha256_file(test::data_dir() / "scenarios/corridor.toml"));
  EXPECT_EQ(load_scenario_source(test::data_dir() / "scenarios/json_scene.json").crowd_seed, 5u);
  EXPECT_THROW(load_scenario_source(test::data_dir() / "scenarios/no_seed.toml"), InputError);
  // The repository's study scenarios keep it as [simulation] crowd_seed.
  const auto pt = pdm::testing::source_dir() / "scenarios/pass_through.toml";
  if (std::filesystem::exists(pt)) {
    const auto real = load_scenario_source(pt);
    EXPECT_EQ(real.id, "pass_through");
    EXPECT_EQ(real.sha256, sha256_file(pt));
    EXPECT_GT(real.crowd_seed, 0u);
  }
}

TEST(Design, LatinHypercubePutsOneVideoInEachStratum) {
  const Manifest m = test::fixture_manifest(11, Sampler::latin_hypercube);
  EXPECT_EQ(m.sampler, "lhs");
  for (const auto& scenario : m.scenarios()) {
    const auto q = m.questions(scenario);
    for (size_t k = 0; k < kMotionParameterCount; ++k) {
      if (kMotionParameters[k].integer) continue;  // rounding may move a value across strata
      std::set<int> strata;
      const auto& info = kMotionParameters[k];
      for (const auto* e : q) {
        const double u = (e->parameters[k] - info.min) / (info.max - info.min);
        strata.insert(std::min(11, static_cast<int>(std::floor(u * 12 + 1e-9))));
      }
      // 3-decimal rounding can move a value onto a stratum edge; allow one collision.
      EXPECT_GE(strata.size(), 11u) << scenario << " " << info.key;
    }
  }
}

TEST(Manifest, RoundTripsThroughJson) {
  const auto dir = pdm::testing::temp_dir();
  const Manifest m = test::fixture_manifest(5);
  write_manifest(dir, m);
  const Manifest r = read_manifest(dir);
  ASSERT_EQ(r.entries.size(), m.entries.size());
  for (size_t i = 0; i < m.entries.size(); ++i) {
    EXPECT_EQ(r.entries[i].id, m.entries[i].id);
    EXPECT_EQ(r.entries[i].parameters, m.entries[i].parameters);
    EXPECT_EQ(r.entries[i].x, m.entries[i].x);
    EXPECT_EQ(r.entries[i].crowd_seed, m.entries[i].crowd_seed);
  }
  EXPECT_EQ(r.seed, 5u);
}

std::string error_of(const std::string& json) {
  try {
    parse_manifest(json, "set/manifest.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Manifest, BadFieldsNameFileEntryAndField) {
  const std::string good = manifest_json_text(test::fixture_manifest(5));
  auto edited = [&](auto&& edit) {
    auto j = nlohmann::ordered_json::parse(good);
    edit(j);
    return error_of(j.dump(2));
  };
  EXPECT_EQ(error_of(good), "");
  std::string e = edited([](auto& j) { j["entries"][1]["parameters"]["neighbor_dist"] = 31; });
  EXPECT_NE(e.find("set/manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find("entries[1] (PT-01).parameters.neighbor_dist"), std::string::npos) << e;
  EXPECT_NE(e.find("[3, 30]"), std::string::npos) << e;
  e = edited([](auto& j) { j["entries"][2]["parameters"]["max_neighbors"] = 2.5; });
  EXPECT_NE(e.find("entries[2] (PT-02).parameters.max_neighbors: expected an integer"),
            std::string::npos)
      << e;
  e = edited([](auto& j) { j["entries"][1]["role"] = "quest"; });
  EXPECT_NE(e.find("entries[1] (PT-01).role"), std::string::npos) << e;
  e = edited([](auto& j) { j["format_version"] = 9; });
  EXPECT_NE(e.find("format_version"), std::string::npos) << e;
  e = edited([](auto& j) { j["entries"][0]["x"][0] = 0.5; });
  EXPECT_NE(e.find("entries[0] (PT-ref).x[0]"), std::string::npos) << e;
  e = edited([](auto& j) { j["entries"][3].erase("crowd_seed"); });
  EXPECT_NE(e.find("entries[3] (PT-03).crowd_seed: missing"), std::string::npos) << e;
  e = edited([](auto& j) { j["entries"][4]["crowd_seed"] = 99; });
  EXPECT_NE(e.find("differ from its reference"), std::string::npos) << e;
  e = error_of(good.substr(0, good.size() / 2));
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
}

}  // namespace
}  // namespace pdm::study
