// Feature names (host/scene/features.h): what feature_names prints,
// parse_feature_names reads back, for every mask; unknown names are refused
// with the name and the known ones.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "scene/features.h"

namespace quasar {

TEST(FeatureNames, EveryMaskReadsBack) {
  for (uint32_t mask = 0; mask <= FEAT_ALL; ++mask)
    ASSERT_EQ(parse_feature_names(feature_names(mask)), mask) << feature_names(mask);
  EXPECT_EQ(parse_feature_names(""), 0u);
  EXPECT_EQ(parse_feature_names("checker,spot"), FEAT_CHECKER | FEAT_SPOT_LIGHT);
}

TEST(FeatureNames, UnknownNameIsRefused) {
  try {
    parse_feature_names("checker|mirrors");
    ADD_FAILURE() << "'mirrors' accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'mirrors'"), std::string::npos) << m;
    EXPECT_NE(m.find("mirror,"), std::string::npos) << m;
  }
}

}  // namespace quasar
