#include <gtest/gtest.h>

#include "debias/base/enum_names.hpp"
#include "debias/base/error.hpp"

namespace {
enum class Combine { kLeadingEdge, kMean };
const debias::base::EnumNames<Combine> kNames{
    {{Combine::kLeadingEdge, {"leading_edge", "leading-edge"}}, {Combine::kMean, {"mean"}}}};
}  // namespace

TEST(EnumNames, WritesTheFirstSpellingAndReadsEvery) {
  EXPECT_EQ(kNames.to(Combine::kLeadingEdge), "leading_edge");
  EXPECT_EQ(kNames.from("leading-edge"), Combine::kLeadingEdge);
  EXPECT_EQ(kNames.from("leading_edge"), Combine::kLeadingEdge);
  EXPECT_EQ(kNames.parse("mean", "combine"), Combine::kMean);
  EXPECT_FALSE(kNames.from("median").has_value());
  EXPECT_EQ(kNames.all(), (std::vector<std::string>{"leading_edge", "leading-edge", "mean"}));
}

TEST(EnumNames, AnUnknownSpellingIsBadInputListingTheWrittenOnes) {
  try {
    (void)kNames.parse("median", "footprint combine");
    FAIL() << "no exception";
  } catch (const debias::InputError& e) {
    EXPECT_STREQ(e.what(), "unknown footprint combine 'median' (expected leading_edge, mean)");
  }
}
