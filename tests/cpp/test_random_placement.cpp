// Random sequential addition (init/random_placement.hpp): nothing overlaps, every centre is where
// its region says, periodic images count, a full region is reported, and a seed repeats itself.
#include <gtest/gtest.h>

#include "bagnold/init/random_placement.hpp"

namespace bagnold {
namespace {

const Box<3> kBox(Vec3(0.0, 0.0, 0.0), Vec3(6.0, 10.0, 4.0), {true, false, false});

double closest(const PlacedSpheres& s) {
  double worst = 1e300;
  for (std::size_t a = 0; a < s.x.size(); ++a) {
    for (std::size_t b = a + 1; b < s.x.size(); ++b) {
      worst = std::min(worst, std::sqrt(kBox.image(s.x[a] - s.x[b]).r2) - s.radius[a] - s.radius[b]);
    }
  }
  return worst;
}

TEST(RandomPlacement, BaseAndFillDoNotOverlapAndStayInTheirRegions) {
  PlacedSpheres s;
  ASSERT_TRUE(random_monolayer(s, kBox, 12, 0.5, 0.5, 1));
  for (const auto& x : s.x) {
    EXPECT_EQ(x[1], 0.5);
    EXPECT_GE(x[2], 0.5);  // z is closed: clear of its sides
    EXPECT_LE(x[2], 3.5);
  }
  ASSERT_TRUE(random_fill(s, kBox, 60, 0.5, 1.5, 8.0, 2));
  EXPECT_EQ(s.x.size(), 72u);
  for (std::size_t k = 12; k < s.x.size(); ++k) {
    EXPECT_GE(s.x[k][1], 1.5);
    EXPECT_LE(s.x[k][1], 8.0);
  }
  EXPECT_GE(closest(s), 0.0);  // through the periodic x images too
}

TEST(RandomPlacement, ARuleKeepsSpheresOutAndAFullRegionIsReported) {
  PlacedSpheres s;
  const PlacementRule below_half = [](const Vec3& x, double r) { return x[0] + r < 3.0; };
  ASSERT_TRUE(random_fill(s, kBox, 10, 0.4, 1.0, 9.0, 3, below_half));
  for (const auto& x : s.x) EXPECT_LT(x[0] + 0.4, 3.0);
  PlacedSpheres full;
  // a 6 x 4 plane jams near 0.547 x 24 / (pi/4) ~ 17 unit disks (fewer: z is closed): 40 cannot fit
  EXPECT_FALSE(random_monolayer(full, kBox, 40, 0.5, 0.5, 4));
  EXPECT_LT(full.x.size(), 40u);
}

TEST(RandomPlacement, ASeedRepeatsItsPlacement) {
  PlacedSpheres a, b;
  ASSERT_TRUE(random_fill(a, kBox, 20, 0.5, 1.0, 9.0, 11));
  ASSERT_TRUE(random_fill(b, kBox, 20, 0.5, 1.0, 9.0, 11));
  for (std::size_t k = 0; k < a.x.size(); ++k) EXPECT_EQ(a.x[k], b.x[k]);
}

}  // namespace
}  // namespace bagnold
