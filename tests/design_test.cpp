// lib/design: the typed design (predictor kinds, the network model's delay specs). The runtime adaptor
// that turns a design into the runtime's configuration is tested with the loop in sim_test.cpp.
#include <gtest/gtest.h>

#include <string>

#include "wncs/core/error.hpp"
#include "wncs/design/design.hpp"

namespace {

using namespace wncs;
using namespace wncs::design;

TEST(Design_Predictor, NamesRoundTripAndABadNameNamesTheOption) {
  for (PredictorKind k : {PredictorKind::none, PredictorKind::csp, PredictorKind::asp})
    EXPECT_EQ(predictor_from_name(predictor_name(k)), k);
  try {
    predictor_from_name("smith", "sim.predictor");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "sim.predictor must be one of none, csp, asp, dsp; got 'smith'");
  }
}

TEST(Design_Network, DelaySpecsParseDescribeAndRejectInvertedBounds) {
  NetworkOptions u = parse_delay_spec("uniform:0.37:0.636");
  EXPECT_EQ(u.model, DelayModel::uniform);
  EXPECT_DOUBLE_EQ(u.rtt_min, 0.37);
  EXPECT_DOUBLE_EQ(u.rtt_max, 0.636);
  EXPECT_EQ(describe(u), "uniform:0.37:0.636");
  // describe() is parse_delay_spec's inverse for every model but trace.
  for (const char* s : {"constant:0.2", "uniform:0.03:0.13", "bursty:0.1:0.3:0.9"})
    EXPECT_EQ(describe(parse_delay_spec(s)), s);
  NetworkOptions keep;
  keep.loss = 0.25;
  EXPECT_DOUBLE_EQ(parse_delay_spec("constant:0.1", keep).loss, 0.25);  // keeps the loss
  EXPECT_THROW(parse_delay_spec("uniform:0.5:0.1"), InputError);
  EXPECT_THROW(parse_delay_spec("uniform:0.1"), InputError);
  EXPECT_THROW(parse_delay_spec("bursty:0.1:0.3:0.2"), InputError);
  NetworkOptions bad;
  bad.loss = 1.5;
  EXPECT_THROW(validate(bad), InputError);
}

TEST(Design_Origin, WhereIsEmptyWithoutAFile) {
  Design d;
  EXPECT_EQ(d.origin.at("sim.delay"), "");
  d.origin.where = [](std::string_view key) { return " (in f.toml:" + std::string(key.size() > 3 ? "3" : "1") + ")"; };
  EXPECT_EQ(d.origin.at("sim.delay"), " (in f.toml:3)");
}

}  // namespace
