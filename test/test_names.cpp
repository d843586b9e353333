#include "valvetrain_hil/model/names.h"

#include <gtest/gtest.h>

using namespace valvetrain_hil::model;

TEST(Names, DisplayToGraph) {
  EXPECT_EQ(to_graph_name("In.1"), "in_1");
  EXPECT_EQ(to_graph_name("Ex.4"), "ex_4");
  EXPECT_EQ(to_graph_name("J2"), "j2");
}

TEST(Names, Validity) {
  EXPECT_TRUE(is_valid_display_name("In.1"));
  EXPECT_TRUE(is_valid_display_name("Ex_12"));
  EXPECT_FALSE(is_valid_display_name(""));
  EXPECT_FALSE(is_valid_display_name("1In"));
  EXPECT_FALSE(is_valid_display_name("In 1"));
  EXPECT_FALSE(is_valid_display_name("In/1"));
  EXPECT_FALSE(is_valid_display_name(std::string(33, 'a')));
}
