#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "debias/cloud/keypoint.hpp"
#include "store_layout.hpp"
#include "test_tmpdir.hpp"

// Every keypoint flag the extraction sets is named where readers look: the dataset's
// `convention` attribute and schemas/store.md.
TEST(StoreLayout, EveryKeypointFlagIsDocumented) {
  using namespace debias::cloud;
  const std::string doc = kKeypointFlagsDoc;
  for (const std::uint8_t flag : {kPlanar, kIntensity, kGround, kGroundSample}) {
    EXPECT_NE(doc.find(std::to_string(flag) + " "), std::string::npos) << "flag " << int{flag};
  }
  EXPECT_NE(debias::pipeline::keypoint_meta().convention.find(doc), std::string::npos);
  const std::string store_md = file_bytes(std::string(DEBIAS_SOURCE_DIR) + "/schemas/store.md");
  ASSERT_FALSE(store_md.empty());
  EXPECT_NE(store_md.find("flags (" + doc + ")"), std::string::npos) << "schemas/store.md's keypoint row";
}
