// PreparedRecordings: the recordings turned into identification series once, and every fit and
// check on them the same as on the recordings themselves.
#include <gtest/gtest.h>

#include "estimation/model_fit.h"
#include "estimation/prepared_recordings.h"
#include "identification_stands.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

using testing::simulate;

// The recording without its channel `name`.
Recording without(Recording r, const std::string& name) {
  RateGroup g(r.groups[0].sample_rate_hz(), 0.0);
  for (const Channel& c : r.groups[0].channels())
    if (c.name != name) g.add(c);
  r.groups[0] = g;
  return r;
}

TEST(PreparedRecordings, AFitOnThemIsTheFitOnTheRecordings) {
  const std::vector<Recording> recs{
      simulate("sine-spring-high-nominal", 2.0, {"coulomb_friction"})};
  const PreparedRecordings prepared(recs);
  const EmaModel m;
  const std::vector<std::string> columns{"inertia_kg_m2", "viscous_friction_Nm_s_rad"};
  const ModelFit a = evaluate_model_fit(m, recs, columns);
  const ModelFit b = evaluate_model_fit(m, prepared, columns);
  ASSERT_EQ(a.r.size(), b.r.size());
  ASSERT_GT(a.r.size(), 1000);
  EXPECT_EQ((a.r - b.r).cwiseAbs().maxCoeff(), 0.0);  // the same arithmetic, bit for bit
  EXPECT_EQ((a.J - b.J).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.cost, b.cost);

  const IdentificationOptions o = testing::fitting_only(m, testing::kMechanics);
  const IdentificationResult p = identify_parameters(m, recs, o);
  const IdentificationResult q = identify_parameters(m, prepared, o);
  ASSERT_TRUE(p.converged());
  ASSERT_EQ(p.parameters.size(), q.parameters.size());
  for (std::size_t k = 0; k < p.parameters.size(); ++k)
    EXPECT_EQ(p.parameters[k].value, q.parameters[k].value) << p.parameters[k].name;
  EXPECT_EQ(p.warnings, q.warnings);
}

TEST(PreparedRecordings, TheUnresolvedStepsAreTheRecordingsOwn) {
  // A constant load flips with a triangle's speed at each reversal (every 1 s), within a sample.
  const std::vector<Recording> recs{simulate("triangle-constant-high-nominal", 4.0, {}, false),
                                    simulate("sine-spring-high-nominal", 4.0, {}, false)};
  const PreparedRecordings prepared(recs);
  const std::vector<std::vector<double>>& t = prepared.unresolved_input_times();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_GT(t[0].size(), 5u);
  EXPECT_LE(t[1].size(), 2u);  // the start from rest only
  EXPECT_TRUE(std::is_sorted(t[0].begin(), t[0].end()));
  EXPECT_GE(t[0].front(), 0.0);
  EXPECT_LT(t[0].back(), 4.0);
  EXPECT_EQ(t, unresolved_input_times(recs));
  ASSERT_EQ(prepared.input_resolution_warnings().size(), 1u);
  EXPECT_EQ(prepared.input_resolution_warnings().front().rfind("recording 1:", 0), 0u);
}

TEST(PreparedRecordings, OnlyAModelThatDoesNotEstimateTheLoadNeedsALoadChannel) {
  const Recording r = simulate("sine-spring-high-nominal", 1.0);
  const std::vector<Recording> recs{r, without(r, "load")};
  const PreparedRecordings prepared(recs);
  const std::string message = testing::error_of([&] { prepared.series_for(EmaModel()); });
  EXPECT_NE(message.find("recording 2: identification needs channel 'load'"), std::string::npos)
      << message;
  EmaModel estimating;
  estimating.add_effect("unmeasured_load");
  EXPECT_NO_THROW(prepared.series_for(estimating));
}

TEST(PreparedRecordings, NoRecordingOrNoCurrentIsAnError) {
  const std::vector<Recording> none;
  EXPECT_NE(testing::error_of([&] { PreparedRecordings p(none); }).find("at least one recording"),
            std::string::npos);
  const std::vector<Recording> recs{without(simulate("sine-spring-high-nominal", 1.0), "current")};
  const std::string message = testing::error_of([&] { PreparedRecordings p(recs); });
  EXPECT_NE(message.find("recording 1: identification needs channel 'current'"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace emadiag
