#include <gtest/gtest.h>

#include "lga/errors.hpp"

TEST(Errors, RequireNamesTheArgument) {
  try {
    lga::require(false, "n_components must be >= 0, got ", -1);
    FAIL() << "require(false) did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "n_components must be >= 0, got -1");
  }
}

TEST(Errors, RequireFiniteReportsPosition) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(2, 3);
  x(1, 2) = std::nan("");
  EXPECT_THROW(lga::require_finite(x, "contexts"), std::invalid_argument);
  try {
    lga::require_finite(x, "contexts");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contexts contains a non-finite value"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[1, 2]"), std::string::npos);
  }
}

TEST(Errors, ParseErrorCarriesFileAndLine) {
  lga::ParseError e("day1.txt", 17, "wrong field count");
  EXPECT_EQ(e.file(), "day1.txt");
  EXPECT_EQ(e.line(), 17);
  EXPECT_STREQ(e.what(), "day1.txt:17: wrong field count");
}
